//! The `tanh` kind: from + (to − from)(1 + tanh((τ − center)/width))/2 with its exact
//! τ-derivatives, written so that neither tail overflows or cancels.

use super::Sample;

/// Value and exact τ-derivatives of from + (to − from)(1 + tanh((τ − center)/width))/2 at `tau`.
pub(super) fn tanh(from: f64, to: f64, center: f64, width: f64, tau: f64) -> Sample {
    let u = (tau - center) / width;
    // e = exp(−2|u|) ∈ (0, 1]: no overflow and no cancellation for any u.
    let e = (-2.0 * u.abs()).exp();
    // σ = (1 + tanh u)/2 = 1/(1 + exp(−2u)), written so it never cancels.
    let sigma = if u >= 0.0 {
        1.0 / (1.0 + e)
    } else {
        e / (1.0 + e)
    };
    // sech² u = 4e/(1 + e)², accurate where 1 − tanh² would cancel.
    let sech2 = 4.0 * e / ((1.0 + e) * (1.0 + e));
    let delta = to - from;
    Sample {
        value: from + delta * sigma,
        d1: delta * sech2 / (2.0 * width),
        d2: -delta * u.tanh() * sech2 / (width * width),
    }
}
