//! Driving the joints: each step's motor targets or, with kinematic links, the prescribed link
//! rates with their reaction on the root, and access to the multibody.

use super::build::{link_targets, spherical_frame2, Link, PointJoint};
use super::convert::from_rapier_vector;
use super::observe::Sums;
use super::{Joints, RapierError, RapierModel};
use crate::body::PathSpec;
use crate::mass_geometry::path_state;
use nalgebra::Vector3;
use rapier3d_f64::prelude::*;

impl RapierModel {
    /// The joint data of a part, for setting its motor.
    fn joint_data(&mut self, link: Link) -> Option<&mut GenericJoint> {
        match link {
            Link::Impulse(h) => self.impulse_joints.get_mut(h, false).map(|j| &mut j.data),
            Link::Multibody { id, .. } => {
                let (mb, _) = self.multibody_joints.get_mut(self.multibody?)?;
                mb.link_mut(id).map(|l| &mut l.joint.data)
            }
        }
    }

    /// The prescribed rates of every part's coordinates over the step ending at t1 (at its
    /// midpoint): (first coordinate index, rates), of the first system (the multibody's).
    pub(super) fn prescribed_rates(&self, t1: f64) -> Vec<(Link, Vec<f64>)> {
        let eps = self.eps;
        let tau_mid = eps * (t1 - 0.5 * self.opts.dt);
        let sys = &self.systems[0];
        let mut out = Vec::with_capacity(sys.points.len() + sys.rotors.len());
        for p in &sys.points {
            let rates = match (&p.kind, &p.path) {
                (PointJoint::Line, PathSpec::Line { s, .. }) => vec![s.sample(tau_mid).d1 * eps],
                _ => {
                    let d = path_state(&p.path, tau_mid).dr * eps;
                    vec![d.x, d.y, d.z]
                }
            };
            out.push((p.joint, rates));
        }
        for r in &sys.rotors {
            out.push((r.joint, vec![r.spin.sample(tau_mid).d1 * eps]));
        }
        out
    }

    /// Sets every motor's target for the step ending at t1 (or, with kinematic links, their
    /// rates, with the reaction on the root), the same targets for every copy of the body.
    pub(super) fn drive(&mut self, t1: f64) -> Result<(), RapierError> {
        if self.opts.joints == Joints::MultibodyKinematic {
            return self.drive_kinematic(t1);
        }
        let (eps, dt) = (self.eps, self.opts.dt);
        let tau1 = eps * t1;
        // The links' position targets at the step's start: rapier measures a joint's error on
        // the positions the step starts from and moves the link at the rate target over the
        // step, so a target at its end made the link lead by one step's motion (ω·dt: 7.5e-4
        // rad on a link spinning at 3 rad per time unit).
        let tau0 = eps * (t1 - dt);
        let tau_mid = eps * (t1 - 0.5 * dt);
        let (k, c) = (self.opts.motor_stiffness, self.opts.motor_damping);
        let k_link = self.opts.link_motor_stiffness;
        // The targets of the parts (the paths are those of every copy).
        let points: Vec<(Vector3<f64>, Vector3<f64>, bool)> = self.systems[0]
            .points
            .iter()
            .map(|p| match (&p.kind, &p.path) {
                (PointJoint::Line, PathSpec::Line { s, .. }) => (
                    Vector3::new(s.value(tau1), 0.0, 0.0),
                    Vector3::new(s.sample(tau_mid).d1 * eps, 0.0, 0.0),
                    true,
                ),
                _ => (
                    path_state(&p.path, tau1).r,
                    path_state(&p.path, tau_mid).dr * eps,
                    false,
                ),
            })
            .collect();
        let rates: Vec<f64> = self.systems[0]
            .rotors
            .iter()
            .map(|r| r.spin.sample(tau_mid).d1 * eps)
            .collect();
        let gain = self.opts.rotor_gain;
        type Commands = (Vec<(JointAxis, f64, f64)>, Option<Pose>);
        let links: Vec<Commands> = self.systems[0]
            .links
            .iter()
            .map(|l| {
                let motion = &self.geometry.links()[l.index].motion;
                (
                    link_targets(motion, tau0, tau_mid, eps),
                    spherical_frame2(motion, tau0),
                )
            })
            .collect();
        for s in 0..self.systems.len() {
            for (i, (end, mid, line)) in points.iter().enumerate() {
                let link = self.systems[s].points[i].joint;
                let Some(j) = self.joint_data(link) else {
                    continue;
                };
                if *line {
                    j.set_motor(JointAxis::LinX, end.x, mid.x, k, c);
                } else {
                    for (a, axis) in [JointAxis::LinX, JointAxis::LinY, JointAxis::LinZ]
                        .into_iter()
                        .enumerate()
                    {
                        j.set_motor(axis, end[a], mid[a], k, c);
                    }
                }
            }
            for (i, rate) in rates.iter().enumerate() {
                let link = self.systems[s].rotors[i].joint;
                if let Some(j) = self.joint_data(link) {
                    j.set_motor_velocity(JointAxis::AngX, *rate, gain);
                }
            }
            for (i, (commands, frame2)) in links.iter().enumerate() {
                let link = self.systems[s].links[i].joint;
                if let Some(j) = self.joint_data(link) {
                    if let Some(f) = frame2 {
                        j.set_local_frame2(*f);
                    }
                    for (axis, target, rate) in commands {
                        j.set_motor(*axis, *target, *rate, k_link, c);
                    }
                }
            }
        }
        Ok(())
    }

    /// Kinematic links: their rates set to the prescribed ones, and the change of the total
    /// momentum and angular momentum this makes undone by a rigid change of the root's velocity
    /// (rapier's kinematic links do not push back on the root).
    fn drive_kinematic(&mut self, t1: f64) -> Result<(), RapierError> {
        let rates = self.prescribed_rates(t1);
        let Sums { p: p0, l: l0, .. } = self.sums(0);
        {
            let mb = self.multibody_mut()?;
            let mut v = mb.generalized_velocity_mut();
            for (link, r) in &rates {
                if let Link::Multibody { dof, .. } = link {
                    for (k, x) in r.iter().enumerate() {
                        v[dof + k] = *x;
                    }
                }
            }
        }
        let Sums {
            p: p1,
            l: l1,
            c,
            m,
            i_sys,
            ..
        } = self.sums(0);
        let inv = i_sys
            .try_inverse()
            .ok_or(RapierError::NotFinite { t: self.t })?;
        let dw = -(inv * (l1 - l0));
        let xb = from_rapier_vector(self.bodies[self.systems[0].base].center_of_mass());
        let dvb = -(p1 - p0) / m + dw.cross(&(xb - c));
        self.add_root_twist(&dvb, &dw)
    }

    /// The multibody, mutably (an error if the model has none).
    pub(super) fn multibody_mut(&mut self) -> Result<&mut Multibody, RapierError> {
        let mh = self
            .multibody
            .ok_or(RapierError::Incompatible("the model has no multibody"))?;
        self.multibody_joints
            .get_mut(mh)
            .map(|(mb, _)| mb)
            .ok_or(RapierError::Incompatible("the multibody is gone"))
    }

    /// Adds to the root's generalized velocity what changes the base's centre-of-mass velocity
    /// by `dv` and its angular velocity by `dw` (world axes).
    pub(super) fn add_root_twist(
        &mut self,
        dv: &Vector3<f64>,
        dw: &Vector3<f64>,
    ) -> Result<(), RapierError> {
        let t = self.t;
        let mb = self.multibody_mut()?;
        let a: nalgebra::Matrix6<f64> = mb.body_jacobian(0).fixed_view::<6, 6>(0, 0).into_owned();
        let want = nalgebra::Vector6::new(dv.x, dv.y, dv.z, dw.x, dw.y, dw.z);
        let dq = a.lu().solve(&want).ok_or(RapierError::NotFinite { t })?;
        let mut v = mb.generalized_velocity_mut();
        for k in 0..6 {
            v[k] += dq[k];
        }
        Ok(())
    }
}
