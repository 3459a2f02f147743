//! `overturn figures` on a results folder holding the shipped tables it reads (copied from
//! results/): every figure of docs/results.md written as a PNG of its size with a whole SVG
//! beside it, the same bytes as the shipped results/figures, `--rho-eps` choosing the sawtooth's
//! folders; a missing table, body or folder, a changed body and a bad `--rho-eps` refused naming
//! them; `--help` lists the flags with the documented defaults.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{bin, bodies_dir, figure_size};

/// The tables `figures` reads (each with its sidecar), relative to a results folder.
const TABLES: [&str; 11] = [
    "reduced/rotor_case1_reduced_dop853.csv",
    "reduced/rotor_case1_reduced_dop853_summary.csv",
    "predict/rotor_case1_slow.csv",
    "capture/rho_1e-3/rotor_case1_capture.csv",
    "capture/rho_5e-4/rotor_case1_capture.csv",
    "compare/symmetric_compare.csv",
    "compare/symmetric_compare_summary.csv",
    "compare/rotor_case1_compare.csv",
    "compare/rotor_case1_compare_summary.csv",
    "full/symmetric_dt_study.csv",
    "full/rotor_case1_dt_study.csv",
];

/// The figures in the order they are drawn (docs/results.md lists them).
const FIGURES: [&str; 13] = [
    "portrait_rotor_case1",
    "sphere_rotor_case1",
    "action_rotor_case1",
    "sawtooth",
    "compare_symmetric",
    "drift_symmetric",
    "compare_rotor_case1",
    "drift_rotor_case1",
    "body_panels",
    "body_arm",
    "body_wobble",
    "body_satellite_urdf",
    "body_arm_mjcf",
];

/// The repository's results folder.
fn shipped_results() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("results")
}

/// A results folder under `dir` with the shipped tables `figures` reads and their sidecars.
fn results_folder(dir: &Path) -> PathBuf {
    let results = dir.join("results");
    for t in TABLES {
        for f in [t.to_owned(), format!("{t}.provenance.toml")] {
            let to = results.join(&f);
            std::fs::create_dir_all(to.parent().unwrap()).unwrap();
            std::fs::copy(shipped_results().join(&f), &to)
                .unwrap_or_else(|e| panic!("results/{f}: {e}"));
        }
    }
    results
}

/// `overturn figures --results RESULTS --bodies BODIES ARGS…`.
fn figures(results: &Path, bodies: &Path, args: &[&str]) -> Output {
    bin()
        .arg("figures")
        .arg("--results")
        .arg(results)
        .arg("--bodies")
        .arg(bodies)
        .args(args)
        .output()
        .unwrap()
}

/// Width and height of a PNG, after checking its signature.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&bytes[16..20]), be(&bytes[20..24]))
}

/// The PNG files in `dir`.
fn pngs_in(dir: &Path) -> usize {
    std::fs::read_dir(dir).map_or(0, |rd| {
        rd.filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "png")
        })
        .count()
    })
}

#[test]
fn figures_redraws_every_figure_of_a_results_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let results = results_folder(tmp.path());
    let o = figures(&results, &bodies_dir(), &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let dir = results.join("figures");
    let printed: Vec<String> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(str::to_owned)
        .collect();
    let expected: Vec<String> = FIGURES
        .iter()
        .map(|s| {
            format!(
                "wrote {} (and .svg)",
                dir.join(format!("{s}.png")).display()
            )
        })
        .collect();
    assert_eq!(printed, expected);
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2 * FIGURES.len());
    for stem in FIGURES {
        let png = std::fs::read(dir.join(format!("{stem}.png"))).unwrap();
        let size = figure_size(stem);
        assert_eq!(png_size(&png), size, "{stem}");
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
        assert!(
            svg.starts_with("<svg")
                && svg.trim_end().ends_with("</svg>")
                && svg.contains(&format!("width=\"{}\"", size.0)),
            "{stem}: SVG incomplete"
        );
        // results/figures was drawn by this command from the same tables: the same bytes (a
        // change of a figure is redrawn there with `overturn figures --results results`).
        for ext in ["png", "svg"] {
            let f = format!("{stem}.{ext}");
            assert!(
                std::fs::read(dir.join(&f)).unwrap()
                    == std::fs::read(shipped_results().join("figures").join(&f)).unwrap(),
                "{f} differs from results/figures/{f}"
            );
        }
    }

    // --rho-eps names the sawtooth's folders: the two series swapped give another sawtooth of
    // the same size, and leave the other figures as they were.
    let before: Vec<Vec<u8>> = FIGURES
        .iter()
        .map(|s| std::fs::read(dir.join(format!("{s}.png"))).unwrap())
        .collect();
    let o = figures(&results, &bodies_dir(), &["--rho-eps", "5e-4,1e-3"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for (stem, old) in FIGURES.iter().zip(&before) {
        let new = std::fs::read(dir.join(format!("{stem}.png"))).unwrap();
        assert_eq!(png_size(&new), figure_size(stem), "{stem}");
        assert_eq!(&new == old, *stem != "sawtooth", "{stem} after --rho-eps");
    }
}

#[test]
fn figures_refuses_missing_or_changed_input_naming_it() {
    let tmp = tempfile::tempdir().unwrap();
    let results = results_folder(tmp.path());
    let figs = results.join("figures");
    let nowhere = tmp.path().join("nowhere");
    let run = |results: &Path, bodies: &Path, args: &[&str], fragments: &[String]| {
        let o = figures(results, bodies, args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        for f in fragments {
            assert!(err.contains(f), "{args:?}: {f:?} not in {err}");
        }
    };
    // One ε for the sawtooth: refused before any figure is drawn.
    run(
        &results,
        &bodies_dir(),
        &["--rho-eps", "1e-3"],
        &["--rho-eps 1e-3: give two values of ε".into()],
    );
    assert_eq!(pngs_in(&figs), 0, "a figure was drawn");
    // A sweep folder that is not there: its table named, and what to do.
    run(
        &results,
        &bodies_dir(),
        &["--rho-eps", "2e-3,1e-3"],
        &[
            results
                .join("capture/rho_2e-3/rotor_case1_capture.csv")
                .display()
                .to_string(),
            "run the step that writes it first".into(),
        ],
    );
    // No results folder: the first table it reads named.
    run(
        &nowhere,
        &bodies_dir(),
        &[],
        &[nowhere
            .join("reduced/rotor_case1_reduced_dop853.csv")
            .display()
            .to_string()],
    );
    // No bodies: the body file named.
    run(
        &results,
        &nowhere,
        &[],
        &[
            nowhere.join("rotor_case1.toml").display().to_string(),
            "cannot read".into(),
        ],
    );
    // A trajectory made from another body file (its hash in the sidecar changed): refused
    // naming the table and both hashes.
    let table = results.join("reduced/rotor_case1_reduced_dop853.csv");
    let side = PathBuf::from(format!("{}.provenance.toml", table.display()));
    let text = std::fs::read_to_string(&side).unwrap();
    let hash = format!(
        "{:016x}",
        common::fnv1a64(&std::fs::read(bodies_dir().join("rotor_case1.toml")).unwrap())
    );
    let line = format!("fnv1a64 = \"{hash}\"");
    assert!(text.contains(&line), "{line} not in the sidecar");
    std::fs::write(&side, text.replace(&line, "fnv1a64 = \"0123456789abcdef\"")).unwrap();
    run(
        &results,
        &bodies_dir(),
        &[],
        &[
            table.display().to_string(),
            "made from a body with hash 0123456789abcdef".into(),
            format!("rotor_case1 has hash {hash}"),
        ],
    );
}

#[test]
fn figures_help_names_its_flags_and_the_documented_defaults() {
    let o = bin().args(["figures", "--help"]).output().unwrap();
    assert!(o.status.success());
    let help = String::from_utf8_lossy(&o.stdout);
    // docs/commands.md, § figures.
    for (flag, default) in [
        ("--results <RESULTS>", "results"),
        ("--bodies <BODIES>", "bodies"),
        ("--rho-eps <RHO_EPS>", "1e-3,5e-4"),
    ] {
        // The flag's entry: its line and the wrapped lines below it, up to the next flag.
        let mut lines = help
            .lines()
            .skip_while(|l| !l.trim_start().starts_with(flag));
        let first = lines
            .next()
            .unwrap_or_else(|| panic!("{flag} not in\n{help}"));
        let entry: String = std::iter::once(first)
            .chain(lines.take_while(|l| !l.trim_start().starts_with('-')))
            .collect::<Vec<_>>()
            .join(" ");
        assert!(
            entry.contains(&format!("[default: {default}]")),
            "{flag}: {entry}"
        );
    }
}
