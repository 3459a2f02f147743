//! Settings that apply to some engines or integrators only: one given on the command line
//! where it does not apply (`--scheme` with DOP853, `--integrator fixed` with the batched
//! engine, rapier's flags with MuJoCo, …) is refused naming both, before anything is read or
//! written. Defaults never count: only what the user gave.

use super::args::{EngineArg, FullEngineArg, IntegratorKind};
use super::commands::Command;
use super::Failure;
use overturn::runs::RunError;

/// What the reduced model's fixed step is for.
const FIXED_DT: &str = "it is the fixed-step splitting's step";
/// What the scheme is for.
const SCHEME: &str = "it is the fixed-step splitting's composition";
/// What rtol is for.
const RTOL: &str = "it is DOP853's tolerance";
/// What the reduced integrator is for.
const INTEGRATOR: &str =
    "it chooses the reduced model's integrator (--engine reduced, or --paired with rapier or mujoco)";
/// What the batched or fixed step is for.
const ENSEMBLE_DT: &str = "it is the step of the batched RK4 or of the fixed-step splitting";
/// What rapier's flags are for.
const RAPIER: &str = "it is a setting of the rapier engine";
/// What MuJoCo's step is for.
const MUJOCO_DT: &str = "it is MuJoCo's step";

/// rapier's settings of `full` and `compare`.
const RAPIER_FLAGS: [&str; 8] = [
    "dt",
    "substeps",
    "gyro",
    "joints",
    "stabilization",
    "motor_stiffness",
    "motor_damping",
    "link_motor_stiffness",
];

/// The refusal of `setting`, which does not apply to `to` = `value` (`why`: what it is for).
fn refuse(
    setting: &'static str,
    to: &'static str,
    value: &'static str,
    why: &'static str,
) -> Result<(), Failure> {
    Err(Failure::from(RunError::NotApplicable {
        setting,
        to,
        value,
        why,
    }))
}

/// The first setting of `given` that does not apply to `command`, as its error.
pub(crate) fn check(command: &Command, given: &[String]) -> Result<(), Failure> {
    let has = |id: &str| given.iter().any(|g| g == id);
    match command {
        Command::Reduced(a) => match a.reduced.integrator {
            IntegratorKind::Dop853 if has("dt") => refuse("dt", "integrator", "dop853", FIXED_DT),
            IntegratorKind::Dop853 if has("scheme") => {
                refuse("scheme", "integrator", "dop853", SCHEME)
            }
            IntegratorKind::Fixed if has("rtol") => refuse("rtol", "integrator", "fixed", RTOL),
            _ => Ok(()),
        },
        Command::Capture(a) => capture(a.engine, a.paired, a.reduced.integrator, &has),
        Command::Itinerary(a) => {
            let engine = engine_name(a.engine);
            if has("dt") && a.engine != EngineArg::Batch {
                return refuse("dt", "engine", engine, "it is the batched RK4's step");
            }
            if has("full_dt") && a.engine != EngineArg::Rapier {
                return refuse("full_dt", "engine", engine, RAPIER);
            }
            Ok(())
        }
        Command::Full(a) => match a.engine {
            FullEngineArg::Mujoco => match RAPIER_FLAGS.iter().find(|f| has(f)) {
                Some(f) => refuse(f, "engine", "mujoco", RAPIER),
                None => Ok(()),
            },
            FullEngineArg::Rapier if has("mujoco_dt") => {
                refuse("mujoco_dt", "engine", "rapier", MUJOCO_DT)
            }
            FullEngineArg::Rapier => Ok(()),
        },
        Command::Compare(a) => {
            let mujoco = a
                .engines
                .as_ref()
                .is_some_and(|e| e.iter().any(|x| x == "mujoco"));
            if has("mujoco_dt") && !mujoco {
                return refuse("mujoco_dt", "engines", "rapier", MUJOCO_DT);
            }
            Ok(())
        }
        _ => Ok(()),
    }
}

/// The engine's name as its flag takes it.
fn engine_name(e: EngineArg) -> &'static str {
    match e {
        EngineArg::Reduced => "reduced",
        EngineArg::Rapier => "rapier",
        EngineArg::Batch => "batch",
        EngineArg::Mujoco => "mujoco",
    }
}

/// `capture`: the reduced integrator's settings where the reduced model runs (its engine, or
/// paired beside rapier and MuJoCo), each engine's step with that engine only.
fn capture(
    engine: EngineArg,
    paired: bool,
    integrator: IntegratorKind,
    has: &dyn Fn(&str) -> bool,
) -> Result<(), Failure> {
    let name = engine_name(engine);
    let reduced_runs = engine == EngineArg::Reduced || paired;
    if !reduced_runs {
        for id in ["integrator", "rtol"] {
            if has(id) {
                return refuse(id, "engine", name, INTEGRATOR);
            }
        }
    }
    if has("full_dt") && engine != EngineArg::Rapier {
        return refuse("full_dt", "engine", name, RAPIER);
    }
    if has("mujoco_dt") && engine != EngineArg::Mujoco {
        return refuse("mujoco_dt", "engine", name, MUJOCO_DT);
    }
    if engine == EngineArg::Batch {
        return Ok(());
    }
    match integrator {
        _ if !reduced_runs && has("dt") => refuse("dt", "engine", name, ENSEMBLE_DT),
        IntegratorKind::Dop853 if reduced_runs && has("dt") => {
            refuse("dt", "integrator", "dop853", FIXED_DT)
        }
        IntegratorKind::Fixed if reduced_runs && has("rtol") => {
            refuse("rtol", "integrator", "fixed", RTOL)
        }
        _ => Ok(()),
    }
}
