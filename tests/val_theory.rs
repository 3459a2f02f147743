//! Adiabatic predictions against independent evaluations: Θ against a finite difference of S
//! and against the paper's printed formula (Sect. 4.2); τ* against its defining equation
//! S(τ*) = 2πI₀; the shipped bodies against the regime each was designed for.

use overturn::body::{load, parse};
use overturn::mass_geometry::MassModel;
use overturn::rigid_body::Domain;
use overturn::runs::predict::predict_body;
use overturn::theory::adiabatic::{predict, theta};
use overturn::theory::capture::Case;
use std::f64::consts::PI;
use std::path::Path;

mod common;
use common::shipped_bodies;

/// Step of the central difference of S(τ): balances h² S‴/6 (S‴ = O(1) on most shipped bodies,
/// 3e2 on the wobble, whose S oscillates with period 0.25: ~5e-8 at most) against round-off
/// ε_mach·S/h (~4e-11).
const FD_STEP: f64 = 1e-5;

/// Relative tolerance for Θ against the finite difference, of Θ's scale on the body: 7× the
/// largest truncation above (the wobble's, relative to its Θ scale 0.34), 10³× the others'.
const FD_REL_TOL: f64 = 1e-6;

/// The paper's formula and ours are algebraically equal; in f64 they differ by round-off of
/// differences like 1/A − 1/B (a few hundred ulps at worst for the shipped moments).
const PAPER_FORMULA_REL_TOL: f64 = 1e-12;

/// P₂ + P₃ = 1 up to the rounding of one subtraction.
const PROB_SUM_TOL: f64 = 2.0 * f64::EPSILON;

/// |S(τ*) − 2πI₀| after bisection to a few ulps of τ: Θ·(few ulps) plus round-off of S.
const ROOT_REL_TOL: f64 = 1e-13;

/// The paper's expression for Θ (Sect. 4.2), transcribed as printed.
fn theta_paper(a: f64, b: f64, c: f64, da: f64, db: f64, dc: f64, g: f64) -> f64 {
    let (ia, ib, ic) = (1.0 / a, 1.0 / b, 1.0 / c);
    let (ra, rb, rc) = (da / (a * a), db / (b * b), dc / (c * c));
    let num = (ra - rb) * (ia - ic) - (ia - ib) * (ra - rc);
    let den = (ia - ic) * ((ib - ic) * (ia - ib)).sqrt();
    g * num / den
}

#[test]
fn val_theta_against_finite_difference_of_s_and_paper_formula() {
    for path in shipped_bodies() {
        let body = load(&path).unwrap();
        let model = MassModel::new(&body).unwrap();
        let g = body.spec.experiment.g_norm;
        let k = model.horizon();
        // Θ's scale over the body (where S turns, Θ itself passes through 0).
        let scale = (1..10)
            .map(|i| {
                let s = model.sample(k * i as f64 / 10.0).unwrap();
                theta(&s.moments, &s.d_moments, g).abs()
            })
            .fold(0.0, f64::max);
        for i in 1..10 {
            // Off the round τ at which profiles start and end (a C² ramp's third derivative
            // jumps there, and the central difference's truncation with it).
            let tau = k * (i as f64 + 0.037) / 10.0;
            let s = model.sample(tau).unwrap();
            let th = theta(&s.moments, &s.d_moments, g);
            let sp = model.sample(tau + FD_STEP).unwrap().moments.area_s(g);
            let sm = model.sample(tau - FD_STEP).unwrap().moments.area_s(g);
            let fd = 0.5 * (sp - sm) / (2.0 * FD_STEP);
            assert!(
                (th - fd).abs() <= FD_REL_TOL * scale,
                "{}: τ = {tau}: Θ = {th:e}, finite difference {fd:e}",
                path.display()
            );
            let m = s.moments;
            let d = s.d_moments;
            let paper = theta_paper(m.a, m.b, m.c, d.x, d.y, d.z, g);
            assert!(
                (th - paper).abs() <= PAPER_FORMULA_REL_TOL * scale,
                "{}: τ = {tau}: Θ = {th:.17e}, paper's formula {paper:.17e}",
                path.display()
            );
        }
    }
}

#[test]
fn val_tau_star_solves_its_equation() {
    for path in shipped_bodies() {
        let body = load(&path).unwrap();
        let model = MassModel::new(&body).unwrap();
        let g0 = body.initial_g();
        let pred = predict(&model, &g0).unwrap();
        let c = pred
            .crossing
            .unwrap_or_else(|| panic!("{}: shipped bodies cross in [0, K]", path.display()));
        let s = model.sample(c.tau_star).unwrap().moments.area_s(g0.norm());
        let target = 2.0 * PI * pred.i0;
        assert!(
            (s - target).abs() <= ROOT_REL_TOL * target,
            "{}: S(τ*) = {s:.17e}, 2πI0 = {target:.17e}",
            path.display()
        );
        // The root closest to 0: S − 2πI0 keeps its sign at τ = 0 on [0, τ*) (negative for a
        // start above the separatrix, positive for one in D2 or D3).
        let below = pred.start.above_separatrix();
        for i in 0..100 {
            let tau = c.tau_star * i as f64 / 100.0;
            let si = model.sample(tau).unwrap().moments.area_s(g0.norm());
            assert_eq!(
                si < target,
                below,
                "{}: S − 2πI0 changes sign before τ* at τ = {tau}",
                path.display()
            );
        }
        assert!(c.tau_star > 0.0 && c.tau_star < pred.horizon);
        // The start's domain is the one that shrinks onto it (docs/crossings.md, C6).
        assert!(
            overturn::theory::passage::must_leave(pred.start, c.theta),
            "{}: Θ* = {} from {}",
            path.display(),
            c.theta,
            pred.start
        );
    }
}

/// Shipped bodies: each was designed for one regime; the prediction must land in it.
#[test]
fn val_shipped_bodies_land_in_their_design_regime() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies");
    let expect = [
        ("symmetric.toml", Case::I),
        ("rotor_case1.toml", Case::I),
        ("rotor_case2.toml", Case::II { k: 1 }),
        ("rotor_case2_even.toml", Case::II { k: 2 }),
        ("rotor_case2_k3.toml", Case::II { k: 3 }),
        ("abstract_linear.toml", Case::I),
    ];
    for (file, case) in expect {
        let body = load(&dir.join(file)).unwrap();
        let run = predict_body(&body).unwrap();
        let c = run.prediction.crossing.unwrap();
        let cap = c.capture.unwrap();
        assert_eq!(run.prediction.start, Domain::D1, "{file}");
        assert_eq!(cap.case, case, "{file}: 2ρ*/Θ* = {}", 2.0 * c.rho / c.theta);
        assert!((cap.into_d2 + cap.into_d3 - 1.0).abs() <= PROB_SUM_TOL);
        if file == "symmetric.toml" {
            // Radial motion through the centre of mass: no internal momentum, ρ = 0 exactly.
            assert_eq!(c.rho, 0.0);
            assert_eq!(cap.into_d2, 0.5);
        } else {
            assert!(c.rho > 0.0, "{file}: the rotor favours D2");
        }
    }
}

/// The shipped bodies are designed with dS/dτ > 0 on all of [0, K] (the paper's assumption),
/// but for the link bodies (S grows at their crossing), out_and_back, whose S rises until τ = 1/2 and falls after (docs/crossings.md, C15),
/// its lopsided variant (the same, turning earlier), and inward and inward_case2, whose S falls
/// throughout.
#[test]
fn shipped_bodies_have_growing_s_throughout_but_out_and_back_and_inward() {
    for path in shipped_bodies() {
        let body = load(&path).unwrap();
        let model = MassModel::new(&body).unwrap();
        let g = body.spec.experiment.g_norm;
        let rows = overturn::theory::adiabatic::slow_table(&model, g, 1000).unwrap();
        if body.name.starts_with("out_and_back") {
            let turns: Vec<f64> = rows
                .windows(2)
                .filter(|w| (w[0].theta > 0.0) != (w[1].theta > 0.0))
                .map(|w| w[1].tau)
                .collect();
            assert_eq!(turns.len(), 1, "{}: {turns:?}", body.name);
            assert!(rows[0].theta > 0.0);
            if body.name == "out_and_back" {
                // Located to the table's spacing K/1000 (twice, for the rounding at τ = 1/2).
                assert!((turns[0] - 0.5).abs() <= 2e-3, "S turns at {}", turns[0]);
            }
            continue;
        }
        if body.name.starts_with("inward") {
            let max = rows
                .iter()
                .map(|r| r.theta)
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(max < 0.0, "{}: Θ ≤ {max} on [0, K]", body.name);
            continue;
        }
        if body.name == "planet" {
            // The load rests until τ = 0.05 (Θ = 0), then B grows towards A and the domain
            // about the largest axis shrinks: Θ ≤ 0 throughout, < 0 at the crossing.
            // A table's spline at a piece's first row errs by O(h³·I‴) in I′ (the ramp's
            // third derivative jumps at its start, a break): Θ = 2.2e-8 there, measured, against
            // |Θ| up to 2.55; 1e-7 of the largest |Θ| bounds that interpolation error.
            const TABLE_THETA_NOISE: f64 = 1e-7;
            let big = rows.iter().map(|r| r.theta.abs()).fold(0.0, f64::max);
            let top = rows
                .iter()
                .map(|r| r.theta)
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(
                top <= TABLE_THETA_NOISE * big,
                "planet: Θ up to {top} against |Θ| ≤ {big}"
            );
            let p = overturn::theory::adiabatic::predict(&model, &body.initial_g()).unwrap();
            assert!(p.crossing.expect("a crossing inside the horizon").theta < 0.0);
            continue;
        }
        // The links in TOML and the same bodies from their URDF and MJCF models.
        if ["panels", "arm", "wobble", "satellite_urdf", "arm_mjcf"].contains(&body.name.as_str()) {
            // Links that rest before τ = 0.1 (Θ = 0 there) and then move: the panels' S dips
            // while they pass the base's corners, the wobble's oscillates with the wobble, the
            // arm's never falls. What the theory needs is S growing at the crossing.
            let p = overturn::theory::adiabatic::predict(&model, &body.initial_g()).unwrap();
            let c = p.crossing.expect("a crossing inside the horizon");
            assert!(c.theta > 0.0, "{}: Θ* = {}", body.name, c.theta);
            if body.name != "wobble" {
                assert!(rows
                    .iter()
                    .take_while(|r| r.tau < 0.1)
                    .all(|r| r.theta == 0.0));
            }
            if body.name.starts_with("arm") {
                assert!(rows.iter().all(|r| r.theta >= 0.0));
            }
            continue;
        }
        let min = rows.iter().map(|r| r.theta).fold(f64::INFINITY, f64::min);
        assert!(min > 0.0, "{}: Θ ≥ {min} on [0, K]", path.display());
    }
}

#[test]
fn val_no_crossing_is_reported_not_invented() {
    // A start far from the separatrix, close to the rotation about z: S never reaches 2πI0.
    let text = r#"
        [abstract]
        a = { kind = "linear", value = 3.0, rate = 0.2 }
        b = { kind = "constant", value = 2.0 }
        c = { kind = "linear", value = 1.0, rate = 0.3 }
        f = [ { kind = "constant", value = 0.0 }, { kind = "constant", value = 0.0 }, { kind = "constant", value = 0.0 } ]
        [experiment]
        epsilon = 1e-3
        g_norm = 1.0
        horizon = 1.0
        initial = { l = 1.0, L = 0.95 }
    "#;
    let body = parse(text, Path::new("far.toml")).unwrap();
    let run = predict_body(&body).unwrap();
    assert!(run.prediction.crossing.is_none());
    assert!(run.summary.tau_star.is_none());
    assert!(run.prediction.i0 > run.slow.last().unwrap().s / (2.0 * PI));
}

/// The ensemble predictor (S tabulated once, Illinois refinement) against `predict` (bisection)
/// for starts across a disc: the same domain, and τ* within 1e-12 (both stop at the rounding of
/// S; measured ≤ 2e-15), Θ*, ρ* and P₁,₂ accordingly.
const PREDICTOR_TOL: f64 = 1e-12;

#[test]
fn cross_ensemble_predictor_matches_predict() {
    use overturn::theory::adiabatic::{predict, Predictor};
    for name in [
        "rotor_case1.toml",
        "rotor_case2_even.toml",
        "symmetric.toml",
    ] {
        let body = common::shipped(name);
        let model = overturn::mass_geometry::MassModel::new(&body).unwrap();
        let g_m = body.initial_g();
        let m = overturn::rigid_body::Deprit::from_components(&g_m);
        let p = Predictor::new(&model, g_m.norm()).unwrap();
        let mut worst = 0.0f64;
        for i in 0..20 {
            let (l, big_l) = overturn::ensemble::starts::in_disc(3, i, m.l, m.big_l, 0.05);
            let g0 = overturn::rigid_body::Deprit { l, big_l }.to_components(g_m.norm());
            let (a, b) = (predict(&model, &g0).unwrap(), p.predict(&g0).unwrap());
            assert_eq!(a.start, b.start);
            let (ca, cb) = (a.crossing.unwrap(), b.crossing.unwrap());
            worst = worst.max((ca.tau_star - cb.tau_star).abs());
            let pa = ca.capture.unwrap().into_d2;
            let pb = cb.capture.unwrap().into_d2;
            assert!((pa - pb).abs() <= 1e-9, "{name}: P {pa} vs {pb}");
        }
        eprintln!("{name}: max |Δτ*| predictor vs predict = {worst:.2e}");
        assert!(worst <= PREDICTOR_TOL, "{name}: {worst:e}");
    }
}
