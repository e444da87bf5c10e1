//! The sweep of the paper's Fig. 5 (a, b): the periodic thrust of the
//! vertical hop ([`VerticalHop::thrust_for_apex`]) over stiffness and mass
//! at one apex (a), and over stiffness and apex height at one mass (b); as
//! CSV and as JSON.

use super::vertical_hop::{check, DesignError, Hop, ThrustNeed, VerticalHop};
use crate::io::csv::{line, num, opt};
use crate::io::{CsvFile, WriteError};
use serde::Serialize;
use std::path::Path;

/// The panel of the paper's Fig. 5 a sweep point belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Panel {
    /// (a): `F_hi` for a fixed apex, over stiffness and mass.
    A,
    /// (b): TWR over stiffness and apex height, for a fixed mass.
    B,
}

impl Panel {
    /// `a` or `b`, as in the CSV.
    pub fn name(self) -> &'static str {
        match self {
            Panel::A => "a",
            Panel::B => "b",
        }
    }
}

/// What to sweep: the defaults ([`SweepSpec::paper`]) are those of the
/// paper's Fig. 5 (a, b).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepSpec {
    /// Leg stiffnesses `k` of both panels (N/m), each > 0.
    pub stiffness: Vec<f64>,
    /// Masses of panel (a) (kg), each > 0.
    pub masses: Vec<f64>,
    /// Apex height of panel (a) (m), above `l0`.
    pub height_a: f64,
    /// Apex heights of panel (b) (m), each above `l0`.
    pub heights: Vec<f64>,
    /// Mass of panel (b) (kg), > 0.
    pub mass_b: f64,
}

impl SweepSpec {
    /// Fig. 5: `k` = 2e3, 4e3, … 1e4 N/m; (a) masses 1–5 kg at a 1.3 m
    /// apex; (b) apex heights 0.5–2.0 m in steps of 0.1 m at 2.5 kg.
    pub fn paper() -> SweepSpec {
        SweepSpec {
            stiffness: vec![2e3, 4e3, 6e3, 8e3, 1e4],
            masses: vec![1.0, 2.0, 3.0, 4.0, 5.0],
            height_a: 1.3,
            heights: (0..=15).map(|i| (5 + i) as f64 / 10.0).collect(),
            mass_b: 2.5,
        }
    }

    /// Checks every value (finite, positive, apexes above `l0`), naming the
    /// first bad one.
    pub fn validate(&self, l0: f64) -> Result<(), DesignError> {
        for &k in &self.stiffness {
            check("stiffness", k, k > 0.0, "every stiffness must be > 0 N/m")?;
        }
        for &m in &self.masses {
            check("masses", m, m > 0.0, "every mass must be > 0 kg")?;
        }
        check(
            "mass",
            self.mass_b,
            self.mass_b > 0.0,
            "the mass must be > 0 kg",
        )?;
        for (name, h) in std::iter::once(("height", self.height_a))
            .chain(self.heights.iter().map(|&h| ("heights", h)))
        {
            check(
                name,
                h,
                h > l0,
                &format!("every apex must be above the touchdown height l0 = {l0:?} m"),
            )?;
        }
        Ok(())
    }
}

/// One point of the sweep: the request and what it needs.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    /// Which panel.
    pub panel: Panel,
    /// Stiffness (N/m).
    pub k: f64,
    /// Mass (kg).
    pub m: f64,
    /// Apex height (m).
    pub h: f64,
    /// The thrust and the periodic hop at it, or why there is none.
    pub outcome: Result<(ThrustNeed, Hop), DesignError>,
}

/// Solves every point of `spec` for the hopper `base` (its `g`, `d`, `l0`
/// and `F_lo`; `k` and `m` come from the sweep): panel (a) first, stiffness
/// by stiffness and mass by mass, then panel (b) stiffness by stiffness and
/// height by height. Infeasible points are kept, with their reason.
pub fn sweep(base: &VerticalHop, spec: &SweepSpec) -> Result<Vec<SweepPoint>, DesignError> {
    base.validate()?;
    spec.validate(base.l0)?;
    let solve = |panel, k, m, h| {
        let hopper = VerticalHop { k, m, ..*base };
        let outcome = hopper
            .thrust_for_apex(h)
            .and_then(|need| hopper.hop(h, need.f_hi).map(|hop| (need, hop)));
        SweepPoint {
            panel,
            k,
            m,
            h,
            outcome,
        }
    };
    let mut points = Vec::new();
    for &k in &spec.stiffness {
        for &m in &spec.masses {
            points.push(solve(Panel::A, k, m, spec.height_a));
        }
    }
    for &k in &spec.stiffness {
        for &h in &spec.heights {
            points.push(solve(Panel::B, k, spec.mass_b, h));
        }
    }
    Ok(points)
}

/// The CSV header of a sweep.
pub const CSV_HEADER: &str = "panel,k,m,h,f_hi,twr,max_compression,stroke_ok,s_lo,t_stance,error";

/// The fields of one CSV row: floats in their shortest round-trip form,
/// empty where a point is infeasible, and the reason for it. `stroke_ok`
/// says whether the largest compression stays within the stroke limit
/// `s_max` (m); the design analysis itself does not limit the stroke (as in
/// the paper).
fn record(p: &SweepPoint, s_max: f64) -> [String; 11] {
    let s = PointSummary::new(p, s_max);
    [
        s.panel.name().to_owned(),
        num(s.k),
        num(s.m),
        num(s.h),
        opt(s.f_hi),
        opt(s.twr),
        opt(s.max_compression),
        s.stroke_ok.map_or_else(String::new, |ok| ok.to_string()),
        opt(s.s_lo),
        opt(s.t_stance),
        s.error.unwrap_or_default(),
    ]
}

/// One CSV row of [`CSV_HEADER`], the stroke checked against `s_max` (m).
pub fn csv_row(p: &SweepPoint, s_max: f64) -> String {
    line(record(p, s_max))
}

/// Creates the sweep's CSV at `path` (written to `<path>.partial` until
/// [`write_csv`] commits it) with its header: before the sweep, so that an
/// unwritable place fails at once with nothing written.
pub fn create_csv(path: &Path) -> Result<CsvFile, WriteError> {
    CsvFile::create(path, CSV_HEADER.split(','))
}

/// Writes `points` to `file` from [`create_csv`], their stroke checked
/// against `s_max` (m), and commits it.
pub fn write_csv(mut file: CsvFile, points: &[SweepPoint], s_max: f64) -> Result<(), WriteError> {
    for p in points {
        file.record(record(p, s_max))?;
    }
    file.commit()
}

/// A sweep point as JSON.
#[derive(Clone, Debug, Serialize)]
pub struct PointSummary {
    /// `a` or `b`.
    pub panel: Panel,
    /// Stiffness (N/m).
    pub k: f64,
    /// Mass (kg).
    pub m: f64,
    /// Apex height (m).
    pub h: f64,
    /// Ascending thrust (N), `null` when infeasible.
    pub f_hi: Option<f64>,
    /// `F_hi/(m g)` (-).
    pub twr: Option<f64>,
    /// Largest compression (m).
    pub max_compression: Option<f64>,
    /// Whether the largest compression is within the stroke limit.
    pub stroke_ok: Option<bool>,
    /// Compression at liftoff (m).
    pub s_lo: Option<f64>,
    /// Stance time (s).
    pub t_stance: Option<f64>,
    /// Why the point is infeasible.
    pub error: Option<String>,
}

impl PointSummary {
    /// The summary of `p`, its stroke checked against `s_max` (m).
    pub fn new(p: &SweepPoint, s_max: f64) -> PointSummary {
        let ok = p.outcome.as_ref().ok();
        PointSummary {
            panel: p.panel,
            k: p.k,
            m: p.m,
            h: p.h,
            f_hi: ok.map(|(n, _)| n.f_hi),
            twr: ok.map(|(n, _)| n.twr),
            max_compression: ok.map(|(_, h)| h.max_compression),
            stroke_ok: ok.map(|(_, h)| h.max_compression <= s_max),
            s_lo: ok.map(|(_, h)| h.s_lo),
            t_stance: ok.map(|(_, h)| h.t_stance()),
            error: p.outcome.as_ref().err().map(|e| e.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An infeasible point fills every column of the header: its numbers
    /// empty, its reason quoted by the CSV rule only where it needs it.
    #[test]
    fn an_infeasible_row_has_the_header_s_columns() {
        let point = |outcome| SweepPoint {
            panel: Panel::B,
            k: 2000.0,
            m: 2.5,
            h: 0.3,
            outcome,
        };
        let below = point(Err(DesignError::ApexBelowTouchdown { h: 0.3, l0: 0.35 }));
        let row = csv_row(&below, 0.1);
        assert_eq!(row.split(',').count(), CSV_HEADER.split(',').count());
        assert!(row.starts_with("b,2000.0,2.5,0.3,,,,,,,apex height 0.3 m"));
        let jump = point(Err(DesignError::NoPeriodicThrust {
            h: 0.3,
            f_hi: 20.0,
            apex: 0.5,
        }));
        let row = csv_row(&jump, 0.1);
        assert!(row.starts_with("b,2000.0,2.5,0.3,,,,,,,\"no F_hi"), "{row}");
        assert!(row.ends_with("apex\""), "{row}");
    }
}
