//! `overturn evidence --quick`: the paired rapier and reduced runs, the table's counts,
//! McNemar p-value, fractions and control variate against the runs' own tables, and finished
//! runs skipped when started again.

use std::path::Path;

mod common;
use common::bin;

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
    assert_eq!(get("only_full_d2"), only_a.to_string());
    assert_eq!(get("only_reduced_d2"), only_b.to_string());
    let p: f64 = get("mcnemar_p").parse().unwrap();
    assert_eq!(p, overturn::ensemble::stats::mcnemar_exact(only_a, only_b));
    let summary = out.path().join("rapier/eps_2e-2/symmetric_capture.csv");
    assert_eq!(
        get("p12_full"),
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
    assert_eq!(f(get("p12_full_cv")), p_large + d);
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
