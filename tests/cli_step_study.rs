//! `overturn step-study` on a tiny plan (64 Sobol starts in 4 replicas, two bodies, two ε,
//! three steps; the shipped plan takes an hour): one row per body, ε and step with the
//! documented columns, the step in units of the bodies' C/|G| by hand, the counts, fractions
//! and `passes` consistent with their definitions, the reference and the batched fractions
//! those of `capture` on the same starts, the largest passing step printed as the rows give
//! it, the figure and the sidecar naming the command; `--resume` finishes an interrupted table;
//! bad settings refused, and `--help` lists the flags with the documented defaults.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{
    bin, body_file, field, figure_is_whole, help_shows, num, read_csv, same, sidecar_names,
};

/// The step against C/|G| by hand: the rotation time is read off the slow table, which matches
/// the exact geometry to 1e-13 (docs/commands.md, § reduced); the bound allows 10 times that.
const ROTATION_TOL: f64 = 1e-12;
/// Two values the study computes by the same formula from the same numbers as the test does.
const FORMULA_TOL: f64 = 1e-12;
/// The pass criterion of docs/commands.md (§ step-study): at least 99.9% of the starts keep
/// their final domain, no fraction moves by more than a tenth of its standard error.
const AGREEMENT_MIN: f64 = 0.999;
const CHANGE_MAX_SE: f64 = 0.1;

/// The columns of `step_study.csv` (docs/commands.md, § step-study).
const COLUMNS: [&str; 28] = [
    "body",
    "case",
    "k",
    "epsilon",
    "step_fraction",
    "dt",
    "samples",
    "seed",
    "delta",
    "replicas",
    "rtol",
    "compared",
    "left_out",
    "same_final",
    "same_final_fraction",
    "same_final_lo",
    "same_final_hi",
    "same_first",
    "p12_reference",
    "p12_batch",
    "p12_se",
    "p13_reference",
    "p13_batch",
    "p13_se",
    "change_over_se",
    "mean_abs_dtau_first",
    "max_abs_dtau_first",
    "passes",
];

/// The pixel size of `step_study.png` (its figure's size in src/studies/steps/figure.rs).
const FIGURE_SIZE: (u32, u32) = (1400, 640);

/// The tiny plan's starts.
const TINY: [&str; 4] = ["--samples", "64", "--replicas", "4"];

/// C at τ = 0 (the smallest over [0, K]: the balls move out) of rotor_case1 and symmetric
/// from their body files: the 1 × 1.6 × 2 box of density 1 (3.2·(0.5² + 0.8²)/3), two balls
/// of 0.1 (radius 0.05) at ±0.3 along y, and rotor_case1's wheel (0.2, radius 0.3, half
/// length 0.03) across its axis y.
fn c_min(body: &str) -> f64 {
    let base = 3.2 * (0.25 + 0.64) / 3.0;
    let balls = 2.0 * (0.1 * 0.09 + 0.4 * 0.1 * 0.0025);
    let wheel = 0.2 * (3.0 * 0.09 + 0.06f64.powi(2)) / 12.0;
    match body {
        "rotor_case1" => base + balls + wheel,
        "symmetric" => base + balls,
        other => panic!("no hand formula for {other}"),
    }
}

/// `overturn step-study BODIES… ARGS… --out OUT`.
fn study(bodies: &[PathBuf], args: &[&str], out: &Path) -> Output {
    common::study("step-study", bodies, args, out)
}

/// |Δp|/se as the study defines it: 0 when nothing moved, infinite when a fraction without
/// spread moved.
fn change_over(delta: f64, se: f64) -> f64 {
    if delta == 0.0 {
        0.0
    } else if se > 0.0 {
        delta.abs() / se
    } else {
        f64::INFINITY
    }
}

/// (p12_measured, p12_se, p13_measured) of `capture BODY --samples 64 --replicas 4 --eps EPS
/// ARGS…`.
fn capture(body: &Path, eps: &str, args: &[&str], out: &Path) -> (f64, f64, f64) {
    let o = bin()
        .args(["capture", "-q"])
        .arg(body)
        .args(TINY)
        .args(["--no-samples", "--eps", eps])
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let name = body.file_stem().unwrap().to_string_lossy();
    let (h, rows) = read_csv(&out.join(format!("{name}_capture.csv")));
    let r = &rows[0];
    (
        num(&h, r, "p12_measured"),
        num(&h, r, "p12_se"),
        num(&h, r, "p13_measured"),
    )
}

/// One row of the table: its settings, the step against C/|G|, the counts and the Wilson
/// interval, the change in standard errors and the verdict as defined, and the reference the
/// same on every row of its cell (`cell0` the cell's first row).
fn check_row(
    h: &[String],
    r: &csv::StringRecord,
    cell0: &csv::StringRecord,
    name: &str,
    eps: f64,
    step: f64,
) {
    let at = |c: &str| num(h, r, c);
    let what = format!("{name} ε = {eps} step {step}");
    assert_eq!(field(h, r, "body"), name);
    assert_eq!((field(h, r, "case"), at("k")), ("I", 0.0), "{what}");
    assert_eq!((at("epsilon"), at("step_fraction")), (eps, step));
    // The step in time units: the fraction of the fastest rotation time C/|G|.
    assert!(
        same(at("dt"), step * c_min(name), ROTATION_TOL),
        "{what}: dt {} against {}",
        at("dt"),
        step * c_min(name)
    );
    for (col, want) in [
        ("samples", 64.0),
        ("seed", 1.0),
        ("delta", 0.05),
        ("replicas", 4.0),
        ("rtol", 1e-12),
    ] {
        assert_eq!(at(col), want, "{what}: {col}");
    }
    // The counts and the Wilson interval of the agreement.
    let (compared, same_final) = (at("compared"), at("same_final"));
    assert_eq!(compared + at("left_out"), 64.0, "{what}");
    assert!(same_final <= compared && at("same_first") <= compared);
    let frac = at("same_final_fraction");
    assert!(same(frac, same_final / compared, FORMULA_TOL), "{what}");
    assert!(at("same_final_lo") <= frac && frac <= at("same_final_hi"));
    assert!(at("same_final_lo") >= 0.0 && at("same_final_hi") <= 1.0);
    for p in ["p12_reference", "p12_batch", "p13_reference", "p13_batch"] {
        assert!((0.0..=1.0).contains(&at(p)), "{what}: {p}");
    }
    assert!(at("p12_reference") + at("p13_reference") <= 1.0 + FORMULA_TOL);
    // The change in standard errors, the crossing-time errors and the verdict.
    let change = change_over(at("p12_batch") - at("p12_reference"), at("p12_se")).max(change_over(
        at("p13_batch") - at("p13_reference"),
        at("p13_se"),
    ));
    assert!(same(at("change_over_se"), change, FORMULA_TOL), "{what}");
    let (mean, max) = (at("mean_abs_dtau_first"), at("max_abs_dtau_first"));
    assert!(0.0 <= mean && mean <= max, "{what}: |Δτ| {mean} {max}");
    let passes = at("left_out") == 0.0 && frac >= AGREEMENT_MIN && change <= CHANGE_MAX_SE;
    assert_eq!(field(h, r, "passes"), passes.to_string(), "{what}");
    // The reference is one ensemble per cell, the same on every row of it.
    for c in ["p12_reference", "p12_se", "p13_reference", "p13_se"] {
        assert_eq!(field(h, r, c), field(h, cell0, c), "{what}: {c}");
    }
}

#[test]
fn step_study_compares_each_step_with_dop853_start_by_start() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("study");
    let names = ["rotor_case1", "symmetric"];
    let bodies = names.map(body_file);
    let mut args = TINY.to_vec();
    args.extend(["--eps", "4e-3,2e-3", "--steps", "0.05,0.2,0.5"]);
    let o = study(&bodies, &args, &dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (table, figure) = (dir.join("step_study.csv"), dir.join("step_study.png"));

    let (h, rows) = read_csv(&table);
    assert_eq!(h, COLUMNS);
    assert_eq!(rows.len(), 2 * 2 * 3);
    let mut i = 0;
    for name in names {
        for eps in [4e-3, 2e-3] {
            let cell = &rows[i..i + 3];
            for (r, step) in cell.iter().zip([0.05, 0.2, 0.5]) {
                check_row(&h, r, &cell[0], name, eps, step);
            }
            i += 3;
        }
    }

    // One cell against capture on the same 64 starts: the reference is capture's DOP853
    // ensemble, each step's batched fraction capture's batched engine at that dt.
    let cap = out.path().join("capture");
    let r0 = &rows[0];
    let reference = capture(
        &bodies[0],
        "4e-3",
        &["--engine", "reduced"],
        &cap.join("ref"),
    );
    assert_eq!(
        reference,
        (
            num(&h, r0, "p12_reference"),
            num(&h, r0, "p12_se"),
            num(&h, r0, "p13_reference")
        )
    );
    for r in &rows[..3] {
        let dt = field(&h, r, "dt");
        let (p12, _, p13) = capture(
            &bodies[0],
            "4e-3",
            &["--engine", "batch", "--dt", dt],
            &cap.join(dt),
        );
        assert_eq!(
            (p12, p13),
            (num(&h, r, "p12_batch"), num(&h, r, "p13_batch")),
            "dt {dt}"
        );
    }

    // Printed: a line per row, the largest step passing every cell (with every smaller one),
    // and the files.
    let stdout = String::from_utf8_lossy(&o.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 12 + 2, "{stdout}");
    let mut largest = None;
    for step in [0.05, 0.2, 0.5] {
        let all = rows
            .iter()
            .filter(|r| num(&h, r, "step_fraction") == step)
            .all(|r| field(&h, r, "passes") == "true");
        if !all {
            break;
        }
        largest = Some(step);
    }
    let verdict = match largest {
        Some(s) => format!("largest step passing every cell: {s}·C/|G|"),
        None => "no step of the list passes every cell".to_owned(),
    };
    assert_eq!(lines[12], verdict);
    assert_eq!(
        lines[13],
        format!("wrote {} and {}", table.display(), figure.display())
    );

    figure_is_whole(&figure, FIGURE_SIZE);
    let side = sidecar_names(
        &dir.join("step_study.csv"),
        12,
        "step-study",
        &[
            ("command", "step-study"),
            ("steps", "0.05,0.2,0.5"),
            ("eps", "4e-3,2e-3"),
            ("samples", "64"),
            ("replicas", "4"),
        ],
    );
    assert_eq!(side["body"].as_array().unwrap().len(), 2);
}

/// An interrupted study (its table holds the first cell only) started again with --resume:
/// the finished cell kept, the other run, and the table that of the uninterrupted run.
#[test]
fn step_study_resume_finishes_an_interrupted_table() {
    let out = tempfile::tempdir().unwrap();
    let bodies = [body_file("rotor_case1")];
    let run = |resume: bool| {
        let mut args = TINY.to_vec();
        args.extend(["--eps", "4e-3,2e-3", "--steps", "0.1,0.5"]);
        if resume {
            args.push("--resume");
        }
        study(&bodies, &args, out.path())
    };
    let o = run(false);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = out.path().join("step_study.csv");
    let whole = std::fs::read_to_string(&table).unwrap();
    assert_eq!(whole.lines().count(), 1 + 2 * 2);
    let cut: String = whole
        .lines()
        .take(1 + 2)
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&table, cut).unwrap();
    let o = run(true);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(stdout.matches("kept from the table").count(), 1, "{stdout}");
    assert!(stdout.contains("rotor_case1, ε = 4e-3: kept"), "{stdout}");
    assert_eq!(std::fs::read_to_string(&table).unwrap(), whole);
}

#[test]
fn step_study_refuses_bad_settings() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("x");
    let good = body_file("rotor_case1");
    // (arguments, exit code: 1 for a run's error, 2 for what the parser refuses; fragments of
    // the message, which names the setting and the value).
    let cases: Vec<(Vec<&str>, i32, Vec<&str>)> = vec![
        (vec!["--steps", "0.6"], 1, vec!["steps", "0.6", "(0, 0.5]"]),
        (
            vec!["--steps", "0.2,0.1"],
            1,
            vec!["steps", "0.2, 0.1", "ascending"],
        ),
        (vec!["--steps", "nan"], 1, vec!["steps", "NaN"]),
        (vec!["--rtol", "0"], 1, vec!["rtol", "0"]),
        (vec!["--delta", "0"], 1, vec!["delta", "0"]),
        (vec!["--eps", "0"], 1, vec!["--eps 0", "(0, 1)"]),
        (vec!["--samples", "0"], 1, vec!["samples = 0"]),
        (vec!["--replicas", "1"], 1, vec!["1 Sobol replicas", "2 to"]),
        (vec!["--threads", "0"], 1, vec!["--threads 0"]),
        (vec!["--steps", "abc"], 2, vec!["--steps", "'abc'"]),
        (vec!["--samples=-1"], 2, vec!["--samples", "'-1'"]),
    ];
    for (args, code, fragments) in cases {
        // A flag given by the case replaces the tiny plan's.
        let mut all: Vec<&str> = TINY
            .chunks(2)
            .filter(|pair| !args.iter().any(|a| a.split('=').next() == Some(pair[0])))
            .flatten()
            .copied()
            .collect();
        if !args.contains(&"--eps") {
            all.extend(["--eps", "4e-3"]);
        }
        all.extend(&args);
        let o = study(std::slice::from_ref(&good), &all, &dir);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        for f in fragments {
            assert!(err.contains(f), "{args:?}: {f:?} not in {err}");
        }
        assert!(
            !dir.join("step_study.csv").exists(),
            "{args:?}: table written"
        );
    }
    let missing = out.path().join("no_such_body.toml");
    let o = study(std::slice::from_ref(&missing), &TINY, &dir);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains(&missing.display().to_string()) && err.contains("cannot read"),
        "{err}"
    );
    let o = study(&[], &TINY, &dir);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("<BODIES>"), "{err}");
}

#[test]
fn step_study_help_names_its_flags_and_the_documented_defaults() {
    // docs/commands.md, § step-study.
    help_shows(
        "step-study",
        &["<BODIES>...", "--threads <THREADS>", "--resume"],
        &[
            ("--eps", "4e-3,2e-3,1e-3,5e-4,2.5e-4,1.25e-4"),
            ("--steps", "0.02,0.05,0.1,0.15,0.2,0.25,0.3,0.4,0.5"),
            ("--samples", "4096"),
            ("--replicas", "16"),
            ("--seed", "1"),
            ("--delta", "0.05"),
            ("--rtol", "1e-12"),
        ],
        "results/steps",
    );
}
