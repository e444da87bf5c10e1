//! Whose fault an error is: every error type of the crate says whether it
//! is bad input — a value, file or place the caller gave that breaks a rule
//! — or a model, solve or write that failed on valid input
//! ([`ErrorClass`]). The command line exits 2 on the first, 1 on the second.
//!
//! Each type's answer is implemented beside it; the answers for the
//! controller's errors are here, the no-`std` controller knowing nothing of
//! this trait.

use crate::controller::{ConfigError, GainsError, LookupError};

/// Whether an error is the caller's input or a failed computation.
pub trait ErrorClass {
    /// Whether the error is bad input (a parameter, request, file or output
    /// place that breaks a rule), as opposed to a model, solve or write
    /// that failed for valid input.
    fn is_input(&self) -> bool;
}

/// A controller constant that breaks its rule: input (the parameters or
/// the options that set it).
impl ErrorClass for ConfigError {
    fn is_input(&self) -> bool {
        true
    }
}

/// Arrays that do not form a gain table: not input. The arrays come from
/// a table the crate solved itself, or from exported constants; a table
/// file is checked as it is loaded
/// ([`TableError`](crate::table::load::TableError)), before its arrays
/// are made.
impl ErrorClass for GainsError {
    fn is_input(&self) -> bool {
        false
    }
}

/// A look-up that gave no gains: not input (a run that left the table, or
/// a failed cell).
impl ErrorClass for LookupError {
    fn is_input(&self) -> bool {
        false
    }
}
