//! `overturn predict` on every shipped body: it prints τ* and writes the summary, itinerary and
//! slow tables, which hold the library's prediction (τ*, the paper's columns filled exactly
//! where its formula covers the start, final-domain probabilities summing to 1, A > B > C on
//! every row of [0, K]).

mod common;
use common::bin;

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
        let run = overturn::runs::predict::predict_body(&body).unwrap();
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
        let h: Vec<String> = rdr.headers().unwrap().iter().map(str::to_owned).collect();
        let finals: Vec<(String, f64)> = rdr
            .records()
            .map(|r| r.unwrap())
            .filter(|r| common::field(&h, r, "quantity") == "final")
            .map(|r| {
                (
                    common::field(&h, &r, "outcome").to_owned(),
                    common::num(&h, &r, "probability"),
                )
            })
            .collect();
        let total: f64 = finals.iter().map(|f| f.1).sum();
        assert!(
            (total - 1.0).abs() < 1e-12,
            "{}: {finals:?}",
            path.display()
        );
        for (d, p) in &finals {
            let lib = [
                overturn::rigid_body::Domain::D1,
                overturn::rigid_body::Domain::D2,
                overturn::rigid_body::Domain::D3,
                overturn::rigid_body::Domain::D4,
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
        assert_eq!(
            recs.len(),
            overturn::runs::predict::SLOW_TABLE_INTERVALS + 1
        );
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

/// bodies/rotor_case2.toml with its wheel's rate set to `rate`, written into `dir`.
fn fast_rotor(dir: &std::path::Path, rate: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(common::body_file("rotor_case2")).unwrap();
    assert!(text.contains("rate = 46.0"));
    let text = text
        .replace("rate = 46.0", &format!("rate = {rate}"))
        .replace("name = \"rotor_case2\"", "name = \"fast_rotor\"");
    let path = dir.join(format!("fast_rotor_{rate}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_fast_rotor_gets_the_closed_form_at_large_k_and_the_itinerary_agrees() {
    // Rate 1e9: 2ρ*/Θ* ≈ 3.3e7, k ≈ 1.6e7 (the passage map used to take ~1e8 passes).
    let dir = tempfile::tempdir().unwrap();
    let body = fast_rotor(dir.path(), "1e9");
    let o = bin()
        .args(["predict", "-q", "--out"])
        .arg(dir.path())
        .arg(&body)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (h, rows) = common::read_csv(&dir.path().join("fast_rotor_predict.csv"));
    let x = common::num(&h, &rows[0], "two_rho_over_theta");
    let k: f64 = common::num(&h, &rows[0], "k");
    let p12 = common::num(&h, &rows[0], "p_into_d2");
    assert!(x > 1e7, "x = {x}");
    // The paper's k and its triangle wave: P₁,₂ = (1 + (−1)ᵏ (x − 2k))/2.
    assert_eq!(k, (x / 2.0).round());
    let sign = if k % 2.0 == 0.0 { 1.0 } else { -1.0 };
    assert!(
        (p12 - (1.0 + sign * (x - 2.0 * k)) / 2.0).abs() < 1e-8,
        "{p12}"
    );
    // The itinerary (the reduced passage map) gives the same capture and 2k ± 1 changes.
    let (h, rows) = common::read_csv(&dir.path().join("fast_rotor_predict_itinerary.csv"));
    let of = |q: &str, o: &str| {
        rows.iter()
            .find(|r| common::field(&h, r, "quantity") == q && common::field(&h, r, "outcome") == o)
            .map(|r| common::num(&h, r, "probability"))
    };
    assert!((of("final", "D2").unwrap() - p12).abs() < 1e-8);
    let n = |d: f64| format!("{}", 2.0 * k + d);
    let (lo, hi) = (of("transitions", &n(-1.0)), of("transitions", &n(1.0)));
    assert!((lo.unwrap() + hi.unwrap() - 1.0).abs() < 1e-12);
}

#[test]
fn a_rotor_too_fast_for_f64_to_resolve_its_capture_is_refused() {
    // Rate 1e18: 2ρ*/Θ* ≈ 3.3e16; it used to print k = 4294967295 and P(into D2) = 0.
    let dir = tempfile::tempdir().unwrap();
    let body = fast_rotor(dir.path(), "1e18");
    common::predict_refuses(
        &body,
        dir.path(),
        "2|ρ*|/Θ* = 3.272439e16 is past 8.589935e9",
    );
    common::predict_refuses(&body, dir.path(), "not determined");
}

#[test]
fn a_body_with_a_thousand_roots_predicts_one_table_row_per_root() {
    // C(τ) = 1 + 0.1 sin(2πτ/0.002) over K = 1: 500 periods, S(τ) = 2πI₀ twice in each
    // (the start placed to cross at 0.0485 of the first period). The tree of paths doubled at
    // every root (14 roots took 2.8 s, 20 did not return).
    let dir = tempfile::tempdir().unwrap();
    let body = dir.path().join("many_roots.toml");
    std::fs::write(
        &body,
        r#"name = "many_roots"

[abstract]
a = { kind = "constant", value = 3.0 }
b = { kind = "constant", value = 2.0 }
c = { kind = "sine", mean = 1.0, amplitude = 0.1, period = 0.002 }
f = [
  { kind = "constant", value = 0.0 },
  { kind = "constant", value = 0.05 },
  { kind = "constant", value = 0.0 },
]

[experiment]
epsilon = 1e-3
g_norm = 1.0
horizon = 1.0
initial = { crossing_at = 0.000097 }
"#,
    )
    .unwrap();
    let o = bin()
        .args(["predict", "--out"])
        .arg(dir.path())
        .arg(&body)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("crossing 1000 of 1000"), "{stdout}");
    assert!(stdout.contains("992 crossings more"), "{stdout}");
    assert!(stdout.lines().count() < 20, "{stdout}");
    let (h, rows) = common::read_csv(&dir.path().join("many_roots_predict_itinerary.csv"));
    let of = |q: &str| -> Vec<&csv::StringRecord> {
        rows.iter()
            .filter(|r| common::field(&h, r, "quantity") == q)
            .collect()
    };
    let roots = of("root");
    assert_eq!(roots.len(), 1000);
    for (j, r) in roots.iter().enumerate() {
        assert_eq!(common::num(&h, r, "index"), (j + 1) as f64);
        // Every point crosses at every root, above the separatrix before the odd ones.
        let p: f64 = ["p_d1", "p_d2", "p_d3", "p_d4"]
            .iter()
            .map(|c| common::num(&h, r, c))
            .sum();
        assert!((p - 1.0).abs() < 1e-12, "root {}: {p}", j + 1);
        assert!((common::num(&h, r, "probability") - 1.0).abs() < 1e-12);
        let above = common::num(&h, r, "p_d1") + common::num(&h, r, "p_d4");
        assert_eq!(above > 0.5, j % 2 == 0, "root {}: {above}", j + 1);
    }
    let finals: f64 = of("final")
        .iter()
        .map(|r| common::num(&h, r, "probability"))
        .sum();
    assert!((finals - 1.0).abs() < 1e-12);
    let changes = of("transitions");
    assert_eq!(changes.len(), 1);
    assert_eq!(common::field(&h, changes[0], "outcome"), "1000");
    assert!(of("path").len() <= 16);
}
