//! Provenance sidecars: the table's digest, the source state instead of a dirty tree, and a
//! rerun of the same result leaving its sidecar as it was.

use nalgebra::{Matrix3, Vector3};
use overturn::output::{Entries, Provenance, Sidecar};
use overturn::runs::export::TableRow;

fn rows(h: f64) -> Vec<TableRow> {
    (0..3)
        .map(|i| TableRow::new(i as f64, &Matrix3::identity(), &Vector3::new(0.0, h, 0.0)))
        .collect()
}

fn prov(seed: &str) -> Provenance {
    let mut s = Entries::default();
    s.set("command", "probe");
    s.set("seed", seed);
    Provenance::new("overturn probe".to_owned(), s)
}

#[test]
fn a_rerun_of_the_same_result_keeps_its_sidecar() {
    let dir = tempfile::tempdir().unwrap();
    let table = dir.path().join("t.csv");
    prov("1").write_table(&table, &rows(0.1)).unwrap();
    let first = Sidecar::read(&table).unwrap();
    // The digest is the table's; the commit names no dirty tree.
    assert_eq!(
        first.table_fnv1a64,
        format!(
            "{:016x}",
            overturn::digest::fnv1a64(&std::fs::read(&table).unwrap())
        )
    );
    assert!(!first.git_commit.contains("dirty"), "{}", first.git_commit);
    // A record made from unchanged source at another commit: kept by a rerun of the same bytes.
    let side = Sidecar::path_of(&table);
    let text = std::fs::read_to_string(&side).unwrap();
    // Edited line by line: the sidecar's tables keep their order (units follow the header).
    let clean: String = text
        .lines()
        .map(|l| {
            if l.starts_with("git_commit =") {
                "git_commit = \"0123abc\"".to_owned()
            } else if l.starts_with("source_changes =") {
                "source_changes = []".to_owned()
            } else if l.starts_with("command_line =") {
                "command_line = \"overturn probe --spelt-otherwise\"".to_owned()
            } else {
                l.to_owned()
            }
        })
        .map(|l| l + "\n")
        .collect();
    std::fs::write(&side, &clean).unwrap();
    prov("1").write_table(&table, &rows(0.1)).unwrap();
    assert_eq!(
        std::fs::read_to_string(&side).unwrap(),
        clean,
        "the same result rewrote its sidecar"
    );
    // Other bytes, or another setting: a new record.
    prov("1").write_table(&table, &rows(0.2)).unwrap();
    let other = Sidecar::read(&table).unwrap();
    assert_ne!(other.git_commit, "0123abc");
    assert_ne!(other.table_fnv1a64, first.table_fnv1a64);
    std::fs::write(&side, &clean).unwrap();
    prov("1").write_table(&table, &rows(0.1)).unwrap();
    prov("2").write_table(&table, &rows(0.1)).unwrap();
    assert_eq!(Sidecar::read(&table).unwrap().settings.0[1].1, "2");
    // A record from changed source is not kept, even for the same bytes.
    let changed = clean.replace("source_changes = []", "source_changes = [\"src/lib.rs\"]");
    std::fs::write(&side, changed).unwrap();
    prov("1").write_table(&table, &rows(0.1)).unwrap();
    assert_ne!(Sidecar::read(&table).unwrap().git_commit, "0123abc");
}
