//! Forward kinematics of a tree of rigid links over slow time τ, with exact first and second
//! τ-derivatives, and the mass geometry it carries: the inertia tensor of the links about a
//! point, its τ-derivative, and the links' angular momentum relative to the base.
//!
//! ## Model
//! Every link hangs from a parent (the base or an earlier link) by a joint. The joint frame
//! sits at `anchor` in the parent's frame with the parent's axes; at zero joint coordinates the
//! link frame is the joint frame. The joint then moves the link frame relative to it:
//!
//! - revolute: a rotation by the angle q(τ) about the unit `axis` (parent axes);
//! - prismatic: a translation by q(τ) along the unit `axis`;
//! - spherical: the rotation exp([θ]×) of the rotation vector θ(τ) = (θx, θy, θz) (parent
//!   axes): exponential coordinates, smooth for every θ, no gimbal lock, and the rotation of
//!   a wobble of small amplitude is θ itself to first order;
//! - fixed: nothing.
//!
//! With the link's pose (R, p) in base axes (R: link → base), the child's is
//! R_c = R_p J(q), p_c = p_p + R_p a, with J the joint's rotation and a = anchor (+ q·axis for a
//! prismatic joint). Angular velocities per unit τ in base axes compose as
//! ω_c = ω_p + R_p ω_j, with ω_j the joint's own (revolute: q′·axis; spherical: J_l(θ) θ′, the
//! left Jacobian of SO(3)); their τ-derivatives by the product rule,
//! ω_c′ = ω_p′ + ω_p × (R_p ω_j) + R_p ω_j′, and p_c′ = p_p′ + ω_p × (R_p a) + R_p a′,
//! p_c″ = p_p″ + ω_p′ × R_p a + ω_p × (ω_p × R_p a) + 2 ω_p × R_p a′ + R_p a″.
//!
//! A link's centre of mass x = p + R c moves with x′ = p′ + ω × R c; its inertia about its
//! centre in base axes is R J_c Rᵀ, whose τ-derivative is [ω]× R J_c Rᵀ − R J_c Rᵀ [ω]×. Its
//! angular momentum about a point o relative to the base, per unit ε (every relative velocity
//! is ε·d/dτ), is m (x − o) × x′ + R J_c Rᵀ ω.
//!
//! ## References
//! - R. Featherstone, *Rigid body dynamics algorithms* (2008), ch. 2–4 (spatial kinematics of
//!   trees).
//! - J. Solà, J. Deray, D. Atchuthan, *A micro Lie theory for state estimation in robotics*
//!   (2018), eq. (143): the left Jacobian of SO(3).

use crate::body::Profile;
use nalgebra::{Matrix3, Rotation3, Vector3};

/// How a link moves relative to its parent.
#[derive(Debug, Clone, PartialEq)]
pub enum Motion {
    /// A rotation by `angle`(τ) (radians) about the unit `axis`, parent axes.
    Revolute {
        /// Unit axis.
        axis: Vector3<f64>,
        /// The angle.
        angle: Profile,
    },
    /// A translation by `displacement`(τ) along the unit `axis`, parent axes.
    Prismatic {
        /// Unit axis.
        axis: Vector3<f64>,
        /// The displacement.
        displacement: Profile,
    },
    /// The rotation exp([θ]×) of the rotation vector θ(τ), parent axes.
    Spherical {
        /// θx, θy, θz (radians).
        rotation: [Profile; 3],
    },
    /// No motion.
    Fixed,
}

impl Motion {
    /// The joint's kind as the body file names it.
    pub fn kind(&self) -> &'static str {
        match self {
            Motion::Revolute { .. } => "revolute",
            Motion::Prismatic { .. } => "prismatic",
            Motion::Spherical { .. } => "spherical",
            Motion::Fixed => "fixed",
        }
    }

    /// The joint's prescribed profiles.
    pub fn profiles(&self) -> Vec<&Profile> {
        match self {
            Motion::Revolute { angle, .. } => vec![angle],
            Motion::Prismatic { displacement, .. } => vec![displacement],
            Motion::Spherical { rotation } => rotation.iter().collect(),
            Motion::Fixed => Vec::new(),
        }
    }
}

/// A rigid link of the tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// Index of the parent link in the tree (earlier in the list), `None` for the base.
    pub parent: Option<usize>,
    /// The joint frame's origin in the parent's frame.
    pub anchor: Vector3<f64>,
    /// The joint.
    pub motion: Motion,
    /// Mass.
    pub mass: f64,
    /// Centre of mass in the link frame.
    pub center: Vector3<f64>,
    /// Inertia about the centre of mass, link axes.
    pub inertia: Matrix3<f64>,
}

/// A link's pose and its τ-derivatives at one τ, base axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkState {
    /// Orientation: link axes → base axes.
    pub rotation: Matrix3<f64>,
    /// Angular velocity per unit τ relative to the base, base axes: R′ = [ω]× R.
    pub omega: Vector3<f64>,
    /// ω′.
    pub d_omega: Vector3<f64>,
    /// The link frame's origin.
    pub origin: Vector3<f64>,
    /// Its first τ-derivative.
    pub d_origin: Vector3<f64>,
    /// Its second τ-derivative.
    pub dd_origin: Vector3<f64>,
}

impl LinkState {
    /// The base's own state: identity, at rest.
    const BASE: LinkState = LinkState {
        rotation: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        omega: Vector3::new(0.0, 0.0, 0.0),
        d_omega: Vector3::new(0.0, 0.0, 0.0),
        origin: Vector3::new(0.0, 0.0, 0.0),
        d_origin: Vector3::new(0.0, 0.0, 0.0),
        dd_origin: Vector3::new(0.0, 0.0, 0.0),
    };

    /// The point `local` of the link (link frame) and its first two τ-derivatives, base axes.
    pub fn point(&self, local: &Vector3<f64>) -> [Vector3<f64>; 3] {
        let r = self.rotation * local;
        let w = self.omega;
        [
            self.origin + r,
            self.d_origin + w.cross(&r),
            self.dd_origin + self.d_omega.cross(&r) + w.cross(&w.cross(&r)),
        ]
    }
}

/// The angle of the rotation matrix `r`, from its sine (the skew part) and cosine (the trace):
/// accurate near 0 and π and defined for a matrix a rounding away from orthogonal, where the
/// arccosine of the trace alone would be NaN.
pub fn rotation_angle(r: &Matrix3<f64>) -> f64 {
    let s = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    )
    .norm();
    let c = r.trace() - 1.0;
    s.atan2(c)
}

/// [v]×, the matrix of v × ·.
fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// |θ| below which the left Jacobian's coefficients are taken from their Taylor series (the
/// closed forms lose all digits to cancellation as |θ| → 0; at 1e-3 the series' first omitted
/// terms are below 1e-19).
const SERIES_BELOW: f64 = 1e-3;

/// The coefficients a = (1 − cos t)/t², b = (t − sin t)/t³ of the left Jacobian
/// J_l = E + a [θ]× + b [θ]×² at t = |θ|, and their derivatives da/dt, db/dt divided by t
/// (finite at t = 0).
fn jacobian_coefficients(t: f64) -> (f64, f64, f64, f64) {
    if t < SERIES_BELOW {
        let t2 = t * t;
        (
            0.5 - t2 / 24.0 + t2 * t2 / 720.0,
            1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0,
            -1.0 / 12.0 + t2 / 180.0,
            -1.0 / 60.0 + t2 / 1260.0,
        )
    } else {
        let (s, c) = t.sin_cos();
        let (t2, t3) = (t * t, t * t * t);
        let a = (1.0 - c) / t2;
        let b = (t - s) / t3;
        let da = s / t2 - 2.0 * (1.0 - c) / t3;
        let db = (1.0 - c) / t3 - 3.0 * (t - s) / (t3 * t);
        (a, b, da / t, db / t)
    }
}

/// The joint's rotation J, its offset a from the anchor (parent axes) with a′ and a″, and its
/// own angular velocity ω_j with ω_j′ (parent axes), at τ.
struct JointState {
    rotation: Matrix3<f64>,
    offset: [Vector3<f64>; 3],
    omega: Vector3<f64>,
    d_omega: Vector3<f64>,
}

fn joint_state(motion: &Motion, tau: f64) -> JointState {
    let zero = Vector3::zeros();
    match motion {
        Motion::Revolute { axis, angle } => {
            let q = angle.sample(tau);
            JointState {
                rotation: *Rotation3::from_scaled_axis(axis * q.value).matrix(),
                offset: [zero; 3],
                omega: axis * q.d1,
                d_omega: axis * q.d2,
            }
        }
        Motion::Prismatic { axis, displacement } => {
            let q = displacement.sample(tau);
            JointState {
                rotation: Matrix3::identity(),
                offset: [axis * q.value, axis * q.d1, axis * q.d2],
                omega: zero,
                d_omega: zero,
            }
        }
        Motion::Spherical { rotation } => spherical_state(rotation, tau),
        Motion::Fixed => JointState {
            rotation: Matrix3::identity(),
            offset: [zero; 3],
            omega: zero,
            d_omega: zero,
        },
    }
}

/// The [`JointMotion`] of a spherical joint turning by the rotation vector `rotation`(τ) (what
/// [`joint_motion`] gives for [`Motion::Spherical`], without building one).
pub fn spherical_motion(rotation: &[Profile; 3], tau: f64) -> JointMotion {
    spherical_state(rotation, tau).into()
}

/// The joint state of exp([θ]×), θ = `rotation`(τ): ω = J_l(θ) θ′ and its τ-derivative.
fn spherical_state(rotation: &[Profile; 3], tau: f64) -> JointState {
    let zero = Vector3::zeros();
    let s = rotation.each_ref().map(|p| p.sample(tau));
    let th = Vector3::new(s[0].value, s[1].value, s[2].value);
    let dth = Vector3::new(s[0].d1, s[1].d1, s[2].d1);
    let ddth = Vector3::new(s[0].d2, s[1].d2, s[2].d2);
    let t = th.norm();
    let (a, b, da_t, db_t) = jacobian_coefficients(t);
    let (k, dk) = (skew(&th), skew(&dth));
    let k2 = k * k;
    let jl = Matrix3::identity() + k * a + k2 * b;
    // d/dτ J_l = a′ K + a K′ + b′ K² + b (K′K + KK′), with a′ = (da/dt)(θ·θ′)/t.
    let tdot_over = th.dot(&dth);
    let djl = k * (da_t * tdot_over) + dk * a + k2 * (db_t * tdot_over) + (dk * k + k * dk) * b;
    JointState {
        rotation: *Rotation3::from_scaled_axis(th).matrix(),
        offset: [zero; 3],
        omega: jl * dth,
        d_omega: jl * ddth + djl * dth,
    }
}

/// A joint's own motion at τ, parent axes: the rotation J (link axes at the joint → parent axes),
/// the offset from the anchor and its τ-derivative, and the joint's angular velocity per unit τ
/// (revolute: q′·axis; spherical: J_l(θ) θ′). What an engine's drive must impose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointMotion {
    /// J.
    pub rotation: Matrix3<f64>,
    /// The offset from the anchor (prismatic: q·axis, else zero).
    pub offset: Vector3<f64>,
    /// Its τ-derivative.
    pub d_offset: Vector3<f64>,
    /// Angular velocity per unit τ, parent axes.
    pub omega: Vector3<f64>,
    /// Its τ-derivative.
    pub d_omega: Vector3<f64>,
}

/// The [`JointMotion`] of `motion` at τ.
pub fn joint_motion(motion: &Motion, tau: f64) -> JointMotion {
    joint_state(motion, tau).into()
}

impl From<JointState> for JointMotion {
    fn from(j: JointState) -> Self {
        JointMotion {
            rotation: j.rotation,
            offset: j.offset[0],
            d_offset: j.offset[1],
            omega: j.omega,
            d_omega: j.d_omega,
        }
    }
}

/// The states of all `links` at τ, in their order (a parent before its children: checked by
/// the caller, [`check_order`]).
pub fn states(links: &[Link], tau: f64) -> Vec<LinkState> {
    let mut out: Vec<LinkState> = Vec::with_capacity(links.len());
    for link in links {
        let parent = link.parent.map_or(LinkState::BASE, |i| out[i]);
        let j = joint_state(&link.motion, tau);
        let rp = parent.rotation;
        let (wp, dwp) = (parent.omega, parent.d_omega);
        let a = rp * (link.anchor + j.offset[0]);
        let da = rp * j.offset[1];
        let dda = rp * j.offset[2];
        let wj = rp * j.omega;
        out.push(LinkState {
            rotation: rp * j.rotation,
            omega: wp + wj,
            d_omega: dwp + wp.cross(&wj) + rp * j.d_omega,
            origin: parent.origin + a,
            d_origin: parent.d_origin + wp.cross(&a) + da,
            dd_origin: parent.dd_origin
                + dwp.cross(&a)
                + wp.cross(&wp.cross(&a))
                + 2.0 * wp.cross(&da)
                + dda,
        });
    }
    out
}

/// The first link whose parent is not an earlier link, if any.
pub fn check_order(links: &[Link]) -> Result<(), usize> {
    match links
        .iter()
        .enumerate()
        .find(|(i, l)| l.parent.is_some_and(|p| p >= *i))
    {
        Some((i, _)) => Err(i),
        None => Ok(()),
    }
}

/// What the links carry at one τ, base axes: mass, first moment Σ m x and its τ-derivative,
/// and, about the point `about` (with its τ-derivative `d_about`), the inertia tensor, its
/// τ-derivative and the angular momentum relative to the base per unit ε.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TreeMass {
    /// Σ m.
    pub mass: f64,
    /// Σ m x.
    pub moment: Vector3<f64>,
    /// Σ m x′.
    pub d_moment: Vector3<f64>,
    /// Inertia about `about`.
    pub inertia: Matrix3<f64>,
    /// Its τ-derivative.
    pub d_inertia: Matrix3<f64>,
    /// Σ m (x − o) × x′ + R J_c Rᵀ ω.
    pub h: Vector3<f64>,
}

/// Σ m, Σ m x and Σ m x′ of the links in the states `st`.
pub fn first_moments(links: &[Link], st: &[LinkState]) -> (f64, Vector3<f64>, Vector3<f64>) {
    links.iter().zip(st).fold(
        (0.0, Vector3::zeros(), Vector3::zeros()),
        |(m, x, dx), (l, s)| {
            let [p, dp, _] = s.point(&l.center);
            (m + l.mass, x + p * l.mass, dx + dp * l.mass)
        },
    )
}

/// The links' [`TreeMass`] in the states `st` about the point `about` moving at `d_about`.
pub fn tree_mass(
    links: &[Link],
    st: &[LinkState],
    about: &Vector3<f64>,
    d_about: &Vector3<f64>,
) -> TreeMass {
    let (mass, moment, d_moment) = first_moments(links, st);
    let mut inertia = Matrix3::zeros();
    let mut d_inertia = Matrix3::zeros();
    let mut h = Vector3::zeros();
    for (l, s) in links.iter().zip(st) {
        let [x, dx, _] = s.point(&l.center);
        let own = s.rotation * l.inertia * s.rotation.transpose();
        let w = skew(&s.omega);
        let r = x - about;
        let dr = dx - d_about;
        inertia += own + (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * l.mass;
        d_inertia += w * own - own * w
            + (Matrix3::identity() * (2.0 * r.dot(&dr)) - dr * r.transpose() - r * dr.transpose())
                * l.mass;
        h += r.cross(&dx) * l.mass + own * s.omega;
    }
    TreeMass {
        mass,
        moment,
        d_moment,
        inertia,
        d_inertia,
        h,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine(amplitude: f64, period: f64, phase: f64) -> Profile {
        Profile::Sine {
            mean: 0.0,
            amplitude,
            period,
            phase,
        }
    }

    fn box_inertia(m: f64, h: [f64; 3]) -> Matrix3<f64> {
        let [a, b, c] = h.map(|x| (2.0 * x) * (2.0 * x));
        Matrix3::from_diagonal(&Vector3::new(b + c, a + c, a + b)) * (m / 12.0)
    }

    /// A chain of four links through every kind of joint: revolute on the base, prismatic on
    /// it, spherical on that, fixed on the spherical one; tilted axes, off-axis anchors and
    /// centres.
    fn chain() -> Vec<Link> {
        let tilt = Vector3::new(0.3, -0.5, 0.8).normalize();
        vec![
            Link {
                parent: None,
                anchor: Vector3::new(0.5, 0.1, -0.2),
                motion: Motion::Revolute {
                    axis: tilt,
                    angle: sine(1.1, 0.9, 0.4),
                },
                mass: 0.7,
                center: Vector3::new(0.3, 0.0, 0.05),
                inertia: box_inertia(0.7, [0.3, 0.05, 0.1]),
            },
            Link {
                parent: Some(0),
                anchor: Vector3::new(0.6, 0.0, 0.0),
                motion: Motion::Prismatic {
                    axis: Vector3::new(1.0, 1.0, 0.0).normalize(),
                    displacement: sine(0.2, 0.7, 1.0),
                },
                mass: 0.3,
                center: Vector3::new(0.0, 0.1, 0.0),
                inertia: box_inertia(0.3, [0.1, 0.1, 0.2]),
            },
            Link {
                parent: Some(1),
                anchor: Vector3::new(0.0, 0.2, 0.1),
                motion: Motion::Spherical {
                    rotation: [
                        sine(0.6, 1.3, 0.0),
                        sine(0.9, 0.8, 2.0),
                        sine(1.7, 1.1, 0.5),
                    ],
                },
                mass: 0.2,
                center: Vector3::new(0.05, 0.15, -0.1),
                inertia: box_inertia(0.2, [0.05, 0.2, 0.05]),
            },
            Link {
                parent: Some(2),
                anchor: Vector3::new(0.0, 0.3, 0.0),
                motion: Motion::Fixed,
                mass: 0.1,
                center: Vector3::new(0.1, 0.0, 0.0),
                inertia: box_inertia(0.1, [0.1, 0.02, 0.02]),
            },
        ]
    }

    /// Central differences of step `FD_STEP` have a truncation error ~h²·|f‴|/6 ≈ 1e-8 of
    /// these O(10) third derivatives and a rounding error ~1e-16/h ≈ 1e-11: 1e-6 leaves a
    /// factor 100.
    const FD_STEP: f64 = 1e-4;
    const FD_TOL: f64 = 1e-6;

    /// Every derivative the states carry against central differences of the states themselves:
    /// R′ = [ω]× R, ω′, p′, p″, on every link of the chain at several τ (the spherical joint's
    /// rotation vector passes through large angles, |θ| up to 2).
    #[test]
    fn derivatives_are_those_of_the_poses() {
        let links = chain();
        assert_eq!(check_order(&links), Ok(()));
        for tau in [0.0, 0.13, 0.5, 0.77, 1.4] {
            let (lo, mid, hi) = (
                states(&links, tau - FD_STEP),
                states(&links, tau),
                states(&links, tau + FD_STEP),
            );
            for (k, s) in mid.iter().enumerate() {
                let d = |f: &dyn Fn(&LinkState) -> Vector3<f64>| {
                    (f(&hi[k]) - f(&lo[k])) / (2.0 * FD_STEP)
                };
                let dr = (hi[k].rotation - lo[k].rotation) / (2.0 * FD_STEP);
                let close = |a: &Matrix3<f64>, b: &Matrix3<f64>| {
                    (a - b).amax() <= FD_TOL * (1.0 + b.amax())
                };
                let closev = |a: &Vector3<f64>, b: &Vector3<f64>| {
                    (a - b).amax() <= FD_TOL * (1.0 + b.amax())
                };
                assert!(
                    close(&dr, &(skew(&s.omega) * s.rotation)),
                    "R′ of link {k} at τ = {tau}"
                );
                assert!(
                    closev(&d(&|x| x.omega), &s.d_omega),
                    "ω′ of link {k} at τ = {tau}"
                );
                assert!(
                    closev(&d(&|x| x.origin), &s.d_origin),
                    "p′ of link {k} at τ = {tau}"
                );
                assert!(
                    closev(&d(&|x| x.d_origin), &s.dd_origin),
                    "p″ of link {k} at τ = {tau}"
                );
                // R stays a rotation.
                let rtr = s.rotation.transpose() * s.rotation;
                assert!((rtr - Matrix3::identity()).amax() < 1e-14);
                assert!((s.rotation.determinant() - 1.0).abs() < 1e-14);
            }
        }
    }

    /// A two-link planar arm (revolute joints about z, links of length l₁, l₂ along their x):
    /// the tip at (l₁ cos q₁ + l₂ cos(q₁ + q₂), l₁ sin q₁ + l₂ sin(q₁ + q₂), 0) and the second
    /// link's angular velocity (q₁′ + q₂′) z, at a few angles.
    #[test]
    fn a_two_link_arm_is_where_the_hand_formula_puts_it() {
        let (l1, l2) = (0.8, 0.5);
        let q1 = Profile::Linear {
            value: 0.3,
            rate: 1.7,
        };
        let q2 = Profile::Linear {
            value: -1.1,
            rate: 0.6,
        };
        let z = Vector3::z();
        let link = |parent, anchor, angle| Link {
            parent,
            anchor,
            motion: Motion::Revolute { axis: z, angle },
            mass: 1.0,
            center: Vector3::zeros(),
            inertia: Matrix3::identity(),
        };
        let links = [
            link(None, Vector3::zeros(), q1.clone()),
            link(Some(0), Vector3::new(l1, 0.0, 0.0), q2.clone()),
        ];
        for tau in [0.0, 0.4, 1.0, 2.5] {
            let st = states(&links, tau);
            let (a, b) = (q1.value(tau), q2.value(tau));
            let [tip, dtip, _] = st[1].point(&Vector3::new(l2, 0.0, 0.0));
            let want = Vector3::new(
                l1 * a.cos() + l2 * (a + b).cos(),
                l1 * a.sin() + l2 * (a + b).sin(),
                0.0,
            );
            let dwant = Vector3::new(
                -l1 * a.sin() * 1.7 - l2 * (a + b).sin() * 2.3,
                l1 * a.cos() * 1.7 + l2 * (a + b).cos() * 2.3,
                0.0,
            );
            assert!((tip - want).amax() < 1e-14, "tip at τ = {tau}");
            assert!((dtip - dwant).amax() < 1e-14, "tip velocity at τ = {tau}");
            assert!((st[1].omega - z * 2.3).amax() < 1e-15);
        }
    }

    /// The spherical joint's rotation is exp([θ]×) (nalgebra's from_scaled_axis), and its ω is
    /// the rate of that rotation also where |θ| is below the series threshold.
    #[test]
    fn a_spherical_joint_turns_by_its_rotation_vector() {
        let tiny = Profile::Linear {
            value: 1e-5,
            rate: 1e-3,
        };
        for rotation in [
            [
                sine(0.6, 1.3, 0.0),
                sine(0.9, 0.8, 2.0),
                sine(1.7, 1.1, 0.5),
            ],
            [tiny.clone(), tiny.scaled(-2.0), tiny.scaled(0.5)],
        ] {
            let links = [Link {
                parent: None,
                anchor: Vector3::zeros(),
                motion: Motion::Spherical {
                    rotation: rotation.clone(),
                },
                mass: 1.0,
                center: Vector3::zeros(),
                inertia: Matrix3::identity(),
            }];
            for tau in [0.0, 0.3, 0.9] {
                let th = Vector3::new(
                    rotation[0].value(tau),
                    rotation[1].value(tau),
                    rotation[2].value(tau),
                );
                let st = states(&links, tau)[0];
                let want = Rotation3::from_scaled_axis(th);
                assert!((st.rotation - want.matrix()).amax() < 1e-15);
                let (lo, hi) = (
                    states(&links, tau - FD_STEP)[0],
                    states(&links, tau + FD_STEP)[0],
                );
                let dr = (hi.rotation - lo.rotation) / (2.0 * FD_STEP);
                let w = dr * st.rotation.transpose();
                let vee = Vector3::new(
                    w[(2, 1)] - w[(1, 2)],
                    w[(0, 2)] - w[(2, 0)],
                    w[(1, 0)] - w[(0, 1)],
                ) / 2.0;
                assert!((vee - st.omega).amax() <= FD_TOL * (1.0 + st.omega.amax()));
            }
        }
    }

    /// A box on a revolute joint through its centre, turned by q about z: its inertia is
    /// Rz(q) J Rz(q)ᵀ and its angular momentum J_zz q′ z; hung off its centre at r from the
    /// joint, the parallel-axis term m(|r|² E − r rᵀ) adds, and the momentum gains m r × r′.
    #[test]
    fn a_turned_box_has_the_hand_formula_inertia_and_momentum() {
        let m = 2.0;
        let j = box_inertia(m, [0.5, 0.2, 0.1]);
        let q = Profile::Linear {
            value: 0.7,
            rate: 1.3,
        };
        for offset in [Vector3::zeros(), Vector3::new(0.4, 0.0, 0.0)] {
            let links = [Link {
                parent: None,
                anchor: Vector3::zeros(),
                motion: Motion::Revolute {
                    axis: Vector3::z(),
                    angle: q.clone(),
                },
                mass: m,
                center: offset,
                inertia: j,
            }];
            let tau = 0.5;
            let st = states(&links, tau);
            let t = tree_mass(&links, &st, &Vector3::zeros(), &Vector3::zeros());
            let rz = *Rotation3::from_axis_angle(&Vector3::z_axis(), q.value(tau)).matrix();
            let r = rz * offset;
            let want = rz * j * rz.transpose()
                + (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * m;
            assert!((t.inertia - want).amax() < 1e-15);
            let dr = Vector3::z().cross(&r) * 1.3;
            let h = Vector3::z() * (j[(2, 2)] * 1.3) + r.cross(&dr) * m;
            assert!((t.h - h).amax() < 1e-15, "{} against {h}", t.h);
        }
    }

    /// The inertia's τ-derivative against central differences of the inertia of the whole
    /// chain about a moving point (the chain's own centre of mass).
    #[test]
    fn the_inertia_rate_is_the_rate_of_the_inertia() {
        let links = chain();
        let at = |tau: f64| {
            let st = states(&links, tau);
            let (m, x, dx) = first_moments(&links, &st);
            tree_mass(&links, &st, &(x / m), &(dx / m))
        };
        for tau in [0.1, 0.6, 1.2] {
            let (lo, mid, hi) = (at(tau - FD_STEP), at(tau), at(tau + FD_STEP));
            let fd = (hi.inertia - lo.inertia) / (2.0 * FD_STEP);
            assert!(
                (fd - mid.d_inertia).amax() <= FD_TOL * (1.0 + mid.d_inertia.amax()),
                "τ = {tau}"
            );
            let fdm = (hi.moment - lo.moment) / (2.0 * FD_STEP);
            assert!((fdm - mid.d_moment).amax() <= FD_TOL * (1.0 + mid.d_moment.amax()));
        }
    }

    #[test]
    fn a_parent_after_its_child_is_named() {
        let mut links = chain();
        links[1].parent = Some(2);
        assert_eq!(check_order(&links), Err(1));
    }
}

#[cfg(test)]
mod angle_tests {
    use super::*;

    /// The angle of a rotation built from a known angle: a few roundings of O(1) numbers.
    const ANGLE_TOL: f64 = 1e-14;

    #[test]
    fn rotation_angle_is_the_angle_near_zero_and_pi() {
        let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
        for a in [0.0, 1e-9, 1e-4, 0.7, 2.0, 3.1, std::f64::consts::PI] {
            let r = *Rotation3::from_scaled_axis(axis * a).matrix();
            assert!(
                (rotation_angle(&r) - a).abs() <= ANGLE_TOL,
                "{a}: {}",
                rotation_angle(&r)
            );
        }
        // A rounding away from orthogonal: the arccosine of the trace would be NaN here.
        let r = Matrix3::identity() * (1.0 + 1e-15);
        assert!(rotation_angle(&r).abs() <= ANGLE_TOL);
    }
}
