//! Helpers shared by the integration tests.
#![allow(dead_code)]

pub mod messages;

use overturn::body::{load, Body};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The `overturn` binary of this build, for the `cli_*` and regression tests.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_overturn"))
}

/// The `bodies/` folder of the repository.
pub fn bodies_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies")
}

/// Every shipped body file, sorted; at least the five `docs/commands.md` lists (§ `overturn
/// predict`).
pub fn shipped_bodies() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(bodies_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    assert!(v.len() >= 5, "expected the shipped bodies, found {v:?}");
    v
}

/// A shipped body by file name, loaded and validated.
pub fn shipped(name: &str) -> Body {
    load(&bodies_dir().join(name)).unwrap()
}

/// A body whose parts turn the principal axes relative to the base: a ball on a 3-D curve and
/// a rotor on an oblique axis, on a box base.
pub const TURNING: &str = r#"
[base]
shape = { kind = "cuboid", half_extents = [0.5, 0.8, 1.0] }
density = 1.0

[[point_mass]]
mass = 0.15
radius = 0.05
path = { kind = "curve", x = { kind = "linear", value = 0.2, rate = 0.3 }, y = { kind = "sine", mean = 0.3, amplitude = 0.2, period = 1.3 }, z = { kind = "smootherstep", from = -0.2, to = 0.4, start = 0.0, end = 1.0 } }

[[rotor]]
mass = 0.1
radius = 0.2
half_length = 0.02
axis = [0.3, 1.0, 0.2]
position = [-0.2, -0.3, 0.1]
spin = { kind = "linear", value = 0.0, rate = 20.0 }

[experiment]
epsilon = 5e-3
g_norm = 1.0
horizon = 1.0
initial = { l = 2.0, L = 0.6 }
"#;

/// |G| along a CSV trajectory: DOP853 at rtol 1e-12 and the splitting keep it to ~1e-11 over
/// the run (`docs/reduced-model.md`, § Cost and accuracy per trajectory); the bound allows 100×.
pub const CSV_G_DRIFT: f64 = 1e-9;

/// FNV-1a 64 of bytes (the hash the sidecars give for body files); kept apart from
/// `overturn::digest::fnv1a64`, so the sidecars' hashes are checked against a second implementation.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Every file under `dir`, recursively, appended to `out`.
pub fn files_under(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            files_under(&p, out);
        } else {
            out.push(p);
        }
    }
}

/// `overturn predict -q` on the body file `body` (outputs under `out`) exits 1 and its standard
/// error contains `expected`: the binary's side of a bad-input case.
pub fn predict_refuses(body: &Path, out: &Path, expected: &str) {
    let run = bin()
        .args(["predict", "-q", "--out"])
        .arg(out)
        .arg(body)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{}: {err}", body.display());
    assert!(
        err.contains(expected),
        "{}: {err} lacks {expected:?}",
        body.display()
    );
}

/// `text` with field `col` (comma-separated) of line `line` (0-based) replaced by
/// `change(field)`, every line ending in a newline: an edited row of a run's file.
pub fn with_field_changed(
    text: &str,
    line: usize,
    col: usize,
    change: impl Fn(&str) -> String,
) -> String {
    text.lines()
        .enumerate()
        .map(|(i, l)| {
            if i == line {
                let mut f: Vec<String> = l.split(',').map(str::to_owned).collect();
                f[col] = change(&f[col]);
                f.join(",") + "\n"
            } else {
                format!("{l}\n")
            }
        })
        .collect()
}

/// A CSV file's header and rows.
pub fn read_csv(path: &Path) -> (Vec<String>, Vec<csv::StringRecord>) {
    let mut rdr =
        csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let header = rdr.headers().unwrap().iter().map(str::to_owned).collect();
    let rows = rdr.records().map(|r| r.unwrap()).collect();
    (header, rows)
}

/// Field `name` of `row` under `header`.
pub fn field<'a>(header: &[String], row: &'a csv::StringRecord, name: &str) -> &'a str {
    &row[header.iter().position(|h| h == name).unwrap()]
}

/// Field `name` of `row` as a number.
pub fn num(header: &[String], row: &csv::StringRecord, name: &str) -> f64 {
    field(header, row, name).parse().unwrap()
}

/// Equal, or within `tol` relative (both infinite counts as equal: a gain over a variance 0).
pub fn same(a: f64, b: f64, tol: f64) -> bool {
    a == b || (a - b).abs() <= tol * b.abs().max(f64::MIN_POSITIVE)
}

/// Width and height of a PNG, after checking its signature.
pub fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&bytes[16..20]), be(&bytes[20..24]))
}

/// The default shown after `flag` in `help` (the `[default: …]` before the next flag).
pub fn default_of(help: &str, flag: &str) -> Option<String> {
    let mut lines = help
        .lines()
        .skip_while(|l| !l.trim_start().starts_with(flag));
    let first = lines.next()?;
    std::iter::once(first)
        .chain(lines.take_while(|l| !l.trim_start().starts_with('-')))
        .find_map(|l| {
            let (_, rest) = l.split_once("[default: ")?;
            Some(rest.trim_end().trim_end_matches(']').to_owned())
        })
}

/// Numbers of a default shown by clap (space-separated) or written in the docs (commas).
pub fn numbers(s: &str) -> Vec<f64> {
    s.split([' ', ','])
        .filter(|x| !x.is_empty())
        .map(|x| x.parse().unwrap())
        .collect()
}

/// The sidecar of `table`, parsed.
pub fn sidecar(table: &Path) -> toml::Table {
    let path = PathBuf::from(format!("{}.provenance.toml", table.display()));
    std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .parse()
        .unwrap()
}

/// `overturn <command> --help` names every one of `flags` and shows the `documented`
/// (flag, default) pairs (numbers compared as numbers, lists as lists) and `--out`'s default.
pub fn help_shows(command: &str, flags: &[&str], documented: &[(&str, &str)], out: &str) {
    let o = bin().args([command, "--help"]).output().unwrap();
    assert!(o.status.success());
    let help = String::from_utf8_lossy(&o.stdout);
    for flag in flags {
        assert!(help.contains(flag), "{flag} not in\n{help}");
    }
    for (flag, want) in documented {
        let shown = default_of(&help, &format!("{flag} <"))
            .unwrap_or_else(|| panic!("no default for {flag} in\n{help}"));
        assert_eq!(numbers(&shown), numbers(want), "{flag}");
    }
    assert_eq!(default_of(&help, "--out <").as_deref(), Some(out));
}

/// The figure `png` is a PNG of `size` and its `.svg` beside it a whole SVG.
pub fn figure_is_whole(png: &Path, size: (u32, u32)) {
    assert_eq!(png_size(png), size, "{}", png.display());
    let svg = std::fs::read_to_string(png.with_extension("svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
}

/// The sidecar of `table`: it counts `rows` rows, names the command line of `command` and
/// holds every one of `settings`; returned for the checks of the caller.
pub fn sidecar_names(
    table: &Path,
    rows: i64,
    command: &str,
    settings: &[(&str, &str)],
) -> toml::Table {
    let side = sidecar(table);
    assert_eq!(side["rows"].as_integer(), Some(rows));
    assert!(side["command_line"]
        .as_str()
        .unwrap()
        .starts_with(&format!("overturn {command} ")));
    let have = side["settings"].as_table().unwrap();
    for (k, v) in settings {
        assert_eq!(have[*k].as_str(), Some(*v), "settings.{k}");
    }
    side
}

/// Pixel size of each figure `overturn figures` draws.
pub fn figure_size(stem: &str) -> (u32, u32) {
    match stem.split('_').next().unwrap() {
        "portrait" => (1500, 600),
        "sphere" => (800, 800),
        "action" | "sawtooth" => (1000, 600),
        "compare" => (1100, 800),
        "drift" => (900, 600),
        "body" => (1400, 760),
        other => panic!("unexpected figure {other}"),
    }
}

/// The shipped body file `bodies/<name>.toml`.
pub fn body_file(name: &str) -> PathBuf {
    bodies_dir().join(format!("{name}.toml"))
}

/// `overturn <command> BODIES… ARGS… --out OUT` (a study over body files), its output.
pub fn study(command: &str, bodies: &[PathBuf], args: &[&str], out: &Path) -> std::process::Output {
    bin()
        .arg(command)
        .args(bodies)
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}
