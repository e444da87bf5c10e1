//! `cargo fuzz run step_log` (see the README's "Guarantees").
#![no_main]

#[allow(dead_code)] // each target uses one of the checks
#[path = "../checks.rs"]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    checks::step_log(data);
});
