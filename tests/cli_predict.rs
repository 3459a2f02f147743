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
