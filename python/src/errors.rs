//! The module's exceptions: `overturn.Error` and its subclasses for body files, settings and
//! engines, each with the command line's message, its flags named as the keywords that set
//! them, and the error's stable kind (`.kind`, as `Error::kind` gives it).

use crate::cli;
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    overturn,
    Error,
    PyException,
    "An overturn run refused or failed; `.kind` is its stable kind (`body.parse`, `run.setting`, …)."
);
create_exception!(
    overturn,
    BodyError,
    Error,
    "A body file (or the model or table it names) that cannot be read or used."
);
create_exception!(
    overturn,
    SettingsError,
    Error,
    "A keyword out of its range, unknown, or given where it does not apply."
);
create_exception!(
    overturn,
    EngineError,
    Error,
    "An engine that failed on the run: rapier, MuJoCo, the reduced model, a full run's guards."
);

/// Adds the exceptions to the module.
pub(crate) fn add(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("Error", py.get_type::<Error>())?;
    m.add("BodyError", py.get_type::<BodyError>())?;
    m.add("SettingsError", py.get_type::<SettingsError>())?;
    m.add("EngineError", py.get_type::<EngineError>())?;
    Ok(())
}

/// The exception of kind `kind` with the message `message`.
pub(crate) fn raise(kind: &str, message: String) -> PyErr {
    let setting = matches!(
        kind,
        "run.setting" | "run.needs" | "run.excludes" | "run.not_applicable" | "run.not_built"
    ) || kind.starts_with("cli.")
        || kind.starts_with("python.keyword")
        || kind.ends_with(".setting");
    let first = kind.split('.').next().unwrap_or("");
    let e = if setting {
        SettingsError::new_err(message)
    } else {
        match first {
            "body" | "geometry" | "abstract" | "experiment" => BodyError::new_err(message),
            "rapier" | "reduced" | "mujoco" | "full" => EngineError::new_err(message),
            _ => Error::new_err(message),
        }
    };
    Python::attach(|py| {
        let _ = e.value(py).setattr("kind", kind);
    });
    e
}

/// A failure of the module itself (not of a run's input).
pub(crate) fn error(message: String) -> PyErr {
    raise("python", message)
}

/// A command's failure, with the command line's message in keywords.
pub(crate) fn from_failure(e: &cli::Failure) -> PyErr {
    raise(&e.kind(), keywords(&cli::failure_message(e)))
}

/// A command line the parser refused (a keyword's value that does not parse, a value not
/// among the choices): its first paragraph, in keywords.
pub(crate) fn from_clap(e: clap::Error) -> PyErr {
    let text = e.render().to_string();
    let first = text.split("\n\n").next().unwrap_or(&text);
    let first = first.strip_prefix("error: ").unwrap_or(first).trim_end();
    let kind = format!("cli.{}", format!("{:?}", e.kind()).to_lowercase()); // exact: clap's kind name
    raise(&kind, keywords(first))
}

/// Every flag of every command (`full-dt`, `no-samples`, …), read from the parser.
fn flags() -> &'static std::collections::HashSet<String> {
    static FLAGS: std::sync::OnceLock<std::collections::HashSet<String>> =
        std::sync::OnceLock::new();
    FLAGS.get_or_init(|| {
        use clap::CommandFactory;
        fn walk(c: &clap::Command, out: &mut std::collections::HashSet<String>) {
            out.extend(
                c.get_arguments()
                    .filter_map(|a| a.get_long().map(String::from)),
            );
            for s in c.get_subcommands() {
                walk(s, out);
            }
        }
        let mut out = std::collections::HashSet::new();
        walk(&cli::Cli::command(), &mut out);
        out
    })
}

/// `text` with every flag of the commands (`--full-dt`, and clap's `--full-dt <FULL_DT>`)
/// written as the keyword that sets it (`full_dt`); other words (cargo's `--features`) kept.
pub(crate) fn keywords(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(at) = rest.find("--") {
        out.push_str(&rest[..at]);
        let after = &rest[at + 2..];
        let n = after
            .find(|c: char| !(c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-'))
            .unwrap_or(after.len());
        if n == 0 || !flags().contains(&after[..n]) {
            out.push_str("--");
            rest = after;
            continue;
        }
        out.push_str(&after[..n].replace('-', "_"));
        rest = &after[n..];
        // clap's placeholder of the value (` <FULL_DT>`, ` <VALUES>...`).
        if let Some(p) = rest.strip_prefix(" <") {
            if let Some(end) = p.find('>') {
                if p[..end].chars().all(|c| c.is_ascii_uppercase() || c == '_') {
                    rest = p[end + 1..].trim_start_matches("...");
                }
            }
        }
    }
    out.push_str(rest);
    out
}
