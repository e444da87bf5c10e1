//! A closed-loop run in the style of the paper's Fig. 4: leg angle,
//! thrust, velocity, height, ground force and the path over the ground,
//! with pushes shaded and steps marked.

use super::chart::{
    axes, labelled_line, legend, marked_line, nonempty, padded, titled, Chart, TimeAxis,
    LIMIT_COLOR, PATH_COLOR, THETA_COLOR,
};
use super::error::{check_finite, PlotError};
use super::render::{render, DrawError, Figure};
use crate::params::Params;
use crate::sim::ApexRecord;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::ops::Range;
use std::path::Path;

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
        check_finite(path, Some(i), &values)?;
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
    fn marks<'a, DB: DrawingBackend>(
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
            marked_line(
                chart,
                [(t, y.start), (t, y.end)],
                STEP_COLOR.stroke_width(1),
                format!(" step {rise:+.2} m"),
                (t, y.end),
                STEP_COLOR,
                Pos::new(HPos::Left, VPos::Top),
            )?;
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
        let root = titled(root, &title)?;
        let areas = root.split_evenly((3, 2));
        let t_end = s.last().map_or(1.0, |x| x.plant.t);
        let time = TimeAxis {
            desc: "time (s)",
            range: nonempty(0.0, t_end),
        };
        let lateral = self.lateral();
        let line = |f: &dyn Fn(&crate::sim::TickSample) -> f64| -> Vec<(f64, f64)> {
            s.iter().map(|x| (x.plant.t, f(x))).collect()
        };
        let marks = |chart: &mut Chart<'_, DB>, y: &Range<f64>| self.marks(chart, y);

        // (a) leg angle.
        let cmd = line(&|x| x.command.leg[0].to_degrees());
        let real = line(&|x| x.plant.leg[0].to_degrees());
        let lat = line(&|x| x.plant.leg[1].to_degrees());
        let mut all: Vec<f64> = cmd.iter().chain(&real).map(|p| p.1).collect();
        if lateral {
            all.extend(lat.iter().map(|p| p.1));
        }
        let yr = padded(all, 0.08);
        let mut chart = time.chart(&areas[0], "(a) leg angle", "theta (deg)", &yr)?;
        marks(&mut chart, &yr)?;
        labelled_line(&mut chart, cmd, LIMIT_COLOR, 1, "commanded theta_x")?;
        labelled_line(&mut chart, real, THETA_COLOR, 2, "leg theta_x")?;
        if lateral {
            labelled_line(&mut chart, lat, LATERAL_COLOR, 2, "leg theta_y")?;
        }
        legend(&mut chart, SeriesLabelPosition::LowerRight)?;

        // (b) thrust with its limits.
        let thrust = line(&|x| x.command.thrust);
        let limits = (self.params.f_min, self.params.f_max);
        let label = "thrust command F_t";
        time.thrust(&areas[1], "(b) thrust", thrust, label, limits, marks)?;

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
        let mut chart = time.chart(&areas[2], "(c) velocity", "velocity (m/s)", &yr)?;
        marks(&mut chart, &yr)?;
        labelled_line(&mut chart, tx, TARGET_COLOR, 1, "target")?;
        // A dot at each apex for the velocity `v` of it (m/s).
        let apexes = |chart: &mut Chart<'_, DB>, v: fn(&ApexRecord) -> f64, colour: RGBColor| {
            let dots = r.apexes.iter().map(|a| (a.t, v(a)));
            chart
                .draw_series(dots.map(|p| Circle::new(p, 4, colour.filled())))
                .map(|_| ())
        };
        labelled_line(&mut chart, vx, PATH_COLOR, 2, "xd")?;
        apexes(&mut chart, |a| a.vx, PATH_COLOR)?;
        if lateral {
            chart.draw_series(LineSeries::new(ty, TARGET_COLOR.stroke_width(1)))?;
            labelled_line(&mut chart, vy, LATERAL_COLOR, 2, "yd")?;
            apexes(&mut chart, |a| a.vy, LATERAL_COLOR)?;
        }
        legend(&mut chart, SeriesLabelPosition::LowerRight)?;

        // (d) height, target apex and ground.
        let z = line(&|x| x.plant.position[2]);
        let ground = line(&|x| x.plant.ground);
        let h_d = self.scenario.target.h_d;
        let yr = padded(z.iter().chain(&ground).map(|p| p.1).chain([h_d]), 0.05);
        let mut chart = time.chart(&areas[3], "(d) height", "z (m)", &yr)?;
        marks(&mut chart, &yr)?;
        let (t0, t1) = (time.range.start, time.range.end);
        let target = vec![(t0, h_d), (t1, h_d)];
        labelled_line(&mut chart, target, TARGET_COLOR, 1, "target apex h_d")?;
        labelled_line(&mut chart, ground, STEP_COLOR, 2, "ground under the mass")?;
        labelled_line(&mut chart, z, PATH_COLOR, 2, "z")?;
        legend(&mut chart, SeriesLabelPosition::LowerRight)?;

        // (e) ground force.
        let fz = line(&|x| x.plant.ground_force[2]);
        let fx = line(&|x| x.plant.ground_force[0]);
        time.ground_force(&areas[4], "(e) ground force", [fz, fx], marks)?;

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
        let mut chart = axes(
            &areas[5],
            "(f) path",
            (xr, yr),
            ["x (m)", "z (m)"],
            [&|v| format!("{v:.2}"), &|v| format!("{v:.1}")],
        )?;
        labelled_line(&mut chart, profile, STEP_COLOR, 2, "ground")?;
        labelled_line(&mut chart, path, PATH_COLOR, 2, "mass")?;
        legend(&mut chart, SeriesLabelPosition::LowerRight)?;
        Ok(())
    }
}
