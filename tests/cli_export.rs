//! `overturn export mjcf`: the MJCF model's elements and its joint trajectories (the
//! prescribed angles and rates of rotor_case1), and an abstract body or too few rows refused.

mod common;
use common::bin;

#[test]
fn export_mjcf_writes_the_model_and_its_trajectories_and_refuses_bad_input() {
    let dir = common::bodies_dir();
    let out = tempfile::tempdir().unwrap();
    let o = bin()
        .args(["export", "mjcf"])
        .arg(dir.join("rotor_case1.toml"))
        .args(["--rows", "11", "--out"])
        .arg(out.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let xml = std::fs::read_to_string(out.path().join("rotor_case1.xml")).unwrap();
    for element in [
        r#"integrator="RK4""#,
        r#"<freejoint name="base"/>"#,
        r#"<joint name="p_upper" type="slide""#,
        r#"<joint name="r_wheel" type="hinge""#,
        r#"<motor name="r_wheel" joint="r_wheel""#,
        r#"<key name="start""#,
    ] {
        assert!(xml.contains(element), "{element} not in the MJCF");
    }
    // The trajectory: 11 times × 3 joints; the wheel's angle is φ(τ) = 15τ and its rate
    // ε·15, the balls at s = 0.3 + 0.6τ (rotor_case1.toml).
    let text = std::fs::read_to_string(out.path().join("rotor_case1_trajectory.csv")).unwrap();
    let rows: Vec<Vec<String>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect();
    assert_eq!(rows.len(), 33);
    let last_wheel = rows.iter().rev().find(|r| r[2] == "r_wheel").unwrap();
    let num = |s: &str| s.parse::<f64>().unwrap();
    assert_eq!((num(&last_wheel[0]), num(&last_wheel[1])), (1000.0, 1.0));
    assert!((num(&last_wheel[5]) - 15.0).abs() < 1e-12);
    assert!((num(&last_wheel[6]) - 0.015).abs() < 1e-15);
    let last_ball = rows.iter().rev().find(|r| r[2] == "p_upper").unwrap();
    assert!((num(&last_ball[5]) - 0.9).abs() < 1e-12);
    for (args, fragment) in [
        (vec![dir.join("abstract_linear.toml")], "abstract body"),
        (vec![dir.join("symmetric.toml")], "--rows 1: at least 2"),
    ] {
        let o = bin()
            .args(["export", "mjcf"])
            .args(&args)
            .args(["--rows", "1", "--out"])
            .arg(out.path())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(err.contains(fragment), "{fragment:?} not in {err}");
    }
}
