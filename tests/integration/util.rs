//! Helpers of the tests themselves: running the `slipsearch` binary, a
//! scratch folder per test, and reproducible random numbers.

use std::collections::BTreeSet;
use std::ffi::OsStr;
use std::ops::Deref;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Mutex;

/// Runs the `slipsearch` binary that cargo built for these tests with `args`,
/// and waits for it: its exit status, stdout and stderr.
pub fn slipsearch<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_slipsearch"))
        .args(args)
        .output()
        .expect("cannot start the slipsearch binary")
}

/// A fresh, empty folder for one test, in cargo's scratch directory for
/// integration tests (the process id in its name keeps concurrent runs of the
/// suite apart); removed, with all the test wrote in it, when dropped.
///
/// Each name belongs to one test at a time: asking for a name that is in use
/// panics, rather than emptying another test's folder.
#[derive(Debug)]
pub struct Scratch {
    name: String,
    path: PathBuf,
}

/// The names of the scratch folders that exist now.
static IN_USE: Mutex<BTreeSet<String>> = Mutex::new(BTreeSet::new());

impl Scratch {
    pub fn new(name: &str) -> Scratch {
        let fresh = IN_USE
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(name.to_owned());
        assert!(
            fresh,
            "the scratch folder {name:?} is in use by another test"
        );
        let path = Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("slipsearch-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(&path)
            .unwrap_or_else(|e| panic!("cannot create {}: {e}", path.display()));
        Scratch {
            name: name.to_owned(),
            path,
        }
    }

    /// The file names in the folder, sorted.
    pub fn names(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.path)
            .expect("read the scratch folder")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

impl Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.path
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.path
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.path);
        IN_USE
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .remove(&self.name);
    }
}

/// Runs the binary, which must succeed, and parses its stdout as JSON.
pub fn succeeded_json(args: &[&str]) -> serde_json::Value {
    let out = slipsearch(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON")
}

/// xorshift64*: deterministic pseudo-random numbers without a dependency.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A CSV file written by the tool as (header, rows of fields), split at
/// commas (the tables hold no quoted commas).
pub fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}
