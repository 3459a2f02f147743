//! Cost of the rapier model (a plain timing harness, `cargo bench --bench full`): steps per
//! second at the default dt and substeps on the shipped multibody bodies, the wall time that
//! 1000 time units take, and the share of our driving and observation code (everything outside
//! rapier's `PhysicsPipeline::step`).

use overturn::body::load;
use overturn::experiment::full_body;
use overturn::full::FullOptions;
use std::path::Path;

/// Simulated time per measurement (10⁵ steps at dt = 1e-3).
const T: f64 = 100.0;

fn main() {
    println!("| body | steps/s | wall for 1000 time units | share outside rapier's step |");
    println!("|---|---|---|---|");
    for name in ["symmetric", "rotor_case1", "rotor_case2_even"] {
        let body = load(&Path::new("bodies").join(format!("{name}.toml"))).expect("body");
        let eps = body.spec.experiment.epsilon;
        let r = full_body(&body, eps, FullOptions::default(), Some(T), 10).expect("run");
        let s = &r.summary;
        let rate = s.steps as f64 / s.wall_seconds;
        println!(
            "| {name} | {rate:.3e} | {:.1} s | {:.1}% |",
            s.wall_seconds * 1000.0 / T,
            100.0 * (s.wall_seconds - s.rapier_seconds) / s.wall_seconds
        );
    }
}
