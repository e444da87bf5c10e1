//! Files: one atomic writer ([`atomic`]) that every output goes through, and
//! CSV written by the `csv` crate's writer on top of it ([`csv`]).

pub mod atomic;
pub mod csv;

pub use atomic::{AtomicFile, WriteError, WriteStage};
pub use csv::CsvFile;
