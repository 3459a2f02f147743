//! The batched engine's step (a plain timing harness, `cargo bench --bench steps`; about 20
//! minutes on 2 cores, most of it the DOP853 reference): on rotor_case1 at ε = 5e-4, Sobol
//! starts in 16 replicas, N = 10⁴ and 10⁶: the wall time of the capture estimate at the old
//! default step 2e-2·C/|G| and at today's default (`batch::default_dt`), their ratio, and the
//! starts of each whose final domain is DOP853's (rtol 1e-12) on the same starts. Run it on an
//! otherwise idle machine: the ratios are of wall times. `STEPS_REFERENCE_MAX=N` runs the DOP853
//! reference only up to N starts (its 10⁶ take most of the 40 minutes).

use overturn::body::load;
use overturn::ensemble::capture::measure_streaming;
use overturn::ensemble::{Engine, EnsembleOptions, Sampling};
use overturn::mass_geometry::MassModel;
use overturn::reduced::{batch, rotation_time, SlowTable};
use overturn::rigid_body::Domain;
use std::path::Path;
use std::time::Instant;

/// Final domains of an ensemble, in sample order, and its wall time and fraction in D2.
fn finals(body: &overturn::body::Body, opts: &EnsembleOptions) -> (Vec<Option<Domain>>, f64, f64) {
    let mut out = Vec::with_capacity(opts.samples);
    let clock = Instant::now();
    let s = measure_streaming(body, opts, &[], &|_| {}, &mut |chunk| {
        out.extend(chunk.iter().map(|c| {
            if c.failure.is_some() {
                None
            } else {
                c.final_domain
            }
        }))
    })
    .expect("ensemble");
    (out, clock.elapsed().as_secs_f64(), s.p12_measured)
}

fn main() {
    let body = load(Path::new("bodies/rotor_case1.toml")).expect("body");
    let eps = 5e-4;
    let table = SlowTable::new(&MassModel::new(&body).expect("model")).expect("table");
    let rot = rotation_time(&table, body.spec.experiment.g_norm);
    let old = 2e-2 * rot;
    let new = batch::default_dt(&table, body.spec.experiment.g_norm, eps);
    println!(
        "rotor_case1, ε = {eps:e}, {} threads: old step {old:.5} (2e-2·C/|G|), default {new:.5} ({}·C/|G|)",
        rayon::current_num_threads(),
        batch::default_dt_fraction(eps)
    );
    let reference_max: usize = std::env::var("STEPS_REFERENCE_MAX")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(usize::MAX);
    for n in [10_000usize, 1_000_000] {
        let base = EnsembleOptions::default()
            .with_samples(n)
            .expect("n")
            .with_eps(eps)
            .expect("eps")
            .with_sampling(Sampling::sobol(16).expect("replicas"));
        let (at_old, t_old, p_old) = finals(
            &body,
            &base
                .with_engine(Engine::Batch)
                .with_batch_dt(old)
                .expect("dt"),
        );
        let (at_new, t_new, p_new) = finals(
            &body,
            &base
                .with_engine(Engine::Batch)
                .with_batch_dt(new)
                .expect("dt"),
        );
        println!(
            "N = {n}: old step {t_old:.2} s (P₁,₂ {p_old:.5}), default {t_new:.2} s (P₁,₂ {p_new:.5}): {:.2}× faster",
            t_old / t_new
        );
        if n > reference_max {
            println!("N = {n}: no DOP853 reference (STEPS_REFERENCE_MAX = {reference_max})");
            continue;
        }
        let (reference, t_ref, p_ref) = finals(&body, &base.with_engine(Engine::Reduced));
        let same = |x: &[Option<Domain>]| {
            x.iter()
                .zip(&reference)
                .filter(|(a, b)| a.is_some() && a == b)
                .count()
        };
        let (s_old, s_new) = (same(&at_old), same(&at_new));
        println!(
            "N = {n}: DOP853 {t_ref:.1} s (P₁,₂ {p_ref:.5}); final domain as DOP853's: old step {s_old}/{n} ({:.5}), default {s_new}/{n} ({:.5})",
            s_old as f64 / n as f64,
            s_new as f64 / n as f64
        );
    }
}
