//! Cost of the rapier model (a plain timing harness, `cargo bench --bench full`): steps per
//! second at the default dt and substeps on the shipped multibody bodies, the wall time that
//! 1000 time units take, and the share of our driving and observation code (everything outside
//! rapier's `PhysicsPipeline::step`).

use overturn::body::load;
use overturn::experiment::{full_body, RapierRun};
use overturn::full::{FullOptions, Gyro, Joints};
use std::path::Path;

/// Simulated time per measurement (4·10⁵ steps at the default dt = 2.5e-4).
const T: f64 = 100.0;

fn main() {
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
            full: FullOptions {
                joints,
                gyro,
                ..FullOptions::default()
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
