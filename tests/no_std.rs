//! The embedded controller uses `core` and `libm` only: this test compiles
//! `src/controller/` as a whole (its swing and energy shaping included) as a
//! `#![no_std]` crate, with every warning an error, so any use of `std`
//! (a `Vec`, a `println!`, `f64::sin`, …) fails to build.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The `libm` rlib cargo built for this test run, next to the test binary.
fn libm_rlib(deps: &Path) -> PathBuf {
    // The newest one: older builds (other features or versions) may linger.
    let entries = std::fs::read_dir(deps).expect("the deps directory of the test binary");
    entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            name.starts_with("liblibm-") && name.ends_with(".rlib")
        })
        .max_by_key(|p| std::fs::metadata(p).and_then(|m| m.modified()).ok())
        .expect("liblibm-*.rlib beside the test binary (libm is a dependency)")
}

#[test]
fn controller_builds_without_std() {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("no_std");
    std::fs::create_dir_all(&dir).unwrap();
    let lib = format!(
        "#![no_std]\n\
         #![allow(dead_code)]\n\
         #[path = {controller:?}] pub mod controller;\n",
        controller = src.join("controller").join("mod.rs"),
    );
    std::fs::write(dir.join("lib.rs"), lib).unwrap();
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".to_string());
    let out = Command::new(&rustc)
        .args([
            "--edition",
            "2021",
            "--crate-type",
            "rlib",
            "--crate-name",
            "controller_no_std",
        ])
        .args(["-D", "warnings", "-L"])
        .arg(format!("dependency={}", deps.display()))
        .arg("--extern")
        .arg(format!("libm={}", libm_rlib(deps).display()))
        .arg("--out-dir")
        .arg(&dir)
        .arg(dir.join("lib.rs"))
        .output()
        .unwrap_or_else(|e| panic!("cannot run {rustc}: {e}"));
    assert!(
        out.status.success(),
        "the controller does not build as #![no_std]:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
