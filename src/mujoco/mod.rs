//! MuJoCo, the second full-dynamics engine: the body as MuJoCo XML (MJCF, [`mjcf`]) and,
//! behind the cargo feature `mujoco`, the engine itself through the MuJoCo C library.
//!
//! The model ([`mjcf::Mjcf`]): the base is a free body with its mass properties; a point mass on
//! a line path is a body on one slide joint along the line, on a 3-D curve a body on three
//! slides along the base axes; a rotor is a body on a hinge about its axis. No gravity, no
//! contacts, RK4. World = principal frame at t = 0 with the system centre of mass at rest at
//! the origin, as in the rapier model ([`crate::mass_geometry::WorldStart`]); the keyframe `start`
//! holds that state. Every part joint has a motor (a generalised force, gear 1): what drives the
//! prescribed motion is the engine's business, the file carries the prescribed joint
//! trajectories beside it ([`mjcf::Mjcf::trajectory`]).
//!
//! MuJoCo's conventions used here (MJCF reference, MuJoCo 4.2): `quat` is (w, x, y, z);
//! `fullinertia` is (Ixx, Iyy, Izz, Ixy, Ixz, Iyz) of the tensor about the body's centre of mass
//! in body axes; a free joint's qpos is (position, quaternion) of the body frame in world axes
//! and its qvel (linear velocity of the body origin in world axes, angular velocity in body
//! axes); several joints in one body compose in the order written.

#[cfg(feature = "mujoco")]
pub mod engine;
pub mod mjcf;
#[cfg(feature = "mujoco")]
pub mod run;

use crate::mass_geometry::GeometryError;

/// The version of the MuJoCo library this build runs (`4.2.0`), none in a build without the
/// feature `mujoco`: what provenance records of a run by the MuJoCo engine.
pub fn version() -> Option<String> {
    #[cfg(feature = "mujoco")]
    return Some(engine::version());
    #[cfg(not(feature = "mujoco"))]
    None
}

/// Errors of the MuJoCo export and engine.
#[derive(Debug, thiserror::Error)]
pub enum MujocoError {
    /// A setting out of its range.
    #[error(transparent)]
    Setting(#[from] crate::setting::SettingError),
    /// An abstract body (moments given directly) has no parts to model.
    #[error("an abstract body (A, B, C, f given directly) has no parts to write as MJCF")]
    AbstractBody,
    /// The body's mass geometry failed.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// Writing the files.
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    /// MuJoCo itself failed (compiling the model, a step).
    #[error("MuJoCo ({call}): {message}")]
    Engine {
        /// What was called.
        call: &'static str,
        /// MuJoCo's message.
        message: String,
    },
    /// The start lies on a separatrix (its domain is undefined).
    #[error("the start lies on a separatrix")]
    OnSeparatrix,
    /// The state stopped being finite.
    #[error("the MuJoCo state is not finite at t = {t}")]
    NotFinite {
        /// Time.
        t: f64,
    },
}

impl MujocoError {
    /// A stable identifier of the kind of error (`mujoco.<what>`, or the geometry's kind).
    pub fn kind(&self) -> &'static str {
        match self {
            MujocoError::AbstractBody => "mujoco.abstract_body",
            MujocoError::Geometry(g) => g.kind(),
            MujocoError::Output(o) => o.kind(),
            MujocoError::Setting(_) => "mujoco.setting",
            MujocoError::Engine { .. } => "mujoco.engine",
            MujocoError::OnSeparatrix => "mujoco.on_separatrix",
            MujocoError::NotFinite { .. } => "mujoco.not_finite",
        }
    }
}
