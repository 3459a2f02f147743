//! Capture statistics against the paper's probabilities: a fast Monte Carlo version of the
//! issue's table (the full tables come from `overturn capture`, see README), the independence of
//! the results from the thread count, and the spin scaling used by the ρ sweep.

use overturn::ensemble::{ensemble, Engine, EnsembleOptions};
use overturn::geometry::MassModel;

mod common;

fn options(samples: usize, seed: u64) -> EnsembleOptions {
    EnsembleOptions::default()
        .with_samples(samples)
        .unwrap()
        .with_seed(seed)
}

/// Near a kink of the sawtooth (2ρ*/Θ* = 3 here at spin ×6) the disc's starts have their own
/// τ*, Θ*, ρ* on both sides of the kink: the fraction follows the mean of their own predictions
/// (measured with N = 2000 at ε = 5e-4: 0.112 against 0.113 over the disc and 0.027 at M). At
/// N = 400, ε = 2e-3 the disc prediction must hold within Z_MAX while the value at M is off by
/// many standard errors.
#[test]
fn val_capture_near_a_kink_follows_the_disc_prediction() {
    let body = common::shipped("rotor_case1.toml").with_spin_scale(6.0);
    let (_, s) = ensemble(&body, &options(400, 11).with_eps(2e-3).unwrap(), &|_| {}).unwrap();
    eprintln!(
        "rotor_case1 spin ×6, ε = 2e-3, N = 400: D2 {:.4} vs {:.4} at M (z = {:+.2}), {:.4} over the disc (z = {:+.2}); sd of 2ρ*/Θ* {:.3}",
        s.p12_measured, s.p12_predicted, s.p12_z, s.p12_predicted_disc, s.p12_z_disc, s.two_rho_over_theta_sd
    );
    assert!(
        s.p12_z_disc.abs() <= Z_MAX,
        "z over the disc = {}",
        s.p12_z_disc
    );
    assert!(s.p12_z.abs() > Z_MAX, "z at M = {}", s.p12_z);
}

/// The measured fraction may differ from the formula by its binomial noise, √(P(1 − P)/N), and
/// by the finite-ε correction of the theory. At N = 400, 4 standard errors (a false failure at
/// 6e-5 for an unbiased estimate) are 0.087 (Case I) to 0.1 (ρ = 0); the finite-ε bias at
/// ε = 2e-3 measured with N = 4000 is −0.018 (ρ = 0) and +0.001 (Case I), well inside.
const Z_MAX: f64 = 4.0;

#[test]
fn val_capture_fractions_against_the_formula_fast() {
    for (name, expect_case) in [("symmetric.toml", "I"), ("rotor_case1.toml", "I")] {
        let body = common::shipped(name);
        let (samples, s) =
            ensemble(&body, &options(400, 7).with_eps(2e-3).unwrap(), &|_| {}).unwrap();
        eprintln!(
            "{name}, ε = 2e-3, N = 400: D2 {:.4} [{:.4}, {:.4}] vs P₁,₂ {:.4} (z = {:+.2}); D3 {:.4} vs {:.4}",
            s.p12_measured, s.p12_lo, s.p12_hi, s.p12_predicted, s.p12_z, s.p13_measured, s.p13_predicted
        );
        assert_eq!(s.case, expect_case);
        assert_eq!(samples.len(), 400);
        assert!(s.p12_z.abs() <= Z_MAX, "{name}: z = {}", s.p12_z);
        assert!(
            s.p12_z_disc.abs() <= Z_MAX,
            "{name}: z over the disc = {}",
            s.p12_z_disc
        );
        // Every start crossed and ended in D2 or D3: the two fractions are complementary.
        assert_eq!(s.n_other, 0, "{name}");
        assert!((s.p12_measured + s.p13_measured - 1.0).abs() < 1e-12);
        // The interval holds the estimate.
        assert!(s.p12_lo <= s.p12_measured && s.p12_measured <= s.p12_hi);
    }
}

#[test]
fn capture_samples_do_not_depend_on_the_thread_count() {
    let body = common::shipped("rotor_case2.toml");
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| ensemble(&body, &options(48, 3).with_eps(4e-3).unwrap(), &|_| {}).unwrap())
    };
    let (a, sa) = run(1);
    let (b, sb) = run(2);
    assert_eq!(a, b, "samples differ between 1 and 2 threads");
    assert_eq!(sa.p12_measured.to_bits(), sb.p12_measured.to_bits());
}

/// f = Λ⁻¹Rᵀh − w with h linear in the rotors' spin rates and w (the turning of the principal
/// frame) independent of them: f at spin scales 0, 1, 2 lies on a line, to rounding of |f|.
const LINEARITY_TOL: f64 = 1e-12;

#[test]
fn spin_scale_acts_linearly_on_f() {
    let body = common::shipped("rotor_case1.toml");
    let f_at = |k: f64| {
        let m = MassModel::new(&body.with_spin_scale(k)).unwrap();
        (0..=10)
            .map(|i| m.sample(0.1 * i as f64).unwrap().f)
            .collect::<Vec<_>>()
    };
    let (f0, f1, f2) = (f_at(0.0), f_at(1.0), f_at(2.0));
    for i in 0..f0.len() {
        let second = f2[i] - 2.0 * f1[i] + f0[i];
        assert!(
            second.norm() <= LINEARITY_TOL * (1.0 + f2[i].norm()),
            "τ index {i}: {second:?}"
        );
    }
    // And the spin does enter: ρ* grows with it.
    assert!((f1[5] - f0[5]).norm() > 1e-3);
}

/// The streamed ensemble (no samples kept) gives the same summary, bit for bit, across chunk
/// boundaries (N > CHUNK), and the batched engine the same outcomes as the one-at-a-time one on
/// the first starts.
#[test]
fn streamed_and_batched_ensembles_agree() {
    use overturn::ensemble::{ensemble_streaming, CHUNK};
    let body = common::shipped("rotor_case1.toml");
    let mut opts = options(CHUNK + 100, 5);
    opts.engine = Engine::Batch;
    let (samples, kept) = ensemble(&body, &opts.with_eps(4e-3).unwrap(), &|_| {}).unwrap();
    let mut chunks = 0;
    let streamed = ensemble_streaming(
        &body,
        &opts.with_eps(4e-3).unwrap(),
        &[],
        &|_| {},
        &mut |_| chunks += 1,
    )
    .unwrap();
    assert_eq!(chunks, 2);
    assert_eq!(format!("{kept:?}"), format!("{streamed:?}"));
    // Resumed after the first chunk: the same summary, and only the rest recomputed.
    let mut rest = Vec::new();
    let resumed = ensemble_streaming(
        &body,
        &opts.with_eps(4e-3).unwrap(),
        &samples[..CHUNK],
        &|_| {},
        &mut |c| rest.extend_from_slice(c),
    )
    .unwrap();
    assert_eq!(format!("{kept:?}"), format!("{resumed:?}"));
    assert_eq!(rest, samples[CHUNK..].to_vec());
    // Earlier samples that are not whole chunks are refused.
    assert!(ensemble_streaming(
        &body,
        &opts.with_eps(4e-3).unwrap(),
        &samples[..10],
        &|_| {},
        &mut |_| {}
    )
    .is_err());
    let mut one = options(64, 5);
    one.engine = Engine::Reduced;
    let (reduced, _) = ensemble(&body, &one.with_eps(4e-3).unwrap(), &|_| {}).unwrap();
    for (a, b) in reduced.iter().zip(&samples) {
        assert_eq!(a.final_domain, b.final_domain, "start {}", a.index);
        assert_eq!(a.transitions, b.transitions, "start {}", a.index);
    }
}
