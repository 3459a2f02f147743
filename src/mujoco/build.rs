//! The build script (Cargo.toml's `build`): with the `mujoco` feature, finds MuJoCo (4.0 or
//! later), compiles the C shim `src/mujoco/shim.c` against its headers, links its library and
//! writes the library's folder into the run path of every binary, test and example, so that
//! they run without `LD_LIBRARY_PATH`. Without the feature, nothing.
//!
//! Where MuJoCo is looked for, first found wins:
//! 1. `MUJOCO_DIR`: a folder with `include/mujoco/mujoco.h` and the library `libmujoco.so*`
//!    in `lib/` (MuJoCo's release archive, a CMake install) or in the folder itself (the
//!    `mujoco/` folder of the Python package `mujoco-core`);
//! 2. the Python package `mujoco-core` (a dependency of `mujoco`) of the interpreter
//!    `MUJOCO_PYTHON`, else of the active virtual environment (`VIRTUAL_ENV`), else `python3`.
//!
//! The Python package ships only the versioned file (`libmujoco.so.4.2.0`, no `libmujoco.so`
//! link), so the library is linked by its file name.

/// The oldest MuJoCo the engine is built against: 4.0 made RK4 fourth order on the orientation
/// of free joints, which the engine's validation (docs/mujoco.md) measures and relies on.
#[cfg(feature = "mujoco")]
const OLDEST: (u32, u32) = (4, 0);

fn main() {
    println!("cargo:rerun-if-changed=src/mujoco/shim.c");
    println!("cargo:rerun-if-changed=src/mujoco/build.rs");
    // Where MuJoCo is found matters to the `mujoco` build alone: without it, a change of the
    // active virtual environment (`pip install .` sets one) rebuilds nothing.
    #[cfg(feature = "mujoco")]
    for var in ["MUJOCO_DIR", "MUJOCO_PYTHON", "VIRTUAL_ENV"] {
        println!("cargo:rerun-if-env-changed={var}");
    }
    #[cfg(feature = "mujoco")]
    if let Err(message) = mujoco::link() {
        eprintln!("{message}");
        std::process::exit(1);
    }
}

#[cfg(feature = "mujoco")]
mod mujoco {
    use super::OLDEST;
    use std::path::{Path, PathBuf};
    use std::process::Command;

    const HOW: &str = "\
The cargo feature `mujoco` needs MuJoCo 4.x (its C library and headers). Either
  - install MuJoCo's Python package, which carries both:
      python3 -m venv ~/mujoco-venv && ~/mujoco-venv/bin/pip install --no-deps mujoco-core==4.2.0
    and build with MUJOCO_PYTHON=~/mujoco-venv/bin/python (or with that environment active), or
  - set MUJOCO_DIR to a folder holding include/mujoco/mujoco.h and lib/libmujoco.so
    (MuJoCo's release archive) or to the Python package's `mujoco` folder.";

    /// Where the headers and the library are.
    struct Found {
        include: PathBuf,
        library: PathBuf,
        from: String,
    }

    pub fn link() -> Result<(), String> {
        let found = find()?;
        let header = found.include.join("mujoco").join("mujoco.h");
        let version = header_version(&header)?;
        if (version.0, version.1) < OLDEST {
            return Err(format!(
                "error: MuJoCo {}.{}.{} at {} ({}) is older than {}.{}.\n{HOW}",
                version.0,
                version.1,
                version.2,
                header.display(),
                found.from,
                OLDEST.0,
                OLDEST.1
            ));
        }
        cc::Build::new()
            .file("src/mujoco/shim.c")
            .include(&found.include)
            .flag_if_supported("-std=c11")
            .compile("overturn_mujoco_shim");
        let dir = found.library.parent().unwrap_or(Path::new("."));
        let file = found
            .library
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default();
        println!("cargo:rustc-link-search=native={}", dir.display());
        println!("cargo:rustc-link-lib=dylib:+verbatim={file}");
        println!("cargo:rustc-link-arg=-Wl,-rpath,{}", dir.display());
        println!("cargo:rerun-if-changed={}", header.display());
        Ok(())
    }

    fn find() -> Result<Found, String> {
        if let Some(dir) = std::env::var_os("MUJOCO_DIR") {
            let dir = PathBuf::from(dir);
            return in_folder(&dir).ok_or_else(|| {
                format!(
                    "error: MUJOCO_DIR={} holds no include/mujoco/mujoco.h with a \
                     libmujoco.so* in lib/ or beside include/.\n{HOW}",
                    dir.display()
                )
            });
        }
        let python = python();
        match python_package(&python) {
            Ok(dir) => in_folder(&dir).ok_or_else(|| {
                format!(
                    "error: the Python package of {python} at {} holds no \
                     include/mujoco/mujoco.h with libmujoco.so*.\n{HOW}",
                    dir.display()
                )
            }),
            Err(why) => Err(format!(
                "error: no MuJoCo found: MUJOCO_DIR is not set and {why}.\n{HOW}"
            )),
        }
    }

    /// The interpreter whose packages are searched.
    fn python() -> String {
        if let Ok(p) = std::env::var("MUJOCO_PYTHON") {
            return p;
        }
        if let Some(venv) = std::env::var_os("VIRTUAL_ENV") {
            let p = PathBuf::from(venv).join("bin").join("python");
            if p.exists() {
                return p.display().to_string();
            }
        }
        "python3".to_owned()
    }

    /// The folder of the package `mujoco` of `python`, found without importing it.
    fn python_package(python: &str) -> Result<PathBuf, String> {
        let script = "import importlib.util as u\n\
                      s = u.find_spec('mujoco')\n\
                      print(list(s.submodule_search_locations)[0] if s else '')";
        let out = Command::new(python)
            .args(["-c", script])
            .output()
            .map_err(|e| format!("{python} could not be started ({e})"))?;
        let text = String::from_utf8_lossy(&out.stdout).trim().to_owned();
        if !out.status.success() || text.is_empty() {
            return Err(format!("{python} has no package `mujoco`"));
        }
        Ok(PathBuf::from(text))
    }

    /// The headers and the library in `dir` (`lib/` or the folder itself).
    fn in_folder(dir: &Path) -> Option<Found> {
        let include = dir.join("include");
        if !include.join("mujoco").join("mujoco.h").is_file() {
            return None;
        }
        let library = [dir.join("lib"), dir.to_path_buf()]
            .iter()
            .find_map(|d| library_in(d))?;
        Some(Found {
            include,
            library,
            from: format!("from {}", dir.display()),
        })
    }

    /// `libmujoco.so` in `dir`, else its versioned file with the highest version.
    fn library_in(dir: &Path) -> Option<PathBuf> {
        let plain = dir.join("libmujoco.so");
        if plain.is_file() {
            return Some(plain);
        }
        let mut versioned: Vec<(Vec<u32>, PathBuf)> = std::fs::read_dir(dir)
            .ok()?
            .filter_map(Result::ok)
            .filter_map(|e| {
                let name = e.file_name().to_string_lossy().into_owned();
                let rest = name.strip_prefix("libmujoco.so.")?;
                let parts: Option<Vec<u32>> = rest.split('.').map(|p| p.parse().ok()).collect();
                Some((parts?, e.path()))
            })
            .collect();
        versioned.sort();
        versioned.pop().map(|(_, p)| p)
    }

    /// The version in `mujoco.h`'s `mjVERSION_HEADER` (4.x: 4002000 for 4.2.0; before: 222 for
    /// 2.2.2, 321 for 3.2.1).
    fn header_version(header: &Path) -> Result<(u32, u32, u32), String> {
        let text = std::fs::read_to_string(header)
            .map_err(|e| format!("error: cannot read {}: {e}", header.display()))?;
        let n: u32 = text
            .lines()
            .find_map(|l| l.trim().strip_prefix("#define mjVERSION_HEADER"))
            .and_then(|v| v.trim().parse().ok())
            .ok_or_else(|| format!("error: no mjVERSION_HEADER in {}", header.display()))?;
        Ok(if n >= 1_000_000 {
            (n / 1_000_000, n / 1000 % 1000, n % 1000)
        } else {
            (n / 100, n / 10 % 10, n % 10)
        })
    }
}
