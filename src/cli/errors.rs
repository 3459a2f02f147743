//! Errors in the command line's words: the library names a run's settings by their field
//! names and says what went wrong; here they become flags, and where the user can do something
//! about it, a hint with the flag that does it.

use super::Cli;
use clap::CommandFactory;
use overturn::ensemble::EnsembleError;
use overturn::output::OutputError;
use overturn::rapier::RapierError;
use overturn::runs::RunError;
use overturn::setting::SettingError;
use overturn::studies::StudyError;
use overturn::Error;

use super::Failure;

/// The message of `e`, with its hint.
pub(crate) fn message(e: &Failure) -> String {
    let text = text(e);
    match study_hint(e) {
        Some(h) => format!("{text}; {h}"),
        None => text,
    }
}

/// The message of `e` with the settings named as flags.
fn text(e: &Failure) -> String {
    match e {
        StudyError::Run(r) => run_text(r),
        StudyError::Step {
            index,
            line,
            source,
        } => format!("step {index}: {line}: {}", run_text(source)),
        _ => e.to_string(),
    }
}

/// The message of a run's error with its settings named as flags.
fn run_text(r: &RunError) -> String {
    match r {
        RunError::Setting(e) => setting_text(e),
        RunError::Needs {
            setting,
            needs,
            values,
        } => format!(
            "{} needs {}{}",
            flag(setting),
            flag(needs),
            values.map_or(String::new(), |v| format!(" {v}"))
        ),
        RunError::Excludes {
            setting,
            other,
            why,
        } => format!("{} cannot go with {}: {why}", flag(setting), flag(other)),
        RunError::NotApplicable {
            setting,
            to,
            value,
            why,
        } => format!(
            "{} does not apply to {} {value}: {why}",
            flag(setting),
            flag(to)
        ),
        RunError::NotBuilt {
            setting,
            value,
            what,
            feature,
            needs,
        } => format!(
            "{}: this build has no {what}; build with `--features {feature}` (needs {needs})",
            match value {
                Some(v) => format!("{} {v}", flag(setting)),
                None => flag(setting),
            }
        ),
        RunError::At { path, source } => format!("{}: {}", path.display(), run_text(source)),
        RunError::SetUpAgain {
            shard,
            body_file,
            source,
        } => format!(
            "{}: setting up its run again (run the merge where the shards ran: the body file was {body_file}): {}",
            shard.display(),
            run_text(source)
        ),
        RunError::Stage(s) if s.setting().is_some() => s.setting().map_or_else(String::new, setting_text),
        RunError::Stage(Error::Ensemble(e)) => ensemble_text(e).unwrap_or_else(|| r.to_string()),
        _ => r.to_string(),
    }
}

/// A setting out of its range, named by its flag (a quantity the run works out, named in
/// words, as it is: "rapier substeps (t_end/dt × substeps)").
fn setting_text(e: &SettingError) -> String {
    let id = e
        .setting
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || c == '_');
    if id {
        format!("{} {}: {}", flag(e.setting), e.value, e.why)
    } else {
        format!("{} = {}: {}", e.setting, e.value, e.why)
    }
}

/// The message of an ensemble's error whose settings need naming as flags (a file of another
/// run: the settings that differ), `None` for the others.
fn ensemble_text(e: &EnsembleError) -> Option<String> {
    match e {
        EnsembleError::OtherRun {
            path,
            file,
            differences,
        } => Some(format!(
            "{}: belongs to another run: {}",
            path.display(),
            overturn::ensemble::identity::describe(differences, file, setting_name)
        )),
        _ => None,
    }
}

/// A run's setting as the user knows it: its flag where a command defines one, else its name
/// in words (the crate's version, the body, the reduced model's fixed step).
fn setting_name(id: &str) -> String {
    long_flag(id).unwrap_or_else(|| id.replace('_', " "))
}

/// The long flag of the argument `id` as some subcommand defines it.
fn long_flag(id: &str) -> Option<String> {
    fn find(cmd: &clap::Command, id: &str) -> Option<String> {
        cmd.get_arguments()
            .find(|a| a.get_id() == id)
            .and_then(|a| a.get_long().map(|l| format!("--{l}")))
            .or_else(|| cmd.get_subcommands().find_map(|c| find(c, id)))
    }
    find(&Cli::command(), id)
}

/// What the user can do about `e`, in flags.
fn study_hint(e: &Failure) -> Option<&'static str> {
    match e {
        StudyError::Run(r) => run_hint(r),
        StudyError::Step { source, .. } => run_hint(source),
        StudyError::Output(OutputError::Locked { .. }) => Some(LOCKED),
        StudyError::NoBodies { .. } => Some("run from the repository root, or give --bodies"),
        _ => None,
    }
}

/// What the user can do about a run's error.
fn run_hint(e: &RunError) -> Option<&'static str> {
    match e {
        RunError::At { source, .. } | RunError::SetUpAgain { source, .. } => run_hint(source),
        RunError::Stage(s) => stage_hint(s),
        _ => None,
    }
}

/// What the user can do about a stage's error.
fn stage_hint(e: &Error) -> Option<&'static str> {
    match e {
        Error::Ensemble(x) => ensemble_hint(x),
        Error::Rapier(RapierError::Links(_)) => Some("build the links with --joints impulse"),
        Error::Output(OutputError::Locked { .. }) => Some(LOCKED),
        _ => None,
    }
}

/// The hint of a run that another process holds.
const LOCKED: &str =
    "wait for it to finish, or stop it (a capture or a study then continues with --resume)";

/// What the user can do about an ensemble's error.
fn ensemble_hint(e: &EnsembleError) -> Option<&'static str> {
    match e {
        EnsembleError::Interrupted { .. } => Some("run again with --resume"),
        EnsembleError::RunInProgress { .. } => Some("continue it with --resume, or remove it"),
        EnsembleError::Output(OutputError::Locked { .. }) => Some(LOCKED),
        EnsembleError::AtPoint { cause, .. } => ensemble_hint(cause),
        EnsembleError::ResumeAtOtherStep { .. } => Some("run it again without --resume"),
        EnsembleError::Rapier(RapierError::Links(_)) => {
            Some("build the links with --joints impulse")
        }
        _ => None,
    }
}

/// The flag of the setting `id` (a field of a run, the id of a command's argument): its long
/// name as some subcommand defines it, else the id with dashes.
pub(crate) fn flag(id: &str) -> String {
    long_flag(id).unwrap_or_else(|| format!("--{}", id.replace('_', "-")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_are_named_by_the_flags_that_set_them() {
        assert_eq!(flag("full_dt"), "--full-dt");
        assert_eq!(flag("entries"), "--entry");
        assert_eq!(flag("no_samples"), "--no-samples");
        let e = Failure::from(RunError::Needs {
            setting: "values",
            needs: "sweep",
            values: Some("eps or rho"),
        });
        assert_eq!(message(&e), "--values needs --sweep eps or rho");
    }

    /// A shard of another run: only the settings that differ, by their flags.
    #[test]
    fn another_runs_file_names_the_flags_that_differ() {
        let run =
            "version = overturn 0.1.0\nseed = 1\nsamples = 64\nengine = batch\ndt = default\n";
        let shard = "version = overturn 0.1.0\nseed = 2\nsamples = 64\nengine = batch\ndt = 0.01\n";
        let e = Failure::from(RunError::Stage(Error::Ensemble(EnsembleError::OtherRun {
            path: "s.csv".into(),
            file: "shard",
            differences: overturn::ensemble::identity::differences(run, shard),
        })));
        assert_eq!(
            message(&e),
            "s.csv: belongs to another run: --seed: 1 in the run, 2 in this shard; --dt: default in the run, 0.01 in this shard"
        );
    }
}
