//! Profiles p(τ) through the public API of `overturn::body::profile`: exact derivatives against
//! finite differences, each kind's closed-form values, splines, TOML parsing and validation.

use approx::assert_relative_eq;
use overturn::body::profile::{
    Profile, ProfileError, Sample, Spline, SplineBoundary, SplineError, C_INF,
};
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

/// Scaling changes only the roundings: the spline's second derivative sums terms ~100× its
/// value (its moments), so a few roundings of those: 1e-13 relative.
const SCALE_TOL: f64 = 1e-13;
/// One closed-form evaluation: a few ulps.
const EXACT_REL: f64 = 1e-15;
/// A few evaluations combined (sums of terms, products): ten ulps or so.
const FEW_ULPS: f64 = 1e-14;
/// tanh tails (exponentials of large arguments) and spline solves: ~1000 ulps.
const TAIL_REL: f64 = 1e-13;
/// A cubic reproduced by a spline through a tridiagonal solve: round-off amplified ~10⁴.
const SOLVE_REL: f64 = 1e-12;
/// Smootherstep d2 just inside its end: d2 ~ 60x(1−x)(1−2x)/L², x within 1e-9 of 1.
const END_D2_REL: f64 = 1e-9;
/// Values 1e-10 or 1e-9 off a breakpoint: first-order changes of d·1e-10 with |d| ≤ 10³.
const OFFSET_TOL: f64 = 1e-7;
/// Continuity of value and d1 across a breakpoint at 1e-10 offset (|d1|, |d2| ≤ 10²).
const CONTINUITY_TOL: f64 = 1e-8;
/// Finite-difference step: for the unit-scale test profiles it balances the O(h²)
/// truncation error against the O(ε/h) rounding error (optimum ≈ ε^(1/3) ≈ 6e-6).
const FD_STEP: f64 = 1e-5;
/// FD tolerance, applied as |fd − exact| ≤ FD_TOL·(1 + |exact|): truncation is
/// h²/6·|f'''| ≤ 1.7e-11·|f'''| with |f'''| ≲ 1e3 in the test profiles (≤ 2e-8), rounding
/// is ≈ ε·|f|/h ≈ 2e-11·|f|; 1e-6 leaves a margin of ≥ 50 while still catching any
/// wrong factor in a derivative formula.
const FD_TOL: f64 = 1e-6;
/// FD samples keep this distance from breakpoints so the stencil never straddles one.
const BREAK_GAP: f64 = 10.0 * FD_STEP;

fn spline(tau: &[f64], value: &[f64], boundary: SplineBoundary) -> Profile {
    Profile::Spline(Spline::new(tau.to_vec(), value.to_vec(), boundary).unwrap())
}

/// One of every kind, with non-trivial parameters, and its breakpoints on [−2, 6].
fn all_kinds() -> Vec<(&'static str, Profile)> {
    vec![
        ("constant", Profile::Constant { value: 2.5 }),
        (
            "linear",
            Profile::Linear {
                value: -1.0,
                rate: 0.75,
            },
        ),
        (
            "smoothstep",
            Profile::Smoothstep {
                from: 1.0,
                to: -2.0,
                start: 0.5,
                end: 2.0,
            },
        ),
        (
            "smootherstep",
            Profile::Smootherstep {
                from: 0.2,
                to: 3.0,
                start: 1.0,
                end: 1.8,
            },
        ),
        (
            "cosine_ramp",
            Profile::CosineRamp {
                from: -0.5,
                to: 1.5,
                start: 0.25,
                end: 3.0,
            },
        ),
        (
            "sine",
            Profile::Sine {
                mean: 0.3,
                amplitude: 1.7,
                period: 1.3,
                phase: 0.4,
            },
        ),
        (
            "tanh",
            Profile::Tanh {
                from: 1.0,
                to: 4.0,
                center: 1.2,
                width: 0.3,
            },
        ),
        (
            "spline_natural",
            spline(
                &[-0.5, 0.3, 1.0, 1.1, 2.5, 4.0],
                &[0.0, 1.0, -0.5, -0.3, 2.0, 1.0],
                SplineBoundary::Natural,
            ),
        ),
        (
            "spline_clamped",
            spline(
                &[0.0, 0.7, 1.5, 3.0],
                &[1.0, 0.2, 0.9, -1.0],
                SplineBoundary::Clamped {
                    start_slope: 2.0,
                    end_slope: -0.5,
                },
            ),
        ),
    ]
}

fn fd_close(fd: f64, exact: f64) -> bool {
    (fd - exact).abs() <= FD_TOL * (1.0 + exact.abs())
}

/// τ grid on [−2, 6] plus points just either side of every breakpoint.
fn fd_points(p: &Profile) -> Vec<f64> {
    let breaks: Vec<f64> = match p {
        // breakpoints() only reports τ ≥ 0; the natural test spline has a knot below.
        Profile::Spline(s) => s.tau()[1..s.tau().len() - 1].to_vec(),
        _ => p.breakpoints(f64::MAX),
    };
    let mut points: Vec<f64> = (0..=800).map(|k| -2.0 + 0.01 * k as f64 + 1e-3).collect();
    for &b in &breaks {
        for off in [2.0 * BREAK_GAP, 1e-3, 0.05] {
            points.push(b - off);
            points.push(b + off);
        }
    }
    points.retain(|t| breaks.iter().all(|b| (t - b).abs() >= BREAK_GAP));
    points
}

#[test]
fn derivatives_match_finite_differences() {
    for (name, p) in all_kinds() {
        let points = fd_points(&p);
        assert!(points.len() > 800, "{name}: only {} points", points.len());
        for tau in points {
            let s = p.sample(tau);
            let (lo, hi) = (p.sample(tau - FD_STEP), p.sample(tau + FD_STEP));
            let fd1 = (hi.value - lo.value) / (2.0 * FD_STEP);
            let fd2 = (hi.d1 - lo.d1) / (2.0 * FD_STEP);
            assert!(
                fd_close(fd1, s.d1),
                "{name} at τ = {tau}: d1 = {}, FD of value = {fd1}",
                s.d1
            );
            assert!(
                fd_close(fd2, s.d2),
                "{name} at τ = {tau}: d2 = {}, FD of d1 = {fd2}",
                s.d2
            );
            assert_eq!(s.value, p.value(tau), "{name}: value() != sample().value");
        }
    }
}

#[test]
fn second_derivative_matches_second_difference_of_value() {
    // Independent of d1: (p(τ+H) − 2p(τ) + p(τ−H))/H², with H = 1e-4 because the
    // rounding error ε|p|/H² needs a larger step (≈ 2e-8·|p|; truncation H²/12·|p''''|).
    const H: f64 = 1e-4;
    const TOL: f64 = 1e-4;
    for (name, p) in all_kinds() {
        for tau in fd_points(&p) {
            let near_break = p
                .breakpoints(f64::MAX)
                .iter()
                .chain(match &p {
                    Profile::Spline(s) => s.tau(),
                    _ => &[],
                })
                .any(|b| (tau - b).abs() < 2.0 * H);
            if near_break {
                continue;
            }
            let fd2 = (p.value(tau + H) - 2.0 * p.value(tau) + p.value(tau - H)) / (H * H);
            let d2 = p.sample(tau).d2;
            assert!(
                (fd2 - d2).abs() <= TOL * (1.0 + d2.abs()),
                "{name} at τ = {tau}: d2 = {d2}, second difference = {fd2}"
            );
        }
    }
}

#[test]
fn constant_and_linear_exact() {
    let c = Profile::Constant { value: 2.5 };
    assert_eq!(
        c.sample(-7.0),
        Sample {
            value: 2.5,
            d1: 0.0,
            d2: 0.0
        }
    );
    let l = Profile::Linear {
        value: -1.0,
        rate: 0.75,
    };
    assert_eq!(
        l.sample(2.0),
        Sample {
            value: 0.5,
            d1: 0.75,
            d2: 0.0
        }
    );
}

#[test]
fn ramps_hit_endpoints_and_midpoint() {
    let (from, to, start, end) = (1.25, -3.5, 0.5, 2.5);
    let ramps = [
        Profile::Smoothstep {
            from,
            to,
            start,
            end,
        },
        Profile::Smootherstep {
            from,
            to,
            start,
            end,
        },
        Profile::CosineRamp {
            from,
            to,
            start,
            end,
        },
    ];
    for p in &ramps {
        assert_eq!(p.value(start), from, "{p:?} at start");
        assert_eq!(p.value(end), to, "{p:?} at end");
        assert_eq!(p.value(start - 1.0), from, "{p:?} before start");
        assert_eq!(p.value(end + 1.0), to, "{p:?} after end");
        assert_eq!(p.value(f64::INFINITY), to);
        assert_eq!(p.value(f64::NEG_INFINITY), from);
        assert_relative_eq!(
            p.value(0.5 * (start + end)),
            0.5 * (from + to),
            max_relative = EXACT_REL
        );
        let mid = p.sample(0.5 * (start + end));
        assert!(mid.d2.abs() < FEW_ULPS, "{p:?}: d2 at midpoint {}", mid.d2);
        // Slopes vanish at both ends (C¹ at least).
        assert_eq!(p.sample(start).d1, 0.0);
        assert_eq!(p.sample(end).d1, 0.0);
        // Monotone between: value stays within [to, from].
        for k in 0..=100 {
            let v = p.value(start + (end - start) * k as f64 / 100.0);
            assert!(
                (to..=from).contains(&v),
                "{p:?}: {v} outside [{to}, {from}]"
            );
        }
    }
    // Peak slopes at the midpoint: 1.5Δ/L, 1.875Δ/L, (π/2)Δ/L.
    let (delta, length) = (to - from, end - start);
    for (p, factor) in ramps.iter().zip([1.5, 1.875, 0.5 * PI]) {
        assert_relative_eq!(
            p.sample(0.5 * (start + end)).d1,
            factor * delta / length,
            max_relative = FEW_ULPS
        );
    }
}

#[test]
fn ramp_breakpoint_derivatives_are_right_limits() {
    let (from, to, start, end) = (0.0, 2.0, 1.0, 3.0);
    let (delta, l2) = (to - from, (end - start) * (end - start));
    let smooth = Profile::Smoothstep {
        from,
        to,
        start,
        end,
    };
    assert_eq!(smooth.sample(start).d2, 6.0 * delta / l2);
    assert_eq!(smooth.sample(end).d2, 0.0);
    // Left limit just before end: −6Δ/L².
    assert_relative_eq!(
        smooth.sample(end - 1e-12).d2,
        -6.0 * delta / l2,
        max_relative = END_D2_REL
    );
    let cosine = Profile::CosineRamp {
        from,
        to,
        start,
        end,
    };
    assert_relative_eq!(
        cosine.sample(start).d2,
        0.5 * PI * PI * delta / l2,
        max_relative = EXACT_REL
    );
    assert_eq!(cosine.sample(end).d2, 0.0);
    let smoother = Profile::Smootherstep {
        from,
        to,
        start,
        end,
    };
    assert_eq!(smoother.sample(start).d2, 0.0);
    assert_eq!(smoother.sample(end).d2, 0.0);
    assert!(smoother.sample(end - 1e-9).d2.abs() < OFFSET_TOL);
}

#[test]
fn sine_exact_values() {
    let p = Profile::Sine {
        mean: 0.5,
        amplitude: 2.0,
        period: 4.0,
        phase: 0.0,
    };
    let s0 = p.sample(0.0);
    assert_eq!(s0.value, 0.5);
    assert_relative_eq!(s0.d1, 2.0 * TAU / 4.0, max_relative = EXACT_REL);
    assert_eq!(s0.d2, 0.0);
    let s1 = p.sample(1.0); // quarter period: peak
    assert_relative_eq!(s1.value, 2.5, max_relative = EXACT_REL);
    assert_relative_eq!(
        s1.d2,
        -2.0 * (TAU / 4.0) * (TAU / 4.0),
        max_relative = EXACT_REL
    );
    let shifted = Profile::Sine {
        mean: 0.0,
        amplitude: 1.0,
        period: 4.0,
        phase: 0.5 * PI,
    };
    assert_relative_eq!(shifted.value(0.0), 1.0, max_relative = EXACT_REL);
}

#[test]
fn tanh_exact_values_and_tails() {
    let p = Profile::Tanh {
        from: 1.0,
        to: 4.0,
        center: 1.2,
        width: 0.3,
    };
    let c = p.sample(1.2);
    assert_eq!(c.value, 2.5);
    assert_eq!(c.d1, 3.0 / (2.0 * 0.3));
    assert_eq!(c.d2, 0.0);
    // Far tails: exact limits, derivatives underflow gracefully to 0 (no NaN).
    assert_eq!(
        p.sample(1e6),
        Sample {
            value: 4.0,
            d1: 0.0,
            d2: 0.0
        }
    );
    assert_eq!(p.sample(-1e6).value, 1.0);
    assert_eq!(p.sample(-1e6).d1, 0.0);
    // Moderately far tail: sech² keeps full relative accuracy where 1 − tanh² = 0.
    let u: f64 = 25.0;
    let far = p.sample(1.2 + u * 0.3);
    let sech2 = 4.0 * (-2.0 * u).exp(); // (1 + e)² = 1 to double precision
    assert_relative_eq!(far.d1, 3.0 * sech2 / 0.6, max_relative = TAIL_REL);
    assert!(1.0 - u.tanh().powi(2) == 0.0 && far.d1 > 0.0);
    let far_left = p.sample(1.2 - u * 0.3);
    assert_relative_eq!(far_left.d1, far.d1, max_relative = TAIL_REL);
    assert_relative_eq!(far_left.d2, -far.d2, max_relative = TAIL_REL);
    assert!(far.d2 < 0.0);
}

#[test]
fn spline_interpolates_knots() {
    for (name, p) in all_kinds() {
        let Profile::Spline(s) = &p else { continue };
        for (&t, &y) in s.tau().iter().zip(s.values()) {
            let v = p.value(t);
            assert!(
                (v - y).abs() <= FEW_ULPS * y.abs().max(f64::MIN_POSITIVE),
                "{name}: p({t}) = {v}, knot value {y}"
            );
        }
    }
}

#[test]
fn spline_is_c2_at_interior_knots() {
    for (name, p) in all_kinds() {
        let Profile::Spline(s) = &p else { continue };
        for &t in &s.tau()[1..s.tau().len() - 1] {
            let (left, right) = (p.sample(t - 1e-10), p.sample(t));
            assert_relative_eq!(left.value, right.value, epsilon = CONTINUITY_TOL);
            assert_relative_eq!(left.d1, right.d1, epsilon = CONTINUITY_TOL);
            assert!(
                (left.d2 - right.d2).abs() < OFFSET_TOL,
                "{name} d2 jump at {t}"
            );
        }
    }
}

#[test]
fn clamped_spline_reproduces_cubic() {
    let f = |t: f64| 1.0 - 2.0 * t + 0.5 * t * t + 0.3 * t * t * t;
    let df = |t: f64| -2.0 + t + 0.9 * t * t;
    let d2f = |t: f64| 1.0 + 1.8 * t;
    let tau = [-0.3, 0.4, 0.5, 1.7, 2.0, 3.1];
    let value: Vec<f64> = tau.iter().map(|&t| f(t)).collect();
    let p = spline(
        &tau,
        &value,
        SplineBoundary::Clamped {
            start_slope: df(tau[0]),
            end_slope: df(tau[5]),
        },
    );
    // Includes extrapolation on both sides: the end pieces are the cubic itself.
    for k in 0..=100 {
        let t = -1.0 + 5.0 * k as f64 / 100.0;
        let s = p.sample(t);
        assert_relative_eq!(s.value, f(t), epsilon = SOLVE_REL, max_relative = SOLVE_REL);
        assert_relative_eq!(s.d1, df(t), epsilon = SOLVE_REL, max_relative = SOLVE_REL);
        assert_relative_eq!(s.d2, d2f(t), epsilon = SOLVE_REL, max_relative = SOLVE_REL);
    }
}

#[test]
fn not_a_knot_spline_reproduces_cubics_and_parabolas() {
    let f = |t: f64| 1.0 - 2.0 * t + 0.5 * t * t + 0.3 * t * t * t;
    let df = |t: f64| -2.0 + t + 0.9 * t * t;
    let d2f = |t: f64| 1.0 + 1.8 * t;
    // Uneven pieces (the reduced system's end rows differ from the interior ones), 4 to 6 knots.
    for tau in [
        &[-0.3, 0.4, 0.5, 1.7, 2.0, 3.1][..],
        &[0.0, 0.2, 1.1, 1.3, 2.9][..],
        &[0.0, 1.0, 1.5, 3.0][..],
    ] {
        let value: Vec<f64> = tau.iter().map(|&t| f(t)).collect();
        let p = spline(tau, &value, SplineBoundary::NotAKnot);
        for k in 0..=100 {
            let t = -1.0 + 5.0 * k as f64 / 100.0;
            let s = p.sample(t);
            assert_relative_eq!(s.value, f(t), epsilon = SOLVE_REL, max_relative = SOLVE_REL);
            assert_relative_eq!(s.d1, df(t), epsilon = SOLVE_REL, max_relative = SOLVE_REL);
            assert_relative_eq!(s.d2, d2f(t), epsilon = SOLVE_REL, max_relative = SOLVE_REL);
        }
    }
    // Three knots: the parabola through them.
    let g = |t: f64| 0.7 - t + 2.0 * t * t;
    let p = spline(
        &[0.0, 0.3, 1.0],
        &[g(0.0), g(0.3), g(1.0)],
        SplineBoundary::NotAKnot,
    );
    for t in [-0.5, 0.1, 0.65, 1.4] {
        let s = p.sample(t);
        assert_relative_eq!(s.value, g(t), epsilon = SOLVE_REL, max_relative = SOLVE_REL);
        assert_relative_eq!(s.d1, -1.0 + 4.0 * t, epsilon = SOLVE_REL);
        assert_relative_eq!(s.d2, 4.0, epsilon = SOLVE_REL, max_relative = SOLVE_REL);
    }
}

/// Interpolating sin on n equal pieces of [0, 1]: the not-a-knot error at the ends falls as
/// h⁴ (ratio 16 per halving), the natural spline's as h² there (its p'' = 0 is wrong where
/// sin'' is not).
#[test]
fn not_a_knot_spline_is_fourth_order_up_to_the_ends() {
    let err = |n: usize, boundary: SplineBoundary| {
        let tau: Vec<f64> = (0..=n).map(|i| 1.0 + i as f64 / n as f64).collect();
        let value: Vec<f64> = tau.iter().map(|t| t.sin()).collect();
        let p = spline(&tau, &value, boundary);
        (0..=400)
            .map(|k| 1.0 + k as f64 / 400.0)
            .map(|t| (p.sample(t).value - t.sin()).abs())
            .fold(0.0, f64::max)
    };
    let ratio = |b: SplineBoundary| err(16, b) / err(32, b);
    let (nak, nat) = (
        ratio(SplineBoundary::NotAKnot),
        ratio(SplineBoundary::Natural),
    );
    // h⁴: 16 per halving (asymptotically; 13 leaves room for the pre-asymptotic constant).
    assert!(nak > 13.0 && nak < 19.0, "not-a-knot ratio {nak}");
    // h²: 4 per halving.
    assert!(nat > 3.0 && nat < 5.5, "natural ratio {nat}");
    assert!(err(32, SplineBoundary::NotAKnot) < 1e-7);
}

#[test]
fn natural_spline_reproduces_linear_and_has_zero_end_curvature() {
    let tau = [0.0, 0.5, 0.6, 2.0, 3.5];
    let value: Vec<f64> = tau.iter().map(|&t| 0.25 - 1.5 * t).collect();
    let p = spline(&tau, &value, SplineBoundary::Natural);
    for k in 0..=100 {
        let t = -1.0 + 5.5 * k as f64 / 100.0;
        let s = p.sample(t);
        assert_relative_eq!(s.value, 0.25 - 1.5 * t, epsilon = TAIL_REL);
        assert_relative_eq!(s.d1, -1.5, epsilon = TAIL_REL);
        assert!(s.d2.abs() <= SOLVE_REL, "d2 = {} at {t}", s.d2);
    }
    let (_, curved) = all_kinds().swap_remove(7);
    let Profile::Spline(s) = &curved else {
        panic!("not a spline")
    };
    let (first, last) = (s.tau()[0], s.tau()[s.tau().len() - 1]);
    assert_eq!(curved.sample(first).d2, 0.0);
    assert_eq!(curved.sample(last).d2, 0.0);
    assert_eq!(s.moments()[0], 0.0);
    // An interior moment is genuinely non-zero for this data.
    assert!(s.moments()[2].abs() > 1.0, "moments {:?}", s.moments());
}

#[test]
fn two_knot_splines() {
    let natural = spline(&[0.0, 2.0], &[1.0, 5.0], SplineBoundary::Natural);
    assert_eq!(natural.sample(1.0).value, 3.0);
    assert_eq!(natural.sample(1.0).d1, 2.0);
    assert_eq!(natural.smoothness(), C_INF);
    assert!(natural.breakpoints(2.0).is_empty());
    // Clamped with zero end slopes through (0,0), (1,1) is the smoothstep 3τ² − 2τ³.
    let clamped = spline(
        &[0.0, 1.0],
        &[0.0, 1.0],
        SplineBoundary::Clamped {
            start_slope: 0.0,
            end_slope: 0.0,
        },
    );
    let step = Profile::Smoothstep {
        from: 0.0,
        to: 1.0,
        start: 0.0,
        end: 1.0,
    };
    for t in [0.1, 0.37, 0.5, 0.9] {
        let (a, b) = (clamped.sample(t), step.sample(t));
        assert_relative_eq!(a.value, b.value, max_relative = FEW_ULPS);
        assert_relative_eq!(a.d1, b.d1, max_relative = FEW_ULPS);
        assert_relative_eq!(a.d2, b.d2, epsilon = FEW_ULPS, max_relative = FEW_ULPS);
    }
}

#[test]
fn sample_never_panics_on_odd_input() {
    for (name, p) in all_kinds() {
        let s = p.sample(f64::NAN);
        let constant = matches!(p, Profile::Constant { .. });
        assert_eq!(s.value.is_nan(), !constant, "{name}: value at NaN");
    }
}

#[test]
fn smoothness_and_breakpoints() {
    let kinds = all_kinds();
    let classes: Vec<u8> = kinds.iter().map(|(_, p)| p.smoothness()).collect();
    assert_eq!(classes, vec![C_INF, C_INF, 1, 2, 1, C_INF, C_INF, 2, 2]);
    let breaks: Vec<Vec<f64>> = kinds.iter().map(|(_, p)| p.breakpoints(2.6)).collect();
    let empty: Vec<f64> = Vec::new();
    assert_eq!(
        breaks,
        vec![
            empty.clone(),
            empty.clone(),
            vec![0.5, 2.0],
            vec![1.0, 1.8],
            vec![0.25], // end = 3.0 is past the horizon
            empty.clone(),
            empty.clone(),
            vec![0.3, 1.0, 1.1, 2.5], // −0.5 and 4.0 are end knots
            vec![0.7, 1.5],
        ]
    );
    // A ramp degenerate at one point and boundary inclusion.
    let p = Profile::Smoothstep {
        from: 0.0,
        to: 1.0,
        start: 0.0,
        end: 2.6,
    };
    assert_eq!(p.breakpoints(2.6), vec![0.0, 2.6]);
    assert_eq!(p.breakpoints(f64::NAN), empty);
}

#[derive(Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct Wrapper {
    p: Profile,
}

fn parse(text: &str) -> Result<Profile, String> {
    toml::from_str::<Wrapper>(text)
        .map(|w| w.p)
        .map_err(|e| e.to_string())
}

#[test]
fn every_kind_parses_from_toml() {
    let cases = [
        (
            r#"p = { kind = "constant", value = 2.5 }"#,
            Profile::Constant { value: 2.5 },
        ),
        (
            r#"p = { kind = "linear", value = -1, rate = 0.75 }"#,
            Profile::Linear {
                value: -1.0,
                rate: 0.75,
            },
        ),
        (
            "[p]\nkind = \"smoothstep\"\nfrom = 1.0\nto = -2.0\nstart = 0.5\nend = 2\n",
            Profile::Smoothstep {
                from: 1.0,
                to: -2.0,
                start: 0.5,
                end: 2.0,
            },
        ),
        (
            r#"p = { kind = "smootherstep", from = 0.2, to = 3.0, start = 1.0, end = 1.8 }"#,
            Profile::Smootherstep {
                from: 0.2,
                to: 3.0,
                start: 1.0,
                end: 1.8,
            },
        ),
        (
            r#"p = { kind = "cosine_ramp", from = -0.5, to = 1.5, start = 0.25, end = 3.0 }"#,
            Profile::CosineRamp {
                from: -0.5,
                to: 1.5,
                start: 0.25,
                end: 3.0,
            },
        ),
        (
            r#"p = { kind = "sine", mean = 0.3, amplitude = 1.7, period = 1.3, phase = 0.4 }"#,
            Profile::Sine {
                mean: 0.3,
                amplitude: 1.7,
                period: 1.3,
                phase: 0.4,
            },
        ),
        (
            r#"p = { kind = "sine", amplitude = 1.7, period = 1.3 }"#,
            Profile::Sine {
                mean: 0.0,
                amplitude: 1.7,
                period: 1.3,
                phase: 0.0,
            },
        ),
        (
            r#"p = { kind = "tanh", from = 1.0, to = 4.0, center = 1.2, width = 0.3 }"#,
            Profile::Tanh {
                from: 1.0,
                to: 4.0,
                center: 1.2,
                width: 0.3,
            },
        ),
        (
            r#"p = { kind = "spline", tau = [0, 1, 2.5], value = [0.0, 1.0, -1.0] }"#,
            spline(&[0.0, 1.0, 2.5], &[0.0, 1.0, -1.0], SplineBoundary::Natural),
        ),
        (
            r#"p = { kind = "spline", tau = [0, 1, 2.5], value = [0.0, 1.0, -1.0], boundary = { kind = "natural" } }"#,
            spline(&[0.0, 1.0, 2.5], &[0.0, 1.0, -1.0], SplineBoundary::Natural),
        ),
        (
            "[p]\nkind = \"spline\"\ntau = [0, 1, 2.5]\nvalue = [0.0, 1.0, -1.0]\n\
             [p.boundary]\nkind = \"clamped\"\nstart_slope = 0.5\nend_slope = -2\n",
            spline(
                &[0.0, 1.0, 2.5],
                &[0.0, 1.0, -1.0],
                SplineBoundary::Clamped {
                    start_slope: 0.5,
                    end_slope: -2.0,
                },
            ),
        ),
    ];
    for (text, expected) in cases {
        assert_eq!(parse(text), Ok(expected), "parsing {text}");
    }
}

#[test]
fn toml_round_trip() {
    for (name, p) in all_kinds() {
        let w = Wrapper { p };
        let text = toml::to_string(&w).unwrap();
        let back: Wrapper = toml::from_str(&text).unwrap();
        assert_eq!(back, w, "{name} round trip via\n{text}");
    }
}

#[test]
fn unknown_fields_are_rejected() {
    let cases = [
        (
            r#"p = { kind = "linear", value = 1.0, rate = 2.0, slope = 3.0 }"#,
            "slope",
        ),
        (
            r#"p = { kind = "smoothstep", from = 0, to = 1, start = 0, end = 1, duration = 1 }"#,
            "duration",
        ),
        (
            r#"p = { kind = "sine", amplitude = 1, period = 1, frequency = 2 }"#,
            "frequency",
        ),
        (
            r#"p = { kind = "spline", tau = [0, 1], value = [0, 1], values = [0, 1] }"#,
            "values",
        ),
        (
            r#"p = { kind = "spline", tau = [0, 1], value = [0, 1], boundary = { kind = "natural", start_slope = 1 } }"#,
            "start_slope",
        ),
        (
            r#"p = { kind = "spline", tau = [0, 1], value = [0, 1], boundary = { kind = "clamped", start_slope = 1, end_slope = 0, slope = 2 } }"#,
            "slope",
        ),
    ];
    for (text, field) in cases {
        let err = parse(text).unwrap_err();
        assert!(
            err.contains(&format!("unknown field `{field}`")),
            "{text}\n  gave: {err}"
        );
    }
}

#[test]
fn unknown_kind_and_missing_fields_are_rejected() {
    let err = parse(r#"p = { kind = "parabola", value = 1.0 }"#).unwrap_err();
    assert!(err.contains("unknown variant `parabola`"), "{err}");
    let err = parse(
        r#"p = { kind = "spline", tau = [0, 1], value = [0, 1], boundary = { kind = "periodic" } }"#,
    )
    .unwrap_err();
    assert!(err.contains("unknown variant `periodic`"), "{err}");
    let err = parse(r#"p = { kind = "tanh", from = 0, to = 1, center = 0 }"#).unwrap_err();
    assert!(err.contains("missing field `width`"), "{err}");
    let err = parse(r#"p = { value = 1.0 }"#).unwrap_err();
    assert!(err.contains("missing field `kind`"), "{err}");
}

#[test]
fn bad_splines_are_rejected_at_deserialisation() {
    let cases = [
        (
            r#"p = { kind = "spline", tau = [0], value = [1] }"#,
            "at least 2 knots, but tau has 1",
        ),
        (
            r#"p = { kind = "spline", tau = [0, 1, 2], value = [1, 2] }"#,
            "tau has 3 entries but value has 2",
        ),
        (
            r#"p = { kind = "spline", tau = [0, 1, 1, 2], value = [1, 2, 3, 4] }"#,
            "tau[2] = 1 is not greater than the previous knot 1",
        ),
        (
            r#"p = { kind = "spline", tau = [0, 1, nan], value = [1, 2, 3] }"#,
            "tau[2] = NaN is not finite",
        ),
        (
            r#"p = { kind = "spline", tau = [0, 1], value = [1, inf] }"#,
            "value[1] = inf is not finite",
        ),
        (
            r#"p = { kind = "spline", tau = [0, 1], value = [1, 2], boundary = { kind = "clamped", start_slope = 0, end_slope = -inf } }"#,
            "boundary.end_slope = -inf is not finite",
        ),
    ];
    for (text, message) in cases {
        let err = parse(text).unwrap_err();
        assert!(err.contains(message), "{text}\n  gave: {err}");
    }
}

#[test]
fn spline_new_reports_each_problem() {
    let b = SplineBoundary::Natural;
    assert_eq!(
        Spline::new(vec![], vec![], b),
        Err(SplineError::TooFewKnots { count: 0 })
    );
    assert_eq!(
        Spline::new(vec![0.0, 1.0], vec![0.0], b),
        Err(SplineError::LengthMismatch {
            tau_len: 2,
            value_len: 1
        })
    );
    assert_eq!(
        Spline::new(vec![0.0, 2.0, 1.0], vec![0.0; 3], b),
        Err(SplineError::NotIncreasing {
            index: 2,
            previous: 2.0,
            current: 1.0
        })
    );
    assert_eq!(
        Spline::new(vec![0.0, f64::INFINITY], vec![0.0; 2], b),
        Err(SplineError::NonFiniteKnot {
            what: "tau",
            index: 1,
            value: f64::INFINITY
        })
    );
    let clamped = SplineBoundary::Clamped {
        start_slope: f64::NEG_INFINITY,
        end_slope: 0.0,
    };
    assert_eq!(
        Spline::new(vec![0.0, 1.0], vec![0.0; 2], clamped),
        Err(SplineError::NonFiniteSlope {
            what: "start_slope",
            value: f64::NEG_INFINITY
        })
    );
    let err = SplineError::TooFewKnots { count: 1 }.at("rotor.speed");
    assert_eq!(
        err,
        ProfileError::Spline {
            field: "rotor.speed".into(),
            source: SplineError::TooFewKnots { count: 1 }
        }
    );
    assert_eq!(
        err.to_string(),
        "rotor.speed: spline needs at least 2 knots, but tau has 1"
    );
}

#[test]
fn validate_accepts_good_profiles() {
    for (name, p) in all_kinds() {
        let horizon = match &p {
            Profile::Spline(s) => s.tau()[s.tau().len() - 1],
            _ => 10.0,
        };
        assert_eq!(p.validate(name, horizon), Ok(()), "{name}");
    }
}

#[test]
fn validate_rejects_non_finite_parameters() {
    const F: &str = "point_mass[0].path.s";
    let nan = f64::NAN;
    let ramp = |from, to, start, end| Profile::CosineRamp {
        from,
        to,
        start,
        end,
    };
    // NaN != NaN, so non-finite cases are compared field by field.
    let non_finite = |p: Profile, what: &str| match p.validate(F, 1.0) {
        Err(ProfileError::NonFinite {
            field,
            what: w,
            value,
        }) => {
            assert_eq!((field.as_str(), w), (F, what));
            assert!(!value.is_finite());
        }
        other => panic!("{p:?}: expected NonFinite {what}, got {other:?}"),
    };
    non_finite(Profile::Constant { value: nan }, "value");
    non_finite(
        Profile::Linear {
            value: 0.0,
            rate: f64::INFINITY,
        },
        "rate",
    );
    non_finite(ramp(nan, 1.0, 0.0, 1.0), "from");
    non_finite(ramp(0.0, nan, 0.0, 1.0), "to");
    non_finite(ramp(0.0, 1.0, f64::NEG_INFINITY, 1.0), "start");
    non_finite(
        Profile::Smoothstep {
            from: 0.0,
            to: 1.0,
            start: 0.0,
            end: nan,
        },
        "end",
    );
    non_finite(
        Profile::Sine {
            mean: 0.0,
            amplitude: 1.0,
            period: 1.0,
            phase: nan,
        },
        "phase",
    );
    non_finite(
        Profile::Tanh {
            from: 0.0,
            to: 1.0,
            center: 0.0,
            width: f64::INFINITY,
        },
        "width",
    );
}

/// A ramp that does not rise in τ, and a period or width that is not positive.
#[test]
fn validate_rejects_empty_ramps_and_non_positive_scales() {
    const F: &str = "point_mass[0].path.s";
    let ramp = |from, to, start, end| Profile::CosineRamp {
        from,
        to,
        start,
        end,
    };
    for p in [
        ramp(0.0, 1.0, 2.0, 2.0),
        Profile::Smootherstep {
            from: 0.0,
            to: 1.0,
            start: 2.0,
            end: 1.0,
        },
    ] {
        let err = p.validate(F, 1.0).unwrap_err();
        let (start, end) = match p {
            Profile::CosineRamp { start, end, .. } | Profile::Smootherstep { start, end, .. } => {
                (start, end)
            }
            _ => unreachable!(),
        };
        assert_eq!(
            err,
            ProfileError::EmptyRamp {
                field: F.into(),
                start,
                end
            }
        );
    }
    let err = Profile::Sine {
        mean: 0.0,
        amplitude: 1.0,
        period: 0.0,
        phase: 0.0,
    }
    .validate(F, 1.0)
    .unwrap_err();
    assert_eq!(
        err,
        ProfileError::NonPositive {
            field: F.into(),
            what: "period",
            value: 0.0
        }
    );
    let err = Profile::Tanh {
        from: 0.0,
        to: 1.0,
        center: 0.0,
        width: -0.1,
    }
    .validate(F, 1.0)
    .unwrap_err();
    assert_eq!(
        err,
        ProfileError::NonPositive {
            field: F.into(),
            what: "width",
            value: -0.1
        }
    );
}

/// A spline that does not cover [0, horizon], and a horizon that is not a length of time.
#[test]
fn validate_rejects_uncovered_splines_and_bad_horizons() {
    const F: &str = "point_mass[0].path.s";
    let nan = f64::NAN;
    let s = spline(&[0.1, 1.0, 2.0], &[0.0; 3], SplineBoundary::Natural);
    assert_eq!(
        s.validate(F, 2.0),
        Err(ProfileError::SplineNotCovering {
            field: F.into(),
            first: 0.1,
            last: 2.0,
            horizon: 2.0
        })
    );
    let s = spline(&[0.0, 1.0, 2.0], &[0.0; 3], SplineBoundary::Natural);
    assert_eq!(s.validate(F, 2.0), Ok(()));
    assert_eq!(
        s.validate(F, 2.5),
        Err(ProfileError::SplineNotCovering {
            field: F.into(),
            first: 0.0,
            last: 2.0,
            horizon: 2.5
        })
    );

    let c = Profile::Constant { value: 1.0 };
    assert_eq!(
        c.validate(F, -1.0),
        Err(ProfileError::InvalidHorizon {
            field: F.into(),
            horizon: -1.0
        })
    );
    assert!(matches!(
        c.validate(F, nan),
        Err(ProfileError::InvalidHorizon { ref field, horizon }) if field == F && horizon.is_nan()
    ));
}

#[test]
fn error_messages_name_field_parameter_and_value() {
    const F: &str = "rotor[1].speed";
    let cases = [
        (
            Profile::Linear {
                value: 0.0,
                rate: f64::INFINITY,
            }
            .validate(F, 1.0),
            "rotor[1].speed: rate = inf is not finite",
        ),
        (
            Profile::Smoothstep {
                from: 0.0,
                to: 1.0,
                start: 1.5,
                end: 0.5,
            }
            .validate(F, 1.0),
            "rotor[1].speed: ramp end = 0.5 must be greater than start = 1.5",
        ),
        (
            Profile::Sine {
                mean: 0.0,
                amplitude: 1.0,
                period: -2.0,
                phase: 0.0,
            }
            .validate(F, 1.0),
            "rotor[1].speed: period = -2 must be positive",
        ),
        (
            spline(&[0.0, 1.0], &[0.0; 2], SplineBoundary::Natural).validate(F, 3.0),
            "rotor[1].speed: spline knots span [0, 1], which does not cover [0, horizon = 3]",
        ),
        (
            Profile::Constant { value: 0.0 }.validate(F, -2.0),
            "rotor[1].speed: horizon = -2 must be finite and non-negative",
        ),
    ];
    for (result, message) in cases {
        assert_eq!(result.unwrap_err().to_string(), message);
    }
}

#[test]
fn scaled_profiles_are_k_times_the_profile_with_derivatives() {
    let spline = Spline::new(
        vec![0.0, 0.3, 0.7, 1.0],
        vec![1.0, -0.5, 2.0, 0.25],
        SplineBoundary::Clamped {
            start_slope: 0.5,
            end_slope: -1.0,
        },
    )
    .unwrap();
    let profiles = [
        Profile::Constant { value: 1.5 },
        Profile::Linear {
            value: 0.3,
            rate: -2.0,
        },
        Profile::Smoothstep {
            from: 1.0,
            to: 3.0,
            start: 0.2,
            end: 0.8,
        },
        Profile::Smootherstep {
            from: 1.0,
            to: -3.0,
            start: 0.2,
            end: 0.8,
        },
        Profile::CosineRamp {
            from: 2.0,
            to: 3.0,
            start: 0.1,
            end: 0.9,
        },
        Profile::Sine {
            mean: 0.5,
            amplitude: 1.5,
            period: 0.7,
            phase: 0.3,
        },
        Profile::Tanh {
            from: -1.0,
            to: 2.0,
            center: 0.5,
            width: 0.1,
        },
        Profile::Spline(spline),
    ];
    for p in &profiles {
        for k in [0.0, -1.0, 2.5] {
            let q = p.scaled(k);
            for i in 0..=50 {
                let tau = i as f64 / 50.0;
                let (a, b) = (p.sample(tau), q.sample(tau));
                for (x, y) in [(a.value, b.value), (a.d1, b.d1), (a.d2, b.d2)] {
                    let tol = SCALE_TOL * (1.0 + (k * x).abs());
                    assert!(
                        (k * x - y).abs() <= tol,
                        "{p:?} × {k} at τ = {tau}: {} vs {y}",
                        k * x
                    );
                }
            }
        }
    }
}
