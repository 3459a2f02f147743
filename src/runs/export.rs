//! `export mjcf` (the body as MuJoCo XML with its prescribed joint trajectories) and
//! `export-table` (the reduced model's slow table and an ensemble's starts, for other tools).

use super::{checked_eps, load_body, positive, wrote, RunError};
use crate::output::Provenance;
use std::path::PathBuf;

/// The body as MuJoCo XML.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportMjcf {
    /// The body file.
    pub body: PathBuf,
    /// ε (none: the body file's).
    pub eps: Option<f64>,
    /// RK4 step written into the file.
    pub dt: f64,
    /// Times of the trajectory table over [0, K/ε].
    pub rows: usize,
    /// The output folder.
    pub out: PathBuf,
}

/// What `export mjcf` wrote.
#[derive(Debug)]
pub struct MjcfOutcome {
    /// Body name.
    pub body: String,
    /// The part joints.
    pub joints: usize,
    /// The RK4 step.
    pub dt: f64,
    /// The end time K/ε.
    pub t_end: f64,
    /// The files.
    pub files: Vec<PathBuf>,
}

impl ExportMjcf {
    /// Writes `<body>.xml` and `<body>_trajectory.csv`.
    pub fn execute(&self, prov: &mut Provenance) -> Result<MjcfOutcome, RunError> {
        let b = load_body(&self.body, prov)?;
        let eps = checked_eps("eps", self.eps.unwrap_or(b.spec.experiment.epsilon))?;
        prov.resolve("epsilon", eps);
        let m = crate::mujoco::mjcf::Mjcf::new(&b, eps, &b.initial_g(), self.dt)
            .map_err(|e| RunError::at(&self.body, e))?;
        let files = crate::mujoco::mjcf::write(&m, &b.name, self.rows, &self.out, prov)?;
        Ok(MjcfOutcome {
            body: b.name.clone(),
            joints: m.joints.len(),
            dt: self.dt,
            t_end: m.horizon / eps,
            files,
        })
    }
}

impl std::fmt::Display for MjcfOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{}: {} part joints, RK4 at dt = {}, t ∈ [0, {}]",
            self.body, self.joints, self.dt, self.t_end
        )?;
        writeln!(f, "{}", wrote(&self.files))
    }
}

/// The reduced model's slow table and an ensemble's starts.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportTable {
    /// The body file.
    pub body: PathBuf,
    /// Starts.
    pub samples: usize,
    /// Seed of the starts.
    pub seed: u64,
    /// Radius δ of the disc.
    pub delta: f64,
    /// The output folder.
    pub out: PathBuf,
}

impl ExportTable {
    /// Writes `<body>_table.csv` and `<body>_starts.csv`; the files written.
    pub fn execute(&self, prov: &mut Provenance) -> Result<Vec<PathBuf>, RunError> {
        let b = load_body(&self.body, prov)?;
        positive("delta", self.delta)?;
        crate::ensemble::export::write_tables(
            &b,
            self.samples,
            self.seed,
            self.delta,
            &self.out,
            prov,
        )
        .map(|f| f.to_vec())
        .map_err(|e| RunError::at(&self.body, e))
    }
}
