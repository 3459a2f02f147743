//! A tabulated copy of the slow parameters A(τ), B(τ), C(τ), f(τ) for the integrators: the
//! mass geometry (an eigen-decomposition per call for a multibody body) is sampled once and
//! interpolated by 4-point Lagrange cubics.
//!
//! The profiles are smooth only between their breakpoints (ramp ends, spline knots), where a
//! derivative jumps. The table is therefore split into segments at the breakpoints, each with
//! its own uniform grid ending on the breakpoints, and a cubic never reaches across one. With
//! about [`TABLE_INTERVALS`] intervals on [0, K] in all, the error inside a segment is
//! Δτ⁴/24·|∂⁴/∂τ⁴| ≈ 1e-16·|∂⁴| for K = 1: below round-off for the shipped profiles, and
//! checked against the exact geometry in the tests (also for a body with ramps inside [0, K]).

use crate::mass_geometry::GeometryError;
use crate::mass_geometry::MassModel;
use crate::rigid_body::Moments;
use nalgebra::Vector3;

/// Intervals of the table over [0, K].
pub const TABLE_INTERVALS: usize = 4096;

/// The slow parameters frozen at one τ, in the form the integrators use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frozen {
    /// Principal moments.
    pub moments: Moments,
    /// (1/A, 1/B, 1/C).
    pub inv: [f64; 3],
    /// The paper's f in principal axes.
    pub f: [f64; 3],
}

impl Frozen {
    /// From moments and f.
    pub fn new(moments: Moments, f: [f64; 3]) -> Self {
        Self {
            moments,
            inv: [1.0 / moments.a, 1.0 / moments.b, 1.0 / moments.c],
            f,
        }
    }

    /// ω = I⁻¹G − εf, the angular velocity of the principal frame.
    pub fn omega(&self, g: &[f64; 3], eps: f64) -> [f64; 3] {
        [
            g[0] * self.inv[0] - eps * self.f[0],
            g[1] * self.inv[1] - eps * self.f[1],
            g[2] * self.inv[2] - eps * self.f[2],
        ]
    }

    /// dG/dt of the Liouville equation at these slow parameters: G × ω, ω = I⁻¹G − εf.
    pub fn rate(&self, g: &[f64; 3], eps: f64) -> [f64; 3] {
        let w = self.omega(g, eps);
        [
            g[1] * w[2] - g[2] * w[1],
            g[2] * w[0] - g[0] * w[2],
            g[0] * w[1] - g[1] * w[0],
        ]
    }
}

/// Smallest number of intervals of a segment (a cubic needs 4 nodes).
const MIN_SEGMENT_INTERVALS: usize = 3;

/// One smooth stretch [τ₀, τ₀ + n·step] of the table.
#[derive(Debug, Clone)]
struct Segment {
    tau0: f64,
    step: f64,
    /// Rows of [A, B, C, f1, f2, f3] at the n + 1 nodes.
    rows: Vec<[f64; 6]>,
}

impl Segment {
    fn end(&self) -> f64 {
        self.tau0 + self.step * (self.rows.len() - 1) as f64
    }

    fn interpolate(&self, tau: f64) -> [f64; 6] {
        let n = self.rows.len();
        let x = (tau - self.tau0) / self.step;
        // First of the 4 nodes: the interval holding x, one node to the left, kept inside.
        let i = (x.floor() as isize - 1).clamp(0, n as isize - 4) as usize;
        let u = x - i as f64; // position relative to node i, nodes at 0, 1, 2, 3
        let (u0, u1, u2, u3) = (u, u - 1.0, u - 2.0, u - 3.0);
        let w = [
            -u1 * u2 * u3 / 6.0,
            u0 * u2 * u3 / 2.0,
            -u0 * u1 * u3 / 2.0,
            u0 * u1 * u2 / 6.0,
        ];
        let mut out = [0.0; 6];
        for (k, wk) in w.iter().enumerate() {
            let r = &self.rows[i + k];
            for c in 0..6 {
                out[c] += wk * r[c];
            }
        }
        out
    }
}

/// A, B, C, f1, f2, f3 on uniform grids between the breakpoints of the profiles.
#[derive(Debug, Clone)]
pub struct SlowTable {
    segments: Vec<Segment>,
}

impl SlowTable {
    /// Samples the mass geometry on [0, K] (K = the model's horizon).
    pub fn new(model: &MassModel) -> Result<Self, GeometryError> {
        let k = model.horizon();
        let mut cuts = vec![0.0];
        cuts.extend(model.breakpoints());
        cuts.push(k);
        let mut segments = Vec::with_capacity(cuts.len() - 1);
        for w in cuts.windows(2) {
            let (a, b) = (w[0], w[1]);
            let n =
                ((TABLE_INTERVALS as f64 * (b - a) / k).ceil() as usize).max(MIN_SEGMENT_INTERVALS);
            let step = (b - a) / n as f64;
            let rows = (0..=n)
                .map(|i| {
                    // The last node sits exactly on the breakpoint, evaluated from the left
                    // segment's side by continuity of the tabulated quantities.
                    let tau = if i == n { b } else { a + step * i as f64 };
                    let s = model.sample(tau)?;
                    let m = s.moments;
                    Ok([m.a, m.b, m.c, s.f.x, s.f.y, s.f.z])
                })
                .collect::<Result<Vec<_>, GeometryError>>()?;
            segments.push(Segment {
                tau0: a,
                step,
                rows,
            });
        }
        Ok(Self { segments })
    }

    /// A table holding one constant state (a rigid body, or any frozen geometry).
    pub fn constant(moments: Moments, f: Vector3<f64>) -> Self {
        let row = [moments.a, moments.b, moments.c, f.x, f.y, f.z];
        Self {
            segments: vec![Segment {
                tau0: 0.0,
                step: 1.0,
                rows: vec![row; 4],
            }],
        }
    }

    /// Every node: (segment index, τ, [A, B, C, f1, f2, f3]). Within a segment the nodes are
    /// uniform and the table is the 4-point Lagrange cubic through them (see `interpolate`).
    pub fn nodes(&self) -> Vec<(usize, f64, [f64; 6])> {
        self.segments
            .iter()
            .enumerate()
            .flat_map(|(k, s)| {
                s.rows
                    .iter()
                    .enumerate()
                    .map(move |(i, r)| (k, s.tau0 + s.step * i as f64, *r))
            })
            .collect()
    }

    /// Slow-time span covered by the table's nodes.
    pub fn span(&self) -> (f64, f64) {
        let first = &self.segments[0];
        (first.tau0, self.segments[self.segments.len() - 1].end())
    }

    /// Interpolated [A, B, C, f1, f2, f3] at τ: the cubic of the segment holding τ (the end
    /// segments' cubics extend past the span).
    pub fn interpolate(&self, tau: f64) -> [f64; 6] {
        // Segments are few (one per breakpoint); the last whose start is ≤ τ holds τ.
        let idx = self
            .segments
            .partition_point(|s| s.tau0 <= tau)
            .saturating_sub(1);
        self.segments[idx].interpolate(tau)
    }

    /// The frozen parameters at τ. The moments keep their order: the table was built from a
    /// validated geometry whose gaps exceed the interpolation error by many orders.
    pub fn frozen(&self, tau: f64) -> Frozen {
        let v = self.interpolate(tau);
        let moments = Moments {
            a: v[0],
            b: v[1],
            c: v[2],
        };
        Frozen::new(moments, [v[3], v[4], v[5]])
    }
}
