//! Bodies from URDF and MJCF models (`[model]` in a body file): the shipped satellite (URDF)
//! and arm (MJCF) against the same bodies written as links in TOML, the elements skipped, and
//! every bad model refused with its file, element and line.

mod common;

use overturn::body::{load, Body};
use overturn::mass_geometry::MassModel;
use overturn::runs::predict::predict_body;
use std::path::Path;

/// The model's numbers are the TOML body's own (written from the same f64 with `repr`), and
/// the frames' turns by 90° are rounded products of cos and sin: the tensors and h agree to
/// a few ulps of their size, 1e-12 relative leaves a margin of 1000 (the issue's bound).
const IMPORT_SAME: f64 = 1e-12;

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= IMPORT_SAME * scale.max(1.0)
}

/// Same I, I′, h, principal moments and f at several τ, and the same prediction.
fn same_body(toml: &Body, model: &Body) {
    let (g, h) = (
        MassModel::new(toml).unwrap(),
        MassModel::new(model).unwrap(),
    );
    for tau in [0.0, 0.13, 0.4, 0.5, 0.61, 0.9, 1.0] {
        let (s, t) = (g.sample(tau).unwrap(), h.sample(tau).unwrap());
        let (fs, ft) = (s.frame.unwrap(), t.frame.unwrap());
        let scale = fs.inertia.amax();
        for (what, a, b) in [
            (
                "inertia",
                fs.inertia.as_slice().to_vec(),
                ft.inertia.as_slice().to_vec(),
            ),
            (
                "d_inertia",
                fs.d_inertia.as_slice().to_vec(),
                ft.d_inertia.as_slice().to_vec(),
            ),
            ("h", fs.h.as_slice().to_vec(), ft.h.as_slice().to_vec()),
            ("f", s.f.as_slice().to_vec(), t.f.as_slice().to_vec()),
            (
                "com",
                fs.com.as_slice().to_vec(),
                ft.com.as_slice().to_vec(),
            ),
        ] {
            for (x, y) in a.iter().zip(&b) {
                assert!(
                    close(*x, *y, scale),
                    "{} τ = {tau} {what}: {a:?} vs {b:?}",
                    model.name
                );
            }
        }
        assert!(close(s.moments.a, t.moments.a, scale) && close(s.moments.c, t.moments.c, scale));
    }
    let (p, q) = (
        predict_body(toml).unwrap().summary,
        predict_body(model).unwrap().summary,
    );
    for (x, y) in [
        (p.tau_star, q.tau_star),
        (p.theta_star, q.theta_star),
        (p.rho_star, q.rho_star),
        (p.p_into_d2, q.p_into_d2),
    ] {
        match (x, y) {
            (Some(x), Some(y)) => assert!(close(x, y, x.abs()), "{}: {x} vs {y}", model.name),
            // No crossing (or no formula) for both.
            (None, None) => {}
            _ => panic!("{}: {x:?} vs {y:?}", model.name),
        }
    }
}

#[test]
fn the_urdf_satellite_is_the_panels_body() {
    let model = common::shipped("satellite_urdf.toml");
    same_body(&common::shipped("panels.toml"), &model);
    // Visuals, collisions, the material, the limit, the transmission and the massless sun
    // sensor: listed, once each with a count.
    for s in [
        "visual ×2",
        "collision",
        "material",
        "transmission",
        "massless frame",
    ] {
        assert!(
            model.skipped.iter().any(|x| x == s),
            "{s} not in {:?}",
            model.skipped
        );
    }
}

#[test]
fn the_mjcf_arm_is_the_arm_body() {
    let model = common::shipped("arm_mjcf.toml");
    same_body(&common::shipped("arm.toml"), &model);
    for s in ["option", "light", "site", "actuator"] {
        assert!(
            model.skipped.iter().any(|x| x == s),
            "{s} not in {:?}",
            model.skipped
        );
    }
}

const URDF_OK: &str = r#"<robot name="r">
  <link name="base"><inertial><mass value="2"/><inertia ixx="1" iyy="0.8" izz="0.5" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="arm"><inertial><origin xyz="0.2 0 0"/><mass value="0.3"/><inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0.5 0 0"/><axis xyz="0 0 1"/></joint>
</robot>
"#;

const MJCF_OK: &str = r#"<mujoco>
  <worldbody>
    <body name="b"><freejoint/><geom type="box" size="0.5 0.4 0.3"/>
      <body name="arm" pos="0.5 0 0"><joint name="j"/><geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.05"/></body>
    </body>
  </worldbody>
</mujoco>
"#;

const SCHEDULE: &str =
    "j = { kind = \"smootherstep\", from = 0.0, to = 1.0, start = 0.1, end = 0.9 }";

/// Writes the model and a body file naming it with `schedule`; loads the body.
fn model_body(
    dir: &Path,
    name: &str,
    ext: &str,
    model: &str,
    schedule: &str,
) -> Result<Body, overturn::body::BodyError> {
    std::fs::write(dir.join(format!("{name}.{ext}")), model).unwrap();
    let text = format!(
        "[model]\nfile = \"{name}.{ext}\"\n\n[model.schedule]\n{schedule}\n\n[experiment]\nepsilon = 1e-3\ng_norm = 1.0\nhorizon = 1.0\ninitial = {{ l = 3.141592653589793, L = 0.2 }}\n"
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    load(&path)
}

/// Each bad model: its kind, and the file, element and line in the message; the binary exits 1
/// with it.
#[test]
fn bad_models_are_refused_with_file_element_and_line() {
    let dir = tempfile::tempdir().unwrap();
    // The good ones load.
    model_body(dir.path(), "urdf_ok", "urdf", URDF_OK, SCHEDULE).unwrap();
    model_body(dir.path(), "mjcf_ok", "xml", MJCF_OK, SCHEDULE).unwrap();
    // A massless link on a joint carrying a link on another joint: MuJoCo refuses it (a fixed
    // child with a mass would make it legal, and is fused into it: see
    // `a_massless_moving_link_takes_its_fixed_childs_mass`).
    let no_inertial = URDF_OK.replace(
        r#"<link name="arm"><inertial><origin xyz="0.2 0 0"/><mass value="0.3"/><inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>"#,
        r#"<link name="arm"/>
  <link name="hand"><inertial><mass value="0.1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="wrist" type="revolute"><parent link="arm"/><child link="hand"/></joint>"#,
    );
    let cases: Vec<(&str, &str, String, &str, &str, &str)> = vec![
        ("missing_inertial", "urdf", no_inertial, "j = 0.1\nwrist = 0.2", "body.model.massless_moving_body", ":3: body \"arm\""),
        ("negative_mass", "urdf", URDF_OK.replace("value=\"0.3\"", "value=\"-0.3\""), SCHEDULE, "body.model.negative_mass", ":3: <mass>"),
        ("tensor", "urdf", URDF_OK.replace("izz=\"0.02\"", "izz=\"0.5\""), SCHEDULE, "body.model.not_an_inertia", ":3: <inertia>"),
        ("unknown_joint", "urdf", URDF_OK.to_owned(), "k = 0.5", "body.model.unknown_joint", "[model.schedule] k: names no movable joint of the model (the independent ones: j)"),
        ("unscheduled", "urdf", URDF_OK.to_owned(), "", "body.model.unscheduled_joint", ":4: joint \"j\""),
        ("cycle", "urdf", URDF_OK.replace("</robot>", "  <joint name=\"back\" type=\"fixed\"><parent link=\"arm\"/><child link=\"base\"/></joint>\n</robot>"), SCHEDULE, "body.model.cycle", ":1: <robot name=\"r\">"),
        ("floating", "urdf", URDF_OK.replace("type=\"revolute\"", "type=\"floating\""), SCHEDULE, "body.model.unsupported_joint", ":4: <joint name=\"j\">"),
        ("unsupported", "xml", MJCF_OK.replace("</mujoco>", "  <equality><weld body1=\"arm\"/></equality>\n</mujoco>"), SCHEDULE, "body.model.unsupported", ":7: <weld>"),
        ("malformed", "xml", MJCF_OK.replace("</worldbody>", "</world>"), SCHEDULE, "body.model.malformed_xml", ":6: XML"),
        ("ball_then_hinge", "xml", MJCF_OK.replace("<joint name=\"j\"/>", "<joint name=\"b\" type=\"ball\"/><joint name=\"j\"/>"), "b = [0.0, 0.1, 0.0]\nj = 0.1", "body.model.ball_then_rotation", ":4: <body name=\"arm\">"),
        ("class", "xml", MJCF_OK.replace("<joint name=\"j\"/>", "<joint name=\"j\" class=\"nope\"/>"), SCHEDULE, "body.model.unknown_class", ":4: <joint name=\"j\">"),
        ("free_below", "xml", MJCF_OK.replace("<joint name=\"j\"/>", "<freejoint/>"), SCHEDULE, "body.model.unsupported_joint", ":4: <freejoint>"),
        (
            "duplicate",
            "urdf",
            URDF_OK.replace(
                "</robot>",
                "  <link name=\"arm2\"><inertial><mass value=\"0.1\"/><inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n  <joint name=\"j\" type=\"revolute\"><parent link=\"arm\"/><child link=\"arm2\"/><origin xyz=\"0.4 0 0\"/></joint>\n</robot>",
            ),
            SCHEDULE,
            "body.model.duplicate_name",
            ":6: joint \"j\"",
        ),
        (
            "zero_fromto",
            "xml",
            MJCF_OK.replace("fromto=\"0 0 0 0.4 0 0\"", "fromto=\"0.1 0 0 0.1 0 0\""),
            SCHEDULE,
            "body.model.bad_value",
            ":4: <geom>",
        ),
    ];
    for (name, ext, model, schedule, kind, where_) in cases {
        let err = model_body(dir.path(), name, ext, &model, schedule).unwrap_err();
        let msg = err.to_string();
        assert_eq!(err.kind(), kind, "{name}: {msg}");
        // The schedule's errors name the body file, the others the model.
        let file = if where_.starts_with("[model.schedule]") {
            "toml"
        } else {
            ext
        };
        assert!(msg.contains(&format!("{name}.{file}")), "{name}: {msg}");
        assert!(msg.contains(where_), "{name}: {msg} lacks {where_:?}");
        common::predict_refuses(
            &dir.path().join(format!("{name}.toml")),
            &dir.path().join("out"),
            where_,
        );
    }
}

/// Robot models' massless frames: a `world` root fixed to the real base gives way to it, a
/// massless mount on a fixed joint is folded into the link it carries, a massless tool frame is
/// dropped: the same geometry as the model written without them.
#[test]
fn massless_frames_are_folded_away() {
    let dir = tempfile::tempdir().unwrap();
    let inertial = |m: &str| {
        format!(
            r#"<inertial><origin xyz="0.1 0.05 0"/><mass value="{m}"/><inertia ixx="0.02" iyy="0.03" izz="0.04" ixy="0.001" ixz="0" iyz="0"/></inertial>"#
        )
    };
    let base = r#"<inertial><mass value="2"/><inertia ixx="1" iyy="0.8" izz="0.5" ixy="0" ixz="0" iyz="0"/></inertial>"#;
    let framed = format!(
        r#"<robot name="r">
  <link name="world"/>
  <link name="base">{base}</link>
  <link name="mount"/>
  <link name="arm">{}</link>
  <link name="tool0"/>
  <joint name="fix" type="fixed"><parent link="world"/><child link="base"/><origin xyz="1 2 3" rpy="0.1 0.2 0.3"/></joint>
  <joint name="m" type="fixed"><parent link="base"/><child link="mount"/><origin xyz="0.2 0 0" rpy="0 0 0.3"/></joint>
  <joint name="j" type="revolute"><parent link="mount"/><child link="arm"/><origin xyz="0.3 0 0" rpy="0.2 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="t" type="fixed"><parent link="arm"/><child link="tool0"/><origin xyz="0.5 0 0"/></joint>
</robot>
"#,
        inertial("0.3")
    );
    // The mount folded: the joint's origin composed with the mount's.
    let (c, s) = (0.3f64.cos(), 0.3f64.sin());
    let direct = format!(
        r#"<robot name="r">
  <link name="base">{base}</link>
  <link name="arm">{}</link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="{:?} {:?} 0" rpy="0.2 0 0.3"/><axis xyz="0 0 1"/></joint>
</robot>
"#,
        inertial("0.3"),
        0.2 + 0.3 * c,
        0.3 * s
    );
    let a = model_body(dir.path(), "framed", "urdf", &framed, SCHEDULE).unwrap();
    let b = model_body(dir.path(), "direct", "urdf", &direct, SCHEDULE).unwrap();
    for x in ["massless root", "massless frame ×2"] {
        assert!(
            a.skipped.iter().any(|s| s == x),
            "{x} not in {:?}",
            a.skipped
        );
    }
    same_tensor(&a, &b, &[0.0, 0.3, 0.7, 1.0], true);
}

/// Two bodies' inertia tensors about their centres of mass (and, with `with_h`, their parts'
/// momenta h) agree at every τ of `taus` to [`IMPORT_SAME`].
fn same_tensor(a: &Body, b: &Body, taus: &[f64], with_h: bool) {
    let (g, h) = (MassModel::new(a).unwrap(), MassModel::new(b).unwrap());
    for &tau in taus {
        let (s, t) = (
            g.sample(tau).unwrap().frame.unwrap(),
            h.sample(tau).unwrap().frame.unwrap(),
        );
        assert!(
            (s.inertia - t.inertia).amax() < IMPORT_SAME,
            "τ = {tau}: {} vs {}",
            s.inertia,
            t.inertia
        );
        if with_h {
            assert!((s.h - t.h).amax() < IMPORT_SAME, "τ = {tau}");
        }
    }
}

/// The model's bytes are part of the body's fingerprint: an altered inertial is another body.
#[test]
fn the_fingerprint_covers_the_model() {
    let dir = tempfile::tempdir().unwrap();
    let one = model_body(dir.path(), "m", "urdf", URDF_OK, SCHEDULE).unwrap();
    let two = model_body(
        dir.path(),
        "m",
        "urdf",
        &URDF_OK.replace("value=\"0.3\"", "value=\"0.31\""),
        SCHEDULE,
    )
    .unwrap();
    assert_ne!(one.hash, two.hash);
}

/// `export mjcf` of every shipped body with parts, read back through the `<body>_model.toml`
/// it writes, is the body's mass geometry (I, I′, h, f, centre of mass at seven τ) and
/// prediction to 1e-12: balls come back as links on slides, rotors as links on hinges.
#[test]
fn every_exported_mjcf_reads_back_as_its_body() {
    let dir = tempfile::tempdir().unwrap();
    let mut checked = 0;
    // The shipped bodies and the test models (bodies of several joints, couplings, meshes).
    let tests = ["figure", "probe", "gripper", "rover", "linkage"]
        .map(|n| models().join(format!("{n}.toml")));
    for path in common::shipped_bodies().into_iter().chain(tests) {
        let body = load(&path).unwrap();
        if body.kind != overturn::body::Kind::Multibody {
            continue;
        }
        overturn::runs::ExportMjcf {
            body: path.clone(),
            eps: None,
            dt: overturn::mujoco::mjcf::DEFAULT_TIMESTEP,
            rows: 3,
            out: dir.path().to_path_buf(),
        }
        .execute(&mut overturn::output::Provenance::default())
        .unwrap();
        let back = load(&dir.path().join(format!("{}_model.toml", body.name))).unwrap();
        same_body(&body, &back);
        checked += 1;
    }
    assert!(checked >= 15, "{checked} bodies");
}

/// The folder of the test models written for these tests.
fn models() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/models")
}

/// A misspelt attribute or element where the mass geometry is decided is refused, naming the
/// file, the line, the element and the closest known name; MJCF everywhere (MuJoCo's schema
/// refuses them), URDF in the elements that decide the mass geometry.
#[test]
fn misspellings_are_refused_with_the_closest_name() {
    let dir = tempfile::tempdir().unwrap();
    let cases: Vec<(&str, &str, String, &str, &str)> = vec![
        ("rpyy", "urdf", URDF_OK.replace("<origin xyz=\"0.5 0 0\"/>", "<origin xyz=\"0.5 0 0\" rpyy=\"0 0 1\"/>"), "body.model.unknown_attribute", ":4: <origin>: `rpyy` is not an attribute of <origin> in URDF (did you mean `rpy`?)"),
        ("xyzz", "urdf", URDF_OK.replace("<axis xyz=\"0 0 1\"/>", "<axis xyzz=\"0 0 1\"/>"), "body.model.unknown_attribute", "(did you mean `xyz`?)"),
        ("masss", "urdf", URDF_OK.replace("<mass value=\"0.3\"/>", "<mass value=\"0.3\"/><masss value=\"1\"/>"), "body.model.unknown_element", ":3: <masss>: <masss> is not an element of <inertial> in URDF (did you mean `mass`?)"),
        ("inertal", "urdf", URDF_OK.replace("<link name=\"base\"><inertial>", "<link name=\"base\"><inertal/><inertial>"), "body.model.unknown_element", "(did you mean `inertial`?)"),
        ("eulr", "xml", MJCF_OK.replace("<body name=\"arm\" pos=\"0.5 0 0\">", "<body name=\"arm\" pos=\"0.5 0 0\" eulr=\"0 0 1\">"), "body.model.unknown_attribute", ":4: <body name=\"arm\">: `eulr` is not an attribute of <body> in MuJoCo's schema, which refuses it (did you mean `euler`?)"),
        ("poss", "xml", MJCF_OK.replace("<geom type=\"box\"", "<geom poss=\"0 0 1\" type=\"box\""), "body.model.unknown_attribute", "(did you mean `pos`?)"),
        ("inertial_child", "xml", MJCF_OK.replace("<joint name=\"j\"/>", "<joint name=\"j\"/><inertial pos=\"0 0 0\" mass=\"1\" diaginertia=\"1 1 1\"><foo/></inertial>"), "body.model.unknown_element", ":4: <foo>: <foo> is not an element of <inertial>"),
        ("frame_attr", "xml", MJCF_OK.replace("<body name=\"arm\" pos=\"0.5 0 0\">", "<frame poss=\"1 0 0\"><body name=\"arm\" pos=\"0.5 0 0\">").replace("</body>\n    </body>", "</body></frame>\n    </body>"), "body.model.unknown_attribute", "`poss` is not an attribute of <frame>"),
        ("actuator_attr", "xml", MJCF_OK.replace("</mujoco>", "  <actuator><motor joint=\"j\" gearr=\"2\"/></actuator>\n</mujoco>"), "body.model.unknown_attribute", "(did you mean `gear`?)"),
    ];
    for (name, ext, model, kind, expected) in cases {
        let err = model_body(dir.path(), name, ext, &model, SCHEDULE).unwrap_err();
        let msg = err.to_string();
        assert_eq!(err.kind(), kind, "{name}: {msg}");
        assert!(msg.contains(&format!("{name}.{ext}")), "{name}: {msg}");
        assert!(msg.contains(expected), "{name}: {msg} lacks {expected:?}");
    }
}

/// What changes no mass is skipped and listed, never refused: the rover's URDF extensions
/// (gazebo, transmission, pybullet's contact, Drake's elements and frame, joint_properties,
/// self_collision_checking, MuJoCo's block) and its mass-0 placeholders; the MJCF figure's
/// tendons, actuators, sensors, contacts and keyframe.
#[test]
fn what_changes_no_mass_is_listed_not_refused() {
    let rover = load(&models().join("rover.toml")).unwrap();
    for s in [
        "gazebo (extension)",
        "transmission",
        "contact (extension)",
        "drake:collision_filter_group (extension)",
        "frame (extension)",
        "joint_properties (extension)",
        "self_collision_checking (extension)",
        "mujoco (extension)",
    ] {
        assert!(
            rover.skipped.iter().any(|x| x == s),
            "{s} not in {:?}",
            rover.skipped
        );
    }
    assert!(
        rover
            .skipped
            .iter()
            .any(|x| x.starts_with("link \"imu_mount\": mass 0 with a non-zero tensor")),
        "{:?}",
        rover.skipped
    );
    let figure = load(&models().join("figure.toml")).unwrap();
    for s in [
        "tendon",
        "actuator",
        "sensor",
        "contact",
        "keyframe",
        "geom outside inertiagrouprange",
    ] {
        assert!(
            figure.skipped.iter().any(|x| x == s),
            "{s} not in {:?}",
            figure.skipped
        );
    }
}

/// A mass-0 placeholder with a tensor keeps its tensor (MuJoCo's reading): the rover differs
/// from itself with the placeholder's tensor set to 0 by exactly that tensor, turned by the
/// mount's rpy (0.2 about x) and moved by nothing (a tensor without mass has no parallel-axis
/// term), in the chassis frame at every τ.
#[test]
fn a_mass_0_placeholder_keeps_its_tensor() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(models().join("rover.urdf")).unwrap();
    let zeroed = text.replace(
        r#"<inertia ixx="0.001" iyy="0.002" izz="0.0025" ixy="0" ixz="0" iyz="0"/>"#,
        r#"<inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/>"#,
    );
    assert_ne!(text, zeroed);
    let schedule = "mast_tilt = { kind = \"smootherstep\", from = 0.0, to = 1.0, start = 0.1, end = 0.9 }\nsteer_l = { kind = \"sine\", amplitude = 0.5, period = 0.5 }";
    let with = model_body(dir.path(), "with", "urdf", &text, schedule).unwrap();
    let without = model_body(dir.path(), "without", "urdf", &zeroed, schedule).unwrap();
    let r = nalgebra::Rotation3::from_euler_angles(0.2, 0.0, 0.0);
    let own = r.matrix()
        * nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(0.001, 0.002, 0.0025))
        * r.matrix().transpose();
    let (g, h) = (
        MassModel::new(&with).unwrap(),
        MassModel::new(&without).unwrap(),
    );
    for tau in [0.0, 0.5, 1.0] {
        let (a, b) = (
            g.sample(tau).unwrap().frame.unwrap(),
            h.sample(tau).unwrap().frame.unwrap(),
        );
        let d = a.inertia - b.inertia - own;
        assert!(d.amax() < IMPORT_SAME, "τ = {tau}: {d}");
    }
}

/// A coupled joint follows its master; a schedule that names it too is taken where it agrees
/// with the coupling (the gripper's finger written out as the same polynomial of the wrist's
/// ramp) and refused where it parts, naming the coupling and the first τ.
#[test]
fn a_coupled_joint_takes_only_an_agreeing_schedule() {
    let dir = tempfile::tempdir().unwrap();
    let model = std::fs::read_to_string(models().join("gripper.xml")).unwrap();
    let base = "boom = { kind = \"smootherstep\", from = 0.0, to = 1.0, start = 0.1, end = 0.9 }\nreach = { kind = \"sine\", amplitude = 0.05, period = 0.5 }\nwrist = { kind = \"smootherstep\", from = 0.1, to = 1.6, start = 0.2, end = 0.8 }";
    let plain = model_body(dir.path(), "plain", "xml", &model, base).unwrap();
    // finger_a = ref + poly(wrist − ref_wrist) = 0.005 + 0.002 + 0.03 x − 0.01 x², x the ramp
    // from 0 to 1.5.
    let agreeing = format!("{base}\nfinger_a = {{ kind = \"polynomial\", coefficients = [0.007, 0.03, -0.01], of = {{ kind = \"smootherstep\", from = 0.0, to = 1.5, start = 0.2, end = 0.8 }} }}");
    let same = model_body(dir.path(), "agreeing", "xml", &model, &agreeing).unwrap();
    same_tensor(&plain, &same, &[0.0, 0.3, 0.6, 1.0], true);
    let parting = format!("{base}\nfinger_a = 0.0");
    let err = model_body(dir.path(), "parting", "xml", &model, &parting).unwrap_err();
    let msg = err.to_string();
    assert_eq!(err.kind(), "body.model.coupled_schedule", "{msg}");
    for part in [
        "parting.toml",
        "[model.schedule] finger_a",
        "<equality><joint joint1=\"finger_a\">",
        "at τ = 0:",
        "0.007",
    ] {
        assert!(msg.contains(part), "{msg} lacks {part:?}");
    }
}

/// The couplings' own faults: a coupling naming a joint the model lacks, a loop of couplings.
#[test]
fn broken_couplings_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let model = std::fs::read_to_string(models().join("gripper.xml")).unwrap();
    let schedule = "boom = 0.1\nreach = 0.0\nwrist = 0.3";
    let missing = model.replace("joint2=\"wrist\"", "joint2=\"wrsit\"");
    let err = model_body(dir.path(), "missing", "xml", &missing, schedule).unwrap_err();
    assert_eq!(err.kind(), "body.model.unknown_joint", "{err}");
    assert!(err.to_string().contains("\"wrsit\""), "{err}");
    let looped = model.replace(
        "<joint name=\"open\" joint1=\"finger_a\" joint2=\"wrist\"",
        "<joint name=\"open\" joint1=\"finger_a\" joint2=\"finger_b\"",
    );
    let err = model_body(dir.path(), "looped", "xml", &looped, schedule).unwrap_err();
    assert_eq!(err.kind(), "body.model.coupling_loop", "{err}");
}

/// Loop closures: the linkage's connect and weld hold under its schedule (the couplings keep
/// the parallelogram closed); a coupler turned back by 0.9 of the crank instead of all of it
/// opens the loop, refused naming the connect, its line and the first τ.
#[test]
fn loop_closures_hold_or_the_body_is_refused() {
    let ok = load(&models().join("linkage.toml")).unwrap();
    assert_eq!(ok.spec.closures.len(), 2);
    MassModel::new(&ok).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let model = std::fs::read_to_string(models().join("linkage.xml")).unwrap();
    let broken = model.replace("polycoef=\"0 -1 0 0 0\"", "polycoef=\"0 -0.9 0 0 0\"");
    assert_ne!(broken, model);
    let body = model_body(
        dir.path(),
        "broken",
        "xml",
        &broken,
        "crank_a = { kind = \"smootherstep\", from = 0.0, to = 1.2, start = 0.1, end = 0.9 }",
    )
    .unwrap();
    let err = MassModel::new(&body).unwrap_err();
    let msg = err.to_string();
    assert_eq!(err.kind(), "geometry.closure_broken", "{msg}");
    for part in [
        "broken.xml:33: <connect body1=\"coupler\" body2=\"crank_b\">",
        "at τ = 0.1",
        "apart",
    ] {
        assert!(msg.contains(part), "{msg} lacks {part:?}");
    }
    // To the world: a free body cannot be pinned.
    let pinned = model.replace(
        "<connect body1=\"coupler\" body2=\"crank_b\"",
        "<connect body1=\"coupler\"",
    );
    let err = model_body(dir.path(), "pinned", "xml", &pinned, "crank_a = 0.1").unwrap_err();
    assert!(err.to_string().contains("pins the body in space"), "{err}");
}

/// What other readers take and MuJoCo takes too: a root of mass 0 with a tensor (pybullet's
/// kuka), a `spherical` URDF joint (a ball), pybullet's `concave` and `twist` attributes, a NUL
/// byte ending the file and an XML declaration after a blank line (MuJoCo's tinyxml2 reads
/// both).
#[test]
fn what_other_readers_take_is_taken() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "\n<?xml version=\"1.0\"?>\n{}\0garbage after the end",
        URDF_OK
            .replace(
                "<link name=\"base\"><inertial><mass value=\"2\"/>",
                "<link name=\"base\" concave=\"yes\"><inertial><mass value=\"0\"/>"
            )
            .replace(
                "</robot>",
                "  <link name=\"tip\"><inertial><mass value=\"0.1\"/><inertia ixx=\"0.001\" iyy=\"0.001\" izz=\"0.001\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n  <joint name=\"ball\" type=\"spherical\"><parent link=\"arm\"/><child link=\"tip\"/><origin xyz=\"0.4 0 0\"/><limit lower=\"0\" upper=\"1\" twist=\"0.5\" effort=\"1\" velocity=\"1\"/></joint>\n</robot>"
            )
    );
    let schedule = format!(
        "{SCHEDULE}\nball = [0.1, {{ kind = \"sine\", amplitude = 0.2, period = 0.5 }}, 0.0]"
    );
    let body = model_body(dir.path(), "others", "urdf", &text, &schedule).unwrap();
    assert_eq!(
        body.spec
            .base
            .as_ref()
            .unwrap()
            .mass_properties
            .as_ref()
            .unwrap()
            .mass,
        0.0
    );
    assert!(matches!(
        body.spec.link.last().unwrap().joint,
        overturn::body::JointSpec::Spherical { .. }
    ));
    let g = MassModel::new(&body).unwrap();
    // The base's tensor without mass: the total mass is the links'.
    let s = g.sample(0.0).unwrap();
    assert!(s.moments.a > s.moments.b && s.moments.b > s.moments.c);
}

/// A world of several bodies: the base named by `[model] root`, the others skipped; without it
/// refused with the hint. A root tied to the world by joints (a planar walker's slides and
/// hinge) is the free base, its joints skipped and listed.
#[test]
fn the_root_is_chosen_and_its_world_joints_skipped() {
    let dir = tempfile::tempdir().unwrap();
    let scene = MJCF_OK.replace(
        "</worldbody>",
        "  <body name=\"ball\" pos=\"3 0 0\"><freejoint/><geom size=\"0.1\"/></body>\n  </worldbody>",
    );
    let err = model_body(dir.path(), "scene", "xml", &scene, SCHEDULE).unwrap_err();
    assert!(err.to_string().contains("root = \"…\" in [model]"), "{err}");
    let chosen = scene.clone();
    std::fs::write(dir.path().join("chosen.xml"), &chosen).unwrap();
    let text = format!(
        "[model]\nfile = \"chosen.xml\"\nroot = \"b\"\n\n[model.schedule]\n{SCHEDULE}\n\n[experiment]\nepsilon = 1e-3\ng_norm = 1.0\nhorizon = 1.0\ninitial = {{ l = 3.141592653589793, L = 0.2 }}\n"
    );
    std::fs::write(dir.path().join("chosen.toml"), text).unwrap();
    let a = load(&dir.path().join("chosen.toml")).unwrap();
    let b = model_body(dir.path(), "plain", "xml", MJCF_OK, SCHEDULE).unwrap();
    assert!(
        a.skipped
            .iter()
            .any(|s| s.starts_with("another world body")),
        "{:?}",
        a.skipped
    );
    same_tensor(&a, &b, &[0.0, 0.5, 1.0], false);
    // A planar root: the same body as with a free joint.
    let planar = MJCF_OK.replace(
        "<freejoint/>",
        "<joint name=\"rootx\" type=\"slide\" axis=\"1 0 0\"/><joint name=\"rooty\" axis=\"0 1 0\"/>",
    );
    let p = model_body(dir.path(), "planar", "xml", &planar, SCHEDULE).unwrap();
    assert!(
        p.skipped
            .iter()
            .any(|s| s.starts_with("root joint to the world")),
        "{:?}",
        p.skipped
    );
    same_tensor(&p, &b, &[0.5], false);
}

/// A URDF hung from a massless `world` link by a revolute joint: the hung link is the free
/// base (its joint to the world skipped, a schedule entry for it passed over), the same body
/// as the model without the world link.
#[test]
fn a_robot_hung_from_the_world_is_free() {
    let dir = tempfile::tempdir().unwrap();
    let hung = URDF_OK.replace(
        "<robot name=\"r\">",
        "<robot name=\"r\">\n  <link name=\"world\"/>\n  <joint name=\"pin\" type=\"revolute\"><parent link=\"world\"/><child link=\"base\"/><axis xyz=\"0 1 0\"/></joint>",
    );
    let a = model_body(
        dir.path(),
        "hung",
        "urdf",
        &hung,
        &format!("{SCHEDULE}\npin = 0.3"),
    )
    .unwrap();
    let b = model_body(dir.path(), "free", "urdf", URDF_OK, SCHEDULE).unwrap();
    assert!(
        a.skipped
            .iter()
            .any(|s| s.starts_with("joint to a massless root")),
        "{:?}",
        a.skipped
    );
    same_tensor(&a, &b, &[0.0, 0.5, 1.0], false);
}

/// A body file naming `model` (in `dir`) with the schedule `schedule`.
fn body_naming(dir: &Path, model: &str, schedule: &str) -> std::path::PathBuf {
    let path = dir.join(format!("{model}.toml"));
    std::fs::write(
        &path,
        format!(
            "[model]\nfile = \"{model}\"\n\n[model.schedule]\n{schedule}\n[experiment]\nepsilon = 1e-3\ng_norm = 1.0\nhorizon = 1.0\ninitial = {{ l = 3.141592653589793, L = 0.2 }}\n"
        ),
    )
    .unwrap();
    path
}

/// An MJCF whose base holds `n` bodies nested in each other (each with a small ball): the
/// deepest ball's element is `n + 4` levels deep (mujoco, worldbody, base, n bodies, geom).
fn nested_mjcf(n: usize) -> String {
    let mut s = String::from("<mujoco model=\"deep\"><worldbody><body name=\"base\"><freejoint/><geom type=\"box\" size=\"0.5 0.8 1.0\" density=\"1\"/>");
    for i in 0..n {
        s.push_str(&format!(
            "<body name=\"b{i}\" pos=\"0 0 0.01\"><geom type=\"sphere\" size=\"0.01\" density=\"1\"/>"
        ));
    }
    s.push_str(&"</body>".repeat(n));
    s.push_str("</body></worldbody></mujoco>");
    s
}

/// A URDF chain of `n` links on `kind` joints (`j1` … `j{n-1}`); where `mimic`, each joint
/// but the last follows the next one (a chain of couplings n − 2 long, resolved from its end).
fn chain_urdf(n: usize, kind: &str, mimic: bool) -> String {
    let mut s = String::from("<robot name=\"chain\"><link name=\"l0\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" iyy=\"2\" izz=\"2.5\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n");
    for i in 1..n {
        let m = if mimic && i + 1 < n {
            format!("<mimic joint=\"j{}\" multiplier=\"1.0001\"/>", i + 1)
        } else {
            String::new()
        };
        s.push_str(&format!("<link name=\"l{i}\"><inertial><mass value=\"0.001\"/><inertia ixx=\"1e-6\" iyy=\"1e-6\" izz=\"1e-6\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n<joint name=\"j{i}\" type=\"{kind}\"><parent link=\"l{}\"/><child link=\"l{i}\"/><origin xyz=\"0 0 0.001\"/><axis xyz=\"0 0 1\"/>{m}</joint>\n", i - 1));
    }
    s.push_str("</robot>");
    s
}

/// MJCF nesting: 499 levels are read (MuJoCo's XML reader takes them), 500 and 8,000 are
/// refused by one depth check before anything recurses on the tree, with the depth and the
/// limit in the message (8,000 overflowed the stack before the bound).
#[test]
fn mjcf_nesting_is_bounded_by_one_depth_limit() {
    let dir = tempfile::tempdir().unwrap();
    for (n, ok) in [(495usize, true), (496, false), (8000, false)] {
        let model = format!("deep{n}.xml");
        std::fs::write(dir.path().join(&model), nested_mjcf(n)).unwrap();
        let body = body_naming(dir.path(), &model, "");
        let deepest = n + 4;
        match load(&body) {
            Ok(b) => {
                assert!(ok, "{deepest} levels read");
                assert_eq!(deepest, overturn::body::import::xml::MAX_DEPTH);
                let model = MassModel::new(&b).unwrap();
                let _ = overturn::theory::adiabatic::predict(&model, &b.initial_g());
            }
            Err(e) => {
                let m = e.to_string();
                assert!(!ok, "{deepest} levels refused: {m}");
                assert!(
                    m.contains("elements nested 500 deep")
                        && m.contains("more than 499 levels")
                        && m.contains(&model),
                    "{m}"
                );
            }
        }
    }
}

/// A URDF chain of 100,000 links (its links flat in the file, the tree built by the reader)
/// on fixed joints (fused into one base) and on revolute joints (100,000 links validated):
/// read in time proportional to its size (no overflow, no quadratic search; reading took
/// minutes at 10,000 links when each line number was counted from the file's start), and
/// described in 100,000 lines (the indentation capped).
#[test]
fn a_urdf_chain_of_100000_links_is_read_without_recursion() {
    let dir = tempfile::tempdir().unwrap();
    let n = 100_000;
    std::fs::write(dir.path().join("fixed.urdf"), chain_urdf(n, "fixed", false)).unwrap();
    let b = load(&body_naming(dir.path(), "fixed.urdf", "")).unwrap();
    assert!(b.spec.link.is_empty());
    let model = MassModel::new(&b).unwrap();
    let _ = overturn::theory::adiabatic::predict(&model, &b.initial_g());
    std::fs::write(
        dir.path().join("hinged.urdf"),
        chain_urdf(n, "revolute", false),
    )
    .unwrap();
    let schedule: String = (1..n).map(|i| format!("j{i} = 0.0\n")).collect();
    let b = load(&body_naming(dir.path(), "hinged.urdf", &schedule)).unwrap();
    assert_eq!(b.spec.link.len(), n - 1);
    let order = overturn::body::link_order(&b.spec.link);
    assert!(order
        .iter()
        .enumerate()
        .all(|(k, (_, p))| p.is_none_or(|p| p < k)));
    let d = overturn::body::import::describe::describe(&dir.path().join("hinged.urdf"), None, None)
        .unwrap();
    let text = d.to_string();
    assert!(
        text.lines().count() > 2 * (n - 1),
        "one line a body and a joint"
    );
    // About 230 bytes a link (its body line and its joint line); indented by depth, 10¹⁰.
    assert!(text.len() < 1000 * n, "{} bytes", text.len());
}

/// A chain of couplings (each joint following the next) is bounded before it is resolved by
/// recursion: 64 couplings are read, 65 and 99,998 refused naming the limit (a reversed mimic
/// chain of 100,000 links overflowed the stack).
#[test]
fn a_chain_of_couplings_is_bounded() {
    let dir = tempfile::tempdir().unwrap();
    for (n, ok) in [(66usize, true), (67, false), (100_000, false)] {
        let model = format!("mimic{n}.urdf");
        std::fs::write(dir.path().join(&model), chain_urdf(n, "revolute", true)).unwrap();
        let last = format!("j{} = 0.001\n", n - 1);
        match load(&body_naming(dir.path(), &model, &last)) {
            Ok(b) => {
                assert!(ok, "{n} links read");
                MassModel::new(&b).unwrap();
            }
            Err(e) => {
                let m = e.to_string();
                assert!(!ok && m.contains("more than 64 couplings"), "{n}: {m}");
            }
        }
    }
}
