//! `overturn._native`: the compiled half of the Python module `overturn` (python/overturn).
//!
//! It runs the commands in this process, through the command line's own module (`../src/cli`,
//! built into this crate too), so that every function has exactly the command's settings,
//! defaults and checks: the keywords are written as the command's flags, parsed by its parser
//! into the library's typed run, checked and executed as the binary does. What a command
//! prints and its progress come here through the command line's front
//! ([`cli::Front`]); its tables are read back into numpy arrays by [`tables`].
//!
//! A run goes on a thread of its own, the interpreter's lock released: the calling thread
//! waits on it, passes the progress to Python and checks for Ctrl-C every
//! [`POLL`]; a Ctrl-C asks the run to stop at its next progress update.

// The command line's module, built here as in the binary: the binary's entry point and some
// of its helpers are not used by the module.
#[allow(dead_code)]
#[path = "../../src/cli/mod.rs"]
mod cli;

mod errors;
mod tables;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// How often the waiting thread passes progress to Python and looks for Ctrl-C: a tenth of
/// a second keeps a notebook's bar live and a Ctrl-C answered at once, at no cost to the run
/// (the waiting thread sleeps between looks).
const POLL: Duration = Duration::from_millis(100);

/// One run at a time in this process: the front (progress, printed text, the stop) is the
/// process's. A second call waits, the interpreter's lock released.
static ONE_RUN: Mutex<()> = Mutex::new(());

/// The front of a run made from Python: its progress, its printed text and the stop.
#[derive(Default)]
struct PyFront {
    done: AtomicU64,
    total: AtomicU64,
    stop: AtomicBool,
    text: Mutex<String>,
}

impl cli::Front for PyFront {
    fn progress(&self, done: u64, total: u64) {
        self.total.store(total, Ordering::Relaxed);
        self.done.store(done, Ordering::Relaxed);
    }

    fn stopping(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    fn print(&self, text: &str) {
        self.text
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push_str(text);
    }
}

/// Runs the command line `argv` (the program's name first) as the binary would, but silent:
/// its printed text, its notes and the output folder are returned; `progress(done, total)`
/// is called as it goes. Errors raise `overturn.Error` (or a subclass) with the command
/// line's message, its flags named as keywords.
#[pyfunction]
#[pyo3(signature = (argv, progress=None))]
fn run(py: Python<'_>, argv: Vec<String>, progress: Option<Py<PyAny>>) -> PyResult<Py<PyDict>> {
    let (mut parsed, settings) = cli::parse(&argv).map_err(errors::from_clap)?;
    parsed.quiet = true;
    let prov = overturn::output::Provenance::new(argv.join(" "), settings);
    let _one = one_run(py)?;
    let front = Arc::new(PyFront::default());
    cli::set_front(Some(front.clone()));
    let finished = wait(py, &front, progress.as_ref(), move || {
        let mut prov = prov;
        cli::run_parsed(&parsed, &mut prov).map(|()| prov)
    });
    cli::set_front(None);
    let prov = finished?;
    let text = std::mem::take(&mut *front.text.lock().unwrap_or_else(|e| e.into_inner()));
    let d = PyDict::new(py);
    d.set_item("text", text)?;
    d.set_item("notes", cli::notes(&prov))?;
    d.set_item("resolved", prov.resolved.0)?;
    Ok(d.unbind())
}

/// This process's one run, once the run before it has ended (waited for with the
/// interpreter's lock released; a Ctrl-C while waiting raises).
fn one_run(py: Python<'_>) -> PyResult<std::sync::MutexGuard<'static, ()>> {
    loop {
        match ONE_RUN.try_lock() {
            Ok(g) => return Ok(g),
            Err(std::sync::TryLockError::Poisoned(e)) => return Ok(e.into_inner()),
            Err(std::sync::TryLockError::WouldBlock) => {
                py.detach(|| std::thread::sleep(POLL));
                py.check_signals()?;
            }
        }
    }
}

/// Runs `job` on a thread of its own and waits for it with the interpreter's lock released,
/// passing the front's progress to `progress` and answering a Ctrl-C (or a failing progress
/// callable) by stopping the run and raising.
fn wait<T: Send + 'static>(
    py: Python<'_>,
    front: &Arc<PyFront>,
    progress: Option<&Py<PyAny>>,
    job: impl FnOnce() -> Result<T, cli::Failure> + Send + 'static,
) -> PyResult<T> {
    let waiter = std::thread::current();
    let handle = std::thread::Builder::new()
        .name("overturn run".into())
        .spawn(move || {
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(job));
            waiter.unpark();
            r
        })
        .map_err(|e| errors::error(format!("the run's thread could not start: {e}")))?;
    let mut shown = (u64::MAX, u64::MAX);
    loop {
        let ended = py.detach(|| {
            if !handle.is_finished() {
                std::thread::park_timeout(POLL);
            }
            handle.is_finished()
        });
        let now = (
            front.done.load(Ordering::Relaxed),
            front.total.load(Ordering::Relaxed),
        );
        let mut stop = py.check_signals().err();
        if let (Some(cb), None) = (progress, &stop) {
            if now != shown {
                shown = now;
                stop = cb.call1(py, now).err();
            }
        }
        if let Some(e) = stop {
            front.stop.store(true, Ordering::Relaxed);
            // The run unwinds at its next progress update; its files stay as a killed
            // process leaves them.
            let _ = py.detach(|| handle.join());
            return Err(e);
        }
        if ended {
            break;
        }
    }
    match py.detach(|| handle.join()) {
        Ok(Ok(Ok(v))) => Ok(v),
        Ok(Ok(Err(failure))) => Err(errors::from_failure(&failure)),
        Ok(Err(payload)) | Err(payload) => Err(errors::error(format!(
            "internal error (a bug: please report it): {}",
            panic_text(payload.as_ref())
        ))),
    }
}

/// The message of a panic's payload.
fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic".to_owned())
}

/// Every command with its arguments, as the command line defines them: a list of dicts
/// (`name`, `words`, `about`, `long_about`, `args`: `id`, `flag`, `positional`, `switch`,
/// `many`, `delimiter`, `default`, `help`, `values`, `required`).
#[pyfunction]
fn commands(py: Python<'_>) -> PyResult<Py<PyList>> {
    use clap::CommandFactory;
    let root = cli::Cli::command();
    let out = PyList::empty(py);
    for sub in root.get_subcommands() {
        let inner: Vec<&clap::Command> = sub.get_subcommands().collect();
        if inner.is_empty() {
            out.append(command_dict(py, &[sub.get_name()], sub)?)?;
        }
        for c in inner {
            out.append(command_dict(py, &[sub.get_name(), c.get_name()], c)?)?;
        }
    }
    Ok(out.unbind())
}

/// The dict of the command `cmd`, reached by the words `words`.
fn command_dict<'py>(
    py: Python<'py>,
    words: &[&str],
    cmd: &clap::Command,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("name", words.join("_").replace('-', "_"))?;
    d.set_item("words", words.to_vec())?;
    d.set_item("about", cmd.get_about().map(ToString::to_string))?;
    d.set_item("long_about", cmd.get_long_about().map(ToString::to_string))?;
    let args = PyList::empty(py);
    for a in cmd.get_arguments() {
        let id = a.get_id().as_str();
        if matches!(id, "help" | "version") {
            continue;
        }
        let ad = PyDict::new(py);
        ad.set_item("id", id)?;
        ad.set_item("flag", a.get_long())?;
        ad.set_item("positional", a.is_positional())?;
        ad.set_item("switch", matches!(a.get_action(), clap::ArgAction::SetTrue))?;
        ad.set_item("many", a.get_num_args().is_some_and(|n| n.max_values() > 1))?;
        ad.set_item("delimiter", a.get_value_delimiter().map(String::from))?;
        let defaults: Vec<String> = a
            .get_default_values()
            .iter()
            .map(|v| v.to_string_lossy().into_owned())
            .collect();
        ad.set_item(
            "default",
            (!defaults.is_empty()).then(|| defaults.join(",")),
        )?;
        ad.set_item("help", a.get_help().map(ToString::to_string))?;
        ad.set_item("long_help", a.get_long_help().map(ToString::to_string))?;
        let values: Vec<String> = a
            .get_possible_values()
            .iter()
            .filter(|v| !v.is_hide_set())
            .map(|v| v.get_name().to_owned())
            .collect();
        ad.set_item("values", values)?;
        ad.set_item("required", a.is_required_set())?;
        args.append(ad)?;
    }
    d.set_item("args", args)?;
    Ok(d)
}

/// The body file `path` read and checked: its name, ε, |G|, K, the initial point (l, L and
/// the vector G₀ in principal axes) and what its model file held that changes no mass.
#[pyfunction]
fn body_info(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Py<PyDict>> {
    let body = py
        .detach(|| overturn::body::load_with(&path, &overturn::runs::place_start))
        .map_err(|e| {
            errors::from_failure(&cli::Failure::from(overturn::runs::RunError::from(e)))
        })?;
    let g0 = body.initial_g();
    let d = overturn::rigid_body::Deprit::from_components(&g0);
    let x = &body.spec.experiment;
    let out = PyDict::new(py);
    out.set_item("name", &body.name)?;
    out.set_item("eps", x.epsilon)?;
    out.set_item("g_norm", x.g_norm)?;
    out.set_item("horizon", x.horizon)?;
    out.set_item("l0", d.l)?;
    out.set_item("L0", d.big_l)?;
    out.set_item("g0", [g0.x, g0.y, g0.z])?;
    out.set_item("fnv1a64", format!("{:016x}", body.hash))?;
    out.set_item("skipped", body.skipped.clone())?;
    out.set_item("placed_start", body.placed_start.clone())?;
    Ok(out.unbind())
}

/// Writes the body file text `text` to `dest`, its model file and inertia table (if named by
/// a relative path) found from `base_dir` instead of `dest`'s folder: each such path is
/// replaced in the text where it stands, so that every other byte and every line number stay
/// the user's. A text that is not TOML is written as it is (reading it gives the loader's
/// message, with its line).
#[pyfunction]
fn write_body(text: &str, base_dir: std::path::PathBuf, dest: std::path::PathBuf) -> PyResult<()> {
    let base = std::path::absolute(&base_dir)
        .map_err(|e| errors::error(format!("{}: {e}", base_dir.display())))?;
    let mut out = text.to_owned();
    if let Ok(t) = text.parse::<toml::Table>() {
        for (section, key) in [("model", "file"), ("abstract", "table")] {
            let Some(toml::Value::String(f)) = t.get(section).and_then(|s| s.get(key)) else {
                continue;
            };
            if !std::path::Path::new(f.as_str()).is_relative() {
                continue;
            }
            let to = toml::Value::String(base.join(f.as_str()).to_string_lossy().into_owned());
            // The value as it is written: a basic or a literal string.
            for quoted in [format!("\"{f}\""), format!("'{f}'")] {
                if let Some(at) = find_value(&out, key, &quoted) {
                    out.replace_range(at..at + quoted.len(), &to.to_string());
                    break;
                }
            }
        }
    }
    std::fs::write(&dest, out).map_err(|e| errors::error(format!("{}: {e}", dest.display())))
}

/// Where the value `quoted` of the key `key` starts in `text` (`key = quoted`, any spaces).
fn find_value(text: &str, key: &str, quoted: &str) -> Option<usize> {
    let mut from = 0;
    while let Some(i) = text[from..].find(quoted) {
        let at = from + i;
        let before = text[..at].trim_end();
        if let Some(b) = before.strip_suffix('=') {
            if b.trim_end().ends_with(key) {
                return Some(at);
            }
        }
        from = at + quoted.len();
    }
    None
}

/// The module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // A run stopped for Ctrl-C unwinds with `Stopped`: nothing to print for it.
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if !info.payload().is::<cli::Stopped>() {
            previous(info);
        }
    }));
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(commands, m)?)?;
    m.add_function(wrap_pyfunction!(body_info, m)?)?;
    m.add_function(wrap_pyfunction!(write_body, m)?)?;
    m.add_function(wrap_pyfunction!(tables::read_table, m)?)?;
    m.add_function(wrap_pyfunction!(tables::parse_table, m)?)?;
    m.add_function(wrap_pyfunction!(tables::read_sidecar, m)?)?;
    errors::add(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
