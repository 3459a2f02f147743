//! `export mjcf` (the body as MuJoCo XML with its prescribed joint trajectories) and
//! `export-table` (the reduced model's slow table and an ensemble's starts, for other tools).

use super::{checked_eps, load_body, positive, wrote, RunError};
use crate::output::{units, Provenance, Row};
use nalgebra::{Matrix3, Vector3};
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
        let eps = checked_eps("eps", b.epsilon_or(self.eps))?;
        prov.resolve("epsilon", eps);
        let m = crate::mujoco::mjcf::Mjcf::new(&b, eps, &b.initial_g(), self.dt)
            .map_err(|e| RunError::at(&self.body, e))?;
        let mut files = crate::mujoco::mjcf::write(&m, &b.name, self.rows, &self.out, prov)?;
        // The body read back from its MJCF: the model, the schedule, the same experiment.
        let model = self.out.join(format!("{}_model.toml", b.name));
        let text = format!(
            "# {name} read back from its MJCF (the mass geometry of the model, the motions of\n\
             # the schedule), written by\n\
             #   {cmd}\n\
             name = \"{name}_mjcf\"\n\n\
             [model]\n\
             file = \"{name}.xml\"\n\n\
             [model.schedule]\n\
             {schedule}\n\
             {experiment}",
            name = b.name,
            cmd = prov.command_line,
            schedule = m.schedule_toml(),
            experiment = experiment_toml(&b.spec.experiment, eps),
        );
        crate::output::write_atomic(&model, text.as_bytes())?;
        files.push(model);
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
        super::checked_samples(self.samples, 1)?;
        positive("delta", self.delta)?;
        let b = load_body(&self.body, prov)?;
        crate::ensemble::per_start::export::write_tables(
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

/// The body's inertia history as a table, and a body file that reads it back.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportInertia {
    /// The body file.
    pub body: PathBuf,
    /// Intervals over [0, K] (at most [`MAX_TABLE_INTERVALS`]); the profiles' breakpoints are
    /// knots too, written twice (a break).
    pub intervals: usize,
    /// The output folder.
    pub out: PathBuf,
}

/// The most intervals an exported table has over [0, K]: its rows may not be closer than one
/// interval of the geometry grid.
pub const MAX_TABLE_INTERVALS: usize = crate::body::GRID_INTERVALS;

/// What `export inertia-table` wrote.
#[derive(Debug)]
pub struct InertiaOutcome {
    /// Body name.
    pub body: String,
    /// Rows of the table.
    pub rows: usize,
    /// Breaks (a τ written twice).
    pub breaks: usize,
    /// The files.
    pub files: Vec<PathBuf>,
}

impl ExportInertia {
    /// Writes `<body>_inertia.csv` (τ, I in the base frame, or diag(A, B, C) for the abstract
    /// kind, and h; f = I⁻¹h there) and `<body>_inertia.toml` (the same experiment, the table).
    pub fn execute(&self, prov: &mut Provenance) -> Result<InertiaOutcome, RunError> {
        use crate::body::table::knots;
        let b = load_body(&self.body, prov)?;
        if self.intervals == 0 || self.intervals > MAX_TABLE_INTERVALS {
            return Err(super::bad(
                "intervals",
                self.intervals,
                &format!("must lie in [1, {MAX_TABLE_INTERVALS}] (rows closer than the geometry grid's interval K/2048 are refused on reading)"),
            ));
        }
        let model =
            crate::mass_geometry::MassModel::new(&b).map_err(|e| RunError::at(&self.body, e))?;
        let k = model.horizon();
        let taus = knots(k, self.intervals, &model.breakpoints());
        let table = match &model {
            crate::mass_geometry::MassModel::Abstract(g) => g.table(),
            crate::mass_geometry::MassModel::Multibody(_) => None,
        };
        let mut rows = Vec::with_capacity(taus.len());
        for (i, &tau) in taus.iter().enumerate() {
            // The second row of a break is sampled from the right, the first from the left.
            let at = if i + 1 < taus.len() && taus[i + 1] == tau {
                tau.next_down()
            } else {
                tau
            };
            let s = model.sample(at).map_err(|e| RunError::at(&self.body, e))?;
            let (inertia, h) = if let Some(fr) = s.frame {
                (fr.inertia, fr.h)
            } else if let Some(t) = table {
                let t = t.sample(at);
                (t.inertia, t.h)
            } else {
                // Principal axes fixed: I = diag(A, B, C), and h = I f gives back f = I⁻¹h.
                let m = s.moments;
                let d = nalgebra::Vector3::new(m.a, m.b, m.c);
                (nalgebra::Matrix3::from_diagonal(&d), d.component_mul(&s.f))
            };
            rows.push(TableRow::new(tau, &inertia, &h));
        }
        std::fs::create_dir_all(&self.out).map_err(|error| crate::output::OutputError::Io {
            path: self.out.clone(),
            error,
        })?;
        let csv = self.out.join(format!("{}_inertia.csv", b.name));
        prov.write_table(&csv, &rows)?;
        let toml_path = self.out.join(format!("{}_inertia.toml", b.name));
        let text = format!(
            "# The inertia history of {name}, written by\n\
             #   {cmd}\n\
             # The same experiment, the mass geometry read back from the table (theory and\n\
             # reduced model only).\n\
             name = \"{name}_inertia\"\n\
             description = \"{name} read back from its inertia table\"\n\n\
             [abstract]\n\
             table = \"{table}\"\n\n\
             {experiment}",
            name = b.name,
            cmd = prov.command_line,
            table = csv
                .file_name()
                .map_or(String::new(), |f| f.to_string_lossy().into_owned()),
            experiment = experiment_toml(&b.spec.experiment, b.spec.experiment.epsilon),
        );
        crate::output::write_atomic(&toml_path, text.as_bytes())?;
        let breaks = taus.windows(2).filter(|w| w[0] == w[1]).count();
        Ok(InertiaOutcome {
            body: b.name.clone(),
            rows: rows.len(),
            breaks,
            files: vec![csv, toml_path],
        })
    }
}

/// The `[experiment]` section of a body file written back, with ε = `eps`.
fn experiment_toml(ex: &crate::body::Experiment, eps: f64) -> String {
    // exact: every number below is written to the body file to read back as the same value.
    let initial = match ex.initial {
        crate::body::InitialPoint::Deprit { l, big_l } => format!("{{ l = {l:?}, L = {big_l:?} }}"),
        crate::body::InitialPoint::Unit { unit } => {
            // exact: as above.
            format!("{{ unit = [{:?}, {:?}, {:?}] }}", unit[0], unit[1], unit[2])
        }
        crate::body::InitialPoint::CrossingAt { l, tau } => {
            // exact: as above.
            format!("{{ l = {l:?}, crossing_at = {tau:?} }}")
        }
    };
    // exact: as above.
    format!(
        "[experiment]\nepsilon = {eps:?}\ng_norm = {:?}\nhorizon = {:?}\ninitial = {initial}\n",
        ex.g_norm, ex.horizon
    )
}

impl std::fmt::Display for InertiaOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{}: inertia history, {} rows ({} breaks)",
            self.body, self.rows, self.breaks
        )?;
        writeln!(f, "{}", wrote(&self.files))
    }
}

/// The rows of a table sampled from I(τ), I′… of any body: the knots `taus` (a break where a
/// τ repeats) and the tensor and h at each.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TableRow {
    /// Slow time.
    pub tau: f64,
    /// Ixx.
    pub ixx: f64,
    /// Iyy.
    pub iyy: f64,
    /// Izz.
    pub izz: f64,
    /// Ixy (tensor sign).
    pub ixy: f64,
    /// Ixz (tensor sign).
    pub ixz: f64,
    /// Iyz (tensor sign).
    pub iyz: f64,
    /// hx.
    pub hx: f64,
    /// hy.
    pub hy: f64,
    /// hz.
    pub hz: f64,
}

impl TableRow {
    /// The row at τ of the tensor `i` and the momentum `h`.
    pub fn new(tau: f64, i: &Matrix3<f64>, h: &Vector3<f64>) -> Self {
        TableRow {
            tau,
            ixx: i[(0, 0)],
            iyy: i[(1, 1)],
            izz: i[(2, 2)],
            ixy: i[(0, 1)],
            ixz: i[(0, 2)],
            iyz: i[(1, 2)],
            hx: h.x,
            hy: h.y,
            hz: h.z,
        }
    }
}

impl Row for TableRow {
    const UNITS: &'static [(&'static str, &'static str)] = &[
        ("tau", units::SLOW_TIME),
        ("ixx", units::MOMENT_OF_INERTIA),
        ("iyy", units::MOMENT_OF_INERTIA),
        ("izz", units::MOMENT_OF_INERTIA),
        ("ixy", units::MOMENT_OF_INERTIA),
        ("ixz", units::MOMENT_OF_INERTIA),
        ("iyz", units::MOMENT_OF_INERTIA),
        ("hx", units::INTERNAL_MOMENTUM),
        ("hy", units::INTERNAL_MOMENTUM),
        ("hz", units::INTERNAL_MOMENTUM),
    ];
}
