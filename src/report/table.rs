//! What `slipsearch table` prints when it is done.

use std::path::Path;

/// A finished gain-table run, as its closing line on standard error.
#[derive(Clone, Copy, Debug)]
pub struct TableRun<'a> {
    /// Cells solved (of this share).
    pub cells: usize,
    /// Cells with no orbit.
    pub failed: usize,
    /// Cells with a warning.
    pub flagged: usize,
    /// Wall-clock time of the run (s).
    pub seconds: f64,
    /// Worker threads.
    pub threads: usize,
    /// The table written.
    pub table: &'a Path,
    /// Its JSON sidecar.
    pub sidecar: &'a Path,
}

impl TableRun<'_> {
    /// One line, without the newline: counts, time, threads and the files.
    pub fn text(&self) -> String {
        format!(
            "{} cells in {:.2} s on {} threads: {} failed, {} flagged; wrote {} and {}",
            self.cells,
            self.seconds,
            self.threads,
            self.failed,
            self.flagged,
            self.table.display(),
            self.sidecar.display()
        )
    }
}
