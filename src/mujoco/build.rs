//! The build script (Cargo.toml's `build`): with the `mujoco` feature, compiles the C shim
//! `src/mujoco/shim.c` against MuJoCo's headers and links the MuJoCo library. Without it,
//! nothing. MUJOCO_INCLUDE and MUJOCO_LIB_DIR override Debian's /usr/include and the default
//! library path.

fn main() {
    println!("cargo:rerun-if-changed=src/mujoco/shim.c");
    println!("cargo:rerun-if-env-changed=MUJOCO_INCLUDE");
    println!("cargo:rerun-if-env-changed=MUJOCO_LIB_DIR");
    #[cfg(feature = "mujoco")]
    {
        let mut build = cc::Build::new();
        build
            .file("src/mujoco/shim.c")
            .flag_if_supported("-std=c11");
        if let Ok(dir) = std::env::var("MUJOCO_INCLUDE") {
            build.include(dir);
        }
        build.compile("overturn_mujoco_shim");
        if let Ok(dir) = std::env::var("MUJOCO_LIB_DIR") {
            println!("cargo:rustc-link-search=native={dir}");
        }
        println!("cargo:rustc-link-lib=dylib=mujoco");
    }
}
