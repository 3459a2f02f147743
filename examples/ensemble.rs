//! A capture ensemble: 2000 starts in the disc of radius δ = 0.05 around the body's initial
//! point (scrambled Sobol points in 16 replicas, the library's default), integrated by the
//! batched RK4 engine at the body file's ε, and the fractions captured into D2 and D3 with
//! their 95% intervals (Student-t over the replicas) against the theory's P₁,₂ and P₁,₃ at the
//! initial point and averaged over the disc's starts, printed as `overturn capture` prints them.
//!
//! Run from the repository root (the body path is relative to it):
//! `cargo run --example ensemble`
use overturn::ensemble::{measure, Engine, EnsembleOptions};
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let body = overturn::body::load(Path::new("bodies/rotor_case1.toml"))?;
    let opts = EnsembleOptions::default()
        .with_samples(2000)?
        .with_engine(Engine::Batch);
    let (_samples, s) = measure(&body, &opts, &|_done| {})?;
    println!(
        "body {}, engine {}, {} failed",
        s.body, s.engine, s.n_failed
    );
    println!("{s}");
    println!("interval: {} over {} starts", s.interval, s.n);
    Ok(())
}
