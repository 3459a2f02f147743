//! The adiabatic prediction for one body file: the initial action I₀, the crossing time τ*,
//! Θ* and ρ* there, the case of the capture formula and the probabilities P₁,₂ and P₁,₃,
//! printed as `overturn predict` prints them (the prediction's own `Display`).
//!
//! Run from the repository root (the body path is relative to it):
//! `cargo run --example predict`
use overturn::runs::predict::predict_body;
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let body = overturn::body::load(Path::new("bodies/rotor_case1.toml"))?;
    let run = predict_body(&body)?;
    print!("{run}");
    // The numbers themselves, for a program that uses them.
    if let Some(cap) = run.prediction.crossing.and_then(|c| c.capture) {
        println!("P12 = {:.6}, P13 = {:.6}", cap.into_d2, cap.into_d3);
    }
    Ok(())
}
