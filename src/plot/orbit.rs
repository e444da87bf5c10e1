//! One hop in the style of the paper's Fig. 4: the path in the x–z plane
//! with the leg at touchdown and liftoff, the leg angle, the thrust and the
//! ground force over one apex-to-apex step.

use super::chart::{
    axes, labelled_line, legend, marked_line, nonempty, padded, swatch, titled, Chart, TimeAxis,
    LIMIT_COLOR, PANEL_MARGIN, PATH_COLOR, THETA_COLOR, X_LABEL_AREA, Y_LABEL_AREA,
};
use super::error::{check_finite, PlotError};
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
    check_finite(
        path,
        None,
        &[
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
        ],
    )?;
    for (i, s) in samples.iter().enumerate() {
        check_finite(
            path,
            Some(i),
            &[
                ("t", s.t),
                ("x", s.x),
                ("z", s.z),
                ("theta", s.theta),
                ("thrust", s.thrust),
                ("ground_force[0]", s.ground_force[0]),
                ("ground_force[1]", s.ground_force[1]),
            ],
        )?;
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
        let r = self.report;
        let title = format!(
            "One hop: apex to apex, u = {:.2} deg, foot at x = {:.3} m",
            r.theta_td.to_degrees(),
            r.foot_x
        );
        let root = titled(root, &title)?;
        let areas = root.split_evenly((2, 2));
        self.draw_path(&areas[0])?;
        let t_td = r.t_descent;
        let t_lo = r.t_descent + r.t_stance;
        let t_end =
            (r.t_descent + r.t_stance + r.t_ascent).max(self.samples.last().map_or(0.0, |s| s.t));
        let time = TimeAxis {
            desc: "time from apex (s)",
            range: 0.0..nonempty(0.0, t_end).end,
        };
        let s = self.samples;
        let marks = |chart: &mut Chart<'_, DB>, y: &Range<f64>| phase_marks(chart, t_td, t_lo, y);

        // (b) leg angle.
        let theta: Vec<(f64, f64)> = s.iter().map(|s| (s.t, s.theta.to_degrees())).collect();
        let yr = padded(theta.iter().map(|p| p.1), 0.08);
        let mut chart = time.chart(&areas[1], "(b) leg angle", "theta (deg)", &yr)?;
        marks(&mut chart, &yr)?;
        labelled_line(&mut chart, theta, THETA_COLOR, 2, "leg angle theta")?;
        legend(&mut chart, SeriesLabelPosition::LowerRight)?;

        // (c) thrust with its limits.
        let thrust = s.iter().map(|s| (s.t, s.thrust)).collect();
        let limits = (self.params.f_min, self.params.f_max);
        time.thrust(&areas[2], "(c) thrust", thrust, "thrust F_t", limits, marks)?;

        // (d) ground force.
        let fz = s.iter().map(|s| (s.t, s.ground_force[1])).collect();
        let fx = s.iter().map(|s| (s.t, s.ground_force[0])).collect();
        time.ground_force(&areas[3], "(d) ground force", [fz, fx], marks)
    }
}

/// Vertical lines at touchdown `t_td` and liftoff `t_lo` (s) across `y`,
/// labelled.
fn phase_marks<'a, DB: DrawingBackend>(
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
        marked_line(
            chart,
            [(t, y.start), (t, y.end)],
            PHASE_COLOR.stroke_width(2),
            name.to_string(),
            (t, y.end),
            LIMIT_COLOR,
            Pos::new(h, VPos::Top),
        )?;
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

        let mut chart = axes(
            area,
            "(a) path of the mass, x-z plane",
            (xs.clone(), zs),
            ["x from apex (m)", "z (m)"],
            [&|v| format!("{v:.2}"), &|v| format!("{v:.2}")],
        )?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(xs.start, 0.0), (xs.end, 0.0)],
                BLACK.stroke_width(2),
            )))?
            .label("ground")
            .legend(swatch(BLACK));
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
                .legend(swatch(colour));
        }
        chart.draw_series(std::iter::once(Circle::new(foot, 4, BLACK.filled())))?;
        let mass = self.samples.iter().map(|s| (s.x, s.z)).collect();
        labelled_line(&mut chart, mass, PATH_COLOR, 2, "mass")?;
        legend(&mut chart, SeriesLabelPosition::LowerLeft)
    }
}
