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

/// Links of every joint kind and mass description, appended to `GOOD` (their geometry is not
/// checked here: the vectors are refused by the reader, before it).
const LINKS: &str = r#"
[[link]]
name = "hinged"
shape = { kind = "cylinder", half_height = 0.1, radius = 0.02, axis = [0.0, 0.0, 1.0] }
offset = [0.1, 0.0, 0.0]
density = 10.0
joint = { kind = "revolute", anchor = [0.6, 0.0, 0.0], axis = [0.0, 1.0, 0.0], angle = { kind = "constant", value = 0.0 } }

[[link]]
name = "slid"
parent = "hinged"
mass_properties = { mass = 0.01, center = [0.0, 0.0, 0.0], inertia = [1e-4, 1e-4, 1e-4, 0.0, 0.0, 0.0] }
joint = { kind = "prismatic", anchor = [0.2, 0.0, 0.0], axis = [1.0, 0.0, 0.0], displacement = { kind = "constant", value = 0.0 } }

[[link]]
name = "balled"
parent = "slid"
shape = { kind = "capsule", half_height = 0.05, radius = 0.01, axis = [1.0, 0.0, 0.0] }
density = 10.0
joint = { kind = "spherical", anchor = [0.1, 0.0, 0.0], rotation = [{ kind = "constant", value = 0.0 }, { kind = "constant", value = 0.0 }, { kind = "constant", value = 0.0 }] }

[[link]]
name = "fixed"
parent = "balled"
shape = { kind = "ball", radius = 0.01 }
density = 10.0
joint = { kind = "fixed", anchor = [0.1, 0.0, 0.0] }
"#;

/// The abstract body of `bodies/abstract_linear.toml`, with a unit start.
const ABSTRACT: &str = r#"
[abstract]
a = { kind = "linear", value = 3.0, rate = 0.2 }
b = { kind = "constant", value = 2.0 }
c = { kind = "linear", value = 1.0, rate = 0.3 }
f = [{ kind = "constant", value = 0.0 }, { kind = "constant", value = 0.05 }, { kind = "constant", value = 0.0 }]

[experiment]
epsilon = 1e-3
g_norm = 1.0
horizon = 1.0
initial = { unit = [0.0, 0.2, 1.0] }
"#;

/// Every vector field of every body kind takes its length exactly: a longer array (whose
/// rest the reader dropped before) and a shorter one are refused naming the file, the field
/// and the length found (toml adds the line and column).
/// (field, body, the vector as written, its items, the length it takes) for every vector
/// field of every body kind.
type VectorCase = (&'static str, String, &'static str, &'static str, usize);

#[rustfmt::skip]
fn vector_cases() -> Vec<VectorCase> {
    let links = format!("{GOOD}{LINKS}");
    let mp_base = GOOD.replace("shape = { kind = \"cuboid\", half_extents = [0.5, 0.8, 1.0] }\ndensity = 1.0", "mass_properties = { mass = 1.0, center = [0.0, 0.0, 0.0], inertia = [1.0, 2.0, 2.5, 0.0, 0.0, 0.0] }");
    let with_rotor_position = GOOD.replace("axis = [0.0, 1.0, 0.0]\nspin", "axis = [0.0, 1.0, 0.0]\nposition = [0.0, 0.0, 0.0]\nspin");
    vec![
        ("half_extents", GOOD.to_string(), "half_extents = [0.5, 0.8, 1.0]", "0.5, 0.8, 1.0", 3),
        ("offset", GOOD.to_string(), "offset = [0.0, 0.0, 0.0]", "0.0, 0.0, 0.0", 3),
        ("direction", GOOD.to_string(), "direction = [0.0, 1.0, 0.0]", "0.0, 1.0, 0.0", 3),
        ("axis", GOOD.to_string(), "axis = [0.0, 1.0, 0.0]\nspin", "0.0, 1.0, 0.0", 3),
        ("position", with_rotor_position.to_string(), "position = [0.0, 0.0, 0.0]", "0.0, 0.0, 0.0", 3),
        ("center", mp_base.to_string(), "center = [0.0, 0.0, 0.0]", "0.0, 0.0, 0.0", 3),
        ("inertia", mp_base.to_string(), "inertia = [1.0, 2.0, 2.5, 0.0, 0.0, 0.0]", "1.0, 2.0, 2.5, 0.0, 0.0, 0.0", 6),
        ("axis", links.to_string(), "axis = [0.0, 0.0, 1.0]", "0.0, 0.0, 1.0", 3),
        ("offset", links.to_string(), "offset = [0.1, 0.0, 0.0]", "0.1, 0.0, 0.0", 3),
        ("anchor", links.to_string(), "anchor = [0.6, 0.0, 0.0]", "0.6, 0.0, 0.0", 3),
        ("axis", links.to_string(), "axis = [0.0, 1.0, 0.0], angle", "0.0, 1.0, 0.0", 3),
        ("center", links.to_string(), "center = [0.0, 0.0, 0.0], inertia", "0.0, 0.0, 0.0", 3),
        ("inertia", links.to_string(), "inertia = [1e-4, 1e-4, 1e-4, 0.0, 0.0, 0.0]", "1e-4, 1e-4, 1e-4, 0.0, 0.0, 0.0", 6),
        ("anchor", links.to_string(), "anchor = [0.2, 0.0, 0.0]", "0.2, 0.0, 0.0", 3),
        ("axis", links.to_string(), "axis = [1.0, 0.0, 0.0], displacement", "1.0, 0.0, 0.0", 3),
        ("axis", links.to_string(), "axis = [1.0, 0.0, 0.0] }", "1.0, 0.0, 0.0", 3),
        ("anchor", links.to_string(), "anchor = [0.1, 0.0, 0.0], rotation", "0.1, 0.0, 0.0", 3),
        ("rotation", links.to_string(), "{ kind = \"constant\", value = 0.0 }] }", "{ kind = \"constant\", value = 0.0 }", 3),
        ("anchor", links.to_string(), "anchor = [0.1, 0.0, 0.0] }", "0.1, 0.0, 0.0", 3),
        ("f", ABSTRACT.to_string(), "{ kind = \"constant\", value = 0.0 }]", "{ kind = \"constant\", value = 0.0 }", 3),
        ("unit", ABSTRACT.to_string(), "unit = [0.0, 0.2, 1.0]", "0.0, 0.2, 1.0", 3),
    ]
}

#[test]
fn every_vector_field_takes_its_length() {
    let cases = vector_cases();
    let origin = std::path::Path::new("bodies/vectors.toml");
    for (field, body, written, items, n) in cases {
        let body = body.as_str();
        assert!(body.contains(written), "{field}: {written} not in its body");
        // The array's items, then one more or one fewer.
        let (head, _) = written.rsplit_once(items).unwrap();
        let longer = written.replacen(items, &format!("{items}, 7"), 1);
        let shorter_items: Vec<&str> = if items.starts_with('{') {
            vec![]
        } else {
            items.split(", ").take(n - 1).collect()
        };
        let mut variants = vec![(longer, n + 1)];
        if !shorter_items.is_empty() {
            variants.push((
                format!(
                    "{head}{}{}",
                    shorter_items.join(", "),
                    &written[head.len() + items.len()..]
                ),
                n - 1,
            ));
        }
        if field == "axis" && written.ends_with("spin") {
            // The issue's own: `axis = [0, 1, 0, 7, "junk"]`.
            variants.push(("axis = [0, 1, 0, 7, \"junk\"]\nspin".to_owned(), 5));
        }
        if field == "f" {
            // A fourth component of f (the rest of the array kept).
            variants[0] = (
                "{ kind = \"constant\", value = 0.0 }, { kind = \"constant\", value = 9.0 }]"
                    .to_owned(),
                4,
            );
        }
        for (mutated, found) in variants {
            let text = body.replacen(written, &mutated, 1);
            let e = match overturn::body::parse(&text, origin) {
                Ok(_) => panic!("{field} of length {found} accepted: {mutated}"),
                Err(e) => e.to_string(),
            };
            assert!(
                e.contains("bodies/vectors.toml")
                    && e.contains(&format!("`{field}` takes {n}"))
                    && e.contains(&format!("not {found}")),
                "{field} of length {found}: {e}"
            );
        }
        // The body as written is read.
        if let Err(e) = overturn::body::BodySpec::from_toml(body) {
            panic!("{field}: the unmutated body is refused: {e}");
        }
    }
}

/// The issue's case through the binary: exit 1, the file, the field and the length.
#[test]
fn a_rotor_axis_of_five_items_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("axis.toml");
    std::fs::write(
        &file,
        GOOD.replace(
            "axis = [0.0, 1.0, 0.0]\nspin",
            "axis = [0, 1, 0, 7, \"junk\"]\nspin",
        ),
    )
    .unwrap();
    let o = bin()
        .arg("predict")
        .arg(&file)
        .arg("--out")
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("axis.toml") && err.contains("`axis` takes 3 numbers [x, y, z], not 5"),
        "{err}"
    );
    assert!(!dir.path().join("out").exists());
}

/// `offset` places a link's shape; a link given `mass_properties` places its centre by their
/// `center`, so an offset beside them (ignored before: the same prediction with it) is refused
/// naming both; a zero offset (the default) changes nothing and is read.
#[test]
fn an_offset_beside_mass_properties_is_refused() {
    let links = format!("{GOOD}{LINKS}");
    let anchor = "mass_properties = { mass = 0.01";
    assert!(links.contains(anchor));
    let origin = std::path::Path::new("bodies/offset.toml");
    let text = links.replacen(anchor, &format!("offset = [5.0, 0.0, 0.0]\n{anchor}"), 1);
    let e = overturn::body::parse(&text, origin).unwrap_err();
    assert_eq!(e.kind(), "body.invalid.not_applicable");
    let m = e.to_string();
    assert!(
        m.contains("bodies/offset.toml: link[1].offset = [5, 0, 0]")
            && m.contains("mass_properties")
            && m.contains("center"),
        "{m}"
    );
    let zero = links.replacen(anchor, &format!("offset = [0.0, 0.0, 0.0]\n{anchor}"), 1);
    if let Err(e) = overturn::body::parse(&zero, origin) {
        assert!(!e.to_string().contains("offset"), "{e}");
    }
}

/// Messages a person can read: numbers to 7 significant digits (1e300 was written with 301
/// digits), a base of zero mass called zero, bytes that are not UTF-8 placed by line and
/// column, a 1 MB line of TOML cut.
#[test]
fn messages_are_short_and_say_what_is_wrong() {
    let origin = std::path::Path::new("bodies/m.toml");
    let msg = |text: &str| match overturn::body::parse(text, origin) {
        Ok(b) => overturn::mass_geometry::MassModel::new(&b)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default(),
        Err(e) => e.to_string(),
    };
    let m = msg(&GOOD.replace("epsilon = 1e-3", "epsilon = 1e300"));
    assert!(m.contains("experiment.epsilon = 1e300:"), "{m}");
    let m = msg(&GOOD.replace("density = 1.0", "density = 1e-320"));
    assert!(m.contains("is zero") && !m.contains("not finite"), "{m}");
    let long = GOOD.replace(
        "[base]",
        &format!("name = \"{}\" junk\n[base]", "x".repeat(1_000_000)),
    );
    let m = msg(&long);
    assert!(m.len() < 2000, "{} bytes", m.len());
    let m = msg(&GOOD.replace(
        "[base]",
        &format!("name = \"{}\"\n[base]", "é".repeat(100_000)),
    ));
    assert!(m.len() < 2000 && m.contains("name"), "{}", m.len());
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bytes.toml");
    std::fs::write(&file, b"name = \"a\"\n[base]\nx = \"\xff\"\n").unwrap();
    let m = overturn::body::load(&file).unwrap_err().to_string();
    assert!(m.contains("line 3, column 6"), "{m}");
}
