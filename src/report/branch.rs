//! What `slipsearch continue` prints: the points of a branch, its events
//! and why it stopped, as text, JSON and CSV rows.

use crate::integrate::Method;
use crate::solve::continuation::tracker::short;
use crate::solve::continuation::{Continuation, Event, PointInfo, Stop};
use crate::solve::s2s::JacobianMethod;
use serde::Serialize;
use std::fmt::Write;

/// One point as the JSON and the CSV give it.
#[derive(Clone, Debug, Serialize)]
pub struct BranchPoint {
    /// The parameter `λ`.
    pub param: f64,
    /// The solution.
    #[serde(flatten)]
    pub info: PointInfo,
}

/// A branch as `slipsearch continue --json` prints it.
#[derive(Clone, Debug, Serialize)]
pub struct BranchSummary {
    /// The model: `"slip"` or `"seyfarth2003"`.
    pub model: &'static str,
    /// The parameter continued in.
    pub param_name: &'static str,
    /// How the Jacobians, multipliers and test functions were computed.
    pub jacobian: JacobianMethod,
    /// The integrator's pair.
    pub method: Method,
    /// Points of an exact branch whose exact step failed (its integration;
    /// the map's did not), computed by central differences instead (each
    /// point's `jacobian` says which).
    pub fd_fallback_points: usize,
    /// The points, in order along the branch.
    pub points: Vec<BranchPoint>,
    /// The events, in order, the last the end.
    pub events: Vec<Event>,
    /// Why the branch ended.
    pub stop: Stop,
    /// The same, as a sentence.
    pub stop_text: String,
    /// Where the branch first carries each kind of warning, in order along
    /// the branch.
    pub flagged: Vec<Flagged>,
    /// The same, as a sentence (none when no point is flagged).
    pub flagged_text: Option<String>,
}

/// The first point of a branch that carries a kind of warning.
#[derive(Clone, Debug, Serialize)]
pub struct Flagged {
    /// The warning's kind (`"spurious"`, `"stroke_exceeded"`, …).
    pub kind: &'static str,
    /// The parameter there.
    pub param: f64,
    /// The point's index.
    pub point: usize,
    /// The parameter of the point before it, still clear of the kind
    /// (none when the branch starts flagged): the kind begins between.
    pub clear: Option<f64>,
}

/// The first point with each kind of warning, in order along the branch.
fn first_flags(points: &[BranchPoint]) -> Vec<Flagged> {
    let mut out: Vec<Flagged> = Vec::new();
    for (i, p) in points.iter().enumerate() {
        for w in &p.info.warnings {
            if !out.iter().any(|f| f.kind == w.kind()) {
                out.push(Flagged {
                    kind: w.kind(),
                    param: p.param,
                    point: i,
                    clear: i.checked_sub(1).map(|j| points[j].param),
                });
            }
        }
    }
    out
}

/// `"the branch enters flagged territory at k = 1013.5 (stroke_exceeded;
/// clear at 1080.2); spurious first at k = 2210.3 (clear at 2100)"`.
fn flagged_text(param_name: &str, flags: &[Flagged]) -> Option<String> {
    let (first, rest) = flags.split_first()?;
    let clear = |f: &Flagged| match f.clear {
        Some(c) => format!(" (clear at {})", short(c)),
        None => " (the first point)".to_owned(),
    };
    let mut s = format!(
        "the branch enters flagged territory at {param_name} = {}: {}{}",
        short(first.param),
        first.kind,
        clear(first)
    );
    for f in rest {
        let _ = write!(
            s,
            "; {} first at {param_name} = {}{}",
            f.kind,
            short(f.param),
            clear(f)
        );
    }
    s.push_str("; flagged points are kept and marked");
    Some(s)
}

impl BranchSummary {
    /// The summary of `branch` of `model` in `param_name`, integrated
    /// with `method`, its Jacobians by `jacobian`.
    pub fn new(
        model: &'static str,
        param_name: &'static str,
        jacobian: JacobianMethod,
        method: Method,
        branch: &Continuation,
    ) -> Self {
        let points: Vec<BranchPoint> = branch
            .points
            .iter()
            .map(|p| BranchPoint {
                param: p.lambda(),
                info: p.info.clone(),
            })
            .collect();
        let flagged = first_flags(&points);
        let fd_fallback_points = points
            .iter()
            .filter(|p| p.info.jacobian != jacobian)
            .count();
        BranchSummary {
            model,
            param_name,
            jacobian,
            method,
            fd_fallback_points,
            flagged_text: flagged_text(param_name, &flagged),
            flagged,
            points,
            events: branch.events.clone(),
            stop: branch.stop.clone(),
            stop_text: branch.stop.to_string(),
        }
    }

    /// The CSV header.
    pub fn csv_header(&self) -> Vec<String> {
        let mut h = vec![self.param_name.to_owned()];
        for c in [
            "z_star",
            "u_star",
            "A",
            "B",
            "K",
            "mu1_re",
            "mu1_im",
            "mu2_re",
            "mu2_im",
            "stable",
            "max_compression",
            "saturated_descent",
            "saturated_ascent",
            "frozen_multiplier",
            "warnings",
            "jacobian",
        ] {
            h.push(c.to_owned());
        }
        h
    }

    /// The CSV rows, one a point (empty fields where a quantity does not
    /// apply).
    pub fn csv_rows(&self) -> Vec<Vec<String>> {
        use crate::io::csv::{num, opt};
        self.points
            .iter()
            .map(|p| {
                let i = &p.info;
                let mu = |k: usize| i.eigenvalues.get(k);
                vec![
                    num(p.param),
                    num(i.z_star),
                    num(i.u_star),
                    opt(i.a),
                    opt(i.b),
                    opt(i.k),
                    opt(mu(0).map(|c| c.re)),
                    opt(mu(0).map(|c| c.im)),
                    opt(mu(1).map(|c| c.re)),
                    opt(mu(1).map(|c| c.im)),
                    i.stable.to_string(),
                    opt(i.max_compression),
                    opt(i.saturated.map(|s| s[0])),
                    opt(i.saturated.map(|s| s[1])),
                    opt(i.frozen_multiplier),
                    warning_kinds(i, ";"),
                    i.jacobian.name().to_owned(),
                ]
            })
            .collect()
    }

    /// The readable summary: the table of points, the events, the stop.
    pub fn text(&self) -> String {
        let mut s = String::new();
        let model = if self.model == "seyfarth2003" {
            "the canonical SLIP (Seyfarth, Geyer & Herr 2003)"
        } else {
            "the SLIP's periodic orbit"
        };
        let _ = writeln!(
            s,
            "branch of {model} in {}: {} points (jacobian {}{})",
            self.param_name,
            self.points.len(),
            self.jacobian,
            if self.fd_fallback_points > 0 {
                format!(
                    "; fd at {} points, where the exact step's integration failed",
                    self.fd_fallback_points
                )
            } else {
                String::new()
            }
        );
        let _ = writeln!(
            s,
            "{:>14} {:>10} {:>10} {:>9} {:>9} {:>9}  stable  flags",
            self.param_name, "z* m", "u* rad", "A", "K", "|mu|max"
        );
        let cell = |x: Option<f64>| x.map_or_else(|| "-".to_owned(), |v| format!("{v:.4}"));
        for p in &self.points {
            let i = &p.info;
            let mu = i
                .eigenvalues
                .iter()
                .map(|c| c.re.hypot(c.im))
                .fold(0.0, f64::max);
            let row = format!(
                "{:>14} {:>10.6} {:>10.6} {:>9} {:>9} {:>9.4}  {:<6}  {}",
                short(p.param),
                i.z_star,
                i.u_star,
                cell(i.a),
                cell(i.k),
                mu,
                if i.stable { "yes" } else { "no" },
                warning_kinds(i, ",")
            );
            let _ = writeln!(s, "{}", row.trim_end());
        }
        let _ = writeln!(s, "events:");
        for e in &self.events {
            let located = if e.located {
                String::new()
            } else {
                format!(" (bracket {:.1e} only)", e.bracket)
            };
            let _ = writeln!(
                s,
                "  {:<22} at {} = {}: z* = {:.6} m, u* = {:.6} rad{located}",
                e.kind.name(),
                self.param_name,
                short(e.param),
                e.point.z_star,
                e.point.u_star
            );
        }
        let _ = writeln!(s, "stop: {}", self.stop_text);
        if let Some(flags) = &self.flagged_text {
            let _ = writeln!(s, "flags: {flags}");
        }
        s
    }
}

/// The kinds of a point's warnings joined by `sep` (empty for none).
fn warning_kinds(i: &PointInfo, sep: &str) -> String {
    i.warnings
        .iter()
        .map(|w| w.kind())
        .collect::<Vec<_>>()
        .join(sep)
}
