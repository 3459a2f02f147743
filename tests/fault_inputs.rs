//! The table of bad inputs: each gives its typed error (checked by `Error::kind`, which names the
//! kind; the message names the file, field and value), a non-zero exit from the binary, and no
//! panic.

use overturn::body::parse;
use overturn::ensemble::{measure, Engine, EnsembleOptions};
use std::path::Path;
use std::process::Command;

mod common;

/// Where the input is used: loading + mass geometry + prediction (`overturn predict`), or a
/// capture ensemble (`overturn capture`, with these flags).
enum Stage {
    Predict,
    Capture(&'static [&'static str]),
}

fn body_text(name: &str) -> String {
    std::fs::read_to_string(common::bodies_dir().join(name)).unwrap()
}

fn with(name: &str, from: &str, to: &str) -> String {
    let t = body_text(name);
    assert!(t.contains(from), "{name} has no {from:?}");
    t.replacen(from, to, 1)
}

/// The library's first error for `text` at `stage`.
fn library_kind(text: &str, stage: &Stage) -> Option<String> {
    let path = Path::new("bad.toml");
    let body = match parse(text, path) {
        Ok(b) => b,
        Err(e) => return Some(overturn::Error::from(e).kind()),
    };
    let model = match overturn::mass_geometry::MassModel::new(&body) {
        Ok(m) => m,
        Err(e) => return Some(overturn::Error::from(e).kind()),
    };
    let g0 = body.initial_g();
    if let Err(e) = overturn::theory::adiabatic::predict(&model, &g0) {
        return Some(overturn::Error::from(e).kind());
    }
    if let Stage::Capture(args) = stage {
        let delta = args
            .iter()
            .position(|a| *a == "--delta")
            .map_or(0.05, |i| args[i + 1].parse().unwrap());
        let value = |flag: &str| args.iter().position(|a| *a == flag).map(|i| args[i + 1]);
        let samples = value("--samples").map_or(8, |n| n.parse().unwrap());
        let mut opts = EnsembleOptions::default()
            .with_samples(samples)
            .unwrap()
            .with_delta(delta)
            .unwrap()
            .with_engine(Engine::Batch);
        if let Some(r) = value("--replicas") {
            match overturn::ensemble::Sampling::sobol(r.parse().unwrap()) {
                Ok(s) => opts = opts.with_sampling(s),
                Err(e) => return Some(overturn::Error::from(e).kind()),
            }
        }
        if let Err(e) = measure(&body, &opts, &|_| {}) {
            return Some(overturn::Error::from(e).kind());
        }
    }
    None
}

#[test]
fn bad_inputs_give_their_typed_errors_and_a_nonzero_exit() {
    let s = "symmetric.toml";
    let table: Vec<(&str, String, Stage, &[&str])> = vec![
        ("zero mass", with(s, "mass = 0.1", "mass = 0.0"), Stage::Predict, &["body.invalid.not_positive"]),
        ("negative mass", with(s, "mass = 0.1", "mass = -0.1"), Stage::Predict, &["body.invalid.not_positive"]),
        ("non-finite mass", with(s, "mass = 0.1", "mass = nan"), Stage::Predict, &["body.invalid.not_finite"]),
        ("zero density", with(s, "density = 1.0", "density = 0.0"), Stage::Predict, &["body.invalid.not_positive"]),
        ("infinite density", with(s, "density = 1.0", "density = inf"), Stage::Predict, &["body.invalid.not_finite"]),
        ("negative size", with(s, "[0.5, 0.8, 1.0]", "[0.5, -0.8, 1.0]"), Stage::Predict, &["body.invalid.not_positive"]),
        ("zero radius", with(s, "radius = 0.05", "radius = 0.0"), Stage::Predict, &["body.invalid.not_positive"]),
        ("unknown field", with(s, "mass = 0.1", "mass = 0.1\nmasss = 1.0"), Stage::Predict, &["body.syntax"]),
        ("TOML syntax", with(s, "[base]", "[base"), Stage::Predict, &["body.syntax"]),
        ("profile too fast for the grid (not smooth on it)",
            with(s, "s = { kind = \"linear\", value = 0.3, rate = 0.6 }", "s = { kind = \"smoothstep\", from = 0.3, to = 0.9, start = 0.5, end = 0.5000000000001 }"),
            Stage::Predict, &["body.invalid.too_fast"]),
        ("moments coincide", "[base]\nshape = { kind = \"cuboid\", half_extents = [1.0, 1.0, 1.0] }\ndensity = 1.0\n[experiment]\nepsilon = 1e-3\ng_norm = 1.0\nhorizon = 1.0\ninitial = { l = 1.0, L = 0.5 }\n".to_owned(),
            Stage::Predict, &["geometry.moments_coincide"]),
        ("moments swap order in [0, K]", body_text(s).replace("rate = 0.6", "rate = 2.0"),
            Stage::Predict, &["geometry.moments_cross", "geometry.moments_coincide"]),
        ("parts overlap",
            with(s, "direction = [0.0, -1.0, 0.0], s = { kind = \"linear\", value = 0.3", "direction = [0.0, -1.0, 0.0], s = { kind = \"linear\", value = -0.27"),
            Stage::Predict, &["geometry.overlap"]),
        ("ε = 0", with(s, "epsilon = 1e-3", "epsilon = 0.0"), Stage::Predict, &["body.invalid.out_of_range"]),
        ("ε = 1", with(s, "epsilon = 1e-3", "epsilon = 1.0"), Stage::Predict, &["body.invalid.out_of_range"]),
        ("|G| = 0", with(s, "g_norm = 1.0", "g_norm = 0.0"), Stage::Predict, &["body.invalid.not_positive"]),
        ("|G| < 0", with(s, "g_norm = 1.0", "g_norm = -1.0"), Stage::Predict, &["body.invalid.not_positive"]),
        ("initial L beyond |G|", with(s, "L = 0.2", "L = 1.5"), Stage::Predict, &["body.invalid.out_of_range"]),
        ("initial point on a separatrix", with(s, "initial = { l = 3.141592653589793, L = 0.2 }", "initial = { unit = [0.0, 1.0, 0.0] }"),
            Stage::Predict, &["theory.on_separatrix"]),
        ("disc leaving the start domain", body_text(s), Stage::Capture(&["--delta", "0.5"]), &["ensemble.disc_leaves_domain"]),
        ("horizon with no predicted crossing", with(s, "horizon = 1.0", "horizon = 0.2"),
            Stage::Capture(&[]), &["ensemble.no_predicted_crossing"]),
        ("Sobol replicas too long (2 of 70 000 starts)", body_text(s),
            Stage::Capture(&["--samples", "140000", "--sampling", "sobol", "--replicas", "2"]), &["ensemble.sampling_mismatch"]),
        ("a single Sobol replica (no interval)", body_text(s),
            Stage::Capture(&["--sampling", "sobol", "--replicas", "1"]), &["ensemble.sampling_mismatch"]),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (what, text, stage, kinds) in &table {
        let kind = library_kind(text, stage);
        assert!(
            kind.as_deref().is_some_and(|k| kinds.contains(&k)),
            "{what}: got {kind:?}, expected one of {kinds:?}"
        );
        // The binary: a message and exit 1, no panic.
        let path = dir.path().join("bad.toml");
        std::fs::write(&path, text).unwrap();
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_overturn"));
        match stage {
            Stage::Predict => cmd.arg("predict"),
            Stage::Capture(args) if args.contains(&"--samples") => cmd.arg("capture").args(*args),
            Stage::Capture(args) => cmd.args(["capture", "--samples", "8"]).args(*args),
        };
        let o = cmd
            .arg(&path)
            .arg("--out")
            .arg(dir.path())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(
            o.status.code(),
            Some(1),
            "{what}: exit {:?}, {err}",
            o.status
        );
        assert!(!err.contains("panicked"), "{what}: {err}");
        assert!(
            err.contains("bad.toml") || matches!(stage, Stage::Capture(_)),
            "{what}: the file is not named: {err}"
        );
        eprintln!(
            "{what}: {} — {}",
            kind.unwrap(),
            err.lines().last().unwrap_or("")
        );
    }
}
