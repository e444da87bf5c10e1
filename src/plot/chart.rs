//! What the figures share: colours, fonts and sizes, axis ranges, the
//! panel with its axes, labelled lines, legends and curves broken at
//! missing points.

use super::render::DrawError;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::ops::Range;

/// The mass (`#1F77B4`): its path in panel (a) of [`plot_orbit`](super::plot_orbit),
/// where no other series has this colour, and its velocity, height and
/// path in [`plot_sim`](super::plot_sim).
pub const PATH_COLOR: RGBColor = RGBColor(0x1F, 0x77, 0xB4);
/// The leg angle.
pub(super) const THETA_COLOR: RGBColor = RGBColor(0x94, 0x67, 0xBD);
/// The thrust.
pub(super) const THRUST_COLOR: RGBColor = RGBColor(0xFF, 0x7F, 0x0E);
/// The thrust bounds, a command and the marker labels.
pub(super) const LIMIT_COLOR: RGBColor = RGBColor(0x7F, 0x7F, 0x7F);
/// The vertical ground force.
pub(super) const FZ_COLOR: RGBColor = RGBColor(0x17, 0xBE, 0xCF);
/// The horizontal ground force.
pub(super) const FX_COLOR: RGBColor = RGBColor(0x8C, 0x56, 0x4B);

/// The font family the embedded font is registered as.
pub(super) const FAMILY: &str = "sans-serif";
/// Font size of a figure's title (px).
pub(super) const TITLE_PX: u32 = 22;
/// Font size of a panel's caption (px).
pub(super) const CAPTION_PX: u32 = 18;
/// Font size of tick labels, axis descriptions and legends (px).
pub(super) const LABEL_PX: u32 = 14;
/// Margin around a panel (px).
pub(super) const PANEL_MARGIN: u32 = 15;
/// Room for the x tick labels and description below a panel (px).
pub(super) const X_LABEL_AREA: u32 = 45;
/// Room for the y tick labels and description left of a panel (px).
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

/// The smallest and largest of `values`; `(∞, −∞)` for none.
pub(super) fn min_max(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    values
        .into_iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        })
}

/// `[lo, hi]` of `values` widened by `frac` of the span on each side.
pub(super) fn padded(values: impl IntoIterator<Item = f64>, frac: f64) -> Range<f64> {
    let (lo, hi) = min_max(values);
    let r = nonempty(lo, hi);
    let pad = frac * (r.end - r.start);
    (r.start - pad)..(r.end + pad)
}

/// A chart on the axes `X` and `Y`.
pub(super) type Axes<'a, DB, X, Y> = ChartContext<'a, DB, Cartesian2d<X, Y>>;

/// A chart on linear `f64` axes.
pub(super) type Chart<'a, DB> = Axes<'a, DB, RangedCoordf64, RangedCoordf64>;

/// A tick-label format.
pub(super) type TickFormat<'f> = &'f dyn Fn(&f64) -> String;

/// Fills `root` white and sets `title` above it; the area below the title.
pub(super) fn titled<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>, DrawError<DB>> {
    root.fill(&WHITE)?;
    root.titled(title, (FAMILY, TITLE_PX))
}

/// A panel on `area` with `caption` over the axes `ranges` (x, y): each
/// described by `desc` and its ticks labelled by `format`, with no light
/// grid lines.
pub(super) fn axes<'a, DB, X, Y>(
    area: &'a DrawingArea<DB, Shift>,
    caption: &str,
    (x, y): (X, Y),
    [x_desc, y_desc]: [&str; 2],
    [x_format, y_format]: [TickFormat; 2],
) -> Result<Axes<'a, DB, X::CoordDescType, Y::CoordDescType>, DrawError<DB>>
where
    DB: DrawingBackend,
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FAMILY, CAPTION_PX))
        .margin(PANEL_MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(x, y)?;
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
    Ok(chart)
}

/// The time axis of the panels over a run or a hop: its description and
/// its range (s).
pub(super) struct TimeAxis {
    pub(super) desc: &'static str,
    pub(super) range: Range<f64>,
}

impl TimeAxis {
    /// A panel over time, its values on `y` described by `y_desc` (time
    /// labelled to 0.01 s, values to one decimal).
    pub(super) fn chart<'a, DB: DrawingBackend>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
        caption: &str,
        y_desc: &str,
        y: &Range<f64>,
    ) -> Result<Chart<'a, DB>, DrawError<DB>> {
        axes(
            area,
            caption,
            (self.range.clone(), y.clone()),
            [self.desc, y_desc],
            [&|v| format!("{v:.2}"), &|v| format!("{v:.1}")],
        )
    }

    /// The thrust panel: `thrust` (N over s) labelled `label` against the
    /// bounds `(F_min, F_max)` (N), with `marks` drawn first.
    pub(super) fn thrust<'a, DB: DrawingBackend>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
        caption: &str,
        thrust: Vec<(f64, f64)>,
        label: &str,
        (f_min, f_max): (f64, f64),
        marks: impl FnOnce(&mut Chart<'a, DB>, &Range<f64>) -> Result<(), DrawError<DB>>,
    ) -> Result<(), DrawError<DB>> {
        let yr = padded(thrust.iter().map(|p| p.1).chain([f_min, f_max, 0.0]), 0.08);
        let mut chart = self.chart(area, caption, "thrust (N)", &yr)?;
        marks(&mut chart, &yr)?;
        for (f, name) in [(f_min, "F_min"), (f_max, "F_max")] {
            let times = &self.range;
            marked_line(
                &mut chart,
                [(times.start, f), (times.end, f)],
                LIMIT_COLOR.stroke_width(1),
                format!("{name} = {f:.2} N"),
                (times.start + 0.01 * (times.end - times.start), f),
                LIMIT_COLOR,
                Pos::new(HPos::Left, VPos::Bottom),
            )?;
        }
        labelled_line(&mut chart, thrust, THRUST_COLOR, 2, label)?;
        legend(&mut chart, SeriesLabelPosition::LowerRight)
    }

    /// The ground-force panel: vertical `fz` and horizontal `fx` (N over
    /// s), with `marks` drawn first.
    pub(super) fn ground_force<'a, DB: DrawingBackend>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
        caption: &str,
        [fz, fx]: [Vec<(f64, f64)>; 2],
        marks: impl FnOnce(&mut Chart<'a, DB>, &Range<f64>) -> Result<(), DrawError<DB>>,
    ) -> Result<(), DrawError<DB>> {
        let yr = padded(fz.iter().chain(&fx).map(|p| p.1).chain([0.0]), 0.08);
        let mut chart = self.chart(area, caption, "force (N)", &yr)?;
        marks(&mut chart, &yr)?;
        labelled_line(&mut chart, fz, FZ_COLOR, 2, "vertical F_z")?;
        labelled_line(&mut chart, fx, FX_COLOR, 2, "horizontal F_x")?;
        legend(&mut chart, SeriesLabelPosition::UpperRight)
    }
}

/// A legend swatch: a 20-px line in `style`.
pub(super) fn swatch<S: Into<ShapeStyle>>(
    style: S,
) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    let style = style.into();
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style)
}

/// One line series with its legend entry (a swatch in its colour).
pub(super) fn labelled_line<'a, DB: DrawingBackend>(
    chart: &mut Chart<'a, DB>,
    points: Vec<(f64, f64)>,
    colour: RGBColor,
    width: u32,
    label: &str,
) -> Result<(), DrawError<DB>> {
    chart
        .draw_series(LineSeries::new(points, colour.stroke_width(width)))?
        .label(label)
        .legend(swatch(colour));
    Ok(())
}

/// A straight line between `ends` in `style`, and `text` at `at` in
/// `colour`, anchored at `pos`.
pub(super) fn marked_line<'a, DB: DrawingBackend>(
    chart: &mut Chart<'a, DB>,
    ends: [(f64, f64); 2],
    style: ShapeStyle,
    text: String,
    at: (f64, f64),
    colour: RGBColor,
    pos: Pos,
) -> Result<(), DrawError<DB>> {
    chart.draw_series(std::iter::once(PathElement::new(ends.to_vec(), style)))?;
    chart.draw_series(std::iter::once(Text::new(
        text,
        at,
        TextStyle::from((FAMILY, LABEL_PX).into_font())
            .color(&colour)
            .pos(pos),
    )))?;
    Ok(())
}

/// The legend box at `at`.
pub(super) fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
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

    /// Draws the curve in `colour`: a line and a dot a point for each
    /// segment, with one legend entry.
    pub(super) fn draw<'a, DB, CT>(
        &self,
        chart: &mut ChartContext<'a, DB, CT>,
        colour: RGBColor,
    ) -> Result<(), DrawError<DB>>
    where
        DB: DrawingBackend,
        CT: CoordTranslate<From = (f64, f64)>,
    {
        for (j, seg) in self.segments.iter().enumerate() {
            let series =
                chart.draw_series(LineSeries::new(seg.iter().copied(), colour.stroke_width(2)))?;
            if j == 0 {
                series
                    .label(self.label.as_str())
                    .legend(swatch(colour.stroke_width(2)));
            }
            chart.draw_series(seg.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
        }
        Ok(())
    }
}
