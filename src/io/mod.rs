//! Files: one atomic writer ([`atomic`]) that every output goes through.

pub mod atomic;

pub use atomic::{AtomicFile, WriteError};
