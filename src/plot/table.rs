//! The gain table as three heatmaps over `(v_d, h_d)`: `u*`, `K` and `A`,
//! each with its colour bar.

use super::chart::{min_max, nonempty, titled, CAPTION_PX, FAMILY, LABEL_PX};
use super::error::PlotError;
use super::render::{render, DrawError, Figure};
use crate::table::load::GainTable;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::ops::Range;
use std::path::Path;

/// Size of the gain-table figure (pixels; SVG user units).
pub const TABLE_SIZE: (u32, u32) = (1500, 560);
/// Fill of a failed gain-table cell (`#A0A0A0` in SVG); no colour of the
/// colour map is grey, so the cells are easy to count.
pub const FAILED_COLOR: RGBColor = RGBColor(0xA0, 0xA0, 0xA0);
/// Number of steps in a colour bar.
const BAR_STEPS: usize = 64;

/// Draws the gain table as three heatmaps over `(v_d, h_d)`: `u*` in
/// degrees, `K` in rad/(m/s) and `A` (dimensionless), each with a colour
/// bar spanning the panel's converged cells, to `path` (`.svg` or `.png`,
/// [`TABLE_SIZE`]). Failed cells are [`FAILED_COLOR`] with a cross.
pub fn plot_table(table: &GainTable, path: &Path) -> Result<(), PlotError> {
    render(&TableFigure { table }, TABLE_SIZE, path)
}

struct TableFigure<'a> {
    table: &'a GainTable,
}

/// One heatmap: title, colour-bar label and values per cell.
struct Panel {
    title: &'static str,
    unit: &'static str,
    values: Vec<f64>,
}

impl Figure for TableFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError<DB>> {
        let t = self.table;
        let failed = t.converged().iter().filter(|&&c| !c).count();
        let mut title = format!("Gain table: {} heights x {} velocities", t.nh(), t.nv());
        if failed > 0 {
            let s = if failed == 1 { "" } else { "s" };
            title += &format!(", {failed} failed cell{s} (grey, crossed)");
        }
        let root = titled(root, &title)?;
        let panels = [
            Panel {
                title: "u* (deg)",
                unit: "u* (deg)",
                values: t.u_star().iter().map(|u| u.to_degrees()).collect(),
            },
            Panel {
                title: "K (rad/(m/s))",
                unit: "K (rad/(m/s))",
                values: t.k().to_vec(),
            },
            Panel {
                title: "A (-)",
                unit: "A (-)",
                values: t.a().to_vec(),
            },
        ];
        for (area, panel) in root.split_evenly((1, panels.len())).iter().zip(&panels) {
            draw_heatmap(area, t, panel)?;
        }
        Ok(())
    }
}

/// The cell edges around `nodes`: midpoints inside, half a spacing beyond
/// the ends; a single node gets `±max(0.05·|x|, 0.05)`.
pub(super) fn cell_edges(nodes: &[f64]) -> Vec<f64> {
    match nodes {
        [] => vec![0.0, 1.0],
        [x] => {
            let half = (0.05 * x.abs()).max(0.05);
            vec![x - half, x + half]
        }
        _ => {
            let n = nodes.len();
            let mut edges = Vec::with_capacity(n + 1);
            edges.push(nodes[0] - 0.5 * (nodes[1] - nodes[0]));
            edges.extend(nodes.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            edges.push(nodes[n - 1] + 0.5 * (nodes[n - 1] - nodes[n - 2]));
            edges
        }
    }
}

/// Viridis (matplotlib), sampled at nine evenly spaced points.
const VIRIDIS: [(u8, u8, u8); 9] = [
    (0x44, 0x01, 0x54),
    (0x47, 0x2D, 0x7B),
    (0x3B, 0x52, 0x8B),
    (0x2C, 0x72, 0x8E),
    (0x21, 0x91, 0x8C),
    (0x28, 0xAE, 0x80),
    (0x5E, 0xC9, 0x62),
    (0xAD, 0xDC, 0x30),
    (0xFD, 0xE7, 0x25),
];

/// The colour of `v` on `range`, linear between the viridis samples;
/// values outside are clamped.
pub(super) fn colour(v: f64, range: &Range<f64>) -> RGBColor {
    let s = ((v - range.start) / (range.end - range.start)).clamp(0.0, 1.0);
    let s = if s.is_nan() { 0.0 } else { s };
    let x = s * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |p: u8, q: u8| (f64::from(p) + f * (f64::from(q) - f64::from(p))).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Decimals that show about three significant digits of a range `span`.
fn decimals(span: f64) -> usize {
    if span.is_finite() && span > 0.0 {
        (2.0 - span.log10().floor()).clamp(0.0, 8.0) as usize
    } else {
        3
    }
}

fn draw_heatmap<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    t: &GainTable,
    panel: &Panel,
) -> Result<(), DrawError<DB>> {
    let (w, _) = area.dim_in_pixel();
    let (heat, bar) = area.split_horizontally(w.saturating_sub(120));
    let ok = |idx: usize| t.converged()[idx] && panel.values[idx].is_finite();
    let (lo, hi) = min_max(
        (0..panel.values.len())
            .filter(|&i| ok(i))
            .map(|i| panel.values[i]),
    );
    let any = lo <= hi;
    let range = nonempty(lo, hi);

    let ve = cell_edges(t.vels());
    let he = cell_edges(t.heights());
    let mut chart = ChartBuilder::on(&heat)
        .caption(panel.title, (FAMILY, CAPTION_PX))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(ve[0]..ve[ve.len() - 1], he[0]..he[he.len() - 1])?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("v_d (m/s)")
        .y_desc("h_d (m)")
        .x_labels(6)
        .y_labels(8)
        .x_label_formatter(&|v| format!("{v:.2}"))
        .y_label_formatter(&|v| format!("{v:.2}"))
        .label_style((FAMILY, LABEL_PX))
        .axis_desc_style((FAMILY, LABEL_PX))
        .draw()?;
    let nv = t.nv();
    for i in 0..t.nh() {
        for j in 0..nv {
            let idx = t.index(i, j);
            let (x0, x1, y0, y1) = (ve[j], ve[j + 1], he[i], he[i + 1]);
            if ok(idx) {
                let c = colour(panel.values[idx], &range);
                chart.draw_series(std::iter::once(Rectangle::new(
                    [(x0, y0), (x1, y1)],
                    c.filled(),
                )))?;
            } else {
                chart.draw_series(std::iter::once(Rectangle::new(
                    [(x0, y0), (x1, y1)],
                    FAILED_COLOR.filled(),
                )))?;
                chart.draw_series([
                    PathElement::new(vec![(x0, y0), (x1, y1)], BLACK.stroke_width(2)),
                    PathElement::new(vec![(x0, y1), (x1, y0)], BLACK.stroke_width(2)),
                ])?;
            }
        }
    }

    // Colour bar from the minimum to the maximum, both printed.
    let (top, bottom) = if any {
        (format!("max {hi:.4}"), format!("min {lo:.4}"))
    } else {
        ("no converged cell".to_string(), String::new())
    };
    let prec = decimals(range.end - range.start);
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(50)
        .margin_bottom(57)
        .margin_right(10)
        .y_label_area_size(65)
        .build_cartesian_2d(0.0..1.0, range.clone())?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(panel.unit)
        .y_labels(6)
        .y_label_formatter(&|v| format!("{v:.prec$}"))
        .label_style((FAMILY, LABEL_PX))
        .axis_desc_style((FAMILY, LABEL_PX))
        .draw()?;
    let dy = (range.end - range.start) / BAR_STEPS as f64;
    cb.draw_series((0..BAR_STEPS).map(|k| {
        let y0 = range.start + k as f64 * dy;
        let c = colour(y0 + 0.5 * dy, &range);
        Rectangle::new([(0.0, y0), (1.0, y0 + dy)], c.filled())
    }))?;
    let style = TextStyle::from((FAMILY, LABEL_PX).into_font()).color(&BLACK);
    let (bw, bh) = bar.dim_in_pixel();
    let x = (bw as i32 - 10 - 60).max(0);
    bar.draw(&Text::new(top, (x, 30), style.clone()))?;
    bar.draw(&Text::new(bottom, (x, bh as i32 - 45), style))?;
    Ok(())
}
