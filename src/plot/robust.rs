//! The robustness maps: the basin over its grid of start apexes
//! ([`plot_basin`]) and the push limit against the phase ([`plot_push`]).

use super::chart::{axes, min_max, padded, titled, Curve, FAMILY, LABEL_PX};
use super::error::{check_finite, PlotError};
use super::render::{render, DrawError, Figure};
use super::table::{cell_edges, colour};
use crate::controller::Target;
use crate::report::robust::PushReport;
use crate::robust::basin::BasinGrid;
use crate::robust::{BasinCell, Reason};
use crate::sim::FallCause;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Size of the basin figure (pixels; SVG user units).
pub const BASIN_SIZE: (u32, u32) = (1000, 650);
/// Size of the push-limit figure (pixels; SVG user units).
pub const PUSH_SIZE: (u32, u32) = (900, 560);
/// Width of the basin's legend (px).
const LEGEND_W: u32 = 240;

/// The fill of a failed cell, by reason: each its own colour, none of them
/// on the viridis map the recovered cells are drawn in.
pub fn reason_colour(reason: Reason) -> RGBColor {
    match reason {
        Reason::Fall(FallCause::MassOnGround) => RGBColor(0xD6, 0x27, 0x28),
        Reason::Fall(FallCause::ApexBelowTouchdown) => RGBColor(0xFF, 0x98, 0x96),
        Reason::Fall(FallCause::Collapsed) => RGBColor(0x8C, 0x56, 0x4B),
        Reason::Fall(FallCause::RiserStrike) => RGBColor(0xC4, 0x9C, 0x94),
        Reason::Fall(FallCause::PhaseTimeout) => RGBColor(0xF7, 0xB6, 0xD2),
        Reason::Fall(FallCause::Integrate) => RGBColor(0x7F, 0x7F, 0x7F),
        Reason::StrokeLimit => RGBColor(0xFF, 0x7F, 0x0E),
        Reason::LegAngleLimit => RGBColor(0x94, 0x67, 0xBD),
        Reason::ThrustSaturated => RGBColor(0xBC, 0xBD, 0x22),
        Reason::Timeout => RGBColor(0xA0, 0xA0, 0xA0),
    }
}

/// The colour of a recovered cell of `hops` of at most `max_hops`.
fn hops_colour(hops: usize, max_hops: usize) -> RGBColor {
    colour(hops as f64, &(0.0..(max_hops.max(1) as f64)))
}

/// Draws the basin `cells` of `grid` (in grid order) towards `target` to
/// `path` (`.svg` or `.png`, [`BASIN_SIZE`]): each cell a rectangle over
/// `(vx0, z0)`, recovered ones coloured by their hops (viridis from 0 to
/// `max_hops`), failed ones by their reason ([`reason_colour`]), the target
/// marked with a black cross in a circle; a legend of the outcomes present,
/// with their counts.
pub fn plot_basin(
    cells: &[BasinCell],
    grid: &BasinGrid,
    target: Target,
    max_hops: usize,
    path: &Path,
) -> Result<(), PlotError> {
    if cells.is_empty() || cells.len() != grid.cells() {
        return Err(PlotError::NoSamples {
            path: path.to_owned(),
        });
    }
    check_finite(path, None, &[("h_d", target.h_d), ("v_d", target.v_x)])?;
    render(
        &BasinFigure {
            cells,
            grid,
            target,
            max_hops,
        },
        BASIN_SIZE,
        path,
    )
}

struct BasinFigure<'a> {
    cells: &'a [BasinCell],
    grid: &'a BasinGrid,
    target: Target,
    max_hops: usize,
}

/// The fill of `cell`.
fn fill(cell: &BasinCell, max_hops: usize) -> RGBColor {
    match cell.recovery.reason {
        None => hops_colour(cell.recovery.hops.unwrap_or(0), max_hops),
        Some(r) => reason_colour(r),
    }
}

impl Figure for BasinFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError<DB>> {
        let recovered = self.cells.iter().filter(|c| c.recovery.recovered).count();
        let title = format!(
            "Basin towards {} m, {} m/s: {recovered} of {} cells recovered",
            self.target.h_d,
            self.target.v_x,
            self.cells.len()
        );
        let root = titled(root, &title)?;
        let (w, _) = root.dim_in_pixel();
        let (left, right) = root.split_horizontally(w.saturating_sub(LEGEND_W));
        basin_panel(&left, "start apex (z0, vx0)", self)?;
        basin_legend(&right, self.cells, self.max_hops)
    }
}

/// The cells of `basin` over `(vx0, z0)` on `area`, the target marked.
fn basin_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    basin: &BasinFigure<'_>,
) -> Result<(), DrawError<DB>> {
    let fills: Vec<RGBColor> = basin
        .cells
        .iter()
        .map(|c| fill(c, basin.max_hops))
        .collect();
    grid_panel(area, caption, basin.grid, &fills, basin.target)
}

/// A panel of one filled rectangle per cell of `grid` (in grid order,
/// `fills`) over `(vx0, z0)`, with `target` marked by a circled cross.
fn grid_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    grid: &BasinGrid,
    fills: &[RGBColor],
    target: Target,
) -> Result<(), DrawError<DB>> {
    let ve = cell_edges(&grid.vx0.values);
    let ze = cell_edges(&grid.z0.values);
    let xr = ve[0].min(target.v_x)..ve[ve.len() - 1].max(target.v_x);
    let yr = ze[0].min(target.h_d)..ze[ze.len() - 1].max(target.h_d);
    let mut chart = axes(
        area,
        caption,
        (xr, yr),
        ["vx (m/s)", "z (m)"],
        [&|v| format!("{v:.2}"), &|v| format!("{v:.2}")],
    )?;
    let nv = grid.vx0.len();
    chart.draw_series(fills.iter().enumerate().map(|(k, c)| {
        let (i, j) = (k / nv, k % nv);
        Rectangle::new([(ve[j], ze[i]), (ve[j + 1], ze[i + 1])], c.filled())
    }))?;
    let t = (target.v_x, target.h_d);
    chart.draw_series([
        EmptyElement::at(t) + Circle::new((0, 0), 9, WHITE.filled()),
        EmptyElement::at(t) + Circle::new((0, 0), 9, BLACK.stroke_width(2)),
    ])?;
    chart.draw_series(std::iter::once(Cross::new(t, 6, BLACK.stroke_width(2))))?;
    Ok(())
}

/// Swatches with labels down `area`.
fn swatches<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(RGBColor, String)],
) -> Result<(), DrawError<DB>> {
    let style = TextStyle::from((FAMILY, LABEL_PX).into_font()).color(&BLACK);
    for (k, (c, label)) in entries.iter().enumerate() {
        let y = 60 + 26 * k as i32;
        area.draw(&Rectangle::new([(10, y), (28, y + 16)], c.filled()))?;
        area.draw(&Text::new(label.clone(), (36, y + 1), style.clone()))?;
    }
    Ok(())
}

/// The basin's legend: the outcomes present, with their counts.
fn basin_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    cells: &[BasinCell],
    max_hops: usize,
) -> Result<(), DrawError<DB>> {
    let mut entries: Vec<(RGBColor, String)> = Vec::new();
    for h in 0..=max_hops {
        let n = cells
            .iter()
            .filter(|c| c.recovery.recovered && c.recovery.hops == Some(h))
            .count();
        if n > 0 {
            let s = if h == 1 { "" } else { "s" };
            entries.push((hops_colour(h, max_hops), format!("{h} hop{s} ({n})")));
        }
    }
    for r in Reason::all() {
        let n = cells
            .iter()
            .filter(|c| c.recovery.reason == Some(r))
            .count();
        if n > 0 {
            entries.push((reason_colour(r), format!("{} ({n})", r.name())));
        }
    }
    entries.push((BLACK, "target (circled cross)".into()));
    swatches(area, &entries)
}

/// A viable state of the kernel (`#2CA02C`).
pub const VIABLE_COLOR: RGBColor = RGBColor(0x2C, 0xA0, 0x2C);
/// A state outside the kernel (`#E0E0E0`).
pub const NOT_VIABLE_COLOR: RGBColor = RGBColor(0xE0, 0xE0, 0xE0);

/// A closed-loop basin drawn beside a kernel: its cells, grid and most hops.
pub struct BasinPanel<'a> {
    /// The cells, in grid order.
    pub cells: &'a [BasinCell],
    /// Their grid.
    pub grid: &'a BasinGrid,
    /// Most hops of a recovered cell.
    pub max_hops: usize,
}

/// Draws the viability kernel `viable` (grid order) of `grid` to `path`
/// (`.svg` or `.png`, [`VIABILITY_SIZE`]): viable states in
/// [`VIABLE_COLOR`], the others in [`NOT_VIABLE_COLOR`], `target` marked;
/// with `basin`, the closed-loop basin beside it as [`plot_basin`] draws it.
pub fn plot_viability(
    viable: &[bool],
    grid: &BasinGrid,
    target: Target,
    basin: Option<BasinPanel<'_>>,
    path: &Path,
) -> Result<(), PlotError> {
    if viable.is_empty() || viable.len() != grid.cells() {
        return Err(PlotError::NoSamples {
            path: path.to_owned(),
        });
    }
    if let Some(b) = &basin {
        if b.cells.is_empty() || b.cells.len() != b.grid.cells() {
            return Err(PlotError::NoSamples {
                path: path.to_owned(),
            });
        }
    }
    check_finite(path, None, &[("h_d", target.h_d), ("v_d", target.v_x)])?;
    render(
        &ViabilityFigure {
            viable,
            grid,
            target,
            basin,
        },
        VIABILITY_SIZE,
        path,
    )
}

/// Size of the viability figure (pixels; SVG user units).
pub const VIABILITY_SIZE: (u32, u32) = (1500, 650);

struct ViabilityFigure<'a> {
    viable: &'a [bool],
    grid: &'a BasinGrid,
    target: Target,
    basin: Option<BasinPanel<'a>>,
}

impl Figure for ViabilityFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError<DB>> {
        let n = self.viable.iter().filter(|&&v| v).count();
        let title = format!(
            "Viability kernel of the open-loop map: {n} of {} apex states",
            self.viable.len()
        );
        let root = titled(root, &title)?;
        let (w, _) = root.dim_in_pixel();
        let (panels, legend) = root.split_horizontally(w.saturating_sub(LEGEND_W));
        let fills: Vec<RGBColor> = self
            .viable
            .iter()
            .map(|&v| if v { VIABLE_COLOR } else { NOT_VIABLE_COLOR })
            .collect();
        let mut entries = vec![
            (VIABLE_COLOR, format!("viable ({n})")),
            (
                NOT_VIABLE_COLOR,
                format!("not viable ({})", self.viable.len() - n),
            ),
        ];
        match &self.basin {
            None => {
                grid_panel(
                    &panels,
                    "apex states (z, xd)",
                    self.grid,
                    &fills,
                    self.target,
                )?;
                entries.push((BLACK, "target (circled cross)".into()));
                swatches(&legend, &entries)
            }
            Some(b) => {
                let halves = panels.split_evenly((1, 2));
                grid_panel(
                    &halves[0],
                    "open loop: viability kernel",
                    self.grid,
                    &fills,
                    self.target,
                )?;
                let basin = BasinFigure {
                    cells: b.cells,
                    grid: b.grid,
                    target: self.target,
                    max_hops: b.max_hops,
                };
                basin_panel(&halves[1], "closed loop: basin (8 s)", &basin)?;
                let (top, bottom) = legend.split_vertically(120);
                swatches(&top, &entries)?;
                basin_legend(&bottom, b.cells, b.max_hops)
            }
        }
    }
}

/// Draws the largest recoverable force against the phase of `report` to
/// `path` (`.svg` or `.png`, [`PUSH_SIZE`]): one line with a dot per phase,
/// broken where the undisturbed run failed.
pub fn plot_push(report: &PushReport, path: &Path) -> Result<(), PlotError> {
    if report.points.is_empty() {
        return Err(PlotError::NoSamples {
            path: path.to_owned(),
        });
    }
    for (i, p) in report.points.iter().enumerate() {
        check_finite(path, Some(i), &[("phase", p.phase)])?;
        if let Some(f) = p.max_force {
            check_finite(path, Some(i), &[("max_force", f)])?;
        }
    }
    render(&PushFigure { report }, PUSH_SIZE, path)
}

struct PushFigure<'a> {
    report: &'a PushReport,
}

impl Figure for PushFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError<DB>> {
        let r = self.report;
        let title = format!(
            "Largest recoverable {} push of {} s ({} m, {} m/s, {} plant)",
            r.direction.name(),
            r.push_duration,
            r.h_d,
            r.v_d,
            r.plant
        );
        let root = titled(root, &title)?;
        let curve = Curve::new(
            "max force".into(),
            r.points.iter().map(|p| (p.phase, p.max_force)),
        );
        let (_, hi) = min_max(r.points.iter().filter_map(|p| p.max_force));
        let hi = if hi.is_finite() { hi } else { 1.0 };
        let xs = padded(r.points.iter().map(|p| p.phase).chain([0.0, 1.0]), 0.02);
        let ys = padded([0.0, hi], 0.08);
        let mut chart = axes(
            &root,
            "push start after the apex, as a fraction of the period",
            (xs, ys),
            ["phase (-)", "force (N)"],
            [&|v| format!("{v:.2}"), &|v| format!("{v:.0}")],
        )?;
        curve.draw(&mut chart, super::chart::PATH_COLOR)?;
        Ok(())
    }
}
