//! The three ramps (smoothstep, smootherstep, cosine_ramp) from `from` to `to` over
//! [start, end]: one shared evaluation, right-continuous derivatives at the ends.

use super::Sample;
use std::f64::consts::PI;

/// Which polynomial or trigonometric shape a ramp uses.
#[derive(Clone, Copy)]
pub(super) enum RampShape {
    Cubic,
    Quintic,
    Cosine,
}

/// Shared evaluation of the three ramps; right-continuous derivatives at start and end.
pub(super) fn ramp(shape: RampShape, from: f64, to: f64, start: f64, end: f64, tau: f64) -> Sample {
    if tau < start {
        return Sample {
            value: from,
            d1: 0.0,
            d2: 0.0,
        };
    }
    if tau >= end {
        return Sample {
            value: to,
            d1: 0.0,
            d2: 0.0,
        };
    }
    if tau.is_nan() {
        return Sample {
            value: f64::NAN,
            d1: f64::NAN,
            d2: f64::NAN,
        };
    }
    // start ≤ τ < end here, so x ∈ [0, 1] (rounding cannot push it outside).
    let length = end - start;
    let x = (tau - start) / length;
    // (s, ds/dx, d²s/dx²) of the unit shape s: [0, 1] → [0, 1].
    let (s, s1, s2) = match shape {
        RampShape::Cubic => (x * x * (3.0 - 2.0 * x), 6.0 * x * (1.0 - x), 6.0 - 12.0 * x),
        RampShape::Quintic => {
            let y = 1.0 - x;
            (
                x * x * x * (x * (6.0 * x - 15.0) + 10.0),
                30.0 * x * x * y * y,
                60.0 * x * y * (1.0 - 2.0 * x),
            )
        }
        RampShape::Cosine => {
            let (sn, cs) = (PI * x).sin_cos();
            (0.5 * (1.0 - cs), 0.5 * PI * sn, 0.5 * PI * PI * cs)
        }
    };
    let delta = to - from;
    Sample {
        value: from + delta * s,
        d1: delta * s1 / length,
        d2: delta * s2 / (length * length),
    }
}
