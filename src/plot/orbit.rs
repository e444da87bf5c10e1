//! One hop in the style of the paper's Fig. 4: the path in the x–z plane
//! with the leg at touchdown and liftoff, the leg angle, the thrust and the
//! ground force over one apex-to-apex step.

use super::chart::{
    chart_with, labelled_line, legend, nonempty, padded, thrust_limits, Chart, CAPTION_PX, FAMILY,
    FX_COLOR, FZ_COLOR, LABEL_PX, LIMIT_COLOR, PANEL_MARGIN, PATH_COLOR, THETA_COLOR, THRUST_COLOR,
    TITLE_PX, X_LABEL_AREA, Y_LABEL_AREA,
};
use super::error::PlotError;
use super::render::{render, DrawError, Figure};
use crate::model::map::StepReport;
use crate::model::trajectory::Sample;
use crate::params::Params;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::ops::Range;
use std::path::Path;

/// Size of the orbit figure (pixels; SVG user units).
pub const ORBIT_SIZE: (u32, u32) = (1200, 900);
const TD_COLOR: RGBColor = RGBColor(0xD6, 0x27, 0x28);
const LO_COLOR: RGBColor = RGBColor(0x2C, 0xA0, 0x2C);
const PHASE_COLOR: RGBColor = RGBColor(0xBE, 0xBE, 0xBE);
/// Approximate height of a panel caption (px), for the equal-scale axes.
const CAPTION_H: u32 = 30;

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

struct OrbitFigure<'a> {
    report: &'a StepReport,
    samples: &'a [Sample],
    params: &'a Params,
}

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

fn time_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    caption: &str,
    y_desc: &str,
    times: &Range<f64>,
    y: &Range<f64>,
) -> Result<Chart<'a, DB>, DrawError<DB>> {
    chart_with(area, caption, "time from apex (s)", y_desc, times, y)
}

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
