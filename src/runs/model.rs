//! `model`: a URDF or MJCF file described as its reader reads it, and optionally a body file
//! that names it, schedules every independent joint with a placeholder motion and starts where
//! the overturn falls mid-horizon.

use super::{bad, RunError};
use crate::body::import::describe::{describe, Description};
use crate::body::import::{ModelFormat, ModelJointKind};
use crate::output::OutputError;
use std::fmt::Write as _;
use std::path::{Component, Path, PathBuf};

/// Describe a model file, and write a body file for it.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelReport {
    /// The model file.
    pub file: PathBuf,
    /// Its format (none: from the extension).
    pub format: Option<ModelFormat>,
    /// MJCF: the world body that is the base, where the world holds several.
    pub root: Option<String>,
    /// A body file to write (it must not exist).
    pub body_file: Option<PathBuf>,
}

/// What `model` found and wrote.
#[derive(Debug)]
pub struct ModelOutcome {
    /// The model.
    pub description: Description,
    /// The body file written, with what its start is.
    pub body_file: Option<(PathBuf, String)>,
    /// Its figure (`body_<name>.png` beside it: the parts at four τ, the model's bodies as
    /// their inertia-equivalent boxes).
    pub figure: Option<PathBuf>,
}

/// The slow time at which the written body's start is placed to cross (mid-horizon, K = 1).
const CROSSING_AT: f64 = 0.5;

/// How often the placeholder motions are halved when the body they make is refused for its
/// moments (two principal moments meeting on [0, K]); 2⁻⁶ of the first amplitude is still a
/// motion to edit.
const HALVINGS: usize = 6;

impl ModelReport {
    /// Reads and describes the model; writes the body file if asked.
    pub fn execute(&self) -> Result<ModelOutcome, RunError> {
        let description = describe(&self.file, self.format, self.root.as_deref())
            .map_err(crate::error::Error::from)?;
        let (body_file, figure) = match &self.body_file {
            None => (None, None),
            Some(out) => {
                let start = self.write_body_file(&description, out)?;
                let body = super::load_body(out, &mut crate::output::Provenance::default())?;
                let folder = out.parent().unwrap_or_else(|| Path::new(""));
                let png = crate::report::draw::draw_body(&body, folder)
                    .map_err(crate::error::Error::from)?;
                (Some((out.clone(), start)), Some(png))
            }
        };
        Ok(ModelOutcome {
            description,
            body_file,
            figure,
        })
    }

    /// Writes the body file `out` for the model: placeholder ramps, halved while the body they
    /// make is refused for its moments; the start placed to cross at τ = 1/2 where one can.
    fn write_body_file(&self, d: &Description, out: &Path) -> Result<String, RunError> {
        if out.exists() {
            return Err(bad(
                "body_file",
                out.display(),
                "exists: give a path that does not, so that no file is overwritten",
            ));
        }
        let folder = out.parent().unwrap_or_else(|| Path::new(""));
        let model = relative(&self.file, folder);
        let name = out
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .filter(|s| crate::body::valid_name(s))
            .unwrap_or_else(|| "model".to_owned());
        let mut scale = 1.0;
        for _ in 0..HALVINGS {
            let plain = body_text(d, &name, &model, self, scale, false);
            let body = crate::body::parse(&plain, out).map_err(crate::error::Error::from)?;
            if crate::mass_geometry::MassModel::new(&body).is_err() {
                // Two principal moments meet on [0, K] (or change order): smaller motions.
                scale *= 0.5;
                continue;
            }
            // The ramps as written, then the other way (S(τ) may shrink one way and grow the
            // other): the first whose body has a start crossing at τ = 1/2.
            let mut why = String::new();
            for sign in [1.0, -1.0] {
                let text = body_text(d, &name, &model, self, scale * sign, true);
                match crate::body::parse_with(&text, out, &super::place_start) {
                    Ok(b) => {
                        write(out, &text)?;
                        return Ok(b.placed_start.unwrap_or_default());
                    }
                    Err(e) if e.kind() == "body.invalid.no_start" => {
                        if why.is_empty() {
                            why = e.to_string();
                        }
                    }
                    // The reversed ramps may make moments meet: keep the first.
                    Err(_) if sign < 0.0 => {}
                    Err(e) => return Err(crate::error::Error::from(e).into()),
                }
            }
            write(out, &plain)?;
            return Ok(format!("l = π, L = 0.5, a placeholder: {why}"));
        }
        // The last halving's geometry error, as the body file would give it.
        let plain = body_text(d, &name, &model, self, scale, false);
        let body = crate::body::parse(&plain, out).map_err(crate::error::Error::from)?;
        match crate::mass_geometry::MassModel::new(&body) {
            Err(e) => Err(crate::error::Error::from(e).into()),
            Ok(_) => {
                write(out, &plain)?;
                Ok("l = π, L = 0.5 (a placeholder)".to_owned())
            }
        }
    }
}

fn write(out: &Path, text: &str) -> Result<(), RunError> {
    std::fs::write(out, text).map_err(|error| {
        crate::error::Error::from(OutputError::Io {
            path: out.to_path_buf(),
            error,
        })
        .into()
    })
}

/// The body file's text: the model, a placeholder ramp for every independent joint (`scale`
/// times the first amplitude), and the experiment; its start placed to cross at τ = 1/2
/// (`placed`) or a placeholder point.
fn body_text(
    d: &Description,
    name: &str,
    model: &str,
    run: &ModelReport,
    scale: f64,
    placed: bool,
) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "# A body of {file}, written by `overturn model {file} --body-file …`.\n\
         # EDIT THE SCHEDULE: every independent joint below has a PLACEHOLDER motion (a smooth\n\
         # ramp from the model's pose over part of its range), not a motion anyone studied.\n\
         # Coupled joints follow their masters and are not listed.\n\
         name = \"{name}\"\n\n[model]\nfile = \"{model}\"",
        file = d.file.display()
    );
    if let Some(r) = &run.root {
        let _ = writeln!(t, "root = {r:?}"); // exact: a TOML string of the body file
    }
    if let Some(f) = run.format {
        let _ = writeln!(
            t,
            "format = \"{}\"",
            match f {
                ModelFormat::Urdf => "urdf",
                ModelFormat::Mjcf => "mjcf",
            }
        );
    }
    let _ = writeln!(t, "\n[model.schedule]");
    // A length scale for slides without a range: the model's radius of gyration.
    let size = (d.moments[0] / d.mass.max(f64::MIN_POSITIVE)).sqrt();
    for (k, (_, j)) in d.independent().into_iter().enumerate() {
        let (start, end) = (0.1 + 0.05 * (k % 4) as f64, 0.9 - 0.05 * (k % 3) as f64);
        let ramp = |from: f64, to: f64| {
            // exact: the body file's numbers, read back as the same values.
            format!("{{ kind = \"smootherstep\", from = {from:?}, to = {to:?}, start = {start:?}, end = {end:?} }}")
        };
        let key = toml_key(&j.name);
        let line = match j.kind {
            ModelJointKind::Ball => format!("{key} = [0.0, 0.0, {}]", ramp(0.0, 0.5 * scale)),
            kind => {
                let default = if kind == ModelJointKind::Hinge {
                    0.5
                } else {
                    0.1 * size
                };
                let (from, to) = placeholder(j.reference, j.range, default * scale, scale);
                format!("{key} = {}", ramp(from, to))
            }
        };
        let _ = writeln!(t, "{line}   # placeholder");
    }
    let initial = if placed {
        format!("{{ l = 3.141592653589793, crossing_at = {CROSSING_AT:?} }}") // exact: the file's number
    } else {
        "{ l = 3.141592653589793, L = 0.5 }   # placeholder: no start on l = π crosses at τ = 0.5"
            .to_owned()
    };
    let _ = writeln!(
        t,
        "\n[experiment]\nepsilon = 1e-3\ng_norm = 1.0\nhorizon = 1.0\ninitial = {initial}"
    );
    t
}

/// A ramp from the model's pose `reference` (always: the body starts where the model is): a
/// quarter of the range (`scale` of it, the sign of `scale` turning it round) towards its
/// farther end, kept in the range when it starts there; or `default` (signed as given) without
/// a range.
fn placeholder(reference: f64, range: Option<[f64; 2]>, default: f64, scale: f64) -> (f64, f64) {
    match range {
        Some([lo, hi]) if hi > lo => {
            let step = 0.25 * (hi - lo) * scale;
            let to = if hi - reference >= reference - lo {
                reference + step
            } else {
                reference - step
            };
            let inside = (lo..=hi).contains(&reference);
            (reference, if inside { to.clamp(lo, hi) } else { to })
        }
        _ => (reference, reference + default),
    }
}

/// A TOML key: bare where it can be, quoted otherwise.
fn toml_key(name: &str) -> String {
    if !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        name.to_owned()
    } else {
        format!("{:?}", name) // exact: a quoted TOML key
    }
}

/// `path` relative to the folder `from` (both taken from the current folder when relative), as
/// a body file names its model; the absolute path where no relative one exists.
fn relative(path: &Path, from: &Path) -> String {
    let abs = |p: &Path| {
        let p = if p.is_absolute() {
            p.to_path_buf()
        } else {
            std::env::current_dir().unwrap_or_default().join(p)
        };
        p.components().fold(PathBuf::new(), |mut acc, c| {
            match c {
                Component::ParentDir => {
                    acc.pop();
                }
                Component::CurDir => {}
                other => acc.push(other),
            }
            acc
        })
    };
    let (p, f) = (abs(path), abs(from));
    let common = p
        .components()
        .zip(f.components())
        .take_while(|(a, b)| a == b)
        .count();
    // Nothing but the root in common: the absolute path reads better than a climb to it.
    if common <= 1 {
        return p.display().to_string();
    }
    let mut r = PathBuf::new();
    for _ in f.components().skip(common) {
        r.push("..");
    }
    for c in p.components().skip(common) {
        r.push(c);
    }
    r.to_string_lossy().replace('\\', "/")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_paths() {
        assert_eq!(
            relative(Path::new("/a/b/m.xml"), Path::new("/a/c")),
            "../b/m.xml"
        );
        assert_eq!(
            relative(Path::new("/a/b/m.xml"), Path::new("/t")),
            "/a/b/m.xml"
        );
        assert_eq!(
            relative(Path::new("/a/b/m.xml"), Path::new("/a/b")),
            "m.xml"
        );
        assert_eq!(
            relative(Path::new("/a/b/./x/../m.xml"), Path::new("/a")),
            "b/m.xml"
        );
    }

    #[test]
    fn placeholders_stay_in_range() {
        assert_eq!(placeholder(0.0, Some([-1.0, 1.0]), 0.5, 1.0), (0.0, 0.5));
        assert_eq!(placeholder(0.9, Some([-1.0, 1.0]), 0.5, 1.0), (0.9, 0.4));
        // A ref outside the range: the ramp still starts there, towards the range.
        assert_eq!(placeholder(2.0, Some([-1.0, 1.0]), 0.5, 0.5), (2.0, 1.75));
        assert_eq!(placeholder(0.1, None, 0.5, 1.0), (0.1, 0.6));
        assert_eq!(placeholder(0.0, Some([-1.0, 1.0]), 0.5, -1.0), (0.0, -0.5));
    }
}
