//! Itineraries beyond the paper against Monte Carlo (docs/crossings.md): the single reverse
//! crossing of a start in D2 that must leave (inward, (C9)), and of one in D3; a start in D4
//! (the paper's closing remark); the number of domain changes and
//! the crossing times of two crossings (out_and_back, (C15)), and the tables' independence
//! from the thread count.
//!
//! Measured with `overturn itinerary bodies/B.toml --eps E --samples 16384` (Sobol starts in
//! 16 replicas, δ = 0.05, seed 1; results/itinerary, README there): the departure of the
//! measured fraction from the disc's prediction, and of the mean crossing time from τ*.
//!
//! | body, quantity                     | ε = 2e-3           | 1e-3               | 5e-4               | 2.5e-4             |
//! | inward, final D4 (pred. 0.6184)    | −0.0086 ± 0.0023   | −0.0029 ± 0.0030   | +0.0050 ± 0.0032   | +0.0056 ± 0.0038   |
//! | inward, τ offset / ε               | −0.11 ± 0.04       | −0.09 ± 0.08       | −0.05 ± 0.11       | −0.03 ± 0.08       |
//!
//! The single reverse crossing has converged at 1e-3 to within its noise (z = −1.0, +1.6,
//! +1.5 at 1e-3, 5e-4, 2.5e-4). The two crossings of out_and_back have not converged to the
//! product of (C9) at any ε reached (docs/crossings.md, § Correlated crossings): only their
//! marginals and their structure are tested here.

use overturn::ensemble::per_start::itinerary::{find, itinerary_ensemble, ItineraryRun};
use overturn::ensemble::{Engine, EnsembleOptions, Sampling};

mod common;

/// 1.5 times the 95% two-sided normal quantile. The z-scores of Sobol fractions follow
/// Student's t on 15 degrees of freedom (16 replicas), which leaves this band with probability
/// ≈ 1e-2 per check for a correct prediction; the checks here are a handful.
const Z: f64 = 2.94;

/// Sums and products of O(1) probabilities: a few ulps.
const PROB_TOL: f64 = 1e-12;

/// The inward body's measured departure at ε = 1e-3 bounded by its value plus one standard
/// error: |−0.0029| + 0.0030 (table above).
const INWARD_DEPARTURE_1E3: f64 = 0.006;

/// The bound on the inward body's mean crossing-time offset at 1e-3, in units of ε: the
/// measured |−0.09| plus two of its standard errors (0.08).
const INWARD_OFFSET_1E3: f64 = 0.25;

/// The first crossing of out_and_back into D2 at δ = 0.05: measured 0.6368 ± 0.0016 against
/// the disc's 0.6204 at ε = 1e-3 (N = 16384; −0.010 at 5e-4, −0.001 at 2.5e-4: the finite-ε
/// departure of a Case I crossing); bounded by that plus two standard errors.
const OUT_AND_BACK_FIRST_DEPARTURE_1E3: f64 = 0.020;

fn run(body: &str, eps: f64, samples: usize, seed: u64) -> ItineraryRun {
    let b = common::shipped(&format!("{body}.toml"));
    let opts = EnsembleOptions::default()
        .with_samples(samples)
        .unwrap()
        .with_seed(seed)
        .with_engine(Engine::Batch)
        .with_sampling(Sampling::sobol(16).unwrap());
    let opts = EnsembleOptions {
        eps: Some(eps),
        ..opts
    };
    itinerary_ensemble(&b, &opts, &|_| {}).unwrap()
}

#[test]
fn a_start_in_d2_that_must_leave_goes_to_d4_and_d1_as_c9_says() {
    // Seed 7, not the measurement's seed 1: other starts of the same disc.
    let r = run("inward", 1e-3, 4096, 7);
    assert_eq!(r.at_m.roots.len(), 1);
    assert!(r.at_m.roots[0].theta < 0.0, "S falls at the crossing");
    let d4 = find(&r.rows, "final", "D4").unwrap();
    assert!(d4.n_failed == 0 && d4.n == 4096);
    // (C9): D4 with f(2ρ*/|Θ*|), f the paper's P₁,₂; at M 0.6084.
    let f = overturn::theory::capture::probabilities(
        -r.at_m.roots[0].theta,
        r.at_m.roots[0].rho,
        overturn::rigid_body::Domain::D1,
    )
    .unwrap()
    .into_d2;
    assert!((d4.predicted - f).abs() < 1e-12);
    let tol = Z * d4.se + INWARD_DEPARTURE_1E3;
    assert!(
        (d4.measured - d4.predicted_disc).abs() <= tol,
        "final D4 {} ± {} against the disc's {} (tolerance {tol})",
        d4.measured,
        d4.se,
        d4.predicted_disc
    );
    // Every start changes domain once, and only into D1 or D4.
    assert_eq!(find(&r.rows, "transitions", "1").unwrap().measured, 1.0);
    let d1 = find(&r.rows, "final", "D1").unwrap();
    assert!((d1.measured + d4.measured - 1.0).abs() < 1e-12);
    // The crossing at each start's own τ*, to O(ε).
    let o = &r.offsets[0];
    assert_eq!(o.crossing, "first");
    assert!(
        o.mean_offset.abs() <= Z * o.se + INWARD_OFFSET_1E3,
        "mean offset {} ε ± {} ε",
        o.mean_offset,
        o.se
    );
}

#[test]
fn out_and_back_crosses_twice_at_both_roots() {
    let r = run("out_and_back", 1e-3, 2048, 7);
    assert_eq!(r.at_m.roots.len(), 2);
    // Two domain changes for every start (C15: one per root, both of Case I).
    let two = find(&r.rows, "transitions", "2").unwrap();
    assert_eq!(two.measured, 1.0);
    assert!((two.predicted - 1.0).abs() < PROB_TOL, "{two:?}");
    // The first crossing's marginal: the paper's P₁,₂ over the disc.
    let first = find(&r.rows, "first", "D2").unwrap();
    assert!(
        (first.measured - first.predicted_disc).abs()
            <= Z * first.se + OUT_AND_BACK_FIRST_DEPARTURE_1E3,
        "first into D2: {} ± {} against {}",
        first.measured,
        first.se,
        first.predicted_disc
    );
    // Both crossings at the starts' own roots: the mean offsets are a few ε (measured +2.7 ε
    // and −3.1 ε at 1e-3), against roots 0.58 apart in τ, i.e. 580 ε.
    assert_eq!(r.offsets.len(), 2);
    for o in &r.offsets {
        assert!(o.mean_offset.abs() < 10.0, "{o:?}");
        assert!(o.sd < 30.0, "{o:?}");
    }
    // No start ends in D2 or D3: both roots were crossed.
    for d in ["D2", "D3"] {
        assert!(find(&r.rows, "final", d).is_none_or(|x| x.measured == 0.0));
    }
}

#[test]
fn itinerary_tables_do_not_depend_on_the_thread_count() {
    let go = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| run("out_and_back", 2e-3, 300, 3))
    };
    let (a, b) = (go(1), go(2));
    assert_eq!(a.rows, b.rows);
    assert_eq!(a.offsets, b.offsets);
}

/// The product rule of (C15) for two crossings holds for the ε-average, not at each ε: the
/// phase at the second crossing is, for the whole disc, a function of the phase at the first
/// and of ε (docs/crossings.md, § Correlated crossings), so the final fractions swing with ε
/// about the product (measured sd 0.15 over 21 values of ε in [8e-4, 1.2e-3], N = 1024 each,
/// against a binomial 0.016), which their mean meets (0.4727 ± 0.033 against 0.4710).
///
/// A check of the two properties, not a precise measurement (that is
/// results/itinerary/out_and_back_eps_scan: 0.478 ± 0.021). The 21 values are not independent
/// draws: they sample the phase N̄/ε mod 1, whose period in ε (about 0.5% here) is shorter than
/// their spacing of 2%, so they fall at pseudo-random phases, and their spread over √21 stands
/// for the error of the mean; the band is then about ±0.1.
#[test]
fn two_crossings_compose_by_the_product_rule_on_average_over_eps() {
    const VALUES: i32 = 21;
    let mut finals = overturn::ensemble::MeanSpread::default();
    let mut predicted = 0.0;
    let mut binomial_sd: f64 = 0.0;
    for i in 0..VALUES {
        let eps = 8e-4 * 1.5f64.powf(f64::from(i) / f64::from(VALUES - 1));
        let r = run("out_and_back", eps, 256, 11);
        let d1 = find(&r.rows, "final", "D1").unwrap();
        finals.push(d1.measured);
        predicted = d1.predicted_disc;
        // The largest binomial sd of one ensemble (random starts' noise: Sobol's is smaller).
        binomial_sd = binomial_sd.max((d1.measured * (1.0 - d1.measured) / d1.n as f64).sqrt());
    }
    // The swing: far beyond the sampling noise of one ensemble.
    assert!(
        finals.sd() > 3.0 * binomial_sd,
        "sd over ε {} against a binomial {binomial_sd}",
        finals.sd()
    );
    // The mean over ε: the product of (C9) at the two roots, averaged over the disc.
    assert!(
        (finals.mean() - predicted).abs() <= Z * finals.se(),
        "mean final D1 over ε {} ± {} against {predicted}",
        finals.mean(),
        finals.se()
    );
}

/// The shipped body `name` with its initial point moved to `initial` (a TOML inline table).
fn moved(name: &str, initial: &str) -> overturn::body::Body {
    let path = common::bodies_dir().join(format!("{name}.toml"));
    let text = std::fs::read_to_string(&path).unwrap();
    let line = text
        .lines()
        .find(|l| l.starts_with("initial = "))
        .unwrap()
        .to_owned();
    overturn::body::parse(&text.replace(&line, &format!("initial = {initial}")), &path).unwrap()
}

/// The two other starts of (C9), D3 with S falling (inward's start turned by π in l: into D1
/// with f) and D4 with S growing (rotor_case1's start with L → −L: into D3 with f, the paper's
/// closing remark). Measured at ε = 1e-3 with N = 16384: D3 → D1 0.6210 ± 0.0029 against the
/// disc's 0.6184, D4 → D3 0.7466 ± 0.0018 against 0.7479: within the bound of the D2 start.
#[test]
fn starts_in_d3_and_d4_go_where_c9_sends_them() {
    for (body, initial, from, into) in [
        (
            "inward",
            "{ l = 4.71238898038469, L = 0.83 }",
            overturn::rigid_body::Domain::D3,
            "D1",
        ),
        (
            "rotor_case1",
            "{ l = 3.141592653589793, L = -0.2 }",
            overturn::rigid_body::Domain::D4,
            "D3",
        ),
    ] {
        let b = moved(body, initial);
        let opts = EnsembleOptions {
            eps: Some(1e-3),
            ..EnsembleOptions::default()
                .with_samples(4096)
                .unwrap()
                .with_seed(7)
                .with_engine(Engine::Batch)
                .with_sampling(Sampling::sobol(16).unwrap())
        };
        let r = itinerary_ensemble(&b, &opts, &|_| {}).unwrap();
        assert_eq!(r.at_m.start, from, "{body}");
        let root = r.at_m.roots[0];
        let f = overturn::theory::capture::probabilities(
            root.theta.abs(),
            root.rho,
            overturn::rigid_body::Domain::D1,
        )
        .unwrap()
        .into_d2;
        let row = find(&r.rows, "final", into).unwrap();
        assert!((row.predicted - f).abs() < 1e-12, "{body}: {row:?}");
        let tol = Z * row.se + INWARD_DEPARTURE_1E3;
        assert!(
            (row.measured - row.predicted_disc).abs() <= tol,
            "{body} from {from}: into {into} {} ± {} against {} (tolerance {tol})",
            row.measured,
            row.se,
            row.predicted_disc
        );
    }
}

/// A reverse crossing in Case II (inward_case2: 2ρ*/|Θ*| = 1.50 at M): one domain change into D4
/// or three into D1 (C12–C14), with the disc's spread of 2ρ/|Θ| (the starts' own τ*) taking a
/// few starts past 3, to five changes. Measured at ε = 1e-3, N = 16384: one change 0.6840 ±
/// 0.0029 against the disc's 0.6818, three 0.3102 ± 0.0029 against 0.3135, five 0.0058 against
/// 0.0047; the bound of the D2 start holds.
#[test]
fn a_reverse_crossing_in_case_ii_changes_domain_one_or_three_times() {
    let r = run("inward_case2", 1e-3, 4096, 7);
    assert_eq!(r.at_m.start, overturn::rigid_body::Domain::D2);
    for (n, into) in [("1", "D4"), ("3", "D1")] {
        let row = find(&r.rows, "transitions", n).unwrap();
        let tol = Z * row.se + INWARD_DEPARTURE_1E3;
        assert!(
            (row.measured - row.predicted_disc).abs() <= tol,
            "{n} changes: {} ± {} against {} (tolerance {tol})",
            row.measured,
            row.se,
            row.predicted_disc
        );
        // At M: (C9) with f((2k + 1) − x̄)/2 for k = 1 into D4, the rest into D1.
        let fin = find(&r.rows, "final", into).unwrap();
        assert!(
            (fin.predicted - row.predicted).abs() < PROB_TOL,
            "{n}: {row:?}"
        );
    }
}
