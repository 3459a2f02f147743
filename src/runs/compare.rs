//! `compare`: rapier and the reduced model from the same state (with Richardson's
//! extrapolation), or the three-way comparison with MuJoCo.
//!
//! The rapier and the reduced model from the same state, compared sample by sample (and,
//! with Richardson extrapolation over dt, dt/2, dt/4, without rapier's first-order error).

use super::rapier_run::{rapier_runs, richardson_g};
use super::RapierRun;
use super::{counting_steps, wrote, Observer, RapierSettings, RunError};
use crate::body::Body;
use crate::full::GuardFailure;
use crate::mass_geometry::MassModel;
use crate::output::{OutputError, Provenance};
use crate::tables::EngineSummary;
use crate::tables::{CompareRow, CompareSummary};
use crate::Error;
use std::path::{Path, PathBuf};

/// rapier against the reduced model on a body file.
#[derive(Debug, Clone, PartialEq)]
pub struct Compare {
    /// The body file.
    pub body: PathBuf,
    /// The rapier settings.
    pub rapier: RapierSettings,
    /// Also rapier at dt/2 and dt/4, and the Richardson-extrapolated G.
    pub richardson: bool,
    /// The three-way comparison with these engines (`rapier`, `mujoco`).
    pub engines: Option<Vec<String>>,
    /// MuJoCo's RK4 step (three-way comparison).
    pub mujoco_dt: f64,
    /// The output folder.
    pub out: PathBuf,
}

/// What a comparison made.
#[derive(Debug)]
pub enum CompareOutcome {
    /// rapier against the reduced model: the verdict.
    Pair {
        /// The verdict line.
        verdict: String,
        /// The files written.
        files: Vec<PathBuf>,
    },
    /// The three-way comparison: a line per engine.
    Engines {
        /// The engines' lines.
        summary: Vec<EngineSummary>,
        /// The files written.
        files: Vec<PathBuf>,
    },
}

impl Compare {
    /// Runs the engines and writes the comparison's tables (and figure, three-way).
    pub fn execute(
        &self,
        prov: &mut Provenance,
        observer: &dyn Observer,
    ) -> Result<CompareOutcome, RunError> {
        let (b, run) = self.rapier.resolve(&self.body, prov)?;
        if let Some(engines) = &self.engines {
            super::engines::check_engines(engines).map_err(|_| {
                super::bad(
                    "engines",
                    engines.join(","),
                    "the three-way comparison takes rapier,mujoco",
                )
            })?;
            return self
                .engines(&b, &run, prov, observer)
                .map_err(|e| RunError::at(&self.body, e));
        }
        let message = format!(
            "{} rapier{}",
            b.name,
            if self.richardson { " ×3" } else { "" }
        );
        let eps = run.eps_for(&b);
        let (rows, summary, failure) = counting_steps(observer, "rapier steps", &message, |p| {
            compare(&b, eps, run.full, run.t_end, run.rows, self.richardson, p)
        })
        .map_err(|e| RunError::at(&self.body, e))?;
        let files = crate::runs::compare::write_tables(&rows, &summary, &self.out, prov)?;
        let outcome = CompareOutcome::Pair {
            verdict: summary.verdict,
            files: files.to_vec(),
        };
        // A rapier run past a guard: the tables written, the verdict FAILED, the error.
        match failure {
            Some(mut f) => {
                f.report = outcome.to_string();
                Err(RunError::at(&self.body, Error::from(f)))
            }
            None => Ok(outcome),
        }
    }

    /// The three-way comparison, its tables and figure.
    #[cfg(feature = "mujoco")]
    fn engines(
        &self,
        b: &Body,
        run: &RapierRun,
        prov: &mut Provenance,
        observer: &dyn Observer,
    ) -> Result<CompareOutcome, RunError> {
        super::record_mujoco(prov);
        let message = format!(
            "{} rapier{} and MuJoCo",
            b.name,
            if self.richardson { " ×3" } else { "" }
        );
        let (rows, summary, failure) = counting_steps(observer, "rapier steps", &message, |p| {
            super::engines::compare_engines_checked(b, run, self.mujoco_dt, self.richardson, p)
        })?;
        let out = &self.out;
        let mut files = super::engines::write_tables(&b.name, &rows, &summary, out, prov)?.to_vec();
        files.push(crate::report::draw::draw_engines(
            &b.name, &rows, &summary, out,
        )?);
        let outcome = CompareOutcome::Engines { summary, files };
        // An engine past a guard: the tables and figure written, then the error.
        match failure {
            Some(mut f) => {
                f.report = outcome.to_string();
                Err(RunError::from(Error::from(f)))
            }
            None => Ok(outcome),
        }
    }

    /// The three-way comparison in a build without MuJoCo: says how to get it.
    #[cfg(not(feature = "mujoco"))]
    fn engines(
        &self,
        _: &Body,
        _: &RapierRun,
        _: &mut Provenance,
        _: &dyn Observer,
    ) -> Result<CompareOutcome, RunError> {
        Err(super::full::mujoco_not_built("engines"))
    }
}

impl std::fmt::Display for CompareOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CompareOutcome::Pair { verdict, files } => {
                writeln!(f, "{verdict}")?;
                writeln!(f, "{}", wrote(files))
            }
            CompareOutcome::Engines { summary, files } => {
                for s in summary {
                    writeln!(f, "{s}")?;
                }
                writeln!(f, "{}", wrote(files))
            }
        }
    }
}

/// Runs the rapier and the reduced (DOP853 at rtol 1e-12) models from the same state for
/// `t_end` (default K/ε) and compares them sample by sample. With `richardson`, rapier also runs
/// at dt/2 and dt/4 (in parallel) and the extrapolated G is compared too; the crossings and
/// domains reported are those of the run at dt.
pub fn compare_body(
    body: &Body,
    run: &RapierRun,
    richardson: bool,
) -> Result<(Vec<CompareRow>, CompareSummary), Error> {
    compare_body_observed(body, run, richardson, &|_, _| {})
}

/// [`compare_body`] reporting the progress of its rapier runs together. A rapier run past one
/// of its health guards ([`crate::full::Health`]) makes the verdict `FAILED`, never an
/// outcome (`Compare` returns its error too).
pub fn compare_body_observed(
    body: &Body,
    run: &RapierRun,
    richardson: bool,
    progress: crate::full::StepProgress<'_>,
) -> Result<(Vec<CompareRow>, CompareSummary), Error> {
    let eps = run.eps_for(body);
    compare(
        body, eps, run.full, run.t_end, run.rows, richardson, progress,
    )
    .map(|(rows, summary, _)| (rows, summary))
}

/// The comparison at ε, with the failure of the first rapier run past a guard.
fn compare(
    body: &Body,
    eps: f64,
    opts: crate::rapier::RapierOptions,
    t_end: Option<f64>,
    samples: usize,
    richardson: bool,
    progress: crate::full::StepProgress<'_>,
) -> Result<(Vec<CompareRow>, CompareSummary, Option<GuardFailure>), Error> {
    let model = MassModel::new(body)?;
    let t_end = t_end.unwrap_or(model.horizon() / eps);
    let mut runs = rapier_runs(body, eps, opts, t_end, samples, richardson, progress)?;
    let failure = runs.iter().find_map(|r| r.guard_failure(String::new()));
    let rich = richardson_g(&runs);
    let full = runs.swap_remove(0);
    let red = super::rapier_run::reduced_reference(body, &model, eps, t_end, samples)?;
    let rows: Vec<CompareRow> = full
        .run
        .rows
        .iter()
        .zip(&red.rows)
        .enumerate()
        .map(|(i, (a, b))| {
            let d = ((a.g1 - b.g1).powi(2) + (a.g2 - b.g2).powi(2) + (a.g3 - b.g3).powi(2)).sqrt();
            let rg = rich.as_ref().map(|r| r[i]);
            CompareRow {
                richardson_g1: rg.map(|g| g[0]),
                richardson_g2: rg.map(|g| g[1]),
                richardson_g3: rg.map(|g| g[2]),
                richardson_diff: rg.map(|g| {
                    ((g[0] - b.g1).powi(2) + (g[1] - b.g2).powi(2) + (g[2] - b.g3).powi(2)).sqrt()
                        / b.g_norm
                }),
                t: b.t,
                tau: b.tau,
                full_g1: a.g1,
                full_g2: a.g2,
                full_g3: a.g3,
                reduced_g1: b.g1,
                reduced_g2: b.g2,
                reduced_g3: b.g3,
                diff: d / b.g_norm,
                full_domain: a.domain,
                reduced_domain: b.domain,
            }
        })
        .collect();
    let (ff, rf) = (full.run.transitions.first(), red.first_crossing());
    let t_cross = [ff.map(|x| x.t), rf.map(|x| x.t)]
        .into_iter()
        .flatten()
        .fold(f64::INFINITY, f64::min);
    let max_before = rows
        .iter()
        .filter(|r| r.t < t_cross)
        .map(|r| r.diff)
        .fold(0.0, f64::max);
    let max_diff = rows.iter().map(|r| r.diff).fold(0.0, f64::max);
    let rich_before = rich.as_ref().map(|_| {
        rows.iter()
            .filter(|r| r.t < t_cross)
            .filter_map(|r| r.richardson_diff)
            .fold(0.0, f64::max)
    });
    let same_first = ff.map(|x| x.to) == rf.map(|x| x.to);
    let same_final = full.run.end_domain == red.end_domain;
    let head = match &failure {
        Some(f) => format!(
            "FAILED (the {} run went past its health guards: {}; no outcome compared)",
            f.engine,
            f.violations
                .iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join("; ")
        ),
        None if same_first && same_final => "SAME OUTCOME".to_owned(),
        None => "DIFFERENT OUTCOME".to_owned(),
    };
    let verdict = format!(
        "{head}: first crossing {} ({} / {}), final domain {} ({} / {}), max |ΔG|/|G| before the crossing {:.2e}{}, world drift {:.2e}",
        if same_first { "same" } else { "differs" },
        ff.map_or("none".to_owned(), |x| format!("τ = {:.6} → {}", x.tau, x.to)),
        rf.map_or("none".to_owned(), |x| format!("τ = {:.6} → {}", x.tau, x.to)),
        if same_final { "same" } else { "differs" },
        full.run.end_domain,
        red.end_domain,
        max_before,
        rich_before.map_or(String::new(), |r| format!(" (Richardson from dt, dt/2, dt/4: {r:.2e})")),
        full.summary.max_lw_drift
    );
    let summary = CompareSummary {
        body: body.name.clone(),
        epsilon: eps,
        dt: full.summary.dt,
        t_end,
        tau_star_predicted: full.summary.tau_star_predicted,
        full_tau_first_crossing: ff.map(|x| x.tau),
        full_first_into: ff.map(|x| x.to.to_string()),
        reduced_tau_first_crossing: rf.map(|x| x.tau),
        reduced_first_into: rf.map(|x| x.to.to_string()),
        full_final_domain: full.run.end_domain.to_string(),
        reduced_final_domain: red.end_domain.to_string(),
        max_diff_before_crossing: max_before,
        max_diff,
        full_max_lw_drift: full.summary.max_lw_drift,
        richardson_max_diff_before_crossing: rich_before,
        verdict,
    };
    Ok((rows, summary, failure))
}

/// Writes `<body>_compare.csv` (the rows) and `<body>_compare_summary.csv` into `out`.
pub fn write_tables(
    rows: &[CompareRow],
    summary: &CompareSummary,
    out: &Path,
    prov: &Provenance,
) -> Result<[PathBuf; 2], OutputError> {
    let p1 = out.join(format!("{}_compare.csv", summary.body));
    let p2 = out.join(format!("{}_compare_summary.csv", summary.body));
    prov.write_table(&p1, rows)?;
    prov.write_table(&p2, std::slice::from_ref(summary))?;
    Ok([p1, p2])
}
