//! Body files given to the binary: each malformed body gives a message naming the file, the
//! field and the value, exit code 1, no panic and nothing written; a missing file is an error,
//! not a panic; a start direction with huge components is scaled, not overflowed (through the
//! library's loader and prediction, as `predict` runs them). The typed error of every bad input
//! is checked in `tests/fault_inputs.rs`.

mod common;
use common::bin;

/// A valid body to mutate: base box, one pair of balls, one rotor.
const GOOD: &str = r#"
[base]
shape = { kind = "cuboid", half_extents = [0.5, 0.8, 1.0] }
density = 1.0

[[point_mass]]
mass = 0.1
radius = 0.05
path = { kind = "line", offset = [0.0, 0.0, 0.0], direction = [0.0, 1.0, 0.0], s = { kind = "linear", value = 0.3, rate = 0.6 } }

[[point_mass]]
mass = 0.1
radius = 0.05
path = { kind = "line", offset = [0.0, 0.0, 0.0], direction = [0.0, -1.0, 0.0], s = { kind = "linear", value = 0.3, rate = 0.6 } }

[[rotor]]
mass = 0.2
radius = 0.3
half_length = 0.03
axis = [0.0, 1.0, 0.0]
spin = { kind = "linear", value = 0.0, rate = 15.0 }

[experiment]
epsilon = 1e-3
g_norm = 1.0
horizon = 1.0
initial = { l = 3.141592653589793, L = 0.2 }
"#;

/// (what is wrong, body text, fragments the message must contain).
fn bad_bodies() -> Vec<(&'static str, String, Vec<&'static str>)> {
    let r = |from: &str, to: &str| {
        assert!(GOOD.contains(from), "mutation anchor {from:?} missing");
        GOOD.replacen(from, to, 1)
    };
    vec![
        ("unknown field", r("mass = 0.1", "mass = 0.1\nmasss = 1.0"), vec!["masss"]),
        ("negative mass", r("mass = 0.1", "mass = -0.1"), vec!["point_mass[0].mass", "-0.1", "positive"]),
        ("zero radius", r("radius = 0.05", "radius = 0.0"), vec!["point_mass[0].radius", "positive"]),
        ("epsilon out of range", r("epsilon = 1e-3", "epsilon = 2.0"), vec!["experiment.epsilon", "2", "(0, 1)"]),
        ("non-positive |G|", r("g_norm = 1.0", "g_norm = 0.0"), vec!["experiment.g_norm", "positive"]),
        ("L beyond |G|", r("L = 0.2", "L = 1.5"), vec!["experiment.initial.L", "1.5"]),
        ("missing section", r("[experiment]", "[experimentx]"), vec!["experimentx"]),
        ("wrong type", r("density = 1.0", "density = \"heavy\""), vec!["density"]),
        ("bad shape kind", r("kind = \"cuboid\"", "kind = \"torus\""), vec!["torus"]),
        ("negative half extent", r("[0.5, 0.8, 1.0]", "[0.5, -0.8, 1.0]"), vec!["base.shape.half_extents[1]", "-0.8"]),
        ("zero direction", r("direction = [0.0, 1.0, 0.0]", "direction = [0.0, 0.0, 0.0]"), vec!["point_mass[0].path.direction"]),
        ("empty ramp", r("s = { kind = \"linear\", value = 0.3, rate = 0.6 }", "s = { kind = \"smootherstep\", from = 0.3, to = 0.9, start = 1.0, end = 0.5 }"), vec!["point_mass[0].path.s", "end = 0.5"]),
        ("inner radius ≥ radius", r("half_length = 0.03", "half_length = 0.03\ninner_radius = 0.4"), vec!["rotor[0].inner_radius", "0.4"]),
        ("no density", r("density = 1.0", ""), vec!["base.density", "missing"]),
        ("TOML syntax", r("[base]", "[base"), vec!["TOML", "line"]),
        ("base and abstract", format!("{GOOD}\n[abstract]\na = {{ kind = \"constant\", value = 3.0 }}\nb = {{ kind = \"constant\", value = 2.0 }}\nc = {{ kind = \"constant\", value = 1.0 }}\nf = [{{ kind = \"constant\", value = 0.0 }}, {{ kind = \"constant\", value = 0.0 }}, {{ kind = \"constant\", value = 0.0 }}]\n"), vec!["abstract", "not both"]),
        ("moments coincide (cube, no parts)", "[base]\nshape = { kind = \"cuboid\", half_extents = [1.0, 1.0, 1.0] }\ndensity = 1.0\n[experiment]\nepsilon = 1e-3\ng_norm = 1.0\nhorizon = 1.0\ninitial = { l = 1.0, L = 0.5 }\n".to_owned(), vec!["not distinct", "τ = 0"]),
        ("bad name", r("[base]", "name = \"../../escape\"\n[base]"), vec!["name", "letters"]),
        ("too-fast ramp", r("s = { kind = \"linear\", value = 0.3, rate = 0.6 }", "s = { kind = \"smoothstep\", from = 0.3, to = 0.9, start = 0.5, end = 0.5000000000001 }"), vec!["point_mass[0].path.s", "time scale"]),
        ("huge |G|", r("g_norm = 1.0", "g_norm = 1e300"), vec!["experiment.g_norm", "1e100"]),
        ("infinite base mass", r("density = 1.0", "density = 1e308"), vec!["base mass", "density"]),
        ("balls overlap", r("direction = [0.0, -1.0, 0.0], s = { kind = \"linear\", value = 0.3", "direction = [0.0, -1.0, 0.0], s = { kind = \"linear\", value = -0.27"), vec!["point_mass[0]", "point_mass[1]", "overlap"]),
    ]
}

#[test]
fn malformed_bodies_give_messages_and_nonzero_exit() {
    let dir = tempfile::tempdir().unwrap();
    for (what, text, fragments) in bad_bodies() {
        let file = dir.path().join(format!("{}.toml", what.replace(' ', "_")));
        std::fs::write(&file, &text).unwrap();
        let o = bin()
            .arg("predict")
            .arg(&file)
            .arg("--out")
            .arg(dir.path().join("out"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{what}: accepted");
        assert_eq!(o.status.code(), Some(1), "{what}: exit code, stderr: {err}");
        assert!(!err.contains("panicked"), "{what}: panic: {err}");
        assert!(
            err.contains(&file.display().to_string()),
            "{what}: file not named in {err}"
        );
        for f in fragments {
            assert!(err.contains(f), "{what}: {f:?} not in {err}");
        }
        // Nothing written for a failed run.
        assert!(!dir.path().join("out").exists(), "{what}: output written");
    }
}

#[test]
fn huge_direction_components_are_scaled_not_overflowed() {
    // unit = [1e308, 1e308, 0] is the direction (1, 1, 0)/√2: same prediction as [1, 1, 0].
    let dir = tempfile::tempdir().unwrap();
    let text = |unit: &str| {
        GOOD.replace(
            "initial = { l = 3.141592653589793, L = 0.2 }",
            &format!("initial = {{ unit = {unit} }}"),
        )
    };
    let a = dir.path().join("a.toml");
    let b = dir.path().join("b.toml");
    std::fs::write(&a, text("[1e308, 1e308, 0.0]")).unwrap();
    std::fs::write(&b, text("[1.0, 1.0, 0.0]")).unwrap();
    let pa = overturn::runs::predict::predict_body(&overturn::body::load(&a).unwrap()).unwrap();
    let pb = overturn::runs::predict::predict_body(&overturn::body::load(&b).unwrap()).unwrap();
    assert_eq!(pa.prediction.start, pb.prediction.start);
    assert!((pa.prediction.i0 - pb.prediction.i0).abs() <= 4.0 * f64::EPSILON * pb.prediction.i0);
}

#[test]
fn missing_file_is_an_error_not_a_panic() {
    let o = bin()
        .args(["predict", "no/such/body.toml"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        err.contains("no/such/body.toml") && err.contains("cannot read"),
        "{err}"
    );
}
