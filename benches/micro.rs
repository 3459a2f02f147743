//! Micro-benchmarks (divan, `cargo bench --bench micro`): one right-hand side of the Liouville
//! equation, one RK4 step per trajectory scalar (slow parameters looked up per stage) and
//! batched (lock step, per trajectory; without and with the domain checks), one step of the
//! exact-flow splitting, the 10⁴-sample capture estimate at ε = 1e-3
//! (τ ∈ [0, 1]), and one rapier step of each shipped multibody body.

use divan::counter::ItemsCount;
use divan::{black_box, Bencher};
use overturn::body::{load, Body};
use overturn::ensemble::{measure, Engine, EnsembleOptions};
use overturn::mass_geometry::MassModel;
use overturn::reduced::Liouville;
use std::path::Path;

fn main() {
    divan::main();
}

fn body(name: &str) -> Body {
    load(&Path::new("bodies").join(format!("{name}.toml"))).expect("body")
}

fn liouville() -> Liouville {
    let b = body("rotor_case1");
    Liouville::new(&MassModel::new(&b).expect("model"), 1e-3).expect("table")
}

#[divan::bench]
fn rhs_one_evaluation(bencher: Bencher) {
    let lv = liouville();
    let g = [0.3, -0.9, 0.3];
    bencher.bench_local(|| lv.rhs(black_box(400.0), black_box(&g)));
}

/// A scalar RK4 step on the Liouville right-hand side (the table looked up at each stage).
fn rk4_scalar(lv: &Liouville, t: f64, g: &[f64; 3], h: f64) -> [f64; 3] {
    let add =
        |a: &[f64; 3], k: &[f64; 3], c: f64| [a[0] + c * k[0], a[1] + c * k[1], a[2] + c * k[2]];
    let k1 = lv.rhs(t, g);
    let k2 = lv.rhs(t + 0.5 * h, &add(g, &k1, 0.5 * h));
    let k3 = lv.rhs(t + 0.5 * h, &add(g, &k2, 0.5 * h));
    let k4 = lv.rhs(t + h, &add(g, &k3, h));
    [
        g[0] + h / 6.0 * (k1[0] + 2.0 * (k2[0] + k3[0]) + k4[0]),
        g[1] + h / 6.0 * (k1[1] + 2.0 * (k2[1] + k3[1]) + k4[1]),
        g[2] + h / 6.0 * (k1[2] + 2.0 * (k2[2] + k3[2]) + k4[2]),
    ]
}

#[divan::bench]
fn step_scalar_rk4_one_trajectory(bencher: Bencher) {
    let lv = liouville();
    let g = [0.3, -0.9, 0.3];
    bencher.bench_local(|| rk4_scalar(&lv, black_box(400.0), black_box(&g), 0.02));
}

/// 100 lock-step RK4 steps of a batch of 256 trajectories: the counter is trajectory-steps.
#[divan::bench]
fn step_batched_per_trajectory(bencher: Bencher) {
    let lv = liouville();
    let g0: Vec<[f64; 3]> = (0..overturn::reduced::batch::BATCH)
        .map(|i| {
            let a = 0.01 * i as f64;
            [0.3 * a.cos(), -0.9, 0.3 * a.sin() + 0.1]
        })
        .collect();
    bencher
        .counter(ItemsCount::new(100 * g0.len()))
        .bench_local(|| overturn::reduced::batch::integrate_states(&lv, black_box(&g0), 2.0, 0.02));
}

/// 256 unit starts around D1/D2 and the default step at ε = 5e-4 (`batch::default_dt`) over
/// 2000 time units: the setting of the two benchmarks below.
fn default_step_batch() -> (Liouville, Vec<[f64; 3]>, f64, f64) {
    let lv = liouville();
    let g0: Vec<[f64; 3]> = (0..overturn::reduced::batch::BATCH)
        .map(|i| {
            let a = 0.01 * i as f64;
            let v = [0.3 * a.cos(), -0.9, 0.3 * a.sin() + 0.1];
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            [v[0] / n, v[1] / n, v[2] / n]
        })
        .collect();
    let h = overturn::reduced::batch::default_dt(&lv.table, 1.0, 5e-4);
    (lv, g0, 2000.0, h)
}

/// The batched engine at its default step without the domain checks (the final states only):
/// against the next, the cost of the checks; the counter is trajectory-steps.
#[divan::bench]
fn step_batched_default_step_no_checks(bencher: Bencher) {
    let (lv, g0, t_end, h) = default_step_batch();
    let steps = (t_end / h).ceil() as usize;
    bencher
        .counter(ItemsCount::new(steps * g0.len()))
        .bench_local(|| overturn::reduced::batch::integrate_states(&lv, black_box(&g0), t_end, h));
}

/// The batched engine as a capture run uses it: the same with the domain checks.
#[divan::bench]
fn step_batched_with_checks_per_trajectory(bencher: Bencher) {
    let (lv, g0, t_end, h) = default_step_batch();
    let steps = (t_end / h).ceil() as usize;
    bencher
        .counter(ItemsCount::new(steps * g0.len()))
        .bench_local(|| overturn::reduced::batch::integrate(&lv, black_box(&g0), t_end, h));
}

/// One step of the Strang splitting with the exact frozen flow (the alternative to RK4 of
/// docs/capture.md, § The step the statistics need): a half rotation about f by ε|f|h/2, the
/// exact Euler–Poinsot flow of the moments at the middle of the step over h (Jacobi elliptic
/// functions, `theory::euler_poinsot`), the other half rotation; one trajectory, scalar.
#[divan::bench]
fn step_exact_flow_splitting_one_trajectory(bencher: Bencher) {
    use overturn::theory::euler_poinsot::EulerPoinsot;
    let lv = liouville();
    let rotate = |g: [f64; 3], f: [f64; 3], angle: f64| {
        let n = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        if n == 0.0 {
            return g;
        }
        let k = [f[0] / n, f[1] / n, f[2] / n];
        let (s, c) = (angle * n).sin_cos();
        let kg = k[0] * g[0] + k[1] * g[1] + k[2] * g[2];
        let kx = [
            k[1] * g[2] - k[2] * g[1],
            k[2] * g[0] - k[0] * g[2],
            k[0] * g[1] - k[1] * g[0],
        ];
        [0, 1, 2].map(|a| g[a] * c + kx[a] * s + k[a] * kg * (1.0 - c))
    };
    let step = |t: f64, g: [f64; 3], h: f64| {
        let fr = lv.frozen(lv.eps * (t + 0.5 * h));
        let m = fr.moments;
        let half = 0.5 * h * lv.eps;
        let g = rotate(g, fr.f, half);
        let g = EulerPoinsot::new(m.a, m.b, m.c, g)
            .map(|ep| ep.at(h))
            .unwrap_or(g);
        rotate(g, fr.f, half)
    };
    let g = [0.3, -0.9, 0.3];
    bencher.bench_local(|| step(black_box(400.0), black_box(g), 1.0));
}

#[divan::bench(sample_count = 3, sample_size = 1)]
fn capture_estimate_1e4_samples_eps_1e3(bencher: Bencher) {
    let b = body("rotor_case1");
    let opts = EnsembleOptions {
        samples: 10_000,
        engine: Engine::Batch,
        batch_dt: None,
        // Random starts, as the baselines draw them (and the figures quoted were made).
        sampling: overturn::ensemble::Sampling::Random,
        ..EnsembleOptions::default()
    };
    bencher.bench_local(|| {
        measure(
            &b,
            &EnsembleOptions {
                eps: Some(1e-3),
                ..opts
            },
            &|_| {},
        )
        .expect("ensemble")
    });
}

/// One rapier step (default options, drive and gyroscopic kicks included): 1000 per sample.
#[divan::bench(args = ["symmetric", "rotor_case1", "rotor_case2_even"], sample_count = 10, sample_size = 1)]
fn rapier_step(bencher: Bencher, name: &str) {
    let b = body(name);
    let g0 = b.initial_g();
    bencher
        .counter(ItemsCount::new(1000usize))
        .with_inputs(|| {
            overturn::rapier::RapierModel::new(
                &b,
                1e-3,
                &g0,
                overturn::rapier::RapierOptions::default(),
            )
            .expect("model")
        })
        .bench_local_values(|mut m| m.advance(1000).expect("advance"));
}
