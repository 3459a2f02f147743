//! The closed-form action (Carlson R_F, R_J) against
//! - direct adaptive Gauss–Legendre quadrature of the area under / inside the level curve, in
//!   each of D1–D4, over a grid of (A, B, C, h) away from the separatrix;
//! - arbitrary-precision reference values near the separatrix (relative energy distance 1e-1
//!   down to 1e-12), `tests/data/action_reference.csv`, made by
//!   `tests/data/make_action_reference.py` (mpmath quadrature at 60 digits, cross-checked there
//!   against a second method to 58 digits);
//! - the limit S/2π at the separatrix, and S against the quadrature of the separatrix branch.

use nalgebra::Vector3;
use overturn::rigid_body::{classify, Deprit, Domain, Level, Moments};
use overturn::theory::action::of_level;
use std::f64::consts::{FRAC_PI_2, PI};

/// The accuracy target for the closed form against quadrature and reference
/// (`docs/physics.md`, § The action).
const ACTION_REL_TOL: f64 = 1e-12;

/// Target of the adaptive quadrature itself: two orders below what it is used to check.
const QUAD_REL_TOL: f64 = 1e-14;

/// Newton on the Legendre nodes stops when the step is below this: below the ulp of |x| ≤ 1.
const NEWTON_STEP_TOL: f64 = 1e-16;

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton on the three-term recurrence).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < NEWTON_STEP_TOL {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

/// Adaptive Gauss–Legendre (20 points per panel, panel halved until the halves agree).
struct Quad {
    rule: Vec<(f64, f64)>,
}

impl Quad {
    fn new() -> Self {
        Self {
            rule: gauss_legendre(20),
        }
    }

    fn panel(&self, f: &dyn Fn(f64) -> f64, a: f64, b: f64) -> f64 {
        let (m, r) = (0.5 * (a + b), 0.5 * (b - a));
        self.rule.iter().map(|(x, w)| w * f(m + r * x)).sum::<f64>() * r
    }

    fn integrate(&self, f: &dyn Fn(f64) -> f64, a: f64, b: f64, scale: f64, depth: u32) -> f64 {
        let whole = self.panel(f, a, b);
        let m = 0.5 * (a + b);
        let halves = self.panel(f, a, m) + self.panel(f, m, b);
        if (whole - halves).abs() <= QUAD_REL_TOL * scale || depth == 0 {
            halves
        } else {
            self.integrate(f, a, m, scale, depth - 1) + self.integrate(f, m, b, scale, depth - 1)
        }
    }
}

/// The action of the level H0 = h through the domain `dom`, by quadrature of its defining area
/// on the Deprit cylinder. L² = (2h − a(l)G²)/(1/C − a(l)), a = sin²l/A + cos²l/B, written with
/// h − G²/2B = E passed separately so that f64 does not cancel it away.
///
/// Below the separatrix the numerator is formed as G²(d_c − p cos²l), d_c = p + 2E/G² the
/// level's distance to the centre (given exactly by the caller), so that small ovals near the
/// stable rotation are not lost to cancellation either.
fn action_by_quadrature(m: &Moments, g: f64, e: f64, to_centre: f64, dom: Domain) -> f64 {
    let q = Quad::new();
    let l2 = |l: f64| {
        let s2 = l.sin().powi(2);
        let a_l = s2 / m.a + (1.0 - s2) / m.b;
        // 2h − aG² = 2E + (1/B − a)G², 1/B − a = (1/B − 1/A) sin²l.
        let num = 2.0 * e + (1.0 / m.b - a_l) * g * g;
        let den = 1.0 / m.c - a_l;
        num / den
    };
    let scale = g;
    match dom {
        Domain::D1 | Domain::D4 => {
            // Area between the curve and L = 0 over [0, 2π]: |L| is the same for D1 and D4.
            let f = |l: f64| l2(l).max(0.0).sqrt();
            let mut area = 0.0;
            for k in 0..4 {
                let (a, b) = (k as f64 * FRAC_PI_2, (k + 1) as f64 * FRAC_PI_2);
                area += q.integrate(&f, a, b, scale, 40);
            }
            area / (2.0 * PI)
        }
        Domain::D2 | Domain::D3 => {
            // The oval around l = π/2 (D2) or 3π/2 (D3): l = centre − c cos φ, φ ∈ [0, π], maps
            // onto [l1, π − l1] (resp. shifted by π) and removes the square-root endpoints.
            let centre = if dom == Domain::D2 {
                FRAC_PI_2
            } else {
                3.0 * FRAC_PI_2
            };
            let p = 1.0 / m.b - 1.0 / m.a;
            // sin l1 = √(−2E/(pG²)), cos l1 = √(d_c/p); c = π/2 − l1.
            let s1 = (-2.0 * e / (g * g * p)).sqrt();
            let c = (to_centre / p).sqrt().atan2(s1);
            let l2_below = |l: f64| {
                let s2 = l.sin().powi(2);
                let a_l = s2 / m.a + (1.0 - s2) / m.b;
                g * g * (to_centre - p * l.cos().powi(2)) / (1.0 / m.c - a_l)
            };
            let f = |phi: f64| {
                let l = centre - c * phi.cos();
                2.0 * l2_below(l).max(0.0).sqrt() * c * phi.sin()
            };
            q.integrate(&f, 0.0, PI, scale, 40) / (2.0 * PI)
        }
    }
}

/// A point of the domain `dom` at the energy offset E: on l = π (D1/D4) or l = π/2, 3π/2.
fn point_in(m: &Moments, g: f64, e: f64, dom: Domain) -> Vector3<f64> {
    let (p, q) = (m.p(), m.q());
    match dom {
        Domain::D1 | Domain::D4 => {
            // On l = π: G1 = 0, E = ½ q L².
            let big_l = (2.0 * e / q).sqrt();
            let sign = if dom == Domain::D1 { 1.0 } else { -1.0 };
            Deprit {
                l: PI,
                big_l: sign * big_l,
            }
            .to_components(g)
        }
        Domain::D2 | Domain::D3 => {
            // On L = 0: E = −½ p G1².
            let g1 = (-2.0 * e / p).sqrt();
            let sign = if dom == Domain::D2 { 1.0 } else { -1.0 };
            Vector3::new(sign * g1, (g * g - g1 * g1).sqrt(), 0.0)
        }
    }
}

#[test]
fn val_action_against_quadrature_in_every_domain() {
    let bodies = [
        (3.0, 2.0, 1.0, 1.0),
        (1.5, 1.25, 1.0, 2.0),
        (4.0, 1.5, 1.25, 0.75),
        (2.0, 1.875, 0.5, 1.0),
        (10.0, 9.0, 0.2, 3.0),
    ];
    // Fractions of the way from the separatrix to the domain's centre.
    let fractions = [0.999, 0.9, 0.6, 0.3, 0.1, 0.03, 0.01, 0.003, 1e-3];
    let mut worst: f64 = 0.0;
    let mut count = 0;
    for (a, b, c, g) in bodies {
        let m = Moments::new(a, b, c).unwrap();
        let hb = m.separatrix_energy(g);
        let e_top = g * g / (2.0 * c) - hb; // rotation about z
        let e_bottom = g * g / (2.0 * a) - hb; // rotation about x (negative)
        for frac in fractions {
            for dom in [Domain::D1, Domain::D2, Domain::D3, Domain::D4] {
                // The level, with both of its small distances formed exactly from `frac`.
                let (e, level) = if dom.above_separatrix() {
                    let lv = Level {
                        to_separatrix: frac * m.q(),
                        to_centre: (1.0 - frac) * m.q(),
                        above: true,
                    };
                    (frac * e_top, lv)
                } else {
                    let lv = Level {
                        to_separatrix: frac * m.p(),
                        to_centre: (1.0 - frac) * m.p(),
                        above: false,
                    };
                    (frac * e_bottom, lv)
                };
                let pt = point_in(&m, g, e, dom);
                assert_eq!(classify(&m, &pt), Some(dom), "test point not in {dom}");
                let closed = of_level(&m, g, &level);
                let quad = action_by_quadrature(&m, g, e, level.to_centre, dom);
                let rel = (closed - quad).abs() / quad;
                worst = worst.max(rel);
                count += 1;
                assert!(
                    rel <= ACTION_REL_TOL,
                    "{dom} (A, B, C, G) = ({a}, {b}, {c}, {g}), E/E_centre = {frac}: closed {closed:.17e} quadrature {quad:.17e} rel {rel:e}"
                );
                // The same level through its components gives the same action (the point's
                // components carry a few ulps, amplified near the centres by 1/(1 − frac)).
                let via_point = overturn::theory::action_at(&m, &pt);
                assert!((via_point - closed).abs() <= ACTION_REL_TOL * closed);
            }
        }
    }
    eprintln!("action vs quadrature: {count} levels, worst relative error {worst:e}");
}

struct RefRow {
    m: Moments,
    g: f64,
    delta: f64,
    action: f64,
    s_over_2pi: f64,
}

fn reference_rows() -> Vec<RefRow> {
    let text = include_str!("data/action_reference.csv");
    let mut rows = Vec::new();
    for line in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let num = |i: usize| f[i].parse::<f64>().unwrap();
        rows.push(RefRow {
            m: Moments::new(num(0), num(1), num(2)).unwrap(),
            g: num(3),
            delta: num(4),
            action: num(6),
            s_over_2pi: num(7),
        });
        assert_eq!(f[5] == "above", num(4) > 0.0, "side column of {line}");
    }
    rows
}

#[test]
fn val_action_near_separatrix_against_mpmath() {
    let rows = reference_rows();
    assert!(rows.len() >= 80, "reference table truncated");
    let mut worst: f64 = 0.0;
    for r in &rows {
        let e = r.delta * r.m.separatrix_energy(r.g);
        let ours = of_level(&r.m, r.g, &Level::from_energy_offset(&r.m, r.g, e));
        let rel = (ours - r.action).abs() / r.action;
        worst = worst.max(rel);
        assert!(
            rel <= ACTION_REL_TOL,
            "(A, B, C, G) = ({}, {}, {}, {}), δ = {:e}: ours {ours:.17e} mpmath {:.17e} rel {rel:e}",
            r.m.a,
            r.m.b,
            r.m.c,
            r.g,
            r.delta,
            r.action
        );
        // Our S/2π against the reference's.
        let s = r.m.area_s(r.g) / (2.0 * PI);
        assert!((s - r.s_over_2pi).abs() <= 4.0 * f64::EPSILON * s);
    }
    eprintln!(
        "action vs mpmath: {} rows, worst relative error {worst:e}",
        rows.len()
    );
}

/// At δ = 1e-12 the action differs from S/2π by O(δ log δ) ≈ 3e-11 (relative): the check
/// allows a factor 30 over that.
const LIMIT_AT_1E12_REL: f64 = 1e-9;

#[test]
fn val_action_tends_to_s_over_2pi_from_both_sides() {
    let m = Moments::new(4.0, 1.5, 1.25).unwrap();
    let g = 0.75;
    let s = m.area_s(g) / (2.0 * PI);
    for above in [true, false] {
        let mut last = f64::INFINITY;
        for k in 1..=12 {
            let delta = 10f64.powi(-k) * if above { 1.0 } else { -1.0 };
            let e = delta * m.separatrix_energy(g);
            let i = of_level(&m, g, &Level::from_energy_offset(&m, g, e));
            let dist = i - s;
            // D1/D4 lie above S/2π (the curve encloses more than the separatrix), D2/D3 below.
            assert_eq!(dist > 0.0, above, "side of the limit at δ = {delta:e}");
            assert!(dist.abs() < last, "not monotone at δ = {delta:e}");
            last = dist.abs();
        }
        assert!(
            last / s <= LIMIT_AT_1E12_REL,
            "distance {last:e} at δ = 1e-12"
        );
    }
}

#[test]
fn val_area_s_against_quadrature_of_the_separatrix() {
    let q = Quad::new();
    for (a, b, c, g) in [
        (3.0, 2.0, 1.0, 1.0),
        (4.0, 1.5, 1.25, 0.75),
        (2.0, 1.875, 0.5, 1.0),
    ] {
        let m = Moments::new(a, b, c).unwrap();
        // The area under the upper branch over [0, 2π] is the upper halves of D2 and D3: S.
        let f = |l: f64| m.separatrix_l(g, l);
        let mut area = 0.0;
        for k in 0..4 {
            area += q.integrate(&f, k as f64 * FRAC_PI_2, (k + 1) as f64 * FRAC_PI_2, g, 40);
        }
        let s = m.area_s(g);
        assert!(
            (area - s).abs() <= ACTION_REL_TOL * s,
            "S = {s:.17e}, quadrature {area:.17e}"
        );
        // S + S̃ = 2πG.
        assert!((s + m.area_s_tilde(g) - 2.0 * PI * g).abs() <= 4.0 * f64::EPSILON * 2.0 * PI * g);
    }
}
