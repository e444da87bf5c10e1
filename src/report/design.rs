//! What `slipsearch design` prints: the sweep of the paper's Fig. 5 (a, b)
//! as two text tables or as one JSON object, and one periodic vertical hop
//! (`slipsearch design thrust`).

use super::cell::cell;
use crate::analysis::design::{
    Hop, Panel, PointSummary, SweepPoint, SweepSpec, ThrustNeed, VerticalHop,
};
use serde::Serialize;

/// What every point of a sweep shares (`k` and `m` vary over the sweep).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct SweepModel {
    /// Gravity (m/s²).
    pub g: f64,
    /// Leg damping (N·s/m).
    pub d: f64,
    /// Leg length (m).
    pub l0: f64,
    /// Thrust while descending `F_lo` (N).
    pub f_lo: f64,
}

/// A sweep as `slipsearch design --json` prints it: the shared model, the
/// request and every point.
#[derive(Clone, Debug, Serialize)]
pub struct SweepSummary<'a> {
    /// What every point shares.
    pub model: SweepModel,
    /// What was swept.
    pub spec: &'a SweepSpec,
    /// Every point, in the order of [`crate::analysis::design::sweep`].
    pub points: Vec<PointSummary>,
}

impl<'a> SweepSummary<'a> {
    /// The summary of `points`, swept by `spec` over `hopper`, the stroke
    /// checked against `s_max` (m).
    pub fn new(
        hopper: &VerticalHop,
        spec: &'a SweepSpec,
        points: &[SweepPoint],
        s_max: f64,
    ) -> SweepSummary<'a> {
        SweepSummary {
            model: SweepModel {
                g: hopper.g,
                d: hopper.d,
                l0: hopper.l0,
                f_lo: hopper.f_lo,
            },
            spec,
            points: points
                .iter()
                .map(|pt| PointSummary::new(pt, s_max))
                .collect(),
        }
    }
}

/// The sweep as two text tables, one per panel (`-` for an infeasible
/// point), and a line counting the points whose largest compression exceeds
/// the stroke limit `s_max` (m).
pub fn sweep_text(
    hopper: &VerticalHop,
    spec: &SweepSpec,
    points: &[SweepPoint],
    s_max: f64,
) -> String {
    let find = |panel: Panel, k: f64, m: f64, h: f64| {
        points
            .iter()
            .find(|p| p.panel == panel && p.k == k && p.m == m && p.h == h)
            .and_then(|p| p.outcome.as_ref().ok())
            .map(|(need, _)| need)
    };
    let mut out = format!(
        "vertical hopping design (docs/model.md §10): g = {} m/s², d = {} N·s/m, l0 = {} m, F_lo = {} N\n",
        hopper.g, hopper.d, hopper.l0, hopper.f_lo
    );
    out += &panel(
        &format!(
            "(a) smallest F_hi (N) for a periodic {} m apex",
            spec.height_a
        ),
        "k (N/m)",
        &spec.masses,
        |m| format!("m = {m} kg"),
        &spec.stiffness,
        |k, m| find(Panel::A, k, m, spec.height_a).map(|n| n.f_hi),
    );
    out += &panel(
        &format!("(b) TWR = F_hi/(m g) at m = {} kg", spec.mass_b),
        "h (m)",
        &spec.stiffness,
        |k| format!("k = {k}"),
        &spec.heights,
        |h, k| find(Panel::B, k, spec.mass_b, h).map(|n| n.twr),
    );
    let beyond = points
        .iter()
        .filter(|pt| matches!(&pt.outcome, Ok((_, hop)) if hop.max_compression > s_max))
        .count();
    out += &format!(
        "{beyond} of {} points compress the leg beyond the stroke limit s_max = {} m \
         (stroke_ok in the CSV)\n",
        points.len(),
        s_max
    );
    out
}

/// One panel as a text table: `title`, then a header row of `corner` and
/// the `columns` labelled by `label`, then one line per row value with
/// `value(row, column)` in each column (`-` for none).
fn panel(
    title: &str,
    corner: &str,
    columns: &[f64],
    label: impl Fn(f64) -> String,
    rows: &[f64],
    value: impl Fn(f64, f64) -> Option<f64>,
) -> String {
    let mut out = format!("{title}\n  {corner:>10}");
    for &c in columns {
        out += &format!("  {:>10}", label(c));
    }
    out += "\n";
    for &r in rows {
        out += &format!("  {r:>10}");
        for &c in columns {
            out += &format!("  {:>10}", cell(value(r, c)));
        }
        out += "\n";
    }
    out
}

/// The warning about the infeasible points of a sweep (how many, and the
/// reasons of the first five), one line each, or `None` when every point is
/// feasible.
pub fn infeasible_warning(points: &[SweepPoint]) -> Option<String> {
    let failed: Vec<_> = points.iter().filter(|p| p.outcome.is_err()).collect();
    if failed.is_empty() {
        return None;
    }
    let mut out = format!(
        "warning: {} of {} points are infeasible:\n",
        failed.len(),
        points.len()
    );
    for p in failed.iter().take(5) {
        if let Err(e) = &p.outcome {
            out += &format!("  k = {} N/m, m = {} kg, h = {} m: {e}\n", p.k, p.m, p.h);
        }
    }
    Some(out)
}

/// One periodic vertical hop of `hopper` to the apex `h` (m) at the thrust
/// `need`: the thrust, the phase times, the compression (flagged beyond the
/// stroke limit `s_max`, m) and the energy balance.
pub fn hop_text(hopper: &VerticalHop, h: f64, need: &ThrustNeed, hop: &Hop, s_max: f64) -> String {
    format!(
        "periodic vertical hop to h = {h} m: m = {} kg, k = {} N/m, d = {} N·s/m, F_lo = {} N\n\
         \x20 F_hi = {:.6} N   TWR = F_hi/(m g) = {:.6}\n\
         \x20 stance {:.4} s (compression {:.4} s, extension {:.4} s), flight {:.4} s\n\
         \x20 max compression {:.4} m{}, compression at liftoff {:.4} m\n\
         \x20 thrust work {:.4} J = damper {:.4} J + leg spring {:.4} J\n",
        hopper.m,
        hopper.k,
        hopper.d,
        hopper.f_lo,
        need.f_hi,
        need.twr,
        hop.t_stance(),
        hop.t_compression,
        hop.t_extension,
        hop.t_descent + hop.t_ascent,
        hop.max_compression,
        if hop.max_compression > s_max {
            format!(" (beyond the stroke limit s_max = {s_max} m)")
        } else {
            String::new()
        },
        hop.s_lo,
        hop.thrust_work,
        hop.damper_loss,
        hop.spring_loss,
    )
}
