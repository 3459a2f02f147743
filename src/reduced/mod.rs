//! The reduced model: the Liouville equation in principal axes ([`Liouville`]), its integrators
//! and their settings ([`Integrator`], [`RunOptions`]), and one run of it ([`run`] → [`Run`]).
//!
//! The equation
//!
//! dG/dt = G × (I⁻¹(τ)G − εf(τ)),   τ = εt,
//!
//! is written in principal axes, with I(τ) and f(τ) from the same body description as the
//! other models (through a [`SlowTable`]), and integrated by
//! - DOP853 (Dormand–Prince 8(5,3) with its 7th-order dense output, [`dop853`], on the
//!   coefficients of the `differential-equations` crate): the reference for single
//!   trajectories;
//! - a fixed-step Lie–Poisson splitting ([`splitting`]) that conserves |G| to round-off, for
//!   ensembles.
//!
//! Both feed a [`Recorder`] that samples the trajectory, locates every domain transition
//! (E = 0, bisected on the step's interpolant) and keeps conservation figures. Ensembles use
//! the lock-step RK4 of [`batch`]; [`base_frame`] integrates the same equation in base axes as
//! a check of the principal-frame model.
//!
//! ## References
//! - Bao & Neishtadt, eq. (4).
//! - E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary Differential Equations I*, 2nd ed.,
//!   Springer 1993, §II.5 (DOP853) and §II.6 (dense output).

pub mod base_frame;
pub mod batch;
pub mod dop853;
pub mod record;
pub mod splitting;
pub mod table;

use crate::mass_geometry::GeometryError;
use crate::mass_geometry::MassModel;
use crate::rigid_body::{classify, Domain};
use crate::setting::SettingError;
use crate::text::short;
pub use record::{Recorder, TrajectoryRow, Transition};
pub use splitting::Composition;
pub use table::{Frozen, SlowTable};

use nalgebra::Vector3;

/// The Liouville equation for one body at one ε.
#[derive(Debug, Clone)]
pub struct Liouville {
    /// ε.
    pub eps: f64,
    /// Slow parameters.
    pub table: SlowTable,
}

impl Liouville {
    /// The equation of a body's mass geometry at ε.
    pub fn new(model: &MassModel, eps: f64) -> Result<Self, GeometryError> {
        Ok(Self {
            eps,
            table: SlowTable::new(model)?,
        })
    }

    /// Slow parameters at τ.
    pub fn frozen(&self, tau: f64) -> Frozen {
        self.table.frozen(tau)
    }

    /// dG/dt at time t.
    pub fn rhs(&self, t: f64, g: &[f64; 3]) -> [f64; 3] {
        self.frozen(self.eps * t).rate(g, self.eps)
    }
}

/// Which integrator, with its accuracy settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrator {
    /// DOP853 with relative and absolute tolerances.
    Dop853 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
    /// Fixed-step splitting.
    Fixed {
        /// Step in t.
        dt: f64,
        /// Composition.
        scheme: Composition,
    },
}

/// Default DOP853 tolerances: near the f64 limit, for a reference solution.
pub const DOP853_DEFAULT_RTOL: f64 = 1e-12;
/// Default DOP853 absolute tolerance (|G| = O(1) in the shipped bodies; scaled by |G| on use).
pub const DOP853_DEFAULT_ATOL: f64 = 1e-12;
/// Default step of the fixed-step integrator in units of the shortest rotation time scale
/// min C/|G| (see [`default_fixed_dt`]): with the default Suzuki composition this reaches
/// ~1e-9 of |G| over 10³ time units on the shipped bodies (`cargo bench --bench reduced`).
pub const FIXED_DEFAULT_DT_FRACTION: f64 = 2e-2;

/// Default composition of the fixed-step integrator.
pub const FIXED_DEFAULT_SCHEME: Composition = Composition::Suzuki4;

/// min C/|G| over the table's span: the time scale of the fastest rotation (about the minor
/// axis), on 17 points of the span.
pub fn rotation_time(table: &SlowTable, g_norm: f64) -> f64 {
    let (t0, t1) = table.span();
    let c_min = (0..=16)
        .map(|i| table.frozen(t0 + (t1 - t0) * i as f64 / 16.0).moments.c)
        .fold(f64::INFINITY, f64::min);
    c_min / g_norm
}

/// The default fixed step for a body: a fraction of C/|G|.
pub fn default_fixed_dt(table: &SlowTable, g_norm: f64) -> f64 {
    FIXED_DEFAULT_DT_FRACTION * rotation_time(table, g_norm)
}

/// [`rotation_time`] for `body` at its |G|, building its mass geometry and slow table.
pub fn rotation_time_of(body: &crate::body::Body) -> Result<f64, GeometryError> {
    let table = SlowTable::new(&MassModel::new(body)?)?;
    Ok(rotation_time(&table, body.spec.experiment.g_norm))
}

/// [`default_fixed_dt`] for `body` at its |G|, building its mass geometry and slow table.
pub fn default_fixed_dt_of(body: &crate::body::Body) -> Result<f64, GeometryError> {
    Ok(FIXED_DEFAULT_DT_FRACTION * rotation_time_of(body)?)
}

/// Largest fixed step accepted, in units of C/|G|: beyond it a Cayley rotation turns G by more
/// than ~0.5 rad per step and the splitting no longer approximates the motion.
pub const MAX_DT_FRACTION: f64 = 0.5;

/// Largest number of fixed steps of one run, the limit of the batched engine and rapier
/// (`full::MAX_STEPS`): 10¹⁰ splitting steps take hours for one trajectory, so a
/// setting asking for more (a tiny step, or ε = 1e-9 over the horizon K/ε) is refused as
/// infeasible rather than started.
pub const MAX_STEPS: f64 = 1e10;

/// Accepted DOP853 relative tolerances: from 10 ulps (below, the error control chases
/// round-off) to 1e-2 (above, the steps are too coarse for event location).
pub const RTOL_RANGE: (f64, f64) = (10.0 * f64::EPSILON, 1e-2);

/// Largest number of output samples of one run (rows are kept in memory).
pub const MAX_ROWS: usize = 10_000_000;

/// What to integrate and what to keep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// End time t (τ = εt_end at the end).
    pub t_end: f64,
    /// Output samples: n intervals of [0, t_end], i.e. n + 1 rows at t_end·i/n (`None`: none).
    /// The fixed-step integrator takes a whole number of steps per interval (its step is
    /// shortened to fit), so that every sample is a step end.
    pub rows: Option<usize>,
    /// Stop at the first domain transition.
    pub stop_at_first_crossing: bool,
    /// Integrator.
    pub integrator: Integrator,
}

/// Failures of an integration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReducedError {
    /// A setting out of its range.
    #[error(transparent)]
    Setting(#[from] crate::setting::SettingError),
    /// The initial point lies exactly on a separatrix.
    #[error("initial point G = ({}, {}, {}) lies on a separatrix", short(g[0]), short(g[1]), short(g[2]))]
    OnSeparatrix {
        /// The point.
        g: [f64; 3],
    },
    /// DOP853's step size fell below the round-off of t.
    #[error("DOP853: step size underflow at t = {}", short(*t))]
    StepSizeUnderflow {
        /// Time reached.
        t: f64,
    },
    /// DOP853 took its limit of steps before the end.
    #[error("DOP853: stopped at t = {} of {} after {} steps, its limit", short(*t), short(*t_end), short(*max as f64))]
    StepBudget {
        /// Time reached.
        t: f64,
        /// The end time asked for.
        t_end: f64,
        /// The limit of steps.
        max: usize,
    },
    /// A DOP853 run whose work is infeasible, refused before it starts.
    #[error("DOP853 would take about {} steps to t_end = {} ({} steps per time unit over its first {} at rtol {}), over its limit {}: the run is too long for one adaptive trajectory (a larger ε shortens it)", short(*steps), short(*t_end), short(*per_time), DOP853_PROBE_STEPS, short(*rtol), short(DOP853_MAX_STEPS as f64))]
    Infeasible {
        /// The steps estimated ([`dop853_steps_estimate`]).
        steps: f64,
        /// The end time.
        t_end: f64,
        /// The steps per time unit measured.
        per_time: f64,
        /// The relative tolerance.
        rtol: f64,
    },
    /// A fixed step too large for the body's rotation.
    #[error("dt = {}: exceeds {} (0.5·C/|G|, the time scale of the fastest rotation)", short(*dt), short(*max))]
    StepTooLarge {
        /// The step asked for.
        dt: f64,
        /// The largest accepted.
        max: f64,
    },
    /// A fixed step so small that the run would never end.
    #[error("{} fixed steps exceed the limit {}: dt is too small for t_end", short(*steps), short(*max))]
    TooManySteps {
        /// Steps needed.
        steps: f64,
        /// The limit.
        max: f64,
    },
    /// The state stopped being finite.
    #[error("state not finite at t = {}", short(*t))]
    NotFinite {
        /// Time.
        t: f64,
    },
    /// The mass geometry at some τ of the run.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
}

impl ReducedError {
    /// A stable identifier, e.g. `reduced.step_too_large`.
    pub fn kind(&self) -> &'static str {
        match self {
            ReducedError::OnSeparatrix { .. } => "reduced.on_separatrix",
            ReducedError::StepSizeUnderflow { .. } => "reduced.step_size_underflow",
            ReducedError::StepBudget { .. } => "reduced.step_budget",
            ReducedError::Infeasible { .. } => "reduced.infeasible",
            ReducedError::StepTooLarge { .. } => "reduced.step_too_large",
            ReducedError::TooManySteps { .. } => "reduced.too_many_steps",
            ReducedError::NotFinite { .. } => "reduced.not_finite",
            ReducedError::Setting(_) => "reduced.setting",
            ReducedError::Geometry(e) => e.kind(),
        }
    }
}

/// The result of one integration.
#[derive(Debug, Clone)]
pub struct Run {
    /// Samples (empty without `samples`).
    pub rows: Vec<TrajectoryRow>,
    /// Domain transitions in order.
    pub transitions: Vec<Transition>,
    /// Start domain.
    pub start: Domain,
    /// Domain at the end.
    pub end_domain: Domain,
    /// Final time reached.
    pub t_final: f64,
    /// Final state.
    pub g_final: [f64; 3],
    /// max over steps of ||G| − |G0||/|G0|.
    pub max_g_drift: f64,
    /// max over steps of |H0 − H0(0)|/H0(0) (a conservation figure when ε = 0).
    pub max_h0_drift: f64,
    /// Accepted steps.
    pub steps: usize,
    /// Right-hand-side evaluations (DOP853) or Strang stages (fixed step).
    pub evaluations: usize,
}

impl Run {
    /// The first transition out of the start domain (the overturn), if any.
    pub fn first_crossing(&self) -> Option<&Transition> {
        self.transitions.first()
    }
}

/// Largest number of DOP853 steps of one trajectory: 10⁹ steps take about 40 minutes here
/// (4.1e5 steps/s: rotor_case1 at ε = 1e-7, rtol 1e-12, 1.41e7 steps in 34 s), the same order as the fixed-step engines'
/// limits ([`MAX_STEPS`], [`batch::MAX_STEPS`], `full::MAX_STEPS`); a run
/// estimated beyond it is refused before it starts, and one that reaches it stops.
pub const DOP853_MAX_STEPS: usize = 1_000_000_000;

/// Steps of the probe that estimates a DOP853 run's work: the rate of its second half (past
/// the initial step's growth, at most 6× per step) times the horizon. 200 steps cost ~0.3 ms.
pub const DOP853_PROBE_STEPS: usize = 200;

/// Estimated DOP853 steps of a run from `g0` to `t_end` at tolerances (rtol, atol·|G0|),
/// from its horizon in fast time: the steps per time unit of a probe of
/// [`DOP853_PROBE_STEPS`] steps (its second half) times t_end (exact when the probe
/// reaches t_end). Returns the estimate and the rate; the probe's failure is the run's.
pub fn dop853_steps_estimate(
    model: &Liouville,
    g0: &Vector3<f64>,
    t_end: f64,
    (rtol, atol): (f64, f64),
) -> Result<(f64, f64), ReducedError> {
    let solver = dop853::Dop853 {
        rtol,
        atol: atol * g0.norm(),
        h_max: f64::INFINITY,
        max_steps: 4 * DOP853_PROBE_STEPS,
    };
    let rhs = |t: f64, y: &[f64; 3]| model.rhs(t, y);
    let (mut n, mut t_half, mut t_last) = (0, 0.0, 0.0);
    let mut on_step = |st: &dop853::Step| {
        n += 1;
        t_last = st.t1;
        if n == DOP853_PROBE_STEPS / 2 {
            t_half = st.t1;
        }
        n >= DOP853_PROBE_STEPS
    };
    solver
        .integrate(&rhs, 0.0, [g0.x, g0.y, g0.z], t_end, &mut on_step)
        .map_err(|e| dop853_error(e, t_end, solver.max_steps))?;
    if n < DOP853_PROBE_STEPS || t_last >= t_end {
        return Ok((n as f64, n as f64 / t_end));
    }
    let rate = (DOP853_PROBE_STEPS / 2) as f64 / (t_last - t_half);
    Ok((n as f64 + rate * (t_end - t_last), rate))
}

/// Estimated DOP853 steps above which a run shows its progress (about 2.5 s here).
pub const DOP853_PROGRESS_FROM: f64 = 1e6;

/// Checks every setting of a run from `g0` on `model` before any step: the end time, the
/// rows, and the integrator's (the fixed step's size and count, DOP853's tolerances and its
/// estimated work against [`DOP853_MAX_STEPS`]). [`run`] calls it; an ensemble calls it once
/// before its first sample.
pub fn check(model: &Liouville, g0: &Vector3<f64>, opts: &RunOptions) -> Result<(), ReducedError> {
    crate::setting::positive("t_end", opts.t_end)?;
    if let Some(n) = opts.rows {
        if n == 0 || n > MAX_ROWS {
            return Err(ReducedError::from(SettingError::new(
                "rows",
                n,
                format!("must lie in [1, {}]", MAX_ROWS),
            )));
        }
    }
    match opts.integrator {
        Integrator::Fixed { dt, .. } => {
            crate::setting::positive("dt", dt)?;
            let max = MAX_DT_FRACTION * rotation_time(&model.table, g0.norm());
            if dt > max {
                return Err(ReducedError::StepTooLarge { dt, max });
            }
            fixed_steps(opts, dt)?;
        }
        Integrator::Dop853 { rtol, atol } => {
            if !(RTOL_RANGE.0..=RTOL_RANGE.1).contains(&rtol) {
                return Err(ReducedError::from(SettingError::number(
                    "rtol",
                    rtol,
                    format!(
                        "must lie in [{}, {}]",
                        short(RTOL_RANGE.0),
                        short(RTOL_RANGE.1)
                    ),
                )));
            }
            crate::setting::positive("atol", atol)?;
            let (steps, per_time) = dop853_steps_estimate(model, g0, opts.t_end, (rtol, atol))?;
            if steps > DOP853_MAX_STEPS as f64 {
                return Err(ReducedError::Infeasible {
                    steps,
                    t_end: opts.t_end,
                    per_time,
                    rtol,
                });
            }
        }
    }
    Ok(())
}

/// Integrates the Liouville equation from `g0` (principal axes, t = 0).
pub fn run(model: &Liouville, g0: &Vector3<f64>, opts: &RunOptions) -> Result<Run, ReducedError> {
    run_observed(model, g0, opts, &|_, _| {})
}

/// [`run`], reporting its progress to `progress` in thousandths of [0, t_end] (announced as
/// (0, 1000) once, then (k, 0) as they pass) when DOP853 is estimated to take more than
/// [`DOP853_PROGRESS_FROM`] steps.
pub fn run_observed(
    model: &Liouville,
    g0: &Vector3<f64>,
    opts: &RunOptions,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<Run, ReducedError> {
    check(model, g0, opts)?;
    let g = [g0.x, g0.y, g0.z];
    let fr0 = model.frozen(0.0);
    let start = classify(&fr0.moments, g0).ok_or(ReducedError::OnSeparatrix { g })?;
    let mut rec = Recorder::new(
        model.eps,
        &g,
        &fr0,
        start,
        opts.rows.map(|n| (opts.t_end, n)),
        opts.stop_at_first_crossing,
    );
    let (t_final, g_final, steps, evaluations) = match opts.integrator {
        Integrator::Fixed { dt, scheme } => run_fixed(model, g, opts, dt, scheme, &mut rec)?,
        Integrator::Dop853 { rtol, atol } => {
            let (estimate, _) = dop853_steps_estimate(model, g0, opts.t_end, (rtol, atol))?;
            let long = estimate > DOP853_PROGRESS_FROM;
            let progress = long.then_some(progress);
            run_dop853(model, g, opts, (rtol, atol * g0.norm()), &mut rec, progress)?
        }
    };
    Ok(Run {
        rows: rec.rows,
        transitions: rec.transitions,
        start,
        end_domain: rec.domain,
        t_final,
        g_final,
        max_g_drift: rec.max_g_drift,
        max_h0_drift: rec.max_h0_drift,
        steps,
        evaluations,
    })
}

/// The fixed steps per sample interval of a run at step `dt`, within [`MAX_STEPS`].
fn fixed_steps(opts: &RunOptions, dt: f64) -> Result<usize, ReducedError> {
    let per_interval = opts.rows.unwrap_or(1);
    let steps_per = (opts.t_end / (per_interval as f64 * dt)).ceil().max(1.0);
    if steps_per * per_interval as f64 > MAX_STEPS {
        return Err(ReducedError::TooManySteps {
            steps: steps_per * per_interval as f64,
            max: MAX_STEPS,
        });
    }
    Ok(steps_per as usize)
}

/// Cubic Hermite interpolation on [t0, t1] from the end values and derivatives.
fn hermite(
    t0: f64,
    t1: f64,
    y0: &[f64; 3],
    y1: &[f64; 3],
    d0: &[f64; 3],
    d1: &[f64; 3],
    t: f64,
) -> [f64; 3] {
    let h = t1 - t0;
    let s = (t - t0) / h;
    let (h00, h10, h01, h11) = (
        (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s),
        s * (1.0 - s) * (1.0 - s),
        s * s * (3.0 - 2.0 * s),
        s * s * (s - 1.0),
    );
    let mut out = [0.0; 3];
    for i in 0..3 {
        out[i] = h00 * y0[i] + h10 * h * d0[i] + h01 * y1[i] + h11 * h * d1[i];
    }
    out
}

type Outcome = (f64, [f64; 3], usize, usize);

fn run_fixed(
    model: &Liouville,
    mut g: [f64; 3],
    opts: &RunOptions,
    dt: f64,
    scheme: Composition,
    rec: &mut Recorder,
) -> Result<Outcome, ReducedError> {
    let weights = scheme.weights();
    // A whole number of steps per sample interval; the step shortened to fit.
    let per_interval = opts.rows.unwrap_or(1);
    let steps_per = fixed_steps(opts, dt)?;
    let n_steps = steps_per * per_interval;
    let h = opts.t_end / n_steps as f64;
    let frozen = |tau: f64| model.frozen(tau);
    let mut t = 0.0;
    for n in 1..=n_steps {
        let g_prev = g;
        let t_prev = t;
        splitting::step(&mut g, t_prev, h, model.eps, &weights, &frozen);
        // Exact at the sample times and at the end.
        t = opts.t_end * n as f64 / n_steps as f64;
        if !g.iter().all(|x| x.is_finite()) {
            return Err(ReducedError::NotFinite { t });
        }
        if let Some(n_samples) = opts.rows {
            if n % steps_per == 0 {
                // The same sample times as DOP853's, t_end·i/n (equal to t up to an ulp).
                let ts = opts.t_end * (n / steps_per) as f64 / n_samples as f64;
                rec.push_sample(ts, &g, &model.frozen(model.eps * ts));
            }
        }
        // The interpolant's end derivatives are needed only to locate a transition.
        let g_end = g;
        let mut ders: Option<([f64; 3], [f64; 3])> = None;
        let mut interp = |ts: f64| {
            let (d0, d1) =
                *ders.get_or_insert_with(|| (model.rhs(t_prev, &g_prev), model.rhs(t, &g_end)));
            hermite(t_prev, t, &g_prev, &g_end, &d0, &d1, ts)
        };
        if rec.end_step(t_prev, t, &g, &frozen, &mut interp) {
            return Ok((t, g, n, n * weights.len()));
        }
    }
    Ok((t, g, n_steps, n_steps * weights.len()))
}

/// The solver's failure as ours (`t_end` and `max`: the run's end and step limit).
pub(crate) fn dop853_error(e: dop853::Failure, t_end: f64, max: usize) -> ReducedError {
    match e {
        dop853::Failure::NotFinite { t } => ReducedError::NotFinite { t },
        dop853::Failure::StepSizeUnderflow { t } => ReducedError::StepSizeUnderflow { t },
        dop853::Failure::TooManySteps { t } => ReducedError::StepBudget { t, t_end, max },
    }
}

/// Step budget of DOP853 per time unit: far above what any run of the shipped bodies needs
/// (about 1.4 steps per time unit at rtol 1e-12), so that hitting it signals a problem, not
/// a long run; never above [`DOP853_MAX_STEPS`].
const DOP853_STEPS_PER_TIME_UNIT: f64 = 1e4;

fn run_dop853(
    model: &Liouville,
    g: [f64; 3],
    opts: &RunOptions,
    (rtol, atol): (f64, f64),
    rec: &mut Recorder,
    progress: Option<&(dyn Fn(u64, u64) + Sync)>,
) -> Result<Outcome, ReducedError> {
    let max_steps =
        ((DOP853_STEPS_PER_TIME_UNIT * opts.t_end).max(1e5) as usize).min(DOP853_MAX_STEPS);
    let solver = dop853::Dop853 {
        rtol,
        atol,
        h_max: f64::INFINITY,
        max_steps,
    };
    let rhs = |t: f64, y: &[f64; 3]| model.rhs(t, y);
    let frozen = |tau: f64| model.frozen(tau);
    let mut last = (0.0, g);
    if let Some(p) = progress {
        p(0, PROGRESS_PARTS);
    }
    let mut part = 0;
    let mut on_step = |st: &dop853::Step| {
        last = (st.t1, st.y1);
        if let Some(p) = progress {
            let now = ((st.t1 / opts.t_end) * PROGRESS_PARTS as f64) as u64;
            if now > part {
                p(now.min(PROGRESS_PARTS) - part.min(PROGRESS_PARTS), 0);
                part = now;
            }
        }
        for ts in rec.sample_times(st.t0, st.t1) {
            let y = if ts == st.t1 { st.y1 } else { st.dense(ts) };
            rec.push_sample(ts, &y, &model.frozen(model.eps * ts));
        }
        let mut interp = |t: f64| st.dense(t);
        rec.end_step(st.t0, st.t1, &st.y1, &frozen, &mut interp)
    };
    let stats = solver
        .integrate(&rhs, 0.0, g, opts.t_end, &mut on_step)
        .map_err(|e| dop853_error(e, opts.t_end, max_steps))?;
    let (t_final, g_final) = last;
    Ok((t_final, g_final, stats.accepted, stats.evaluations))
}

/// The parts of [0, t_end] a long DOP853 run reports its progress in.
const PROGRESS_PARTS: u64 = 1000;
