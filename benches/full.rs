//! Cost of the rapier model (a plain timing harness, `cargo bench --bench full`): steps per
//! second at the default dt and substeps on the shipped multibody bodies, the wall time that
//! 1000 time units take, and the share of our driving and observation code (everything outside
//! rapier's `PhysicsPipeline::step`); then the rapier samples of a capture ensemble per
//! core-second, with each factor on its own: copies of the body per world, and the step;
//! with `--features mujoco`, the MuJoCo samples per core-second beside them, at its ensemble
//! step and at the steps around it. `cargo bench --bench full -- samples` runs the second
//! table only.

use overturn::body::load;
use overturn::rapier::{Gyro, Joints, RapierModel, RapierOptions};
use overturn::runs::rapier_run::{full_body, RapierRun};
use std::path::Path;

/// Simulated time per measurement (4·10⁵ steps at the default dt = 2.5e-4).
const T: f64 = 100.0;

fn main() {
    if std::env::args().any(|a| a == "samples") {
        samples_per_core_second();
        #[cfg(feature = "mujoco")]
        mujoco_samples_per_core_second();
        return;
    }
    steps_per_second();
    samples_per_core_second();
    #[cfg(feature = "mujoco")]
    mujoco_samples_per_core_second();
}

/// The starts of the samples tables: `N_SAMPLES` rotations of the initial G by up to 0.02 rad.
fn starts(g: nalgebra::Vector3<f64>) -> Vec<nalgebra::Vector3<f64>> {
    (0..N_SAMPLES)
        .map(|i| {
            let a = 0.02 * (i as f64 * 0.618).sin();
            let b = 0.02 * (i as f64 * 1.303).cos();
            nalgebra::Rotation3::from_euler_angles(a, b, 0.0) * g
        })
        .collect()
}

/// MuJoCo samples per core-second on one thread, as the rapier table: `N_SAMPLES` starts, each
/// a whole capture sample (1000 time units at ε = 1e-3, the MuJoCo model from its MJCF to the
/// end, observation included), at the steps of the MuJoCo dt study (docs/mujoco.md).
#[cfg(feature = "mujoco")]
fn mujoco_samples_per_core_second() {
    use overturn::mujoco::run::MujocoModel;
    println!();
    println!(
        "MuJoCo {}: | body | dt | µs per step | samples per core-second (1000 time units) |",
        overturn::mujoco::version().unwrap_or_default()
    );
    println!("|---|---|---|---|");
    for name in ["symmetric", "rotor_case1"] {
        let body = load(&Path::new("bodies").join(format!("{name}.toml"))).expect("body");
        let g0s = starts(body.initial_g());
        for dt in [1e-3, 1e-2, 5e-2, 1e-1, 2e-1] {
            // The smallest step on a few starts only: 10⁶ steps each.
            let n = if dt < 1e-2 { 4 } else { N_SAMPLES };
            let clock = std::time::Instant::now();
            let mut steps = 0;
            for g0 in &g0s[..n] {
                let run = MujocoModel::new(&body, 1e-3, g0, dt)
                    .and_then(|mut m| m.run(1000.0, 1, &|_, _| {}))
                    .expect("MuJoCo run");
                steps += run.steps;
            }
            let wall = clock.elapsed().as_secs_f64();
            println!(
                "| {name} | {dt:e} | {:.2} | {:.4} |",
                wall / steps as f64 * 1e6,
                n as f64 / wall
            );
        }
    }
}

/// Simulated time per sample of the second table (a capture sample at ε = 1e-3 runs 1000; the
/// cost is linear in it).
const T_SAMPLE: f64 = 20.0;

/// Samples per configuration of the second table.
const N_SAMPLES: usize = 64;

/// Rapier samples per core-second on one thread: `N_SAMPLES` starts around the initial G of
/// each body, `copies` per world, at step `dt`, each run for `T_SAMPLE` and scaled to the
/// 1000 time units of a sample at ε = 1e-3; observation and kicks included, as in `capture`.
fn samples_per_core_second() {
    println!();
    println!("| body | copies per world | dt | µs per sample-step | samples per core-second (1000 time units) | gain |");
    println!("|---|---|---|---|---|---|");
    for name in ["symmetric", "rotor_case1"] {
        let body = load(&Path::new("bodies").join(format!("{name}.toml"))).expect("body");
        let g0s = starts(body.initial_g());
        let mut today = None;
        for (copies, dt) in [
            (1, 2.5e-4),
            (4, 2.5e-4),
            (16, 2.5e-4),
            (64, 2.5e-4),
            (1, 5e-4),
            (16, 5e-4),
            (1, 1e-3),
            (16, 1e-3),
        ] {
            let opts = RapierOptions {
                dt,
                ..RapierOptions::default()
            };
            let clock = std::time::Instant::now();
            for group in g0s.chunks(copies) {
                let runs = RapierModel::batch(&body, 1e-3, group, opts)
                    .expect("model")
                    .run_batch(T_SAMPLE, 1, &|_, _| {})
                    .expect("run");
                assert!(runs.iter().all(|r| r.is_ok()), "a copy failed");
            }
            let wall = clock.elapsed().as_secs_f64();
            let steps = (T_SAMPLE / dt).round() * N_SAMPLES as f64;
            let per_sample = wall / N_SAMPLES as f64 * 1000.0 / T_SAMPLE;
            let rate = 1.0 / per_sample;
            let base = *today.get_or_insert(rate);
            println!(
                "| {name} | {copies} | {dt:e} | {:.2} | {rate:.4} | {:.2}× |",
                wall / steps * 1e6,
                rate / base
            );
        }
    }
}

/// The first table: steps per second of one run per body and joint variant.
fn steps_per_second() {
    println!(
        "| body | joints | steps/s | wall for 1000 time units | share outside rapier's step |"
    );
    println!("|---|---|---|---|---|");
    let variants = [
        (Joints::Impulse, Gyro::Strang),
        (Joints::MultibodyMotor, Gyro::Rapier),
        (Joints::MultibodyKinematic, Gyro::Rapier),
    ];
    let runs = ["symmetric", "rotor_case1", "rotor_case2_even"]
        .into_iter()
        .map(|b| (b, variants[0]))
        .chain(variants[1..].iter().map(|v| ("symmetric", *v)));
    for (name, (joints, gyro)) in runs {
        let body = load(&Path::new("bodies").join(format!("{name}.toml"))).expect("body");
        let run = RapierRun {
            t_end: Some(T),
            rows: 10,
            full: RapierOptions {
                joints,
                gyro,
                ..RapierOptions::default()
            },
            ..RapierRun::default()
        };
        let r = full_body(&body, &run).expect("run");
        let s = &r.summary;
        let rate = s.steps as f64 / s.wall_seconds;
        println!(
            "| {name} | {joints:?} | {rate:.3e} | {:.1} s | {:.1}% |",
            s.wall_seconds * 1000.0 / T,
            100.0 * (s.wall_seconds - s.rapier_seconds) / s.wall_seconds
        );
    }
}
