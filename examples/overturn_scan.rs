//! Overturn time statistics on a shipped body over several ε (figures for the notes):
//! `cargo run --example overturn_scan -- bodies/symmetric.toml 400 0.05 4e-3 2e-3 1e-3`
use overturn::experiment::overturn_times;
use overturn::reduced::{Composition, Integrator};
use std::path::Path;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let body = overturn::body::load(Path::new(&args[1])).unwrap();
    let n: usize = args[2].parse().unwrap();
    let delta: f64 = args[3].parse().unwrap();
    for e in &args[4..] {
        let eps: f64 = e.parse().unwrap();
        let clock = std::time::Instant::now();
        let integ = Integrator::Fixed {
            dt: 0.02,
            scheme: Composition::Yoshida4,
        };
        let (samples, s) = overturn_times(&body, eps, n, delta, 1, integ).unwrap();
        let d2 = samples
            .iter()
            .filter(|s| s.into == overturn::theory::Domain::D2)
            .count();
        println!(
            "eps {eps:e}: n {} mean offset {:.4e} = {:.2} eps, sd {:.2} eps, se {:.2} eps; into D2 {d2}; {:.1} s",
            s.n, s.mean_offset, s.mean_offset / eps, s.sd_offset / eps, s.se_offset / eps,
            clock.elapsed().as_secs_f64()
        );
    }
}
