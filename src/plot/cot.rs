//! The cost of transport against the TWR like the paper's Fig. 5 (c):
//! hopping and flying on a logarithmic axis, with the TWR where flying is
//! infeasible shaded.

use super::chart::{axes, legend, min_max, padded, Curve};
use super::error::{check_finite, PlotError};
use super::render::{render, DrawError, Figure};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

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
        check_finite(path, None, &[("twr", p.twr)])?;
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
        let (lo, hi) = min_max(
            [&hop, &fly]
                .iter()
                .flat_map(|c| c.segments.iter().flatten().map(|p| p.1)),
        );
        let (lo, hi) = if lo.is_finite() {
            (lo / 1.6, hi * 2.5)
        } else {
            (0.01, 10.0)
        };
        let caption = format!(
            "Cost of transport: {} m/s for {} s at {} m, hopping (F_min = 0) vs flying",
            r.v_d, r.duration, r.h_d
        );
        let mut chart = axes(
            root,
            &caption,
            (xs.clone(), (lo..hi).log_scale()),
            [
                "thrust-to-weight ratio TWR = F_max/(m g)",
                "COT = ∫|F| dt / (L m g)",
            ],
            [&|v| format!("{v:.1}"), &|v| format!("{v:.2}")],
        )?;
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
        hop.draw(&mut chart, HOP_COLOR)?;
        fly.draw(&mut chart, FLY_COLOR)?;
        legend(&mut chart, SeriesLabelPosition::UpperRight)
    }
}
