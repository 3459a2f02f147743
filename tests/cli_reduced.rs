//! `overturn reduced`: the trajectory, transitions and summary tables for both integrators
//! (501 rows to τ = K, |G| conserved, the first crossing near τ*), and its bad flags refused
//! with a message naming them.

use std::path::Path;

mod common;
use common::{bin, CSV_G_DRIFT};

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
        (vec!["--integrator", "fixed", "--dt", "0"], "--dt 0"),
        (
            vec!["--integrator", "dop853", "--rtol", "nan"],
            "--rtol NaN",
        ),
        (vec!["--integrator", "euler"], "euler"),
        (
            vec!["--integrator", "fixed", "--dt", "1e-300"],
            "dt is too small",
        ),
        (vec!["--integrator", "fixed", "--dt", "1e6"], "exceeds"),
        (vec!["--rtol", "1e-20"], "--rtol 1e-20: must lie in"),
        (vec!["--rows", "100000000"], "--rows 100000000"),
        (vec!["--rows", "0"], "--rows 0: must lie in [1, 10000000]"),
        // An ε whose DOP853 run would take ~10⁹ steps or more: refused before it starts.
        (
            vec!["--eps", "1e-9"],
            "DOP853 would take about 1.600692e9 steps",
        ),
        (vec!["--eps", "1e-300"], "over its limit 1e9"),
    ] {
        let out = tempfile::tempdir().unwrap();
        let dir = out.path().join("o");
        let o = bin()
            .arg("reduced")
            .arg(&path)
            .args(&args)
            .arg("--out")
            .arg(&dir)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} accepted");
        assert!(!dir.exists(), "{args:?}: a refused run created its folder");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(
            err.contains(fragment),
            "{args:?}: {fragment:?} not in {err}"
        );
    }
}

/// One writer per run for every command: a second `reduced` into the folder of one that holds
/// its lock is refused naming the holder, and writes nothing; the first's lock gone, it runs.
#[test]
fn a_second_writer_into_one_folder_is_refused_naming_the_holder() {
    let out = tempfile::tempdir().unwrap();
    let lock = out.path().join("symmetric_reduced.lock");
    let held = overturn::output::WriterLock::acquire(&lock, "reduced symmetric").unwrap();
    let run = || {
        bin()
            .args(["reduced", "--eps", "4e-3", "--rows", "5"])
            .arg(common::body_file("symmetric"))
            .arg("--out")
            .arg(out.path())
            .output()
            .unwrap()
    };
    let o = run();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("is held by another run (reduced symmetric: host ")
            && err.contains(&format!("pid {}", std::process::id())),
        "{err}"
    );
    let files: Vec<_> = std::fs::read_dir(out.path()).unwrap().collect();
    assert_eq!(files.len(), 1, "the refused run wrote beside the lock");
    drop(held);
    let o = run();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!lock.exists(), "the lock file stays after the run");
}

/// `--out` naming a regular file: said so, naming it (not `File exists (os error 17)`).
#[test]
fn an_output_path_that_is_a_file_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("plain");
    std::fs::write(&file, "x").unwrap();
    for out in [file.clone(), file.join("below")] {
        let o = bin()
            .args(["reduced", "--eps", "4e-3", "--rows", "5"])
            .arg(common::body_file("symmetric"))
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(
            err.contains(&format!(
                "{}: the output path is a file, not a folder",
                file.display()
            )),
            "{err}"
        );
        assert!(!err.contains("os error"), "{err}");
    }
}
