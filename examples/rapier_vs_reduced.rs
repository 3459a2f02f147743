//! The rapier model against the reduced Liouville model from the same state: both run for
//! t = 20 (τ = εt = 0.02, well before the crossing) and are compared sample by sample; prints
//! the verdict and the largest relative difference |ΔG|/|G|.
//!
//! Run from the repository root (the body path is relative to it):
//! `cargo run --example rapier_vs_reduced`
use overturn::runs::compare::compare_body;
use overturn::runs::RapierRun;
use std::path::Path;

/// End time of both runs: 2% of the body's horizon K/ε = 1000 (0.3 s here; the whole horizon
/// takes about 50 times longer).
const T_END: f64 = 20.0;

/// Sample intervals over [0, T_END] (the rows include t = 0).
const SAMPLES: usize = 200;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let body = overturn::body::load(Path::new("bodies/symmetric.toml"))?;
    let run = RapierRun::default().with_t_end(T_END)?.with_rows(SAMPLES)?;
    let (rows, s) = compare_body(&body, &run, false)?;
    println!(
        "body {}, ε = {}, rapier dt = {:e}, t_end = {}, {} samples",
        s.body,
        s.epsilon,
        s.dt,
        s.t_end,
        rows.len()
    );
    println!("{}", s.verdict);
    println!(
        "largest |ΔG|/|G| = {:.3e}, rapier world angular momentum drift = {:.3e}",
        s.max_diff, s.full_max_lw_drift
    );
    Ok(())
}
