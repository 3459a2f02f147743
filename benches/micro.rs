//! Micro-benchmarks (divan, `cargo bench --bench micro`): one right-hand side of the Liouville
//! equation, one RK4 step per trajectory scalar (slow parameters looked up per stage) and
//! batched (lock step, per trajectory), the 10⁴-sample capture estimate at ε = 1e-3
//! (τ ∈ [0, 1]), and one rapier step of each shipped multibody body.

use divan::counter::ItemsCount;
use divan::{black_box, Bencher};
use overturn::body::{load, Body};
use overturn::ensemble::{measure, Engine, EnsembleOptions};
use overturn::geometry::MassModel;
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
