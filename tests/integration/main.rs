//! The integration tests, as one test binary (one link, and every test of
//! the suite run in parallel by one harness): a module per part of the
//! crate, `util` for running the `slipsearch` binary and scratch folders,
//! `fixtures` for the set-ups the tests share with `benches/`.
//!
//! Nothing here changes process-wide state a test could see: no test sets an
//! environment variable, changes the working directory or builds rayon's
//! global pool. The one process-wide item is the global allocator below; it
//! counts per thread, so the tests beside one do not disturb its count.
//!
//! `tests/no_std.rs` stays a binary of its own: it compiles
//! `src/controller/` with `rustc` and finds the `libm` rlib beside its own
//! executable.

mod counting;
mod fixtures;
mod util;

mod alloc;
mod basin;
mod cli;
mod continuation;
mod continuation_exact;
mod controller;
mod cot;
mod design;
mod errors;
mod estimator;
mod fuzz_corpus;
mod gaintable;
mod hardening;
mod identify;
mod integrator;
mod jacobian;
mod methods;
mod orbit;
mod outputs;
mod params;
mod plant;
mod plot;
mod properties;
mod rigid;
mod robot;
mod seyfarth;
mod sim;
mod switching;
mod table;
mod table_files;
mod thrust_bounds;
mod trajectory;

// The allocation tests (`alloc`, `controller`, `gaintable`) read this
// thread's count before and after their loop.
#[global_allocator]
static GLOBAL: counting::Counting = counting::Counting;
