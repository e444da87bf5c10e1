//! Figures, drawn with `plotters` as SVG or PNG: the gain table as
//! heatmaps, one hop and a closed-loop run in the style of the paper's
//! Fig. 4, and the design sweep and the cost of transport of its Fig. 5.
//!
//! The output format follows the file's extension (case-insensitive):
//! `.svg` gives an SVG document, `.png` an 8-bit RGB PNG; anything else is
//! refused with [`PlotError::Format`] before anything is drawn. A figure is
//! rendered in memory and written through [`AtomicFile`](crate::io::AtomicFile)
//! (to `<path>.partial`, synced and renamed onto `path`), so a reader never
//! sees half a file and a failed write leaves nothing behind.
//!
//! Text is set in DejaVu Sans (`data/DejaVuSans.ttf`, Bitstream Vera
//! licence in `data/DejaVuSans-LICENSE.txt`), compiled into the binary and
//! registered once as plotters' `sans-serif` family, so no font, font
//! configuration or system library is needed at run time.
//!
//! The figures, one file each:
//!
//! * [`table`] — [`plot_table`]: `u*` (degrees), `K` (rad/(m/s)) and `A`
//!   (-) over the `(v_d, h_d)` grid, each with a colour bar from the
//!   panel's minimum to its maximum (printed above and below the bar);
//!   failed cells are drawn in [`FAILED_COLOR`] with a black cross.
//! * [`orbit`] — [`plot_orbit`]: one hop (paper Fig. 4): (a) the path of
//!   the mass in the x–z plane with the leg at touchdown and liftoff and the
//!   ground, at (approximately) equal scale on both axes; (b) the leg angle
//!   (degrees); (c) the thrust with `F_min` and `F_max`; (d) the ground
//!   force, vertical and horizontal. Panels (b)–(d) mark touchdown and
//!   liftoff (`t_descent`, `t_descent + t_stance` from the apex) with
//!   vertical lines.
//! * [`sim`] — [`plot_sim`]: a closed-loop run in the same style: leg
//!   angle, thrust, velocity, height, ground force and the path over the
//!   ground, with pushes shaded and steps marked.
//! * [`design`] — [`plot_design`]: the design sweep (paper Fig. 5 a, b):
//!   the `F_hi` a periodic vertical hop needs against the stiffness, and
//!   the TWR against the apex height.
//! * [`cot`] — [`plot_cot`]: the cost of transport of hopping and flying
//!   against the TWR (paper Fig. 5 c), on a logarithmic axis.
//! * [`branch`] — [`plot_branch`]: a continued branch over its parameter
//!   (`u*`, `z*`, the largest multiplier), stable and unstable parts drawn
//!   differently, events marked.
//!
//! * [`robust`] — [`plot_basin`]: the basin over its start apexes, cells
//!   coloured by hops or by why they failed, the target marked; and
//!   [`plot_push`]: the largest recoverable push against the phase; and
//!   [`plot_viability`]: the open-loop viability kernel, beside a basin.
//!
//! Shared by them: [`render`] (the [`Format`], the embedded font, the
//! SVG/PNG backends and the atomic write), `chart` (styles, axis ranges,
//! panels, series and legends) and [`error`] ([`PlotError`]).
//!
//! Every series of [`plot_orbit`] is drawn as one unbroken line through all
//! samples, so in an SVG each becomes one `polyline` with exactly
//! `samples.len()` points (the tests check this).

pub mod branch;
mod chart;
pub mod cot;
pub mod design;
pub mod error;
pub mod orbit;
pub mod render;
pub mod robust;
pub mod sim;
pub mod table;

pub use branch::{plot_branch, BRANCH_SIZE};
pub use chart::PATH_COLOR;
pub use cot::{plot_cot, COT_SIZE, FLY_COLOR, HOP_COLOR};
pub use design::{plot_design, DESIGN_SIZE};
pub use error::PlotError;
pub use orbit::{plot_orbit, ORBIT_SIZE};
pub use render::Format;
pub use robust::{plot_basin, plot_push, plot_viability, BASIN_SIZE, PUSH_SIZE, VIABILITY_SIZE};
pub use sim::{plot_sim, SIM_SIZE};
pub use table::{plot_table, FAILED_COLOR, TABLE_SIZE};
