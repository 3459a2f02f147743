//! Observation of the rapier system: velocities, momentum, angular momentum and energy of all
//! bodies, G in principal axes, the joints' tracking errors, and the rows and result of a run.

use super::convert::{from_rapier_matrix, from_rapier_vector};
use super::{RapierError, RapierModel};
use crate::full::{FullRow, JointRow};
use crate::mass_geometry::path_state;
use crate::reduced::{Frozen, TrajectoryRow};
use nalgebra::{Matrix3, Vector3};
use rapier3d_f64::math::Matrix;
use rapier3d_f64::prelude::*;

/// Momentum, angular momentum and kinetic energy of all bodies, world axes.
pub(super) struct Sums {
    /// Linear momentum.
    pub(super) p: Vector3<f64>,
    /// Angular momentum about the system centre of mass.
    pub(super) l: Vector3<f64>,
    /// The system centre of mass.
    pub(super) c: Vector3<f64>,
    /// Total mass.
    pub(super) m: f64,
    /// Inertia tensor about the centre of mass.
    pub(super) i_sys: Matrix3<f64>,
    /// Kinetic energy.
    pub(super) e: f64,
}

/// A body's inertia tensor about its centre of mass, world axes.
fn world_inertia(rb: &RigidBody) -> Matrix3<f64> {
    let mp = &rb.mass_properties().local_mprops;
    let r = from_rapier_matrix(&Matrix::from_quat(
        *rb.rotation() * mp.principal_inertia_local_frame,
    ));
    r * Matrix3::from_diagonal(&from_rapier_vector(mp.principal_inertia())) * r.transpose()
}

impl RapierModel {
    /// (handle, linear velocity of the centre of mass, angular velocity) of every body of
    /// system `sys`, base first: rapier's for impulse joints, J·q̇ for multibody links (their
    /// rigid-body velocities lag one step).
    pub(super) fn velocities(
        &self,
        sys: usize,
    ) -> Vec<(RigidBodyHandle, Vector3<f64>, Vector3<f64>)> {
        let handles = self.systems[sys].handles();
        let mb = self
            .multibody
            .and_then(|mh| self.multibody_joints.get(mh))
            .map(|(mb, _)| mb);
        handles
            .map(|h| {
                if let (Some(mb), Some(link)) = (mb, self.multibody_joints.rigid_body_link(h)) {
                    let v6 = mb.body_jacobian(link.id) * mb.generalized_velocity();
                    (
                        h,
                        Vector3::new(v6[0], v6[1], v6[2]),
                        Vector3::new(v6[3], v6[4], v6[5]),
                    )
                } else {
                    let rb = &self.bodies[h];
                    (
                        h,
                        from_rapier_vector(rb.linvel()),
                        from_rapier_vector(rb.angvel()),
                    )
                }
            })
            .collect()
    }

    /// Totals of every body of system `sys`, world axes, about its centre of mass.
    pub(super) fn sums(&self, sys: usize) -> Sums {
        let vel = self.velocities(sys);
        let mut m = 0.0;
        let mut mc = Vector3::zeros();
        for (h, ..) in &vel {
            let rb = &self.bodies[*h];
            m += rb.mass();
            mc += from_rapier_vector(rb.center_of_mass()) * rb.mass();
        }
        let c = mc / m;
        let mut t = Sums {
            p: Vector3::zeros(),
            l: Vector3::zeros(),
            c,
            m,
            i_sys: Matrix3::zeros(),
            e: 0.0,
        };
        for (h, v, w) in &vel {
            let rb = &self.bodies[*h];
            let iw = world_inertia(rb);
            let x = from_rapier_vector(rb.center_of_mass()) - c;
            t.p += v * rb.mass();
            t.l += iw * w + x.cross(v) * rb.mass();
            t.i_sys +=
                iw + (Matrix3::identity() * x.norm_squared() - x * x.transpose()) * rb.mass();
            t.e += 0.5 * rb.mass() * v.norm_squared() + 0.5 * w.dot(&(iw * w));
        }
        t
    }

    /// (L_world about the system COM, kinetic energy, base attitude) of system `sys`.
    pub(super) fn totals(&self, sys: usize) -> (Vector3<f64>, f64, Matrix3<f64>) {
        let t = self.sums(sys);
        let qb = from_rapier_matrix(&Matrix::from_quat(
            *self.bodies[self.systems[sys].base].rotation(),
        ));
        (t.l, t.e, qb)
    }

    /// The pose error of every link of system `sys` relative to its parent now (tree order):
    /// (position error, angle error), see [`JointRow`].
    pub(super) fn link_errors(&self, sys: usize) -> Vec<(f64, f64)> {
        let system = &self.systems[sys];
        let tau = self.eps * self.t;
        let pose = |h: RigidBodyHandle| {
            let rb = &self.bodies[h];
            (
                from_rapier_matrix(&Matrix::from_quat(*rb.rotation())),
                from_rapier_vector(rb.translation()),
            )
        };
        system
            .links
            .iter()
            .map(|l| {
                let tl = &self.geometry.links()[l.index];
                let (rp, xp) = pose(system.parent_body(tl.parent));
                let (rc, xc) = pose(l.body);
                let jm = crate::kinematics::joint_motion(&tl.motion, tau);
                let dx = rp.transpose() * (xc - xp) - (tl.anchor + jm.offset);
                let dr = jm.rotation.transpose() * rp.transpose() * rc;
                (dx.norm(), crate::kinematics::rotation_angle(&dr))
            })
            .collect()
    }

    /// The joint rows of system `sys` now, one per link (`errors` from [`link_errors`]).
    pub(super) fn joint_rows(&self, errors: &[(f64, f64)], sys: usize) -> Vec<JointRow> {
        self.systems[sys]
            .links
            .iter()
            .zip(errors)
            .map(|(l, &(p, a))| JointRow {
                t: self.t,
                tau: self.eps * self.t,
                link: self.geometry.link_name(l.index).to_owned(),
                joint: self.geometry.links()[l.index].motion.kind(),
                position_error: p,
                angle_error: a,
            })
            .collect()
    }

    /// Tracking errors of system `sys` now: (largest position error of the balls and the link
    /// joints, largest relative spin-rate error of the rotors), with the links' errors `links`
    /// ([`link_errors`](Self::link_errors)).
    pub(super) fn tracking(&self, sys: usize, links: &[(f64, f64)]) -> (f64, f64) {
        let system = &self.systems[sys];
        let base = &self.bodies[system.base];
        let qb = from_rapier_matrix(&Matrix::from_quat(*base.rotation()));
        let xb = from_rapier_vector(base.translation());
        let tau = self.eps * self.t;
        let pos = system
            .points
            .iter()
            .map(|p| {
                let x = from_rapier_vector(self.bodies[p.body].translation());
                (qb.transpose() * (x - xb) - path_state(&p.path, tau).r).norm()
            })
            .fold(0.0, f64::max)
            .max(links.iter().map(|e| e.0).fold(0.0, f64::max));
        let vel = self.velocities(sys);
        let wb = vel[0].2;
        let spin = system
            .rotors
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let want = r.spin.sample(tau).d1 * self.eps;
                let got = (vel[1 + system.points.len() + i].2 - wb).dot(&(qb * r.axis));
                (got - want).abs() / r.rate_scale
            })
            .fold(0.0, f64::max);
        (pos, spin)
    }

    /// G in principal axes at the current τ, from L_world and the base attitude.
    pub(super) fn principal_g(
        &self,
        lw: &Vector3<f64>,
        qb: &Matrix3<f64>,
    ) -> Result<Vector3<f64>, RapierError> {
        let s = self.geometry.sample(self.eps * self.t)?;
        let axes = s.frame.map_or_else(Matrix3::identity, |f| f.axes);
        Ok((qb * axes).transpose() * lw)
    }

    /// The slow parameters at τ, as the reduced model's recorder wants them.
    pub(super) fn frozen(&self, tau: f64) -> Result<Frozen, RapierError> {
        let s = self.geometry.sample(tau)?;
        Ok(Frozen::new(s.moments, [s.f.x, s.f.y, s.f.z]))
    }

    /// The row of an observation now: L_world `lw` (`lw0` at t = 0), kinetic energy `e`, G in
    /// principal axes `gp`, the slow parameters `fr` at the current τ and the tracking errors
    /// `track` ([`tracking`](Self::tracking)).
    pub(super) fn row(
        &self,
        track: (f64, f64),
        lw: &Vector3<f64>,
        lw0: &Vector3<f64>,
        e: f64,
        gp: &Vector3<f64>,
        fr: &Frozen,
    ) -> FullRow {
        let tr = TrajectoryRow::new(self.t, self.eps * self.t, &[gp.x, gp.y, gp.z], fr);
        FullRow::observed(&tr, lw, lw0, e, track.0, track.1)
    }
}
