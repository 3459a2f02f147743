//! rapier, MuJoCo and the reduced model from the same state, against each other sample by
//! sample (`overturn compare BODY --engines rapier,mujoco`; MuJoCo needs the feature `mujoco`):
//! G in principal axes, the first crossings and final domains, the drifts and the cost of each
//! engine, and rapier's Richardson extrapolation with `--richardson`.

use crate::output::{OutputError, Provenance};
use crate::setting::SettingError;
use crate::tables::{EngineSummary, EnginesRow};
use crate::Error;
use std::path::{Path, PathBuf};

/// Runs the reduced model, rapier (and its Richardson extrapolation with `richardson`) and
/// MuJoCo at `mujoco_dt` from the body's initial point over `run`'s t_end (default K/ε) and
/// compares them sample by sample.
#[cfg(feature = "mujoco")]
pub fn compare_engines(
    body: &crate::body::Body,
    run: &super::RapierRun,
    mujoco_dt: f64,
    richardson: bool,
    progress: crate::full::StepProgress<'_>,
) -> Result<(Vec<EnginesRow>, Vec<EngineSummary>), Error> {
    compare_engines_checked(body, run, mujoco_dt, richardson, progress).map(|(r, s, _)| (r, s))
}

/// The three-way comparison's rows, its lines and the failure of a full run past its guards.
#[cfg(feature = "mujoco")]
pub(crate) type Checked = (
    Vec<EnginesRow>,
    Vec<EngineSummary>,
    Option<crate::full::GuardFailure>,
);

/// [`compare_engines`] with the failure of the first full run (rapier's, then MuJoCo's) past
/// one of its health guards ([`crate::full::Health`]).
#[cfg(feature = "mujoco")]
pub(crate) fn compare_engines_checked(
    body: &crate::body::Body,
    run: &super::RapierRun,
    mujoco_dt: f64,
    richardson: bool,
    progress: crate::full::StepProgress<'_>,
) -> Result<Checked, Error> {
    use crate::mass_geometry::MassModel;
    let eps = run.eps_for(body);
    let model = MassModel::new(body)?;
    let t_end = run.t_end.unwrap_or(model.horizon() / eps);
    let samples = run.rows.max(1);
    let rapier =
        super::rapier_run::rapier_runs(body, eps, run.full, t_end, samples, richardson, progress)?;
    let rich = super::rapier_run::richardson_g(&rapier);
    let mujoco = super::rapier_run::mujoco_body_observed(
        body,
        Some(eps),
        mujoco_dt,
        Some(t_end),
        samples,
        progress,
    )?;
    let failure = rapier
        .iter()
        .chain(std::iter::once(&mujoco))
        .find_map(|r| r.guard_failure(String::new()));
    let clock = std::time::Instant::now();
    let red = super::rapier_run::reduced_reference(body, &model, eps, t_end, samples)?;
    let reduced_seconds = clock.elapsed().as_secs_f64();
    let runs = EngineRuns {
        body: &body.name,
        eps,
        t_end,
        red,
        reduced_seconds,
        rapier,
        rich,
        mujoco,
    };
    let rows = runs.rows();
    let summary = runs.summaries(&rows);
    Ok((rows, summary, failure))
}

/// |a − b|/`n`.
#[cfg(feature = "mujoco")]
fn relative_diff(a: [f64; 3], b: [f64; 3], n: f64) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt() / n
}

/// The runs of a three-way comparison, to be compared sample by sample.
#[cfg(feature = "mujoco")]
struct EngineRuns<'a> {
    /// Body name.
    body: &'a str,
    /// ε of every run.
    eps: f64,
    /// The runs' end time.
    t_end: f64,
    /// The reduced model's run.
    red: crate::reduced::Run,
    /// Wall seconds of the reduced model's run.
    reduced_seconds: f64,
    /// rapier at dt (and at dt/2, dt/4 with Richardson).
    rapier: Vec<super::rapier_run::FullBodyRun>,
    /// rapier's Richardson-extrapolated G per sample (with Richardson).
    rich: Option<Vec<[f64; 3]>>,
    /// MuJoCo's run.
    mujoco: super::rapier_run::FullBodyRun,
}

#[cfg(feature = "mujoco")]
impl EngineRuns<'_> {
    /// One row per sample: every engine's G, their differences and domains.
    fn rows(&self) -> Vec<EnginesRow> {
        let rich = &self.rich;
        self.red
            .rows
            .iter()
            .zip(&self.rapier[0].run.rows)
            .zip(&self.mujoco.run.rows)
            .enumerate()
            .map(|(i, ((r, a), m))| {
                let (gr, ga, gm) = ([r.g1, r.g2, r.g3], [a.g1, a.g2, a.g3], [m.g1, m.g2, m.g3]);
                EnginesRow {
                    t: r.t,
                    tau: r.tau,
                    reduced_g1: r.g1,
                    reduced_g2: r.g2,
                    reduced_g3: r.g3,
                    rapier_g1: a.g1,
                    rapier_g2: a.g2,
                    rapier_g3: a.g3,
                    mujoco_g1: m.g1,
                    mujoco_g2: m.g2,
                    mujoco_g3: m.g3,
                    rapier_diff: relative_diff(ga, gr, r.g_norm),
                    richardson_diff: rich.as_ref().map(|x| relative_diff(x[i], gr, r.g_norm)),
                    mujoco_diff: relative_diff(gm, gr, r.g_norm),
                    rapier_mujoco_diff: relative_diff(ga, gm, r.g_norm),
                    reduced_domain: r.domain,
                    rapier_domain: a.domain,
                    mujoco_domain: m.domain,
                }
            })
            .collect()
    }

    /// `seconds` per 1000 time units of the runs.
    fn per_1000(&self, seconds: f64) -> f64 {
        seconds * 1000.0 / self.t_end
    }

    /// One line per engine: reduced, rapier, rapier Richardson (with it) and MuJoCo.
    fn summaries(&self, rows: &[EnginesRow]) -> Vec<EngineSummary> {
        let t_cross = self.red.first_crossing().map_or(f64::INFINITY, |x| x.t);
        let maxima = |f: &dyn Fn(&EnginesRow) -> Option<f64>| {
            let before = rows
                .iter()
                .filter(|r| r.t < t_cross)
                .filter_map(f)
                .fold(0.0, f64::max);
            (before, rows.iter().filter_map(f).fold(0.0, f64::max))
        };
        let ra = &self.rapier[0];
        let mut out = vec![self.reduced_line()];
        out.push(self.full_line("rapier", ra, maxima(&|r| Some(r.rapier_diff))));
        if self.rich.is_some() {
            let seconds: f64 = self.rapier.iter().map(|r| r.summary.wall_seconds).sum();
            let (before, all) = maxima(&|r| r.richardson_diff);
            out.push(EngineSummary {
                engine: "rapier Richardson".to_owned(),
                first_crossing_tau: None,
                first_into: None,
                final_domain: None,
                max_diff_before_crossing: before,
                max_diff: all,
                max_lw_drift: None,
                max_track_position: None,
                max_track_spin: None,
                seconds,
                seconds_per_1000: self.per_1000(seconds),
                ..self.full_line("rapier", ra, (0.0, 0.0))
            });
        }
        out.push(self.full_line("mujoco", &self.mujoco, maxima(&|r| Some(r.mujoco_diff))));
        out
    }

    /// The reduced model's line (the reference: no differences).
    fn reduced_line(&self) -> EngineSummary {
        let red = &self.red;
        EngineSummary {
            body: self.body.to_owned(),
            engine: "reduced".to_owned(),
            epsilon: self.eps,
            dt: None,
            t_end: self.t_end,
            first_crossing_tau: red.first_crossing().map(|x| x.tau),
            first_into: red.first_crossing().map(|x| x.to.to_string()),
            final_domain: Some(red.end_domain.to_string()),
            max_diff_before_crossing: 0.0,
            max_diff: 0.0,
            max_lw_drift: None,
            max_track_position: None,
            max_track_spin: None,
            seconds: self.reduced_seconds,
            seconds_per_1000: self.per_1000(self.reduced_seconds),
        }
    }

    /// The line of a full engine's run `r`, with its largest differences from the reduced
    /// model before the crossing and over the run.
    fn full_line(
        &self,
        engine: &str,
        r: &super::rapier_run::FullBodyRun,
        (before, all): (f64, f64),
    ) -> EngineSummary {
        EngineSummary {
            body: self.body.to_owned(),
            engine: engine.to_owned(),
            epsilon: self.eps,
            dt: Some(r.summary.dt),
            t_end: self.t_end,
            first_crossing_tau: r.summary.tau_first_crossing,
            first_into: r.summary.first_crossing_into.clone(),
            final_domain: Some(r.summary.final_domain.clone()),
            max_diff_before_crossing: before,
            max_diff: all,
            max_lw_drift: Some(r.summary.max_lw_drift),
            max_track_position: Some(r.summary.max_track_position),
            max_track_spin: Some(r.summary.max_track_spin),
            seconds: r.summary.wall_seconds,
            seconds_per_1000: self.per_1000(r.summary.wall_seconds),
        }
    }
}

/// Writes `<body>_engines.csv` (the rows) and `<body>_engines_summary.csv` (a line per
/// engine) into `out`.
pub fn write_tables(
    body: &str,
    rows: &[EnginesRow],
    summary: &[EngineSummary],
    out: &Path,
    prov: &Provenance,
) -> Result<[PathBuf; 2], OutputError> {
    let p1 = out.join(format!("{body}_engines.csv"));
    let p2 = out.join(format!("{body}_engines_summary.csv"));
    prov.write_table(&p1, rows)?;
    prov.write_table(&p2, summary)?;
    Ok([p1, p2])
}

/// Why `compare --engines` may fail before it runs.
pub fn check_engines(engines: &[String]) -> Result<(), Error> {
    let mut sorted: Vec<&str> = engines.iter().map(String::as_str).collect();
    sorted.sort_unstable();
    if sorted != ["mujoco", "rapier"] {
        return Err(Error::from(SettingError::new(
            "engines",
            engines.join(","),
            "out of range",
        )));
    }
    Ok(())
}
