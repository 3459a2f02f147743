//! The reduced model: the Liouville equation
//!
//! dG/dt = G × (I⁻¹(τ)G − εf(τ)),   τ = εt,
//!
//! in principal axes, with I(τ) and f(τ) from the same body description as the other models
//! (through a [`SlowTable`]), integrated by
//! - DOP853 (Dormand–Prince 8(5,3) with its 7th-order dense output, [`dop853`], on the
//!   coefficients of the `differential-equations` crate): the reference for single
//!   trajectories;
//! - a fixed-step Lie–Poisson splitting ([`splitting`]) that conserves |G| to round-off, for
//!   ensembles.
//!
//! Both feed a [`Recorder`] that samples the trajectory, locates every domain transition
//! (E = 0, bisected on the step's interpolant) and keeps conservation figures.
//!
//! ## References
//! - Bao & Neishtadt, eq. (4).
//! - E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary Differential Equations I*, 2nd ed.,
//!   Springer 1993, §II.5 (DOP853) and §II.6 (dense output).

pub mod base_frame;
pub mod dop853;
pub mod record;
pub mod splitting;
pub mod table;

use crate::error::GeometryError;
use crate::geometry::MassModel;
use crate::theory::portrait::{classify, Domain};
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
        let w = self.frozen(self.eps * t).omega(g, self.eps);
        [
            g[1] * w[2] - g[2] * w[1],
            g[2] * w[0] - g[0] * w[2],
            g[0] * w[1] - g[1] * w[0],
        ]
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

/// The default fixed step for a body: a fraction of C/|G|, the time scale of the fastest
/// rotation (about the minor axis).
pub fn default_fixed_dt(table: &SlowTable, g_norm: f64) -> f64 {
    let (t0, t1) = table.span();
    let c_min = (0..=16)
        .map(|i| table.frozen(t0 + (t1 - t0) * i as f64 / 16.0).moments.c)
        .fold(f64::INFINITY, f64::min);
    FIXED_DEFAULT_DT_FRACTION * c_min / g_norm
}

/// What to integrate and what to keep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// End time t (τ = εt_end at the end).
    pub t_end: f64,
    /// Output sample spacing in t (`None`: no samples). The fixed-step integrator samples at
    /// step ends: the spacing is rounded to a whole number of steps.
    pub sample_dt: Option<f64>,
    /// Stop at the first domain transition.
    pub stop_at_first_crossing: bool,
    /// Integrator.
    pub integrator: Integrator,
}

/// Failures of an integration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReducedError {
    /// The initial point lies exactly on a separatrix.
    #[error("initial point G = {g:?} lies on a separatrix")]
    OnSeparatrix {
        /// The point.
        g: [f64; 3],
    },
    /// The adaptive integrator failed (step size underflow, too many steps, ...).
    #[error("DOP853 failed at t = {t}: {message}")]
    Dop853 {
        /// Time of the failure.
        t: f64,
        /// The solver's message.
        message: String,
    },
    /// The state stopped being finite.
    #[error("state not finite at t = {t}")]
    NotFinite {
        /// Time.
        t: f64,
    },
    /// Bad run options.
    #[error("{what} = {value} must be finite and positive")]
    BadOption {
        /// Option name.
        what: &'static str,
        /// Its value.
        value: f64,
    },
}

/// The result of one integration.
#[derive(Debug, Clone)]
pub struct Run {
    /// Samples (empty without `sample_dt`).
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

fn check_positive(what: &'static str, value: f64) -> Result<(), ReducedError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ReducedError::BadOption { what, value })
    }
}

/// Integrates the Liouville equation from `g0` (principal axes, t = 0).
pub fn run(model: &Liouville, g0: &Vector3<f64>, opts: &RunOptions) -> Result<Run, ReducedError> {
    check_positive("t_end", opts.t_end)?;
    if let Some(dt) = opts.sample_dt {
        check_positive("sample_dt", dt)?;
    }
    let g = [g0.x, g0.y, g0.z];
    let fr0 = model.frozen(0.0);
    let start = classify(&fr0.moments, g0).ok_or(ReducedError::OnSeparatrix { g })?;
    let mut rec = Recorder::new(
        model.eps,
        &g,
        &fr0,
        start,
        opts.sample_dt,
        opts.stop_at_first_crossing,
    );
    let (t_final, g_final, steps, evaluations) = match opts.integrator {
        Integrator::Fixed { dt, scheme } => {
            check_positive("dt", dt)?;
            run_fixed(model, g, opts, dt, scheme, &mut rec)?
        }
        Integrator::Dop853 { rtol, atol } => {
            check_positive("rtol", rtol)?;
            check_positive("atol", atol)?;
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
    let n_steps = (opts.t_end / dt).ceil() as usize;
    let h = opts.t_end / n_steps as f64;
    // Samples at whole steps.
    let every = opts.sample_dt.map(|s| ((s / h).round() as usize).max(1));
    if let Some(k) = every {
        rec.sample_dt = Some(k as f64 * h);
    }
    let frozen = |tau: f64| model.frozen(tau);
    let mut t = 0.0;
    for n in 1..=n_steps {
        let g_prev = g;
        let t_prev = t;
        splitting::step(&mut g, t_prev, h, model.eps, &weights, &frozen);
        t = h * n as f64;
        if !g.iter().all(|x| x.is_finite()) {
            return Err(ReducedError::NotFinite { t });
        }
        if let Some(k) = every {
            if n % k == 0 {
                rec.push_sample(t, &g, &model.frozen(model.eps * t));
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
        dop853::Failure::StepSizeUnderflow { t } => ReducedError::Dop853 {
            t,
            message: "step size underflow".to_owned(),
        },
        dop853::Failure::TooManySteps { t } => ReducedError::Dop853 {
            t,
            message: "step budget exhausted".to_owned(),
        },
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
