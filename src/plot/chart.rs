//! What the figures share: colours, fonts and sizes, axis ranges, the
//! panel with its axes, labelled lines, legends and curves broken at
//! missing points.

use super::render::DrawError;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::ops::Range;

/// The mass path in panel (a) (`#1F77B4`); used by no other series.
pub const PATH_COLOR: RGBColor = RGBColor(0x1F, 0x77, 0xB4);
pub(super) const THETA_COLOR: RGBColor = RGBColor(0x94, 0x67, 0xBD);
pub(super) const THRUST_COLOR: RGBColor = RGBColor(0xFF, 0x7F, 0x0E);
pub(super) const LIMIT_COLOR: RGBColor = RGBColor(0x7F, 0x7F, 0x7F);
pub(super) const FZ_COLOR: RGBColor = RGBColor(0x17, 0xBE, 0xCF);
pub(super) const FX_COLOR: RGBColor = RGBColor(0x8C, 0x56, 0x4B);
pub(super) const FAMILY: &str = "sans-serif";
pub(super) const TITLE_PX: u32 = 22;
pub(super) const CAPTION_PX: u32 = 18;
pub(super) const LABEL_PX: u32 = 14;
pub(super) const PANEL_MARGIN: u32 = 15;
pub(super) const X_LABEL_AREA: u32 = 45;
pub(super) const Y_LABEL_AREA: u32 = 70;

/// `[lo, hi]` widened to a range plotters can draw (non-empty).
pub(super) fn nonempty(lo: f64, hi: f64) -> Range<f64> {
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
pub(super) fn padded(values: impl IntoIterator<Item = f64>, frac: f64) -> Range<f64> {
    let (lo, hi) = values
        .into_iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    let r = nonempty(lo, hi);
    let pad = frac * (r.end - r.start);
    (r.start - pad)..(r.end + pad)
}

pub(super) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

pub(super) fn chart_with<'a, DB: DrawingBackend>(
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
pub(super) fn labelled_line<'a, DB: DrawingBackend + 'a>(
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
pub(super) fn thrust_limits<'a, DB: DrawingBackend + 'a>(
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

/// The legend box at `at`.
pub(super) fn legend<'a, DB: DrawingBackend + 'a>(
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

/// One curve: its label and its points, split where a point is missing.
pub(super) struct Curve {
    pub(super) label: String,
    pub(super) segments: Vec<Vec<(f64, f64)>>,
}

impl Curve {
    pub(super) fn new(
        label: String,
        values: impl IntoIterator<Item = (f64, Option<f64>)>,
    ) -> Curve {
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
