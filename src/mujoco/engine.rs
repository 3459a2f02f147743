//! MuJoCo through its C library (feature `mujoco`): a compiled model and its state, behind the
//! C shim `src/mujoco/shim.c` (plain C arguments only, so nothing here depends on the layout
//! of MuJoCo's structs). MuJoCo's fatal errors come back as [`MujocoError::Engine`] instead of
//! ending the process; its warnings are counted ([`warnings`]).

use super::MujocoError;
use crate::setting::SettingError;
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use std::ffi::{c_char, c_int, CStr, CString};
use std::ptr::NonNull;

mod ffi {
    use std::ffi::{c_char, c_int, c_void};

    /// MuJoCo's `mjModel`, opaque.
    #[repr(C)]
    pub struct MjModel {
        _private: [u8; 0],
    }

    /// MuJoCo's `mjData`, opaque.
    #[repr(C)]
    pub struct MjData {
        _private: [u8; 0],
    }

    extern "C" {
        pub fn ot_version() -> c_int;
        pub fn ot_version_string() -> *const c_char;
        pub fn ot_header_version() -> c_int;
        pub fn ot_last_error() -> *const c_char;
        pub fn ot_warning_count() -> c_int;
        pub fn ot_load_xml(xml: *const c_char, error: *mut c_char, error_sz: c_int)
            -> *mut MjModel;
        pub fn ot_load_file(
            path: *const c_char,
            error: *mut c_char,
            error_sz: c_int,
        ) -> *mut MjModel;
        pub fn ot_delete_model(m: *mut MjModel);
        pub fn ot_make_data(m: *const MjModel) -> *mut MjData;
        pub fn ot_delete_data(d: *mut MjData);
        pub fn ot_nbody(m: *const MjModel) -> c_int;
        pub fn ot_nq(m: *const MjModel) -> c_int;
        pub fn ot_nv(m: *const MjModel) -> c_int;
        pub fn ot_nu(m: *const MjModel) -> c_int;
        pub fn ot_nkey(m: *const MjModel) -> c_int;
        pub fn ot_timestep(m: *const MjModel) -> f64;
        pub fn ot_set_timestep(m: *mut MjModel, dt: f64);
        pub fn ot_integrator(m: *const MjModel) -> c_int;
        pub fn ot_body_name(m: *const MjModel, i: c_int) -> *const c_char;
        pub fn ot_njnt(m: *const MjModel) -> c_int;
        pub fn ot_joint_name(m: *const MjModel, i: c_int) -> *const c_char;
        pub fn ot_joint_qposadr(m: *const MjModel, i: c_int) -> c_int;
        pub fn ot_body_parent(m: *const MjModel, i: c_int) -> c_int;
        pub fn ot_body_mass(m: *const MjModel, i: c_int) -> f64;
        pub fn ot_body_inertial(
            m: *const MjModel,
            i: c_int,
            ipos: *mut f64,
            inertia: *mut f64,
            iquat: *mut f64,
        );
        pub fn ot_reset_key(m: *const MjModel, d: *mut MjData, key: c_int) -> c_int;
        pub fn ot_qpos(d: *mut MjData) -> *mut f64;
        pub fn ot_qvel(d: *mut MjData) -> *mut f64;
        pub fn ot_time(d: *const MjData) -> f64;
        pub fn ot_subtree(
            m: *const MjModel,
            d: *mut MjData,
            i: c_int,
            com: *mut f64,
            linvel: *mut f64,
            angmom: *mut f64,
        ) -> c_int;
        pub fn ot_step(m: *const MjModel, d: *mut MjData, n: c_int) -> c_int;
        pub fn ot_step_driven(
            m: *const MjModel,
            d: *mut MjData,
            n: c_int,
            f: extern "C" fn(*mut c_void, *const MjModel, *mut MjData),
            user: *mut c_void,
        ) -> c_int;
        pub fn ot_full_mass(m: *const MjModel, d: *const MjData, dst: *mut f64);
        pub fn ot_qfrc_bias(d: *const MjData) -> *const f64;
        pub fn ot_ctrl(d: *mut MjData) -> *mut f64;
        pub fn ot_system_inertia(
            m: *const MjModel,
            d: *mut MjData,
            tensor: *mut f64,
            com: *mut f64,
            mass: *mut f64,
        ) -> c_int;
    }
}

/// The version of the MuJoCo library this process runs, as MuJoCo writes it (`4.2.0`).
pub fn version() -> String {
    // SAFETY: MuJoCo returns a NUL-terminated static string.
    unsafe { CStr::from_ptr(ffi::ot_version_string()) }
        .to_string_lossy()
        .into_owned()
}

/// The library this process loaded is the one whose headers the shim was compiled against
/// (the run path points at it; `LD_LIBRARY_PATH` or `LD_PRELOAD` could load another, whose
/// structs may differ).
fn check_version() -> Result<(), MujocoError> {
    // SAFETY: plain calls with no arguments.
    let (library, header) = unsafe { (ffi::ot_version(), ffi::ot_header_version()) };
    if library == header {
        Ok(())
    } else {
        Err(MujocoError::Engine {
            call: "load",
            message: format!(
                "the MuJoCo library loaded is {} (version number {library}), but overturn was \
                 built against the headers of version number {header}: rebuild, or unset \
                 LD_LIBRARY_PATH",
                version()
            ),
        })
    }
}

/// MuJoCo's warnings on this thread so far.
pub fn warnings() -> i32 {
    // SAFETY: reads a thread-local counter of the shim.
    unsafe { ffi::ot_warning_count() }
}

fn last_error() -> String {
    // SAFETY: the shim's message buffer is a NUL-terminated thread-local array.
    unsafe { CStr::from_ptr(ffi::ot_last_error()) }
        .to_string_lossy()
        .into_owned()
}

/// The shim's return code `rc` of `call`: 0, or MuJoCo's last error.
fn checked(rc: c_int, call: &'static str) -> Result<(), MujocoError> {
    if rc == 0 {
        Ok(())
    } else {
        Err(MujocoError::Engine {
            call,
            message: last_error(),
        })
    }
}

/// A body's mass properties as MuJoCo compiled them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertial {
    /// Mass.
    pub mass: f64,
    /// Centre of mass in the body frame.
    pub center: Vector3<f64>,
    /// Inertia tensor about the centre of mass in the body frame (from MuJoCo's principal
    /// moments and their frame).
    pub inertia: Matrix3<f64>,
}

/// The subtree of a body at the current state (world axes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Subtree {
    /// Its centre of mass.
    pub com: Vector3<f64>,
    /// The velocity of that centre.
    pub com_velocity: Vector3<f64>,
    /// Its angular momentum about that centre.
    pub angular_momentum: Vector3<f64>,
}

/// What a control callback sees at one evaluation of the dynamics (each RK4 stage): the
/// stage's time and state, MuJoCo's mass matrix and bias forces for it, and the controls to set.
pub struct Stage<'a> {
    /// The stage's time.
    pub time: f64,
    /// The mass matrix M(q), nv × nv, row-major.
    pub mass: &'a [f64],
    /// The bias forces c(q, q̇) (Coriolis, centrifugal): M q̈ + c = the applied forces.
    pub bias: &'a [f64],
    /// The actuator controls (here: generalised forces on the part joints, gear 1).
    pub ctrl: &'a mut [f64],
}

/// The closure of a driven step and what its trampoline reports back.
struct Driven<'f, F> {
    f: &'f mut F,
    nv: usize,
    nu: usize,
    mass: Vec<f64>,
    panicked: bool,
}

extern "C" fn trampoline<F: FnMut(Stage<'_>)>(
    user: *mut std::ffi::c_void,
    m: *const ffi::MjModel,
    d: *mut ffi::MjData,
) {
    // SAFETY: `user` is the `Driven` that `step_driven` passed for this call, alive and not
    // otherwise borrowed while MuJoCo steps.
    let drv = unsafe { &mut *user.cast::<Driven<'_, F>>() };
    if drv.panicked {
        return;
    }
    let (nv, nu) = (drv.nv, drv.nu);
    // SAFETY: MuJoCo's live model and data of this stage; the mass buffer holds nv² doubles,
    // qfrc_bias nv and ctrl nu.
    let (time, bias, ctrl) = unsafe {
        ffi::ot_full_mass(m, d, drv.mass.as_mut_ptr());
        (
            ffi::ot_time(d),
            std::slice::from_raw_parts(ffi::ot_qfrc_bias(d), nv),
            std::slice::from_raw_parts_mut(ffi::ot_ctrl(d), nu),
        )
    };
    let stage = Stage {
        time,
        mass: &drv.mass,
        bias,
        ctrl,
    };
    let f = &mut *drv.f;
    // A panic must not unwind into MuJoCo's C frames: it is reported after the step.
    if std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(stage))).is_err() {
        drv.panicked = true;
    }
}

/// A compiled MuJoCo model.
pub struct Model {
    ptr: NonNull<ffi::MjModel>,
}

impl Drop for Model {
    fn drop(&mut self) {
        // SAFETY: the pointer came from ot_load_xml and is dropped once.
        unsafe { ffi::ot_delete_model(self.ptr.as_ptr()) }
    }
}

fn count(n: c_int) -> usize {
    usize::try_from(n).unwrap_or(0)
}

impl Model {
    /// Compiles MJCF text.
    pub fn from_xml(xml: &str) -> Result<Self, MujocoError> {
        Self::load(xml.as_bytes(), "the MJCF text", ffi::ot_load_xml)
    }

    /// Compiles a model file (MJCF or URDF) as MuJoCo reads it from its path: its includes
    /// and meshes found from its folder.
    pub fn from_file(path: &std::path::Path) -> Result<Self, MujocoError> {
        Self::load(
            path.to_string_lossy().as_bytes(),
            "the path",
            ffi::ot_load_file,
        )
    }

    /// Compiles `input` (`what`: MJCF text or a path) by the shim's `load`, with MuJoCo's
    /// error message on failure.
    fn load(
        input: &[u8],
        what: &str,
        load: unsafe extern "C" fn(*const c_char, *mut c_char, c_int) -> *mut ffi::MjModel,
    ) -> Result<Self, MujocoError> {
        check_version()?;
        let text = CString::new(input).map_err(|_| MujocoError::Engine {
            call: "load",
            message: format!("{what} holds a NUL byte"),
        })?;
        let mut error = vec![0 as c_char; 1024];
        // SAFETY: NUL-terminated input, an error buffer of the size passed.
        let ptr = unsafe { load(text.as_ptr(), error.as_mut_ptr(), 1024) };
        Self::loaded(ptr, &error)
    }

    /// The model `ptr` points to, or the error MuJoCo wrote into `error`.
    fn loaded(ptr: *mut ffi::MjModel, error: &[c_char]) -> Result<Self, MujocoError> {
        NonNull::new(ptr).map(|ptr| Self { ptr }).ok_or_else(|| {
            // SAFETY: MuJoCo writes a NUL-terminated message into the buffer.
            let message = unsafe { CStr::from_ptr(error.as_ptr()) }
                .to_string_lossy()
                .into_owned();
            MujocoError::Engine {
                call: "load",
                message,
            }
        })
    }

    fn raw(&self) -> *const ffi::MjModel {
        self.ptr.as_ptr()
    }

    /// Bodies, the world body 0 included.
    pub fn nbody(&self) -> usize {
        // SAFETY: a live model.
        count(unsafe { ffi::ot_nbody(self.raw()) })
    }

    /// Position coordinates.
    pub fn nq(&self) -> usize {
        // SAFETY: a live model.
        count(unsafe { ffi::ot_nq(self.raw()) })
    }

    /// Degrees of freedom.
    pub fn nv(&self) -> usize {
        // SAFETY: a live model.
        count(unsafe { ffi::ot_nv(self.raw()) })
    }

    /// Actuators.
    pub fn nu(&self) -> usize {
        // SAFETY: a live model.
        count(unsafe { ffi::ot_nu(self.raw()) })
    }

    /// Keyframes.
    pub fn nkey(&self) -> usize {
        // SAFETY: a live model.
        count(unsafe { ffi::ot_nkey(self.raw()) })
    }

    /// The integration step.
    pub fn timestep(&self) -> f64 {
        // SAFETY: a live model.
        unsafe { ffi::ot_timestep(self.raw()) }
    }

    /// Sets the integration step (MuJoCo's `opt.timestep`; no check: the caller's).
    pub fn set_timestep(&mut self, dt: f64) {
        // SAFETY: a live model, borrowed mutably; no Data steps it meanwhile (a Data borrows
        // the model).
        unsafe { ffi::ot_set_timestep(self.ptr.as_ptr(), dt) }
    }

    /// The integrator is RK4 (`mjINT_RK4` = 1).
    pub fn is_rk4(&self) -> bool {
        // SAFETY: a live model.
        unsafe { ffi::ot_integrator(self.raw()) == 1 }
    }

    fn check_body(&self, i: usize) -> Result<c_int, MujocoError> {
        if i < self.nbody() {
            Ok(i as c_int)
        } else {
            Err(MujocoError::from(SettingError::new(
                "body index",
                i as f64,
                "below the model's number of bodies",
            )))
        }
    }

    /// The joints' names (empty for an unnamed one) and their first coordinates in qpos.
    pub fn joints(&self) -> Vec<(String, usize)> {
        // SAFETY: plain reads of the model's sizes.
        let n = count(unsafe { ffi::ot_njnt(self.raw()) });
        (0..n)
            .map(|i| {
                let i = i as c_int;
                // SAFETY: a valid joint index; MuJoCo returns NULL or a NUL-terminated name it
                // owns, alive as long as the model.
                let p = unsafe { ffi::ot_joint_name(self.raw(), i) };
                let name = if p.is_null() {
                    String::new()
                } else {
                    // SAFETY: non-null and NUL-terminated.
                    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
                };
                // SAFETY: a valid joint index.
                (name, count(unsafe { ffi::ot_joint_qposadr(self.raw(), i) }))
            })
            .collect()
    }

    /// The name of body `i` (empty if it has none).
    pub fn body_name(&self, i: usize) -> Result<String, MujocoError> {
        let i = self.check_body(i)?;
        // SAFETY: a valid body index; MuJoCo returns NULL or a NUL-terminated name it owns.
        let p = unsafe { ffi::ot_body_name(self.raw(), i) };
        Ok(if p.is_null() {
            String::new()
        } else {
            // SAFETY: non-null, NUL-terminated, alive as long as the model.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        })
    }

    /// The parent of body `i` (0 for the children of the world; the world is its own).
    pub fn body_parent(&self, i: usize) -> Result<usize, MujocoError> {
        let i = self.check_body(i)?;
        // SAFETY: a valid body index.
        Ok(count(unsafe { ffi::ot_body_parent(self.raw(), i) }))
    }

    /// Body `i`'s mass properties as compiled.
    pub fn inertial(&self, i: usize) -> Result<Inertial, MujocoError> {
        let i = self.check_body(i)?;
        let (mut ipos, mut inertia, mut iquat) = ([0.0; 3], [0.0; 3], [0.0; 4]);
        // SAFETY: a valid body index and arrays of the sizes the shim writes.
        let mass = unsafe {
            ffi::ot_body_inertial(
                self.raw(),
                i,
                ipos.as_mut_ptr(),
                inertia.as_mut_ptr(),
                iquat.as_mut_ptr(),
            );
            ffi::ot_body_mass(self.raw(), i)
        };
        let r = UnitQuaternion::from_quaternion(Quaternion::new(
            iquat[0], iquat[1], iquat[2], iquat[3],
        ))
        .to_rotation_matrix();
        let tensor =
            r.matrix() * Matrix3::from_diagonal(&Vector3::from(inertia)) * r.matrix().transpose();
        Ok(Inertial {
            mass,
            center: Vector3::from(ipos),
            inertia: tensor,
        })
    }
}

/// A state of a model (MuJoCo's `mjData`).
pub struct Data<'m> {
    model: &'m Model,
    ptr: NonNull<ffi::MjData>,
}

impl Drop for Data<'_> {
    fn drop(&mut self) {
        // SAFETY: the pointer came from ot_make_data and is dropped once.
        unsafe { ffi::ot_delete_data(self.ptr.as_ptr()) }
    }
}

impl<'m> Data<'m> {
    /// A fresh state of `model` (at its qpos0, at rest).
    pub fn new(model: &'m Model) -> Result<Self, MujocoError> {
        // SAFETY: a live model.
        let ptr = unsafe { ffi::ot_make_data(model.raw()) };
        NonNull::new(ptr)
            .map(|ptr| Self { model, ptr })
            .ok_or_else(|| MujocoError::Engine {
                call: "make data",
                message: last_error(),
            })
    }

    /// Sets the state to keyframe `key`.
    pub fn reset_to_key(&mut self, key: usize) -> Result<(), MujocoError> {
        if key >= self.model.nkey() {
            return Err(MujocoError::from(SettingError::new(
                "keyframe",
                key as f64,
                "below the model's number of keyframes",
            )));
        }
        // SAFETY: live model and data of that model, a valid key.
        unsafe { ffi::ot_reset_key(self.model.raw(), self.ptr.as_ptr(), key as c_int) };
        Ok(())
    }

    /// The position coordinates.
    pub fn qpos(&mut self) -> &mut [f64] {
        let n = self.model.nq();
        // SAFETY: mjData's qpos has nq doubles for as long as the data lives; borrowed mutably.
        unsafe { std::slice::from_raw_parts_mut(ffi::ot_qpos(self.ptr.as_ptr()), n) }
    }

    /// The velocity coordinates.
    pub fn qvel(&mut self) -> &mut [f64] {
        let n = self.model.nv();
        // SAFETY: mjData's qvel has nv doubles for as long as the data lives; borrowed mutably.
        unsafe { std::slice::from_raw_parts_mut(ffi::ot_qvel(self.ptr.as_ptr()), n) }
    }

    /// Simulation time.
    pub fn time(&self) -> f64 {
        // SAFETY: live data.
        unsafe { ffi::ot_time(self.ptr.as_ptr()) }
    }

    /// Body `i`'s subtree at the current state (runs MuJoCo's forward pass first).
    pub fn subtree(&mut self, i: usize) -> Result<Subtree, MujocoError> {
        let i = self.model.check_body(i)?;
        let (mut com, mut v, mut l) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        // SAFETY: live model and data, a valid body, arrays of three doubles.
        let rc = unsafe {
            ffi::ot_subtree(
                self.model.raw(),
                self.ptr.as_ptr(),
                i,
                com.as_mut_ptr(),
                v.as_mut_ptr(),
                l.as_mut_ptr(),
            )
        };
        checked(rc, "forward")?;
        Ok(Subtree {
            com: Vector3::from(com),
            com_velocity: Vector3::from(v),
            angular_momentum: Vector3::from(l),
        })
    }

    /// The dense mass matrix M(q) (nv × nv, row-major) of the last forward pass ([`subtree`]
    /// and [`system_inertial`] run one).
    ///
    /// [`subtree`]: Self::subtree
    /// [`system_inertial`]: Self::system_inertial
    pub fn mass_matrix(&self) -> Vec<f64> {
        let nv = self.model.nv();
        let mut m = vec![0.0; nv * nv];
        // SAFETY: live model and data, a buffer of nv² doubles.
        unsafe { ffi::ot_full_mass(self.model.raw(), self.ptr.as_ptr(), m.as_mut_ptr()) };
        m
    }

    /// All bodies together at the current state (runs MuJoCo's forward pass first): their mass,
    /// common centre of mass and inertia tensor about it, world axes.
    pub fn system_inertial(&mut self) -> Result<Inertial, MujocoError> {
        let (mut t, mut c, mut mass) = ([0.0; 9], [0.0; 3], 0.0);
        // SAFETY: live model and data, arrays of the sizes the shim writes.
        let rc = unsafe {
            ffi::ot_system_inertia(
                self.model.raw(),
                self.ptr.as_ptr(),
                t.as_mut_ptr(),
                c.as_mut_ptr(),
                &mut mass,
            )
        };
        checked(rc, "forward")?;
        Ok(Inertial {
            mass,
            center: Vector3::from(c),
            inertia: Matrix3::from_row_slice(&t),
        })
    }

    /// `n` steps of the model's integrator with `f` as the control callback, called at every
    /// evaluation of the dynamics (four per RK4 step) with that stage's [`Stage`].
    pub fn step_driven<F: FnMut(Stage<'_>)>(
        &mut self,
        n: usize,
        f: &mut F,
    ) -> Result<(), MujocoError> {
        let n = c_int::try_from(n).map_err(|_| {
            MujocoError::from(SettingError::new(
                "steps in one call",
                n as f64,
                "at most 2^31 − 1",
            ))
        })?;
        let nv = self.model.nv();
        let mut drv = Driven {
            f,
            nv,
            nu: self.model.nu(),
            mass: vec![0.0; nv * nv],
            panicked: false,
        };
        // SAFETY: live model and data; the trampoline gets `drv` back, which outlives the call.
        let rc = unsafe {
            ffi::ot_step_driven(
                self.model.raw(),
                self.ptr.as_ptr(),
                n,
                trampoline::<F>,
                (&mut drv as *mut Driven<'_, F>).cast(),
            )
        };
        if drv.panicked {
            return Err(MujocoError::Engine {
                call: "control callback",
                message: "the callback panicked; the step went on without it".to_owned(),
            });
        }
        checked(rc, "step")?;
        Ok(())
    }

    /// `n` steps of the model's integrator.
    pub fn step(&mut self, n: usize) -> Result<(), MujocoError> {
        let n = c_int::try_from(n).map_err(|_| {
            MujocoError::from(SettingError::new(
                "steps in one call",
                n as f64,
                "at most 2^31 − 1",
            ))
        })?;
        // SAFETY: live model and data of that model.
        if unsafe { ffi::ot_step(self.model.raw(), self.ptr.as_ptr(), n) } != 0 {
            return Err(MujocoError::Engine {
                call: "step",
                message: last_error(),
            });
        }
        Ok(())
    }
}
