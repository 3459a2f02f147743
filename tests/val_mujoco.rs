//! The MJCF export against MuJoCo itself (feature `mujoco`): MuJoCo compiles the file of every
//! shipped multibody body, and of a probe body with products of inertia, a 3-D curve and a
//! tilted hollow rotor off the centre, into the masses, centres and inertias we wrote, the
//! system's inertia about its centre of mass equal to our principal moments at τ = 0, and the
//! keyframe's momentum equal to our start (zero linear momentum, angular momentum G₀).
#![cfg(feature = "mujoco")]

use nalgebra::{Matrix3, Vector3};
use overturn::body::{parse, Body, Kind};
use overturn::mass_geometry::{base_mass, rotor_inertia, MassModel};
use overturn::mujoco::engine::{Data, Model};
use overturn::mujoco::mjcf::{Mjcf, DEFAULT_TIMESTEP};
use std::path::Path;

mod common;

/// Relative agreement of MuJoCo's compiled quantities with ours: the file carries every double
/// exactly (shortest round-trip digits), so what remains is MuJoCo's eigen-decomposition of
/// each inertia and its pose arithmetic, a few rounding errors each (1e-12 leaves 10⁴ ulps).
const COMPILED_TOL: f64 = 1e-12;

const PROBE: &str = r#"
name = "mjcf_probe"
[base]
mass_properties = { mass = 3.0, center = [0.01, -0.02, 0.03], inertia = [1.8, 1.3, 1.0, 0.05, -0.03, 0.02] }

[[point_mass]]
name = "curve ball"
mass = 0.1
radius = 0.05
path = { kind = "curve", x = { kind = "linear", value = 0.2, rate = 0.1 }, y = { kind = "linear", value = 0.3, rate = 0.2 }, z = { kind = "constant", value = -0.1 } }

[[point_mass]]
mass = 0.05
radius = 0.04
path = { kind = "line", offset = [0.1, 0.0, 0.2], direction = [1.0, 1.0, 0.0], s = { kind = "linear", value = -0.3, rate = 0.1 } }

[[rotor]]
name = "tilted"
mass = 0.2
radius = 0.25
inner_radius = 0.1
half_length = 0.04
axis = [0.3, 1.0, 0.2]
position = [0.05, -0.1, 0.4]
spin = { kind = "linear", value = 0.5, rate = 12.0 }

[experiment]
epsilon = 1e-3
g_norm = 1.0
horizon = 1.0
initial = { l = 2.0, L = 0.3 }
"#;

fn rel(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

fn bodies() -> Vec<Body> {
    let mut out: Vec<Body> = common::shipped_bodies()
        .iter()
        .map(|p| overturn::body::load(p).expect("a shipped body"))
        .filter(|b| b.kind == Kind::Multibody)
        .collect();
    out.push(parse(PROBE, Path::new("mjcf_probe.toml")).expect("the probe body"));
    out
}

#[test]
fn mujoco_compiles_our_masses_centres_and_inertias() {
    for body in bodies() {
        let eps = body.spec.experiment.epsilon;
        let m = Mjcf::new(&body, eps, &body.initial_g(), DEFAULT_TIMESTEP).unwrap();
        let model = Model::from_xml(&m.xml).unwrap_or_else(|e| panic!("{}: {e}", body.name));
        let spec = &body.spec;
        let (nq, nv) = m
            .joints
            .iter()
            .map(|j| j.sizes())
            .fold((0, 0), |(a, b), (c, d)| (a + c, b + d));
        assert_eq!(
            model.nbody(),
            2 + spec.point_mass.len() + spec.rotor.len() + spec.link.len(),
            "{}",
            body.name
        );
        assert_eq!((model.nq(), model.nv(), model.nu()), (7 + nq, 6 + nv, nv));
        assert!(model.is_rk4() && model.timestep() == DEFAULT_TIMESTEP);
        // Body 1 is the base, then the points, then the rotors, in the file's order.
        let bm = base_mass(spec).unwrap();
        let base = model.inertial(1).unwrap();
        assert_eq!(model.body_name(1).unwrap(), "base");
        assert!((base.mass - bm.mass).abs() <= COMPILED_TOL * bm.mass);
        assert!((base.center - bm.center).norm() <= COMPILED_TOL * (1.0 + bm.center.norm()));
        assert!(
            rel(&base.inertia, &bm.inertia) <= COMPILED_TOL,
            "{}: base",
            body.name
        );
        for (i, p) in spec.point_mass.iter().enumerate() {
            let got = model.inertial(2 + i).unwrap();
            let own = 0.4 * p.mass * p.radius * p.radius;
            assert_eq!(model.body_parent(2 + i).unwrap(), 1);
            assert!((got.mass - p.mass).abs() <= COMPILED_TOL * p.mass);
            assert!(got.center.norm() <= COMPILED_TOL);
            assert!(rel(&got.inertia, &(Matrix3::identity() * own)) <= COMPILED_TOL);
        }
        for (i, r) in spec.rotor.iter().enumerate() {
            let k = 2 + spec.point_mass.len() + i;
            let got = model.inertial(k).unwrap();
            let (axial, transverse) =
                rotor_inertia(r.mass, r.radius, r.inner_radius, r.half_length);
            let want = Matrix3::from_diagonal(&Vector3::new(transverse, transverse, axial));
            assert!((got.mass - r.mass).abs() <= COMPILED_TOL * r.mass);
            assert!(
                rel(&got.inertia, &want) <= COMPILED_TOL,
                "{}: rotor",
                body.name
            );
        }
        // The links, found by name (MuJoCo numbers bodies depth first), in their link frames.
        let geometry = overturn::mass_geometry::MultibodyGeometry::new(&body).unwrap();
        for (i, tl) in geometry.links().iter().enumerate() {
            let name = format!("l_{}", geometry.link_name(i));
            let k = (0..model.nbody())
                .find(|&k| model.body_name(k).unwrap() == name)
                .unwrap_or_else(|| panic!("{}: no body {name}", body.name));
            let got = model.inertial(k).unwrap();
            assert!((got.mass - tl.mass).abs() <= COMPILED_TOL * tl.mass);
            assert!((got.center - tl.center).norm() <= COMPILED_TOL * (1.0 + tl.center.norm()));
            assert!(
                rel(&got.inertia, &tl.inertia) <= COMPILED_TOL,
                "{}: {name}",
                body.name
            );
        }
    }
}

/// The body of a tree with every joint kind at once: a hinge, a slide on it, a ball beyond the
/// slide and a fixed link beyond the ball, with products of inertia.
const TREE: &str = r#"
name = "mjcf_tree"
[base]
shape = { kind = "cuboid", half_extents = [0.5, 0.8, 1.0] }
density = 1.0

[[link]]
name = "arm"
shape = { kind = "cuboid", half_extents = [0.3, 0.05, 0.05] }
offset = [0.3, 0.0, 0.0]
density = 20.0
joint = { kind = "revolute", anchor = [0.55, 0.0, 0.6], axis = [0.0, 1.0, 0.2], angle = { kind = "sine", amplitude = 0.8, period = 0.7 } }

[[link]]
name = "slider"
parent = "arm"
mass_properties = { mass = 0.2, center = [0.0, 0.05, 0.0], inertia = [0.01, 0.012, 0.008, 0.001, -0.0005, 0.0002] }
joint = { kind = "prismatic", anchor = [0.6, 0.0, 0.0], axis = [1.0, 0.0, 0.0], displacement = { kind = "sine", amplitude = 0.1, period = 0.5, mean = 0.1 } }

[[link]]
name = "bob"
parent = "slider"
shape = { kind = "cylinder", half_height = 0.2, radius = 0.04, axis = [1.0, 0.0, 0.0] }
offset = [0.25, 0.0, 0.0]
density = 20.0
joint = { kind = "spherical", anchor = [0.05, 0.0, 0.0], rotation = [ { kind = "sine", amplitude = 0.5, period = 0.6 }, { kind = "sine", amplitude = 0.3, period = 0.9, phase = 1.0 }, { kind = "linear", value = 0.2, rate = 0.5 } ] }

[[link]]
name = "tip"
parent = "bob"
shape = { kind = "ball", radius = 0.05 }
density = 20.0
joint = { kind = "fixed", anchor = [0.5, 0.0, 0.0] }

[experiment]
epsilon = 1e-3
g_norm = 1.0
horizon = 1.0
initial = { l = 2.0, L = 0.3 }
"#;

/// MuJoCo's whole-body principal moments (with the qpos set in `d`) are ours at τ.
fn same_moments(d: &mut Data, geometry: &MassModel, tau: f64, what: &str) {
    let sys = d.system_inertial().unwrap();
    let mut got: Vec<f64> = sys
        .inertia
        .symmetric_eigenvalues()
        .iter()
        .copied()
        .collect();
    got.sort_by(|a, b| b.total_cmp(a));
    let s = geometry.sample(tau).unwrap();
    let want = [s.moments.a, s.moments.b, s.moments.c];
    for (g, w) in got.iter().zip(want) {
        assert!(
            (g - w).abs() <= COMPILED_TOL * want[0],
            "{what} at τ = {tau}: MuJoCo {got:?}, ours {want:?}"
        );
    }
}

/// MuJoCo's whole-body inertia of the exported tree, with the prescribed joint coordinates at τ
/// written into qpos (the base where it starts), has our principal moments A(τ), B(τ), C(τ):
/// the nesting, the joint axes and kinds, the ball's quaternion of exp([θ]×) and every link's
/// mass properties, at several τ (the joint coordinates change by O(1) over them).
#[test]
fn mujoco_compiles_the_tree_into_our_moments_at_several_tau() {
    let mut bodies: Vec<Body> = ["panels.toml", "arm.toml", "wobble.toml"]
        .iter()
        .map(|n| common::shipped(n))
        .collect();
    bodies.push(parse(TREE, Path::new("mjcf_tree.toml")).expect("the tree body"));
    // Our test models: bodies of several joints written back as MuJoCo bodies of several
    // joints, couplings as prescribed joints, meshes as their inertials.
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/models");
    for n in ["figure", "probe", "gripper", "rover", "linkage"] {
        bodies.push(overturn::body::load(&models.join(format!("{n}.toml"))).unwrap());
    }
    for body in bodies {
        let eps = body.spec.experiment.epsilon;
        let m = Mjcf::new(&body, eps, &body.initial_g(), DEFAULT_TIMESTEP).unwrap();
        let model = Model::from_xml(&m.xml).unwrap();
        let geometry = MassModel::new(&body).unwrap();
        let mut d = Data::new(&model).unwrap();
        d.reset_to_key(0).unwrap();
        for tau in [0.0, 0.21, 0.5, 0.77, 1.0] {
            for j in &m.joints {
                let q = j.qpos(tau);
                d.qpos()[j.qpos_adr..j.qpos_adr + q.len()].copy_from_slice(&q);
            }
            same_moments(&mut d, &geometry, tau, &body.name);
        }
    }
}

#[test]
fn the_keyframe_is_our_start_whole_body_inertia_and_momentum() {
    for body in bodies() {
        let eps = body.spec.experiment.epsilon;
        let g0 = body.initial_g();
        let m = Mjcf::new(&body, eps, &g0, DEFAULT_TIMESTEP).unwrap();
        let model = Model::from_xml(&m.xml).unwrap();
        let mut d = Data::new(&model).unwrap();
        d.reset_to_key(0).unwrap();
        assert_eq!(d.qpos().to_vec(), m.qpos0);
        assert_eq!(d.qvel().to_vec(), m.qvel0);
        // World = principal frame at τ = 0: the inertia about the centre of mass is diag(A, B, C)
        // and the centre is at the origin.
        let s0 = MassModel::new(&body).unwrap().sample(0.0).unwrap();
        let (a, b, c) = (s0.moments.a, s0.moments.b, s0.moments.c);
        let want = Matrix3::from_diagonal(&Vector3::new(a, b, c));
        let sys = d.system_inertial().unwrap();
        assert!(
            rel(&sys.inertia, &want) <= COMPILED_TOL,
            "{}: {}",
            body.name,
            sys.inertia
        );
        assert!(
            sys.center.norm() <= COMPILED_TOL,
            "{}: {}",
            body.name,
            sys.center
        );
        // The whole body (the world body's subtree): at rest, angular momentum G₀.
        let all = d.subtree(0).unwrap();
        assert!(
            all.com_velocity.norm() <= COMPILED_TOL * g0.norm() / c,
            "{}",
            body.name
        );
        assert!(
            (all.angular_momentum - g0).norm() <= COMPILED_TOL * g0.norm(),
            "{}: L = {} against G0 = {}",
            body.name,
            all.angular_momentum,
            g0
        );
    }
}

#[test]
fn bad_mjcf_is_a_typed_error_not_an_exit() {
    let e = Model::from_xml(
        "<mujoco><worldbody><body><joint type=\"nonsense\"/></body></worldbody></mujoco>",
    )
    .err()
    .expect("MuJoCo rejects the joint type");
    assert_eq!(overturn::Error::from(e).kind(), "mujoco.engine");
}

/// MuJoCo against the reduced model over [`AGAINST_REDUCED_T`] time units on `symmetric` and
/// `rotor_case1`: the largest |ΔG|/|G| over 300 rows. Measured with MuJoCo 4.2.0 2.3–2.6e-10 at
/// dt = 1e-3 and 5e-4 alike (docs/mujoco.md): it does not fall with dt, so it is not MuJoCo's
/// truncation error but the reference's (the reduced model's slow table and DOP853); 1e-8
/// leaves a factor 40 for rounding on other machines, and is 10³ below the issue's aim of 1e-5.
const AGAINST_REDUCED_G: f64 = 1e-8;
/// The comparison's length.
const AGAINST_REDUCED_T: f64 = 300.0;

#[test]
fn mujoco_follows_the_reduced_model_over_300_time_units() {
    use overturn::mujoco::run::MujocoModel;
    use overturn::reduced::{run, Integrator, Liouville, RunOptions};
    for name in [
        "symmetric.toml",
        "rotor_case1.toml",
        "panels.toml",
        "arm.toml",
        "wobble.toml",
    ] {
        let body = common::shipped(name);
        let eps = body.spec.experiment.epsilon;
        let g0 = body.initial_g();
        let mut m = MujocoModel::new(&body, eps, &g0, DEFAULT_TIMESTEP).unwrap();
        let f = m.run(AGAINST_REDUCED_T, 300, &|_, _| {}).unwrap();
        let lv = Liouville::new(&MassModel::new(&body).unwrap(), eps).unwrap();
        let r = run(
            &lv,
            &g0,
            &RunOptions {
                t_end: AGAINST_REDUCED_T,
                rows: Some(300),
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
                assert!((a.t - b.t).abs() <= 1e-9 * AGAINST_REDUCED_T);
                ((a.g1 - b.g1).powi(2) + (a.g2 - b.g2).powi(2) + (a.g3 - b.g3).powi(2)).sqrt()
                    / g0.norm()
            })
            .fold(0.0, f64::max);
        eprintln!(
            "{name}, T = {AGAINST_REDUCED_T}: MuJoCo vs reduced max |ΔG|/|G| = {worst:.3e}; world L drift {:.2e}; tracking: position {:.2e}, spin {:.2e}; {} steps in {:.2} s",
            f.max_lw_drift, f.max_track_position, f.max_track_spin, f.steps, f.rapier_seconds
        );
        assert!(worst <= AGAINST_REDUCED_G, "{name}: {worst:e}");
    }
}

/// The steps of the attitude-order test: halvings from 0.03, where the world-L drift over
/// [`AGAINST_REDUCED_T`] is far above rounding (5.0e-10, 3.1e-11, 2.0e-12 measured on
/// `symmetric` with MuJoCo 4.2.0; rounding gives 1–3e-13 at any step from 2e-3 down,
/// docs/mujoco.md).
const ORDER_STEPS: [f64; 3] = [0.03, 0.015, 0.0075];
/// The observed order of the drift from each halving: MuJoCo ≥ 4.0's RK4 is fourth order on
/// the free joint's orientation (measured 4.00 and 4.00 on both bodies); 2.x's was second
/// order (ratio 4 per halving). ±0.4 leaves the rounding in the smallest drift (≤ 10%).
const ATTITUDE_ORDER: (f64, f64) = (3.6, 4.4);
/// The drift at the default step 1e-3 over the same time: rounding only (2.2e-13 and 2.4e-13
/// measured); MuJoCo 2.2.2 drifted 1.8e-8 here. 1e-11 is 40 times the measured value.
const DRIFT_AT_DEFAULT: f64 = 1e-11;

#[test]
fn the_world_angular_momentum_drift_is_fourth_order_in_the_step() {
    use overturn::mujoco::run::MujocoModel;
    for name in ["symmetric.toml", "rotor_case1.toml"] {
        let body = common::shipped(name);
        let eps = body.spec.experiment.epsilon;
        let g0 = body.initial_g();
        let drift = |dt: f64| {
            let mut m = MujocoModel::new(&body, eps, &g0, dt).unwrap();
            let f = m.run(AGAINST_REDUCED_T, 20, &|_, _| {}).unwrap();
            assert!(
                (f.dt_used - dt).abs() <= 1e-12 * dt,
                "{name}: step {dt} ran at {}",
                f.dt_used
            );
            f.max_lw_drift
        };
        let d: Vec<f64> = ORDER_STEPS.iter().map(|&dt| drift(dt)).collect();
        for (w, pair) in d.windows(2).enumerate() {
            let order = (pair[0] / pair[1]).log2();
            eprintln!(
                "{name}: world L drift {:.3e} at dt = {}, {:.3e} at {}: order {order:.2}",
                pair[0],
                ORDER_STEPS[w],
                pair[1],
                ORDER_STEPS[w + 1]
            );
            assert!(
                (ATTITUDE_ORDER.0..=ATTITUDE_ORDER.1).contains(&order),
                "{name}: order {order} between dt = {} and {}",
                ORDER_STEPS[w],
                ORDER_STEPS[w + 1]
            );
        }
        let at_default = drift(DEFAULT_TIMESTEP);
        eprintln!("{name}: world L drift {at_default:.3e} at dt = {DEFAULT_TIMESTEP}");
        assert!(at_default <= DRIFT_AT_DEFAULT, "{name}: {at_default:e}");
    }
}

/// A step that does not divide the rows' interval is shortened, and MuJoCo steps at the
/// shortened step: the run ends at its end time (a regression: MuJoCo once kept the step of
/// the file, and a run at dt = 8e-3 over 300 time units ended at t = 304).
#[test]
fn a_shortened_step_is_the_step_mujoco_takes() {
    use overturn::mujoco::run::MujocoModel;
    let body = common::shipped("symmetric.toml");
    let g0 = body.initial_g();
    let mut m = MujocoModel::new(&body, body.spec.experiment.epsilon, &g0, 7e-3).unwrap();
    let f = m.run(30.0, 2, &|_, _| {}).unwrap();
    assert!(f.dt_used < 7e-3);
    let last = f.rows.last().unwrap();
    assert!(
        (last.t - 30.0).abs() <= 1e-9,
        "the run ended at t = {}",
        last.t
    );
}

/// The first crossing's time in MuJoCo and in the reduced model on rotor_case1's whole run
/// (time units), and in the ensemble test below (slow time in units of ε). The crossing is
/// located on a cubic Hermite interpolant of G between observations (every 1/100 of the
/// rotation time at dt = 1e-3, every step at the ensemble step 0.1). Measured with MuJoCo
/// 4.2.0: 1.6e-8 time units on the whole run; in the ensemble at ε = 2e-2 and dt = 0.1, at most
/// 6.5e-8 ε (a linear interpolant put it 2.2e-4 ε off there). 1e-6 leaves a factor 15 on the
/// larger.
const CROSSING_T: f64 = 1e-6;

#[test]
fn mujoco_crosses_when_and_where_the_reduced_model_does_over_the_whole_run() {
    use overturn::mujoco::run::MujocoModel;
    use overturn::reduced::{run, Integrator, Liouville, RunOptions};
    let body = common::shipped("rotor_case1.toml");
    let eps = body.spec.experiment.epsilon;
    let g0 = body.initial_g();
    let t_end = body.spec.experiment.horizon / eps;
    let f = MujocoModel::new(&body, eps, &g0, DEFAULT_TIMESTEP)
        .unwrap()
        .run(t_end, 10, &|_, _| {})
        .unwrap();
    let lv = Liouville::new(&MassModel::new(&body).unwrap(), eps).unwrap();
    let r = run(
        &lv,
        &g0,
        &RunOptions {
            t_end,
            rows: Some(10),
            stop_at_first_crossing: false,
            integrator: Integrator::Dop853 {
                rtol: 1e-12,
                atol: 1e-12,
            },
        },
    )
    .unwrap();
    assert_eq!(f.transitions.len(), r.transitions.len());
    for (a, b) in f.transitions.iter().zip(&r.transitions) {
        assert_eq!((a.from, a.to), (b.from, b.to));
        assert!((a.t - b.t).abs() <= CROSSING_T, "{} against {}", a.t, b.t);
    }
    assert_eq!(f.end_domain, r.end_domain);
}

#[test]
fn the_three_way_comparison_puts_each_engine_against_the_reduced_model() {
    use overturn::runs::engines::compare_engines;
    use overturn::runs::rapier_run::RapierRun;
    let body = common::shipped("rotor_case1.toml");
    let run = RapierRun {
        t_end: Some(20.0),
        rows: 40,
        ..RapierRun::default()
    };
    let (rows, summary) = compare_engines(&body, &run, DEFAULT_TIMESTEP, true, &|_, _| {}).unwrap();
    assert_eq!(rows.len(), 41);
    let engines: Vec<&str> = summary.iter().map(|s| s.engine.as_str()).collect();
    assert_eq!(
        engines,
        ["reduced", "rapier", "rapier Richardson", "mujoco"]
    );
    let line = |e: &str| summary.iter().find(|s| s.engine == e).unwrap();
    // MuJoCo within the bound of the 300-time-unit test; rapier's single run first order and
    // far above it; its extrapolation in between (docs/full-model.md: 3.4e-6 and 2.2e-8 at T = 20).
    assert!(line("mujoco").max_diff <= AGAINST_REDUCED_G);
    assert!(line("rapier").max_diff > 100.0 * line("mujoco").max_diff);
    assert!(line("rapier Richardson").max_diff < 0.1 * line("rapier").max_diff);
    for r in &rows {
        let own = r.mujoco_diff.max(r.rapier_diff);
        assert!(r.rapier_mujoco_diff <= 2.0 * own + 1e-15);
        assert_eq!(r.mujoco_domain, r.reduced_domain);
    }
}

/// A MuJoCo capture ensemble ends every start where the reduced model (DOP853) ends it: at
/// ε = 2e-2 (50 time units) on 16 Sobol starts of rotor_case1's disc, sample by sample, with
/// first crossings within [`CROSSING_T`]·ε of slow time.
#[test]
fn a_mujoco_ensemble_ends_every_start_where_the_reduced_model_does() {
    use overturn::ensemble::{measure, Engine, EnsembleOptions, Sampling};
    let body = common::shipped("rotor_case1.toml");
    let opts = EnsembleOptions {
        eps: Some(2e-2),
        ..EnsembleOptions::default()
            .with_samples(16)
            .unwrap()
            .with_sampling(Sampling::sobol(16).unwrap())
    };
    let (mj, summary) = measure(&body, &opts.with_engine(Engine::Mujoco), &|_| {}).unwrap();
    let (red, _) = measure(&body, &opts.with_engine(Engine::Reduced), &|_| {}).unwrap();
    assert!(
        summary.integrator.contains("MuJoCo"),
        "{}",
        summary.integrator
    );
    assert_eq!(mj.len(), 16);
    let mut worst_dtau = 0.0f64;
    for (a, b) in mj.iter().zip(&red) {
        assert_eq!(a.index, b.index);
        assert_eq!(a.final_domain, b.final_domain, "sample {}", a.index);
        assert_eq!(a.transitions, b.transitions, "sample {}", a.index);
        if let (Some(x), Some(y)) = (a.tau_first, b.tau_first) {
            worst_dtau = worst_dtau.max((x - y).abs() / 2e-2);
            assert!(
                (x - y).abs() <= CROSSING_T * 2e-2,
                "sample {}: {x} vs {y}",
                a.index
            );
        }
        assert!(a.lw_drift.is_some_and(|d| d < 1e-6));
    }
    eprintln!(
        "MuJoCo ensemble at ε = 2e-2: largest |Δτ| of the first crossings {worst_dtau:.2e} ε"
    );
}

/// MuJoCo's own compile of the shipped model files (its MJCF reader for `arm.xml`, its URDF
/// reader for `satellite.urdf`), with the schedule's joint coordinates at τ written into qpos,
/// has the principal moments our import gives: the readers agree on frames, orientations,
/// inertials, masses from geoms, default classes and massless frames.
#[test]
fn mujoco_compiles_the_shipped_models_into_our_moments() {
    for (model_file, body_file) in [
        ("models/arm.xml", "arm_mjcf.toml"),
        ("models/satellite.urdf", "satellite_urdf.toml"),
    ] {
        let body = common::shipped(body_file);
        let mut text = std::fs::read_to_string(common::bodies_dir().join(model_file)).unwrap();
        if model_file.ends_with(".urdf") {
            // MuJoCo welds a URDF's root to the world and fuses it in (and with it the base's
            // mass) unless told not to; our reader refuses this MuJoCo extension, so it is added
            // here only.
            text = text.replacen(
                "<robot name=\"satellite\">",
                "<robot name=\"satellite\"><mujoco><compiler fusestatic=\"false\"/></mujoco>",
                1,
            );
        }
        let model = Model::from_xml(&text).unwrap();
        let geometry = MassModel::new(&body).unwrap();
        let schedule = &body.spec.model.as_ref().unwrap().schedule;
        let mut d = Data::new(&model).unwrap();
        let joints = model.joints();
        for name in schedule.keys() {
            assert!(
                joints.iter().any(|(n, _)| n == name),
                "{model_file}: MuJoCo has no {name}"
            );
        }
        for tau in [0.0, 0.21, 0.5, 0.77, 1.0] {
            for (name, adr) in &joints {
                if let Some(v) = schedule.get(name) {
                    let p: overturn::body::Profile = v.clone().try_into().unwrap();
                    d.qpos()[*adr] = p.value(tau);
                }
            }
            same_moments(&mut d, &geometry, tau, model_file);
        }
    }
}

/// A schedule entry's value at τ: a number (a constant) or a profile.
fn value(v: &toml::Value, tau: f64) -> f64 {
    match v {
        toml::Value::Float(x) => *x,
        toml::Value::Integer(x) => *x as f64,
        other => {
            let p: overturn::body::Profile = other.clone().try_into().unwrap();
            p.value(tau)
        }
    }
}

/// A joint that follows another in a test model, as MuJoCo's equality states it: joint −
/// its ref = Σ c_k (master − its ref)^k.
struct Follows {
    joint: &'static str,
    master: &'static str,
    coefficients: &'static [f64],
    refs: (f64, f64),
}

/// MuJoCo's own compile of a model file of ours (`tests/data/models/`) and our import of it,
/// with the schedule's coordinates (and the couplings' for the joints that follow others) in
/// qpos, have the same principal moments at five τ: the model read as MuJoCo reads it.
/// `urdf_fusestatic_off`: a URDF compiled with `<compiler fusestatic="false"/>` added (MuJoCo
/// otherwise welds its root to the world and fuses the base's mass away).
fn mujoco_reads_as_we_do(model_file: &str, body_file: &str, follows: &[Follows]) {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/models");
    let body = overturn::body::load(&folder.join(body_file)).unwrap();
    let path = folder.join(model_file);
    let model = if model_file.ends_with(".urdf") {
        let text = std::fs::read_to_string(&path).unwrap();
        let text = if text.contains("<compiler ") {
            text.replacen("<compiler ", "<compiler fusestatic=\"false\" ", 1)
        } else {
            let at = text.find("<robot").unwrap();
            let close = at + text[at..].find('>').unwrap() + 1;
            format!(
                "{}<mujoco><compiler fusestatic=\"false\"/></mujoco>{}",
                &text[..close],
                &text[close..]
            )
        };
        Model::from_xml(&text).unwrap()
    } else {
        Model::from_file(&path).unwrap()
    };
    let geometry = MassModel::new(&body).unwrap();
    let schedule = &body.spec.model.as_ref().unwrap().schedule;
    let mut d = Data::new(&model).unwrap();
    let joints = model.joints();
    for tau in [0.0, 0.21, 0.5, 0.77, 1.0] {
        let mut q = std::collections::HashMap::new();
        for (name, adr) in &joints {
            match schedule.get(name) {
                Some(toml::Value::Array(items)) => {
                    let th: Vec<f64> = items.iter().map(|v| value(v, tau)).collect();
                    let r = nalgebra::UnitQuaternion::from_scaled_axis(Vector3::new(
                        th[0], th[1], th[2],
                    ));
                    d.qpos()[*adr..*adr + 4].copy_from_slice(&[r.w, r.i, r.j, r.k]);
                }
                Some(v) => {
                    d.qpos()[*adr] = value(v, tau);
                    q.insert(name.clone(), value(v, tau));
                }
                None => {}
            }
        }
        for f in follows {
            let x = q[f.master] - f.refs.1;
            let y: f64 = f
                .coefficients
                .iter()
                .enumerate()
                .map(|(k, c)| c * x.powi(k as i32))
                .sum();
            let adr = joints.iter().find(|(n, _)| n == f.joint).unwrap().1;
            d.qpos()[adr] = f.refs.0 + y;
            q.insert(f.joint.to_owned(), f.refs.0 + y);
        }
        same_moments(&mut d, &geometry, tau, model_file);
    }
}

/// A human-like figure: bodies of two and three hinges, a slide among them, a ref, classes
/// from an included file, a frame, geoms by fromto (a box among them) and one outside the
/// inertia group range.
#[test]
fn mujoco_reads_the_figure_as_we_do() {
    mujoco_reads_as_we_do("figure.xml", "figure.toml", &[]);
}

/// Masses from meshes: an L-shaped OBJ (non-convex, MuJoCo's default `legacy` inertia), a binary
/// STL (`exact`), a scaled OBJ with a given mass, a `shell` mesh, a visual mesh of mass 0.
#[test]
fn mujoco_reads_the_mesh_probe_as_we_do() {
    mujoco_reads_as_we_do("probe.xml", "probe.toml", &[]);
}

/// Joint equalities: a finger follows the wrist by a quadratic with references, the other
/// finger mirrors it; a tendon equality and an inactive one change nothing.
#[test]
fn mujoco_reads_the_gripper_as_we_do() {
    mujoco_reads_as_we_do(
        "gripper.xml",
        "gripper.toml",
        &[
            Follows {
                joint: "finger_a",
                master: "wrist",
                coefficients: &[0.002, 0.03, -0.01],
                refs: (0.005, 0.1),
            },
            Follows {
                joint: "finger_b",
                master: "finger_a",
                coefficients: &[0.0, -1.0],
                refs: (0.0, 0.005),
            },
        ],
    );
}

/// A URDF full of other readers' extensions, with mass-0 placeholders (one keeping its tensor,
/// as MuJoCo keeps it) and a mimic joint.
#[test]
fn mujoco_reads_the_rover_as_we_do() {
    mujoco_reads_as_we_do(
        "rover.urdf",
        "rover.toml",
        &[Follows {
            joint: "steer_r",
            master: "steer_l",
            coefficients: &[0.02, -0.9],
            refs: (0.0, 0.0),
        }],
    );
}

/// Loop closures: a parallelogram whose connect and weld the couplings keep closed.
#[test]
fn mujoco_reads_the_linkage_as_we_do() {
    mujoco_reads_as_we_do(
        "linkage.xml",
        "linkage.toml",
        &[
            Follows {
                joint: "crank_b",
                master: "crank_a",
                coefficients: &[0.0, 1.0],
                refs: (0.0, 0.0),
            },
            Follows {
                joint: "coupler",
                master: "crank_a",
                coefficients: &[0.0, -1.0],
                refs: (0.0, 0.0),
            },
            Follows {
                joint: "tab",
                master: "crank_a",
                coefficients: &[0.0],
                refs: (0.0, 0.0),
            },
        ],
    );
}
