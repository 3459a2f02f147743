//! The command-line tool: it parses, dispatches each subcommand to the library and maps errors
//! to messages in its own words (flags) and exit codes. One file per subcommand in
//! [`commands`] (its arguments and an `exec` that calls one library run and prints); the
//! argument groups shared by several commands in [`args`]; runs written as command lines and
//! read back in [`render`]; progress bars in [`progress`].

/// A line of what a command made (its results, not its progress): to the front if one is
/// set ([`progress::Front`]), else to stdout.
macro_rules! outln {
    ($($t:tt)*) => {
        $crate::cli::out_line(&format!($($t)*))
    };
}

mod applies;
mod args;
mod commands;
mod errors;
mod progress;
mod render;

use clap::{CommandFactory, FromArgMatches, Parser};
use overturn::output::{Entries, Provenance};
use std::path::Path;
use std::process::ExitCode;

pub(crate) use progress::Progress;
#[allow(unused_imports)]
// the Python module's (it builds this module too): the binary sets no front
pub(crate) use progress::{set_front, Front, Stopped};

/// What a command can fail with: a study's error, which holds a run's and a stage's.
pub(crate) type Failure = overturn::studies::StudyError;

/// Free rotation of a body with slowly moving parts, against the Bao–Neishtadt theory.
#[derive(Debug, Parser)]
#[command(name = "overturn", version, about)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub(crate) command: commands::Command,
    /// Print nothing but errors.
    #[arg(long, short, global = true)]
    pub(crate) quiet: bool,
    /// The arguments of the subcommand given on the command line (not defaults), by id.
    #[arg(skip)]
    pub(crate) given: Vec<String>,
}

/// Runs the command line of this process.
pub fn main() -> ExitCode {
    // The program by its name, not its path: the provenance names no directory of this machine.
    let args: Vec<String> = std::env::args()
        .enumerate()
        .map(|(i, a)| {
            if i == 0 {
                Path::new(&a)
                    .file_name()
                    .map_or(a.clone(), |n| n.to_string_lossy().into_owned())
            } else {
                a
            }
        })
        .collect();
    let (cli, settings) = match parse(&args) {
        Ok(x) => x,
        Err(e) if e.use_stderr() => {
            // clap quotes a bad value whole: a long one is cut, as every message cuts it.
            eprint!("{}", elide_words(&e.render().to_string()));
            return ExitCode::from(2);
        }
        Err(e) => e.exit(),
    };
    let mut prov = Provenance::new(args.join(" "), settings);
    let result = run_parsed(&cli, &mut prov);
    if !cli.quiet {
        for note in notes(&prov) {
            eprintln!("note: {note}");
        }
    }
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", errors::message(&e));
            ExitCode::FAILURE
        }
    }
}

/// What a run says beside its results, from its provenance: the model elements that do not
/// change the mass geometry and a placed `crossing_at` start, once per body.
pub(crate) fn notes(prov: &Provenance) -> Vec<String> {
    let mut out = Vec::new();
    for (key, value) in &prov.resolved.0 {
        if let Some(body) = key.strip_suffix(".model_skipped") {
            out.push(format!(
                "{body}: model elements skipped (no effect on the mass geometry): {value}"
            ));
        }
        if let Some(body) = key.strip_suffix(".initial_placed") {
            out.push(format!("{body}: the crossing_at start placed at {value}"));
        }
    }
    out
}

/// Runs the parsed command line `cli` with the provenance `prov`: a setting given where it
/// does not apply is refused before the command runs.
pub(crate) fn run_parsed(cli: &Cli, prov: &mut Provenance) -> Result<(), Failure> {
    applies::check(&cli.command, &cli.given).and_then(|()| commands::exec(cli, prov))
}

/// Prints `line` and a line break: to the front if one is set, else to stdout (a reader that
/// stops early, `| head`, drops the rest: not a panic).
pub(crate) fn out_line(line: &str) {
    use std::io::Write as _;
    match progress::front() {
        Some(front) => {
            front.print(line);
            front.print("\n");
        }
        None => {
            let _ = writeln!(std::io::stdout().lock(), "{line}");
        }
    }
}

/// Whether a command prints what it made: not `quiet`, or to a front.
pub(crate) fn speaks(quiet: bool) -> bool {
    !quiet || progress::front().is_some()
}

/// The message of `e` as the command line gives it (settings named by their flags).
#[allow(dead_code)] // the Python module's: the binary prints it through `main`
pub(crate) fn failure_message(e: &Failure) -> String {
    errors::message(e)
}

/// `text` with every word longer than [`overturn::text::QUOTE_MAX`] cut by
/// [`overturn::text::elide`] (its spaces and line breaks kept).
fn elide_words(text: &str) -> String {
    text.split_inclusive([' ', '\n'])
        .map(|w| {
            let bare = w.trim_end_matches([' ', '\n']);
            let inner = bare.trim_matches('\'');
            if inner.chars().count() > overturn::text::QUOTE_MAX {
                let q = if bare.starts_with('\'') { "'" } else { "" };
                format!("{q}{}{q}{}", overturn::text::elide(inner), &w[bare.len()..])
            } else {
                w.to_owned()
            }
        })
        .collect()
}

/// Parses a command line, and lists every argument of its subcommand with its value (given or
/// default) for the provenance sidecars.
pub(crate) fn parse(args: &[String]) -> Result<(Cli, Entries), clap::Error> {
    let m = Cli::command().try_get_matches_from(args)?;
    let mut cli = Cli::from_arg_matches(&m)?;
    let mut settings = Vec::new();
    if let Some((name, mut sub)) = m.subcommand() {
        // A command with subcommands of its own (`export mjcf`): its name is the path of names,
        // its settings the innermost one's arguments.
        let mut cmd = Cli::command().find_subcommand(name).cloned();
        let mut path = name.to_owned();
        while let Some((inner, inner_m)) = sub.subcommand() {
            path = format!("{path} {inner}");
            cmd = cmd.and_then(|c| c.find_subcommand(inner).cloned());
            sub = inner_m;
        }
        settings.push(("command".to_owned(), path));
        let args: Vec<String> = cmd
            .map(|c| c.get_arguments().map(|a| a.get_id().to_string()).collect())
            .unwrap_or_default();
        for id in sub.ids() {
            // Argument groups (the derived structs) have ids too: only arguments are settings.
            if !args.iter().any(|a| a == id.as_str()) {
                continue;
            }
            if sub.value_source(id.as_str()) == Some(clap::parser::ValueSource::CommandLine) {
                cli.given.push(id.to_string());
            }
            if let Ok(Some(v)) = sub.try_get_raw(id.as_str()) {
                let v: Vec<String> = v.map(|x| x.to_string_lossy().into_owned()).collect();
                settings.push((id.to_string(), v.join(",")));
            }
        }
    }
    Ok((cli, Entries(settings)))
}
