//! What identifies a run for `--resume`, for its shards and for MPI ranks: the settings that
//! change its rows, each under the name the run gives it (the command line turns the names into
//! flags), one `name = value` line each. A file of another run is refused with the settings that
//! differ ([`differences`]), not with two dumps to compare by eye.

use std::fmt::Display;

/// The settings of a run, in a fixed order.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Identity(Vec<(String, String)>);

impl Identity {
    /// An identity with the crate's version and the body (name and hash).
    pub fn new(body: &crate::body::Body) -> Self {
        let mut id = Identity::default();
        id.set("version", concat!("overturn ", env!("CARGO_PKG_VERSION")));
        id.set(
            "body",
            format!("{} (fnv1a64 {:016x})", body.name, body.hash),
        );
        id
    }

    /// Adds the setting `name` with its value.
    pub fn set(&mut self, name: &str, value: impl Display) -> &mut Self {
        self.0.push((name.to_owned(), value.to_string()));
        self
    }

    /// The text: `name = value` lines.
    pub fn text(&self) -> String {
        self.0.iter().map(|(k, v)| format!("{k} = {v}\n")).collect()
    }
}

/// A setting whose value differs between the run and a file, with both values (`None`: the
/// setting is not in that one).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Difference {
    /// The setting's name.
    pub setting: String,
    /// Its value in the run.
    pub run: Option<String>,
    /// Its value in the file.
    pub file: Option<String>,
}

fn lines(text: &str) -> Vec<(String, String)> {
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| match l.split_once(" = ") {
            Some((k, v)) => (k.trim().to_owned(), v.trim().to_owned()),
            // Not an identity of this form (an older file): the whole line as its value.
            None => ("identity".to_owned(), l.trim().to_owned()),
        })
        .collect()
}

/// The settings whose values differ between the identity texts of the run and of a file, in
/// the run's order (then the file's extra ones).
pub fn differences(run: &str, file: &str) -> Vec<Difference> {
    let (a, b) = (lines(run), lines(file));
    let get =
        |v: &[(String, String)], k: &str| v.iter().find(|(x, _)| x == k).map(|(_, y)| y.clone());
    let mut out: Vec<Difference> = Vec::new();
    for (k, v) in &a {
        let theirs = get(&b, k);
        if theirs.as_deref() != Some(v.as_str()) && !out.iter().any(|d| &d.setting == k) {
            out.push(Difference {
                setting: k.clone(),
                run: Some(v.clone()),
                file: theirs,
            });
        }
    }
    for (k, v) in &b {
        if get(&a, k).is_none() && !out.iter().any(|d| &d.setting == k) {
            out.push(Difference {
                setting: k.clone(),
                run: None,
                file: Some(v.clone()),
            });
        }
    }
    out
}

/// `seed: 1 in the run, 2 in this shard; …`, with `name(setting)` naming each setting.
pub fn describe(differences: &[Difference], file: &str, name: impl Fn(&str) -> String) -> String {
    differences
        .iter()
        .map(|d| {
            let v = |x: &Option<String>| x.clone().unwrap_or_else(|| "not set".to_owned());
            format!(
                "{}: {} in the run, {} in this {file}",
                name(&d.setting),
                v(&d.run),
                v(&d.file)
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// `x` exactly as an identity records it: Rust's `Debug`, the shortest text that reads back as
/// the same value (a float's every digit, an enum's name). Identities are compared as text, so
/// this must not change; it is not a message.
pub fn exact(x: impl std::fmt::Debug) -> String {
    format!("{x:?}") // exact: the identity's text, compared by resume and merge
}
