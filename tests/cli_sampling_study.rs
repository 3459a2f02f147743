//! `overturn sampling-study` on a tiny plan (n = 2⁴ … 2⁶ points in 4 + 4 replicas, two bodies,
//! two ε; the shipped plan takes 45 minutes): one row per body, ε and n with the documented
//! columns, the variances and gains as their definitions make them from one another, the
//! fractions those of `capture` on the same starts, the figure, the sidecar naming the command;
//! `--resume` keeps finished cells and refuses a table made at another batched step; bad
//! settings refused, and `--help` lists the flags with the documented defaults.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{
    bin, body_file, field, figure_is_whole, help_shows, num, read_csv, same, sidecar_names,
};

/// Two values the study computes by the same formula from the same numbers as the test does:
/// equal to a few ulps.
const FORMULA_TOL: f64 = 1e-12;

/// The columns of `sampling_study.csv` (docs/commands.md, § sampling-study: both replicate
/// means, the Sobol variance with its χ² interval, the random and binomial variances, the gain
/// with its interval).
const COLUMNS: [&str; 22] = [
    "body",
    "case",
    "k",
    "epsilon",
    "seed",
    "delta",
    "n",
    "n_eps",
    "sobol_replicas",
    "random_replicas",
    "p12_sobol",
    "p12_random",
    "var_sobol",
    "var_sobol_lo",
    "var_sobol_hi",
    "var_random",
    "var_binomial",
    "gain",
    "gain_lo",
    "gain_hi",
    "gain_measured",
    "failed",
];

/// The pixel size of `sampling_gain.png` (its figure's size in src/studies/sampling/figure.rs).
const FIGURE_SIZE: (u32, u32) = (1400, 640);

/// The tiny plan: n = 2⁴ … 2⁶ points per replica, 4 Sobol and 4 random replicas.
const TINY: [&str; 8] = [
    "--min-log2",
    "4",
    "--max-log2",
    "6",
    "--replicas",
    "4",
    "--random-replicas",
    "4",
];

/// `overturn sampling-study BODIES… ARGS… --out OUT`.
fn study(bodies: &[PathBuf], args: &[&str], out: &Path) -> Output {
    common::study("sampling-study", bodies, args, out)
}

/// p12_measured of `capture BODY --engine batch --eps EPS --samples N ARGS…`.
fn capture_p12(body: &Path, eps: &str, samples: usize, args: &[&str], out: &Path) -> f64 {
    let o = bin()
        .args(["capture", "-q"])
        .arg(body)
        .args(["--engine", "batch", "--no-samples", "--eps", eps])
        .args(["--samples", &samples.to_string()])
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let name = body.file_stem().unwrap().to_string_lossy();
    let (h, rows) = read_csv(&out.join(format!("{name}_capture.csv")));
    num(&h, &rows[0], "p12_measured")
}

#[test]
fn sampling_study_writes_its_table_and_figure() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("study");
    let bodies = [body_file("rotor_case1"), body_file("rotor_case2")];
    let mut args = TINY.to_vec();
    args.extend(["--eps", "4e-3,2e-3", "--seed", "3"]);
    let o = study(&bodies, &args, &dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (table, figure) = (
        dir.join("sampling_study.csv"),
        dir.join("sampling_gain.png"),
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.ends_with(&format!(
            "wrote {} and {}\n",
            table.display(),
            figure.display()
        )),
        "{stdout}"
    );

    // One row per body, ε and n, in that order.
    let (h, rows) = read_csv(&table);
    assert_eq!(h, COLUMNS);
    assert_eq!(rows.len(), 2 * 2 * 3);
    let mut i = 0;
    for (name, case, k) in [("rotor_case1", "I", 0), ("rotor_case2", "II", 1)] {
        for eps in [4e-3, 2e-3] {
            for n in [16usize, 32, 64] {
                let r = &rows[i];
                i += 1;
                assert_eq!(field(&h, r, "body"), name);
                assert_eq!((field(&h, r, "case"), num(&h, r, "k")), (case, k as f64));
                assert_eq!(num(&h, r, "epsilon"), eps);
                assert_eq!(num(&h, r, "n"), n as f64);
                assert!(same(num(&h, r, "n_eps"), n as f64 * eps, FORMULA_TOL));
                for (col, want) in [
                    ("seed", 3.0),
                    ("delta", 0.05),
                    ("sobol_replicas", 4.0),
                    ("random_replicas", 4.0),
                    ("failed", 0.0),
                ] {
                    assert_eq!(num(&h, r, col), want, "{name} ε = {eps} n = {n}: {col}");
                }
                // The definitions: the binomial variance at the pooled fraction of the 4 + 4
                // replicas, the gain over the Sobol variance and over its χ² interval.
                let at = |c: &str| num(&h, r, c);
                let (ps, pr) = (at("p12_sobol"), at("p12_random"));
                assert!((0.0..=1.0).contains(&ps) && (0.0..=1.0).contains(&pr));
                let (vs, lo, hi) = (at("var_sobol"), at("var_sobol_lo"), at("var_sobol_hi"));
                assert!(0.0 <= lo && lo <= vs && vs <= hi, "{lo} {vs} {hi}");
                let pooled = (ps + pr) / 2.0;
                let vb = pooled * (1.0 - pooled) / n as f64;
                assert!(same(at("var_binomial"), vb, FORMULA_TOL), "{name} n = {n}");
                assert!(same(at("gain"), vb / vs, FORMULA_TOL));
                assert!(same(at("gain_lo"), vb / hi, FORMULA_TOL));
                assert!(same(at("gain_hi"), vb / lo, FORMULA_TOL));
                assert!(same(
                    at("gain_measured"),
                    at("var_random") / vs,
                    FORMULA_TOL
                ));
            }
            // The largest n is a whole ensemble of 4·64 starts: its fractions are capture's on
            // the same starts (Sobol in 4 replicas, and random), the same bits.
            let r = &rows[i - 1];
            let cap = out.path().join(format!("capture_{name}_{eps}"));
            let eps_text = eps.to_string();
            let sobol = capture_p12(
                &body_file(name),
                &eps_text,
                256,
                &["--replicas", "4", "--seed", "3"],
                &cap.join("sobol"),
            );
            assert_eq!(num(&h, r, "p12_sobol"), sobol, "{name} ε = {eps}");
            let random = capture_p12(
                &body_file(name),
                &eps_text,
                256,
                &["--sampling", "random", "--seed", "3"],
                &cap.join("random"),
            );
            assert!(
                same(num(&h, r, "p12_random"), random, FORMULA_TOL),
                "{name} ε = {eps}: {} against capture's {random}",
                num(&h, r, "p12_random")
            );
        }
    }

    figure_is_whole(&figure, FIGURE_SIZE);
    // The sidecar: the command, its settings, the batched step of each body, both bodies.
    let side = sidecar_names(
        &dir.join("sampling_study.csv"),
        12,
        "sampling-study",
        &[
            ("command", "sampling-study"),
            ("min_log2", "4"),
            ("max_log2", "6"),
            ("replicas", "4"),
            ("random_replicas", "4"),
            ("seed", "3"),
            ("eps", "4e-3,2e-3"),
        ],
    );
    let resolved = side["resolved"].as_table().unwrap();
    for b in ["rotor_case1", "rotor_case2"] {
        let steps = resolved[&format!("batch_dt_{b}")].as_str().unwrap();
        assert!(!steps.is_empty(), "batch_dt_{b}");
    }
    assert_eq!(side["body"].as_array().unwrap().len(), 2);
}

#[test]
fn sampling_study_resumes_finished_cells_and_refuses_another_step() {
    let out = tempfile::tempdir().unwrap();
    let bodies = [body_file("rotor_case1")];
    let run = |eps: &str, resume: bool| {
        let mut args = TINY.to_vec();
        args.extend(["--eps", eps]);
        if resume {
            args.push("--resume");
        }
        study(&bodies, &args, out.path())
    };
    let o = run("4e-3", false);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = out.path().join("sampling_study.csv");
    let first = std::fs::read_to_string(&table).unwrap();

    // Started again with --resume: the cell is kept, the table the same bytes.
    let o = run("4e-3", true);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("rotor_case1, ε = 4e-3: kept from the table"),
        "{stdout}"
    );
    assert_eq!(std::fs::read_to_string(&table).unwrap(), first);

    // An interrupted run (its table holds the first cell only) started again with --resume:
    // the finished cell kept, the other run, and the table that of the run uninterrupted.
    let o = run("4e-3,2e-3", false);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let whole = std::fs::read_to_string(&table).unwrap();
    assert_eq!(whole.lines().count(), 1 + 2 * 3);
    let cut: String = whole
        .lines()
        .take(1 + 3)
        .map(|l| format!("{l}\n"))
        .collect();
    assert_eq!(cut, first);
    std::fs::write(&table, &cut).unwrap();
    let o = run("4e-3,2e-3", true);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(stdout.matches("kept from the table").count(), 1, "{stdout}");
    assert!(stdout.contains("rotor_case1, ε = 4e-3: kept"), "{stdout}");
    assert_eq!(std::fs::read_to_string(&table).unwrap(), whole);
    let second = whole;

    // A table whose sidecar names another batched step (a default changed since its rows were
    // made) is not resumed: refused naming the setting, the table left as it was.
    let side = out.path().join("sampling_study.csv.provenance.toml");
    let text = std::fs::read_to_string(&side).unwrap();
    let edited: String = text
        .lines()
        .map(|l| {
            if l.starts_with("batch_dt_rotor_case1 =") {
                "batch_dt_rotor_case1 = \"1e-2,1e-2\"".to_owned()
            } else {
                l.to_owned()
            }
        })
        .map(|l| l + "\n")
        .collect();
    assert_ne!(edited, text, "no batch_dt_rotor_case1 in the sidecar");
    std::fs::write(&side, edited).unwrap();
    let o = run("4e-3,2e-3", true);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    for f in ["batch_dt_rotor_case1 = 1e-2,1e-2", "without --resume"] {
        assert!(err.contains(f), "{f:?} not in {err}");
    }
    assert_eq!(std::fs::read_to_string(&table).unwrap(), second);
}

#[test]
fn sampling_study_refuses_bad_settings() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("x");
    let good = body_file("rotor_case1");
    let missing = out.path().join("no_such_body.toml");
    let missing_name = missing.display().to_string();
    // (arguments, exit code: 1 for a run's error, 2 for what the parser refuses; fragments of
    // the message with '_' read as '-', which names the setting and the value whether the
    // message spells it as the flag or as the setting).
    let cases: Vec<(Vec<&str>, i32, Vec<&str>)> = vec![
        (vec!["--max-log2", "17"], 1, vec!["log2", "17", "16"]),
        (
            vec!["--min-log2", "7", "--max-log2", "6"],
            1,
            vec!["log2", "7..6"],
        ),
        (vec!["--replicas", "1"], 1, vec!["1 sobol replicas", "2 to"]),
        (
            vec!["--random-replicas", "1"],
            1,
            vec!["random-replicas", "1"],
        ),
        (vec!["--eps", "2"], 1, vec!["--eps 2", "(0, 1)"]),
        (vec!["--delta", "0"], 1, vec!["delta", "0"]),
        (vec!["--threads", "0"], 1, vec!["--threads 0"]),
        (vec!["--min-log2", "x"], 2, vec!["--min-log2", "'x'"]),
        (vec!["--eps", "4e-3,abc"], 2, vec!["--eps", "'abc'"]),
    ];
    for (args, code, fragments) in cases {
        // A flag given by the case replaces the tiny plan's.
        let mut all: Vec<&str> = TINY
            .chunks(2)
            .filter(|pair| !args.contains(&pair[0]))
            .flatten()
            .copied()
            .collect();
        all.extend(&args);
        let o = study(std::slice::from_ref(&good), &all, &dir);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        let words = err.replace('_', "-").to_lowercase();
        for f in fragments {
            assert!(words.contains(f), "{args:?}: {f:?} not in {err}");
        }
        assert!(
            !dir.join("sampling_study.csv").exists(),
            "{args:?}: table written"
        );
    }
    let o = study(&[missing], &TINY, &dir);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains(&missing_name) && err.contains("cannot read"),
        "{err}"
    );
    let o = study(&[], &TINY, &dir);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("<BODIES>"), "{err}");
}

#[test]
fn sampling_study_help_names_its_flags_and_the_documented_defaults() {
    // docs/commands.md, § sampling-study.
    help_shows(
        "sampling-study",
        &["<BODIES>...", "--threads <THREADS>", "--resume"],
        &[
            ("--eps", "2e-3,1e-3,5e-4"),
            ("--replicas", "16"),
            ("--random-replicas", "8"),
            ("--max-log2", "16"),
            ("--min-log2", "8"),
            ("--seed", "1"),
            ("--delta", "0.05"),
        ],
        "results/sampling",
    );
}
