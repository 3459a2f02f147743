//! The `sine` kind: mean + amplitude·sin(2πτ/period + phase) with its exact τ-derivatives.

use super::Sample;
use std::f64::consts::TAU;

/// Value and exact τ-derivatives of mean + amplitude·sin(2πτ/period + phase) at `tau`.
pub(super) fn sine(mean: f64, amplitude: f64, period: f64, phase: f64, tau: f64) -> Sample {
    let omega = TAU / period;
    let (s, c) = (omega * tau + phase).sin_cos();
    Sample {
        value: mean + amplitude * s,
        d1: amplitude * omega * c,
        d2: -amplitude * omega * omega * s,
    }
}
