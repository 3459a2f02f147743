//! The reduced Liouville model: its two integrators against each other, the slow table
//! against the exact geometry, base-frame against principal-frame integration, adiabatic
//! invariance before the crossing, and measured overturn times against the predicted τ*.

use nalgebra::Vector3;
use overturn::body::parse;
use overturn::ensemble::overturn_times;
use overturn::mass_geometry::{MassModel, MultibodyGeometry};
use overturn::reduced::base_frame::principal_g_via_base_frame;
use overturn::reduced::{
    default_fixed_dt, run, Composition, Integrator, Liouville, RunOptions, SlowTable,
    FIXED_DEFAULT_SCHEME,
};
use overturn::theory::adiabatic::predict;
use std::path::Path;

mod common;
use common::shipped;

const DOP: Integrator = Integrator::Dop853 {
    rtol: 1e-12,
    atol: 1e-12,
};

/// The table's 4-point cubics have error Δτ⁴/24·|∂⁴| with Δτ = K/4096 ≈ 2.4e-4: ~1e-16 for the
/// O(1) derivatives of the shipped profiles; the bound leaves room for round-off in the
/// eigenvalues of the exact geometry (a few ulps of the moments).
const TABLE_REL_TOL: f64 = 1e-13;

/// A body whose profiles change formula inside [0, K]: C¹ ramps (smoothstep, cosine ramp) whose
/// second derivative jumps at τ = 0.3 and 0.7, and a spline spin with interior knots.
const RAMPED: &str = r#"
name = "ramped"
[base]
shape = { kind = "cuboid", half_extents = [0.5, 0.8, 1.0] }
density = 1.0
[[point_mass]]
mass = 0.1
radius = 0.05
path = { kind = "line", offset = [0.05, 0.0, 0.0], direction = [0.0, 1.0, 0.0], s = { kind = "smoothstep", from = 0.3, to = 0.9, start = 0.3, end = 0.7 } }
[[point_mass]]
mass = 0.1
radius = 0.05
path = { kind = "line", offset = [0.0, 0.0, 0.0], direction = [0.0, -1.0, 0.0], s = { kind = "cosine_ramp", from = 0.3, to = 0.8, start = 0.3, end = 0.7 } }
[[rotor]]
mass = 0.2
radius = 0.3
half_length = 0.03
axis = [0.0, 1.0, 0.0]
spin = { kind = "spline", tau = [0.0, 0.25, 0.5, 0.8, 1.0], value = [0.0, 3.0, 8.0, 12.0, 20.0] }
[experiment]
epsilon = 1e-3
g_norm = 1.0
horizon = 1.0
initial = { l = 3.141592653589793, L = 0.2 }
"#;

#[test]
fn val_table_against_exact_geometry() {
    let ramped = parse(RAMPED, Path::new("ramped.toml")).unwrap();
    for (name, body) in [
        ("rotor_case1.toml", shipped("rotor_case1.toml")),
        ("abstract_linear.toml", shipped("abstract_linear.toml")),
        ("ramped", ramped),
    ] {
        let model = MassModel::new(&body).unwrap();
        let table = SlowTable::new(&model).unwrap();
        // Off the nodes (irrational fractions of K), and hugging the breakpoints.
        let mut taus: Vec<f64> = (0..200)
            .map(|i| model.horizon() * ((i as f64 * 0.618_034) % 1.0))
            .collect();
        for b in model.breakpoints() {
            for d in [1e-9, 1e-6, 1e-4, 3e-3] {
                taus.extend([b - d, b + d]);
            }
        }
        for tau in taus {
            let exact = model.sample(tau).unwrap();
            let fr = table.frozen(tau);
            let scale_f = exact.f.norm().max(1.0);
            for (got, want, scale) in [
                (fr.moments.a, exact.moments.a, exact.moments.a),
                (fr.moments.b, exact.moments.b, exact.moments.a),
                (fr.moments.c, exact.moments.c, exact.moments.a),
                (fr.f[0], exact.f.x, scale_f),
                (fr.f[1], exact.f.y, scale_f),
                (fr.f[2], exact.f.z, scale_f),
            ] {
                assert!(
                    (got - want).abs() <= TABLE_REL_TOL * scale,
                    "{name}: τ = {tau}: table {got:e}, exact {want:e}"
                );
            }
        }
    }
}

/// Both integrators follow the same trajectory of rotor_case1 at ε = 1e-3 through its crossing:
/// DOP853 at rtol 1e-12 is the reference; the default splitting (Suzuki 4th order,
/// h ≈ 1.9e-2) reaches ~5e-9 of |G| at τ = 1 against DOP853 at rtol 1e-14
/// (`cargo bench --bench reduced`) and up to ~2e-8 at samples near the crossing, where the
/// separatrix passage amplifies phase errors; the bound allows a factor 50.
const INTEGRATORS_AGREE_G: f64 = 1e-6;

/// Sample times of the two runs are both t_end·i/n, computed alike: equal up to a few ulps.
const SAME_TIME: f64 = 1e-14;

/// DOP853 at rtol 1e-12 keeps |G| to ~4e-12 over 10³ time units (`docs/reduced-model.md`,
/// § Cost and accuracy per trajectory); 250×.
const DOP853_G_DRIFT: f64 = 1e-9;

/// Crossing times agree to the same order, in τ.
const INTEGRATORS_AGREE_TAU: f64 = 1e-6;

#[test]
fn cross_dop853_and_splitting_follow_the_same_trajectory() {
    let body = shipped("rotor_case1.toml");
    let model = MassModel::new(&body).unwrap();
    let eps = 1e-3;
    let lv = Liouville::new(&model, eps).unwrap();
    let g0 = body.initial_g();
    let dt = default_fixed_dt(&lv.table, g0.norm());
    let opts = |integrator: Integrator| RunOptions {
        t_end: model.horizon() / eps,
        rows: Some(200),
        stop_at_first_crossing: false,
        integrator,
    };
    let b = run(
        &lv,
        &g0,
        &opts(Integrator::Fixed {
            dt,
            scheme: FIXED_DEFAULT_SCHEME,
        }),
    )
    .unwrap();
    let a = run(&lv, &g0, &opts(DOP)).unwrap();
    // The fixed-step run samples at whole steps: compare at the times both have.
    let mut worst: f64 = 0.0;
    let mut compared = 0;
    for rb in &b.rows {
        if let Some(ra) = a
            .rows
            .iter()
            .find(|r| (r.t - rb.t).abs() <= SAME_TIME * r.t.max(1.0))
        {
            let d = ((ra.g1 - rb.g1).powi(2) + (ra.g2 - rb.g2).powi(2) + (ra.g3 - rb.g3).powi(2))
                .sqrt()
                / ra.g_norm;
            worst = worst.max(d);
            compared += 1;
        }
    }
    eprintln!(
        "dop853 vs splitting: {compared} common samples, max |ΔG|/G = {worst:e}; steps {} vs {}",
        a.steps, b.steps
    );
    assert!(compared > 50, "too few common samples: {compared}");
    assert!(worst <= INTEGRATORS_AGREE_G, "max |ΔG|/G = {worst:e}");
    let (ta, tb) = (a.first_crossing().unwrap(), b.first_crossing().unwrap());
    assert_eq!(ta.to, tb.to);
    assert!(
        (ta.tau - tb.tau).abs() <= INTEGRATORS_AGREE_TAU,
        "{} vs {}",
        ta.tau,
        tb.tau
    );
    assert_eq!(a.end_domain, b.end_domain);
    // |G|: the splitting conserves it to round-off — each of its 7 rotations per stage changes
    // |G| by at most a few ulps, so the bound is (rotations)·ε_mach; DOP853 to its tolerance.
    let rotations = 7.0 * b.evaluations as f64;
    assert!(
        b.max_g_drift < rotations * f64::EPSILON,
        "splitting |G| drift {:e} over {rotations:e} rotations",
        b.max_g_drift
    );
    assert!(
        a.max_g_drift < DOP853_G_DRIFT,
        "dop853 |G| drift {:e}",
        a.max_g_drift
    );
}

/// Two DOP853 solutions at rtol 1e-12 (one on the exact geometry in base axes, one on the table
/// in principal axes) over ~25 rotation periods. DOP853 at rtol 1e-12 keeps ~1.5e-9 of |G| per
/// 1000 time units on a frozen body (`tests/study_accuracy.rs`), so ~3e-10 here; the
/// bound allows 3× that (measured: 3.0e-12). Dropping the turning-rate term w from f makes the
/// two differ by 0.50 of |G| (measured by removing it from src/geometry.rs).
const FRAMES_AGREE_G: f64 = 1e-9;

#[test]
fn cross_base_frame_and_principal_frame_give_the_same_g() {
    let body = parse(common::TURNING, Path::new("turning.toml")).unwrap();
    let model = MassModel::new(&body).unwrap();
    let geometry = MultibodyGeometry::new(&body).unwrap();
    let eps = body.spec.experiment.epsilon;
    // The principal axes do turn relative to the base in this body.
    let w_max = (0..=20)
        .map(|i| {
            geometry
                .sample(i as f64 / 20.0)
                .unwrap()
                .frame
                .unwrap()
                .axes_rate
                .norm()
        })
        .fold(0.0, f64::max);
    assert!(w_max > 0.05, "axes barely turn: |w| ≤ {w_max}");
    let lv = Liouville::new(&model, eps).unwrap();
    let g0 = body.initial_g();
    let t_end = model.horizon() / eps;
    let a = run(
        &lv,
        &g0,
        &RunOptions {
            t_end,
            rows: Some(100),
            stop_at_first_crossing: false,
            integrator: DOP,
        },
    )
    .unwrap();
    let times: Vec<f64> = a.rows.iter().map(|r| r.t).collect();
    let b = principal_g_via_base_frame(&geometry, eps, &g0, &times, 1e-12).unwrap();
    let mut worst: f64 = 0.0;
    for (ra, gb) in a.rows.iter().zip(&b) {
        let d = ((ra.g1 - gb[0]).powi(2) + (ra.g2 - gb[1]).powi(2) + (ra.g3 - gb[2]).powi(2))
            .sqrt()
            / ra.g_norm;
        worst = worst.max(d);
    }
    eprintln!(
        "base frame vs principal frame: {} samples, max |ΔG|/G = {worst:e}",
        b.len()
    );
    assert_eq!(a.rows.len(), b.len());
    assert!(worst <= FRAMES_AGREE_G, "max |ΔG|/G = {worst:e}");
}

/// Before the crossing the action oscillates and drifts by O(ε): its largest excursion divided by
/// ε must be the same at ε and ε/2 up to this factor (a first-order quantity; the O(ε²) terms
/// and sampling of the oscillation's peaks account for the slack).
const ADIABATIC_RATIO_SLACK: f64 = 1.35;

#[test]
fn val_action_is_adiabatic_invariant_before_the_crossing() {
    let body = shipped("rotor_case1.toml");
    let model = MassModel::new(&body).unwrap();
    let g0 = body.initial_g();
    let pred = predict(&model, &g0).unwrap();
    let tau_star = pred.crossing.unwrap().tau_star;
    // Stop well before the separatrix, where the adiabatic theory holds with O(ε) accuracy.
    let tau_stop = tau_star - 0.15;
    let mut excursions = Vec::new();
    for eps in [2e-3, 1e-3] {
        let lv = Liouville::new(&model, eps).unwrap();
        let r = run(
            &lv,
            &g0,
            &RunOptions {
                t_end: tau_stop / eps,
                rows: Some((tau_stop / eps / 0.05) as usize),
                stop_at_first_crossing: false,
                integrator: DOP,
            },
        )
        .unwrap();
        assert!(r.transitions.is_empty(), "crossed before τ = {tau_stop}");
        let dev = r
            .rows
            .iter()
            .map(|row| (row.action - pred.i0).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "ε = {eps:e}: max |I − I0| over τ ∈ [0, {tau_stop:.3}] = {dev:e} = {:.3} ε",
            dev / eps
        );
        excursions.push(dev / eps);
    }
    let ratio = excursions[0] / excursions[1];
    assert!(
        (1.0 / ADIABATIC_RATIO_SLACK..=ADIABATIC_RATIO_SLACK).contains(&ratio),
        "max |I − I0|/ε = {excursions:?}: not O(ε)"
    );
}

/// The mean of τ_measured − τ* over the disc is O(ε): the log-divergent part of each start's
/// offset, ε/λ·ln(1/E)·(1 − u) with u uniform on (0, 2) over the last round, averages out;
/// what remains is a bounded multiple of ε. "A few ε": 3.
const MEAN_OFFSET_EPS: f64 = 3.0;

/// Allowance for the sampling error of the mean: 3 standard errors.
const MEAN_OFFSET_SE: f64 = 3.0;

#[test]
fn val_overturn_time_against_tau_star() {
    let body = shipped("symmetric.toml");
    // 400 starts in a disc of radius 0.05 around the body's M; a coarser fixed step than the
    // default keeps the test short: 4th order at h = 0.02 leaves energy errors ~1e-7 of H0 over
    // the run, far below the O(εΘ) ≈ 1e-3 energy changes near the separatrix.
    let integ = Integrator::Fixed {
        dt: 0.02,
        scheme: Composition::Yoshida4,
    };
    let mut rms = Vec::new();
    for eps in [4e-3, 2e-3] {
        let (samples, s) = overturn_times(&body, eps, 400, 0.05, 1, integ).unwrap();
        let r = (samples
            .iter()
            .map(|x| (x.tau_measured - x.tau_star).powi(2))
            .sum::<f64>()
            / samples.len() as f64)
            .sqrt();
        eprintln!(
            "ε = {eps:e}: n = {}, mean(τ_meas − τ*) = {:.3} ε ± {:.3} ε (se), sd {:.2} ε, rms {r:.3e}",
            s.n,
            s.mean_offset / eps,
            s.se_offset / eps,
            s.sd_offset / eps
        );
        assert_eq!(s.n, 400, "every start crosses");
        assert!(
            s.mean_offset.abs() <= MEAN_OFFSET_EPS * eps + MEAN_OFFSET_SE * s.se_offset,
            "mean offset {:e} at ε = {eps:e}",
            s.mean_offset
        );
        rms.push(r);
    }
    assert!(rms[1] < rms[0], "offsets do not shrink with ε: rms {rms:?}");
}

/// ε = 0 over 10⁴ time units (340–420 rotation periods): DOP853 at rtol 1e-12 loses ~1.5e-9 of
/// phase per 1000 time units (`tests/study_accuracy.rs`), ~2e-8 here (measured 3.0e-8
/// in D1, 7.0e-9 in D2); bound 1e-7.
const FROZEN_DOP853_G: f64 = 1e-7;

/// The default splitting (Suzuki 4th order at h = 2e-2·C/|G|): its phase error grows linearly,
/// faster for the quicker rotation about the minor axis (measured 3.0e-7 in D1, 2.3e-9 in D2);
/// bound 1e-6, i.e. 1e-10 per time unit.
const FROZEN_SPLITTING_G: f64 = 1e-6;

/// |G| over 10⁴ time units: DOP853 keeps it to its tolerance per step (measured 8e-11), the
/// splitting to round-off (measured 7e-12 over 5·10⁵ steps); bound 1e-9 for both.
const FROZEN_G_DRIFT: f64 = 1e-9;

/// H0 is not conserved exactly by either scheme: DOP853's error control keeps it at the
/// tolerance per step, drifting linearly; the Poisson splitting keeps a bounded O(h⁴) error.
/// Bound for both over 10⁴ time units.
const FROZEN_H0_DRIFT: f64 = 1e-8;

#[test]
fn val_frozen_body_against_exact_euler_poinsot() {
    use overturn::rigid_body::{classify, Deprit, Domain, Moments};
    use overturn::theory::euler_poinsot::EulerPoinsot;
    let (a, b, c) = (1.82, 1.3335, 1.02);
    let m = Moments::new(a, b, c).unwrap();
    let lv = Liouville {
        eps: 0.0,
        table: SlowTable::constant(m, Vector3::zeros()),
    };
    let starts = [
        (Domain::D1, Deprit { l: 2.9, big_l: 0.6 }.to_components(1.0)),
        (Domain::D2, Vector3::new(0.9, 0.3, 0.3).normalize()),
    ];
    let t_end = 1e4;
    let dt = default_fixed_dt(&lv.table, 1.0);
    for (dom, g0) in starts {
        assert_eq!(classify(&m, &g0), Some(dom));
        let exact = EulerPoinsot::new(a, b, c, [g0.x, g0.y, g0.z]).unwrap();
        for (name, integ, tol) in [
            ("dop853", DOP, FROZEN_DOP853_G),
            (
                "splitting",
                Integrator::Fixed {
                    dt,
                    scheme: FIXED_DEFAULT_SCHEME,
                },
                FROZEN_SPLITTING_G,
            ),
        ] {
            let r = run(
                &lv,
                &g0,
                &RunOptions {
                    t_end,
                    rows: Some(1000),
                    stop_at_first_crossing: false,
                    integrator: integ,
                },
            )
            .unwrap();
            let worst = r
                .rows
                .iter()
                .map(|row| {
                    let e = exact.at(row.t);
                    ((row.g1 - e[0]).powi(2) + (row.g2 - e[1]).powi(2) + (row.g3 - e[2]).powi(2))
                        .sqrt()
                })
                .fold(0.0, f64::max);
            eprintln!(
                "{dom} {name}: {} samples over t = {t_end:e} ({:.0} periods): max |G − G_exact| = {worst:.2e}, |G| drift {:.2e}, H0 drift {:.2e}, {} steps",
                r.rows.len(),
                t_end / exact.period(),
                r.max_g_drift,
                r.max_h0_drift,
                r.steps
            );
            assert!(r.rows.len() > 900);
            assert!(worst <= tol, "{dom} {name}: max error {worst:e}");
            assert!(
                r.max_h0_drift <= FROZEN_H0_DRIFT,
                "{dom} {name}: H0 drift {:e}",
                r.max_h0_drift
            );
            assert!(
                r.max_g_drift <= FROZEN_G_DRIFT,
                "{dom} {name}: |G| drift {:e}",
                r.max_g_drift
            );
            assert!(r.transitions.is_empty(), "{dom} {name}: left its domain");
        }
    }
}

/// DOP853's work estimated from the horizon in fast time
/// ([`overturn::reduced::dop853_steps_estimate`], what refuses an infeasible run before it
/// starts) is within a factor 3 of the steps the shipped bodies take at every accepted
/// tolerance: it refuses no run under a third of the limit and waves through none over three
/// times it (the run stops at the limit anyway).
#[test]
fn dop853_work_estimate_is_within_a_factor_3_of_the_steps_taken() {
    use overturn::reduced::dop853_steps_estimate;
    for name in [
        "rotor_case1.toml",
        "symmetric.toml",
        "wobble.toml",
        "planet.toml",
        "rotor_case2.toml",
    ] {
        let body = shipped(name);
        let model = MassModel::new(&body).unwrap();
        let eps = body.spec.experiment.epsilon;
        let lv = Liouville::new(&model, eps).unwrap();
        let g0 = body.initial_g();
        let t_end = model.horizon() / eps;
        for rtol in [1e-12, 1e-8, 1e-4, 1e-2] {
            let opts = RunOptions {
                t_end,
                rows: None,
                stop_at_first_crossing: false,
                integrator: Integrator::Dop853 { rtol, atol: rtol },
            };
            let steps = run(&lv, &g0, &opts).unwrap().steps as f64;
            let (estimate, _) = dop853_steps_estimate(&lv, &g0, t_end, (rtol, rtol)).unwrap();
            assert!(
                estimate <= 3.0 * steps && estimate >= steps / 3.0,
                "{name} rtol {rtol:e}: estimate {estimate} against {steps} steps"
            );
        }
    }
}

/// A run whose estimated work is over the limit is refused before its first step, naming the
/// estimate and the limit.
#[test]
fn an_infeasible_dop853_run_is_refused_before_it_starts() {
    let body = shipped("rotor_case1.toml");
    let model = MassModel::new(&body).unwrap();
    let lv = Liouville::new(&model, 1e-9).unwrap();
    let opts = RunOptions {
        t_end: model.horizon() / 1e-9,
        rows: Some(10),
        stop_at_first_crossing: false,
        integrator: DOP,
    };
    let e = run(&lv, &body.initial_g(), &opts).unwrap_err();
    assert_eq!(e.kind(), "reduced.infeasible");
    let text = e.to_string();
    assert!(
        text.contains("over its limit 1e9") && text.contains("t_end = 1e9"),
        "{text}"
    );
}
