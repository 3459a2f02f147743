//! Links on joints in the mass geometry and in rapier: a body whose balls ride prismatic joints
//! and whose wheel turns on a revolute joint is the same mass geometry, and moves the same in
//! rapier, as the same body written with point masses and a rotor; the link checks name the
//! file's field.

use overturn::body::parse;
use overturn::mass_geometry::MassModel;
use std::path::Path;

/// rotor_case1 with its parts as links: the balls (mass 0.1, radius 0.05) on prismatic joints
/// along ±y, the wheel (mass 0.2, radius 0.3, half length 0.03) a solid cylinder turning on a
/// revolute joint about y. Densities are the parts' masses over their volumes.
fn as_links() -> String {
    let pi = std::f64::consts::PI;
    let ball = 0.1 / (4.0 / 3.0 * pi * 0.05f64.powi(3));
    let wheel = 0.2 / (pi * 0.3 * 0.3 * 0.06);
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/rotor_case1.toml"),
    )
    .unwrap();
    let experiment = &text[text.find("[experiment]").unwrap()..];
    format!(
        r#"name = "rotor_case1_links"
[base]
shape = {{ kind = "cuboid", half_extents = [0.5, 0.8, 1.0] }}
density = 1.0

[[link]]
name = "upper"
shape = {{ kind = "ball", radius = 0.05 }}
density = {ball:?}
joint = {{ kind = "prismatic", axis = [0.0, 1.0, 0.0], displacement = {{ kind = "linear", value = 0.3, rate = 0.6 }} }}

[[link]]
name = "lower"
shape = {{ kind = "ball", radius = 0.05 }}
density = {ball:?}
joint = {{ kind = "prismatic", axis = [0.0, -1.0, 0.0], displacement = {{ kind = "linear", value = 0.3, rate = 0.6 }} }}

[[link]]
name = "wheel"
shape = {{ kind = "cylinder", half_height = 0.03, radius = 0.3 }}
density = {wheel:?}
joint = {{ kind = "revolute", axis = [0.0, 1.0, 0.0], angle = {{ kind = "linear", value = 0.0, rate = 15.0 }} }}

{experiment}"#
    )
}

/// Agreement of the two descriptions: the same parry mass properties through different
/// sums (a few roundings each): 1e-12 relative.
const SAME_GEOMETRY: f64 = 1e-12;

#[test]
fn links_on_joints_are_the_parts_they_replace() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies");
    let parts = overturn::body::load(&dir.join("rotor_case1.toml")).unwrap();
    let links = parse(&as_links(), Path::new("rotor_case1_links.toml")).unwrap();
    let (a, b) = (
        MassModel::new(&parts).unwrap(),
        MassModel::new(&links).unwrap(),
    );
    for tau in [0.0, 0.2, 0.5, 0.83, 1.0] {
        let (x, y) = (a.sample(tau).unwrap(), b.sample(tau).unwrap());
        let scale = x.moments.a;
        for (p, q) in [
            (x.moments.a, y.moments.a),
            (x.moments.b, y.moments.b),
            (x.moments.c, y.moments.c),
        ] {
            assert!(
                (p - q).abs() <= SAME_GEOMETRY * scale,
                "moments at τ = {tau}: {p} vs {q}"
            );
        }
        assert!(
            (x.d_moments - y.d_moments).amax() <= SAME_GEOMETRY * scale,
            "τ = {tau}"
        );
        assert!(
            (x.f - y.f).amax() <= SAME_GEOMETRY * (1.0 + x.f.amax()),
            "f at τ = {tau}: {} vs {}",
            x.f,
            y.f
        );
    }
}

/// A link file with one line changed: the message names the field.
fn refused(change: (&str, &str)) -> String {
    let text = as_links().replacen(change.0, change.1, 1);
    let e = parse(&text, Path::new("x.toml")).unwrap_err();
    e.to_string()
}

#[test]
fn link_errors_name_the_field() {
    let e = refused(("name = \"lower\"", "name = \"upper\""));
    assert!(e.contains("link[1].name") && e.contains("unique"), "{e}");
    let e = refused(("name = \"wheel\"\n", "name = \"wheel\"\nparent = \"arm\"\n"));
    assert!(
        e.contains("link[2].parent") && e.contains("known: base, upper, lower, wheel"),
        "{e}"
    );
    // A chain (upper hanging from lower) is a tree, accepted.
    let upper_on_lower = (
        "name = \"upper\"\n",
        "name = \"upper\"\nparent = \"lower\"\n",
    );
    let chain = as_links().replacen(upper_on_lower.0, upper_on_lower.1, 1);
    assert!(parse(&chain, Path::new("x.toml")).is_ok());
    // Each hanging from the other is a loop.
    let looped = chain.replacen(
        "name = \"lower\"\n",
        "name = \"lower\"\nparent = \"upper\"\n",
        1,
    );
    let e = parse(&looped, Path::new("x.toml")).unwrap_err().to_string();
    assert!(
        e.contains("link[0].parent") && e.contains("upper → lower → upper"),
        "{e}"
    );
    let e = refused((
        "axis = [0.0, 1.0, 0.0], angle",
        "axis = [0.0, 0.0, 0.0], angle",
    ));
    assert!(
        e.contains("link[2].joint.axis") && e.contains("zero length"),
        "{e}"
    );
}

/// Two panels hinged on the base, `a` swinging up by a quarter turn about z towards `b`: their
/// boxes meet near 53° (a's far end crosses b's line y = `b_y`); with `b` further away they
/// never do. A link touching its parent (here the base) is not an intersection.
fn panels(b_y: f64) -> String {
    format!(
        r#"[base]
shape = {{ kind = "cuboid", half_extents = [0.5, 0.8, 1.0] }}
density = 1.0

[[link]]
name = "a"
shape = {{ kind = "cuboid", half_extents = [0.5, 0.02, 0.2] }}
offset = [0.5, 0.0, 0.0]
density = 1.0
joint = {{ kind = "revolute", anchor = [0.5, 0.0, 0.0], axis = [0.0, 0.0, 1.0], angle = {{ kind = "smootherstep", from = 0.0, to = 1.5707963267948966, start = 0.0, end = 1.0 }} }}

[[link]]
name = "b"
shape = {{ kind = "cuboid", half_extents = [0.5, 0.02, 0.2] }}
offset = [0.5, 0.0, 0.0]
density = 1.0
joint = {{ kind = "fixed", anchor = [0.6, {b_y:?}, 0.0] }}

[experiment]
epsilon = 1e-3
g_norm = 1.0
horizon = 1.0
initial = {{ l = 3.141592653589793, L = 0.2 }}
"#
    )
}

#[test]
fn link_shapes_that_meet_are_named_with_the_time() {
    let body = parse(&panels(0.8), Path::new("panels.toml")).unwrap();
    let e = MassModel::new(&body).unwrap_err();
    let text = e.to_string();
    assert_eq!(e.kind(), "geometry.shapes_intersect", "{text}");
    assert!(
        text.contains("link[0] 'a'") && text.contains("link[1] 'b'"),
        "{text}"
    );
    // The quarter turn reaches 53° (a's end at y = 0.8 − 0.02) at τ ≈ 0.5 of the smootherstep.
    let tau: f64 = text
        .split("τ = ")
        .nth(1)
        .and_then(|t| t.split_whitespace().next())
        .and_then(|t| t.parse().ok())
        .unwrap();
    assert!((0.3..0.7).contains(&tau), "{text}");
    let apart = parse(&panels(1.2), Path::new("panels.toml")).unwrap();
    if let Err(e) = MassModel::new(&apart) {
        assert_ne!(e.kind(), "geometry.shapes_intersect", "{e}");
    }
}

/// rapier's G on rotor_case1 written with links against rapier's G on rotor_case1 itself over
/// [`RAPIER_T`]: the same bodies, masses and joints but the wheel's drive (a position motor on
/// its angle instead of a velocity motor on its rate, which lags 1.4e-3 of the rate). Measured
/// 3.8e-8 of |G| at T = 20 (the links' stiffness 1e7; 2.4e-8 at 1e6) and 2.8e-7 at T = 50; a
/// wrong link pose, velocity or inertia at the start would be O(1e-2). 1e-5 leaves a factor 260
/// (what grows after T = 20 is the phase).
const SAME_IN_RAPIER: f64 = 1e-5;
/// The length of the rapier comparisons (8·10⁴ steps at the default dt: about a second).
const RAPIER_T: f64 = 20.0;

/// The links' tracking in rapier: position motors on every joint coordinate (stiffness 1e7,
/// damping 1e3 per unit inertia) hold the link frames within 1.8e-7 (the balls, measured) and
/// 3.8e-6 rad (the wheel, 15 rad per unit τ) of their prescribed poses relative to their parents; a link on the wrong side of its joint, or
/// turned about the wrong axis, would be off by O(0.1). 1e-5 and 1e-4 leave factors 55 and 26.
const TRACK_POSITION: f64 = 1e-5;
const TRACK_ANGLE: f64 = 1e-4;

#[test]
fn rapier_moves_links_as_the_parts_they_replace() {
    use overturn::rapier::{RapierModel, RapierOptions};
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies");
    let parts = overturn::body::load(&dir.join("rotor_case1.toml")).unwrap();
    let links = parse(&as_links(), Path::new("rotor_case1_links.toml")).unwrap();
    let eps = parts.spec.experiment.epsilon;
    let g0 = parts.initial_g();
    let run = |b: &overturn::body::Body| {
        RapierModel::new(b, eps, &g0, RapierOptions::default())
            .unwrap()
            .run(RAPIER_T, 40)
            .unwrap()
    };
    let (a, b) = (run(&parts), run(&links));
    let worst = a
        .rows
        .iter()
        .zip(&b.rows)
        .map(|(x, y)| {
            ((x.g1 - y.g1).powi(2) + (x.g2 - y.g2).powi(2) + (x.g3 - y.g3).powi(2)).sqrt()
        })
        .fold(0.0, f64::max)
        / g0.norm();
    eprintln!(
        "rapier, T = {RAPIER_T}: links vs parts max |ΔG|/|G| = {worst:.2e}; link tracking {:.2e} (length), {:.2e} rad",
        b.max_track_position, b.max_track_angle
    );
    assert!(worst <= SAME_IN_RAPIER, "{worst:e}");
    // Every link at every sample in the joint rows, each within the motors' lag.
    assert_eq!(b.joint_rows.len(), 3 * b.rows.len());
    assert!(a.joint_rows.is_empty());
    for r in &b.joint_rows {
        assert!(
            r.position_error <= TRACK_POSITION && r.angle_error <= TRACK_ANGLE,
            "{r:?}"
        );
    }
    let kinds: Vec<&str> = b.joint_rows[..3].iter().map(|r| r.joint).collect();
    assert_eq!(kinds, ["prismatic", "prismatic", "revolute"]);
}

/// rapier takes a spherical joint that turns past half a turn (its drive re-anchors the joint's
/// frame to the prescribed rotation every step: the shipped refusal past 0.9π is lifted), and
/// tracks it: θx = 3τ passes π at τ = 1.05 and reaches 3.3 rad at τ = 1.1 (ε = 2e-2, 55 time
/// units).
#[test]
fn rapier_takes_a_ball_joint_past_half_a_turn() {
    use overturn::rapier::{RapierModel, RapierOptions};
    let text = r#"
name = "turning_mast"
[base]
shape = { kind = "cuboid", half_extents = [0.5, 0.8, 1.0] }
density = 1.0

[[link]]
name = "mast"
shape = { kind = "ball", radius = 0.1 }
offset = [0.0, 0.0, 0.3]
density = 10.0
joint = { kind = "spherical", anchor = [0.0, 0.0, 1.1], rotation = [ { kind = "linear", value = 0.0, rate = 3.0 }, { kind = "constant", value = 0.0 }, { kind = "constant", value = 0.0 } ] }

[experiment]
epsilon = 2e-2
g_norm = 1.0
horizon = 1.1
initial = { l = 3.141592653589793, L = 0.2 }
"#;
    let body = parse(text, Path::new("turning_mast.toml")).unwrap();
    let run = RapierModel::new(&body, 2e-2, &body.initial_g(), RapierOptions::default())
        .unwrap()
        .run(1.1 / 2e-2, 100)
        .unwrap();
    assert!(
        run.max_track_angle <= TRACK_ANGLE,
        "{}",
        run.max_track_angle
    );
    assert!(run.health.violations().is_empty(), "{}", run.health.line());
}

/// The ensemble's guard on the world angular momentum (capture stops a sample beyond it).
const ENSEMBLE_DRIFT_GUARD: f64 = 1e-3;

/// At the ensemble step 5e-4 and ε = 2e-3 the wobble's ball joint stays driven over the whole
/// horizon: world-L drift 1.9e-4 measured with the links' stiffness 1e7. At 1e8 the three
/// coupled angle motors overshot (98% of an error corrected per step) and the drift reached
/// 3.8e2 at τ ≈ 0.85, on every start of a 256-start ensemble (docs/full-model.md).
#[test]
fn the_ball_joint_stays_driven_at_the_ensemble_step() {
    use overturn::rapier::{RapierModel, RapierOptions, ENSEMBLE_DT};
    let body =
        overturn::body::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/wobble.toml"))
            .unwrap();
    let eps = 2e-3;
    let opts = RapierOptions {
        dt: ENSEMBLE_DT,
        ..RapierOptions::default()
    };
    let run = RapierModel::new(&body, eps, &body.initial_g(), opts)
        .unwrap()
        .run(body.spec.experiment.horizon / eps, 10)
        .unwrap();
    eprintln!(
        "wobble at ε = {eps}, dt = {ENSEMBLE_DT}: world-L drift {:.2e}, link angles {:.2e} rad",
        run.max_lw_drift, run.max_track_angle
    );
    assert!(
        run.max_lw_drift <= ENSEMBLE_DRIFT_GUARD,
        "{:e}",
        run.max_lw_drift
    );
}

/// A ball in the way of a panel is named with the panel and the time they meet; the same
/// ball inside the base (where balls may move) is no intersection.
#[test]
fn a_ball_in_a_links_way_is_named() {
    let panels =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/panels.toml"))
            .unwrap();
    let with_ball = |at: &str| {
        panels.replace(
            "[experiment]",
            &format!(
                "[[point_mass]]\nmass = 0.01\nradius = 0.05\npath = {{ kind = \"line\", offset = {at}, direction = [1.0, 0.0, 0.0], s = {{ kind = \"constant\", value = 0.0 }} }}\n\n[experiment]"
            ),
        )
    };
    let body = parse(
        &with_ball("[0.9, 0.28, 0.0]"),
        Path::new("panels_ball.toml"),
    )
    .unwrap();
    let e = MassModel::new(&body).expect_err("the ball is in the way");
    assert_eq!(e.kind(), "geometry.shapes_intersect", "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains("point_mass[0]") && msg.contains("'right_panel'"),
        "{msg}"
    );
    let inside = parse(&with_ball("[0.0, 0.0, 0.0]"), Path::new("panels_ball.toml")).unwrap();
    assert!(MassModel::new(&inside).is_ok());
}
