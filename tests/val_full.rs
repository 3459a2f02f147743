//! The rapier model against independent references: a single rigid body against the exact
//! Euler–Poinsot solution (and the first-order convergence of rapier's step), and a short run of
//! the symmetric body against the reduced model from the same state.

use overturn::body::parse;
use overturn::mass_geometry::MassModel;
use overturn::rapier::{Gyro, RapierModel, RapierOptions};
use overturn::reduced::{run, Integrator, Liouville, RunOptions};
use overturn::runs::rapier_run::RapierRun;
use overturn::theory::euler_poinsot::EulerPoinsot;
use std::path::Path;

mod common;

const RIGID: &str = r#"
[base]
mass_properties = { mass = 3.2, inertia = [1.82, 1.3335, 1.02, 0.0, 0.0, 0.0] }
[experiment]
epsilon = 1e-3
g_norm = 1.0
horizon = 1.0
initial = { unit = [0.2, -0.95, 0.24] }
"#;

fn rigid_error(dt: f64, t_end: f64, gyro: Gyro, substeps: usize) -> (f64, f64) {
    let body = parse(RIGID, Path::new("rigid.toml")).unwrap();
    let g0 = body.initial_g();
    let exact = EulerPoinsot::new(1.82, 1.3335, 1.02, [g0.x, g0.y, g0.z]).unwrap();
    let opts = RapierOptions {
        dt,
        gyro,
        substeps,
        ..RapierOptions::default()
    };
    let m = RapierModel::new(&body, body.spec.experiment.epsilon, &g0, opts).unwrap();
    let r = m.run(t_end, 100).unwrap();
    let worst = r
        .rows
        .iter()
        .map(|row| {
            let e = exact.at(row.t);
            ((row.g1 - e[0]).powi(2) + (row.g2 - e[1]).powi(2) + (row.g3 - e[2]).powi(2)).sqrt()
        })
        .fold(0.0, f64::max);
    (worst, r.max_lw_drift)
}

/// Measured |G − G_exact| at dt = 1e-3 with 16 substeps over T = 20: 2.2e-5 (rapier's explicit
/// gyroscopic update, first order in the substep); the bound allows a factor 3.
const RIGID_G_ERR: f64 = 7e-5;

/// Halving dt halves the error of a first-order scheme: the ratio lies within 10% of 2.
const FIRST_ORDER_RATIO: (f64, f64) = (1.8, 2.2);

#[test]
fn val_rigid_body_in_rapier_against_exact_euler_poinsot() {
    let (e1, d1) = rigid_error(2e-3, 20.0, Gyro::Rapier, 16);
    let (e2, d2) = rigid_error(1e-3, 20.0, Gyro::Rapier, 16);
    eprintln!(
        "rigid body, T = 20: dt 2e-3: |G − G_exact| ≤ {e1:.3e}, world drift {d1:.2e}; dt 1e-3: {e2:.3e}, drift {d2:.2e}; ratio {:.3}",
        e1 / e2
    );
    assert!(e2 <= RIGID_G_ERR, "error {e2:e} at dt = 1e-3");
    let ratio = e1 / e2;
    assert!(
        (FIRST_ORDER_RATIO.0..=FIRST_ORDER_RATIO.1).contains(&ratio),
        "error ratio {ratio} for dt halved"
    );
}

/// With the gyroscopic term split symmetrically around rapier's step (rapier only rotates at
/// constant ω), a free body follows the exact solution to the accuracy of our 4th-order kick:
/// measured 9.7e-13 of |G| over T = 20 at dt = 1e-3 (rapier's own term: 2.2e-5).
const RIGID_STRANG_G_ERR: f64 = 1e-10;

#[test]
fn val_rigid_body_with_split_gyroscopic_term() {
    let (e, drift) = rigid_error(1e-3, 20.0, Gyro::Strang, 1);
    eprintln!(
        "rigid body, split gyroscopic term, dt = 1e-3, T = 20: |G − G_exact| ≤ {e:.3e}, world drift {drift:.2e}"
    );
    assert!(e <= RIGID_STRANG_G_ERR, "error {e:e}");
}

/// Full vs reduced over T = 20 (≈ 3 rotation periods) at the defaults (dt = 2.5e-4, one
/// substep, split gyroscopic term): rapier's first-order joint error plus the motors' lag.
/// Before this default (dt = 1e-3, 16 substeps, rapier's gyroscopic term) it measured 1.7e-5
/// (symmetric), 6.4e-6 (rotor_case1), 4.5e-4 (turning: ε = 5e-3 and a ball on a 3-D curve);
/// the bound allows 2.2× that largest.
const FULL_VS_REDUCED_G: f64 = 1e-3;

#[test]
fn cross_full_and_reduced_from_the_same_state() {
    let turning = parse(common::TURNING, Path::new("turning.toml")).unwrap();
    for (name, body) in [
        ("symmetric", common::shipped("symmetric.toml")),
        ("rotor_case1", common::shipped("rotor_case1.toml")),
        ("turning", turning),
    ] {
        let eps = body.spec.experiment.epsilon;
        let g0 = body.initial_g();
        let m = RapierModel::new(&body, eps, &g0, RapierOptions::default()).unwrap();
        let t_end = 20.0;
        let f = m.run(t_end, 200).unwrap();
        let model = MassModel::new(&body).unwrap();
        let lv = Liouville::new(&model, eps).unwrap();
        let r = run(
            &lv,
            &g0,
            &RunOptions {
                t_end,
                rows: Some(200),
                stop_at_first_crossing: false,
                integrator: Integrator::Dop853 {
                    rtol: 1e-12,
                    atol: 1e-12,
                },
            },
        )
        .unwrap();
        assert_eq!(f.rows.len(), r.rows.len());
        let worst = f
            .rows
            .iter()
            .zip(&r.rows)
            .map(|(a, b)| {
                assert!(
                    (a.t - b.t).abs() <= 1e-9 * t_end,
                    "{name}: sample times differ"
                );
                ((a.g1 - b.g1).powi(2) + (a.g2 - b.g2).powi(2) + (a.g3 - b.g3).powi(2)).sqrt()
            })
            .fold(0.0, f64::max);
        eprintln!(
            "{name}, T = 20: full vs reduced max |ΔG| = {worst:.3e}; world L drift {:.2e}; position tracking {:.2e}; spin tracking {:.2e}; {} steps",
            f.max_lw_drift, f.max_track_position, f.max_track_spin, f.steps
        );
        assert!(worst <= FULL_VS_REDUCED_G, "{name}: max |ΔG| = {worst:e}");
    }
}

#[test]
fn the_full_model_refuses_the_abstract_kind() {
    let body = common::shipped("abstract_linear.toml");
    let g0 = body.initial_g();
    let err = RapierModel::new(&body, 1e-3, &g0, RapierOptions::default())
        .err()
        .unwrap();
    assert!(err.to_string().contains("abstract body"), "{err}");
}

/// The targets for the symmetric body at the default dt over 1000 time units: world angular
/// momentum drift ≤ 1e-4 of |L| (measured 9.0e-5, `docs/full-model.md`, § Over 1000 time
/// units, and how far from MuJoCo).
const LONG_WORLD_DRIFT: f64 = 1e-4;

/// ...and G in principal axes of rapier and of the reduced model within 2e-3 of |G| before the
/// crossing (up to τ* − 0.05). A single run at the default dt does not reach it (its error is
/// first order in dt and grows like t², same section); the Richardson extrapolation from dt,
/// dt/2, dt/4 does (measured 2.1e-4), and is what this asserts.
const LONG_G_AGREEMENT: f64 = 2e-3;

/// Long run (~2 min on 2 cores, three rapier runs in parallel):
/// `cargo test --release --test val_full -- --ignored`.
#[test]
#[ignore = "long: 2.8·10⁷ rapier steps"]
fn long_full_vs_reduced_on_the_symmetric_body_over_1000_time_units() {
    let body = common::shipped("symmetric.toml");
    let g0 = body.initial_g();
    let model = MassModel::new(&body).unwrap();
    let tau_star = overturn::theory::adiabatic::predict(&model, &g0)
        .unwrap()
        .crossing
        .unwrap()
        .tau_star;
    let run = RapierRun::default().with_t_end(1000.0).unwrap();
    let (rows, summary) = overturn::runs::compare::compare_body(&body, &run, true).unwrap();
    let before = |tau: f64| tau < tau_star - 0.05;
    let single = rows
        .iter()
        .filter(|r| before(r.tau))
        .map(|r| r.diff)
        .fold(0.0, f64::max);
    let rich = rows
        .iter()
        .filter(|r| before(r.tau))
        .filter_map(|r| r.richardson_diff)
        .fold(0.0, f64::max);
    eprintln!(
        "symmetric, T = 1000, dt = {:e}: world L drift {:.2e}; max |ΔG|/|G| before τ* − 0.05: single run {single:.2e}, Richardson {rich:.2e}; first crossing τ: full {:?} → {:?}, reduced {:?} → {:?}; τ* = {tau_star:.6}; final domains {} / {}",
        summary.dt,
        summary.full_max_lw_drift,
        summary.full_tau_first_crossing,
        summary.full_first_into,
        summary.reduced_tau_first_crossing,
        summary.reduced_first_into,
        summary.full_final_domain,
        summary.reduced_final_domain
    );
    assert!(
        summary.full_max_lw_drift <= LONG_WORLD_DRIFT,
        "world drift {:e}",
        summary.full_max_lw_drift
    );
    assert!(rich <= LONG_G_AGREEMENT, "Richardson max |ΔG| = {rich:e}");
    assert!(summary.full_first_into.is_some() && summary.reduced_first_into.is_some());
    assert_eq!(summary.full_first_into, summary.reduced_first_into);
}

/// Richardson extrapolation of the dt study (dt, dt/2, dt/4) removes rapier's first-order
/// error: on the symmetric body over T = 20 the extrapolated G matches the reduced model's
/// (DOP853, rtol 1e-12) far better than any single run (measured over T = 50: 1e-7 against
/// 1e-4 at dt = 1e-3); the bound is 1e-5 of |G|.
const RICHARDSON_G: f64 = 1e-5;

/// The observed order of rapier's world-L drift is 1 (measured 1.00): within 0.2.
const ORDER_TOL: f64 = 0.2;

#[test]
fn cross_richardson_extrapolated_rapier_matches_the_reduced_model() {
    let body = common::shipped("symmetric.toml");
    let eps = body.spec.experiment.epsilon;
    let t_end = 20.0;
    let study = RapierRun::default().with_t_end(t_end).unwrap();
    let rows = overturn::runs::dt_study::dt_study(&body, &study).unwrap();
    let get = |q: &str| rows.iter().find(|r| r.quantity == q).unwrap().clone();
    let drift = get("max_world_L_drift");
    assert!(
        (drift.observed_order - 1.0).abs() <= ORDER_TOL,
        "order {}",
        drift.observed_order
    );
    let model = MassModel::new(&body).unwrap();
    let lv = Liouville::new(&model, eps).unwrap();
    let r = run(
        &lv,
        &body.initial_g(),
        &RunOptions {
            t_end,
            rows: Some(1),
            stop_at_first_crossing: false,
            integrator: Integrator::Dop853 {
                rtol: 1e-12,
                atol: 1e-12,
            },
        },
    )
    .unwrap();
    let end = r.rows.last().unwrap();
    let (g1, g2, g3) = (get("g1_at_t_end"), get("g2_at_t_end"), get("g3_at_t_end"));
    let rich = ((g1.richardson - end.g1).powi(2)
        + (g2.richardson - end.g2).powi(2)
        + (g3.richardson - end.g3).powi(2))
    .sqrt();
    let single =
        ((g1.at_dt - end.g1).powi(2) + (g2.at_dt - end.g2).powi(2) + (g3.at_dt - end.g3).powi(2))
            .sqrt();
    eprintln!("T = 20: |G_rapier(dt) − G_reduced| = {single:.2e}, Richardson {rich:.2e}; drift order {:.3}", drift.observed_order);
    assert!(rich <= RICHARDSON_G, "Richardson G off by {rich:e}");
    assert!(
        rich < 0.1 * single,
        "extrapolation does not help: {rich:e} vs {single:e}"
    );
}

/// The multibody variants over T = 20 at dt = 2.5e-4 (rapier's gyroscopic term, which
/// multibodies need): measured |ΔG| against the reduced model 9.9e-5 / 1.0e-4 (motors,
/// symmetric / rotor_case1) and 6.4e-5 / 6.4e-5 (kinematic with the reaction by hand), world
/// drift ≤ 8.5e-5; the bound allows 3× the largest.
const MULTIBODY_G: f64 = 3e-4;

#[test]
fn cross_multibody_joint_variants_against_the_reduced_model() {
    use overturn::rapier::Joints;
    for name in ["symmetric.toml", "rotor_case1.toml"] {
        let body = common::shipped(name);
        let eps = body.spec.experiment.epsilon;
        for joints in [Joints::MultibodyMotor, Joints::MultibodyKinematic] {
            let opts = RapierOptions {
                joints,
                gyro: Gyro::Rapier,
                ..RapierOptions::default()
            };
            let run = RapierRun {
                t_end: Some(20.0),
                rows: 100,
                full: opts,
                ..RapierRun::default()
            };
            let (rows, summary) =
                overturn::runs::compare::compare_body(&body, &run, false).unwrap();
            let worst = rows.iter().map(|r| r.diff).fold(0.0, f64::max);
            eprintln!(
                "{name} {joints:?}: T = 20: max |ΔG|/|G| {worst:.2e}, world drift {:.2e}",
                summary.full_max_lw_drift
            );
            assert!(worst <= MULTIBODY_G, "{name} {joints:?}: {worst:e}");
            assert!(summary.full_max_lw_drift <= MULTIBODY_G);
        }
        // Our split gyroscopic term acts on rigid-body velocities, which multibodies overwrite.
        let bad = RapierOptions {
            joints: Joints::MultibodyKinematic,
            gyro: Gyro::Strang,
            ..RapierOptions::default()
        };
        let err = RapierModel::new(&body, eps, &body.initial_g(), bad)
            .err()
            .unwrap();
        assert!(err.to_string().contains("gyro = rapier"), "{err}");
    }
}

/// Copies of a body side by side in one world move as each would alone, bit for bit: without
/// colliders each copy is an island of bodies joined by joints, which rapier solves on its own,
/// and our kicks and observations touch one copy at a time. The starts differ in direction and
/// one in |G| (so its observation stride and the merging of its half kicks differ too).
#[test]
fn copies_in_one_world_run_as_each_would_alone() {
    let body = overturn::body::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/rotor_case1.toml"),
    )
    .unwrap();
    // ε = 0.05: the whole horizon K in t = 20, through the crossing.
    let eps = 0.05;
    let t_end = body.spec.experiment.horizon / eps;
    let g = body.initial_g();
    let turn = |a: f64, b: f64, scale: f64| {
        let r = nalgebra::Rotation3::from_euler_angles(a, b, 0.0);
        r * g * scale
    };
    let g0s = [
        g,
        turn(0.03, -0.02, 1.0),
        turn(-0.05, 0.01, 1.0),
        turn(0.02, 0.04, 1.3),
    ];
    let opts = RapierOptions::default();
    let alone: Vec<_> = g0s
        .iter()
        .map(|g0| {
            RapierModel::new(&body, eps, g0, opts)
                .unwrap()
                .run(t_end, 20)
                .unwrap()
        })
        .collect();
    let together = RapierModel::batch(&body, eps, &g0s, opts)
        .unwrap()
        .run_batch(t_end, 20, &|_, _| {})
        .unwrap();
    assert_eq!(together.len(), g0s.len());
    for (k, (a, b)) in alone.iter().zip(together).enumerate() {
        let b = b.unwrap();
        assert!(a.rows == b.rows, "copy {k}: rows differ");
        assert!(
            a.transitions == b.transitions,
            "copy {k}: transitions differ"
        );
        assert_eq!(
            (
                a.max_lw_drift,
                a.max_track_position,
                a.max_track_spin,
                a.end_domain
            ),
            (
                b.max_lw_drift,
                b.max_track_position,
                b.max_track_spin,
                b.end_domain
            ),
            "copy {k}"
        );
    }
    assert!(
        alone.iter().any(|r| !r.transitions.is_empty()),
        "no copy crossed: the test would not see the transitions"
    );
}
