//! Mass geometry over slow time τ: system centre of mass, inertia tensor about it and its
//! τ-derivative, principal moments A > B > C and axes, internal angular momentum g and the
//! paper's f = I⁻¹g/ε in principal axes.
//!
//! ## Model
//! The base frame is the frame of the base rigid body. Parts move relative to it: point masses
//! (solid balls that translate without turning) at r_i(τ), and axisymmetric rotors at fixed
//! places spinning at φ_j(τ) about fixed axes n_j. With τ = εt every relative velocity is
//! ε·d/dτ, so the internal angular momentum about the centre of mass c, relative to the base,
//! is g = ε·h with
//!
//! h = Σ_i m_i (r_i − c) × r_i' + Σ_j J_j φ_j' n_j     (′ = d/dτ; Σ m (r − c) = 0 removes c').
//!
//! Own inertias come from parry's mass properties (base shape, balls, hollow cylinders).
//!
//! The body frame of the theory is the principal frame, I = R Λ Rᵀ with Λ = diag(A, B, C),
//! A > B > C, the columns of R the principal axes in base axes. If the parts' motion turns the
//! principal axes relative to the base, R' = R W with W skew and (perturbation theory of a
//! symmetric matrix with distinct eigenvalues) W_ji = v_jᵀ I' v_i / (λ_i − λ_j). The frame then
//! turns at ε·w, w = vee(W), relative to the base, and the angular momentum of the parts
//! relative to the principal frame is ε(Rᵀh − Λ w). Hence, in principal axes,
//!
//! f = Λ⁻¹ Rᵀ h − w,
//!
//! which is the paper's f = I⁻¹g/ε with g taken relative to the principal frame Cxyz.
//! Principal moments move as λ_i' = v_iᵀ I' v_i.
//!
//! ## Sign of the principal axes
//! At τ = 0 each axis points so that its largest base component is positive; the third axis
//! is then v1 × v2 (right-handed). For τ > 0 the axes follow by continuity over a grid of
//! [`GRID_INTERVALS`] intervals of [0, K], which is also where distinct, ordered moments and
//! non-overlapping parts are checked.
//!
//! ## References
//! - Bao & Neishtadt, Sect. 1, eqs. (1)–(4).
//! - E. J. Routh, *Advanced dynamics of a system of rigid bodies*, Ch. 1.
//! - T. Kato, *Perturbation theory for linear operators*, II §1 (eigenvector derivatives).

use crate::body::{AbstractSource, Body, BodySpec, Kind, PathSpec, Shape, GRID_INTERVALS};
use crate::rigid_body::{inertia_from_six, Moments};
use nalgebra::{Matrix3, Rotation3, SymmetricEigen, Vector3};
use parry3d_f64::mass_properties::MassProperties;
use parry3d_f64::math::{Pose, Vector as PVec};
use parry3d_f64::shape::SharedShape;

/// Smallest relative gap (λ_i − λ_{i+1})/λ_1 accepted between principal moments: below it the
/// principal axes computed in f64 carry errors of order ε_mach/gap ≳ 1e-8, and the theory
/// (which needs distinct moments) is meaningless anyway.
pub const MIN_RELATIVE_GAP: f64 = 1e-8;

/// Smallest |cos| between an axis and itself at the previous grid node: 0.5 (60°). Below it the
/// axes were exchanged, i.e. two moments crossed between the nodes.
const MIN_AXIS_CONTINUITY: f64 = 0.5;

/// The mass geometry at some τ violates the theory's assumptions.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// Principal moments coincide (closer than the named relative gap) at τ.
    #[error("principal moments (A, B, C) = ({}, {}, {}) at τ = {} are not distinct (relative gap {} < {}); the theory needs A > B > C throughout [0, K]", short(*a), short(*b), short(*c), short(*tau), short(*gap), short(*min_gap))]
    MomentsCoincide {
        /// Slow time.
        tau: f64,
        /// A.
        a: f64,
        /// B.
        b: f64,
        /// C.
        c: f64,
        /// The smallest relative gap found.
        gap: f64,
        /// The threshold.
        min_gap: f64,
    },
    /// Principal axes exchange their order between two grid points (the moments crossed).
    #[error("principal axes change order between τ = {tau0} and τ = {tau1} (moments cross); the theory needs A > B > C throughout [0, K]")]
    MomentsCross {
        /// Last good τ.
        tau0: f64,
        /// First τ with the axes exchanged.
        tau1: f64,
    },
    /// Abstract moments not ordered A > B > C > 0.
    #[error("abstract moments (A, B, C) = ({}, {}, {}) at τ = {} must be positive and ordered A > B > C", short(*a), short(*b), short(*c), short(*tau))]
    AbstractOrder {
        /// Slow time.
        tau: f64,
        /// A.
        a: f64,
        /// B.
        b: f64,
        /// C.
        c: f64,
    },
    /// A base whose mass (density × volume) is zero: the density too small for the shape's
    /// volume in f64 (a base needs a mass).
    #[error("the base's mass (density × volume) is zero in f64: density {} is too small for the shape's volume (a mass below about 1e-308 is read as none)", short(*density))]
    ZeroBaseMass {
        /// The density given.
        density: f64,
    },
    /// A value that is not finite.
    #[error("{what} is not finite at τ = {}", short(*tau))]
    NotFinite {
        /// The quantity.
        what: String,
        /// Slow time.
        tau: f64,
    },
    /// Two shapes of the links (or a link's and the base's) intersect.
    #[error("{first} and {second} intersect at τ = {} (their shapes, checked by parry; a link and its parent may touch)", short(*tau))]
    ShapesIntersect {
        /// The first link (or `base`).
        first: String,
        /// The second.
        second: String,
        /// Slow time.
        tau: f64,
    },
    /// A model's loop closure that the schedule breaks.
    #[error("{element} does not hold under the schedule: at τ = {} its two points are {} apart{} (more than {}); schedule the loop's joints so that it closes", short(*tau), short(*gap), if *turned { " or its bodies turned relative to each other" } else { "" }, short(*tol))]
    ClosureBroken {
        /// The equality, with its file and line.
        element: String,
        /// Slow time of the first grid node where it does not hold.
        tau: f64,
        /// The distance of its two points there (a weld: the larger of it and the turn in
        /// rad times the model's size).
        gap: f64,
        /// The largest accepted.
        tol: f64,
        /// A weld whose bodies turned.
        turned: bool,
    },
    /// Two parts overlap.
    #[error("{first} and {second} overlap at τ = {} (distance {} < {})", short(*tau), short(*distance), short(*needed))]
    Overlap {
        /// Field of the first part.
        first: String,
        /// Field of the second part.
        second: String,
        /// Slow time.
        tau: f64,
        /// Distance found (between centres, or ball centre to rotor surface).
        distance: f64,
        /// Distance needed.
        needed: f64,
    },
}

impl GeometryError {
    /// A stable identifier, e.g. `geometry.moments_cross`.
    pub fn kind(&self) -> &'static str {
        match self {
            GeometryError::MomentsCoincide { .. } => "geometry.moments_coincide",
            GeometryError::MomentsCross { .. } => "geometry.moments_cross",
            GeometryError::AbstractOrder { .. } => "geometry.abstract_order",
            GeometryError::NotFinite { .. } => "geometry.not_finite",
            GeometryError::ZeroBaseMass { .. } => "geometry.zero_base_mass",
            GeometryError::Overlap { .. } => "geometry.overlap",
            GeometryError::ShapesIntersect { .. } => "geometry.shapes_intersect",
            GeometryError::ClosureBroken { .. } => "geometry.closure_broken",
        }
    }
}

use crate::text::short;

/// |r|² E − r rᵀ: the inertia of a unit point mass at r about the origin.
fn point_inertia(r: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::identity() * r.norm_squared() - r * r.transpose()
}

/// d/dτ of |r|² E − r rᵀ.
fn point_inertia_rate(r: &Vector3<f64>, dr: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::identity() * (2.0 * r.dot(dr)) - dr * r.transpose() - r * dr.transpose()
}

fn to_na(v: PVec) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// Rotation taking +y to `axis` (normalised).
fn rotation_from_y(axis: &[f64; 3]) -> Rotation3<f64> {
    // Validated: a finite, non-zero direction.
    let a = crate::body::unit_vector(axis).unwrap_or_else(Vector3::y);
    Rotation3::rotation_between(&Vector3::y(), &a).unwrap_or_else(|| {
        // axis = −y: a half turn about x.
        Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
    })
}

/// Mass, centre and inertia about the centre (base axes) of a rigid piece.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidMass {
    /// Mass.
    pub mass: f64,
    /// Centre of mass in base axes.
    pub center: Vector3<f64>,
    /// Inertia about the centre of mass, base axes.
    pub inertia: Matrix3<f64>,
}

impl RigidMass {
    fn from_parry_along(mp: &MassProperties, axis: &[f64; 3]) -> Self {
        let r = rotation_from_y(axis);
        let pi = to_na(mp.principal_inertia());
        // parry's cylinder/capsule inertia is diagonal along its own y axis.
        let local = Matrix3::from_diagonal(&pi);
        Self {
            mass: mp.mass(),
            center: r * to_na(mp.local_com),
            inertia: r.matrix() * local * r.matrix().transpose(),
        }
    }
}

/// Mass properties of the base from its description.
pub fn base_mass(spec: &BodySpec) -> Option<RigidMass> {
    let base = spec.base.as_ref()?;
    if let Some(mp) = &base.mass_properties {
        return Some(RigidMass {
            mass: mp.mass,
            center: Vector3::from(mp.center),
            inertia: inertia_from_six(&mp.inertia),
        });
    }
    Some(shape_mass(base.shape.as_ref()?, base.density?))
}

/// Mass, centre and inertia of a parry shape of `density` centred at the origin.
fn shape_mass(shape: &Shape, density: f64) -> RigidMass {
    let y = [0.0, 1.0, 0.0];
    match shape {
        Shape::Cuboid { half_extents } => RigidMass::from_parry_along(
            &MassProperties::from_cuboid(density, PVec::from_array(*half_extents)),
            &y,
        ),
        Shape::Ball { radius } => {
            RigidMass::from_parry_along(&MassProperties::from_ball(density, *radius), &y)
        }
        Shape::Cylinder {
            half_height,
            radius,
            axis,
        } => RigidMass::from_parry_along(
            &MassProperties::from_cylinder(density, *half_height, *radius),
            axis,
        ),
        Shape::Capsule {
            half_height,
            radius,
            axis,
        } => RigidMass::from_parry_along(
            &MassProperties::from_capsule(
                density,
                PVec::new(0.0, -*half_height, 0.0),
                PVec::new(0.0, *half_height, 0.0),
                *radius,
            ),
            axis,
        ),
    }
}

/// Position and its first two τ-derivatives of a point mass at τ, base axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointState {
    /// r(τ).
    pub r: Vector3<f64>,
    /// r'(τ).
    pub dr: Vector3<f64>,
    /// r''(τ).
    pub ddr: Vector3<f64>,
}

/// Evaluates a path at τ.
pub fn path_state(path: &PathSpec, tau: f64) -> PointState {
    match path {
        PathSpec::Line {
            offset,
            direction,
            s,
        } => {
            let d = crate::body::unit_vector(direction).unwrap_or_else(Vector3::x);
            let p = s.sample(tau);
            PointState {
                r: Vector3::from(*offset) + d * p.value,
                dr: d * p.d1,
                ddr: d * p.d2,
            }
        }
        PathSpec::Curve { x, y, z } => {
            let (x, y, z) = (x.sample(tau), y.sample(tau), z.sample(tau));
            PointState {
                r: Vector3::new(x.value, y.value, z.value),
                dr: Vector3::new(x.d1, y.d1, z.d1),
                ddr: Vector3::new(x.d2, y.d2, z.d2),
            }
        }
    }
}

/// Own inertia of an axisymmetric rotor: (axial J, transverse J_t) about its centre, from
/// parry's cylinder mass properties (outer minus inner cylinder).
pub fn rotor_inertia(mass: f64, radius: f64, inner_radius: f64, half_length: f64) -> (f64, f64) {
    let volume =
        std::f64::consts::PI * (radius * radius - inner_radius * inner_radius) * 2.0 * half_length;
    let density = mass / volume;
    let outer =
        to_na(MassProperties::from_cylinder(density, half_length, radius).principal_inertia());
    let inner = if inner_radius > 0.0 {
        to_na(MassProperties::from_cylinder(density, half_length, inner_radius).principal_inertia())
    } else {
        Vector3::zeros()
    };
    // Along parry's cylinder axis (y) and across it (x).
    (outer.y - inner.y, outer.x - inner.x)
}

/// Principal frame quantities of a multibody body at τ, in base axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Total mass.
    pub mass: f64,
    /// System centre of mass.
    pub com: Vector3<f64>,
    /// dc/dτ.
    pub d_com: Vector3<f64>,
    /// Inertia tensor about the centre of mass.
    pub inertia: Matrix3<f64>,
    /// dI/dτ.
    pub d_inertia: Matrix3<f64>,
    /// Principal axes as columns (R: principal → base), right-handed.
    pub axes: Matrix3<f64>,
    /// w = vee(RᵀR'): the turning rate of the principal frame relative to the base per unit τ,
    /// principal axes.
    pub axes_rate: Vector3<f64>,
    /// h = g/ε, internal angular momentum about the centre of mass relative to the base, per unit
    /// ε, base axes.
    pub h: Vector3<f64>,
}

/// The state of a body at t = 0 in world axes, as the full-dynamics engines start it. World =
/// principal frame at t = 0 and the system centre of mass at the origin at rest: the base turns
/// at ω = I⁻¹(G − εh) and every point moves with the base's velocity field plus its prescribed
/// relative velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldStart {
    /// Base attitude Q = Rᵀ (base → world).
    pub q: Matrix3<f64>,
    /// Position of the base's origin.
    pub x_base: Vector3<f64>,
    /// Angular velocity of the base, world axes.
    pub omega: Vector3<f64>,
    /// Velocity of the base's origin.
    pub v_origin: Vector3<f64>,
}

impl WorldStart {
    /// The start of a body whose principal frame at τ = 0 is `fr`, with G = `g0` in principal
    /// axes, at ε.
    pub fn new(fr: &Frame, g0: &Vector3<f64>, eps: f64) -> Result<Self, GeometryError> {
        let q = fr.axes.transpose();
        let x_base = -(q * fr.com);
        let g_base = fr.axes * g0;
        let inv = fr.inertia.try_inverse().ok_or(GeometryError::NotFinite {
            what: "inverse inertia".to_owned(),
            tau: 0.0,
        })?;
        let omega = q * (inv * (g_base - fr.h * eps));
        // Base-origin velocity with zero total momentum: v_o = ω × (x_o − c) − ε Q c'.
        let v_origin = omega.cross(&x_base) - q * fr.d_com * eps;
        Ok(Self {
            q,
            x_base,
            omega,
            v_origin,
        })
    }

    /// The base's velocity field at the world point `x`.
    pub fn velocity(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.v_origin + self.omega.cross(&(x - self.x_base))
    }
}

/// Everything the reduced model and the theory need at one τ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeometrySample {
    /// Slow time.
    pub tau: f64,
    /// Principal moments A > B > C.
    pub moments: Moments,
    /// (A', B', C').
    pub d_moments: Vector3<f64>,
    /// The paper's f in principal axes (the equation uses εf).
    pub f: Vector3<f64>,
    /// Base-frame details, for a multibody body.
    pub frame: Option<Frame>,
}

/// A multibody body's mass geometry: base plus parts, validated over [0, K].
#[derive(Debug, Clone)]
pub struct MultibodyGeometry {
    base: RigidMass,
    points: Vec<(f64, f64, PathSpec)>,
    /// Each ball's own (isotropic) moment of inertia, parry's for a solid ball.
    point_own: Vec<f64>,
    rotors: Vec<RotorPart>,
    /// The links in tree order (a parent before its children).
    links: Vec<crate::kinematics::Link>,
    /// Per link (tree order): its field (`link[i] 'name'`) and its shape with the shape's pose
    /// in the link frame, if it has one (explicit mass properties have none).
    link_shapes: Vec<(String, Option<(SharedShape, Pose)>)>,
    /// Per link (tree order): its name in the file.
    link_names: Vec<String>,
    /// The base's shape, if it has one.
    base_shape: Option<SharedShape>,
    horizon: f64,
    /// Principal axes at the grid nodes, followed by continuity from τ = 0.
    grid_axes: Vec<Matrix3<f64>>,
    /// The model's loop closures with their links' indices (tree order; `None`: the base).
    closures: Vec<(crate::body::import::Closure, Option<usize>, Option<usize>)>,
    /// The model's size at zero coordinates (the farthest link frame, or closure point, from
    /// the base's origin): the scale of a closure's tolerance.
    extent: f64,
}

#[derive(Debug, Clone)]
struct RotorPart {
    mass: f64,
    position: Vector3<f64>,
    axis: Vector3<f64>,
    inertia: Matrix3<f64>,
    axial: f64,
    radius: f64,
    half_length: f64,
    spin: crate::body::Profile,
}

/// The abstract kind: moments and f given directly, or an inertia history from a table.
#[derive(Debug, Clone)]
pub struct AbstractGeometry {
    spec: crate::body::AbstractBody,
    horizon: f64,
    /// For a table: principal axes at the grid nodes, followed by continuity from τ = 0.
    grid_axes: Vec<Matrix3<f64>>,
}

/// The mass geometry of either kind of body.
#[derive(Debug, Clone)]
pub enum MassModel {
    /// Base plus parts.
    Multibody(Box<MultibodyGeometry>),
    /// Given directly.
    Abstract(Box<AbstractGeometry>),
}

/// Sorted eigen-decomposition of a symmetric 3×3 matrix: values descending, vectors as columns.
fn sorted_eigen(m: &Matrix3<f64>) -> ([f64; 3], Matrix3<f64>) {
    let eig = SymmetricEigen::new(*m);
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&i, &j| eig.eigenvalues[j].total_cmp(&eig.eigenvalues[i]));
    let vals = [
        eig.eigenvalues[idx[0]],
        eig.eigenvalues[idx[1]],
        eig.eigenvalues[idx[2]],
    ];
    let vecs = Matrix3::from_columns(&[
        eig.eigenvectors.column(idx[0]).into_owned(),
        eig.eigenvectors.column(idx[1]).into_owned(),
        eig.eigenvectors.column(idx[2]).into_owned(),
    ]);
    (vals, vecs)
}

/// Components within this relative distance of the largest count as tied for the sign rule
/// (round-off of the eigenvectors is ~1e-15; a description rotated by exactly 45° ties).
const AXIS_SIGN_TIE: f64 = 1e-9;

/// Canonical signs: the largest base component of v1, v2 positive (among components tied
/// within [`AXIS_SIGN_TIE`], the first of x, y, z); v3 = v1 × v2.
fn canonical_axes(v: &Matrix3<f64>) -> Matrix3<f64> {
    let fix = |c: Vector3<f64>| {
        let big = c.amax();
        let k = (0..3)
            .find(|&k| c[k].abs() >= big * (1.0 - AXIS_SIGN_TIE))
            .unwrap_or(0);
        if c[k] < 0.0 {
            -c
        } else {
            c
        }
    };
    let v1 = fix(v.column(0).into_owned());
    let v2 = fix(v.column(1).into_owned());
    Matrix3::from_columns(&[v1, v2, v1.cross(&v2)])
}

/// Signs of v1, v2 aligned with `reference`; v3 = v1 × v2. Returns the axes and the smaller
/// |cos| of v1, v2 with their references.
fn aligned_axes(v: &Matrix3<f64>, reference: &Matrix3<f64>) -> (Matrix3<f64>, f64) {
    let mut cols = [v.column(0).into_owned(), v.column(1).into_owned()];
    let mut worst: f64 = 1.0;
    for (i, c) in cols.iter_mut().enumerate() {
        let d = c.dot(&reference.column(i));
        worst = worst.min(d.abs());
        if d < 0.0 {
            *c = -*c;
        }
    }
    (
        Matrix3::from_columns(&[cols[0], cols[1], cols[0].cross(&cols[1])]),
        worst,
    )
}

/// Bisection steps locating a minimum of a moment gap inside one grid interval: 2⁻⁶⁰ of the
/// interval, below the resolution of τ in f64.
const GAP_MINIMUM_BISECTIONS: usize = 60;

/// A principal-moment gap (A − B or B − C) can dip below [`MIN_RELATIVE_GAP`] between two grid
/// nodes and rise again without the axes exchanging. Wherever the gap's exact τ-derivative
/// changes sign from − to + inside an interval, the minimum is located by bisection on that
/// sign and checked by `sample` (which applies the same threshold).
fn check_gap_minima(
    sample: impl Fn(f64) -> Result<GeometrySample, GeometryError>,
    horizon: f64,
) -> Result<(), GeometryError> {
    let rates = |s: &GeometrySample| [s.d_moments.x - s.d_moments.y, s.d_moments.y - s.d_moments.z];
    let tau_at = |n: usize| horizon * n as f64 / GRID_INTERVALS as f64;
    let mut prev = rates(&sample(0.0)?);
    for n in 1..=GRID_INTERVALS {
        let cur = rates(&sample(tau_at(n))?);
        for k in 0..2 {
            if prev[k] < 0.0 && cur[k] > 0.0 {
                let (mut lo, mut hi) = (tau_at(n - 1), tau_at(n));
                for _ in 0..GAP_MINIMUM_BISECTIONS {
                    let mid = 0.5 * (lo + hi);
                    if rates(&sample(mid)?)[k] < 0.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                sample(0.5 * (lo + hi))?;
            }
        }
        prev = cur;
    }
    Ok(())
}

/// Checks the relative gap min(A − B, B − C)/A against [`MIN_RELATIVE_GAP`] (values sorted
/// descending), and returns the moments.
fn checked_moments(tau: f64, vals: [f64; 3]) -> Result<Moments, GeometryError> {
    let gap = ((vals[0] - vals[1]).min(vals[1] - vals[2])) / vals[0];
    if gap.is_nan() || gap < MIN_RELATIVE_GAP {
        return Err(GeometryError::MomentsCoincide {
            tau,
            a: vals[0],
            b: vals[1],
            c: vals[2],
            gap,
            min_gap: MIN_RELATIVE_GAP,
        });
    }
    Moments::new(vals[0], vals[1], vals[2]).map_err(|e| GeometryError::AbstractOrder {
        tau,
        a: e.a,
        b: e.b,
        c: e.c,
    })
}

/// The body's links as the kinematics' tree, a parent before its children, with the mass of
/// each (a shape with a density at its offset, or explicit mass properties) in its frame.
fn tree_links(spec: &BodySpec) -> Result<Vec<crate::kinematics::Link>, GeometryError> {
    use crate::body::{JointSpec, LinkSpec};
    use crate::kinematics::{Link, Motion};
    let order = crate::body::link_order(&spec.link);
    let axis = |a: &[f64; 3]| crate::body::unit_vector(a).unwrap_or_else(Vector3::z);
    order
        .iter()
        .map(|&(i, parent)| {
            let l: &LinkSpec = &spec.link[i];
            let m = link_mass(l).ok_or_else(|| GeometryError::NotFinite {
                what: format!("link[{i}] mass properties"),
                tau: 0.0,
            })?;
            let (anchor, motion) = match &l.joint {
                JointSpec::Revolute {
                    anchor,
                    axis: a,
                    angle,
                } => (
                    anchor,
                    Motion::Revolute {
                        axis: axis(a),
                        angle: angle.clone(),
                    },
                ),
                JointSpec::Prismatic {
                    anchor,
                    axis: a,
                    displacement,
                } => (
                    anchor,
                    Motion::Prismatic {
                        axis: axis(a),
                        displacement: displacement.clone(),
                    },
                ),
                JointSpec::Spherical { anchor, rotation } => (
                    anchor,
                    Motion::Spherical {
                        rotation: rotation.clone(),
                    },
                ),
                JointSpec::Fixed { anchor } => (anchor, Motion::Fixed),
            };
            Ok(Link {
                parent,
                anchor: Vector3::from(*anchor),
                motion,
                mass: m.mass,
                center: m.center,
                inertia: m.inertia,
            })
        })
        .collect()
}

/// Largest distance, relative to the model's size, between the two points of a loop closure
/// still taken as closed: a schedule that closes the loop exactly (coupled joints, a
/// parallelogram) leaves rounding (~1e-15); 1e-9 leaves room for angles computed by a solver
/// and written to ten digits.
pub const CLOSURE_TOL: f64 = 1e-9;

/// The model's size at zero coordinates: the farthest link frame or closure point from the
/// base's origin (at least the smallest positive number, so that a tolerance scaled by it is
/// positive).
fn closure_extent(
    links: &[crate::kinematics::Link],
    closures: &[(crate::body::import::Closure, Option<usize>, Option<usize>)],
) -> f64 {
    let mut origin: Vec<Vector3<f64>> = Vec::with_capacity(links.len());
    for l in links {
        let up = l.parent.map_or(Vector3::zeros(), |p| origin[p]);
        origin.push(up + l.anchor);
    }
    let at = |k: Option<usize>| k.map_or(Vector3::zeros(), |i| origin[i]);
    let far = origin.iter().map(|o| o.norm());
    let points = closures.iter().flat_map(|(c, k1, k2)| {
        [
            (at(*k1) + Vector3::from(c.point1)).norm(),
            (at(*k2) + Vector3::from(c.point2)).norm(),
        ]
    });
    far.chain(points).fold(f64::MIN_POSITIVE, f64::max)
}

/// A body shape as parry's, with the rotation of its own frame (cylinder and capsule along
/// parry's y, turned to their `axis`).
fn parry_shape(shape: &Shape) -> (SharedShape, Matrix3<f64>) {
    match shape {
        Shape::Cuboid { half_extents: h } => {
            (SharedShape::cuboid(h[0], h[1], h[2]), Matrix3::identity())
        }
        Shape::Ball { radius } => (SharedShape::ball(*radius), Matrix3::identity()),
        Shape::Cylinder {
            half_height,
            radius,
            axis,
        } => (
            SharedShape::cylinder(*half_height, *radius),
            *rotation_from_y(axis).matrix(),
        ),
        Shape::Capsule {
            half_height,
            radius,
            axis,
        } => (
            SharedShape::capsule_y(*half_height, *radius),
            *rotation_from_y(axis).matrix(),
        ),
    }
}

/// parry's pose of the rotation `r` (a rotation matrix) and the translation `x`.
fn pose(r: &Matrix3<f64>, x: &Vector3<f64>) -> Pose {
    let m = parry3d_f64::math::Matrix::from_cols(
        PVec::new(r[(0, 0)], r[(1, 0)], r[(2, 0)]),
        PVec::new(r[(0, 1)], r[(1, 1)], r[(2, 1)]),
        PVec::new(r[(0, 2)], r[(1, 2)], r[(2, 2)]),
    );
    Pose::from_parts(
        PVec::new(x.x, x.y, x.z),
        parry3d_f64::math::Rotation::from_mat3(&m).normalize(),
    )
}

/// A link's mass, centre and inertia about the centre in its own frame.
fn link_mass(l: &crate::body::LinkSpec) -> Option<RigidMass> {
    if let Some(mp) = &l.mass_properties {
        return Some(RigidMass {
            mass: mp.mass,
            center: Vector3::from(mp.center),
            inertia: inertia_from_six(&mp.inertia),
        });
    }
    let m = shape_mass(l.shape.as_ref()?, l.density?);
    Some(RigidMass {
        center: m.center + Vector3::from(l.offset),
        ..m
    })
}

/// A hasher for the balls' cell indices: a multiply–rotate mix of each coordinate (SipHash,
/// the default, cost a third of `predict` on a thousand balls; no key here comes from outside).
#[derive(Default)]
struct CellHasher(u64);

impl std::hash::Hasher for CellHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.write_u64(u64::from(*b));
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(23) ^ x).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }
    fn write_i64(&mut self, x: i64) {
        self.write_u64(x as u64);
    }
}

impl MultibodyGeometry {
    /// Builds the geometry of a validated multibody body and checks it over [0, K].
    pub fn new(body: &Body) -> Result<Self, GeometryError> {
        let spec = &body.spec;
        let base = base_mass(spec).ok_or(GeometryError::NotFinite {
            what: "base mass properties".to_owned(),
            tau: 0.0,
        })?;
        // density × volume and the inertia must be representable (parry stores an infinite mass
        // as a zero inverse mass, which would silently remove the base).
        // A base given mass 0 keeps a tensor (a model's placeholder, as MuJoCo reads it); a
        // shape's mass must be positive (parry gives an infinite mass as 0).
        let placeholder = spec
            .base
            .as_ref()
            .and_then(|b| b.mass_properties.as_ref())
            .is_some_and(|mp| mp.mass == 0.0);
        if base.mass == 0.0 && !placeholder {
            // parry stores an infinite mass as 0 too: only a product that is 0 is "zero".
            let shape = spec
                .base
                .as_ref()
                .and_then(|b| b.shape.as_ref().zip(b.density));
            if let Some((shape, density)) = shape {
                if (density * shape_mass(shape, 1.0).mass).is_finite() {
                    return Err(GeometryError::ZeroBaseMass { density });
                }
            }
        }
        let massive = base.mass > 0.0 || (placeholder && base.mass == 0.0);
        if !(base.mass.is_finite() && massive && base.inertia.iter().all(|x| x.is_finite())) {
            return Err(GeometryError::NotFinite {
                what: format!(
                    "base mass ({}) or inertia (density × volume)",
                    short(base.mass)
                ),
                tau: 0.0,
            });
        }
        let points = spec
            .point_mass
            .iter()
            .map(|p| (p.mass, p.radius, p.path.clone()))
            .collect();
        let rotors = spec
            .rotor
            .iter()
            .map(|r| {
                let axis = crate::body::unit_vector(&r.axis).unwrap_or_else(Vector3::y);
                let (axial, transverse) =
                    rotor_inertia(r.mass, r.radius, r.inner_radius, r.half_length);
                let inertia = Matrix3::identity() * transverse
                    + axis * axis.transpose() * (axial - transverse);
                RotorPart {
                    mass: r.mass,
                    position: Vector3::from(r.position),
                    axis,
                    inertia,
                    axial,
                    radius: r.radius,
                    half_length: r.half_length,
                    spin: r.spin.clone(),
                }
            })
            .collect();
        let point_own = spec
            .point_mass
            .iter()
            .map(|p| {
                MassProperties::from_ball(
                    p.mass / (4.0 / 3.0 * std::f64::consts::PI * p.radius.powi(3)),
                    p.radius,
                )
                .principal_inertia()
                .x
            })
            .collect();
        let links = tree_links(spec)?;
        let link_shapes = crate::body::link_order(&spec.link)
            .iter()
            .map(|&(i, _)| {
                let l = &spec.link[i];
                let shape = l.shape.as_ref().map(|sh| {
                    let (shape, rot) = parry_shape(sh);
                    (shape, pose(&rot, &Vector3::from(l.offset)))
                });
                (format!("link[{i}] '{}'", l.name), shape)
            })
            .collect();
        let link_names = crate::body::link_order(&spec.link)
            .iter()
            .map(|&(i, _)| spec.link[i].name.clone())
            .collect();
        let base_shape = spec
            .base
            .as_ref()
            .and_then(|b| b.shape.as_ref())
            .map(|sh| parry_shape(sh).0);
        let index = |name: &str| {
            let names: &Vec<String> = &link_names;
            names.iter().position(|n| n == name)
        };
        let closures: Vec<_> = spec
            .closures
            .iter()
            .map(|c| (c.clone(), index(&c.link1), index(&c.link2)))
            .collect();
        let extent = closure_extent(&links, &closures);
        let mut g = Self {
            base,
            points,
            point_own,
            rotors,
            links,
            link_shapes,
            link_names,
            base_shape,
            horizon: spec.experiment.horizon,
            grid_axes: Vec::new(),
            closures,
            extent,
        };
        g.follow_axes()?;
        Ok(g)
    }

    /// Slow-time horizon K.
    pub fn horizon(&self) -> f64 {
        self.horizon
    }

    /// The links in tree order (a parent before its children), as the kinematics walks them.
    pub fn links(&self) -> &[crate::kinematics::Link] {
        &self.links
    }

    /// The name of link `i` (tree order).
    pub fn link_name(&self, i: usize) -> &str {
        self.link_names.get(i).map_or("link", |n| n.as_str())
    }

    /// How the file names link `i` (tree order): `link[k] 'name'`.
    pub fn link_label(&self, i: usize) -> &str {
        self.link_shapes.get(i).map_or("link", |(l, _)| l.as_str())
    }

    /// Walks the grid: checks finite values, distinct moments, no axis exchange, no overlap;
    /// records the principal axes at every node.
    fn follow_axes(&mut self) -> Result<(), GeometryError> {
        self.grid_axes = follow_principal_axes(
            |tau| {
                self.check_overlaps(tau)?;
                self.check_closures(tau)?;
                let (com, _, inertia, _, _) = self.inertia_about_com(tau);
                if !com.iter().all(|x| x.is_finite()) {
                    return Err(GeometryError::NotFinite {
                        what: "inertia tensor".to_owned(),
                        tau,
                    });
                }
                Ok(inertia)
            },
            self.horizon,
        )?;
        check_gap_minima(|tau| self.sample(tau), self.horizon)
    }

    /// Every loop closure holds at τ: its two points within [`CLOSURE_TOL`] of the model's
    /// size of each other, a weld's links without a relative turn.
    fn check_closures(&self, tau: f64) -> Result<(), GeometryError> {
        if self.closures.is_empty() {
            return Ok(());
        }
        let st = crate::kinematics::states(&self.links, tau);
        let frame = |k: Option<usize>| {
            k.map_or((Matrix3::identity(), Vector3::zeros()), |i| {
                (st[i].rotation, st[i].origin)
            })
        };
        let tol = CLOSURE_TOL * self.extent;
        for (c, k1, k2) in &self.closures {
            let ((r1, o1), (r2, o2)) = (frame(*k1), frame(*k2));
            let gap =
                (o1 + r1 * Vector3::from(c.point1) - o2 - r2 * Vector3::from(c.point2)).norm();
            let turn = if c.weld {
                crate::kinematics::rotation_angle(&(r1.transpose() * r2)) * self.extent
            } else {
                0.0
            };
            let worst = gap.max(turn);
            let holds = worst <= tol;
            if !holds {
                return Err(GeometryError::ClosureBroken {
                    element: c.element.clone(),
                    tau,
                    gap: worst,
                    tol,
                    turned: turn > gap,
                });
            }
        }
        Ok(())
    }

    fn check_overlaps(&self, tau: f64) -> Result<(), GeometryError> {
        self.check_link_shapes(tau)?;
        let full: Vec<PointState> = self
            .points
            .iter()
            .map(|(_, _, p)| path_state(p, tau))
            .collect();
        for (i, s) in full.iter().enumerate() {
            if !(s.r.iter().chain(s.dr.iter()).chain(s.ddr.iter())).all(|x| x.is_finite()) {
                return Err(GeometryError::NotFinite {
                    what: format!("point_mass[{i}].path (position or its τ-derivatives)"),
                    tau,
                });
            }
        }
        for (j, r) in self.rotors.iter().enumerate() {
            let p = r.spin.sample(tau);
            if !(p.value.is_finite() && p.d1.is_finite() && p.d2.is_finite()) {
                return Err(GeometryError::NotFinite {
                    what: format!("rotor[{j}].spin (angle or its τ-derivatives)"),
                    tau,
                });
            }
        }
        let states: Vec<Vector3<f64>> = full.iter().map(|s| s.r).collect();
        // Ball pairs: balls hashed into cubic cells as wide as the largest ball's diameter, so
        // that only balls in neighbouring cells are compared (a thousand balls cost a thousand
        // lookups per node, not 5·10⁵ distances). Cell indices saturate far out (the positions
        // are finite, checked above, but may be huge): saturated balls share a cell and are
        // compared by distance like any others.
        let radius = |i: usize| self.points[i].1;
        let cell = 2.0 * (0..states.len()).map(radius).fold(0.0, f64::max);
        if cell > 0.0 && states.len() > 1 {
            let key = |r: &Vector3<f64>| {
                let c = r.map(|x| (x / cell).floor() as i64);
                (c.x, c.y, c.z)
            };
            let mut cells: std::collections::HashMap<
                (i64, i64, i64),
                Vec<usize>,
                std::hash::BuildHasherDefault<CellHasher>,
            > = std::collections::HashMap::with_capacity_and_hasher(
                states.len(),
                Default::default(),
            );
            for (i, r) in states.iter().enumerate() {
                cells.entry(key(r)).or_default().push(i);
            }
            for (a, r) in states.iter().enumerate() {
                let k = key(r);
                for dx in -1..=1 {
                    for dy in -1..=1 {
                        for dz in -1..=1 {
                            let near_cell = (
                                k.0.saturating_add(dx),
                                k.1.saturating_add(dy),
                                k.2.saturating_add(dz),
                            );
                            let Some(near) = cells.get(&near_cell) else {
                                continue;
                            };
                            for &b in near.iter().filter(|&&b| b > a) {
                                let needed = radius(a) + radius(b);
                                let distance = (states[a] - states[b]).norm();
                                if distance < needed {
                                    return Err(GeometryError::Overlap {
                                        first: format!("point_mass[{a}]"),
                                        second: format!("point_mass[{b}]"),
                                        tau,
                                        distance,
                                        needed,
                                    });
                                }
                            }
                        }
                    }
                }
            }
        }
        for (i, ri) in states.iter().enumerate() {
            let rad_i = self.points[i].1;
            for (j, rot) in self.rotors.iter().enumerate() {
                // Distance from the ball's centre to the rotor's solid cylinder.
                let d = ri - rot.position;
                let axial = d.dot(&rot.axis);
                let radial = (d - rot.axis * axial).norm();
                let out_r = (radial - rot.radius).max(0.0);
                let out_a = (axial.abs() - rot.half_length).max(0.0);
                let distance = (out_r * out_r + out_a * out_a).sqrt();
                if distance < rad_i {
                    return Err(GeometryError::Overlap {
                        first: format!("point_mass[{i}]"),
                        second: format!("rotor[{j}]"),
                        tau,
                        distance,
                        needed: rad_i,
                    });
                }
            }
        }
        Ok(())
    }

    /// (c, c', I about c, I', total mass) at τ, base axes.
    fn inertia_about_com(
        &self,
        tau: f64,
    ) -> (Vector3<f64>, Vector3<f64>, Matrix3<f64>, Matrix3<f64>, f64) {
        let (points, links) = self.part_states(tau);
        self.inertia_of(&points, &links)
    }

    /// The point masses' and the links' states at τ.
    fn part_states(&self, tau: f64) -> (Vec<PointState>, Vec<crate::kinematics::LinkState>) {
        (
            self.points
                .iter()
                .map(|(_, _, path)| path_state(path, tau))
                .collect(),
            crate::kinematics::states(&self.links, tau),
        )
    }

    /// [`inertia_about_com`](Self::inertia_about_com) with the parts in the states `states`
    /// (points) and `link_states`.
    fn inertia_of(
        &self,
        states: &[PointState],
        link_states: &[crate::kinematics::LinkState],
    ) -> (Vector3<f64>, Vector3<f64>, Matrix3<f64>, Matrix3<f64>, f64) {
        let b = &self.base;
        let mut mass = b.mass;
        let mut first = b.center * b.mass;
        let mut d_first = Vector3::zeros();
        for ((m, _, _), s) in self.points.iter().zip(states) {
            mass += m;
            first += s.r * *m;
            d_first += s.dr * *m;
        }
        for r in &self.rotors {
            mass += r.mass;
            first += r.position * r.mass;
        }
        let (lm, lx, ldx) = crate::kinematics::first_moments(&self.links, link_states);
        mass += lm;
        first += lx;
        d_first += ldx;
        let com = first / mass;
        let d_com = d_first / mass;
        // Inertia about c: own inertias plus m(|d|²E − d dᵀ), d = r − c; derivative with
        // d' = r' − c'.
        let mut inertia = b.inertia + point_inertia(&(b.center - com)) * b.mass;
        let mut d_inertia = point_inertia_rate(&(b.center - com), &(-d_com)) * b.mass;
        for (((m, _, _), s), own) in self.points.iter().zip(states).zip(&self.point_own) {
            let d = s.r - com;
            // Own inertia of a solid ball (isotropic; translating without turning).
            inertia += Matrix3::identity() * *own + point_inertia(&d) * *m;
            d_inertia += point_inertia_rate(&d, &(s.dr - d_com)) * *m;
        }
        for r in &self.rotors {
            let d = r.position - com;
            inertia += r.inertia + point_inertia(&d) * r.mass;
            d_inertia += point_inertia_rate(&d, &(-d_com)) * r.mass;
        }
        let t = crate::kinematics::tree_mass(&self.links, link_states, &com, &d_com);
        inertia += t.inertia;
        d_inertia += t.d_inertia;
        (com, d_com, inertia, d_inertia, mass)
    }

    /// The links' shapes do not intersect at τ the base's, each other's, the balls' or the
    /// rotors' (solid cylinders), but for a link and its parent: a sweep over the x extents of
    /// their bounding boxes (sorted), then parry's intersection test on the pairs whose boxes
    /// overlap and of which one is a link. (Balls may move inside the base, as the shipped ones
    /// do; balls against balls and rotors are checked by [`check_overlaps`](Self::check_overlaps).)
    fn check_link_shapes(&self, tau: f64) -> Result<(), GeometryError> {
        if self.links.is_empty() {
            return Ok(());
        }
        /// What a placed shape is.
        #[derive(Clone, Copy, PartialEq)]
        enum Part {
            Base,
            Link(usize),
            Ball(usize),
            Rotor(usize),
        }
        let st = crate::kinematics::states(&self.links, tau);
        let balls: Vec<(SharedShape, Pose)> = self
            .points
            .iter()
            .map(|(_, radius, path)| {
                let r = path_state(path, tau).r;
                (SharedShape::ball(*radius), pose(&Matrix3::identity(), &r))
            })
            .collect();
        let rotors: Vec<(SharedShape, Pose)> = self
            .rotors
            .iter()
            .map(|r| {
                let a = [r.axis.x, r.axis.y, r.axis.z];
                (
                    SharedShape::cylinder(r.half_length, r.radius),
                    pose(rotation_from_y(&a).matrix(), &r.position),
                )
            })
            .collect();
        // (what it is, shape, pose in base axes, its box).
        let mut parts: Vec<(Part, &SharedShape, Pose)> = Vec::new();
        if let Some(b) = &self.base_shape {
            parts.push((Part::Base, b, Pose::IDENTITY));
        }
        for (k, ((_, shape), s)) in self.link_shapes.iter().zip(&st).enumerate() {
            if let Some((sh, local)) = shape {
                parts.push((Part::Link(k), sh, pose(&s.rotation, &s.origin) * *local));
            }
        }
        parts.extend(
            balls
                .iter()
                .enumerate()
                .map(|(i, (sh, p))| (Part::Ball(i), sh, *p)),
        );
        parts.extend(
            rotors
                .iter()
                .enumerate()
                .map(|(i, (sh, p))| (Part::Rotor(i), sh, *p)),
        );
        let mut placed: Vec<(Part, &SharedShape, Pose, parry3d_f64::bounding_volume::Aabb)> = parts
            .into_iter()
            .map(|(part, sh, p)| (part, sh, p, sh.compute_aabb(&p)))
            .collect();
        placed.sort_by(|a, b| a.3.mins.x.total_cmp(&b.3.mins.x));
        let parent = |k: usize| self.links[k].parent;
        let checked = |a: Part, b: Part| match (a, b) {
            (Part::Link(i), Part::Link(j)) => parent(i) != Some(j) && parent(j) != Some(i),
            (Part::Link(i), Part::Base) | (Part::Base, Part::Link(i)) => parent(i).is_some(),
            (Part::Link(_), _) | (_, Part::Link(_)) => true,
            _ => false,
        };
        let name = |k: Part| match k {
            Part::Base => "base".to_owned(),
            Part::Link(k) => self.link_shapes[k].0.clone(),
            Part::Ball(i) => format!("point_mass[{i}]"),
            Part::Rotor(i) => format!("rotor[{i}]"),
        };
        for (i, a) in placed.iter().enumerate() {
            for b in &placed[i + 1..] {
                if b.3.mins.x > a.3.maxs.x {
                    break;
                }
                let boxes_meet = (a.3.mins.y <= b.3.maxs.y && b.3.mins.y <= a.3.maxs.y)
                    && (a.3.mins.z <= b.3.maxs.z && b.3.mins.z <= a.3.maxs.z);
                if !boxes_meet || !checked(a.0, b.0) {
                    continue;
                }
                let hit =
                    parry3d_f64::query::intersection_test(&a.2, a.1.as_ref(), &b.2, b.1.as_ref())
                        .map(|r| r.intersecting)
                        .unwrap_or(false);
                if hit {
                    return Err(GeometryError::ShapesIntersect {
                        first: name(a.0),
                        second: name(b.0),
                        tau,
                    });
                }
            }
        }
        Ok(())
    }

    /// h = g/ε about the centre of mass, relative to the base, base axes.
    fn internal_momentum(
        &self,
        tau: f64,
        com: &Vector3<f64>,
        states: &[PointState],
        link_states: &[crate::kinematics::LinkState],
    ) -> Vector3<f64> {
        let mut h = Vector3::zeros();
        for ((m, _, _), s) in self.points.iter().zip(states) {
            h += (s.r - com).cross(&s.dr) * *m;
        }
        for r in &self.rotors {
            h += r.axis * (r.axial * r.spin.sample(tau).d1);
        }
        if !self.links.is_empty() {
            // About the centre of mass; its motion drops out of Σ m (x − c) × x′ with the
            // points' and the base's (Σ m (x − c) = 0 over the whole body).
            h += crate::kinematics::tree_mass(&self.links, link_states, com, &Vector3::zeros()).h;
        }
        h
    }

    /// Positions, velocities and accelerations (per τ) of the point masses at τ.
    pub fn point_states(&self, tau: f64) -> Vec<PointState> {
        self.points
            .iter()
            .map(|(_, _, p)| path_state(p, tau))
            .collect()
    }

    /// The full sample at τ (τ outside [0, K] uses the nearest end's axes as sign reference).
    pub fn sample(&self, tau: f64) -> Result<GeometrySample, GeometryError> {
        let (points, links) = self.part_states(tau);
        let (com, d_com, inertia, d_inertia, mass) = self.inertia_of(&points, &links);
        let h = self.internal_momentum(tau, &com, &points, &links);
        let Principal {
            moments,
            d_moments,
            axes,
            axes_rate,
            f,
        } = principal_sample(tau, &inertia, &d_inertia, &h, &self.grid_axes, self.horizon)?;
        Ok(GeometrySample {
            tau,
            moments,
            d_moments,
            f,
            frame: Some(Frame {
                mass,
                com,
                d_com,
                inertia,
                d_inertia,
                axes,
                axes_rate,
                h,
            }),
        })
    }
}

impl AbstractGeometry {
    /// Builds and checks (A > B > C > 0, finite f) over the grid on [0, K]; a table's axes are
    /// followed over the grid as a multibody's.
    pub fn new(body: &Body) -> Result<Self, GeometryError> {
        let spec = body
            .spec
            .abstract_body
            .clone()
            .ok_or(GeometryError::NotFinite {
                what: "abstract section".to_owned(),
                tau: 0.0,
            })?;
        let mut g = Self {
            spec,
            horizon: body.spec.experiment.horizon,
            grid_axes: Vec::new(),
        };
        if let Some(AbstractSource::Table(t)) = g.spec.source() {
            g.grid_axes = follow_principal_axes(|tau| Ok(t.sample(tau).inertia), g.horizon)?;
        }
        // Order A > B > C is required at every node (a crossing shows there as AbstractOrder);
        // gaps are checked at the nodes and at their minima in between.
        for n in 0..=GRID_INTERVALS {
            g.sample(g.horizon * n as f64 / GRID_INTERVALS as f64)?;
        }
        check_gap_minima(|tau| g.sample(tau), g.horizon)?;
        Ok(g)
    }

    /// The table, for a body given by one.
    pub fn table(&self) -> Option<&crate::body::table::InertiaTable> {
        match self.spec.source() {
            Some(AbstractSource::Table(t)) => Some(t),
            _ => None,
        }
    }

    /// The sample at τ.
    pub fn sample(&self, tau: f64) -> Result<GeometrySample, GeometryError> {
        let (a, b, c, f) = match self.spec.source() {
            Some(AbstractSource::Moments { a, b, c, f }) => (a, b, c, f),
            Some(AbstractSource::Table(t)) => {
                let s = t.sample(tau);
                let p = principal_sample(
                    tau,
                    &s.inertia,
                    &s.d_inertia,
                    &s.h,
                    &self.grid_axes,
                    self.horizon,
                )?;
                return Ok(GeometrySample {
                    tau,
                    moments: p.moments,
                    d_moments: p.d_moments,
                    f: p.f,
                    frame: None,
                });
            }
            None => {
                return Err(GeometryError::NotFinite {
                    what: "abstract section (moments or table)".to_owned(),
                    tau,
                })
            }
        };
        let (a, b, c) = (a.sample(tau), b.sample(tau), c.sample(tau));
        let moments =
            Moments::new(a.value, b.value, c.value).map_err(|_| GeometryError::AbstractOrder {
                tau,
                a: a.value,
                b: b.value,
                c: c.value,
            })?;
        checked_moments(tau, [a.value, b.value, c.value])?;
        let f = Vector3::new(f[0].value(tau), f[1].value(tau), f[2].value(tau));
        if !f.iter().all(|x| x.is_finite()) {
            return Err(GeometryError::NotFinite {
                what: "abstract.f".to_owned(),
                tau,
            });
        }
        Ok(GeometrySample {
            tau,
            moments,
            d_moments: Vector3::new(a.d1, b.d1, c.d1),
            f,
            frame: None,
        })
    }
}

/// The principal quantities of a tensor history at τ: moments, their rates, the axes (signs
/// continued from the grid's), the axes' rate and f = I_p⁻¹h_p − w.
struct Principal {
    moments: Moments,
    d_moments: Vector3<f64>,
    axes: Matrix3<f64>,
    axes_rate: Vector3<f64>,
    f: Vector3<f64>,
}

/// See [`Principal`]: `grid_axes` are the axes followed over the grid of [0, `horizon`].
fn principal_sample(
    tau: f64,
    inertia: &Matrix3<f64>,
    d_inertia: &Matrix3<f64>,
    h: &Vector3<f64>,
    grid_axes: &[Matrix3<f64>],
    horizon: f64,
) -> Result<Principal, GeometryError> {
    let (vals, vecs) = sorted_eigen(inertia);
    let moments = checked_moments(tau, vals)?;
    let node = ((tau / horizon) * GRID_INTERVALS as f64)
        .round()
        .clamp(0.0, GRID_INTERVALS as f64) as usize;
    let (axes, _) = aligned_axes(&vecs, &grid_axes[node]);
    let v = |i: usize| axes.column(i).into_owned();
    let quad = |i: usize, j: usize| v(i).dot(&(d_inertia * v(j)));
    let d_moments = Vector3::new(quad(0, 0), quad(1, 1), quad(2, 2));
    // w = vee(RᵀR'), (RᵀR')_{ji} = v_jᵀ I' v_i / (λ_i − λ_j).
    let axes_rate = Vector3::new(
        quad(2, 1) / (vals[1] - vals[2]),
        quad(0, 2) / (vals[2] - vals[0]),
        quad(1, 0) / (vals[0] - vals[1]),
    );
    if !(h.iter().chain(d_inertia.iter()).all(|x| x.is_finite())) {
        return Err(GeometryError::NotFinite {
            what: "internal momentum g/ε or dI/dτ".to_owned(),
            tau,
        });
    }
    let h_p = axes.transpose() * h;
    let f = Vector3::new(h_p.x / vals[0], h_p.y / vals[1], h_p.z / vals[2]) - axes_rate;
    Ok(Principal {
        moments,
        d_moments,
        axes,
        axes_rate,
        f,
    })
}

/// The principal axes of `inertia_at` at the grid nodes of [0, `horizon`], signs continued
/// from τ = 0; an error where the moments come too close or the axes jump between nodes.
fn follow_principal_axes(
    mut inertia_at: impl FnMut(f64) -> Result<Matrix3<f64>, GeometryError>,
    horizon: f64,
) -> Result<Vec<Matrix3<f64>>, GeometryError> {
    let grid_tau = |n: usize| horizon * n as f64 / GRID_INTERVALS as f64;
    let mut axes: Vec<Matrix3<f64>> = Vec::with_capacity(GRID_INTERVALS + 1);
    for n in 0..=GRID_INTERVALS {
        let tau = grid_tau(n);
        let inertia = inertia_at(tau)?;
        if !inertia.iter().all(|x| x.is_finite()) {
            return Err(GeometryError::NotFinite {
                what: "inertia tensor".to_owned(),
                tau,
            });
        }
        let (vals, vecs) = sorted_eigen(&inertia);
        checked_moments(tau, vals)?;
        let r = match axes.last() {
            None => canonical_axes(&vecs),
            Some(prev) => {
                let (r, worst) = aligned_axes(&vecs, prev);
                if worst < MIN_AXIS_CONTINUITY {
                    return Err(GeometryError::MomentsCross {
                        tau0: grid_tau(n - 1),
                        tau1: tau,
                    });
                }
                r
            }
        };
        axes.push(r);
    }
    Ok(axes)
}

impl MassModel {
    /// The mass geometry of a validated body, checked over [0, K].
    pub fn new(body: &Body) -> Result<Self, GeometryError> {
        Ok(match body.kind {
            Kind::Multibody => MassModel::Multibody(Box::new(MultibodyGeometry::new(body)?)),
            Kind::Abstract => MassModel::Abstract(Box::new(AbstractGeometry::new(body)?)),
        })
    }

    /// The sample at τ.
    pub fn sample(&self, tau: f64) -> Result<GeometrySample, GeometryError> {
        match self {
            MassModel::Multibody(g) => g.sample(tau),
            MassModel::Abstract(g) => g.sample(tau),
        }
    }

    /// Slow-time horizon K.
    pub fn horizon(&self) -> f64 {
        match self {
            MassModel::Multibody(g) => g.horizon,
            MassModel::Abstract(g) => g.horizon,
        }
    }

    /// Every τ in (0, K) where a profile of the body changes formula (ramp ends, spline knots),
    /// sorted and without duplicates: the slow parameters are smooth between these points only.
    pub fn breakpoints(&self) -> Vec<f64> {
        let k = self.horizon();
        let profiles: Vec<&crate::body::Profile> = match self {
            MassModel::Multibody(g) => g
                .points
                .iter()
                .flat_map(|(_, _, p)| match p {
                    PathSpec::Line { s, .. } => vec![s],
                    PathSpec::Curve { x, y, z } => vec![x, y, z],
                })
                .chain(g.rotors.iter().map(|r| &r.spin))
                .chain(g.links.iter().flat_map(|l| l.motion.profiles()))
                .collect(),
            MassModel::Abstract(g) => match g.spec.source() {
                Some(AbstractSource::Moments { a, b, c, f }) => {
                    [a, b, c].into_iter().chain(f.iter()).collect()
                }
                Some(AbstractSource::Table(t)) => {
                    return t
                        .breaks()
                        .into_iter()
                        .filter(|t| *t > 0.0 && *t < k)
                        .collect()
                }
                None => Vec::new(),
            },
        };
        let mut v: Vec<f64> = profiles
            .iter()
            .flat_map(|p| p.breakpoints(k))
            .filter(|t| *t > 0.0 && *t < k)
            .collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    }
}
