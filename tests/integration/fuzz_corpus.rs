//! The fuzz targets' checks (`fuzz/checks.rs`, the same source file the
//! libFuzzer targets compile) run in `cargo test` as a bounded, seeded run:
//! every seed of `fuzz/seeds/<target>/`, then mutants of it (bytes flipped,
//! inserted and deleted, lines dropped and repeated, the text cut short).
//! A check panics on an input that breaks its promise, failing the test
//! with the seed and mutant named.

use std::path::Path;

use crate::util::Rng;

#[allow(dead_code)] // each test uses one of the checks
#[path = "../../fuzz/checks.rs"]
mod checks;

/// Mutants per seed: a few seconds in all.
const MUTANTS: usize = 1500;

/// One mutation of `data`, chosen by `rng`.
fn mutate(data: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut out = data.to_vec();
    let pick = |rng: &mut Rng, n: usize| (rng.next() % n.max(1) as u64) as usize;
    const BYTES: &[u8] = b"0123456789.,-+eE\n\r\"#=[] \x00\xffnaNinf";
    for _ in 0..1 + pick(rng, 4) {
        let at = pick(rng, out.len() + 1);
        match pick(rng, 6) {
            0 if at < out.len() => out[at] = BYTES[pick(rng, BYTES.len())],
            1 => out.insert(at, BYTES[pick(rng, BYTES.len())]),
            2 if at < out.len() => {
                out.remove(at);
            }
            3 => out.truncate(at),
            // Repeat or drop one line.
            4 | 5 => {
                let lines: Vec<&[u8]> = data.split_inclusive(|&b| b == b'\n').collect();
                let i = pick(rng, lines.len());
                let mut v = Vec::new();
                for (j, line) in lines.iter().enumerate() {
                    if j != i || pick(rng, 2) == 0 {
                        v.extend_from_slice(line);
                    }
                    if j == i {
                        v.extend_from_slice(line);
                    }
                }
                out = v;
            }
            _ => out.push(BYTES[pick(rng, BYTES.len())]),
        }
    }
    out
}

/// Runs `check` on every seed and its mutants; returns the share of
/// mutants accepted, so that a test can see the promises were exercised.
fn run(target: &str, check: fn(&[u8]) -> bool) -> f64 {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/seeds")
        .join(target);
    let mut seeds: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    seeds.sort();
    assert!(!seeds.is_empty(), "no seeds in {}", dir.display());
    let mut rng = Rng(0x5eed_f022 ^ target.len() as u64);
    let mut accepted = 0;
    for seed in &seeds {
        let data = std::fs::read(seed).unwrap();
        check(&data);
        for i in 0..MUTANTS {
            let mutant = mutate(&data, &mut rng);
            let caught = std::panic::catch_unwind(|| check(&mutant));
            accepted += usize::from(matches!(caught, Ok(true)));
            assert!(
                caught.is_ok(),
                "{target}: mutant {i} of {} broke a promise; its bytes: {:?}",
                seed.display(),
                String::from_utf8_lossy(&mutant)
            );
        }
    }
    accepted as f64 / (MUTANTS * seeds.len()) as f64
}

#[test]
fn table_loader_seeds_and_mutants() {
    // The seeds that load (the small table) must load after many mutants
    // of a digit, so that the look-up promises are tested, not only refusal.
    let share = run("table_loader", checks::table_loader);
    assert!(share > 0.02, "{share}");
}

#[test]
fn param_file_seeds_and_mutants() {
    let share = run("param_file", checks::param_file);
    assert!(share > 0.05, "{share}");
}

#[test]
fn step_log_seeds_and_mutants() {
    let share = run("step_log", checks::step_log);
    assert!(share > 0.05, "{share}");
}
