//! A branch over its parameter: `u*`, `z*` and the largest multiplier
//! `|μ|max`, stable parts drawn thick in blue, unstable parts thin in red,
//! each event marked with a labelled diamond; for the SLIP's orbit also the
//! closed-loop multiplier `|A + B K₀|` of the first point's gain, frozen.

use super::chart::{axes, padded, swatch, FAMILY, LABEL_PX};
use super::error::{check_finite, PlotError};
use super::render::{render, DrawError, Figure};
use crate::report::branch::BranchSummary;
use crate::solve::continuation::EventKind;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Size of the branch figure (pixels; SVG user units).
pub const BRANCH_SIZE: (u32, u32) = (900, 1000);
/// The stable part of the branch (`#1F77B4`).
pub const STABLE_COLOR: RGBColor = RGBColor(0x1F, 0x77, 0xB4);
/// The unstable part (`#D62728`).
pub const UNSTABLE_COLOR: RGBColor = RGBColor(0xD6, 0x27, 0x28);
/// The frozen gain's multiplier `|A + B K₀|` (`#9467BD`).
const FROZEN_COLOR: RGBColor = RGBColor(0x94, 0x67, 0xBD);
/// The event markers (`#2CA02C`).
const EVENT_COLOR: RGBColor = RGBColor(0x2C, 0xA0, 0x2C);
/// Points with warnings (spurious, unreachable, stroke exceeded, energy
/// imbalance), ringed (`#FF7F0E`).
pub const FLAGGED_COLOR: RGBColor = RGBColor(0xFF, 0x7F, 0x0E);

/// Draws `branch` to `path` (`.svg` or `.png`, [`BRANCH_SIZE`]): three
/// panels over the parameter, `u*` (deg), `z*` (m) and `|μ|max` with the
/// unit circle's 1 drawn; stable runs of points thick in
/// [`STABLE_COLOR`], unstable runs thin in [`UNSTABLE_COLOR`]; points
/// with warnings ringed in [`FLAGGED_COLOR`]; every event but the end a
/// diamond labelled with its kind.
pub fn plot_branch(branch: &BranchSummary, path: &Path) -> Result<(), PlotError> {
    if branch.points.is_empty() {
        return Err(PlotError::NoSamples {
            path: path.to_owned(),
        });
    }
    for (i, p) in branch.points.iter().enumerate() {
        check_finite(
            path,
            Some(i),
            &[
                ("param", p.param),
                ("z_star", p.info.z_star),
                ("u_star", p.info.u_star),
                ("multiplier", largest(&p.info)),
            ],
        )?;
    }
    render(&BranchFigure { branch }, BRANCH_SIZE, path)
}

fn largest(i: &crate::solve::continuation::PointInfo) -> f64 {
    i.eigenvalues
        .iter()
        .map(|c| c.re.hypot(c.im))
        .fold(0.0, f64::max)
}

/// A tick label to 6 significant digits, trailing zeros dropped.
fn tick(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let decimals = (5 - v.abs().log10().floor() as i32).clamp(0, 12) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

/// The events but the end, one marker for events at the same point, its
/// label their kinds joined.
fn markers(b: &BranchSummary, value: Value) -> Vec<((f64, f64), String)> {
    let mut out: Vec<((f64, f64), String)> = Vec::new();
    for e in b.events.iter().filter(|e| e.kind != EventKind::End) {
        let at = (e.param, value(&e.point));
        let (lo, hi) = b
            .points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                (l.min(p.param), h.max(p.param))
            });
        let span = hi - lo;
        match out
            .iter_mut()
            .find(|(p, _)| (p.0 - at.0).abs() <= 5e-3 * span.max(1e-300))
        {
            Some((_, label)) => {
                label.push_str(", ");
                label.push_str(e.kind.name());
            }
            None => out.push((at, e.kind.name().to_owned())),
        }
    }
    out
}

struct BranchFigure<'a> {
    branch: &'a BranchSummary,
}

type Value = fn(&crate::solve::continuation::PointInfo) -> f64;

impl Figure for BranchFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError<DB>> {
        let b = self.branch;
        let root = super::chart::titled(
            root,
            &format!(
                "Branch of {} in {}",
                if b.model == "seyfarth2003" {
                    "the canonical SLIP (Seyfarth et al. 2003)"
                } else {
                    "the periodic orbit"
                },
                b.param_name
            ),
        )?;
        let areas = root.split_evenly((3, 1));
        let panels: [(&str, &str, Value); 3] = [
            ("touchdown angle u*", "u* (deg)", |i| i.u_star.to_degrees()),
            ("apex height z*", "z* (m)", |i| i.z_star),
            ("largest multiplier of J", "|μ|max (-)", largest),
        ];
        let xs = padded(b.points.iter().map(|p| p.param), 0.03);
        for (k, (area, (caption, desc, value))) in areas.iter().zip(panels).enumerate() {
            let mut ys: Vec<f64> = b.points.iter().map(|p| value(&p.info)).collect();
            if k == 2 {
                ys.push(1.0);
                ys.extend(
                    b.points
                        .iter()
                        .filter_map(|p| p.info.frozen_multiplier.map(f64::abs)),
                );
            }
            let yr = padded(ys, 0.08);
            let mut chart = axes(
                area,
                caption,
                (xs.clone(), yr.clone()),
                [b.param_name, desc],
                [&|v| tick(*v), &|v| format!("{v:.3}")],
            )?;
            if k == 2 {
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(xs.start, 1.0), (xs.end, 1.0)],
                    BLACK.mix(0.5),
                )))?;
            }
            // Runs of equal stability. Where stability changes between two
            // points, both runs end at the event located between them
            // (the change itself), else at the earlier point.
            let mut runs: Vec<(bool, Vec<(f64, f64)>)> = Vec::new();
            for (j, p) in b.points.iter().enumerate() {
                let pt = (p.param, value(&p.info));
                match runs.last_mut() {
                    Some((s, run)) if *s == p.info.stable => run.push(pt),
                    Some((_, run)) => {
                        let prev = &b.points[j - 1];
                        let (lo, hi) = (prev.param.min(p.param), prev.param.max(p.param));
                        let junction = b
                            .events
                            .iter()
                            .find(|e| e.kind != EventKind::End && (lo..=hi).contains(&e.param))
                            .map(|e| (e.param, value(&e.point)));
                        let start = match junction {
                            Some(at) => {
                                run.push(at);
                                at
                            }
                            None => run[run.len() - 1],
                        };
                        runs.push((p.info.stable, vec![start, pt]));
                    }
                    None => runs.push((p.info.stable, vec![pt])),
                }
            }
            let (mut stable_labelled, mut unstable_labelled) = (false, false);
            for (stable, run) in runs {
                let (colour, width) = if stable {
                    (STABLE_COLOR, 3)
                } else {
                    (UNSTABLE_COLOR, 1)
                };
                let series = chart.draw_series(LineSeries::new(run, colour.stroke_width(width)))?;
                let labelled = if stable {
                    &mut stable_labelled
                } else {
                    &mut unstable_labelled
                };
                if !*labelled {
                    *labelled = true;
                    series
                        .label(if stable { "stable" } else { "unstable" })
                        .legend(swatch(colour.stroke_width(width)));
                }
            }
            let frozen: Vec<(f64, f64)> = b
                .points
                .iter()
                .filter_map(|p| p.info.frozen_multiplier.map(|m| (p.param, m.abs())))
                .collect();
            if k == 2 && !frozen.is_empty() {
                chart
                    .draw_series(LineSeries::new(frozen, FROZEN_COLOR.stroke_width(2)))?
                    .label("|A + B K₀|, first gain frozen")
                    .legend(swatch(FROZEN_COLOR.stroke_width(2)));
            }
            let flagged: Vec<(f64, f64)> = b
                .points
                .iter()
                .filter(|p| !p.info.warnings.is_empty())
                .map(|p| (p.param, value(&p.info)))
                .collect();
            if !flagged.is_empty() {
                chart
                    .draw_series(
                        flagged
                            .into_iter()
                            .map(|at| Circle::new(at, 4, FLAGGED_COLOR.stroke_width(1))),
                    )?
                    .label("flagged (warnings)")
                    .legend(|(x, y)| Circle::new((x + 10, y), 4, FLAGGED_COLOR.stroke_width(1)));
            }
            for (j, (at, label)) in markers(b, value).into_iter().enumerate() {
                // Neighbouring labels staggered in height.
                let dy = [-16, 2, 20][j % 3];
                chart.draw_series(std::iter::once(
                    EmptyElement::at(at)
                        + Polygon::new(
                            vec![(0, -6), (6, 0), (0, 6), (-6, 0)],
                            EVENT_COLOR.filled(),
                        )
                        + Text::new(
                            label,
                            (8, dy),
                            TextStyle::from((FAMILY, LABEL_PX).into_font()).color(&EVENT_COLOR),
                        ),
                ))?;
            }
            super::chart::legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        }
        Ok(())
    }
}
