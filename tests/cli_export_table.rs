//! `overturn export-table`: the slow table holds rotor_case1's moments and f by the hand
//! formulas of its body file on 4096 uniform intervals of [0, K] (and predict's slow table where
//! their τ coincide), a body with breakpoints gets one uniform segment per piece, the starts lie
//! on |G| in the capture disc and are capture's random starts; each table has a sidecar naming
//! the command; bad values are refused naming the flag, and `--help` lists the flags.

use std::f64::consts::PI;
use std::path::Path;
use std::process::Output;

mod common;
use common::{bin, bodies_dir, read_csv, sidecar};

/// Moments and f at a node against their hand formulas: the geometry is a sum of a few exact
/// terms, so they agree to round-off (~1e-16); the bound allows 1e4 times that.
const HAND_TOL: f64 = 1e-12;
/// The same quantities written by two commands from the same mass geometry: equal to round-off.
const SAME_TOL: f64 = 1e-12;
/// A start's (l, L) from its G by atan2 and back: a few ulps of the angle.
const START_TOL: f64 = 1e-12;

/// `overturn export-table ARGS…`.
fn export_table(args: &[&str], body: &Path, out: &Path) -> Output {
    bin()
        .arg("export-table")
        .arg(body)
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

/// The column `name` of `rows` (under `header`) as numbers.
fn column(header: &[String], rows: &[csv::StringRecord], name: &str) -> Vec<f64> {
    let i = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    rows.iter().map(|r| r[i].parse().unwrap()).collect()
}

/// |a − b| ≤ tol·max(1, |b|).
fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1.0)
}

/// rotor_case1's principal moments (A, B, C) = (Ixx, Iyy, Izz) and f2 at τ, from its body file:
/// a 1 × 1.6 × 2 box of density 1 (mass 3.2), two balls of 0.1 (radius 0.05) at ±y, s = 0.3 +
/// 0.6τ, and a wheel (0.2, radius 0.3, half length 0.03) about y turning at φ' = 15 per unit τ,
/// so f = (0, Jφ'/B, 0) with J = ½·0.2·0.3².
fn rotor_case1_by_hand(tau: f64) -> [f64; 4] {
    let (m, hx, hy, hz) = (3.2, 0.5f64, 0.8f64, 1.0f64);
    let s = 0.3 + 0.6 * tau;
    let ball_own = 0.4 * 0.1 * 0.05f64.powi(2);
    let balls_off_axis = 2.0 * (0.1 * s * s + ball_own);
    let wheel_across = 0.2 * (3.0 * 0.3f64.powi(2) + 0.06f64.powi(2)) / 12.0;
    let wheel_axial = 0.5 * 0.2 * 0.3f64.powi(2);
    let a = m * (hy * hy + hz * hz) / 3.0 + balls_off_axis + wheel_across;
    let b = m * (hx * hx + hz * hz) / 3.0 + 2.0 * ball_own + wheel_axial;
    let c = m * (hx * hx + hy * hy) / 3.0 + balls_off_axis + wheel_across;
    [a, b, c, wheel_axial * 15.0 / b]
}

/// The starts table of `body` (50 starts, seed 7): G on the sphere |G| = 1, (l, L) in the
/// disc of radius 0.05 around M = (π, 0.2), and the very starts of `capture --sampling random`
/// with the same seed (run into `out`).
fn check_starts(starts: &Path, body: &Path, out: &Path) {
    // The starts: 50 rows, G on the sphere |G| = 1, (l, L) in the disc of radius 0.05 around
    // M = (π, 0.2), and the very starts of `capture --sampling random` with the same seed.
    let (sh, srows) = read_csv(starts);
    assert_eq!(sh, ["index", "g1", "g2", "g3"]);
    assert_eq!(srows.len(), 50);
    let index = column(&sh, &srows, "index");
    assert!(index.iter().enumerate().all(|(i, x)| *x == i as f64));
    let g = ["g1", "g2", "g3"].map(|n| column(&sh, &srows, n));
    let lls: Vec<(f64, f64)> = (0..50)
        .map(|i| {
            let (g1, g2, g3) = (g[0][i], g[1][i], g[2][i]);
            let norm = (g1 * g1 + g2 * g2 + g3 * g3).sqrt();
            assert!(close(norm, 1.0, 1e-14), "start {i}: |G| = {norm}");
            (g1.atan2(g2).rem_euclid(2.0 * PI), g3)
        })
        .collect();
    for (i, (l, big_l)) in lls.iter().enumerate() {
        let r = ((l - PI).powi(2) + (big_l - 0.2).powi(2)).sqrt();
        assert!(r <= 0.05 + START_TOL, "start {i} at distance {r} from M");
    }
    let cap = out.join("capture");
    let o = bin()
        .args(["capture", "-q"])
        .arg(body)
        .args([
            "--engine",
            "batch",
            "--sampling",
            "random",
            "--samples",
            "50",
        ])
        .args(["--seed", "7", "--eps", "4e-3", "--out"])
        .arg(&cap)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (ch, crows) = read_csv(&cap.join("rotor_case1_capture_samples.csv"));
    let (l0, big_l0) = (column(&ch, &crows, "l0"), column(&ch, &crows, "L0"));
    assert_eq!(l0.len(), 50);
    for (i, (l, big_l)) in lls.iter().enumerate() {
        assert!(
            close(*l, l0[i], START_TOL) && close(*big_l, big_l0[i], START_TOL),
            "start {i}: export-table ({l}, {big_l}), capture ({}, {})",
            l0[i],
            big_l0[i]
        );
    }
}

#[test]
fn export_table_writes_the_slow_table_and_capture_disc_starts() {
    let out = tempfile::tempdir().unwrap();
    let body = bodies_dir().join("rotor_case1.toml");
    let o = export_table(&["--samples", "50", "--seed", "7"], &body, out.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (table, starts) = (
        out.path().join("rotor_case1_table.csv"),
        out.path().join("rotor_case1_starts.csv"),
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        stdout,
        format!("wrote {} and {}\n", table.display(), starts.display())
    );

    // The slow table: the documented columns, one segment (rotor_case1's profiles have no
    // breakpoint) of 4096 uniform intervals from τ = 0 to K = 1.
    let (h, rows) = read_csv(&table);
    assert_eq!(h, ["segment", "tau", "a", "b", "c", "f1", "f2", "f3"]);
    assert_eq!(rows.len(), 4097);
    assert!(rows.iter().all(|r| &r[0] == "0"), "more than one segment");
    let tau = column(&h, &rows, "tau");
    for (j, t) in tau.iter().enumerate() {
        assert!(close(*t, j as f64 / 4096.0, 1e-15), "node {j} at τ = {t}");
    }
    assert_eq!((tau[0], tau[4096]), (0.0, 1.0));
    let cols = ["a", "b", "c", "f1", "f2", "f3"].map(|n| column(&h, &rows, n));
    for (j, t) in tau.iter().enumerate() {
        let [a, b, c, f2] = rotor_case1_by_hand(*t);
        let got = cols.each_ref().map(|c| c[j]);
        for (name, g, want) in [
            ("A", got[0], a),
            ("B", got[1], b),
            ("C", got[2], c),
            ("f1", got[3], 0.0),
            ("f2", got[4], f2),
            ("f3", got[5], 0.0),
        ] {
            assert!(
                close(g, want, HAND_TOL),
                "{name}(τ = {t}) = {g}, by hand {want}"
            );
        }
    }

    // predict's slow table (201 rows) holds the same moments and f where the τ coincide
    // (τ = k/8).
    let pred = out.path().join("predict");
    let o = bin()
        .args(["predict", "-q"])
        .arg(&body)
        .arg("--out")
        .arg(&pred)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (ph, prows) = read_csv(&pred.join("rotor_case1_slow.csv"));
    let ptau = column(&ph, &prows, "tau");
    let pcols = ["a", "b", "c", "f1", "f2", "f3"].map(|n| column(&ph, &prows, n));
    let mut shared = 0;
    for (i, t) in ptau.iter().enumerate() {
        let Some(j) = tau.iter().position(|x| x == t) else {
            continue;
        };
        shared += 1;
        for k in 0..6 {
            assert!(
                close(cols[k][j], pcols[k][i], SAME_TOL),
                "column {k} at τ = {t}: export-table {}, predict {}",
                cols[k][j],
                pcols[k][i]
            );
        }
    }
    assert_eq!(shared, 9, "τ = 0, 1/8, …, 1 in both tables");

    check_starts(&starts, &body, out.path());

    // Each table's sidecar names the command, its settings, its rows and the body's hash.
    let hash = format!("{:016x}", common::fnv1a64(&std::fs::read(&body).unwrap()));
    for (path, rows) in [(&table, 4097), (&starts, 50)] {
        let side = sidecar(path);
        assert_eq!(side["rows"].as_integer(), Some(rows), "{}", path.display());
        let settings = side["settings"].as_table().unwrap();
        assert_eq!(settings["command"].as_str(), Some("export-table"));
        assert_eq!(settings["samples"].as_str(), Some("50"));
        assert_eq!(settings["seed"].as_str(), Some("7"));
        assert_eq!(settings["delta"].as_str(), Some("0.05"));
        assert!(side["command_line"]
            .as_str()
            .unwrap()
            .starts_with("overturn export-table "));
        let bodies = side["body"].as_array().unwrap();
        assert_eq!(bodies.len(), 1);
        assert_eq!(bodies[0]["fnv1a64"].as_str(), Some(hash.as_str()));
    }
}

/// panels' joints move over τ ∈ [0.1, 0.9] only: the table has three segments split there,
/// each breakpoint written twice (the end of one segment, the start of the next), the nodes
/// uniform within each.
#[test]
fn export_table_splits_the_table_at_the_profiles_breakpoints() {
    let out = tempfile::tempdir().unwrap();
    let o = export_table(
        &["--samples", "3"],
        &bodies_dir().join("panels.toml"),
        out.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (h, rows) = read_csv(&out.path().join("panels_table.csv"));
    let seg = column(&h, &rows, "segment");
    let tau = column(&h, &rows, "tau");
    let mut pieces: Vec<Vec<f64>> = Vec::new();
    for (s, t) in seg.iter().zip(&tau) {
        let s = *s as usize;
        if s == pieces.len() {
            pieces.push(Vec::new());
        }
        assert_eq!(s + 1, pieces.len(), "segments out of order");
        pieces[s].push(*t);
    }
    let ends: Vec<(f64, f64)> = pieces.iter().map(|p| (p[0], *p.last().unwrap())).collect();
    assert_eq!(ends, [(0.0, 0.1), (0.1, 0.9), (0.9, 1.0)]);
    for (s, p) in pieces.iter().enumerate() {
        let step = (p[p.len() - 1] - p[0]) / (p.len() - 1) as f64;
        for w in p.windows(2) {
            assert!(
                close(w[1] - w[0], step, 1e-9),
                "segment {s}: spacing {} against {step}",
                w[1] - w[0]
            );
        }
    }
}

#[test]
fn export_table_refuses_bad_input_naming_it() {
    let out = tempfile::tempdir().unwrap();
    let dest = out.path().join("x");
    let body = bodies_dir().join("rotor_case1.toml");
    let missing = out.path().join("no_such_body.toml");
    let missing_name = missing.display().to_string();
    let body_name = body.display().to_string();
    // (body, arguments, exit code, fragments of the message): 1 for a run's error, 2 for a
    // value the argument parser refuses.
    let cases: [(&Path, &[&str], i32, Vec<&str>); 7] = [
        (&missing, &[], 1, vec![&missing_name, "cannot read"]),
        (
            &body,
            &["--delta", "0"],
            1,
            vec!["--delta 0", "finite and positive"],
        ),
        (
            &body,
            &["--delta=-1"],
            1,
            vec!["--delta -1", "finite and positive"],
        ),
        // A disc that leaves D1: the start named, and what to do.
        (
            &body,
            &["--delta", "0.5"],
            1,
            vec![
                &body_name,
                "must lie inside the start domain",
                "reduce the radius",
            ],
        ),
        (&body, &["--samples", "abc"], 2, vec!["--samples", "'abc'"]),
        // No starts (a header-only table), or more than an ensemble may have.
        (
            &body,
            &["--samples", "0"],
            1,
            vec!["--samples 0: must lie in [1, 10000000]"],
        ),
        (
            &body,
            &["--samples", "4294967296"],
            1,
            vec!["--samples 4294967296: must lie in [1, 10000000]"],
        ),
    ];
    for (b, args, code, fragments) in cases {
        let o = export_table(args, b, &dest);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        for f in fragments {
            assert!(err.contains(f), "{args:?}: {f:?} not in {err}");
        }
        assert!(!dest.exists(), "{args:?}: output written");
    }
}

#[test]
fn export_table_help_names_its_flags_and_defaults() {
    let o = bin().args(["export-table", "--help"]).output().unwrap();
    assert!(o.status.success());
    let help = String::from_utf8_lossy(&o.stdout);
    // The defaults of docs/commands.md (§ export-table).
    for flag in [
        "<BODY>",
        "--samples <SAMPLES>",
        "--seed <SEED>",
        "--delta <DELTA>",
        "--out <OUT>",
        "[default: 10000]",
        "[default: 1]",
        "[default: 0.05]",
        "[default: target/baselines]",
    ] {
        assert!(help.contains(flag), "{flag} not in\n{help}");
    }
}
