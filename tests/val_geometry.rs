//! The mass geometry of a multibody body (`overturn::mass_geometry`) validated against independent
//! values:
//! - hand formulas (uniform box, balls, solid and hollow cylinders, parallel axes) for the centre
//!   of mass, I(τ), I'(τ), the principal moments A > B > C and their rates, h = g/ε and f, for a
//!   body whose principal axes stay along the base axes;
//! - invariance under a rotation Q of the whole description: moments, their rates, |f_i|, Θ, |ρ|
//!   unchanged, axes turned by Q (up to the sign convention of each axis);
//! - central finite differences of the library's own c(τ), I(τ), moments and principal axes
//!   against its analytic rates c', I', λ' and w = vee(RᵀR');
//! - an independent computation of the paper's f = I⁻¹g/ε with g the angular momentum of all
//!   the masses relative to the principal frame, from positions in that frame differentiated
//!   numerically and hand-computed own inertias;
//! - the errors for coinciding and crossing moments and for overlapping parts.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use overturn::body::{parse, GRID_INTERVALS};
use overturn::mass_geometry::{
    Frame, GeometryError, GeometrySample, MassModel, MultibodyGeometry, MIN_RELATIVE_GAP,
};
use overturn::theory::adiabatic::{rho, theta};
use std::path::Path;

/// Slow-time horizon K of every body below.
const HORIZON: f64 = 1.0;

/// |G| used for Θ and ρ.
const G_NORM: f64 = 1.0;

/// The `[experiment]` table shared by the bodies (K = `HORIZON`, |G| = `G_NORM`).
const EXPERIMENT: &str = "
[experiment]
epsilon = 1e-3
g_norm = 1.0
horizon = 1.0
initial = { l = 3.0, L = 0.2 }
";

/// Hand formulas against the library: sums of ~20 terms, each a few roundings, plus parry's
/// inertia stored as its inverse (two divisions): a few hundred ulps at most (1e-13 ≈ 450 ulps).
const HAND_REL_TOL: f64 = 1e-13;

/// Rotated against original description: the eigen-decomposition of a rotated tensor differs by
/// round-off of order ε_mach·|I|/gap (gaps ≳ 0.1|I| here, ~1e-15), amplified in w, f and Θ by the
/// divisions by the gaps (≲ 10×) and in the rotated inputs by their 17-digit printing: 1e-12
/// leaves a margin of ~100.
const ROTATION_REL_TOL: f64 = 1e-12;

/// Slow times at which the bodies are compared: both ends and generic interior points, none
/// within `FD_STEP` of a profile breakpoint (0.1, 0.2, 0.8, 0.9 below).
const TAUS: [f64; 7] = [0.0, 0.13, 0.37, 0.5, 0.71, 0.94, 1.0];

fn vec3(a: &Vector3<f64>) -> String {
    format!("[{:?}, {:?}, {:?}]", a.x, a.y, a.z)
}

fn parse_body(text: &str) -> overturn::body::Body {
    parse(text, Path::new("test.toml")).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn geometry(text: &str) -> MultibodyGeometry {
    MultibodyGeometry::new(&parse_body(text)).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn geometry_error(text: &str) -> GeometryError {
    match MassModel::new(&parse_body(text)) {
        Ok(_) => panic!("geometry accepted, expected an error:\n{text}"),
        Err(e) => e,
    }
}

fn at(g: &MultibodyGeometry, tau: f64) -> (GeometrySample, Frame) {
    let s = g.sample(tau).unwrap_or_else(|e| panic!("τ = {tau}: {e}"));
    let frame = s.frame.expect("a multibody sample carries its frame");
    (s, frame)
}

/// Numbers in short scientific notation, for the printed worst errors.
fn sci(xs: &[f64]) -> String {
    let v: Vec<String> = xs.iter().map(|x| format!("{x:.2e}")).collect();
    format!("[{}]", v.join(", "))
}

/// |a − b| / scale.
fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale
}

/// Smootherstep from + Δ(10x³ − 15x⁴ + 6x⁵), x = (τ − start)/(end − start) clamped: (p, p').
fn smootherstep(from: f64, to: f64, start: f64, end: f64, tau: f64) -> (f64, f64) {
    let len = end - start;
    let x = ((tau - start) / len).clamp(0.0, 1.0);
    let d = to - from;
    (
        from + d * x * x * x * (10.0 - 15.0 * x + 6.0 * x * x),
        d * 30.0 * x * x * (1.0 - x) * (1.0 - x) / len,
    )
}

/// Inertia of a point mass m at r about the origin, m(|r|²E − r rᵀ).
fn point_inertia(m: f64, r: &Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * m
}

/// Own inertia of a hollow cylinder (inner radius 0: solid) about its centre, axis n:
/// axial ½m(R² + Ri²), transverse m(3(R² + Ri²) + (2h)²)/12.
fn cylinder_inertia(m: f64, r: f64, ri: f64, half: f64, n: &Vector3<f64>) -> (f64, Matrix3<f64>) {
    let axial = 0.5 * m * (r * r + ri * ri);
    let transverse = m * (3.0 * (r * r + ri * ri) + 4.0 * half * half) / 12.0;
    let n = n.normalize();
    (
        axial,
        Matrix3::identity() * transverse + n * n.transpose() * (axial - transverse),
    )
}

/// Own inertia of a solid ball, 2/5 m r², about any axis through its centre.
fn ball_inertia(m: f64, r: f64) -> f64 {
    0.4 * m * r * r
}

/// vee of the skew part of a 3×3 matrix: (W32, W13, W21).
fn vee_skew(m: &Matrix3<f64>) -> Vector3<f64> {
    let w = (m - m.transpose()) * 0.5;
    Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)])
}

// ------------------------------------------------------------------------------------------
// 1. Hand formulas
// ------------------------------------------------------------------------------------------

/// The body of [`val_inertia_base_plus_symmetric_pairs_and_rotor`]: a box base, two pairs of
/// point masses symmetric about the origin (along x, linear; along z, a smootherstep) and two
/// rotors, one solid on the y axis and one hollow at the centre.
#[derive(Clone, Copy)]
struct PairsAndRotors {
    ha: f64,
    hb: f64,
    hc: f64,
    density: f64,
    m_x: f64,
    r_x: f64,
    s1_0: f64,
    s1_rate: f64,
    m_z: f64,
    r_z: f64,
    m1: f64,
    rad1: f64,
    half1: f64,
    y0: f64,
    rate1: f64,
    m2: f64,
    rad2: f64,
    inner2: f64,
    half2: f64,
}

/// Its numbers: half extents a < b < c (so Ixx > Iyy > Izz), s1(τ) = 0.3 + 0.6τ, the solid
/// rotor at (0, y0, 0) spinning at φ1' = 15 about y.
const PAIRS_AND_ROTORS: PairsAndRotors = PairsAndRotors {
    ha: 0.5,
    hb: 0.8,
    hc: 1.0,
    density: 1.25,
    m_x: 0.1,
    r_x: 0.05,
    s1_0: 0.3,
    s1_rate: 0.6,
    m_z: 0.15,
    r_z: 0.04,
    m1: 0.2,
    rad1: 0.1,
    half1: 0.05,
    y0: 0.25,
    rate1: 15.0,
    m2: 0.3,
    rad2: 0.12,
    inner2: 0.08,
    half2: 0.04,
};

impl PairsAndRotors {
    /// The body file.
    fn text(&self) -> String {
        let PairsAndRotors {
            ha,
            hb,
            hc,
            density,
            m_x,
            r_x,
            s1_0,
            s1_rate,
            m_z,
            r_z,
            m1,
            rad1,
            half1,
            y0,
            rate1,
            m2,
            rad2,
            inner2,
            half2,
        } = *self;
        // A point mass on a line through the origin along `dir` at the profile `s`.
        let pm = |m: f64, r: f64, dir: &str, s: &str| {
            format!(
                "[[point_mass]]\nmass = {m:?}\nradius = {r:?}\npath = {{ kind = \"line\", offset = [0.0, 0.0, 0.0], direction = [{dir}], s = {s} }}\n\n"
            )
        };
        let s1_text = format!("{{ kind = \"linear\", value = {s1_0:?}, rate = {s1_rate:?} }}");
        let s2_text = "{ kind = \"smootherstep\", from = 0.3, to = 0.7, start = 0.2, end = 0.8 }";
        let points = [
            pm(m_x, r_x, "1.0, 0.0, 0.0", &s1_text),
            pm(m_x, r_x, "-1.0, 0.0, 0.0", &s1_text),
            pm(m_z, r_z, "0.0, 0.0, 1.0", s2_text),
            pm(m_z, r_z, "0.0, 0.0, -1.0", s2_text),
        ]
        .concat();
        let text = format!(
            r#"
    [base]
    shape = {{ kind = "cuboid", half_extents = [{ha:?}, {hb:?}, {hc:?}] }}
    density = {density:?}

    {points}[[rotor]]
    mass = {m1:?}
    radius = {rad1:?}
    half_length = {half1:?}
    axis = [0.0, 1.0, 0.0]
    position = [0.0, {y0:?}, 0.0]
    spin = {{ kind = "linear", value = 0.0, rate = {rate1:?} }}

    [[rotor]]
    mass = {m2:?}
    radius = {rad2:?}
    inner_radius = {inner2:?}
    half_length = {half2:?}
    axis = [0.0, 0.0, 1.0]
    spin = {{ kind = "smootherstep", from = 0.0, to = 20.0, start = 0.0, end = 1.0 }}
    {EXPERIMENT}"#
        );
        text
    }
}

#[test]
fn val_inertia_base_plus_symmetric_pairs_and_rotor() {
    let PairsAndRotors {
        ha,
        hb,
        hc,
        density,
        m_x,
        r_x,
        s1_0,
        s1_rate,
        m_z,
        r_z,
        m1,
        rad1,
        half1,
        y0,
        rate1,
        m2,
        rad2,
        inner2,
        half2,
    } = PAIRS_AND_ROTORS;
    // The pair along ±z at a smootherstep s2(τ) from 0.3 to 0.7 over [0.2, 0.8]; the hollow
    // rotor's spin φ2 a smootherstep from 0 to 20 over [0, 1].
    let s2 = |tau: f64| smootherstep(0.3, 0.7, 0.2, 0.8, tau);
    let phi2 = |tau: f64| smootherstep(0.0, 20.0, 0.0, 1.0, tau);
    let g = geometry(&PAIRS_AND_ROTORS.text());

    // Hand values. Box: I = M/3 (b² + c²), … with half extents.
    let m_base = 8.0 * ha * hb * hc * density;
    let m_tot = m_base + 2.0 * m_x + 2.0 * m_z + m1 + m2;
    let c_y = m1 * y0 / m_tot; // the pairs are symmetric about the origin
    let box_i = [
        m_base / 3.0 * (hb * hb + hc * hc),
        m_base / 3.0 * (ha * ha + hc * hc),
        m_base / 3.0 * (ha * ha + hb * hb),
    ];
    let own_x = ball_inertia(m_x, r_x);
    let own_z = ball_inertia(m_z, r_z);
    let j1 = 0.5 * m1 * rad1 * rad1;
    let t1 = m1 * (3.0 * rad1 * rad1 + 4.0 * half1 * half1) / 12.0;
    let j2 = 0.5 * m2 * (rad2 * rad2 + inner2 * inner2);
    let t2 = m2 * (3.0 * (rad2 * rad2 + inner2 * inner2) + 4.0 * half2 * half2) / 12.0;
    let d1 = y0 - c_y; // solid rotor's distance from the COM along y
    let mut worst = [0.0f64; 8];
    for &tau in &TAUS {
        let s1 = s1_0 + s1_rate * tau;
        let ds1 = s1_rate;
        let (s2, ds2) = s2(tau);
        let (_, dphi2) = phi2(tau);
        // Everything lies on the base axes relative to c = (0, c_y, 0): diagonal tensor.
        // Point at (x, y, z) from c adds m (y² + z², x² + z², x² + y²).
        let ixx = box_i[0]
            + m_base * c_y * c_y
            + 2.0 * (m_x * c_y * c_y + own_x)
            + 2.0 * (m_z * (c_y * c_y + s2 * s2) + own_z)
            + (t1 + m1 * d1 * d1)
            + (t2 + m2 * c_y * c_y);
        let iyy =
            box_i[1] + 2.0 * (m_x * s1 * s1 + own_x) + 2.0 * (m_z * s2 * s2 + own_z) + j1 + t2;
        let izz = box_i[2]
            + m_base * c_y * c_y
            + 2.0 * (m_x * (s1 * s1 + c_y * c_y) + own_x)
            + 2.0 * (m_z * c_y * c_y + own_z)
            + (t1 + m1 * d1 * d1)
            + (j2 + m2 * c_y * c_y);
        let d_ixx = 4.0 * m_z * s2 * ds2;
        let d_iyy = 4.0 * m_x * s1 * ds1 + 4.0 * m_z * s2 * ds2;
        let d_izz = 4.0 * m_x * s1 * ds1;
        let inertia = Matrix3::from_diagonal(&Vector3::new(ixx, iyy, izz));
        let d_inertia = Matrix3::from_diagonal(&Vector3::new(d_ixx, d_iyy, d_izz));
        let h = Vector3::new(0.0, j1 * rate1, j2 * dphi2);
        let f = Vector3::new(0.0, h.y / iyy, h.z / izz);
        assert!(
            ixx > iyy && iyy > izz,
            "hand moments out of order at τ = {tau}"
        );

        let (s, fr) = at(&g, tau);
        let errs = [
            rel(fr.mass, m_tot, m_tot),
            (fr.com - Vector3::new(0.0, c_y, 0.0)).norm() / c_y,
            // c' = 0: measured against the parts' speed |s1'|.
            fr.d_com.norm() / s1_rate,
            (fr.inertia - inertia).norm() / inertia.norm(),
            (fr.d_inertia - d_inertia).norm() / d_inertia.norm(),
            [
                rel(s.moments.a, ixx, ixx),
                rel(s.moments.b, iyy, iyy),
                rel(s.moments.c, izz, izz),
            ]
            .into_iter()
            .fold(0.0, f64::max),
            (s.d_moments - Vector3::new(d_ixx, d_iyy, d_izz)).norm() / d_inertia.norm(),
            // Axes: the base axes, w = 0 (measured against |I'|/gap), h and f by hand.
            [
                (fr.axes - Matrix3::identity()).norm(),
                fr.axes_rate.norm() * (iyy - izz).min(ixx - iyy) / d_inertia.norm(),
                (fr.h - h).norm() / h.norm(),
                (s.f - f).norm() / f.norm(),
            ]
            .into_iter()
            .fold(0.0, f64::max),
        ];
        for (w, e) in worst.iter_mut().zip(errs) {
            *w = w.max(e);
        }
    }
    println!(
        "worst relative errors [mass, com, d_com, I, I', moments, d_moments, axes/w/h/f] = {}",
        sci(&worst)
    );
    for (i, e) in worst.iter().enumerate() {
        assert!(*e <= HAND_REL_TOL, "quantity #{i}: relative error {e:e}");
    }
}

// ------------------------------------------------------------------------------------------
// 2. Rotation of the description
// ------------------------------------------------------------------------------------------

/// A body with a base given by full mass properties (off-centre, with products of inertia), two
/// balls on lines that do not pass through the centre (the COM moves and the axes turn), and a
/// hollow rotor on an oblique axis; every vector and the base tensor turned by `q`.
fn rotated_description(q: &Rotation3<f64>) -> String {
    let base_center = q * Vector3::new(0.05, -0.03, 0.02);
    let base_inertia = q.matrix()
        * Matrix3::new(2.0, -0.1, 0.05, -0.1, 1.5, 0.08, 0.05, 0.08, 1.0)
        * q.matrix().transpose();
    let i6 = [
        base_inertia[(0, 0)],
        base_inertia[(1, 1)],
        base_inertia[(2, 2)],
        base_inertia[(0, 1)],
        base_inertia[(0, 2)],
        base_inertia[(1, 2)],
    ];
    let off0 = q * Vector3::new(0.3, 0.1, -0.2);
    let dir0 = q * Vector3::new(1.0, 0.5, 0.2);
    let off1 = q * Vector3::new(-0.2, 0.4, 0.3);
    let dir1 = q * Vector3::new(0.1, -0.3, 1.0);
    let axis = q * Vector3::new(0.3, 0.8, -0.5);
    let position = q * Vector3::new(-0.1, -0.35, 0.1);
    format!(
        r#"
[base]
mass_properties = {{ mass = 3.0, center = {c}, inertia = [{i0:?}, {i1:?}, {i2:?}, {i3:?}, {i4:?}, {i5:?}] }}

[[point_mass]]
mass = 0.2
radius = 0.05
path = {{ kind = "line", offset = {o0}, direction = {d0}, s = {{ kind = "linear", value = -0.3, rate = 0.5 }} }}

[[point_mass]]
mass = 0.15
radius = 0.04
path = {{ kind = "line", offset = {o1}, direction = {d1}, s = {{ kind = "smootherstep", from = 0.0, to = 0.6, start = 0.1, end = 0.9 }} }}

[[rotor]]
mass = 0.25
radius = 0.12
inner_radius = 0.05
half_length = 0.05
axis = {a}
position = {p}
spin = {{ kind = "sine", amplitude = 3.0, period = 0.7 }}
{EXPERIMENT}"#,
        c = vec3(&base_center),
        i0 = i6[0],
        i1 = i6[1],
        i2 = i6[2],
        i3 = i6[3],
        i4 = i6[4],
        i5 = i6[5],
        o0 = vec3(&off0),
        d0 = vec3(&dir0),
        o1 = vec3(&off1),
        d1 = vec3(&dir1),
        a = vec3(&axis),
        p = vec3(&position),
    )
}

#[test]
fn val_moments_invariant_under_rotation_of_the_description() {
    let q = Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::new(1.0, 2.0, 3.0)), 0.7);
    let original = geometry(&rotated_description(&Rotation3::identity()));
    let rotated = geometry(&rotated_description(&q));
    let mut worst = [0.0f64; 8];
    let mut w_max: f64 = 0.0;
    for &tau in &TAUS {
        let (s0, f0) = at(&original, tau);
        let (s1, f1) = at(&rotated, tau);
        let (m0, m1) = (s0.moments, s1.moments);
        let moments = [
            rel(m1.a, m0.a, m0.a),
            rel(m1.b, m0.b, m0.b),
            rel(m1.c, m0.c, m0.c),
        ]
        .into_iter()
        .fold(0.0, f64::max);
        let d_moments = (s1.d_moments - s0.d_moments).norm() / s0.d_moments.norm();
        let f_abs = (0..3)
            .map(|i| rel(s1.f[i].abs(), s0.f[i].abs(), s0.f.norm()))
            .fold(0.0, f64::max);
        let th0 = theta(&m0, &s0.d_moments, G_NORM);
        let th1 = theta(&m1, &s1.d_moments, G_NORM);
        let theta_err = rel(th1, th0, th0.abs());
        let rho_err = rel(
            rho(&s1.f, G_NORM).abs(),
            rho(&s0.f, G_NORM).abs(),
            s0.f.norm() * G_NORM,
        );
        // Each rotated axis is ± Q times the original one.
        let turned = q.matrix() * f0.axes;
        let axes = (0..3)
            .map(|j| {
                let (a, b) = (f1.axes.column(j), turned.column(j));
                let sign = a.dot(&b).signum();
                (a - b * sign).norm()
            })
            .fold(0.0, f64::max);
        // Vectors of the base frame turn with it.
        let com = (f1.com - q * f0.com).norm() / f0.com.norm();
        let h = (f1.h - q * f0.h).norm() / f0.h.norm();
        for (w, e) in worst
            .iter_mut()
            .zip([moments, d_moments, f_abs, theta_err, rho_err, axes, com, h])
        {
            *w = w.max(e);
        }
        w_max = w_max.max(f0.axes_rate.norm());
    }
    println!(
        "worst relative differences [moments, d_moments, |f_i|, Θ, |ρ|, axes, c, h] = {}; max |w| = {w_max:.3}",
        sci(&worst)
    );
    // The body must exercise the turning frame for |f_i| to test w as well.
    assert!(
        w_max > MIN_TURNING_RATE,
        "the axes do not turn: |w| ≤ {w_max:e}"
    );
    for (i, e) in worst.iter().enumerate() {
        assert!(
            *e <= ROTATION_REL_TOL,
            "quantity #{i}: relative difference {e:e}"
        );
    }
}

// ------------------------------------------------------------------------------------------
// 3. Analytic rates against finite differences
// ------------------------------------------------------------------------------------------

/// A box with distinct moments and one heavy ball on a 3-D curve: the ball turns the principal
/// axes relative to the base (x, y sines of different periods, z linear).
fn curve_body() -> String {
    format!(
        r#"
[base]
shape = {{ kind = "cuboid", half_extents = [0.5, 0.8, 1.0] }}
density = 1.0

[[point_mass]]
mass = 0.5
radius = 0.05
path = {{ kind = "curve", x = {{ kind = "sine", mean = 0.4, amplitude = 0.3, period = 2.0 }}, y = {{ kind = "sine", mean = 0.3, amplitude = 0.2, period = 1.5, phase = 0.5 }}, z = {{ kind = "linear", value = 0.2, rate = 0.4 }} }}
{EXPERIMENT}"#
    )
}

/// Central difference (q(τ + h) − q(τ − h))/2h of a matrix-valued function.
fn central<F: Fn(f64) -> Matrix3<f64>>(q: F, tau: f64, h: f64) -> Matrix3<f64> {
    (q(tau + h) - q(tau - h)) / (2.0 * h)
}

/// Step of the central differences. Their relative error is the truncation h²/6·|q'''|/|q'| plus
/// the round-off ε_mach·(|q|/|q'|)/h: h = 1e-5 puts both near 1e-9 for the bodies below (the
/// optimum h ≈ (3 ε_mach·50/ω²)^⅓ ≈ 1e-5 for ω ≈ 10).
const FD_STEP: f64 = 1e-5;

/// Round-off amplification |q|/|q'| of the differenced quantities: |I|/|I'| ≲ 10, and the
/// eigenvectors carry errors ≈ ε_mach·|I|/gap ≈ 5 ε_mach against |w| ≳ 0.1, i.e. 50.
const FD_ROUND_RATIO: f64 = 50.0;

/// Safety factor on the error estimate (the estimate is a scale, not a bound).
const FD_SAFETY: f64 = 2.0;

/// Relative tolerance of a central difference of step `FD_STEP` of a quantity whose fastest
/// angular frequency in τ is `omega` (so |q'''|/|q'| ≈ ω²).
fn fd_tolerance(omega: f64) -> f64 {
    FD_SAFETY * (FD_STEP * FD_STEP / 6.0 * omega * omega + f64::EPSILON * FD_ROUND_RATIO / FD_STEP)
}

/// Smallest |w| for a body meant to turn its principal axes (so that w is really tested).
const MIN_TURNING_RATE: f64 = 1e-2;

#[test]
fn val_axes_rate_against_finite_differences() {
    use std::f64::consts::TAU as TWO_PI;
    // Fastest frequencies: quadratic terms (I ∝ r r) double those of the paths.
    for (name, text, omega) in [
        ("curve", curve_body(), 2.0 * TWO_PI / 1.5),
        ("momentum", momentum_body(), 2.0 * TWO_PI / 0.9),
    ] {
        let g = geometry(&text);
        let h = FD_STEP;
        let tol = fd_tolerance(omega);
        let mut worst = [0.0f64; 5];
        let mut w_min = f64::INFINITY;
        // Interior τ only, so that τ ± h stays in [0, K].
        for &tau in &TAUS[1..TAUS.len() - 1] {
            let (s, fr) = at(&g, tau);
            let frame = |t: f64| at(&g, t).1;
            let moments = |t: f64| {
                let m = at(&g, t).0.moments;
                Matrix3::from_diagonal(&Vector3::new(m.a, m.b, m.c))
            };
            let com = |t: f64| {
                let c = frame(t).com;
                Matrix3::from_columns(&[c, c, c])
            };
            let rt_dr = fr.axes.transpose() * central(|t| frame(t).axes, tau, h);
            let w_fd = vee_skew(&rt_dr);
            let d_inertia = central(|t| frame(t).inertia, tau, h);
            let d_moments = central(moments, tau, h).diagonal();
            let d_com = central(com, tau, h).column(0).into_owned();
            let errs = [
                (w_fd - fr.axes_rate).norm() / fr.axes_rate.norm(),
                // RᵀR' is skew for orthogonal R: its symmetric part is FD error alone.
                (rt_dr + rt_dr.transpose()).norm() / 2.0 / fr.axes_rate.norm(),
                (d_inertia - fr.d_inertia).norm() / fr.d_inertia.norm(),
                (d_moments - s.d_moments).norm() / s.d_moments.norm(),
                (d_com - fr.d_com).norm() / fr.d_com.norm(),
            ];
            for (w, e) in worst.iter_mut().zip(errs) {
                *w = w.max(e);
            }
            w_min = w_min.min(fr.axes_rate.norm());
        }
        println!(
            "{name}: relative FD errors [w, sym(RᵀR'), I', λ', c'] = {} (tolerance {tol:.2e}); min |w| = {w_min:.3}",
            sci(&worst)
        );
        assert!(w_min > MIN_TURNING_RATE, "{name}: |w| = {w_min:e}");
        for (i, e) in worst.iter().enumerate() {
            assert!(
                *e <= tol,
                "{name}: quantity #{i}: relative error {e:e} > {tol:e}"
            );
        }
    }
}

// ------------------------------------------------------------------------------------------
// 4. f as the momentum relative to the principal frame
// ------------------------------------------------------------------------------------------

/// Base of the body of test 4: mass, centre, inertia [Ixx, Iyy, Izz, Ixy, Ixz, Iyz].
const F_BASE: (f64, [f64; 3], [f64; 6]) =
    (2.5, [-0.04, 0.06, 0.03], [1.8, 1.3, 0.9, 0.07, -0.05, 0.09]);

/// A base with products of inertia, a ball on a 3-D curve, a ball on an oblique line and a
/// hollow rotor on an oblique axis off the centre. Only sines and linear profiles (C^∞), periods
/// ≥ 0.8 (fastest ω = 2π/0.8 in the spin, 2π/0.9 in a position).
fn momentum_body() -> String {
    let (m, c, i) = F_BASE;
    format!(
        r#"
[base]
mass_properties = {{ mass = {m:?}, center = [{:?}, {:?}, {:?}], inertia = [{:?}, {:?}, {:?}, {:?}, {:?}, {:?}] }}

[[point_mass]]
mass = 0.4
radius = 0.05
path = {{ kind = "curve", x = {{ kind = "sine", mean = 0.35, amplitude = 0.25, period = 1.3 }}, y = {{ kind = "linear", value = -0.2, rate = 0.5 }}, z = {{ kind = "sine", mean = 0.1, amplitude = 0.2, period = 0.9, phase = 0.4 }} }}

[[point_mass]]
mass = 0.25
radius = 0.04
path = {{ kind = "line", offset = [-0.3, 0.35, -0.1], direction = [0.6, -0.2, 0.7], s = {{ kind = "linear", value = -0.2, rate = 0.45 }} }}

[[rotor]]
mass = 0.3
radius = 0.1
inner_radius = 0.04
half_length = 0.06
axis = [0.5, -0.4, 0.75]
position = [-0.25, -0.3, 0.4]
spin = {{ kind = "sine", amplitude = 4.0, period = 0.8 }}
{EXPERIMENT}"#,
        c[0], c[1], c[2], i[0], i[1], i[2], i[3], i[4], i[5]
    )
}

/// A rigid piece of `momentum_body`, by hand, in base axes.
struct Piece {
    mass: f64,
    /// Centre r(τ).
    r: Vector3<f64>,
    /// Exact r'(τ).
    dr: Vector3<f64>,
    /// Own inertia about the centre.
    own: Matrix3<f64>,
}

/// All pieces of `momentum_body` at one τ, and the rotor's spin (J, n, φ'(τ)).
struct Pieces {
    rigid: Vec<Piece>,
    spin: (f64, Vector3<f64>, f64),
}

fn momentum_pieces(tau: f64) -> Pieces {
    use std::f64::consts::TAU as TWO_PI;
    let (mb, cb, ib) = F_BASE;
    let ball = |m: f64, radius: f64| Matrix3::identity() * ball_inertia(m, radius);
    let ball0 = Vector3::new(
        0.35 + 0.25 * (TWO_PI * tau / 1.3).sin(),
        -0.2 + 0.5 * tau,
        0.1 + 0.2 * (TWO_PI * tau / 0.9 + 0.4).sin(),
    );
    let d_ball0 = Vector3::new(
        0.25 * TWO_PI / 1.3 * (TWO_PI * tau / 1.3).cos(),
        0.5,
        0.2 * TWO_PI / 0.9 * (TWO_PI * tau / 0.9 + 0.4).cos(),
    );
    let dir1 = Vector3::new(0.6, -0.2, 0.7).normalize();
    let n = Vector3::new(0.5, -0.4, 0.75).normalize();
    let (j, rotor_inertia) = cylinder_inertia(0.3, 0.1, 0.04, 0.06, &n);
    let dphi = 4.0 * TWO_PI / 0.8 * (TWO_PI * tau / 0.8).cos();
    Pieces {
        rigid: vec![
            Piece {
                mass: mb,
                r: Vector3::from(cb),
                dr: Vector3::zeros(),
                own: Matrix3::new(
                    ib[0], ib[3], ib[4], ib[3], ib[1], ib[5], ib[4], ib[5], ib[2],
                ),
            },
            Piece {
                mass: 0.4,
                r: ball0,
                dr: d_ball0,
                own: ball(0.4, 0.05),
            },
            Piece {
                mass: 0.25,
                r: Vector3::new(-0.3, 0.35, -0.1) + dir1 * (-0.2 + 0.45 * tau),
                dr: dir1 * 0.45,
                own: ball(0.25, 0.04),
            },
            Piece {
                mass: 0.3,
                r: Vector3::new(-0.25, -0.3, 0.4),
                dr: Vector3::zeros(),
                own: rotor_inertia,
            },
        ],
        spin: (j, n, dphi),
    }
}

/// Centre of mass and inertia about it, by hand from the pieces.
fn hand_com_inertia(p: &Pieces) -> (Vector3<f64>, Matrix3<f64>) {
    let mass: f64 = p.rigid.iter().map(|q| q.mass).sum();
    let com = p
        .rigid
        .iter()
        .fold(Vector3::zeros(), |acc, q| acc + q.r * q.mass)
        / mass;
    let inertia = p.rigid.iter().fold(Matrix3::zeros(), |acc, q| {
        acc + q.own + point_inertia(q.mass, &(q.r - com))
    });
    (com, inertia)
}

/// Smallest relative share of the turning-frame term −w in f for the body of test 4: the
/// comparison must be able to tell f = Λ⁻¹Rᵀh − w from the naive Λ⁻¹Rᵀh.
const MIN_W_SHARE: f64 = 0.1;

/// f = I⁻¹g/ε with g the angular momentum of all the masses about c relative to the principal
/// frame Cxyz (the paper's definition, Sect. 1), computed independently: each rigid piece (base,
/// balls, rotor) contributes m r_p × r_p' + I_own,p ω_rel with r_p = Rᵀ(r − c) differenced
/// centrally, ω_rel = −w (the pieces keep their orientation in the base while the principal
/// frame turns at w = vee(RᵀR'), R' differenced centrally from `frame.axes`), and the rotor adds
/// its spin J φ' Rᵀn. The base's own term −I_base,p w is the part the naive Λ⁻¹Rᵀh misses.
#[test]
fn val_f_is_momentum_relative_to_principal_frame() {
    use std::f64::consts::TAU as TWO_PI;
    let g = geometry(&momentum_body());
    let h = FD_STEP;
    // Positions r_p = Rᵀ(r − c) mix the paths (ω ≤ 2π/0.9) with R, which follows I: 2ω.
    let tol = fd_tolerance(2.0 * TWO_PI / 0.9);
    let mut worst = [0.0f64; 5];
    let mut w_over_f: f64 = f64::INFINITY;
    for &tau in &TAUS {
        let (s, fr) = at(&g, tau);
        let frames = [at(&g, tau - h).1, fr, at(&g, tau + h).1];
        let pieces = [
            momentum_pieces(tau - h),
            momentum_pieces(tau),
            momentum_pieces(tau + h),
        ];
        let (com, inertia) = hand_com_inertia(&pieces[1]);
        let r = fr.axes;
        // Centre of piece i in principal axes at the k-th of τ − h, τ, τ + h.
        let r_p = |k: usize, i: usize| {
            let (com_k, _) = hand_com_inertia(&pieces[k]);
            frames[k].axes.transpose() * (pieces[k].rigid[i].r - com_k)
        };
        // Turning rate of the principal frame relative to the base, from its axes alone.
        let w = vee_skew(&(r.transpose() * (frames[2].axes - frames[0].axes) / (2.0 * h)));
        // Every piece is a rigid body that keeps its orientation in the base, so relative to
        // the principal frame it turns at −w: m r_p × v_p + I_own,p (−w), plus the spin.
        let mut g_p = Vector3::zeros();
        for (i, piece) in pieces[1].rigid.iter().enumerate() {
            let v_p = (r_p(2, i) - r_p(0, i)) / (2.0 * h);
            g_p += r_p(1, i).cross(&v_p) * piece.mass - r.transpose() * piece.own * r * w;
        }
        let (j, n, dphi) = pieces[1].spin;
        g_p += r.transpose() * n * (j * dphi);
        let lambda = r.transpose() * inertia * r;
        let f = Vector3::new(
            g_p.x / lambda[(0, 0)],
            g_p.y / lambda[(1, 1)],
            g_p.z / lambda[(2, 2)],
        );
        // h = Σ m (r − c) × r' + J φ' n by hand, exact derivatives.
        let h_hand = pieces[1].rigid.iter().fold(n * (j * dphi), |acc, q| {
            acc + (q.r - com).cross(&q.dr) * q.mass
        });
        let naive = Vector3::new(
            (r.transpose() * fr.h).x / s.moments.a,
            (r.transpose() * fr.h).y / s.moments.b,
            (r.transpose() * fr.h).z / s.moments.c,
        );
        w_over_f = w_over_f.min((naive - s.f).norm() / s.f.norm());
        let off_diagonal = (lambda - Matrix3::from_diagonal(&lambda.diagonal())).norm();
        let errs = [
            (f - s.f).norm() / s.f.norm(),
            (fr.com - com).norm() / com.norm(),
            (fr.inertia - inertia).norm() / inertia.norm(),
            off_diagonal / inertia.norm(),
            (fr.h - h_hand).norm() / h_hand.norm(),
        ];
        for (wst, e) in worst.iter_mut().zip(errs) {
            *wst = wst.max(e);
        }
    }
    println!(
            "relative errors [f (FD), c, I, off-diagonal of RᵀIR, h] = {} (f tolerance {tol:.2e}); min |Λ⁻¹Rᵀh − f|/|f| = {w_over_f:.3}",
            sci(&worst)
        );
    // The turning-frame term must matter, or the test would not see it.
    assert!(w_over_f > MIN_W_SHARE, "|Λ⁻¹Rᵀh − f|/|f| = {w_over_f:e}");
    assert!(
        worst[0] <= tol,
        "f: relative error {:e} > {tol:e}",
        worst[0]
    );
    for (i, e) in worst.iter().enumerate().skip(1) {
        assert!(*e <= HAND_REL_TOL, "quantity #{i}: relative error {e:e}");
    }
}

// ------------------------------------------------------------------------------------------
// 5. Bad geometry
// ------------------------------------------------------------------------------------------

/// The box (0.5, 0.8, 1.0) of density 1 with two balls of mass `m` at r = (0, ±s(τ), 0);
/// `s` is a TOML profile table.
fn box_with_y_pair(m: f64, radius: f64, s: &str) -> String {
    format!(
        r#"
[base]
shape = {{ kind = "cuboid", half_extents = [0.5, 0.8, 1.0] }}
density = 1.0

[[point_mass]]
mass = {m:?}
radius = {radius:?}
path = {{ kind = "line", offset = [0.0, 0.0, 0.0], direction = [0.0, 1.0, 0.0], s = {s} }}

[[point_mass]]
mass = {m:?}
radius = {radius:?}
path = {{ kind = "line", offset = [0.0, 0.0, 0.0], direction = [0.0, -1.0, 0.0], s = {s} }}
{EXPERIMENT}"#
    )
}

/// Grid spacing K/N of the library's validation grid: errors are found at its nodes.
const GRID_STEP: f64 = HORIZON / GRID_INTERVALS as f64;

/// Uniform box of half extents (0.5, 0.8, 1.0) and density 1 (M = 3.2):
/// (Ixx, Iyy − Izz) = (M/3 (b² + c²), M/3 (c² − b²)).
fn box_xx_and_yz_gap() -> (f64, f64) {
    let (ha, hb, hc) = (0.5f64, 0.8f64, 1.0f64);
    let m = 8.0 * ha * hb * hc;
    (m / 3.0 * (hb * hb + hc * hc), m / 3.0 * (hc * hc - hb * hb))
}

#[test]
fn val_bad_geometry_errors() {
    // A cube without parts: A = B = C at τ = 0.
    let cube = format!(
        "[base]\nshape = {{ kind = \"cuboid\", half_extents = [0.6, 0.6, 0.6] }}\ndensity = 1.0\n{EXPERIMENT}"
    );
    match geometry_error(&cube) {
        GeometryError::MomentsCoincide {
            tau, gap, min_gap, ..
        } => {
            println!("cube: MomentsCoincide at τ = {tau}, gap = {gap:e}");
            assert_eq!(tau, 0.0);
            assert!(gap < min_gap);
        }
        e => panic!("cube: expected MomentsCoincide, got {e}"),
    }

    // Two balls sliding apart along ±y add 2 m s² to Ixx and Izz: C = Izz overtakes B = Iyy when
    // 2 m s² = Iyy − Izz of the box (the balls' own inertias are the same about every axis).
    let (m, s0, rate) = (0.5, 0.3, 0.7);
    let (_, yz_gap) = box_xx_and_yz_gap();
    let tau_cross = ((yz_gap / (2.0 * m)).sqrt() - s0) / rate;
    assert!(tau_cross > 0.0 && tau_cross < HORIZON);
    let crossing = box_with_y_pair(
        m,
        0.05,
        &format!("{{ kind = \"linear\", value = {s0:?}, rate = {rate:?} }}"),
    );
    match geometry_error(&crossing) {
        GeometryError::MomentsCross { tau0, tau1 } => {
            println!("crossing at τ = {tau_cross}: MomentsCross between {tau0} and {tau1}");
            assert!(0.0 <= tau0 && tau0 <= tau_cross && tau_cross <= tau1 && tau1 <= HORIZON);
            // Nodes K·n/N are exact binary fractions here (K = 1, N a power of 2).
            assert_eq!(tau1 - tau0, GRID_STEP);
        }
        GeometryError::MomentsCoincide { tau, .. } => {
            println!("crossing at τ = {tau_cross}: MomentsCoincide at {tau}");
            assert!((tau - tau_cross).abs() <= GRID_STEP);
        }
        e => panic!("crossing: expected MomentsCross or MomentsCoincide, got {e}"),
    }

    // Two balls of radius 0.1 approaching along x: centres 1.6 (1 − τ) apart, contact at
    // τ = 0.875.
    let radius = 0.1;
    let tau_contact = 1.0 - 2.0 * radius / 1.6;
    let approach = format!(
        r#"
[base]
shape = {{ kind = "cuboid", half_extents = [0.5, 0.8, 1.0] }}
density = 1.0

[[point_mass]]
mass = 0.05
radius = {radius:?}
path = {{ kind = "line", offset = [0.0, 0.0, 0.0], direction = [1.0, 0.0, 0.0], s = {{ kind = "linear", value = -0.8, rate = 0.8 }} }}

[[point_mass]]
mass = 0.05
radius = {radius:?}
path = {{ kind = "line", offset = [0.0, 0.0, 0.0], direction = [1.0, 0.0, 0.0], s = {{ kind = "linear", value = 0.8, rate = -0.8 }} }}
{EXPERIMENT}"#
    );
    match geometry_error(&approach) {
        GeometryError::Overlap {
            first,
            second,
            tau,
            distance,
            needed,
        } => {
            println!("balls: Overlap of {first} and {second} at τ = {tau} (contact {tau_contact})");
            assert_eq!(
                (first.as_str(), second.as_str()),
                ("point_mass[0]", "point_mass[1]")
            );
            assert!((tau - tau_contact).abs() <= GRID_STEP);
            assert!(distance < needed && needed == 2.0 * radius);
        }
        e => panic!("balls: expected Overlap, got {e}"),
    }

    // A ball of radius 0.05 running into a rotor of radius 0.1 at the centre (axis z): its
    // centre at s = 0.6 − 0.5τ on the x axis touches at s = 0.15, τ = 0.9.
    let into_rotor = format!(
        r#"
[base]
shape = {{ kind = "cuboid", half_extents = [0.5, 0.8, 1.0] }}
density = 1.0

[[point_mass]]
mass = 0.05
radius = 0.05
path = {{ kind = "line", offset = [0.0, 0.0, 0.0], direction = [1.0, 0.0, 0.0], s = {{ kind = "linear", value = 0.6, rate = -0.5 }} }}

[[rotor]]
mass = 0.1
radius = 0.1
half_length = 0.02
axis = [0.0, 0.0, 1.0]
spin = {{ kind = "linear", value = 0.0, rate = 1.0 }}
{EXPERIMENT}"#
    );
    match geometry_error(&into_rotor) {
        GeometryError::Overlap {
            first,
            second,
            tau,
            distance,
            needed,
        } => {
            println!("ball/rotor: Overlap of {first} and {second} at τ = {tau} (contact 0.9)");
            assert_eq!(
                (first.as_str(), second.as_str()),
                ("point_mass[0]", "rotor[0]")
            );
            assert!((tau - 0.9).abs() <= GRID_STEP);
            assert!(distance < needed);
        }
        e => panic!("ball/rotor: expected Overlap, got {e}"),
    }
}

/// Relative gap (B − C)/A left at the touch in `val_touching_moments_between_grid_nodes_are_rejected`:
/// far below the library's `MIN_RELATIVE_GAP` (1e-8), well above round-off (1e-16).
const TOUCH_GAP: f64 = 1e-12;

/// Regression test for a gap found in review: C(τ) rising to touch B(τ) half-way between two
/// grid nodes and falling back used to be accepted, although (B − C)/A drops to 1e-12 there.
/// The gap minima between nodes are now located and checked.
#[test]
fn val_touching_moments_between_grid_nodes_are_rejected() {
    use std::f64::consts::{FRAC_PI_2, TAU as TWO_PI};
    let (m, amp, period) = (0.5, 0.3, 2.0);
    let (box_xx, yz_gap) = box_xx_and_yz_gap();
    // s(τ) peaks half-way between two nodes, where 2 m s² = Iyy − Izz − TOUCH_GAP·A; there
    // A = Ixx + 2 m s² ≈ Ixx + (Iyy − Izz) of the box.
    let tau_touch = 0.5 + 0.5 * GRID_STEP;
    let a_at_touch = box_xx + yz_gap;
    let s_peak = ((yz_gap - TOUCH_GAP * a_at_touch) / (2.0 * m)).sqrt();
    let phase = FRAC_PI_2 - TWO_PI * tau_touch / period;
    let s = format!(
        "{{ kind = \"sine\", mean = {:?}, amplitude = {amp:?}, period = {period:?}, phase = {phase:?} }}",
        s_peak - amp
    );
    let text = box_with_y_pair(m, 0.05, &s);
    match MassModel::new(&parse_body(&text)) {
        Ok(g) => {
            let s = g.sample(tau_touch).expect("sample at the touch");
            let gap = (s.moments.b - s.moments.c) / s.moments.a;
            panic!(
                "accepted, with (B − C)/A = {gap:e} < {MIN_RELATIVE_GAP:e} at τ = {tau_touch}; Θ = {:e}",
                theta(&s.moments, &s.d_moments, G_NORM)
            );
        }
        Err(GeometryError::MomentsCoincide { tau, gap, .. }) => {
            println!("rejected: gap {gap:e} at τ = {tau}");
            assert!((tau - tau_touch).abs() <= GRID_STEP);
        }
        Err(e) => panic!("expected MomentsCoincide near τ = {tau_touch}, got {e}"),
    }
}
