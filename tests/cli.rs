//! The `overturn` binary: every shipped body runs through `predict` and writes its tables;
//! malformed bodies give a message naming the file, the field and the value, and a non-zero
//! exit, never a panic.

use std::path::Path;

mod common;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_overturn"))
}

#[test]
fn every_shipped_body_predicts_and_writes_its_tables() {
    let out = tempfile::tempdir().unwrap();
    for path in common::shipped_bodies() {
        let o = bin()
            .arg("predict")
            .arg(&path)
            .arg("--out")
            .arg(out.path())
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success(),
            "{}: {}",
            path.display(),
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(stdout.contains("τ* = "), "{}: {stdout}", path.display());
        let body = overturn::body::load(&path).unwrap();
        let run = overturn::experiment::predict_body(&body).unwrap();
        // The summary file holds the library's prediction.
        let summary =
            std::fs::read_to_string(out.path().join(format!("{}_predict.csv", body.name))).unwrap();
        let mut rdr = csv::Reader::from_reader(summary.as_bytes());
        let headers = rdr.headers().unwrap().clone();
        let rows: Vec<csv::StringRecord> = rdr.records().map(|r| r.unwrap()).collect();
        assert_eq!(rows.len(), 1);
        let col = |name: &str| {
            let i = headers
                .iter()
                .position(|h| h == name)
                .unwrap_or_else(|| panic!("no column {name}"));
            rows[0][i].to_owned()
        };
        let tau_star: f64 = col("tau_star").parse().unwrap();
        assert_eq!(tau_star, run.prediction.crossing.unwrap().tau_star);
        for name in ["i0", "theta_star", "rho_star"] {
            assert!(!col(name).is_empty(), "{}: empty {name}", path.display());
        }
        // The paper's columns are filled where its formula covers the start (D1 or D4, S
        // growing at τ*) and empty elsewhere (inward: a start in D2 that must leave).
        let paper = run.prediction.crossing.unwrap().capture.is_some();
        for name in ["case", "k", "p_into_d2", "p_into_d3"] {
            assert_eq!(
                col(name).is_empty(),
                !paper,
                "{}: column {name}",
                path.display()
            );
        }
        // The itinerary table: the final domains' probabilities sum to 1 and are the
        // library's (written with round-trip precision).
        let it = std::fs::read_to_string(
            out.path()
                .join(format!("{}_predict_itinerary.csv", body.name)),
        )
        .unwrap();
        let mut rdr = csv::Reader::from_reader(it.as_bytes());
        let finals: Vec<(String, f64)> = rdr
            .records()
            .map(|r| r.unwrap())
            .filter(|r| &r[1] == "final")
            .map(|r| (r[3].to_owned(), r[8].parse().unwrap()))
            .collect();
        let total: f64 = finals.iter().map(|f| f.1).sum();
        assert!(
            (total - 1.0).abs() < 1e-12,
            "{}: {finals:?}",
            path.display()
        );
        for (d, p) in &finals {
            let lib = [
                overturn::rigid::Domain::D1,
                overturn::rigid::Domain::D2,
                overturn::rigid::Domain::D3,
                overturn::rigid::Domain::D4,
            ]
            .into_iter()
            .find(|x| x.to_string() == *d)
            .map(|x| run.itinerary.final_probability(x))
            .unwrap();
            assert_eq!(*p, lib, "{}: final {d}", path.display());
        }
        // The slow table covers [0, K] with A > B > C on every row.
        let slow =
            std::fs::read_to_string(out.path().join(format!("{}_slow.csv", body.name))).unwrap();
        let mut rdr = csv::Reader::from_reader(slow.as_bytes());
        let h = rdr.headers().unwrap().clone();
        assert_eq!(
            h.iter().collect::<Vec<_>>(),
            ["tau", "a", "b", "c", "s", "s_tilde", "theta", "rho", "f1", "f2", "f3"]
        );
        let recs: Vec<Vec<f64>> = rdr
            .records()
            .map(|r| r.unwrap().iter().map(|x| x.parse().unwrap()).collect())
            .collect();
        assert_eq!(recs.len(), overturn::experiment::SLOW_TABLE_INTERVALS + 1);
        assert_eq!(recs[0][0], 0.0);
        assert_eq!(recs.last().unwrap()[0], body.spec.experiment.horizon);
        for r in &recs {
            assert!(
                r[1] > r[2] && r[2] > r[3],
                "{}: moments not ordered at τ = {}",
                path.display(),
                r[0]
            );
        }
    }
}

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
    let pa = overturn::experiment::predict_body(&overturn::body::load(&a).unwrap()).unwrap();
    let pb = overturn::experiment::predict_body(&overturn::body::load(&b).unwrap()).unwrap();
    assert_eq!(pa.prediction.start, pb.prediction.start);
    assert!((pa.prediction.i0 - pb.prediction.i0).abs() <= 4.0 * f64::EPSILON * pb.prediction.i0);
}

#[test]
fn overturn_times_rejects_a_disc_leaving_the_domain() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/symmetric.toml");
    for (radius, fragment) in [
        ("10", "|L| = "),
        ("0.3", "must lie inside the start domain"),
    ] {
        let o = bin()
            .args(["overturn-times", "--samples", "50", "--delta", radius])
            .arg(&path)
            .arg("--out")
            .arg(tempfile::tempdir().unwrap().path())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "radius {radius}: {err}");
        assert!(err.contains(fragment), "radius {radius}: {err}");
    }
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

/// |G| along a CSV trajectory: DOP853 at rtol 1e-12 and the splitting keep it to ~1e-11 over
/// the run (`docs/reduced-model.md`, § Cost and accuracy per trajectory); the bound allows 100×.
const CSV_G_DRIFT: f64 = 1e-9;

#[test]
fn reduced_writes_trajectory_transitions_and_summary() {
    let out = tempfile::tempdir().unwrap();
    for (body, integrator) in [
        ("symmetric", "dop853"),
        ("symmetric", "fixed"),
        ("abstract_linear", "fixed"),
    ] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("bodies/{body}.toml"));
        let o = bin()
            .args([
                "reduced",
                "--eps",
                "4e-3",
                "--rows",
                "500",
                "--integrator",
                integrator,
            ])
            .arg(&path)
            .arg("--out")
            .arg(out.path())
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{body} {integrator}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let stem = out.path().join(format!("{body}_reduced_{integrator}"));
        let traj = std::fs::read_to_string(stem.with_extension("csv")).unwrap();
        let mut rdr = csv::Reader::from_reader(traj.as_bytes());
        assert_eq!(
            rdr.headers().unwrap().iter().collect::<Vec<_>>(),
            ["t", "tau", "g1", "g2", "g3", "g_norm", "h0", "e", "action", "domain", "l", "L"]
        );
        let rows: Vec<Vec<f64>> = rdr
            .records()
            .map(|r| r.unwrap().iter().map(|x| x.parse().unwrap()).collect())
            .collect();
        // 500 intervals of [0, K]: 501 rows, the last at τ = K exactly.
        assert_eq!(rows.len(), 501, "{body} {integrator}");
        assert_eq!(rows.last().unwrap()[1], 1.0, "{body} {integrator}: last τ");
        // The run starts in D1 and is in D2 or D3 at the end; |G| is conserved along it.
        assert_eq!(rows[0][9], 1.0);
        assert!(
            [2.0, 3.0].contains(&rows.last().unwrap()[9]),
            "{body}: final domain"
        );
        let g0 = rows[0][5];
        for r in &rows {
            assert!(
                (r[5] - g0).abs() < CSV_G_DRIFT * g0,
                "{body} {integrator}: |G| drifts"
            );
        }
        let summary = std::fs::read_to_string(format!("{}_summary.csv", stem.display())).unwrap();
        let mut rdr = csv::Reader::from_reader(summary.as_bytes());
        let h = rdr.headers().unwrap().clone();
        let rec = rdr.records().next().unwrap().unwrap();
        let col = |n: &str| rec[h.iter().position(|x| x == n).unwrap()].to_owned();
        let measured: f64 = col("tau_first_crossing").parse().unwrap();
        let predicted: f64 = col("tau_star_predicted").parse().unwrap();
        // Single trajectories land within O(ε ln(1/ε)/λ) ≈ 0.1 of τ* at ε = 4e-3.
        assert!(
            (measured - predicted).abs() < 0.1,
            "{body}: {measured} vs {predicted}"
        );
        let transitions =
            std::fs::read_to_string(format!("{}_transitions.csv", stem.display())).unwrap();
        assert!(transitions.starts_with("t,tau,from,to\n"), "{transitions}");
        assert_eq!(
            transitions.lines().count() - 1,
            col("transitions").parse::<usize>().unwrap()
        );
    }
}

#[test]
fn reduced_rejects_bad_flags() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/symmetric.toml");
    for (args, fragment) in [
        (vec!["--eps", "2"], "--eps 2"),
        (vec!["--eps=-1e-3"], "--eps -0.001"),
        (vec!["--integrator", "fixed", "--dt", "0"], "dt = 0"),
        (
            vec!["--integrator", "dop853", "--rtol", "nan"],
            "rtol = NaN",
        ),
        (vec!["--integrator", "euler"], "euler"),
        (
            vec!["--integrator", "fixed", "--dt", "1e-300"],
            "dt is too small",
        ),
        (vec!["--integrator", "fixed", "--dt", "1e6"], "exceeds"),
        (vec!["--rtol", "1e-20"], "rtol = 1e-20 must lie in"),
        (vec!["--rows", "100000000"], "rows = 100000000"),
    ] {
        let o = bin()
            .arg("reduced")
            .arg(&path)
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} accepted");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(
            err.contains(fragment),
            "{args:?}: {fragment:?} not in {err}"
        );
    }
}

#[test]
fn overturn_times_writes_samples_and_summary() {
    let out = tempfile::tempdir().unwrap();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/symmetric.toml");
    let o = bin()
        .args([
            "overturn-times",
            "--eps",
            "4e-3",
            "--samples",
            "20",
            "--seed",
            "3",
            "-q",
        ])
        .arg(&path)
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(o.stdout.is_empty(), "--quiet printed output");
    let samples =
        std::fs::read_to_string(out.path().join("symmetric_overturn_samples.csv")).unwrap();
    let mut rdr = csv::Reader::from_reader(samples.as_bytes());
    assert_eq!(
        rdr.headers().unwrap().iter().collect::<Vec<_>>(),
        [
            "epsilon",
            "index",
            "l0",
            "L0",
            "tau_star",
            "tau_measured",
            "into"
        ]
    );
    let recs: Vec<csv::StringRecord> = rdr.records().map(|r| r.unwrap()).collect();
    assert_eq!(recs.len(), 20);
    for r in &recs {
        // Each start lies within the disc of radius 0.05 around M = (π, 0.2) and ends in D2/D3.
        let (l0, big_l0): (f64, f64) = (r[2].parse().unwrap(), r[3].parse().unwrap());
        assert!(((l0 - std::f64::consts::PI).powi(2) + (big_l0 - 0.2).powi(2)).sqrt() <= 0.05);
        assert!(&r[6] == "D2" || &r[6] == "D3");
    }
    let summary =
        std::fs::read_to_string(out.path().join("symmetric_overturn_summary.csv")).unwrap();
    assert!(
        summary.starts_with("epsilon,n,mean_offset,sd_offset,se_offset\n0.004,20,"),
        "{summary}"
    );
}

#[test]
fn full_runs_a_short_horizon_and_refuses_the_abstract_kind() {
    let out = tempfile::tempdir().unwrap();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies");
    let o = bin()
        .args(["full", "--t-end", "2", "--rows", "20", "-q"])
        .arg(dir.join("rotor_case1.toml"))
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.path().join("rotor_case1_full.csv")).unwrap();
    let mut rdr = csv::Reader::from_reader(text.as_bytes());
    let h = rdr.headers().unwrap().clone();
    assert_eq!(
        h.iter().collect::<Vec<_>>(),
        [
            "t",
            "tau",
            "g1",
            "g2",
            "g3",
            "g_norm",
            "e",
            "action",
            "domain",
            "lw1",
            "lw2",
            "lw3",
            "lw_drift",
            "kinetic",
            "track_position",
            "track_spin"
        ]
    );
    let rows: Vec<Vec<f64>> = rdr
        .records()
        .map(|r| r.unwrap().iter().map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 21);
    // The first row is the prescribed initial state: G = the body's initial point, |G| = 1.
    assert!((rows[0][5] - 1.0).abs() < CSV_G_DRIFT);
    assert_eq!(rows.last().unwrap()[0], 2.0);
    let o = bin()
        .args(["full"])
        .arg(dir.join("abstract_linear.toml"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        err.contains("abstract body") && err.contains("abstract_linear.toml"),
        "{err}"
    );
}

#[test]
fn full_rejects_bad_flags() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/symmetric.toml");
    for (args, fragment) in [
        (vec!["--dt", "1e-300"], "rapier substeps"),
        (vec!["--t-end", "2000"], "t_end = 2e3 exceeds"),
        (vec!["--substeps", "0"], "substeps = 0 must be"),
        (vec!["--dt", "1"], "dt = 1e0 exceeds"),
        (vec!["--substeps", "100000"], "substeps = 1e5 exceeds"),
        (vec!["--t-end=-1"], "t_end = -1"),
        (vec!["--eps", "3"], "--eps 3"),
    ] {
        let o = bin().arg("full").arg(&path).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains(fragment),
            "{args:?}: {fragment:?} not in {err}"
        );
    }
}

#[test]
fn compare_writes_both_trajectories_and_a_verdict() {
    let out = tempfile::tempdir().unwrap();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/rotor_case1.toml");
    let o = bin()
        .args(["compare", "--t-end", "5", "--rows", "50"])
        .arg(&path)
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Over 5 time units both models stay in D1 and agree closely.
    assert!(stdout.starts_with("SAME OUTCOME"), "{stdout}");
    let text = std::fs::read_to_string(out.path().join("rotor_case1_compare.csv")).unwrap();
    let mut rdr = csv::Reader::from_reader(text.as_bytes());
    let h = rdr.headers().unwrap().clone();
    let i = h.iter().position(|x| x == "diff").unwrap();
    let diffs: Vec<f64> = rdr
        .records()
        .map(|r| r.unwrap()[i].parse().unwrap())
        .collect();
    assert_eq!(diffs.len(), 51);
    // rapier's first-order error over 5 time units at dt = 1e-3: ~1e-5 (val_full); bound 1e-4.
    assert!(diffs.iter().all(|d| *d < 1e-4), "{diffs:?}");
}

#[test]
fn capture_rejects_bad_arguments() {
    let body = |name: &str| {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("bodies")
            .join(name)
    };
    for (args, file, fragment) in [
        (
            vec!["--values", "1,2"],
            "rotor_case1.toml",
            "--values needs --sweep",
        ),
        (
            vec!["--sweep", "eps"],
            "rotor_case1.toml",
            "--sweep needs --values",
        ),
        (vec!["--threads", "0"], "rotor_case1.toml", "--threads 0"),
        (vec!["--samples", "0"], "rotor_case1.toml", "--samples 0"),
        (
            vec!["--sweep", "eps", "--values", "0.5,2"],
            "rotor_case1.toml",
            "--eps 2",
        ),
        (
            vec!["--sweep", "rho", "--values", "2"],
            "symmetric.toml",
            "has no rotor",
        ),
        (
            vec!["--delta", "0.5"],
            "rotor_case1.toml",
            "must lie inside the start domain",
        ),
    ] {
        let o = bin()
            .arg("capture")
            .arg(body(file))
            .args(&args)
            .arg("--out")
            .arg(tempfile::tempdir().unwrap().path())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(fragment), "{args:?}: {err}");
    }
}

#[test]
fn capture_writes_samples_and_the_summary_table() {
    let out = tempfile::tempdir().unwrap();
    let body = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/rotor_case1.toml");
    let o = bin()
        .args(["capture", "-q", "--samples", "20", "--eps", "4e-3"])
        .arg(&body)
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = std::fs::read_to_string(out.path().join("rotor_case1_capture.csv")).unwrap();
    let header = table.lines().next().unwrap();
    for col in [
        "epsilon",
        "rho_star",
        "theta_star",
        "two_rho_over_theta",
        "case",
        "k",
        "n",
        "p12_predicted",
        "p12_measured",
        "p12_lo",
        "p12_hi",
        "p13_predicted",
        "p13_measured",
        "p13_lo",
        "p13_hi",
    ] {
        assert!(
            header.split(',').any(|h| h == col),
            "{col} missing in {header}"
        );
    }
    let samples =
        std::fs::read_to_string(out.path().join("rotor_case1_capture_samples.csv")).unwrap();
    assert_eq!(samples.lines().count(), 21);
    // Every table has its provenance sidecar.
    for f in ["rotor_case1_capture.csv", "rotor_case1_capture_samples.csv"] {
        let side =
            std::fs::read_to_string(out.path().join(format!("{f}.provenance.toml"))).unwrap();
        let v: toml::Table = side.parse().unwrap();
        for key in [
            "file",
            "rows",
            "crate",
            "git_commit",
            "command_line",
            "settings",
            "body",
        ] {
            assert!(v.contains_key(key), "{f}: {key} missing in {side}");
        }
        let body = &v["body"].as_array().unwrap()[0];
        assert_eq!(body["name"].as_str(), Some("rotor_case1"));
        assert_eq!(body["fnv1a64"].as_str().map(str::len), Some(16));
        assert_eq!(v["settings"]["seed"].as_str(), Some("1"));
        assert_eq!(v["settings"]["command"].as_str(), Some("capture"));
        let unit = if f.ends_with("_samples.csv") {
            ("l0", "rad")
        } else {
            ("p12_measured", "dimensionless (probability)")
        };
        assert_eq!(v["units"][unit.0].as_str(), Some(unit.1));
    }
}

/// Same body and seed: byte-identical CSVs with 1 and 2 threads and across repeated runs, for
/// the one-at-a-time and the batched engines.
#[test]
fn capture_csvs_are_identical_with_1_and_2_threads() {
    let body = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/rotor_case2.toml");
    for engine in ["reduced", "batch"] {
        let run = |threads: &str| {
            let out = tempfile::tempdir().unwrap();
            let o = bin()
                .args([
                    "capture",
                    "-q",
                    "--samples",
                    "40",
                    "--eps",
                    "4e-3",
                    "--seed",
                    "9",
                ])
                .args(["--engine", engine, "--threads", threads])
                .arg(&body)
                .arg("--out")
                .arg(out.path())
                .output()
                .unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            let read = |f: &str| std::fs::read(out.path().join(f)).unwrap();
            (
                read("rotor_case2_capture_samples.csv"),
                read("rotor_case2_capture.csv"),
            )
        };
        let (a, b, c) = (run("1"), run("2"), run("2"));
        assert!(a == b, "{engine}: 1 vs 2 threads differ");
        assert!(b == c, "{engine}: repeated runs differ");
    }
}

/// rapier runs are deterministic: two runs of the same body give byte-identical CSVs.
#[test]
fn full_csvs_are_identical_across_runs() {
    let body = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/rotor_case1.toml");
    let run = || {
        let out = tempfile::tempdir().unwrap();
        let o = bin()
            .args(["full", "-q", "--t-end", "2", "--rows", "10"])
            .arg(&body)
            .arg("--out")
            .arg(out.path())
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read(out.path().join("rotor_case1_full.csv")).unwrap()
    };
    assert!(run() == run(), "rapier runs differ");
}

/// A killed ensemble loses at most the chunk in flight: `--resume` finishes it, and the final
/// tables are byte-identical to those of an uninterrupted run with the same seed (even with a
/// row cut in half at the end of the partial file).
#[test]
fn capture_killed_mid_run_resumes_to_the_same_tables() {
    let body = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/rotor_case1.toml");
    let n = (4 * overturn::ensemble::CHUNK + 100).to_string();
    let args = |out: &Path| {
        let mut c = bin();
        c.args([
            "capture", "-q", "--engine", "batch", "--eps", "4e-3", "--seed", "4",
        ])
        .args(["--samples", &n])
        .arg(&body)
        .arg("--out")
        .arg(out);
        c
    };
    let whole = tempfile::tempdir().unwrap();
    assert!(args(whole.path()).status().unwrap().success());

    let cut = tempfile::tempdir().unwrap();
    let partial = cut.path().join("rotor_case1_capture_samples.csv.partial");
    let mut child = args(cut.path()).spawn().unwrap();
    // Kill once at least one chunk is on disk.
    let start = std::time::Instant::now();
    loop {
        let lines = std::fs::read_to_string(&partial).map_or(0, |s| s.lines().count());
        if lines > overturn::ensemble::CHUNK {
            break;
        }
        assert!(
            start.elapsed().as_secs() < 120,
            "no chunk written in 2 minutes"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        !cut.path().join("rotor_case1_capture.csv").exists(),
        "a summary appeared for a killed run"
    );
    // The killed process's lock file stays, its lock does not.
    let lock = cut.path().join("rotor_case1_capture.lock");
    assert!(lock.exists(), "the lock file of the killed run");
    // A row cut by the kill.
    use std::io::Write;
    std::fs::OpenOptions::new()
        .append(true)
        .open(&partial)
        .unwrap()
        .write_all(b"0.004,1.0,batch,99")
        .unwrap();
    // Without --resume the tool refuses to overwrite the interrupted run.
    let o = args(cut.path()).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
    let o = args(cut.path()).arg("--resume").output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["rotor_case1_capture_samples.csv", "rotor_case1_capture.csv"] {
        let (a, b) = (
            std::fs::read(whole.path().join(f)).unwrap(),
            std::fs::read(cut.path().join(f)).unwrap(),
        );
        assert!(a == b, "{f} differs after resuming");
    }
    assert!(!partial.exists() && !cut.path().join("rotor_case1_capture.run").exists());
    assert!(!lock.exists(), "the lock file outlives the finished run");
}

/// One writer per run: a second `capture --resume` started while the first runs is refused at
/// once, naming the holder; the first finishes with the tables of a clean run.
#[test]
fn a_second_writer_of_a_running_capture_is_refused() {
    let body = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/rotor_case1.toml");
    let n = (4 * overturn::ensemble::CHUNK).to_string();
    let args = |out: &Path| {
        let mut c = bin();
        c.args([
            "capture", "-q", "--engine", "batch", "--eps", "2e-3", "--seed", "6",
        ])
        .args(["--samples", &n])
        .arg(&body)
        .arg("--out")
        .arg(out);
        c
    };
    let clean = tempfile::tempdir().unwrap();
    assert!(args(clean.path()).status().unwrap().success());
    let dir = tempfile::tempdir().unwrap();
    let lock = dir.path().join("rotor_case1_capture.lock");
    let mut first = args(dir.path()).spawn().unwrap();
    let start = std::time::Instant::now();
    while std::fs::read_to_string(&lock).map_or(true, |s| s.is_empty()) {
        assert!(start.elapsed().as_secs() < 60, "no lock taken in a minute");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let second = args(dir.path()).arg("--resume").output().unwrap();
    let err = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(1), "{err}");
    assert!(
        err.contains("held by another run") && err.contains(&format!("pid {}", first.id())),
        "{err}"
    );
    assert!(first.wait().unwrap().success(), "the first writer failed");
    for f in ["rotor_case1_capture_samples.csv", "rotor_case1_capture.csv"] {
        let (a, b) = (
            std::fs::read(clean.path().join(f)).unwrap(),
            std::fs::read(dir.path().join(f)).unwrap(),
        );
        assert!(a == b, "{f} differs from a clean run's");
    }
    assert!(!lock.exists());
}

/// FNV-1a 64 of bytes (the hash the sidecars give for body files).
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn files_under(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            files_under(&p, out);
        } else {
            out.push(p);
        }
    }
}

/// Pixel size of each figure `overturn figures` draws.
fn figure_size(stem: &str) -> (u32, u32) {
    match stem.split('_').next().unwrap() {
        "portrait" => (1500, 600),
        "sphere" => (800, 800),
        "action" | "sawtooth" => (1000, 600),
        "compare" => (1100, 800),
        "drift" => (900, 600),
        other => panic!("unexpected figure {other}"),
    }
}

/// A figure is not blank: the grey level varies (at least 1% of the largest variance) and some
/// pixels are coloured (the data: axes, text and curves of the portrait are black or grey), as
/// in tests/val_figures.rs.
const MIN_VARIANCE: f64 = 0.01 * 127.5 * 127.5;
const MIN_COLOURED: f64 = 0.002;

/// `overturn paper --quick`: exactly the files its own `README.md` (in the output directory)
/// lists, each table with a complete sidecar (its row count, every setting, the body files with
/// their hashes, a unit for every column), each figure a PNG of its size with data drawn and a
/// whole SVG.
#[test]
fn paper_quick_writes_every_listed_file_with_sidecars_and_figures() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = tempfile::tempdir().unwrap();
    let o = bin()
        .current_dir(root)
        .args(["paper", "--quick", "-q", "--out"])
        .arg(out.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let readme = std::fs::read_to_string(out.path().join("README.md")).unwrap();
    let mut listed: Vec<String> = readme
        .lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .map(|l| l.split('`').next().unwrap().to_owned())
        .collect();
    listed.sort();
    let mut all = Vec::new();
    files_under(out.path(), &mut all);
    let mut written: Vec<String> = all
        .iter()
        .map(|p| {
            p.strip_prefix(out.path())
                .unwrap()
                .to_string_lossy()
                .into_owned()
        })
        .filter(|p| p != "README.md" && !p.ends_with(".provenance.toml"))
        .collect();
    written.sort();
    assert_eq!(listed, written, "README.md and the files written differ");
    assert!(listed.len() >= 50, "{} files", listed.len());
    for f in &listed {
        let path = out.path().join(f);
        if f.ends_with(".csv") {
            let mut r = csv::Reader::from_path(&path).unwrap();
            let header: Vec<String> = r.headers().unwrap().iter().map(str::to_owned).collect();
            let rows = r.records().count();
            let side = std::fs::read_to_string(format!("{}.provenance.toml", path.display()))
                .unwrap_or_else(|e| panic!("{f}: no sidecar: {e}"));
            let v: toml::Table = side.parse().unwrap();
            assert_eq!(
                v["file"].as_str(),
                path.file_name().unwrap().to_str(),
                "{f}"
            );
            assert_eq!(v["rows"].as_integer(), Some(rows as i64), "{f}");
            assert!(v["crate"].as_str().unwrap().starts_with("overturn "), "{f}");
            assert!(!v["git_commit"].as_str().unwrap().is_empty(), "{f}");
            let line = v["command_line"].as_str().unwrap();
            assert!(
                line.starts_with("overturn ") && !line.contains("paper"),
                "{f}: {line}"
            );
            let settings = v["settings"].as_table().unwrap();
            assert!(
                settings.contains_key("command") && settings.contains_key("out"),
                "{f}"
            );
            // ε is resolved from the body file when not given: the sidecar says which was used.
            let eps = v["resolved"]["epsilon"]
                .as_str()
                .unwrap_or_else(|| panic!("{f}: no ε"));
            assert!(
                eps.split(',')
                    .all(|e| e.parse::<f64>().is_ok_and(|e| e > 0.0 && e < 1.0)),
                "{f}: ε {eps}"
            );
            let units = v["units"].as_table().unwrap();
            for col in &header {
                let u = units
                    .get(col)
                    .and_then(|u| u.as_str())
                    .unwrap_or_else(|| panic!("{f}: no unit for {col}"));
                assert_ne!(u, "unknown", "{f}: column {col} has no unit");
            }
            let bodies = v["body"].as_array().unwrap();
            assert!(!bodies.is_empty(), "{f}: no body");
            for b in bodies {
                let file = root.join(b["file"].as_str().unwrap());
                let want = format!("{:016x}", fnv1a64(&std::fs::read(&file).unwrap()));
                assert_eq!(b["fnv1a64"].as_str(), Some(want.as_str()), "{f}");
            }
        } else if f.ends_with(".png") {
            let stem = path.file_stem().unwrap().to_str().unwrap();
            let decoder = png::Decoder::new(std::fs::File::open(&path).unwrap());
            let mut reader = decoder.read_info().unwrap();
            let mut buf = vec![0; reader.output_buffer_size()];
            let info = reader.next_frame(&mut buf).unwrap();
            assert_eq!((info.width, info.height), figure_size(stem), "{f}");
            let ch = info.color_type.samples();
            let px: Vec<&[u8]> = buf[..info.buffer_size()].chunks(ch).collect();
            let n = px.len() as f64;
            let grey: Vec<f64> = px
                .iter()
                .map(|p| p[..3].iter().map(|&c| f64::from(c)).sum::<f64>() / 3.0)
                .collect();
            let mean = grey.iter().sum::<f64>() / n;
            let var = grey.iter().map(|g| (g - mean).powi(2)).sum::<f64>() / n;
            let coloured = px
                .iter()
                .filter(|p| {
                    let (lo, hi) = (p[..3].iter().min().unwrap(), p[..3].iter().max().unwrap());
                    hi - lo > 60
                })
                .count() as f64
                / n;
            assert!(var >= MIN_VARIANCE, "{f}: variance {var}");
            assert!(coloured >= MIN_COLOURED, "{f}: coloured {coloured}");
        } else if f.ends_with(".svg") {
            let s = std::fs::read_to_string(&path).unwrap();
            let (w, _) = figure_size(path.file_stem().unwrap().to_str().unwrap());
            assert!(
                s.starts_with("<svg")
                    && s.trim_end().ends_with("</svg>")
                    && s.contains(&format!("width=\"{w}\"")),
                "{f}"
            );
        } else {
            panic!("unexpected file {f}");
        }
    }
    regress_paper_quick(out.path(), &listed);
}

/// The reference of [`regress_paper_quick`]: one line per table and figure of
/// `overturn paper --quick`, its path and the FNV-1a 64 hash of its content.
const PAPER_QUICK_REFERENCE: &str = "tests/data/regress_paper_quick.txt";

/// Columns that hold wall-clock times: left out of the hashes (they differ between runs).
const WALL_CLOCK_COLUMNS: [&str; 2] = ["wall_seconds", "rapier_seconds"];

/// Regression test against our own earlier output, on purpose: a restructuring of the code
/// must not change one number of one table nor one pixel of one figure, and this names the
/// file that changed. The reference was written by this test with `OVERTURN_BLESS=1` after the
/// restructuring into one module per concept, whose tables and figures were compared file by
/// file with those of the code before it: all identical but the overturn summary's mean and
/// spread, which changed in their last digit when its two-pass formula gave way to the shared
/// Welford routine. Blessed again when the capture samples gained the rapier accuracy columns
/// (lw_drift, track_position, track_spin; empty for the reduced engines): the same five tables
/// with those columns dropped were compared with the code before, identical, the rapier
/// ensemble's now run as copies in one world. Blessed again when the samples gained `tau_last`
/// (the last transition's τ, for itineraries) and the predictions their itinerary table and
/// the two itinerary bodies: every earlier table, that column dropped, was compared with the
/// code before, identical. Blessed again when the capture summaries gained the overturn-time
/// offset (tau_offset_mean, _se, _sd; replicate mean and error for Sobol starts): the tables
/// with those columns dropped were compared with
/// the code before, identical. When a change of a result is meant, bless again
/// and say why in the commit.
/// Tables are
/// hashed without their wall-clock columns; sidecars (paths, commit) and the README are
/// checked by the test above instead.
fn regress_paper_quick(out: &Path, listed: &[String]) {
    let mut lines = Vec::new();
    for f in listed {
        let path = out.join(f);
        let bytes = if f.ends_with(".csv") {
            let mut r = csv::Reader::from_path(&path).unwrap();
            let header: Vec<String> = r.headers().unwrap().iter().map(str::to_owned).collect();
            let keep: Vec<usize> = (0..header.len())
                .filter(|&i| !WALL_CLOCK_COLUMNS.contains(&header[i].as_str()))
                .collect();
            let mut text = keep
                .iter()
                .map(|&i| header[i].as_str())
                .collect::<Vec<_>>()
                .join(",");
            for rec in r.records() {
                let rec = rec.unwrap();
                text.push('\n');
                text.push_str(&keep.iter().map(|&i| &rec[i]).collect::<Vec<_>>().join(","));
            }
            text.into_bytes()
        } else {
            std::fs::read(&path).unwrap()
        };
        lines.push(format!("{f} {:016x}", fnv1a64(&bytes)));
    }
    let got = lines.join("\n") + "\n";
    let reference = Path::new(env!("CARGO_MANIFEST_DIR")).join(PAPER_QUICK_REFERENCE);
    if std::env::var_os("OVERTURN_BLESS").is_some() {
        std::fs::write(&reference, &got).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&reference).unwrap();
    let changed: Vec<&str> = got
        .lines()
        .filter(|l| !want.lines().any(|w| w == *l))
        .collect();
    assert!(
        changed.is_empty() && got == want,
        "paper --quick output differs from {PAPER_QUICK_REFERENCE} in: {changed:?}"
    );
}

/// overturn-times holds its run's lock too: while another process holds it, the command is
/// refused at once, naming the holder, and writes nothing.
#[test]
fn overturn_times_refuses_a_second_writer() {
    let dir = tempfile::tempdir().unwrap();
    let lock = dir.path().join("symmetric_overturn.lock");
    let held = overturn::output::WriterLock::acquire(&lock, "overturn-times symmetric").unwrap();
    let o = bin()
        .arg("overturn-times")
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/symmetric.toml"))
        .args(["--samples", "4", "--eps", "4e-3"])
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("held by another run") && err.contains(&format!("pid {}", std::process::id())),
        "{err}"
    );
    assert!(!dir.path().join("symmetric_overturn_summary.csv").exists());
    drop(held);
    let o = bin()
        .arg("overturn-times")
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/symmetric.toml"))
        .args(["-q", "--samples", "4", "--eps", "4e-3"])
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!lock.exists());
}

/// `overturn evidence --quick`: the table's paired counts and McNemar p-value are those of the
/// two samples tables counted here, its fractions those of the summaries, the control variate
/// the large run's fraction plus the paired difference; started again it skips the three
/// finished runs (their tables are not rewritten).
#[test]
fn evidence_pairs_the_rapier_and_reduced_runs_and_skips_finished_ones() {
    let out = tempfile::tempdir().unwrap();
    let bodies = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies");
    let run = || {
        bin()
            .args(["evidence", "--quick", "--out"])
            .arg(out.path())
            .arg("--bodies")
            .arg(&bodies)
            .output()
            .unwrap()
    };
    let o = run();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = |p: &Path| -> Vec<csv::StringRecord> {
        csv::Reader::from_path(p)
            .unwrap()
            .records()
            .map(|r| r.unwrap())
            .collect()
    };
    let header = |p: &Path| {
        csv::Reader::from_path(p)
            .unwrap()
            .headers()
            .unwrap()
            .clone()
    };
    let col = |p: &Path, name: &str| header(p).iter().position(|h| h == name).unwrap();
    let ev = out.path().join("evidence.csv");
    let table = &rows(&ev)[0];
    let get = |name: &str| table[col(&ev, name)].to_owned();
    let rapier = out
        .path()
        .join("rapier/eps_2e-2/symmetric_capture_samples.csv");
    let reduced = out
        .path()
        .join("reduced/eps_2e-2/symmetric_capture_samples.csv");
    let fd = |p: &Path| -> Vec<String> {
        let c = col(p, "final_domain");
        rows(p).iter().map(|r| r[c].to_owned()).collect()
    };
    let (a, b) = (fd(&rapier), fd(&reduced));
    assert_eq!(a.len(), 32);
    let same = a.iter().zip(&b).filter(|(x, y)| x == y).count();
    let only_a = a
        .iter()
        .zip(&b)
        .filter(|(x, y)| *x == "D2" && *y != "D2")
        .count();
    let only_b = a
        .iter()
        .zip(&b)
        .filter(|(x, y)| *x != "D2" && *y == "D2")
        .count();
    assert_eq!(get("same_final"), same.to_string());
    assert_eq!(get("only_rapier_d2"), only_a.to_string());
    assert_eq!(get("only_reduced_d2"), only_b.to_string());
    let p: f64 = get("mcnemar_p").parse().unwrap();
    assert_eq!(p, overturn::ensemble::stats::mcnemar_exact(only_a, only_b));
    let summary = out.path().join("rapier/eps_2e-2/symmetric_capture.csv");
    assert_eq!(
        get("p12_rapier"),
        rows(&summary)[0][col(&summary, "p12_measured")].to_owned()
    );
    // The control variate: the large reduced run's fraction plus the mean paired difference,
    // which with equal replicas is (only rapier − only reduced)/pairs.
    let large = out
        .path()
        .join("reduced_large/eps_2e-2/symmetric_capture.csv");
    let f = |x: String| x.parse::<f64>().unwrap();
    let d = f(get("d_mean"));
    assert!((d - (only_a as f64 - only_b as f64) / a.len() as f64).abs() < 1e-12);
    let p_large = f(rows(&large)[0][col(&large, "p12_measured")].to_owned());
    assert_eq!(f(get("p12_rapier_cv")), p_large + d);
    assert_eq!(get("n_large"), "256");
    // Again: the three runs are skipped, their tables untouched.
    let stamp = |p: &Path| std::fs::metadata(p).unwrap().modified().unwrap();
    let before = (stamp(&rapier), stamp(&reduced), stamp(&large));
    let o = run();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(before, (stamp(&rapier), stamp(&reduced), stamp(&large)));
    assert_eq!(
        String::from_utf8_lossy(&o.stderr)
            .matches("] done: ")
            .count(),
        3,
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn itinerary_writes_its_three_tables_and_rejects_bad_arguments() {
    let out = tempfile::tempdir().unwrap();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/inward.toml");
    let o = bin()
        .args(["itinerary", "--eps", "4e-3,2e-3", "--samples", "64", "-q"])
        .arg(&path)
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = |name: &str| -> Vec<csv::StringRecord> {
        let p = out.path().join(format!("inward_{name}.csv"));
        assert!(
            p.with_extension("csv.provenance.toml").exists(),
            "{name}: no sidecar"
        );
        csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .from_path(&p)
            .unwrap()
            .records()
            .map(|r| r.unwrap())
            .collect()
    };
    // 64 samples per ε, both ε in the tables.
    assert_eq!(rows("itinerary_samples").len(), 128);
    let table = rows("itinerary");
    for eps in ["0.004", "0.002"] {
        let finals: f64 = table
            .iter()
            .filter(|r| &r[2] == eps && &r[10] == "final")
            .map(|r| r[14].parse::<f64>().unwrap())
            .sum();
        assert!((finals - 1.0).abs() < 1e-12, "ε = {eps}: {finals}");
    }
    assert_eq!(rows("itinerary_offsets").len(), 2);
    for (args, fragment) in [
        (vec!["--samples", "0"], "--samples 0"),
        (vec!["--eps", "1e-3,1e-3"], "given twice"),
        (vec!["--delta=-1"], "--delta -1"),
        (vec!["--delta", "0.12"], "must lie inside the start domain"),
    ] {
        let o = bin()
            .arg("itinerary")
            .arg(&path)
            .args(&args)
            .arg("--out")
            .arg(out.path())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(fragment), "{args:?}: {err}");
    }
}

#[test]
fn convergence_quick_writes_its_tables_and_skips_finished_runs() {
    let out = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let go = || {
        let o = bin()
            .current_dir(root)
            .args(["convergence", "--quick", "--out"])
            .arg(out.path())
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let first = go();
    assert_eq!(first.matches("running:").count(), 3, "{first}");
    let table = std::fs::read_to_string(out.path().join("convergence.csv")).unwrap();
    let rows: Vec<csv::StringRecord> = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_reader(table.as_bytes())
        .records()
        .map(|r| r.unwrap())
        .collect();
    assert_eq!(rows.len(), 3);
    // departure_disc = measured − disc, as written.
    for r in &rows {
        let (m, disc, d): (f64, f64, f64) = (
            r[8].parse().unwrap(),
            r[7].parse().unwrap(),
            r[10].parse().unwrap(),
        );
        assert_eq!(d, m - disc);
    }
    for f in [
        "convergence_fit.csv",
        "convergence.png",
        "convergence.svg",
        "README.md",
    ] {
        assert!(out.path().join(f).is_file(), "{f}");
    }
    // Started again: every run is done, and the table is the same.
    let second = go();
    assert_eq!(second.matches("done:").count(), 3, "{second}");
    assert_eq!(
        std::fs::read_to_string(out.path().join("convergence.csv")).unwrap(),
        table
    );
}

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
        (vec![dir.join("symmetric.toml")], "rows = 1"),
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

/// Without the `mujoco` feature, `--engine mujoco` says how to get it.
#[cfg(not(feature = "mujoco"))]
#[test]
fn full_with_mujoco_in_a_build_without_it_says_how_to_get_it() {
    let o = bin()
        .args(["full", "--engine", "mujoco"])
        .arg(common::bodies_dir().join("symmetric.toml"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("--features mujoco"), "{err}");
}

#[test]
fn compare_engines_takes_rapier_and_mujoco_only() {
    let o = bin()
        .args(["compare", "--engines", "rapier,bullet"])
        .arg(common::bodies_dir().join("symmetric.toml"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("--engines rapier,bullet"), "{err}");
}
