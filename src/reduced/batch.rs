//! Lock-step batched integration of many reduced-model trajectories.
//!
//! All trajectories of an ensemble share the equation and the time grid, only their initial G
//! differs. So a batch of them advances in lock step: the slow parameters I⁻¹(τ) and εf(τ) are
//! evaluated once per step for the whole batch (at t, t + h/2 and t + h: the classical RK4
//! stages), and the arithmetic runs over structure-of-arrays lanes (G1, G2, G3 of [`LANES`]
//! trajectories side by side), which the compiler turns into vector instructions. Outcomes are
//! classified on the fly every [`CHECK_INTERVAL`] of the fastest rotation time (the domain from the sign of E and of G1 or
//! G3, a transition's time from E interpolated linearly between checks); nothing is allocated
//! per step and no trajectory is stored.
//!
//! The scheme is the classical RK4 on dG/dt = G × (I⁻¹G − εf): fourth order, not
//! Lie–Poisson (|G| drifts by O(h⁴) per unit time). Its accuracy is shown where it is used: the
//! capture estimate does not change when the step halves (`docs/capture.md`, § Fast
//! ensembles: the batched engine and its benchmarks).
//!
//! Arithmetic uses explicit fused multiply-adds (`f64::mul_add`, correctly rounded whether the
//! CPU has FMA or not), so the vector path and the portable fallback give the same bits, and so
//! do any batch size and thread count: lanes never interact.

use crate::reduced::{Liouville, ReducedError};
use crate::rigid_body::Domain;
use crate::setting::SettingError;

/// The default step in units of the fastest rotation time C/|G| at ε ≥ [`DEFAULT_DT_EPS`]
/// ([`default_dt`]): from the step study (`overturn step-study`, docs/capture.md § The step the
/// statistics need), one step of its list below the largest that keeps ≥ 99.9% of the final
/// domains of DOP853 and moves no fraction by a tenth of its standard error on every shipped
/// capture body; ten times the old default 2e-2·C/|G|, chosen for the accuracy of G.
pub const DEFAULT_DT_FRACTION: f64 = 0.2;

/// Below this ε the default step shrinks as √ε: the starts an RK4 step changes grow as about
/// h⁴–h⁵/ε² (the run is 1/ε long and the outcome resolves E to O(ε); measured in the step study
/// on rotor_case2_k3 at 0.3·C/|G|: 1, 14 and 46 of 4096 at ε = 1.25e-4, 6.25e-5, 3.125e-5), so
/// h ∝ √ε keeps their share: 0.1·C/|G| at ε = 3.125e-5.
pub const DEFAULT_DT_EPS: f64 = 1.25e-4;

/// The default step in units of C/|G| at `eps`: [`DEFAULT_DT_FRACTION`], times √(ε/[`DEFAULT_DT_EPS`])
/// below [`DEFAULT_DT_EPS`].
pub fn default_dt_fraction(eps: f64) -> f64 {
    DEFAULT_DT_FRACTION * (eps / DEFAULT_DT_EPS).sqrt().min(1.0)
}

/// The default step for a body's slow table at |G| = `g_norm` and `eps`:
/// [`default_dt_fraction`]·C/|G|.
pub fn default_dt(table: &crate::reduced::SlowTable, g_norm: f64, eps: f64) -> f64 {
    default_dt_fraction(eps) * crate::reduced::rotation_time(table, g_norm)
}

/// Trajectories per vector block.
pub const LANES: usize = 8;

/// Trajectories per batch: the slow parameters are evaluated once per step for this many
/// (their cost, ~60 ns per step, then falls below 0.3 ns per trajectory-step), and the batch's
/// state (3 × 8 bytes each) stays in the L1 cache.
pub const BATCH: usize = 256;

/// Time between two classifications of the domains, in units of the fastest rotation time
/// C/|G| (at most: the checks fall on step ends, every ⌊0.16·(C/|G|)/h⌋ steps, at least every
/// step): eight steps at the old default step 2e-2·C/|G|, ~1/40 of a turn about the minor axis,
/// far below the time between two transitions; a transition's time is E interpolated linearly
/// between two checks.
pub const CHECK_INTERVAL: f64 = 0.16;

/// Steps between two checks for the step `h` when the fastest rotation time is `rot`.
pub fn check_every(h: f64, rot: f64) -> usize {
    // The relative 1e-9 keeps an exact ratio (8 at h = 0.02·rot) from rounding down.
    let r = CHECK_INTERVAL * rot / h * (1.0 + 1e-9);
    if r.is_finite() && r >= 1.0 {
        r.floor().min(1e9) as usize
    } else {
        1
    }
}

/// The outcome of one trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// Domain at the end (`None`: exactly on a separatrix).
    pub final_domain: Option<Domain>,
    /// Time of the first transition (E interpolated linearly between checks).
    pub first_t: Option<f64>,
    /// Domain entered at the first transition.
    pub first_into: Option<Domain>,
    /// Time of the last transition (the first's if there is only one).
    pub last_t: Option<f64>,
    /// Transitions seen.
    pub transitions: u32,
    /// Why the trajectory was stopped: a non-finite state (seen at the first check), or |G|
    /// drifting beyond [`NORM_DRIFT_MAX`] (looked at every [`GUARD_EVERY`] checks and at the
    /// end); its other fields are then those of the checks before.
    pub failure: Option<&'static str>,
}

/// The |G| guard ([`NORM_DRIFT_MAX`]) runs at every this many checks and at the last: |G|
/// drifts slowly (as h⁵ per unit time) and a state gone wrong is not finite, which every
/// check catches (its sign tests fail on a NaN), so the guard need not cost a third of every
/// check (its sum of squares and comparison were that share of the check in `perf record`).
pub const GUARD_EVERY: usize = 16;

/// A trajectory whose |G| drifts by more than this (relative) is stopped. RK4's drift grows
/// as h⁵ and with the length of the run: over 10³ time units 2.4e-12 at 2e-2·C/|G|, 2.0e-7 at
/// 0.2·C/|G|, 1.9e-5 at 0.5·C/|G| (the largest step accepted; `tests/study_accuracy.rs`), 32
/// times that over the 3.2·10⁴ time units of a run at ε = 3.125e-5. 1e-3 therefore stops only
/// a state gone wrong (or a step beyond those accepted); a stopped run is counted as failed,
/// never as an outcome.
pub const NORM_DRIFT_MAX: f64 = 1e-3;

/// The stage parameters of one RK4 step: (1/A, 1/B, 1/C) and εf at t, t + h/2, t + h.
#[derive(Debug, Clone, Copy)]
struct Stage {
    inv: [f64; 3],
    ef: [f64; 3],
}

fn stage(lv: &Liouville, t: f64) -> Stage {
    let fr = lv.frozen(lv.eps * t);
    Stage {
        inv: fr.inv,
        ef: [lv.eps * fr.f[0], lv.eps * fr.f[1], lv.eps * fr.f[2]],
    }
}

/// dG/dt = G × ω with ω = I⁻¹G − εf, over a block of lanes.
#[inline(always)]
fn rhs(g: &[[f64; LANES]; 3], s: &Stage) -> [[f64; LANES]; 3] {
    let mut out = [[0.0; LANES]; 3];
    for i in 0..LANES {
        let w0 = g[0][i].mul_add(s.inv[0], -s.ef[0]);
        let w1 = g[1][i].mul_add(s.inv[1], -s.ef[1]);
        let w2 = g[2][i].mul_add(s.inv[2], -s.ef[2]);
        out[0][i] = g[1][i].mul_add(w2, -(g[2][i] * w1));
        out[1][i] = g[2][i].mul_add(w0, -(g[0][i] * w2));
        out[2][i] = g[0][i].mul_add(w1, -(g[1][i] * w0));
    }
    out
}

#[inline(always)]
fn axpy(g: &[[f64; LANES]; 3], k: &[[f64; LANES]; 3], c: f64) -> [[f64; LANES]; 3] {
    let mut out = [[0.0; LANES]; 3];
    for a in 0..3 {
        for i in 0..LANES {
            out[a][i] = c.mul_add(k[a][i], g[a][i]);
        }
    }
    out
}

/// One RK4 step of every block of the batch.
#[inline(always)]
fn step_blocks(blocks: &mut [[[f64; LANES]; 3]], h: f64, s0: &Stage, sm: &Stage, s1: &Stage) {
    let (h2, h6) = (0.5 * h, h / 6.0);
    for g in blocks.iter_mut() {
        let k1 = rhs(g, s0);
        let k2 = rhs(&axpy(g, &k1, h2), sm);
        let k3 = rhs(&axpy(g, &k2, h2), sm);
        let k4 = rhs(&axpy(g, &k3, h), s1);
        for a in 0..3 {
            for i in 0..LANES {
                g[a][i] = h6.mul_add(
                    2.0f64.mul_add(k2[a][i] + k3[a][i], k1[a][i]) + k4[a][i],
                    g[a][i],
                );
            }
        }
    }
}

/// The same, compiled for AVX2 and FMA (wider vectors and hardware fused multiply-adds; the
/// same operations, so the same bits as the portable path, whose `mul_add` is the correctly
/// rounded libm fma). An AVX-512 build of the same code measured 20% slower here.
///
/// # Safety
/// The CPU must support AVX2 and FMA (checked by the caller).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn step_blocks_avx2(
    blocks: &mut [[[f64; LANES]; 3]],
    h: f64,
    s0: &Stage,
    sm: &Stage,
    s1: &Stage,
) {
    step_blocks(blocks, h, s0, sm, s1)
}

fn step_dispatch(blocks: &mut [[[f64; LANES]; 3]], h: f64, s0: &Stage, sm: &Stage, s1: &Stage) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: AVX2 and FMA were detected at run time.
            unsafe { step_blocks_avx2(blocks, h, s0, sm, s1) };
            return;
        }
    }
    step_blocks(blocks, h, s0, sm, s1)
}

/// 2E = G1²(1/A − 1/B) + G3²(1/C − 1/B) and the domain it gives with the signs of G1, G3.
#[inline]
fn classify(g1: f64, g3: f64, s: &Stage) -> (f64, Option<Domain>) {
    let e = g1 * g1 * (s.inv[0] - s.inv[1]) + g3 * g3 * (s.inv[2] - s.inv[1]);
    let d = if e > 0.0 {
        Some(if g3 > 0.0 { Domain::D1 } else { Domain::D4 })
    } else if e < 0.0 {
        Some(if g1 > 0.0 { Domain::D2 } else { Domain::D3 })
    } else {
        None
    };
    (e, d)
}

/// Largest number of steps of one run accepted (a guard against a step that would not end).
pub const MAX_STEPS: f64 = 1e10;

/// Checks a batched run's settings before any step: the step `dt` in (0, 0.5·C/|G|] for
/// the largest |G| `g_max`, `t_end` finite and positive, and the steps within [`MAX_STEPS`];
/// returns the number of steps.
pub fn check(lv: &Liouville, g_max: f64, t_end: f64, dt: f64) -> Result<f64, ReducedError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(ReducedError::from(SettingError::number(
            "dt",
            dt,
            "must lie in (0, 0.5·C/|G|]",
        )));
    }
    if !(t_end.is_finite() && t_end > 0.0) {
        return Err(ReducedError::from(SettingError::number(
            "t_end",
            t_end,
            "must lie in (0, ∞)",
        )));
    }
    let rot = crate::reduced::rotation_time(&lv.table, g_max);
    if g_max > 0.0 {
        let max = crate::reduced::MAX_DT_FRACTION * rot;
        // The relative 1e-12: a step given as 0.5·C/|G| from the body's |G| (not the starts'
        // recomputed norms) is the largest step, not beyond it.
        if dt > max * (1.0 + 1e-12) {
            return Err(ReducedError::StepTooLarge { dt, max });
        }
    }
    let n_steps = (t_end / dt).ceil().max(1.0);
    if n_steps > MAX_STEPS {
        return Err(ReducedError::TooManySteps {
            steps: n_steps,
            max: MAX_STEPS,
        });
    }
    Ok(n_steps)
}

/// Integrates every initial G of `g0` (principal axes at t = 0) from t = 0 to `t_end` with
/// classical RK4 at a step of at most `dt`, in lock-step batches of [`BATCH`], and returns one
/// outcome per trajectory, in order.
pub fn integrate(
    lv: &Liouville,
    g0: &[[f64; 3]],
    t_end: f64,
    dt: f64,
) -> Result<Vec<Outcome>, ReducedError> {
    integrate_ticking(lv, g0, t_end, dt, &|| {})
}

/// Steps of a batch between two calls of the `tick` of [`integrate_ticking`]: 4096 steps of
/// 256 trajectories are about 20 ms here, so a run that stops at a tick stops at once, and
/// the calls cost nothing beside the steps.
pub const TICK_STEPS: usize = 4096;

/// As [`integrate`], calling `tick` every [`TICK_STEPS`] steps (where a run's progress can
/// stop it: the Python module's Ctrl-C).
pub fn integrate_ticking(
    lv: &Liouville,
    g0: &[[f64; 3]],
    t_end: f64,
    dt: f64,
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<Outcome>, ReducedError> {
    let g_max = g0
        .iter()
        .map(|g| (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt())
        .fold(0.0, f64::max);
    let n_steps = check(lv, g_max, t_end, dt)?;
    let rot = crate::reduced::rotation_time(&lv.table, g_max);
    let mut out = Vec::with_capacity(g0.len());
    let mut blocks = Vec::with_capacity(BATCH / LANES);
    for chunk in g0.chunks(BATCH) {
        out.extend(integrate_batch(
            lv,
            chunk,
            t_end,
            n_steps as usize,
            check_every(t_end / n_steps, rot),
            &mut blocks,
            tick,
        ));
    }
    Ok(out)
}

/// As [`integrate`], but returns the final G of every trajectory (for tests and benchmarks).
pub fn integrate_states(
    lv: &Liouville,
    g0: &[[f64; 3]],
    t_end: f64,
    dt: f64,
) -> Result<Vec<[f64; 3]>, ReducedError> {
    // The same checks as `integrate`, on the first trajectory.
    integrate(lv, &g0[..g0.len().min(1)], t_end.min(dt), dt)?;
    let n_steps = (t_end / dt).ceil().max(1.0) as usize;
    let mut out = Vec::with_capacity(g0.len());
    let mut blocks = Vec::with_capacity(BATCH / LANES);
    for chunk in g0.chunks(BATCH) {
        integrate_batch(lv, chunk, t_end, n_steps, usize::MAX, &mut blocks, &|| {});
        for j in 0..chunk.len() {
            let b = &blocks[j / LANES];
            out.push([b[0][j % LANES], b[1][j % LANES], b[2][j % LANES]]);
        }
    }
    Ok(out)
}

/// One batch (≤ [`BATCH`] trajectories); `blocks` is reused storage.
fn integrate_batch(
    lv: &Liouville,
    g0: &[[f64; 3]],
    t_end: f64,
    n_steps: usize,
    check_every: usize,
    blocks: &mut Vec<[[f64; LANES]; 3]>,
    tick: &(dyn Fn() + Sync),
) -> Vec<Outcome> {
    let n = g0.len();
    let nb = n.div_ceil(LANES);
    blocks.clear();
    for b in 0..nb {
        let mut blk = [[0.0; LANES]; 3];
        for i in 0..LANES {
            // Padding lanes repeat the last trajectory; their results are dropped.
            let g = g0[(b * LANES + i).min(n - 1)];
            for a in 0..3 {
                blk[a][i] = g[a];
            }
        }
        blocks.push(blk);
    }
    let h = t_end / n_steps as f64;
    let mut s0 = stage(lv, 0.0);
    let mut t_prev = 0.0;
    // Per block and lane: E at the last check, the code of the domain the trajectory is in, and
    // |G0|² (padding lanes repeat the last trajectory and are never read out).
    let mut e_prev = vec![[0.0; LANES]; nb];
    let mut e_now = vec![[0.0; LANES]; nb];
    let mut flags = vec![false; nb];
    let mut codes = vec![[0u8; LANES]; nb];
    let mut signs = vec![[[0.0; LANES]; 3]; nb];
    let mut norm0_sq = vec![[0.0; LANES]; nb];
    let norm0: Vec<f64> = g0
        .iter()
        .map(|g| (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt())
        .collect();
    for (b, blk) in blocks.iter().enumerate() {
        for i in 0..LANES {
            let (g1, g2, g3) = (blk[0][i], blk[1][i], blk[2][i]);
            let (e, d) = classify(g1, g3, &s0);
            e_prev[b][i] = e;
            codes[b][i] = code_of(d);
            set_signs(&mut signs[b], i, codes[b][i]);
            norm0_sq[b][i] = g1 * g1 + g2 * g2 + g3 * g3;
        }
    }
    let mut outcomes: Vec<Outcome> = (0..n)
        .map(|j| Outcome {
            final_domain: domain_of(codes[j / LANES][j % LANES]),
            first_t: None,
            first_into: None,
            last_t: None,
            transitions: 0,
            failure: None,
        })
        .collect();
    let mut checks = 0usize;
    for k in 0..n_steps {
        let t0 = h * k as f64;
        let t1 = if k + 1 == n_steps {
            t_end
        } else {
            h * (k + 1) as f64
        };
        let sm = stage(lv, t0 + 0.5 * h);
        let s1 = stage(lv, t1);
        step_dispatch(blocks, t1 - t0, &s0, &sm, &s1);
        s0 = s1;
        if (k + 1) % TICK_STEPS == 0 {
            tick();
        }
        if (k + 1) % check_every == 0 || k + 1 == n_steps {
            checks += 1;
            let guard = checks.is_multiple_of(GUARD_EVERY) || k + 1 == n_steps;
            if guard {
                check_dispatch::<true>(blocks, &s1, &signs, &norm0_sq, &mut e_now, &mut flags);
            } else {
                check_dispatch::<false>(blocks, &s1, &signs, &norm0_sq, &mut e_now, &mut flags);
            }
            for b in (0..nb).filter(|&b| flags[b]) {
                let blk = &blocks[b];
                for i in 0..LANES {
                    let j = b * LANES + i;
                    let Some(o) = outcomes.get_mut(j) else {
                        continue;
                    };
                    if o.failure.is_some() {
                        continue;
                    }
                    let (g1, g2, g3) = (blk[0][i], blk[1][i], blk[2][i]);
                    let norm = (g1 * g1 + g2 * g2 + g3 * g3).sqrt();
                    if !norm.is_finite() {
                        o.failure = Some("non-finite state");
                        continue;
                    }
                    // Only at the guard's checks, so that a lane's outcome does not depend on
                    // whether another lane of its block was looked at.
                    if guard && (norm - norm0[j]).abs() > NORM_DRIFT_MAX * norm0[j] {
                        o.failure = Some("|G| drifted beyond NORM_DRIFT_MAX");
                        continue;
                    }
                    let e = e_now[b][i];
                    let d = domain_of(lane_code(e, g1, g3));
                    if d != o.final_domain && d.is_some() {
                        let ea = e_prev[b][i];
                        let frac = if ea != e { ea / (ea - e) } else { 1.0 };
                        o.last_t = Some(t_prev + frac.clamp(0.0, 1.0) * (t1 - t_prev));
                        if o.transitions == 0 {
                            o.first_t = o.last_t;
                            o.first_into = d;
                        }
                        o.transitions += 1;
                        o.final_domain = d;
                        codes[b][i] = code_of(d);
                        set_signs(&mut signs[b], i, codes[b][i]);
                    }
                }
            }
            std::mem::swap(&mut e_prev, &mut e_now);
            t_prev = t1;
        }
    }
    outcomes
}

/// The domain's code in a lane: 0 on a separatrix (E = 0), else 1 … 4 for D1 … D4.
fn code_of(d: Option<Domain>) -> u8 {
    match d {
        None => 0,
        Some(Domain::D1) => 1,
        Some(Domain::D2) => 2,
        Some(Domain::D3) => 3,
        Some(Domain::D4) => 4,
    }
}

/// The domain of a code of [`code_of`].
fn domain_of(code: u8) -> Option<Domain> {
    match code {
        1 => Some(Domain::D1),
        2 => Some(Domain::D2),
        3 => Some(Domain::D3),
        4 => Some(Domain::D4),
        _ => None,
    }
}

/// The code of the domain [`classify`] gives for E = `e` and the signs of G1, G3, without a
/// branch (the check's lanes run side by side).
#[inline(always)]
fn lane_code(e: f64, g1: f64, g3: f64) -> u8 {
    let (pos, neg) = (u8::from(e > 0.0), u8::from(e < 0.0));
    pos * (1 + 3 * u8::from(g3 <= 0.0)) + neg * (2 + u8::from(g1 <= 0.0))
}

/// A lane's domain as the check tests it, branch-free: (s_E, w1, w3) such that the lane is
/// still in domain `code` when s_E·E > 0 and w1·G1 + w3·G3 > 0 (D1: E > 0, G3 > 0; D4: E > 0,
/// G3 < 0; D2: E < 0, G1 > 0; D3: E < 0, G1 < 0). On a separatrix (code 0) all three are 0, so
/// the test fails and the lane gets the exact look at every check until it leaves.
fn set_signs(signs: &mut [[f64; LANES]; 3], i: usize, code: u8) {
    let (se, w1, w3) = match code {
        1 => (1.0, 0.0, 1.0),
        4 => (1.0, 0.0, -1.0),
        2 => (-1.0, 1.0, 0.0),
        3 => (-1.0, -1.0, 0.0),
        _ => (0.0, 0.0, 0.0),
    };
    signs[0][i] = se;
    signs[1][i] = w1;
    signs[2][i] = w3;
}

/// The cheap part of a check, over every block: E of every lane into `e` (as [`classify`]
/// computes it) and per block whether one of its lanes needs the exact look: a lane not
/// strictly inside the domain its `signs` describe ([`set_signs`]; a superset of a change of
/// domain, and E = 0 or G1, G3 = 0 are looked at too), or, with `GUARD`, |G|² moved from |G0|²
/// by more than [`NORM_DRIFT_MAX`]·|G0|² (a superset of the guard's own test,
/// |ΔG| > NORM_DRIFT_MAX·|G0|, which the exact look makes at the same checks), or a state that
/// is not finite (every comparison with a NaN
/// fails). The exact look then decides every lane of a flagged block as before, so the
/// outcomes are those of a look at every lane.
#[inline(always)]
fn check_blocks(
    blocks: &[[[f64; LANES]; 3]],
    s: &Stage,
    signs: &[[[f64; LANES]; 3]],
    norm0_sq: &[[f64; LANES]],
    e: &mut [[f64; LANES]],
    flags: &mut [bool],
    block: impl Fn(
        &[[f64; LANES]; 3],
        f64,
        f64,
        &[[f64; LANES]; 3],
        &[f64; LANES],
        &mut [f64; LANES],
    ) -> bool,
) {
    let (ca, cc) = (s.inv[0] - s.inv[1], s.inv[2] - s.inv[1]);
    for (b, g) in blocks.iter().enumerate() {
        flags[b] = !block(g, ca, cc, &signs[b], &norm0_sq[b], &mut e[b]);
    }
}

/// One block of [`check_blocks`]: whether every lane is strictly inside its domain (and, with
/// `GUARD`, within the |G| drift). No lane's test branches: the lanes' failures are collected
/// as 0/1 bytes and reduced once, so the block stays in vector registers (a `bool` folded lane
/// by lane made the compiler vectorise across blocks instead, with gathers).
#[inline(always)]
fn check_block<const GUARD: bool>(
    g: &[[f64; LANES]; 3],
    ca: f64,
    cc: f64,
    sg: &[[f64; LANES]; 3],
    norm0_sq: &[f64; LANES],
    e: &mut [f64; LANES],
) -> bool {
    let mut out = [0u8; LANES];
    for i in 0..LANES {
        let (g1, g3) = (g[0][i], g[2][i]);
        let ei = g1 * g1 * ca + g3 * g3 * cc;
        e[i] = ei;
        let x = g1 * sg[1][i] + g3 * sg[2][i];
        // Without the guard a NaN state still fails both sign tests.
        let kept = !GUARD || {
            let n2 = g1 * g1 + g[1][i] * g[1][i] + g3 * g3;
            (n2 - norm0_sq[i]).abs() <= NORM_DRIFT_MAX * norm0_sq[i]
        };
        out[i] = u8::from(!((ei * sg[0][i] > 0.0) & (x > 0.0) & kept));
    }
    out.iter().fold(0, |a, &x| a | x) == 0
}

/// [`check_block`] compiled for AVX2 (the same operations, no fused multiply-add: the same
/// bits), one block per call: inlined into a loop over blocks, the compiler vectorises across
/// blocks with gathers, which costs more than the call.
///
/// # Safety
/// The CPU must support AVX2 (checked by the caller).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
unsafe fn check_block_avx2<const GUARD: bool>(
    g: &[[f64; LANES]; 3],
    ca: f64,
    cc: f64,
    sg: &[[f64; LANES]; 3],
    norm0_sq: &[f64; LANES],
    e: &mut [f64; LANES],
) -> bool {
    check_block::<GUARD>(g, ca, cc, sg, norm0_sq, e)
}

fn check_dispatch<const GUARD: bool>(
    blocks: &[[[f64; LANES]; 3]],
    s: &Stage,
    signs: &[[[f64; LANES]; 3]],
    norm0_sq: &[[f64; LANES]],
    e: &mut [[f64; LANES]],
    flags: &mut [bool],
) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: AVX2 was detected at run time.
            let block = |g: &_, ca, cc, sg: &_, n: &_, e: &mut _| unsafe {
                check_block_avx2::<GUARD>(g, ca, cc, sg, n, e)
            };
            check_blocks(blocks, s, signs, norm0_sq, e, flags, block);
            return;
        }
    }
    check_blocks(blocks, s, signs, norm0_sq, e, flags, check_block::<GUARD>)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reduced::SlowTable;
    use crate::rigid_body::Moments;

    fn rigid() -> Liouville {
        Liouville {
            eps: 1e-3,
            table: SlowTable::constant(
                Moments {
                    a: 1.82,
                    b: 1.3335,
                    c: 1.02,
                },
                nalgebra::Vector3::zeros(),
            ),
        }
    }

    /// Lanes never interact: one trajectory gives the same bits alone, in a batch of others, at
    /// any position, and through the scalar path.
    #[test]
    fn batched_lanes_are_independent_and_match_the_scalar_path() {
        let lv = rigid();
        let g0: Vec<[f64; 3]> = (0..37)
            .map(|i| {
                let a = 0.1 * i as f64;
                let v = [a.cos() * 0.3, -0.9, a.sin() * 0.3 + 0.1];
                let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                [v[0] / n, v[1] / n, v[2] / n]
            })
            .collect();
        let all = integrate(&lv, &g0, 50.0, 0.02).unwrap();
        for j in [0, 5, 36] {
            let one = integrate(&lv, &g0[j..j + 1], 50.0, 0.02).unwrap();
            assert_eq!(one[0], all[j]);
        }
        // Scalar path: the generic kernel on one block.
        let mut blk = [[[0.0; LANES]; 3]];
        for i in 0..LANES {
            for a in 0..3 {
                blk[0][a][i] = g0[i][a];
            }
        }
        let mut vec_blk = blk;
        let (s0, sm, s1) = (stage(&lv, 0.0), stage(&lv, 0.01), stage(&lv, 0.02));
        step_blocks(&mut blk, 0.02, &s0, &sm, &s1);
        step_dispatch(&mut vec_blk, 0.02, &s0, &sm, &s1);
        assert_eq!(blk, vec_blk);
        // The check: the portable and the dispatched path give the same E and flags, E is
        // classify's, and a block is flagged exactly when one of its lanes is outside the
        // domain its signs describe (each lane's state copied into a block of its own, tested
        // against each of the four domains; norms as at the start, so only the domain decides).
        let mut norm0_sq = [[0.0; LANES]];
        for i in 0..LANES {
            norm0_sq[0][i] = (0..3).map(|a| blk[0][a][i] * blk[0][a][i]).sum();
        }
        let all_d1 = {
            let mut sg = [[[0.0; LANES]; 3]];
            for i in 0..LANES {
                set_signs(&mut sg[0], i, code_of(Some(Domain::D1)));
            }
            sg
        };
        let (mut e1, mut f1) = ([[0.0; LANES]], [false]);
        let (mut e2, mut f2) = ([[0.0; LANES]], [false]);
        check_blocks(
            &blk,
            &s1,
            &all_d1,
            &norm0_sq,
            &mut e1,
            &mut f1,
            check_block::<true>,
        );
        check_dispatch::<true>(&blk, &s1, &all_d1, &norm0_sq, &mut e2, &mut f2);
        assert_eq!((e1, f1), (e2, f2));
        let mut seen = [false; 5];
        for i in 0..LANES {
            let (e, d) = classify(blk[0][0][i], blk[0][2][i], &s1);
            assert_eq!(e1[0][i], e);
            assert_eq!(lane_code(e, blk[0][0][i], blk[0][2][i]), code_of(d));
            seen[usize::from(code_of(d))] = true;
            let mut one = [[[0.0; LANES]; 3]];
            for a in 0..3 {
                one[0][a] = [blk[0][a][i]; LANES];
            }
            let n0 = [[norm0_sq[0][i]; LANES]];
            for code in 1..=4u8 {
                let mut sg = [[[0.0; LANES]; 3]];
                for k in 0..LANES {
                    set_signs(&mut sg[0], k, code);
                }
                let (mut e, mut f) = ([[0.0; LANES]], [false]);
                check_dispatch::<true>(&one, &s1, &sg, &n0, &mut e, &mut f);
                assert_eq!(f[0], code_of(d) != code, "lane {i}, domain code {code}");
            }
            // A drifted |G| is flagged in its own domain.
            let drifted = [[norm0_sq[0][i] * (1.0 + 3.0 * NORM_DRIFT_MAX); LANES]];
            let mut sg = [[[0.0; LANES]; 3]];
            for k in 0..LANES {
                set_signs(&mut sg[0], k, code_of(d));
            }
            let (mut e, mut f) = ([[0.0; LANES]], [false]);
            check_dispatch::<true>(&one, &s1, &sg, &drifted, &mut e, &mut f);
            assert!(f[0], "lane {i}: a drifted |G| is not flagged");
            // Between guards the drift is not looked at, but a state that is not finite is.
            check_dispatch::<false>(&one, &s1, &sg, &drifted, &mut e, &mut f);
            assert!(!f[0], "lane {i}: flagged without the guard");
            let mut nan = one;
            nan[0][1][0] = f64::NAN;
            nan[0][0][0] = f64::NAN;
            nan[0][2][0] = f64::NAN;
            check_dispatch::<false>(&nan, &s1, &sg, &n0, &mut e, &mut f);
            assert!(f[0], "lane {i}: a NaN state is not flagged");
        }
        // The starts cover more than one domain, so the test above saw both kinds of answer.
        assert!(seen.iter().filter(|s| **s).count() >= 2, "{seen:?}");
    }
}
