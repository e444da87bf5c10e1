//! Gain tables, from the requests to the firmware:
//!
//! * [`grid`]: the grid of requests (`--heights`, `--vels`) and its shares;
//! * [`cell`]: one cell's orbit and S2S gains, and a height's row solved by
//!   continuation;
//! * [`columns`]: the table CSV's columns, its header and a cell's line;
//! * [`batch`]: a table run, streamed to CSV in grid order, with its journal
//!   and resume;
//! * [`check`]: a row of a partial run or a share checked against its cell;
//! * [`sidecar`]: the JSON beside a table, and reading it back;
//! * [`merge`]: the shares of a table joined into one;
//! * [`load`]: the validated table and its bilinear look-up;
//! * [`spot`]: tables solved on the spot for one run, or in memory;
//! * [`export`]: the firmware exports.

pub mod batch;
pub mod cell;
pub mod check;
pub mod columns;
pub mod export;
pub mod grid;
pub mod load;
pub mod merge;
pub mod resume;
pub mod sidecar;
pub mod spot;

pub use batch::{Job, Progress, TableWriteError};
pub use grid::{Grid, Shard};
pub use load::{GainTable, TableError};
pub use resume::Resumed;
pub use spot::SpotTable;
