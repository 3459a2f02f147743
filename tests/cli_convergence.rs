//! `overturn convergence --quick`: its tables and figures, `departure_disc` as written, and
//! every run skipped with the same table when started again.

use std::path::Path;

mod common;
use common::bin;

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
    // The sidecar names the batched engine's step, its default at that ε; a table made at
    // another step (a default changed since) is not taken for this run's: it runs again.
    let sidecar = out
        .path()
        .join("rotor_case2_even/delta_0.05/eps_8e-3/rotor_case2_even_capture.csv.provenance.toml");
    let text = std::fs::read_to_string(&sidecar).unwrap();
    let body = overturn::body::load(&root.join("bodies/rotor_case2_even.toml")).unwrap();
    let rot = overturn::reduced::rotation_time_of(&body).unwrap();
    let dt = overturn::reduced::batch::default_dt_fraction(8e-3) * rot;
    let line = format!("batch_dt = \"{dt:e}\"");
    assert!(text.contains(&line), "{line} not in\n{text}");
    std::fs::write(
        &sidecar,
        text.replace(&line, &format!("batch_dt = \"{:e}\"", dt / 10.0)),
    )
    .unwrap();
    let third = go();
    assert_eq!(third.matches("done:").count(), 2, "{third}");
    assert_eq!(third.matches("running:").count(), 1, "{third}");
    assert_eq!(
        std::fs::read_to_string(out.path().join("convergence.csv")).unwrap(),
        table
    );
}
