//! `overturn model FILE`: the tree as the reader reads it (masses against the geoms' hand
//! formulas), the couplings, what was skipped; `--body-file` writing a body whose placeholder
//! schedule names every independent joint and whose start crosses at τ = 1/2; and the body
//! file's `initial = { crossing_at = τ }` placing a start whose τ* is τ.

mod common;
use common::bin;
use std::path::{Path, PathBuf};

fn models() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/models")
}

/// Agreement of a printed total with its hand value: the description prints 7 significant
/// digits.
const PRINTED: f64 = 5e-7;

/// The gripper's tree, joints and couplings, and its mass: the hub a cylinder (r 0.4, half
/// height 0.2, density 500), the boom a capsule (r 0.04, 0.5 long, 700), the palm a box
/// (0.06 × 0.1 × 0.04, 900), two fingers (0.02 × 0.01 × 0.08, 2000).
#[test]
fn the_model_is_described_as_read() {
    let o = bin()
        .arg("model")
        .arg(models().join("gripper.xml"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    let pi = std::f64::consts::PI;
    let mass = pi * 0.16 * 0.4 * 500.0
        + (pi * 0.0016 * 0.5 + 4.0 / 3.0 * pi * 0.04f64.powi(3)) * 700.0
        + 0.06 * 0.1 * 0.04 * 900.0
        + 2.0 * 0.02 * 0.01 * 0.08 * 2000.0;
    let printed: f64 = out
        .split("total mass ")
        .nth(1)
        .and_then(|s| s.lines().next())
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or_else(|| panic!("{out}"));
    assert!(
        (printed - mass).abs() <= PRINTED * mass,
        "{printed} vs {mass}"
    );
    for line in [
        "5 bodies, 5 movable joints (3 independent, 2 coupled)",
        "hub (the root: the base): mass 100.531",
        "hinge boom, axis (0, 0, 1)",
        "slide reach, axis (1, 0, 0)",
        "hinge wrist, axis (1, 0, 0), ref 0.1",
        "slide finger_a, axis (0, 1, 0), range [-0.05, 0.05], ref 0.005, follows wrist",
        "coupling: finger_a − ref = 0.002 + 0.03·x − 0.01·x^2 with x = wrist − ref",
        "coupling: finger_b − ref = −1·x with x = finger_a − ref",
        "skipped (no effect on the mass geometry): actuator, inactive joint equality, tendon, tendon equality",
    ] {
        assert!(out.contains(line), "{out} lacks {line:?}");
    }
}

/// `--body-file`: every independent joint scheduled (marked as a placeholder), no coupled
/// one; the start placed so that `predict` gives τ* = 0.5; an existing file is not
/// overwritten.
#[test]
fn the_body_file_schedules_every_independent_joint_and_crosses_mid_horizon() {
    let dir = tempfile::tempdir().unwrap();
    let body = dir.path().join("gripper_body.toml");
    let o = bin()
        .arg("model")
        .arg(models().join("gripper.xml"))
        .arg("--body-file")
        .arg(&body)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&body).unwrap();
    for j in ["boom", "reach", "wrist"] {
        assert!(
            text.lines()
                .any(|l| l.starts_with(&format!("{j} = ")) && l.ends_with("# placeholder")),
            "{text} lacks {j}"
        );
    }
    for j in ["finger_a", "finger_b"] {
        assert!(
            !text.lines().any(|l| l.starts_with(&format!("{j} = "))),
            "{text}"
        );
    }
    assert!(text.contains("crossing_at = 0.5"), "{text}");
    let o = bin()
        .args(["predict", "--out"])
        .arg(dir.path())
        .arg(&body)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("τ* = 0.500000000000"), "{stdout}");
    // Not twice.
    let again = bin()
        .arg("model")
        .arg(models().join("gripper.xml"))
        .arg("--body-file")
        .arg(&body)
        .output()
        .unwrap();
    assert_eq!(again.status.code(), Some(1));
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(err.contains("exists"), "{err}");
    assert_eq!(std::fs::read_to_string(&body).unwrap(), text);
}

/// `crossing_at`: the start placed on the line asked (l = 2.5 and the default π) has the τ*
/// asked, to the predictor's own precision; a τ out of (0, K] and a τ no start reaches are
/// refused with the reason.
#[test]
fn a_crossing_at_start_crosses_when_asked() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(common::bodies_dir().join("rotor_case1.toml")).unwrap();
    let line = text.lines().find(|l| l.starts_with("initial = ")).unwrap();
    let body = |name: &str, initial: &str| {
        let p = dir.path().join(format!("{name}.toml"));
        std::fs::write(&p, text.replace(line, &format!("initial = {initial}"))).unwrap();
        p
    };
    for (name, initial, tau) in [
        ("mid", "{ crossing_at = 0.4 }", 0.4),
        ("late", "{ l = 2.5, crossing_at = 0.95 }", 0.95),
    ] {
        let b = overturn::runs::load_body(&body(name, initial), &mut Default::default()).unwrap();
        assert!(b.placed_start.is_some());
        let p = overturn::runs::predict::predict_body(&b).unwrap().summary;
        let t = p.tau_star.unwrap();
        assert!((t - tau).abs() < 1e-9, "{name}: τ* = {t}, asked {tau}");
    }
    for (name, initial, expected) in [
        (
            "zero",
            "{ crossing_at = 0.0 }",
            "experiment.initial.crossing_at",
        ),
        (
            "late_line",
            "{ l = 1.2, crossing_at = 1.0 }",
            "no start can be placed there",
        ),
    ] {
        let o = bin()
            .args(["predict", "--out"])
            .arg(dir.path())
            .arg(body(name, initial))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1), "{name}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(expected), "{name}: {err}");
    }
}

/// A model the import refuses is refused by `model` too, with the same message: a moving body
/// without mass (MuJoCo's "mass and inertia of moving bodies must be larger than mjMINVAL"), a
/// coupling of a joint the model lacks.
#[test]
fn a_refused_model_is_refused_by_model_too() {
    let dir = tempfile::tempdir().unwrap();
    let massless = r#"<mujoco><worldbody><body name="b"><freejoint/><geom size="0.1"/>
  <body name="empty" pos="0.2 0 0"><joint name="h1"/>
    <body name="leaf" pos="0.2 0 0"><joint name="h2"/><geom size="0.05"/></body>
  </body>
</body></worldbody></mujoco>
"#;
    let coupled = r#"<mujoco><worldbody><body name="b"><freejoint/><geom size="0.1"/>
  <body name="arm" pos="0.2 0 0"><joint name="h1"/><geom size="0.05"/></body>
</body></worldbody>
<equality><joint joint1="h1" joint2="h9"/></equality></mujoco>
"#;
    for (name, text, expected) in [
        (
            "massless",
            massless,
            "massless.xml:2: body \"empty\": moves on a joint and has no mass",
        ),
        (
            "coupled",
            coupled,
            "couples \"h9\", which is no movable joint of the model",
        ),
    ] {
        let path = dir.path().join(format!("{name}.xml"));
        std::fs::write(&path, text).unwrap();
        let o = bin().arg("model").arg(&path).output().unwrap();
        assert_eq!(o.status.code(), Some(1), "{name}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(expected), "{name}: {err}");
    }
}
