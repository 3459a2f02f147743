//! A capture ensemble: 2000 starts in the disc of radius δ = 0.05 around the body's initial
//! point, integrated by the batched RK4 engine at the body file's ε, and the fraction captured
//! into D2 with its 95% Wilson interval against the theory's P₁,₂ (at the initial point, and
//! averaged over the disc's starts).
//!
//! Run from the repository root (the body path is relative to it):
//! `cargo run --example ensemble`
use overturn::ensemble::{ensemble, Engine, EnsembleOptions};
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let body = overturn::body::load(Path::new("bodies/rotor_case1.toml"))?;
    let opts = EnsembleOptions::default()
        .with_samples(2000)?
        .with_engine(Engine::Batch);
    let (_samples, s) = ensemble(&body, &opts, &|_done| {})?;
    println!(
        "body {}, engine {}, ε = {}, N = {} ({} failed), Case {} (2ρ*/Θ* = {:.4})",
        s.body, s.engine, s.epsilon, s.n, s.n_failed, s.case, s.two_rho_over_theta
    );
    println!(
        "P12 measured {:.4} [{:.4}, {:.4}] (95% Wilson)",
        s.p12_measured, s.p12_lo, s.p12_hi
    );
    println!(
        "P12 predicted at M {:.4} (z = {:+.2}), over the disc {:.4} (z = {:+.2})",
        s.p12_predicted, s.p12_z, s.p12_predicted_disc, s.p12_z_disc
    );
    println!(
        "P13 measured {:.4} [{:.4}, {:.4}], predicted {:.4}",
        s.p13_measured, s.p13_lo, s.p13_hi, s.p13_predicted
    );
    Ok(())
}
