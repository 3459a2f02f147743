//! `overturn paper` from the command line: a bodies folder without the shipped bodies refused
//! (from the flag and from the default), a step that fails named with its command line and
//! nothing written, an output path that is a file refused naming it, unknown flags refused, and
//! `--help` lists the flags. Its smallest real run, `--quick`, takes 20 to 40 s in a debug build
//! on 2 shared cores (23 steps), so it is behind `#[ignore]`: every file its README lists is there,
//! each table's sidecar names the step's command, and the README's `figures` line redraws the
//! same figures. (tests/regress_paper_quick.rs checks the files and their bytes in depth.)

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{bin, bodies_dir};

/// `overturn paper --quick -q ARGS…` run in `cwd`.
fn paper(cwd: &Path, args: &[&str], out: &Path) -> Output {
    bin()
        .current_dir(cwd)
        .args(["paper", "--quick", "-q"])
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

/// Exit code 1, no panic, and every fragment in the message.
fn refused(o: &Output, fragments: &[String]) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for f in fragments {
        assert!(err.contains(f.as_str()), "{f:?} not in {err}");
    }
}

const NO_BODIES: &str = "no shipped bodies here; run from the repository root, or give --bodies";

#[test]
fn paper_refuses_a_folder_without_the_shipped_bodies() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let nowhere = tmp.path().join("nowhere");
    // Given by the flag.
    let o = paper(tmp.path(), &["--bodies", nowhere.to_str().unwrap()], &out);
    refused(&o, &[format!("{}: {NO_BODIES}", nowhere.display())]);
    // The default, `bodies`, read from a folder that is not the repository's root.
    let o = paper(tmp.path(), &[], &out);
    refused(&o, &[format!("bodies: {NO_BODIES}")]);
    assert!(!out.exists(), "output written");
}

#[test]
fn paper_names_the_step_that_fails_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    // A bodies folder holding the figure body alone: the first step (the prediction of
    // abstract_linear) cannot read its body.
    let bodies = tmp.path().join("bodies");
    std::fs::create_dir(&bodies).unwrap();
    std::fs::copy(
        bodies_dir().join("rotor_case1.toml"),
        bodies.join("rotor_case1.toml"),
    )
    .unwrap();
    let out = tmp.path().join("out");
    let o = paper(tmp.path(), &["--bodies", bodies.to_str().unwrap()], &out);
    let body = bodies.join("abstract_linear.toml");
    refused(
        &o,
        &[
            format!(
                "step 1: overturn predict {} --out {}: ",
                body.display(),
                out.join("predict").display()
            ),
            format!("{}: cannot read", body.display()),
        ],
    );
    assert!(!out.join("README.md").exists() && !out.join("predict").exists());

    // An output path that is a file: refused, saying so and naming it.
    let file = tmp.path().join("a_file");
    std::fs::write(&file, "").unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let o = paper(root, &[], &file);
    refused(
        &o,
        &[format!(
            "{}: the output path is a file, not a folder",
            file.display()
        )],
    );
}

#[test]
fn paper_refuses_unknown_flags() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = paper(tmp.path(), &["--samples", "5"], &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("unexpected argument '--samples'"), "{err}");
    assert!(!out.exists());
}

#[test]
fn paper_help_names_its_flags() {
    let o = bin().args(["paper", "--help"]).output().unwrap();
    assert!(o.status.success());
    let help = String::from_utf8_lossy(&o.stdout);
    // docs/commands.md, § paper: --bodies (default bodies), --quick into target/paper-quick
    // unless --out is given.
    for fragment in [
        "--quick",
        "--out <OUT>",
        "--bodies <BODIES>",
        "[default: bodies]",
        "target/paper-quick",
    ] {
        assert!(help.contains(fragment), "{fragment} not in\n{help}");
    }
}

/// One row of the README's table: the file and the command that made it.
fn listed(readme: &str) -> Vec<(String, String)> {
    readme
        .lines()
        .filter(|l| l.starts_with("| `"))
        .map(|l| {
            let cells: Vec<&str> = l.trim_matches('|').split(" | ").collect();
            let strip = |c: &str| c.trim().trim_matches('`').to_owned();
            (strip(cells[0]), strip(cells[cells.len() - 1]))
        })
        .collect()
}

/// `overturn paper --quick`: 20 to 40 s in a debug build on 2 shared cores.
#[test]
#[ignore = "20 to 40 s in a debug build on 2 shared cores"]
fn paper_quick_writes_what_its_readme_lists_with_each_steps_command() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("quick");
    let o = bin()
        .current_dir(root)
        .args(["paper", "--quick", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let readme_path = out.join("README.md");
    let stdout = String::from_utf8_lossy(&o.stdout);
    let prefix = format!("wrote 23 steps' files and {} in ", readme_path.display());
    assert!(stdout.starts_with(&prefix), "{stdout}");

    let readme = std::fs::read_to_string(&readme_path).unwrap();
    let rows = listed(&readme);
    assert!(rows.len() >= 50, "{} files listed", rows.len());
    let mut commands: Vec<&str> = rows.iter().map(|(_, c)| c.as_str()).collect();
    commands.sort_unstable();
    commands.dedup();
    assert_eq!(commands.len(), 23, "one command per step: {commands:?}");
    for (file, command) in &rows {
        let path = out.join(file);
        assert!(path.is_file(), "{file} listed but not written");
        if !file.ends_with(".csv") {
            continue;
        }
        // Each table's sidecar names the step's own command, not `paper`.
        let side: toml::Table =
            std::fs::read_to_string(format!("{}.provenance.toml", path.display()))
                .unwrap()
                .parse()
                .unwrap();
        assert_eq!(
            side["command_line"].as_str(),
            Some(command.as_str()),
            "{file}"
        );
        let sub = command.split_whitespace().nth(1).unwrap();
        assert_eq!(side["settings"]["command"].as_str(), Some(sub), "{file}");
    }

    // The README's figures line, run again from the repository's root: the same figures.
    let figures: Vec<&(String, String)> = rows
        .iter()
        .filter(|(f, _)| f.starts_with("figures/"))
        .collect();
    let line = &figures[0].1;
    assert!(figures.iter().all(|(_, c)| c == line));
    let words: Vec<&str> = line.split_whitespace().collect();
    assert_eq!(words[..2], ["overturn", "figures"]);
    let before: Vec<(PathBuf, Vec<u8>)> = figures
        .iter()
        .map(|(f, _)| (out.join(f), std::fs::read(out.join(f)).unwrap()))
        .collect();
    let o = bin().current_dir(root).args(&words[1..]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for (path, bytes) in before {
        assert!(
            std::fs::read(&path).unwrap() == bytes,
            "{} redrawn differently",
            path.display()
        );
    }
}
