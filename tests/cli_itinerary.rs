//! `overturn itinerary`: its three tables (samples, itinerary, offsets) with sidecars, the
//! final probabilities summing to 1 at each ε, and bad arguments refused with a message.

use std::path::Path;

mod common;
use common::bin;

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
