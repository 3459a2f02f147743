//! Settings that do not apply to the chosen engine or integrator: each kind refused naming
//! both (the flag given and the one that makes it inapplicable), exit 1, nothing written; the
//! same flag where it applies is accepted.

mod common;
use common::{bin, body_file};

/// (command, body, flags, the refusal's words): one per kind of inapplicable setting.
const CASES: &[(&str, &str, &[&str], &str)] = &[
    (
        "reduced",
        "symmetric",
        &["--scheme", "strang"],
        "--scheme does not apply to --integrator dop853",
    ),
    (
        "reduced",
        "symmetric",
        &["--dt", "0.01"],
        "--dt does not apply to --integrator dop853",
    ),
    (
        "reduced",
        "symmetric",
        &["--integrator", "fixed", "--rtol", "1e-8"],
        "--rtol does not apply to --integrator fixed",
    ),
    (
        "capture",
        "rotor_case1",
        &["--engine", "batch", "--integrator", "fixed"],
        "--integrator does not apply to --engine batch",
    ),
    (
        "capture",
        "rotor_case1",
        &["--engine", "batch", "--rtol", "1e-8"],
        "--rtol does not apply to --engine batch",
    ),
    (
        "capture",
        "rotor_case1",
        &["--engine", "rapier", "--rtol", "1e-8"],
        "--rtol does not apply to --engine rapier",
    ),
    (
        "capture",
        "rotor_case1",
        &["--engine", "reduced", "--full-dt", "1e-3"],
        "--full-dt does not apply to --engine reduced",
    ),
    (
        "capture",
        "rotor_case1",
        &["--engine", "batch", "--mujoco-dt", "0.1"],
        "--mujoco-dt does not apply to --engine batch",
    ),
    (
        "capture",
        "rotor_case1",
        &["--engine", "rapier", "--dt", "0.01"],
        "--dt does not apply to --engine rapier",
    ),
    (
        "capture",
        "rotor_case1",
        &["--engine", "reduced", "--dt", "0.01"],
        "--dt does not apply to --integrator dop853",
    ),
    (
        "capture",
        "rotor_case1",
        &[
            "--engine",
            "reduced",
            "--integrator",
            "fixed",
            "--rtol",
            "1e-8",
        ],
        "--rtol does not apply to --integrator fixed",
    ),
    (
        "itinerary",
        "rotor_case1",
        &["--engine", "reduced", "--dt", "0.1"],
        "--dt does not apply to --engine reduced",
    ),
    (
        "itinerary",
        "rotor_case1",
        &["--engine", "batch", "--full-dt", "1e-3"],
        "--full-dt does not apply to --engine batch",
    ),
    (
        "full",
        "symmetric",
        &["--engine", "mujoco", "--substeps", "2"],
        "--substeps does not apply to --engine mujoco",
    ),
    (
        "full",
        "symmetric",
        &["--engine", "mujoco", "--link-motor-stiffness", "1e5"],
        "--link-motor-stiffness does not apply to --engine mujoco",
    ),
    (
        "full",
        "symmetric",
        &["--mujoco-dt", "0.01"],
        "--mujoco-dt does not apply to --engine rapier",
    ),
    (
        "compare",
        "symmetric",
        &["--mujoco-dt", "0.01"],
        "--mujoco-dt does not apply to --engines rapier",
    ),
];

#[test]
fn a_setting_that_does_not_apply_is_refused_naming_both() {
    for (command, body, args, fragment) in CASES {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("o");
        let o = bin()
            .arg(command)
            .arg(body_file(body))
            .args(*args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{command} {args:?}: {err}");
        assert!(
            err.contains(fragment),
            "{command} {args:?}: {fragment:?} not in {err}"
        );
        assert!(!out.exists(), "{command} {args:?}: a refused run wrote");
    }
}

/// The same settings where they apply run (defaults never count as given).
#[test]
fn a_setting_where_it_applies_is_accepted() {
    let tmp = tempfile::tempdir().unwrap();
    for args in [
        &[
            "--integrator",
            "fixed",
            "--scheme",
            "strang",
            "--dt",
            "0.01",
        ][..],
        &["--integrator", "dop853", "--rtol", "1e-8"][..],
    ] {
        let o = bin()
            .args(["reduced", "--eps", "4e-3", "--rows", "3"])
            .arg(body_file("symmetric"))
            .args(args)
            .arg("--out")
            .arg(tmp.path())
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let o = bin()
        .args([
            "capture",
            "--engine",
            "batch",
            "--dt",
            "0.05",
            "--samples",
            "16",
        ])
        .arg(body_file("rotor_case1"))
        .arg("--out")
        .arg(tmp.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
