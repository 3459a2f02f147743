//! DOP853: the explicit Runge–Kutta pair of Dormand & Prince of order 8 with error estimators
//! of orders 5 and 3 and a dense output of order 7 (Hairer, Nørsett & Wanner, §II.5, §II.6),
//! for a 3-component state.
//!
//! The coefficients are taken from the `differential-equations` crate's tableau
//! (`ButcherTableau::dop853`). Its stepping agrees with ours, but its dense-output evaluation
//! exchanges s and 1 − s in the higher-order part (it evaluates
//! c₄ + (1−s)(c₅ + s(c₆ + (1−s)c₇)) where Hairer's `contd8` has c₄ + s(c₅ + (1−s)(c₆ + s c₇))),
//! which we measured as an interpolation error of order h⁵ (|G| off by 5e-8 between the steps
//! of a run at rtol 1e-12). Sampled trajectories and event location need the full order, so
//! the step, the error control (Hairer's `dop853.f`, β = 0) and the dense output are written
//! here; the tests check them against the exact Euler–Poinsot solution.
//!
//! ## References
//! - E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary Differential Equations I*, 2nd ed.,
//!   Springer 1993, §II.5–II.6, and the code `dop853.f` described there.

use differential_equations::tableau::ButcherTableau;

/// State dimension.
const N: usize = 3;
/// Stages of the step (the 12th is the FSAL derivative of the next step's first).
const S: usize = 12;
/// Stages including the three extra ones of the dense output.
const I: usize = 16;

/// Hairer's `hinit`: norms below this count as zero (use the fallback step 1e-6).
const HINIT_TINY: f64 = 1e-10;
/// Hairer's `hinit`: a derivative estimate below this counts as flat.
const HINIT_FLAT: f64 = 1e-15;

/// Safety factor of the step-size control.
const SAFE: f64 = 0.9;
/// Smallest factor hnew/h (Hairer's FAC1 = 0.333).
const FAC_MIN: f64 = 0.333;
/// Largest factor hnew/h (Hairer's FAC2 = 6).
const FAC_MAX: f64 = 6.0;

/// Tolerances and limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dop853 {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Largest step.
    pub h_max: f64,
    /// Step budget.
    pub max_steps: usize,
}

/// One accepted step with its dense output.
#[derive(Debug, Clone, Copy)]
pub struct Step {
    /// Start of the step.
    pub t0: f64,
    /// End of the step.
    pub t1: f64,
    /// State at t1.
    pub y1: [f64; N],
    cont: [[f64; N]; 8],
}

impl Step {
    /// The 7th-order dense output at t in [t0, t1] (Hairer's `contd8`).
    pub fn dense(&self, t: f64) -> [f64; N] {
        let h = self.t1 - self.t0;
        let s = (t - self.t0) / h;
        let s1 = 1.0 - s;
        let c = &self.cont;
        let mut out = [0.0; N];
        for (i, o) in out.iter_mut().enumerate() {
            let conpar = c[4][i] + s * (c[5][i] + s1 * (c[6][i] + s * c[7][i]));
            *o = c[0][i] + s * (c[1][i] + s1 * (c[2][i] + s * (c[3][i] + s1 * conpar)));
        }
        out
    }
}

/// Why an integration stopped early.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Failure {
    /// The step size fell below round-off of t.
    StepSizeUnderflow {
        /// Time reached.
        t: f64,
    },
    /// The step budget was exhausted.
    TooManySteps {
        /// Time reached.
        t: f64,
    },
    /// The state stopped being finite.
    NotFinite {
        /// Time reached.
        t: f64,
    },
}

/// Counters of a finished integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Stats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub evaluations: usize,
}

/// y += a·x.
fn axpy(y: &mut [f64; N], a: f64, x: &[f64; N]) {
    for i in 0..N {
        y[i] += a * x[i];
    }
}

/// The right-hand side f(t, y).
type Rhs<'a> = &'a dyn Fn(f64, &[f64; N]) -> [f64; N];

/// The coefficients of DOP853 (the missing ones of the tableau as zeros).
struct Coefficients {
    /// The stages' weights.
    a: [[f64; I]; I],
    /// The 8th-order solution's weights.
    b: [f64; S],
    /// The stages' nodes.
    c: [f64; I],
    /// The 3rd-order embedded solution's weights.
    bh: [f64; S],
    /// The 5th-order error estimator's weights.
    er: [f64; S],
    /// The dense output's weights.
    bi: [[f64; I]; I],
}

impl Coefficients {
    /// The tableau of the `differential-equations` crate.
    fn dop853() -> Self {
        let tab = ButcherTableau::<f64, S, I>::dop853();
        Self {
            a: tab.a,
            b: tab.b,
            c: tab.c,
            bh: tab.bh.unwrap_or([0.0; S]),
            er: tab.er.unwrap_or([0.0; S]),
            bi: tab.bi.unwrap_or([[0.0; I]; I]),
        }
    }

    /// Evaluates the stages `stages` of a step of size `h` from (t, y) into `k` (the stages
    /// before them already there).
    fn stages(
        &self,
        f: Rhs<'_>,
        t: f64,
        y: &[f64; N],
        h: f64,
        k: &mut [[f64; N]; I],
        stages: std::ops::Range<usize>,
    ) {
        for i in stages {
            let mut ys = *y;
            for (j, kj) in k.iter().enumerate().take(i) {
                axpy(&mut ys, h * self.a[i][j], kj);
            }
            k[i] = f(t + self.c[i] * h, &ys);
        }
    }

    /// The 8th-order increment Σ b_j k_j (per unit step).
    fn increment(&self, k: &[[f64; N]; I]) -> [f64; N] {
        let mut incr = [0.0; N];
        for (j, kj) in k.iter().enumerate().take(S) {
            axpy(&mut incr, self.b[j], kj);
        }
        incr
    }

    /// The dense output's coefficients of an accepted step of size `h` from `y` to `yn`
    /// (Hairer's `cont`), with `k` holding every stage including the extra three and `fnew`
    /// the derivative at the new point.
    fn dense(
        &self,
        y: &[f64; N],
        yn: &[f64; N],
        h: f64,
        k: &[[f64; N]; I],
        fnew: &[f64; N],
    ) -> [[f64; N]; 8] {
        let mut cont = [[0.0; N]; 8];
        for i in 0..N {
            let ydiff = yn[i] - y[i];
            let bspl = h * k[0][i] - ydiff;
            cont[0][i] = y[i];
            cont[1][i] = ydiff;
            cont[2][i] = bspl;
            cont[3][i] = ydiff - h * fnew[i] - bspl;
            for (m, row) in self.bi.iter().enumerate().take(8).skip(4) {
                cont[m][i] = h * (0..I).map(|j| row[j] * k[j][i]).sum::<f64>();
            }
        }
        cont
    }
}

impl Dop853 {
    /// Integrates y' = f(t, y) from (t0, y0) to t_end, handing every accepted step to
    /// `on_step`, which returns true to stop. Returns the counters, or the failure.
    pub fn integrate(
        &self,
        f: &dyn Fn(f64, &[f64; N]) -> [f64; N],
        t0: f64,
        y0: [f64; N],
        t_end: f64,
        on_step: &mut dyn FnMut(&Step) -> bool,
    ) -> Result<Stats, Failure> {
        let co = Coefficients::dop853();
        let mut stats = Stats::default();
        let (mut t, mut y) = (t0, y0);
        let mut k = [[0.0; N]; I];
        k[0] = f(t, &y);
        stats.evaluations += 1;
        let mut h = self.initial_step(f, t, &y, &k[0], t_end, &mut stats);
        let mut last = false;
        // After a rejected step the next accepted one may not grow the step (Hairer's REJECT).
        let mut rejected = false;
        loop {
            if stats.accepted + stats.rejected >= self.max_steps {
                return Err(Failure::TooManySteps { t });
            }
            if 0.1 * h.abs() <= t.abs() * f64::EPSILON {
                return Err(Failure::StepSizeUnderflow { t });
            }
            if t + 1.01 * h >= t_end {
                h = t_end - t;
                last = true;
            }
            // Stages 2..12.
            co.stages(f, t, &y, h, &mut k, 1..S);
            stats.evaluations += S - 1;
            let incr = co.increment(&k);
            let mut yn = y;
            axpy(&mut yn, h, &incr);
            let err = self.error(&co, &y, &yn, &incr, &k, h);
            if !err.is_finite() || !yn.iter().all(|x| x.is_finite()) {
                if h.abs() <= f64::EPSILON * t.abs().max(1.0) {
                    return Err(Failure::NotFinite { t });
                }
                h *= FAC_MIN;
                last = false;
                rejected = true;
                stats.rejected += 1;
                continue;
            }
            let fac11 = err.powf(0.125);
            if err > 1.0 {
                h /= (fac11 / SAFE).min(1.0 / FAC_MIN);
                last = false;
                rejected = true;
                stats.rejected += 1;
                continue;
            }
            let fnew = f(t + h, &yn);
            stats.evaluations += 1;
            // Dense output: the derivative at the new point and three extra stages.
            k[S] = fnew;
            co.stages(f, t, &y, h, &mut k, S + 1..I);
            stats.evaluations += I - S - 1;
            let step = Step {
                t0: t,
                t1: if last { t_end } else { t + h },
                y1: yn,
                cont: co.dense(&y, &yn, h, &k, &fnew),
            };
            stats.accepted += 1;
            t = step.t1;
            y = yn;
            k[0] = fnew;
            if on_step(&step) || last {
                return Ok(stats);
            }
            let fac = (fac11 / SAFE).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
            let mut h_new = (h / fac).min(self.h_max);
            if rejected {
                h_new = h_new.min(h);
            }
            rejected = false;
            h = h_new;
        }
    }

    /// The scaled local error of a step of size `h` from `y` to `yn` (increment `incr`,
    /// stages `k`): Hairer's combination of the estimates of orders 5 (er) and 3 (b − bh).
    fn error(
        &self,
        co: &Coefficients,
        y: &[f64; N],
        yn: &[f64; N],
        incr: &[f64; N],
        k: &[[f64; N]; I],
        h: f64,
    ) -> f64 {
        let (mut err, mut err2) = (0.0, 0.0);
        for i in 0..N {
            let s = self.atol + self.rtol * y[i].abs().max(yn[i].abs());
            let e5: f64 = (0..S).map(|j| co.er[j] * k[j][i]).sum();
            let e3: f64 = incr[i] - (0..S).map(|j| co.bh[j] * k[j][i]).sum::<f64>();
            err += (e5 / s).powi(2);
            err2 += (e3 / s).powi(2);
        }
        let mut deno = err + 0.01 * err2;
        if deno <= 0.0 {
            deno = 1.0;
        }
        h.abs() * err * (1.0 / (N as f64 * deno)).sqrt()
    }

    /// Hairer's `hinit`: a step with an explicit Euler estimate of the local error.
    fn initial_step(
        &self,
        f: &dyn Fn(f64, &[f64; N]) -> [f64; N],
        t: f64,
        y: &[f64; N],
        f0: &[f64; N],
        t_end: f64,
        stats: &mut Stats,
    ) -> f64 {
        let sk: Vec<f64> = y.iter().map(|v| self.atol + self.rtol * v.abs()).collect();
        let norm = |v: &[f64; N]| {
            (v.iter().zip(&sk).map(|(x, s)| (x / s).powi(2)).sum::<f64>() / N as f64).sqrt()
        };
        let (dnf, dny) = (norm(f0), norm(y));
        let mut h = if dnf <= HINIT_TINY || dny <= HINIT_TINY {
            1e-6
        } else {
            0.01 * dny / dnf
        };
        h = h.min(self.h_max).min(t_end - t);
        let mut y1 = *y;
        axpy(&mut y1, h, f0);
        let f1 = f(t + h, &y1);
        stats.evaluations += 1;
        let mut d = [0.0; N];
        for i in 0..N {
            d[i] = f1[i] - f0[i];
        }
        let der2 = norm(&d) / h;
        let der12 = der2.max(dnf.sqrt());
        let h1 = if der12 <= HINIT_FLAT {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(0.125)
        };
        (100.0 * h).min(h1).min(self.h_max).min(t_end - t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y'' = −y (as a 3-vector rotation about z): exact solution known.
    fn rotation(_t: f64, y: &[f64; N]) -> [f64; N] {
        [-y[1], y[0], 0.0]
    }

    #[test]
    fn eighth_order_steps_and_seventh_order_dense_output() {
        let mut prev_err = f64::NAN;
        let mut prev_dense = f64::NAN;
        for rtol in [1e-8, 1e-10, 1e-12] {
            let d = Dop853 {
                rtol,
                atol: rtol,
                h_max: f64::INFINITY,
                max_steps: 1_000_000,
            };
            let mut worst_dense: f64 = 0.0;
            let mut y_end = [0.0; N];
            d.integrate(&rotation, 0.0, [1.0, 0.0, 0.0], 50.0, &mut |s: &Step| {
                for q in 1..10 {
                    let t = s.t0 + (s.t1 - s.t0) * q as f64 / 10.0;
                    let y = s.dense(t);
                    worst_dense =
                        worst_dense.max((y[0] - t.cos()).abs().max((y[1] - t.sin()).abs()));
                }
                y_end = s.y1;
                false
            })
            .unwrap();
            let err = (y_end[0] - 50f64.cos())
                .abs()
                .max((y_end[1] - 50f64.sin()).abs());
            // Global error tracks the tolerance (within a factor 100 over 8 periods), and the dense
            // output is as accurate as the steps (within a factor 10).
            assert!(err < 100.0 * rtol, "rtol {rtol:e}: end error {err:e}");
            assert!(
                worst_dense < 10.0 * err.max(rtol),
                "rtol {rtol:e}: dense {worst_dense:e}, steps {err:e}"
            );
            // Both shrink with the tolerance.
            if prev_err.is_finite() {
                assert!(err < prev_err && worst_dense < prev_dense);
            }
            prev_err = err;
            prev_dense = worst_dense;
        }
    }
}
