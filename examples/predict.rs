//! The adiabatic prediction for one body file: the initial action I₀, the crossing time τ*,
//! Θ* and ρ* there, the case of the capture formula and the probabilities P₁,₂ and P₁,₃.
//!
//! Run from the repository root (the body path is relative to it):
//! `cargo run --example predict`
use overturn::experiment::predict_body;
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let body = overturn::body::load(Path::new("bodies/rotor_case1.toml"))?;
    let run = predict_body(&body)?;
    let p = &run.prediction;
    println!(
        "body {} (ε = {}, |G| = {})",
        body.name, body.spec.experiment.epsilon, p.g_norm
    );
    println!("start domain {}, I0 = {:.6}", p.start, p.i0);
    let Some(c) = p.crossing else {
        println!("no separatrix crossing predicted in [0, K = {}]", p.horizon);
        return Ok(());
    };
    println!(
        "tau* = {:.6}, Theta* = {:.6}, rho* = {:.6}",
        c.tau_star, c.theta, c.rho
    );
    match c.capture {
        Some(cap) => {
            let case = match cap.case.k() {
                0 => format!("Case {}", cap.case.label()),
                k => format!("Case {} (k = {k})", cap.case.label()),
            };
            println!("{case}: P12 = {:.6}, P13 = {:.6}", cap.into_d2, cap.into_d3);
        }
        None => println!("the paper gives no capture probabilities for this start"),
    }
    Ok(())
}
