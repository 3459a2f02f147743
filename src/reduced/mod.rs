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

/// Largest number of fixed steps of one run (10¹¹ steps take days): a guard against a step
/// so small that the count would overflow.
pub const MAX_STEPS: f64 = 1e11;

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
    #[error("initial point G = {g:?} lies on a separatrix")]
    OnSeparatrix {
        /// The point.
        g: [f64; 3],
    },
    /// DOP853's step size fell below the round-off of t.
    #[error("DOP853: step size underflow at t = {t}")]
    StepSizeUnderflow {
        /// Time reached.
        t: f64,
    },
    /// DOP853 exhausted its step budget.
    #[error("DOP853: step budget exhausted at t = {t}")]
    StepBudget {
        /// Time reached.
        t: f64,
    },
    /// A fixed step too large for the body's rotation.
    #[error("dt = {dt} exceeds {max} (0.5·C/|G|, the time scale of the fastest rotation)")]
    StepTooLarge {
        /// The step asked for.
        dt: f64,
        /// The largest accepted.
        max: f64,
    },
    /// A fixed step so small that the run would never end.
    #[error("{steps:e} fixed steps exceed the limit {max:e}: dt is too small for t_end")]
    TooManySteps {
        /// Steps needed.
        steps: f64,
        /// The limit.
        max: f64,
    },
    /// The state stopped being finite.
    #[error("state not finite at t = {t}")]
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

/// Integrates the Liouville equation from `g0` (principal axes, t = 0).
pub fn run(model: &Liouville, g0: &Vector3<f64>, opts: &RunOptions) -> Result<Run, ReducedError> {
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
        Integrator::Fixed { dt, scheme } => {
            crate::setting::positive("dt", dt)?;
            let max = MAX_DT_FRACTION * rotation_time(&model.table, g0.norm());
            if dt > max {
                return Err(ReducedError::StepTooLarge { dt, max });
            }
            run_fixed(model, g, opts, dt, scheme, &mut rec)?
        }
        Integrator::Dop853 { rtol, atol } => {
            if !(RTOL_RANGE.0..=RTOL_RANGE.1).contains(&rtol) {
                return Err(ReducedError::from(SettingError::new(
                    "rtol",
                    format!("{:e}", rtol),
                    format!("must lie in {}", "[2.2e-15, 1e-2]"),
                )));
            }
            crate::setting::positive("atol", atol)?;
            run_dop853(model, g, opts, rtol, atol * g0.norm(), &mut rec)?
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
    let steps_per = (opts.t_end / (per_interval as f64 * dt)).ceil().max(1.0);
    if steps_per * per_interval as f64 > MAX_STEPS {
        return Err(ReducedError::TooManySteps {
            steps: steps_per * per_interval as f64,
            max: MAX_STEPS,
        });
    }
    let steps_per = steps_per as usize;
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

/// The solver's failure as ours.
pub(crate) fn dop853_error(e: dop853::Failure) -> ReducedError {
    match e {
        dop853::Failure::NotFinite { t } => ReducedError::NotFinite { t },
        dop853::Failure::StepSizeUnderflow { t } => ReducedError::StepSizeUnderflow { t },
        dop853::Failure::TooManySteps { t } => ReducedError::StepBudget { t },
    }
}

/// Step budget of DOP853: far above what any run of the shipped bodies needs (about 60 steps
/// per rotation period at rtol 1e-12), so that hitting it signals a problem, not a long run.
const DOP853_STEPS_PER_TIME_UNIT: f64 = 1e4;

fn run_dop853(
    model: &Liouville,
    g: [f64; 3],
    opts: &RunOptions,
    rtol: f64,
    atol: f64,
    rec: &mut Recorder,
) -> Result<Outcome, ReducedError> {
    let solver = dop853::Dop853 {
        rtol,
        atol,
        h_max: f64::INFINITY,
        max_steps: (DOP853_STEPS_PER_TIME_UNIT * opts.t_end).max(1e5) as usize,
    };
    let rhs = |t: f64, y: &[f64; 3]| model.rhs(t, y);
    let frozen = |tau: f64| model.frozen(tau);
    let mut last = (0.0, g);
    let mut on_step = |st: &dop853::Step| {
        last = (st.t1, st.y1);
        for ts in rec.sample_times(st.t0, st.t1) {
            let y = if ts == st.t1 { st.y1 } else { st.dense(ts) };
            rec.push_sample(ts, &y, &model.frozen(model.eps * ts));
        }
        let mut interp = |t: f64| st.dense(t);
        rec.end_step(st.t0, st.t1, &st.y1, &frozen, &mut interp)
    };
    let stats = solver
        .integrate(&rhs, 0.0, g, opts.t_end, &mut on_step)
        .map_err(dop853_error)?;
    let (t_final, g_final) = last;
    Ok((t_final, g_final, stats.accepted, stats.evaluations))
}
