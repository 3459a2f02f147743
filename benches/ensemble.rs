//! Ensemble throughput (a plain timing harness, `cargo bench --bench ensemble`): the batched
//! lock-step RK4 in trajectory-steps per second on one core, the 10⁴-sample capture estimate at
//! ε = 1e-3 (τ ∈ [0, 1]) on all cores with its step-halving check, and the one-trajectory paths
//! (DOP853, fixed-step splitting) for comparison. The Python baselines are run by
//! `benches/baselines/run.sh`, which prints the ratios against the figures printed here.

use overturn::body::load;
use overturn::ensemble::{measure, Engine, EnsembleOptions};
use overturn::mass_geometry::MassModel;
use overturn::reduced::batch::{integrate, BATCH};
use overturn::reduced::{default_fixed_dt, run, Integrator, Liouville, RunOptions};
use std::path::Path;
use std::time::Instant;

fn starts(n: usize, body: &overturn::body::Body) -> Vec<[f64; 3]> {
    let g_m = body.initial_g();
    let m = overturn::rigid_body::Deprit::from_components(&g_m);
    (0..n as u64)
        .map(|i| {
            let (l, big_l) = overturn::ensemble::starts::in_disc(1, i, m.l, m.big_l, 0.05);
            let g = overturn::rigid_body::Deprit { l, big_l }.to_components(1.0);
            [g.x, g.y, g.z]
        })
        .collect()
}

fn main() {
    let body = load(Path::new("bodies/rotor_case1.toml")).expect("body");
    let eps = 1e-3;
    let model = MassModel::new(&body).expect("model");
    let lv = Liouville::new(&model, eps).expect("table");
    let dt = default_fixed_dt(&lv.table, 1.0);
    let t_end = 1.0 / eps;
    let steps = (t_end / dt).ceil();

    // One core: 4 batches in sequence.
    let g0 = starts(4 * BATCH, &body);
    let clock = Instant::now();
    let out = integrate(&lv, &g0, t_end, dt).expect("batch");
    let wall = clock.elapsed().as_secs_f64();
    let rate = steps * g0.len() as f64 / wall;
    let d2 = out
        .iter()
        .filter(|o| o.final_domain == Some(overturn::rigid_body::Domain::D2))
        .count();
    println!(
        "batched RK4, one core: {} trajectories × {steps} steps (dt = {dt:.5}) in {wall:.3} s: {:.3e} trajectory-steps/s ({d2} in D2)",
        g0.len(),
        rate
    );
    println!("rust_traj_steps_per_s {rate:.4e}");
    // At 3·dt (whose final-G error, printed below, matches scipy's DOP853 at rtol 1e-10).
    let clock = Instant::now();
    integrate(&lv, &g0, t_end, 3.0 * dt).expect("batch");
    println!(
        "rust_ms_per_trajectory_one_core_at_3dt {:.4}",
        1e3 * clock.elapsed().as_secs_f64() / g0.len() as f64
    );
    println!(
        "rust_ms_per_trajectory_one_core {:.4}",
        1e3 * wall / g0.len() as f64
    );
    accuracy(&lv, &g0, t_end, dt);
    capture_estimates(&body, eps, dt);
    one_at_a_time(&lv, &g0[0], t_end, dt);
}

/// The batched RK4's final G against DOP853 at rtol 1e-12 on 4 trajectories, at `dt` and
/// coarser.
fn accuracy(lv: &Liouville, g0: &[[f64; 3]], t_end: f64, dt: f64) {
    // Accuracy: final G against DOP853 at rtol 1e-12, 4 trajectories, at dt and coarser.
    for k in [1.0, 2.0, 3.0] {
        let finals = overturn::reduced::batch::integrate_states(lv, &g0[..4], t_end, k * dt)
            .expect("states");
        let err = g0[..4]
            .iter()
            .zip(&finals)
            .map(|(g, f)| {
                let r = run(
                    lv,
                    &nalgebra::Vector3::from(*g),
                    &RunOptions {
                        t_end,
                        rows: Some(1),
                        stop_at_first_crossing: false,
                        integrator: Integrator::Dop853 {
                            rtol: 1e-12,
                            atol: 1e-12,
                        },
                    },
                )
                .expect("reference");
                let e = r.rows.last().expect("row");
                ((f[0] - e.g1).powi(2) + (f[1] - e.g2).powi(2) + (f[2] - e.g3).powi(2)).sqrt()
            })
            .fold(0.0, f64::max);
        println!("rust_rk4_final_g_error_at_{k}dt {err:.3e}");
    }
}

/// The 10⁴-sample capture estimate on all cores, at `dt` and at dt/2.
fn capture_estimates(body: &overturn::body::Body, eps: f64, dt: f64) {
    // The 10⁴-sample capture estimate on all cores, and at dt/2.
    for (label, batch_dt) in [("dt", None), ("dt/2", Some(0.5 * dt))] {
        let opts = EnsembleOptions {
            samples: 10_000,
            engine: Engine::Batch,
            batch_dt,
            // Random starts, as the baselines draw them (and the figures quoted were made).
            sampling: overturn::ensemble::Sampling::Random,
            ..EnsembleOptions::default()
        };
        let clock = Instant::now();
        let (_, s) = measure(
            body,
            &EnsembleOptions {
                eps: Some(eps),
                ..opts
            },
            &|_| {},
        )
        .expect("ensemble");
        let wall = clock.elapsed().as_secs_f64();
        if batch_dt.is_none() {
            println!("rust_capture_1e4_wall_s {wall:.4}");
            println!("rust_ms_per_trajectory_all_cores {:.4}", 1e3 * wall / 1e4);
        }
        println!(
            "capture estimate, 10⁴ samples, ε = 1e-3, {label}, {} threads: {:.3} s wall; P₁,₂ measured {:.4} [{:.4}, {:.4}] (se {:.4}), predicted {:.4}",
            rayon::current_num_threads(),
            wall,
            s.p12_measured,
            s.p12_lo,
            s.p12_hi,
            (s.p12_measured * (1.0 - s.p12_measured) / s.n as f64).sqrt(),
            s.p12_predicted
        );
    }
}

/// One trajectory at a time by DOP853 and the splitting, for scale.
fn one_at_a_time(lv: &Liouville, g0: &[f64; 3], t_end: f64, dt: f64) {
    // One trajectory at a time, for scale.
    let g = nalgebra::Vector3::from(*g0);
    for (label, integ) in [
        (
            "DOP853 rtol 1e-12",
            Integrator::Dop853 {
                rtol: 1e-12,
                atol: 1e-12,
            },
        ),
        (
            "DOP853 rtol 1e-10",
            Integrator::Dop853 {
                rtol: 1e-10,
                atol: 1e-10,
            },
        ),
        (
            "splitting (Suzuki4) at dt",
            Integrator::Fixed {
                dt,
                scheme: overturn::reduced::Composition::Suzuki4,
            },
        ),
    ] {
        let reps = 20;
        let clock = Instant::now();
        for _ in 0..reps {
            run(
                lv,
                &g,
                &RunOptions {
                    t_end,
                    rows: None,
                    stop_at_first_crossing: false,
                    integrator: integ,
                },
            )
            .expect("run");
        }
        println!(
            "{label}: {:.3} ms per trajectory",
            1e3 * clock.elapsed().as_secs_f64() / reps as f64
        );
    }
}
