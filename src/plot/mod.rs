//! Figures: the gain table as heatmaps and one hop in the style of the
//! paper's Fig. 4, drawn with `plotters` as SVG or PNG.
//!
//! The output format follows the file's extension (case-insensitive):
//! `.svg` gives an SVG document, `.png` an 8-bit RGB PNG; anything else is
//! refused with [`PlotError::Format`] before anything is drawn. A figure is
//! rendered in memory, written to `<path>.partial` and renamed onto `path`,
//! so a reader never sees half a file and a failed write leaves nothing
//! behind.
//!
//! Text is set in DejaVu Sans (`data/DejaVuSans.ttf`, Bitstream Vera
//! licence in `data/DejaVuSans-LICENSE.txt`), compiled into the binary and
//! registered once as plotters' `sans-serif` family, so no font, font
//! configuration or system library is needed at run time.
//!
//! * [`plot_table`]: `u*` (degrees), `K` (rad/(m/s)) and `A` (-) over the
//!   `(v_d, h_d)` grid, each with a colour bar from the panel's minimum to
//!   its maximum (printed above and below the bar); failed cells are drawn
//!   in [`FAILED_COLOR`] with a black cross.
//! * [`plot_orbit`]: (a) the path of the mass in the x–z plane with the leg
//!   at touchdown and liftoff and the ground, at (approximately) equal
//!   scale on both axes; (b) the leg angle (degrees); (c) the thrust with
//!   `F_min` and `F_max`; (d) the ground force, vertical and horizontal.
//!   Panels (b)–(d) mark touchdown and liftoff (`t_descent`,
//!   `t_descent + t_stance` from the apex) with vertical lines.
//!
//! Every series of [`plot_orbit`] is drawn as one unbroken line through all
//! samples, so in an SVG each becomes one `polyline` with exactly
//! `samples.len()` points (the tests check this).

use crate::model::map::StepReport;
use crate::model::trajectory::Sample;
use crate::params::Params;
use crate::table::load::GainTable;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Size of the gain-table figure (pixels; SVG user units).
pub const TABLE_SIZE: (u32, u32) = (1500, 560);
/// Size of the orbit figure (pixels; SVG user units).
pub const ORBIT_SIZE: (u32, u32) = (1200, 900);

/// Fill of a failed gain-table cell (`#A0A0A0` in SVG); no colour of the
/// colour map is grey, so the cells are easy to count.
pub const FAILED_COLOR: RGBColor = RGBColor(0xA0, 0xA0, 0xA0);

/// The mass path in panel (a) (`#1F77B4`); used by no other series.
pub const PATH_COLOR: RGBColor = RGBColor(0x1F, 0x77, 0xB4);
const TD_COLOR: RGBColor = RGBColor(0xD6, 0x27, 0x28);
const LO_COLOR: RGBColor = RGBColor(0x2C, 0xA0, 0x2C);
const THETA_COLOR: RGBColor = RGBColor(0x94, 0x67, 0xBD);
const THRUST_COLOR: RGBColor = RGBColor(0xFF, 0x7F, 0x0E);
const LIMIT_COLOR: RGBColor = RGBColor(0x7F, 0x7F, 0x7F);
const FZ_COLOR: RGBColor = RGBColor(0x17, 0xBE, 0xCF);
const FX_COLOR: RGBColor = RGBColor(0x8C, 0x56, 0x4B);
const PHASE_COLOR: RGBColor = RGBColor(0xBE, 0xBE, 0xBE);

/// The embedded font (DejaVu Sans 2.37, Debian `fonts-dejavu-core`).
static FONT: &[u8] = include_bytes!("../../data/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";
const TITLE_PX: u32 = 22;
const CAPTION_PX: u32 = 18;
const LABEL_PX: u32 = 14;

/// Number of steps in a colour bar.
const BAR_STEPS: usize = 64;

/// Why a figure could not be made. Every variant names the output path.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The extension is not `svg` or `png`.
    #[error(
        "cannot plot to {}: unsupported format {}; use .svg or .png",
        path.display(),
        match extension { Some(e) => format!("`.{e}`"), None => "(no extension)".to_string() }
    )]
    Format {
        path: PathBuf,
        /// The extension found, if any.
        extension: Option<String>,
    },
    /// Writing or renaming the file failed.
    #[error("cannot write plot {}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The embedded font could not be parsed (a build defect).
    #[error("cannot plot to {}: the embedded font DejaVuSans.ttf is invalid", path.display())]
    Font { path: PathBuf },
    /// plotters refused to draw.
    #[error("cannot plot to {}: drawing failed: {message}", path.display())]
    Draw { path: PathBuf, message: String },
    /// The PNG encoder failed.
    #[error("cannot plot to {}: PNG encoding failed: {message}", path.display())]
    Encode { path: PathBuf, message: String },
    /// An orbit figure needs at least one sample.
    #[error("cannot plot to {}: no samples", path.display())]
    NoSamples { path: PathBuf },
    /// A value to plot is NaN or infinite.
    #[error(
        "cannot plot to {}: {field}{} is not finite ({value:?})",
        path.display(),
        match index { Some(i) => format!(" of sample {i}"), None => String::new() }
    )]
    NonFinite {
        path: PathBuf,
        /// The sample, report or parameter field.
        field: &'static str,
        /// Index of the sample, `None` for a report or parameter field.
        index: Option<usize>,
        value: f64,
    },
}

/// An output format, chosen by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `.svg`: an SVG document.
    Svg,
    /// `.png`: an 8-bit RGB PNG.
    Png,
}

impl Format {
    /// The format for `path`'s extension (case-insensitive), or
    /// [`PlotError::Format`].
    pub fn from_path(path: &Path) -> Result<Format, PlotError> {
        let ext = path.extension().map(|e| e.to_string_lossy().into_owned());
        match ext.as_deref().map(str::to_ascii_lowercase).as_deref() {
            Some("svg") => Ok(Format::Svg),
            Some("png") => Ok(Format::Png),
            _ => Err(PlotError::Format {
                path: path.to_owned(),
                extension: ext,
            }),
        }
    }
}

/// Draws the gain table as three heatmaps over `(v_d, h_d)`: `u*` in
/// degrees, `K` in rad/(m/s) and `A` (dimensionless), each with a colour
/// bar spanning the panel's converged cells, to `path` (`.svg` or `.png`,
/// [`TABLE_SIZE`]). Failed cells are [`FAILED_COLOR`] with a cross.
pub fn plot_table(table: &GainTable, path: &Path) -> Result<(), PlotError> {
    render(&TableFigure { table }, TABLE_SIZE, path)
}

/// Draws one hop in the style of the paper's Fig. 4 to `path` (`.svg` or
/// `.png`, [`ORBIT_SIZE`]): the mass path with the leg at touchdown (first
/// stance sample) and liftoff (last stance sample) to the foot at
/// `(report.foot_x, 0)`, the leg angle, the thrust against `params.f_min`
/// and `params.f_max`, and the ground force. `samples` are those of
/// [`sample_step`](crate::model::trajectory::sample_step) for `report`; all their
/// values must be finite.
pub fn plot_orbit(
    report: &StepReport,
    samples: &[Sample],
    params: &Params,
    path: &Path,
) -> Result<(), PlotError> {
    if samples.is_empty() {
        return Err(PlotError::NoSamples {
            path: path.to_owned(),
        });
    }
    let non_finite = |field, index, value: f64| {
        (!value.is_finite()).then(|| PlotError::NonFinite {
            path: path.to_owned(),
            field,
            index,
            value,
        })
    };
    let scalars = [
        ("t_descent", report.t_descent),
        ("t_stance", report.t_stance),
        ("t_ascent", report.t_ascent),
        ("theta_td", report.theta_td),
        ("theta_lo", report.theta_lo),
        ("foot_x", report.foot_x),
        ("s_lo", report.s_lo),
        ("f_min", params.f_min),
        ("f_max", params.f_max),
        ("l0", params.l0),
    ];
    if let Some(e) = scalars
        .iter()
        .find_map(|&(field, v)| non_finite(field, None, v))
    {
        return Err(e);
    }
    for (i, s) in samples.iter().enumerate() {
        let fields = [
            ("t", s.t),
            ("x", s.x),
            ("z", s.z),
            ("theta", s.theta),
            ("thrust", s.thrust),
            ("ground_force[0]", s.ground_force[0]),
            ("ground_force[1]", s.ground_force[1]),
        ];
        if let Some(e) = fields
            .iter()
            .find_map(|&(field, v)| non_finite(field, Some(i), v))
        {
            return Err(e);
        }
    }
    let figure = OrbitFigure {
        report,
        samples,
        params,
    };
    render(&figure, ORBIT_SIZE, path)
}

/// plotters' error for a backend.
type DrawError<DB> = DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>;

/// A figure that draws itself on any backend.
trait Figure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError<DB>>;
}

/// Registers the embedded font once; whether it parsed.
fn ensure_font() -> bool {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    *REGISTERED
        .get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok())
}

/// Renders `figure` in memory in the format of `path` and writes it
/// atomically.
fn render<F: Figure>(figure: &F, size: (u32, u32), path: &Path) -> Result<(), PlotError> {
    let format = Format::from_path(path)?;
    if !ensure_font() {
        return Err(PlotError::Font {
            path: path.to_owned(),
        });
    }
    let draw_err = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.to_owned(),
        message: e.to_string(),
    };
    let bytes = match format {
        Format::Svg => {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
                figure.draw(&root).map_err(|e| draw_err(&e))?;
                root.present().map_err(|e| draw_err(&e))?;
            }
            svg.into_bytes()
        }
        Format::Png => {
            let (w, h) = (size.0 as usize, size.1 as usize);
            let mut rgb = vec![0u8; w * h * 3];
            {
                let backend = BitMapBackend::<plotters::backend::RGBPixel>::with_buffer_and_format(
                    &mut rgb, size,
                )
                .map_err(|e| draw_err(&e))?;
                let root = backend.into_drawing_area();
                figure.draw(&root).map_err(|e| draw_err(&e))?;
                root.present().map_err(|e| draw_err(&e))?;
            }
            encode_png(&rgb, size).map_err(|e| PlotError::Encode {
                path: path.to_owned(),
                message: e.to_string(),
            })?
        }
    };
    write_atomic(path, &bytes)
}

/// An 8-bit RGB PNG of `rgb` (row-major, 3 bytes a pixel).
fn encode_png(rgb: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>, png::EncodingError> {
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, w, h);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(rgb)?;
        writer.finish()?;
    }
    Ok(out)
}

/// Writes `bytes` to `<path>.partial` and renames it onto `path`; on any
/// failure the partial file is removed.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    let mut name = path.file_name().unwrap_or_default().to_owned();
    name.push(".partial");
    let partial = path.with_file_name(name);
    let result = std::fs::write(&partial, bytes).and_then(|()| std::fs::rename(&partial, path));
    result.map_err(|source| {
        // Best effort: the file may not exist if it could not be created.
        let _ = std::fs::remove_file(&partial);
        PlotError::Io {
            path: path.to_owned(),
            source,
        }
    })
}

// ---------------------------------------------------------------------
// Gain table
// ---------------------------------------------------------------------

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
        root.fill(&WHITE)?;
        let failed = t.converged().iter().filter(|&&c| !c).count();
        let mut title = format!("Gain table: {} heights x {} velocities", t.nh(), t.nv());
        if failed > 0 {
            let s = if failed == 1 { "" } else { "s" };
            title += &format!(", {failed} failed cell{s} (grey, crossed)");
        }
        let root = root.titled(&title, (FAMILY, TITLE_PX))?;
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
fn cell_edges(nodes: &[f64]) -> Vec<f64> {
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

/// `[lo, hi]` widened to a range plotters can draw (non-empty).
fn nonempty(lo: f64, hi: f64) -> Range<f64> {
    if !(lo.is_finite() && hi.is_finite()) {
        return 0.0..1.0;
    }
    if hi - lo > 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        lo..hi
    } else {
        let pad = (1e-3 * lo.abs()).max(1e-9);
        (lo - pad)..(hi + pad)
    }
}

/// `[lo, hi]` of `values` widened by `frac` of the span on each side.
fn padded(values: impl IntoIterator<Item = f64>, frac: f64) -> Range<f64> {
    let (lo, hi) = values
        .into_iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    let r = nonempty(lo, hi);
    let pad = frac * (r.end - r.start);
    (r.start - pad)..(r.end + pad)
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
fn colour(v: f64, range: &Range<f64>) -> RGBColor {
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
    let (lo, hi) = (0..panel.values.len())
        .filter(|&i| ok(i))
        .map(|i| panel.values[i])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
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

// ---------------------------------------------------------------------
// Orbit
// ---------------------------------------------------------------------

struct OrbitFigure<'a> {
    report: &'a StepReport,
    samples: &'a [Sample],
    params: &'a Params,
}

const PANEL_MARGIN: u32 = 15;
const X_LABEL_AREA: u32 = 45;
const Y_LABEL_AREA: u32 = 70;
/// Approximate height of a panel caption (px), for the equal-scale axes.
const CAPTION_H: u32 = 30;

impl Figure for OrbitFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError<DB>> {
        root.fill(&WHITE)?;
        let r = self.report;
        let title = format!(
            "One hop: apex to apex, u = {:.2} deg, foot at x = {:.3} m",
            r.theta_td.to_degrees(),
            r.foot_x
        );
        let root = root.titled(&title, (FAMILY, TITLE_PX))?;
        let areas = root.split_evenly((2, 2));
        self.draw_path(&areas[0])?;
        let t_td = r.t_descent;
        let t_lo = r.t_descent + r.t_stance;
        let t_end =
            (r.t_descent + r.t_stance + r.t_ascent).max(self.samples.last().map_or(0.0, |s| s.t));
        let times = 0.0..nonempty(0.0, t_end).end;
        let s = self.samples;

        // (b) leg angle.
        let theta: Vec<(f64, f64)> = s.iter().map(|s| (s.t, s.theta.to_degrees())).collect();
        let yr = padded(theta.iter().map(|p| p.1), 0.08);
        let mut chart = time_chart(&areas[1], "(b) leg angle", "theta (deg)", &times, &yr)?;
        phase_marks(&mut chart, t_td, t_lo, &yr)?;
        labelled_line(&mut chart, theta, THETA_COLOR, 2, "leg angle theta")?;
        legend(&mut chart, SeriesLabelPosition::LowerRight)?;

        // (c) thrust with its limits.
        let (f_min, f_max) = (self.params.f_min, self.params.f_max);
        let thrust: Vec<(f64, f64)> = s.iter().map(|s| (s.t, s.thrust)).collect();
        let yr = padded(thrust.iter().map(|p| p.1).chain([f_min, f_max, 0.0]), 0.08);
        let mut chart = time_chart(&areas[2], "(c) thrust", "thrust (N)", &times, &yr)?;
        phase_marks(&mut chart, t_td, t_lo, &yr)?;
        thrust_limits(&mut chart, &times, f_min, f_max)?;
        labelled_line(&mut chart, thrust, THRUST_COLOR, 2, "thrust F_t")?;
        legend(&mut chart, SeriesLabelPosition::LowerRight)?;

        // (d) ground force.
        let fz: Vec<(f64, f64)> = s.iter().map(|s| (s.t, s.ground_force[1])).collect();
        let fx: Vec<(f64, f64)> = s.iter().map(|s| (s.t, s.ground_force[0])).collect();
        let yr = padded(fz.iter().chain(&fx).map(|p| p.1).chain([0.0]), 0.08);
        let mut chart = time_chart(&areas[3], "(d) ground force", "force (N)", &times, &yr)?;
        phase_marks(&mut chart, t_td, t_lo, &yr)?;
        labelled_line(&mut chart, fz, FZ_COLOR, 2, "vertical F_z")?;
        labelled_line(&mut chart, fx, FX_COLOR, 2, "horizontal F_x")?;
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        Ok(())
    }
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

fn time_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    caption: &str,
    y_desc: &str,
    times: &Range<f64>,
    y: &Range<f64>,
) -> Result<Chart<'a, DB>, DrawError<DB>> {
    chart_with(area, caption, "time from apex (s)", y_desc, times, y)
}

fn chart_with<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    caption: &str,
    x_desc: &str,
    y_desc: &str,
    times: &Range<f64>,
    y: &Range<f64>,
) -> Result<Chart<'a, DB>, DrawError<DB>> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FAMILY, CAPTION_PX))
        .margin(PANEL_MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(times.clone(), y.clone())?;
    chart
        .configure_mesh()
        .light_line_style(WHITE.mix(0.0))
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&|v| format!("{v:.2}"))
        .y_label_formatter(&|v| format!("{v:.1}"))
        .label_style((FAMILY, LABEL_PX))
        .axis_desc_style((FAMILY, LABEL_PX))
        .draw()?;
    Ok(chart)
}

/// One line series with its legend entry (a swatch in its colour).
fn labelled_line<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    points: Vec<(f64, f64)>,
    colour: RGBColor,
    width: u32,
    label: &str,
) -> Result<(), DrawError<DB>> {
    chart
        .draw_series(LineSeries::new(points, colour.stroke_width(width)))?
        .label(label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
    Ok(())
}

/// Horizontal lines at the thrust bounds `F_min` and `F_max` (N), labelled.
fn thrust_limits<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    times: &Range<f64>,
    f_min: f64,
    f_max: f64,
) -> Result<(), DrawError<DB>> {
    for (f, name) in [(f_min, "F_min"), (f_max, "F_max")] {
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(times.start, f), (times.end, f)],
            LIMIT_COLOR.stroke_width(1),
        )))?;
        chart.draw_series(std::iter::once(Text::new(
            format!("{name} = {f:.2} N"),
            (times.start + 0.01 * (times.end - times.start), f),
            TextStyle::from((FAMILY, LABEL_PX).into_font())
                .color(&LIMIT_COLOR)
                .pos(Pos::new(HPos::Left, VPos::Bottom)),
        )))?;
    }
    Ok(())
}

/// Vertical lines at touchdown and liftoff, labelled.
fn phase_marks<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    t_td: f64,
    t_lo: f64,
    y: &Range<f64>,
) -> Result<(), DrawError<DB>> {
    // Labels outside the (short) stance: touchdown to the left of its
    // line, liftoff to the right.
    for (t, name, h) in [
        (t_td, "touchdown ", HPos::Right),
        (t_lo, " liftoff", HPos::Left),
    ] {
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(t, y.start), (t, y.end)],
            PHASE_COLOR.stroke_width(2),
        )))?;
        chart.draw_series(std::iter::once(Text::new(
            name,
            (t, y.end),
            TextStyle::from((FAMILY, LABEL_PX).into_font())
                .color(&LIMIT_COLOR)
                .pos(Pos::new(h, VPos::Top)),
        )))?;
    }
    Ok(())
}

fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    at: SeriesLabelPosition,
) -> Result<(), DrawError<DB>> {
    chart
        .configure_series_labels()
        .position(at)
        .label_font((FAMILY, LABEL_PX))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
}

impl OrbitFigure<'_> {
    /// The mass at touchdown and liftoff: the first and last stance
    /// samples, or, with no stance sample (a `dt` longer than the stance),
    /// the leg geometry of the report (`l0` at touchdown, `l0 − s_lo` at
    /// liftoff) hung from the foot.
    fn leg_ends(&self) -> [(f64, f64); 2] {
        use crate::model::phases::Phase;
        let r = self.report;
        let mut stance = self.samples.iter().filter(|s| s.phase == Phase::Stance);
        let first = stance.next();
        let last = stance.next_back().or(first);
        let from_foot = |l: f64, th: f64| (r.foot_x - l * th.sin(), l * th.cos());
        let td = first.map_or(from_foot(self.params.l0, r.theta_td), |s| (s.x, s.z));
        let lo = last.map_or(from_foot(self.params.l0 - r.s_lo, r.theta_lo), |s| {
            (s.x, s.z)
        });
        [td, lo]
    }

    /// Panel (a): the mass path in the x–z plane.
    fn draw_path<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawError<DB>> {
        let r = self.report;
        let [td, lo] = self.leg_ends();
        let xs = padded(self.samples.iter().map(|s| s.x).chain([r.foot_x]), 0.05);
        let zs = padded(self.samples.iter().map(|s| s.z).chain([0.0]), 0.05);
        // Equal scale: widen the axis with less metres per pixel.
        let (w, h) = area.dim_in_pixel();
        let pw = f64::from(w.saturating_sub(2 * PANEL_MARGIN + Y_LABEL_AREA).max(1));
        let ph = f64::from(
            h.saturating_sub(2 * PANEL_MARGIN + X_LABEL_AREA + CAPTION_H)
                .max(1),
        );
        let scale = ((xs.end - xs.start) / pw).max((zs.end - zs.start) / ph);
        let xc = 0.5 * (xs.start + xs.end);
        let xs = (xc - 0.5 * scale * pw)..(xc + 0.5 * scale * pw);
        let zs = zs.start..(zs.start + scale * ph);

        let mut chart = ChartBuilder::on(area)
            .caption("(a) path of the mass, x-z plane", (FAMILY, CAPTION_PX))
            .margin(PANEL_MARGIN)
            .x_label_area_size(X_LABEL_AREA)
            .y_label_area_size(Y_LABEL_AREA)
            .build_cartesian_2d(xs.clone(), zs)?;
        chart
            .configure_mesh()
            .light_line_style(WHITE.mix(0.0))
            .x_desc("x from apex (m)")
            .y_desc("z (m)")
            .x_label_formatter(&|v| format!("{v:.2}"))
            .y_label_formatter(&|v| format!("{v:.2}"))
            .label_style((FAMILY, LABEL_PX))
            .axis_desc_style((FAMILY, LABEL_PX))
            .draw()?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(xs.start, 0.0), (xs.end, 0.0)],
                BLACK.stroke_width(2),
            )))?
            .label("ground")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
        let foot = (r.foot_x, 0.0);
        for (end, colour, name) in [
            (td, TD_COLOR, "leg at touchdown"),
            (lo, LO_COLOR, "leg at liftoff"),
        ] {
            chart
                .draw_series([
                    PathElement::new(vec![end, foot], colour.stroke_width(3)).into_dyn(),
                    Circle::new(end, 6, colour.filled()).into_dyn(),
                ])?
                .label(name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
        }
        chart.draw_series(std::iter::once(Circle::new(foot, 4, BLACK.filled())))?;
        chart
            .draw_series(LineSeries::new(
                self.samples.iter().map(|s| (s.x, s.z)),
                PATH_COLOR.stroke_width(2),
            ))?
            .label("mass")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], PATH_COLOR));
        legend(&mut chart, SeriesLabelPosition::LowerLeft)
    }
}

// ---------------------------------------------------------------------
// Closed-loop run
// ---------------------------------------------------------------------

/// Size of [`plot_sim`]'s figure (px).
pub const SIM_SIZE: (u32, u32) = (1400, 1200);

const TARGET_COLOR: RGBColor = RGBColor(0x7F, 0x7F, 0x7F);
const PUSH_COLOR: RGBColor = RGBColor(0xFF, 0xC0, 0xC0);
const STEP_COLOR: RGBColor = RGBColor(0x8C, 0x56, 0x4B);
const LATERAL_COLOR: RGBColor = RGBColor(0x2C, 0xA0, 0x2C);

/// Draws a closed-loop run in the style of the paper's Fig. 4: (a) leg
/// angle, commanded and realised; (b) thrust with `F_min` and `F_max`;
/// (c) apex-to-apex velocity and the target; (d) height with the target
/// apex height and the ground under the mass; (e) ground force; (f) the
/// path over the ground. Pushes are shaded, and steps marked where the
/// mass passes over them. `result` must hold the samples (a run with
/// [`Scenario::record`](crate::sim::Scenario::record)).
pub fn plot_sim(
    result: &crate::sim::SimResult,
    scenario: &crate::sim::Scenario,
    params: &Params,
    path: &Path,
) -> Result<(), PlotError> {
    if result.samples.is_empty() {
        return Err(PlotError::NoSamples {
            path: path.to_owned(),
        });
    }
    for (i, s) in result.samples.iter().enumerate() {
        let p = &s.plant;
        let values = [
            ("t", p.t),
            ("x", p.position[0]),
            ("y", p.position[1]),
            ("z", p.position[2]),
            ("xd", p.velocity[0]),
            ("yd", p.velocity[1]),
            ("thrust", s.command.thrust),
            ("theta_x", p.leg[0]),
            ("theta_y", p.leg[1]),
            ("ground_fz", p.ground_force[2]),
        ];
        if let Some(&(field, value)) = values.iter().find(|(_, v)| !v.is_finite()) {
            return Err(PlotError::NonFinite {
                path: path.to_owned(),
                field,
                index: Some(i),
                value,
            });
        }
    }
    let figure = SimFigure {
        result,
        scenario,
        params,
    };
    render(&figure, SIM_SIZE, path)
}

struct SimFigure<'a> {
    result: &'a crate::sim::SimResult,
    scenario: &'a crate::sim::Scenario,
    params: &'a Params,
}

impl SimFigure<'_> {
    /// Whether the run moves sideways at all (3-D).
    fn lateral(&self) -> bool {
        self.result
            .samples
            .iter()
            .any(|s| s.plant.position[1] != 0.0 || s.command.leg[1] != 0.0)
    }

    /// Shaded pushes and step crossings, over the y range `y`.
    fn marks<'a, DB: DrawingBackend + 'a>(
        &self,
        chart: &mut Chart<'a, DB>,
        y: &Range<f64>,
    ) -> Result<(), DrawError<DB>> {
        for p in &self.scenario.pushes {
            chart.draw_series(std::iter::once(Rectangle::new(
                [(p.start, y.start), (p.start + p.duration, y.end)],
                PUSH_COLOR.mix(0.6).filled(),
            )))?;
        }
        for (t, rise) in self.step_times() {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(t, y.start), (t, y.end)],
                STEP_COLOR.stroke_width(1),
            )))?;
            chart.draw_series(std::iter::once(Text::new(
                format!(" step {rise:+.2} m"),
                (t, y.end),
                TextStyle::from((FAMILY, LABEL_PX).into_font())
                    .color(&STEP_COLOR)
                    .pos(Pos::new(HPos::Left, VPos::Top)),
            )))?;
        }
        Ok(())
    }

    /// When the mass first passes over each step: `(t, rise)`.
    fn step_times(&self) -> Vec<(f64, f64)> {
        let s = &self.result.samples;
        self.scenario
            .ground
            .steps()
            .iter()
            .filter_map(|step| {
                s.windows(2)
                    .find(|w| {
                        let (a, b) = (w[0].plant.position[0], w[1].plant.position[0]);
                        (a - step.x) * (b - step.x) <= 0.0 && a != b
                    })
                    .map(|w| (w[1].plant.t, step.rise))
            })
            .collect()
    }
}

impl Figure for SimFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError<DB>> {
        root.fill(&WHITE)?;
        let r = self.result;
        let s = &r.samples;
        let title = match &r.failure {
            None => format!(
                "Closed loop: {} hops in {:.1} s, target {:.2} m apex",
                r.apexes.len(),
                r.t_end,
                self.scenario.target.h_d
            ),
            Some(why) => format!("Closed loop: FELL at {:.2} s ({why})", r.t_end),
        };
        let root = root.titled(&title, (FAMILY, TITLE_PX))?;
        let areas = root.split_evenly((3, 2));
        let t_end = s.last().map_or(1.0, |x| x.plant.t);
        let times = nonempty(0.0, t_end);
        let lateral = self.lateral();
        let line = |f: &dyn Fn(&crate::sim::TickSample) -> f64| -> Vec<(f64, f64)> {
            s.iter().map(|x| (x.plant.t, f(x))).collect()
        };
        let time = "time (s)";

        // (a) leg angle.
        let cmd = line(&|x| x.command.leg[0].to_degrees());
        let real = line(&|x| x.plant.leg[0].to_degrees());
        let lat = line(&|x| x.plant.leg[1].to_degrees());
        let mut all: Vec<f64> = cmd.iter().chain(&real).map(|p| p.1).collect();
        if lateral {
            all.extend(lat.iter().map(|p| p.1));
        }
        let yr = padded(all, 0.08);
        let mut chart = chart_with(&areas[0], "(a) leg angle", time, "theta (deg)", &times, &yr)?;
        self.marks(&mut chart, &yr)?;
        labelled_line(&mut chart, cmd, LIMIT_COLOR, 1, "commanded theta_x")?;
        labelled_line(&mut chart, real, THETA_COLOR, 2, "leg theta_x")?;
        if lateral {
            labelled_line(&mut chart, lat, LATERAL_COLOR, 2, "leg theta_y")?;
        }
        legend(&mut chart, SeriesLabelPosition::LowerRight)?;

        // (b) thrust with its limits.
        let (f_min, f_max) = (self.params.f_min, self.params.f_max);
        let thrust = line(&|x| x.command.thrust);
        let yr = padded(thrust.iter().map(|p| p.1).chain([f_min, f_max, 0.0]), 0.08);
        let mut chart = chart_with(&areas[1], "(b) thrust", time, "thrust (N)", &times, &yr)?;
        self.marks(&mut chart, &yr)?;
        thrust_limits(&mut chart, &times, f_min, f_max)?;
        labelled_line(&mut chart, thrust, THRUST_COLOR, 2, "thrust command F_t")?;
        legend(&mut chart, SeriesLabelPosition::LowerRight)?;

        // (c) velocity: continuous, apex values marked, target.
        let vx = line(&|x| x.plant.velocity[0]);
        let vy = line(&|x| x.plant.velocity[1]);
        let tx = line(&|x| x.target.v_x);
        let ty = line(&|x| x.target.v_y);
        let mut all: Vec<f64> = vx.iter().chain(&tx).map(|p| p.1).collect();
        if lateral {
            all.extend(vy.iter().chain(&ty).map(|p| p.1));
        }
        let yr = padded(all, 0.08);
        let mut chart = chart_with(
            &areas[2],
            "(c) velocity",
            time,
            "velocity (m/s)",
            &times,
            &yr,
        )?;
        self.marks(&mut chart, &yr)?;
        labelled_line(&mut chart, tx, TARGET_COLOR, 1, "target")?;
        labelled_line(&mut chart, vx, PATH_COLOR, 2, "xd")?;
        chart.draw_series(
            r.apexes
                .iter()
                .map(|a| Circle::new((a.t, a.vx), 4, PATH_COLOR.filled())),
        )?;
        if lateral {
            chart.draw_series(LineSeries::new(ty, TARGET_COLOR.stroke_width(1)))?;
            labelled_line(&mut chart, vy, LATERAL_COLOR, 2, "yd")?;
            chart.draw_series(
                r.apexes
                    .iter()
                    .map(|a| Circle::new((a.t, a.vy), 4, LATERAL_COLOR.filled())),
            )?;
        }
        legend(&mut chart, SeriesLabelPosition::LowerRight)?;

        // (d) height, target apex and ground.
        let z = line(&|x| x.plant.position[2]);
        let ground = line(&|x| x.plant.ground);
        let h_d = self.scenario.target.h_d;
        let yr = padded(z.iter().chain(&ground).map(|p| p.1).chain([h_d]), 0.05);
        let mut chart = chart_with(&areas[3], "(d) height", time, "z (m)", &times, &yr)?;
        self.marks(&mut chart, &yr)?;
        chart
            .draw_series(LineSeries::new(
                vec![(times.start, h_d), (times.end, h_d)],
                TARGET_COLOR.stroke_width(1),
            ))?
            .label("target apex h_d")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], TARGET_COLOR));
        labelled_line(&mut chart, ground, STEP_COLOR, 2, "ground under the mass")?;
        labelled_line(&mut chart, z, PATH_COLOR, 2, "z")?;
        legend(&mut chart, SeriesLabelPosition::LowerRight)?;

        // (e) ground force.
        let fz = line(&|x| x.plant.ground_force[2]);
        let fx = line(&|x| x.plant.ground_force[0]);
        let yr = padded(fz.iter().chain(&fx).map(|p| p.1).chain([0.0]), 0.08);
        let mut chart = chart_with(
            &areas[4],
            "(e) ground force",
            time,
            "force (N)",
            &times,
            &yr,
        )?;
        self.marks(&mut chart, &yr)?;
        labelled_line(&mut chart, fz, FZ_COLOR, 2, "vertical F_z")?;
        labelled_line(&mut chart, fx, FX_COLOR, 2, "horizontal F_x")?;
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;

        // (f) path over the ground.
        let path: Vec<(f64, f64)> = s
            .iter()
            .map(|x| (x.plant.position[0], x.plant.position[2]))
            .collect();
        let xr = padded(path.iter().map(|p| p.0), 0.03);
        let mut profile = vec![(xr.start, self.scenario.ground.level(xr.start))];
        for step in self.scenario.ground.steps() {
            let before = self.scenario.ground.level(step.x) - step.rise;
            profile.push((step.x, before));
            profile.push((step.x, before + step.rise));
        }
        profile.push((xr.end, self.scenario.ground.level(xr.end)));
        let yr = padded(path.iter().chain(&profile).map(|p| p.1), 0.05);
        let mut chart = chart_with(&areas[5], "(f) path", "x (m)", "z (m)", &xr, &yr)?;
        labelled_line(&mut chart, profile, STEP_COLOR, 2, "ground")?;
        labelled_line(&mut chart, path, PATH_COLOR, 2, "mass")?;
        legend(&mut chart, SeriesLabelPosition::LowerRight)?;
        Ok(())
    }
}

// ---------------------------------------------------------------------
// Design analysis (paper Fig. 5 a, b)
// ---------------------------------------------------------------------

/// Size of the design figure (pixels; SVG user units).
pub const DESIGN_SIZE: (u32, u32) = (1300, 560);

/// Line colours of the design figure (matplotlib's tab10), one per curve,
/// repeating after ten.
const CURVE_COLORS: [RGBColor; 10] = [
    RGBColor(0x1F, 0x77, 0xB4),
    RGBColor(0xFF, 0x7F, 0x0E),
    RGBColor(0x2C, 0xA0, 0x2C),
    RGBColor(0xD6, 0x27, 0x28),
    RGBColor(0x94, 0x67, 0xBD),
    RGBColor(0x8C, 0x56, 0x4B),
    RGBColor(0xE3, 0x77, 0xC2),
    RGBColor(0x7F, 0x7F, 0x7F),
    RGBColor(0xBC, 0xBD, 0x22),
    RGBColor(0x17, 0xBE, 0xCF),
];

/// Draws the design sweep like the paper's Fig. 5 (a, b) to `path`
/// (`.svg` or `.png`, [`DESIGN_SIZE`]): (a) the smallest `F_hi` (N) for
/// the periodic apex of panel (a) against the stiffness, one curve per
/// mass; (b) the TWR `F_hi/(m g)` against the apex height, one curve per
/// stiffness. Each curve is one polyline with a dot per feasible point;
/// an infeasible point breaks its curve.
pub fn plot_design(
    points: &[crate::analysis::design::SweepPoint],
    spec: &crate::analysis::design::SweepSpec,
    hopper: &crate::analysis::design::VerticalHop,
    path: &Path,
) -> Result<(), PlotError> {
    for p in points {
        if let Ok((need, _)) = &p.outcome {
            for (field, value) in [("f_hi", need.f_hi), ("twr", need.twr)] {
                if !value.is_finite() {
                    return Err(PlotError::NonFinite {
                        path: path.to_owned(),
                        field,
                        index: None,
                        value,
                    });
                }
            }
        }
    }
    render(
        &DesignFigure {
            points,
            spec,
            hopper,
        },
        DESIGN_SIZE,
        path,
    )
}

struct DesignFigure<'a> {
    points: &'a [crate::analysis::design::SweepPoint],
    spec: &'a crate::analysis::design::SweepSpec,
    hopper: &'a crate::analysis::design::VerticalHop,
}

/// One curve: its label and its points, split where a point is missing.
struct Curve {
    label: String,
    segments: Vec<Vec<(f64, f64)>>,
}

impl Curve {
    fn new(label: String, values: impl IntoIterator<Item = (f64, Option<f64>)>) -> Curve {
        let mut segments: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for (x, y) in values {
            match y {
                Some(y) => segments.last_mut().map_or((), |s| s.push((x, y))),
                None => segments.push(Vec::new()),
            }
        }
        segments.retain(|s| !s.is_empty());
        Curve { label, segments }
    }
}

impl DesignFigure<'_> {
    fn curves(&self) -> (Vec<Curve>, Vec<Curve>) {
        use crate::analysis::design::Panel;
        let value = |panel: Panel, k: f64, m: f64, h: f64, twr: bool| {
            self.points
                .iter()
                .find(|p| p.panel == panel && p.k == k && p.m == m && p.h == h)
                .and_then(|p| p.outcome.as_ref().ok())
                .map(|(need, _)| if twr { need.twr } else { need.f_hi })
        };
        let s = self.spec;
        let a = s
            .masses
            .iter()
            .map(|&m| {
                Curve::new(
                    format!("m = {m} kg"),
                    s.stiffness
                        .iter()
                        .map(|&k| (k, value(Panel::A, k, m, s.height_a, false))),
                )
            })
            .collect();
        let b = s
            .stiffness
            .iter()
            .map(|&k| {
                Curve::new(
                    format!("k = {k} N/m"),
                    s.heights
                        .iter()
                        .map(|&h| (h, value(Panel::B, k, s.mass_b, h, true))),
                )
            })
            .collect();
        (a, b)
    }
}

impl Figure for DesignFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError<DB>> {
        root.fill(&WHITE)?;
        let h = self.hopper;
        let title = format!(
            "Vertical hopping, bang-bang thrust: d = {} N·s/m, l0 = {} m, F_lo = {} N",
            h.d, h.l0, h.f_lo
        );
        let root = root.titled(&title, (FAMILY, TITLE_PX))?;
        let areas = root.split_evenly((1, 2));
        let (a, b) = self.curves();
        let s = self.spec;
        design_panel(
            &areas[0],
            &format!("(a) F_hi for a periodic {} m apex", s.height_a),
            "stiffness k (N/m)",
            "F_hi (N)",
            &a,
            &|v| format!("{v:.0}"),
            &|v| format!("{v:.1}"),
        )?;
        design_panel(
            &areas[1],
            &format!("(b) TWR needed, m = {} kg", s.mass_b),
            "apex height h (m)",
            "TWR = F_hi/(m g)",
            &b,
            &|v| format!("{v:.2}"),
            &|v| format!("{v:.2}"),
        )
    }
}

fn design_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    x_desc: &str,
    y_desc: &str,
    curves: &[Curve],
    x_format: &dyn Fn(&f64) -> String,
    y_format: &dyn Fn(&f64) -> String,
) -> Result<(), DrawError<DB>> {
    let all = || curves.iter().flat_map(|c| c.segments.iter().flatten());
    let xs = padded(all().map(|p| p.0), 0.04);
    // Headroom above the curves for the legend.
    let ys = padded(all().map(|p| p.1), 0.08);
    let ys = ys.start..(ys.end + 0.3 * (ys.end - ys.start));
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FAMILY, CAPTION_PX))
        .margin(PANEL_MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(xs, ys)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE.mix(0.0))
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(x_format)
        .y_label_formatter(y_format)
        .label_style((FAMILY, LABEL_PX))
        .axis_desc_style((FAMILY, LABEL_PX))
        .draw()?;
    for (i, curve) in curves.iter().enumerate() {
        let colour = CURVE_COLORS[i % CURVE_COLORS.len()];
        for (j, seg) in curve.segments.iter().enumerate() {
            let series =
                chart.draw_series(LineSeries::new(seg.iter().copied(), colour.stroke_width(2)))?;
            if j == 0 {
                series.label(curve.label.as_str()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
            }
            chart.draw_series(seg.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
        }
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)
}

// ---------------------------------------------------------------------
// Cost of transport (paper Fig. 5 c)
// ---------------------------------------------------------------------

/// Size of the COT figure (pixels; SVG user units).
pub const COT_SIZE: (u32, u32) = (900, 600);
/// The hopping curve (`#D62728`).
pub const HOP_COLOR: RGBColor = RGBColor(0xD6, 0x27, 0x28);
/// The flying curve (`#1F77B4`).
pub const FLY_COLOR: RGBColor = RGBColor(0x1F, 0x77, 0xB4);
/// The band of TWR where flying is infeasible (`#C6DBEF`).
const NO_FLIGHT_COLOR: RGBColor = RGBColor(0xC6, 0xDB, 0xEF);

/// Draws the COT against the TWR like the paper's Fig. 5 (c) to `path`
/// (`.svg` or `.png`, [`COT_SIZE`]): hopping and flying, each one polyline
/// per run of feasible points with a dot per point, on a logarithmic COT
/// axis; the TWR values where flying is infeasible are shaded.
pub fn plot_cot(
    points: &[crate::analysis::cot::CotPoint],
    request: &crate::analysis::cot::CotRequest,
    path: &Path,
) -> Result<(), PlotError> {
    for p in points {
        for (field, v) in [("cot_hop", p.hop.cot()), ("cot_fly", p.fly.cot())] {
            if let Some(value) = v.filter(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(PlotError::NonFinite {
                    path: path.to_owned(),
                    field,
                    index: None,
                    value,
                });
            }
        }
        if !p.twr.is_finite() {
            return Err(PlotError::NonFinite {
                path: path.to_owned(),
                field: "twr",
                index: None,
                value: p.twr,
            });
        }
    }
    if points.is_empty() {
        return Err(PlotError::NoSamples {
            path: path.to_owned(),
        });
    }
    render(&CotFigure { points, request }, COT_SIZE, path)
}

struct CotFigure<'a> {
    points: &'a [crate::analysis::cot::CotPoint],
    request: &'a crate::analysis::cot::CotRequest,
}

impl Figure for CotFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError<DB>> {
        use plotters::coord::combinators::IntoLogRange;
        root.fill(&WHITE)?;
        let r = self.request;
        let hop = Curve::new(
            "hopping".into(),
            self.points.iter().map(|p| (p.twr, p.hop.cot())),
        );
        let fly = Curve::new(
            "flying".into(),
            self.points.iter().map(|p| (p.twr, p.fly.cot())),
        );
        let xs = padded(self.points.iter().map(|p| p.twr), 0.03);
        let all: Vec<f64> = [&hop, &fly]
            .iter()
            .flat_map(|c| c.segments.iter().flatten().map(|p| p.1))
            .collect();
        let (lo, hi) = all
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let (lo, hi) = if lo.is_finite() {
            (lo / 1.6, hi * 2.5)
        } else {
            (0.01, 10.0)
        };
        let caption = format!(
            "Cost of transport: {} m/s for {} s at {} m, hopping (F_min = 0) vs flying",
            r.v_d, r.duration, r.h_d
        );
        let mut chart = ChartBuilder::on(root)
            .caption(caption, (FAMILY, CAPTION_PX))
            .margin(PANEL_MARGIN)
            .x_label_area_size(X_LABEL_AREA)
            .y_label_area_size(Y_LABEL_AREA)
            .build_cartesian_2d(xs.clone(), (lo..hi).log_scale())?;
        chart
            .configure_mesh()
            .light_line_style(WHITE.mix(0.0))
            .x_desc("thrust-to-weight ratio TWR = F_max/(m g)")
            .y_desc("COT = ∫|F| dt / (L m g)")
            .x_label_formatter(&|v| format!("{v:.1}"))
            .y_label_formatter(&|v| format!("{v:.2}"))
            .label_style((FAMILY, LABEL_PX))
            .axis_desc_style((FAMILY, LABEL_PX))
            .draw()?;
        // Shade each TWR where flying is infeasible, half a step either side.
        let twrs: Vec<f64> = self.points.iter().map(|p| p.twr).collect();
        let half = |i: usize| {
            let step = if twrs.len() > 1 {
                (twrs[twrs.len() - 1] - twrs[0]) / (twrs.len() - 1) as f64
            } else {
                0.1
            };
            let a = if i > 0 {
                0.5 * (twrs[i - 1] + twrs[i])
            } else {
                twrs[i] - 0.5 * step
            };
            let b = if i + 1 < twrs.len() {
                0.5 * (twrs[i] + twrs[i + 1])
            } else {
                twrs[i] + 0.5 * step
            };
            (a.max(xs.start), b.min(xs.end))
        };
        let mut shaded = false;
        for (i, p) in self.points.iter().enumerate() {
            if p.fly.cot().is_none() {
                let (a, b) = half(i);
                let s = chart.draw_series(std::iter::once(Rectangle::new(
                    [(a, lo), (b, hi)],
                    NO_FLIGHT_COLOR.mix(0.6).filled(),
                )))?;
                if !shaded {
                    shaded = true;
                    s.label("flying infeasible").legend(|(x, y)| {
                        Rectangle::new([(x, y - 5), (x + 20, y + 5)], NO_FLIGHT_COLOR.filled())
                    });
                }
            }
        }
        for (curve, colour) in [(&hop, HOP_COLOR), (&fly, FLY_COLOR)] {
            for (j, seg) in curve.segments.iter().enumerate() {
                let series = chart
                    .draw_series(LineSeries::new(seg.iter().copied(), colour.stroke_width(2)))?;
                if j == 0 {
                    series.label(curve.label.as_str()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                    });
                }
                chart.draw_series(seg.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FAMILY, LABEL_PX))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
    }
}
