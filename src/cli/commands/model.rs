//! `overturn model`.

use crate::cli::Failure;
use overturn::body::import::ModelFormat;
use overturn::runs::ModelReport;
use std::path::PathBuf;

/// Describe a URDF or MJCF model as its reader reads it, and write a body file for it.
///
/// Prints the tree (every body with its mass and centre, every joint with its kind, axis,
/// range, ref and coupling), the total mass and the principal moments at the model's own pose,
/// and what was skipped. With --body-file, writes a body file naming the model: every
/// independent joint scheduled by a placeholder ramp within its range (marked, to edit), and a
/// start placed to cross at τ = 0.5 (`initial = { crossing_at = 0.5 }`) where a start on the
/// line l = π crosses then.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// The model file (.urdf; .xml or .mjcf).
    pub(crate) file: PathBuf,
    /// Its format, where the extension does not tell.
    #[arg(long, value_enum)]
    pub(crate) format: Option<Format>,
    /// MJCF: the world body that is the base, where the world holds several (a robot and its
    /// scene's objects).
    #[arg(long)]
    pub(crate) root: Option<String>,
    /// Write a body file for the model here (it must not exist).
    #[arg(long, value_name = "OUT.toml")]
    pub(crate) body_file: Option<PathBuf>,
}

/// The model formats.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub(crate) enum Format {
    /// URDF.
    Urdf,
    /// MuJoCo's MJCF.
    Mjcf,
}

/// Describes the model; writes the body file if asked.
pub(crate) fn exec(a: &Args, quiet: bool) -> Result<(), Failure> {
    let run = ModelReport {
        file: a.file.clone(),
        format: a.format.map(|f| match f {
            Format::Urdf => ModelFormat::Urdf,
            Format::Mjcf => ModelFormat::Mjcf,
        }),
        root: a.root.clone(),
        body_file: a.body_file.clone(),
    };
    let outcome = run.execute()?;
    let mut text = outcome.description.to_string();
    if let Some((path, start)) = &outcome.body_file {
        text.push_str(&format!(
            "wrote {} (the schedule's motions are placeholders: edit them); its start: {start}\n",
            path.display()
        ));
    }
    if let Some(png) = &outcome.figure {
        text.push_str(&format!("drew {} (and its .svg)\n", png.display()));
    }
    super::show(quiet, &text);
    Ok(())
}
