//! The design sweep like the paper's Fig. 5 (a, b): the `F_hi` a periodic
//! vertical hop needs against the stiffness, one curve per mass, and the
//! TWR against the apex height, one curve per stiffness.

use super::chart::{axes, legend, padded, titled, Curve, TickFormat};
use super::error::{check_finite, PlotError};
use super::render::{render, DrawError, Figure};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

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
            check_finite(path, None, &[("f_hi", need.f_hi), ("twr", need.twr)])?;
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
        // One curve over the abscissae `xs`, its value at x from `y`.
        let curve = |label: String, xs: &[f64], y: &dyn Fn(f64) -> Option<f64>| {
            Curve::new(label, xs.iter().map(|&x| (x, y(x))))
        };
        let s = self.spec;
        let a = s.masses.iter().map(|&m| {
            let f_hi = |k| value(Panel::A, k, m, s.height_a, false);
            curve(format!("m = {m} kg"), &s.stiffness, &f_hi)
        });
        let b = s.stiffness.iter().map(|&k| {
            let twr = |h| value(Panel::B, k, s.mass_b, h, true);
            curve(format!("k = {k} N/m"), &s.heights, &twr)
        });
        (a.collect(), b.collect())
    }
}

impl Figure for DesignFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError<DB>> {
        let h = self.hopper;
        let title = format!(
            "Vertical hopping, bang-bang thrust: d = {} N·s/m, l0 = {} m, F_lo = {} N",
            h.d, h.l0, h.f_lo
        );
        let root = titled(root, &title)?;
        let areas = root.split_evenly((1, 2));
        let (a, b) = self.curves();
        let s = self.spec;
        design_panel(
            &areas[0],
            &format!("(a) F_hi for a periodic {} m apex", s.height_a),
            ["stiffness k (N/m)", "F_hi (N)"],
            &a,
            [&|v| format!("{v:.0}"), &|v| format!("{v:.1}")],
        )?;
        design_panel(
            &areas[1],
            &format!("(b) TWR needed, m = {} kg", s.mass_b),
            ["apex height h (m)", "TWR = F_hi/(m g)"],
            &b,
            [&|v| format!("{v:.2}"), &|v| format!("{v:.2}")],
        )
    }
}

/// One panel: `curves` over axes described by `desc` (x, y) with ticks
/// labelled by `formats`, each curve in the next of [`CURVE_COLORS`].
fn design_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    desc: [&str; 2],
    curves: &[Curve],
    formats: [TickFormat; 2],
) -> Result<(), DrawError<DB>> {
    let all = || curves.iter().flat_map(|c| c.segments.iter().flatten());
    let xs = padded(all().map(|p| p.0), 0.04);
    // Headroom above the curves for the legend.
    let ys = padded(all().map(|p| p.1), 0.08);
    let ys = ys.start..(ys.end + 0.3 * (ys.end - ys.start));
    let mut chart = axes(area, caption, (xs, ys), desc, formats)?;
    for (i, curve) in curves.iter().enumerate() {
        curve.draw(&mut chart, CURVE_COLORS[i % CURVE_COLORS.len()])?;
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)
}
