//! What a run writes: the JSON summary and the per-tick trajectory CSV.

use crate::io::csv::num;
use crate::io::{CsvFile, WriteError};
use crate::sim::{
    ApexRecord, Decision, EstimateErrors, FlagCounts, GroundStep, PredictionErrors, Push, Retarget,
    Scenario, SimResult, TickSample,
};
use crate::solve::plant::PlantKind;
use serde::Serialize;
use std::path::Path;

/// Where a run's gains came from; in JSON the plant's name (`"slip"`,
/// `"rigid"`) or the table's path.
#[derive(Clone, Debug, PartialEq)]
pub enum GainsSource {
    /// Solved for the run on the map of this plant.
    Solved(PlantKind),
    /// Read from the table at `path`, of the plant its sidecar names
    /// (`None` when it has no readable sidecar).
    Table {
        /// The table's CSV, as given.
        path: String,
        /// The plant its sidecar names.
        plant: Option<PlantKind>,
    },
}

impl GainsSource {
    /// The plant the gains are of, when known.
    pub fn plant(&self) -> Option<PlantKind> {
        match self {
            GainsSource::Solved(p) => Some(*p),
            GainsSource::Table { plant, .. } => *plant,
        }
    }
}

impl Serialize for GainsSource {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            GainsSource::Solved(p) => s.serialize_str(p.name()),
            GainsSource::Table { path, .. } => s.serialize_str(path),
        }
    }
}

/// The summary `slipsearch sim --json` prints.
#[derive(Clone, Debug, Serialize)]
pub struct RunSummary<'a> {
    /// The plant the controller ran against (`"slip"` or `"rigid"`).
    pub plant: PlantKind,
    /// Where the gains came from: the plant whose map they were solved on
    /// (`"slip"` or `"rigid"`), or the table's path.
    pub gains: GainsSource,
    /// The plant the gains are of: the one they were solved on, or the one
    /// the table's sidecar names (`null` when it has no readable sidecar).
    pub gains_plant: Option<PlantKind>,
    /// Whether the run ended early.
    pub fell: bool,
    /// Why, if it did.
    pub failure: Option<String>,
    /// Time reached (s).
    pub t_end: f64,
    /// Hops completed: the apexes reached after the start's.
    pub hops: usize,
    /// Why no hop was completed, when none was and the run did not fall
    /// (`null` otherwise): it never touched down, or touched down without
    /// reaching an apex again before the end.
    pub no_hop: Option<String>,
    /// The plant's true apexes `{t, x, y, z, vx, vy}`.
    pub apexes: &'a [ApexRecord],
    /// Largest leg compression (m).
    pub max_compression: f64,
    /// Whether it stayed within the stroke `s_max`.
    pub stroke_ok: bool,
    /// Smallest commanded thrust (N).
    pub thrust_min: f64,
    /// Largest commanded thrust (N).
    pub thrust_max: f64,
    /// Thrust impulse `∫F_t dt` (N·s).
    pub impulse: f64,
    /// Horizontal distance `(Δx, Δy)` (m).
    pub distance: [f64; 2],
    /// Touchdowns.
    pub touchdowns: usize,
    /// Where the foot touched down, in order (m).
    pub footholds: &'a [[f64; 3]],
    /// Flags the controller raised.
    pub flags: FlagCounts,
    /// The controller's touchdown decisions, one per apex it saw.
    pub steps: &'a [Decision],
    /// The disturbances of the run.
    pub pushes: &'a [Push],
    /// The ground's steps.
    pub ground_steps: &'a [GroundStep],
    /// The target changes.
    pub retargets: &'a [Retarget],
    /// The S2S prediction error of each step and its bound
    /// ([`crate::sim::prediction_errors`]): the model mismatch the error
    /// invariant set must absorb.
    pub prediction_errors: PredictionErrors,
    /// The controller's estimator of the apex state (`"arc"` or `"none"`).
    pub estimator: &'static str,
    /// The apex state the controller decided on against the plant's true
    /// apexes: RMS and largest error of `vx`, `vy` and `z`
    /// ([`crate::sim::estimate_errors`]).
    pub estimate_errors: EstimateErrors,
    /// The steady hop of an undisturbed run (no push, step or retarget,
    /// at least eight apexes), from the sixth apex on: what a table's
    /// gains deliver on this plant, offset and all. `null` otherwise.
    pub steady: Option<Steady>,
}

/// The mean apex from the sixth on of an undisturbed run, against the
/// target.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Steady {
    /// The first apex counted (1-based).
    pub from_apex: usize,
    /// Mean forward velocity (m/s).
    pub vx: f64,
    /// Mean lateral velocity (m/s).
    pub vy: f64,
    /// Mean apex height (m).
    pub z: f64,
    /// `vx − v_x` of the target (m/s).
    pub vx_offset: f64,
    /// `vy − v_y` of the target (m/s).
    pub vy_offset: f64,
    /// Largest `|vx − v_x|` over those apexes (m/s).
    pub vx_max_error: f64,
}

impl Steady {
    /// The first apex of the steady part (1-based).
    pub const FROM_APEX: usize = 6;

    /// The steady hop of `result`, if `scenario` is undisturbed and the run
    /// has at least eight apexes.
    pub fn of(result: &SimResult, scenario: &Scenario) -> Option<Steady> {
        let undisturbed = scenario.pushes.is_empty()
            && scenario.ground.steps().is_empty()
            && scenario.retargets.is_empty();
        let tail = result.apexes.get(Self::FROM_APEX - 1..)?;
        if !undisturbed || result.apexes.len() < 8 {
            return None;
        }
        let n = tail.len() as f64;
        let mean = |f: fn(&ApexRecord) -> f64| tail.iter().map(f).sum::<f64>() / n;
        let (vx, vy) = (mean(|a| a.vx), mean(|a| a.vy));
        let t = scenario.target;
        Some(Steady {
            from_apex: Self::FROM_APEX,
            vx,
            vy,
            z: mean(|a| a.z),
            vx_offset: vx - t.v_x,
            vy_offset: vy - t.v_y,
            vx_max_error: tail
                .iter()
                .map(|a| (a.vx - t.v_x).abs())
                .fold(0.0, f64::max),
        })
    }
}

/// Why `result` completed no hop, if it completed none and did not fall.
fn no_hop(result: &SimResult) -> Option<String> {
    if result.fell || !result.apexes.is_empty() {
        return None;
    }
    Some(match result.touchdowns {
        0 => format!(
            "the robot never touched down: it was still in flight after {:.3} s (lengthen \
             the run, or lower the apex height)",
            result.t_end
        ),
        n => format!(
            "the robot touched down {} but reached no apex again before the end (lengthen \
             the run)",
            if n == 1 {
                "once".to_owned()
            } else {
                format!("{n} times")
            }
        ),
    })
}

impl<'a> RunSummary<'a> {
    /// The summary of `result` of `scenario` on `plant` with the gains of
    /// `gains` and stroke limit `s_max` (m).
    pub fn new(
        result: &'a SimResult,
        scenario: &'a Scenario,
        s_max: f64,
        plant: PlantKind,
        gains: GainsSource,
    ) -> RunSummary<'a> {
        RunSummary {
            plant,
            gains_plant: gains.plant(),
            gains,
            fell: result.fell,
            failure: result.failure.map(|e| e.to_string()),
            t_end: result.t_end,
            hops: result.apexes.len(),
            no_hop: no_hop(result),
            apexes: &result.apexes,
            max_compression: result.max_compression,
            stroke_ok: result.max_compression <= s_max,
            thrust_min: result.thrust_range[0],
            thrust_max: result.thrust_range[1],
            impulse: result.impulse,
            distance: result.distance,
            touchdowns: result.touchdowns,
            footholds: &result.footholds,
            flags: result.flags,
            steps: &result.decisions,
            pushes: &scenario.pushes,
            ground_steps: scenario.ground.steps(),
            retargets: &scenario.retargets,
            prediction_errors: crate::sim::prediction_errors(result),
            estimator: scenario.estimator.name(),
            estimate_errors: crate::sim::estimate_errors(result, scenario),
            steady: Steady::of(result, scenario),
        }
    }

    /// The summary as text: the outcome, then one line per apex.
    pub fn text(&self) -> String {
        let mut s = String::new();
        s += &match (&self.failure, &self.no_hop) {
            (Some(why), _) => format!("FELL after {:.3} s: {why}\n", self.t_end),
            (None, Some(why)) => format!("NO HOP completed in {:.3} s: {why}\n", self.t_end),
            (None, None) => format!(
                "hopped {:.3} s without falling ({} hops)\n",
                self.t_end, self.hops
            ),
        };
        s += &match &self.gains {
            GainsSource::Solved(g) => format!(
                "{} plant, gains solved on the spot on the {g} plant's map\n",
                self.plant
            ),
            GainsSource::Table {
                path,
                plant: Some(g),
            } => format!("{} plant, gains of the {g} plant from {path}\n", self.plant),
            GainsSource::Table { path, plant: None } => format!(
                "{} plant, gains from {path} (its plant unknown: no sidecar)\n",
                self.plant
            ),
        };
        s += &format!(
            "{} touchdowns, distance {:.3} m forward, {:.3} m sideways\n",
            self.touchdowns, self.distance[0], self.distance[1]
        );
        s += &format!(
            "max compression {:.4} m ({}), thrust {:.3}..{:.3} N, impulse {:.3} N·s\n",
            self.max_compression,
            if self.stroke_ok {
                "within the stroke"
            } else {
                "EXCEEDS THE STROKE"
            },
            self.thrust_min,
            self.thrust_max,
            self.impulse
        );
        if let Some(st) = &self.steady {
            s += &format!(
                "steady from apex {}: vx {:.4} m/s ({:+.4} m/s from the target, at most {:.4}), \
                 apex {:.4} m\n",
                st.from_apex, st.vx, st.vx_offset, st.vx_max_error, st.z
            );
        }
        s += &format!(
            "S2S prediction error: max |δ| {:.4} m/s over {} steps\n",
            self.prediction_errors.max_abs,
            self.prediction_errors.steps.len()
        );
        let e = &self.estimate_errors;
        s += &format!(
            "apex estimate ({}) against the true apex over {} decisions: vx RMS {:.4} m/s \
             (max {:.4}), z RMS {:.4} m (max {:.4}); apex vx against the target: RMS {:.4} m/s \
             (max {:.4})\n",
            self.estimator,
            e.count,
            e.vx.rms,
            e.vx.max,
            e.z.rms,
            e.z.max,
            e.tracking_vx.rms,
            e.tracking_vx.max
        );
        let f = self.flags;
        if f.table_clamped + f.table_failed + f.saturated + f.invalid_measurement > 0 {
            s += &format!(
                "flags: {} clamped look-ups, {} failed look-ups, {} saturated commands, {} invalid measurements\n",
                f.table_clamped, f.table_failed, f.saturated, f.invalid_measurement
            );
        }
        s += "apexes:\n       t (s)       x (m)       y (m)       z (m)    vx (m/s)    vy (m/s)\n";
        for a in self.apexes {
            s += &format!(
                "{:12.4}{:12.4}{:12.4}{:12.5}{:12.5}{:12.5}\n",
                a.t, a.x, a.y, a.z, a.vx, a.vy
            );
        }
        s
    }
}

/// One run of `slipsearch sim --noise-sweep`: a noise level, an estimator
/// and the run's estimate errors.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct NoiseSweepRow {
    /// Position noise sigma (m).
    pub position_sigma: f64,
    /// Velocity noise sigma (m/s).
    pub velocity_sigma: f64,
    /// The estimator (`"none"` or `"arc"`).
    pub estimator: &'static str,
    /// Whether the run fell.
    pub fell: bool,
    /// Its estimate errors ([`crate::sim::estimate_errors`]).
    pub errors: EstimateErrors,
}

/// The sweep as a table: one line per run; noise levels as given.
pub fn noise_sweep_text(rows: &[NoiseSweepRow]) -> String {
    use crate::number::{Num, Sig};
    let mut s = String::from(
        "pos σ (m)  vel σ (m/s)  estimator  fell  vx RMS (m/s)  vx max (m/s)  z RMS (m)  z max (m)  \
         apex vx − target: RMS (m/s)  max (m/s)\n",
    );
    for r in rows {
        let e = &r.errors;
        s += &format!(
            "{:>9}  {:>11}  {:>9}  {:>4}  {:>12}  {:>12}  {:>9}  {:>9}  {:>27}  {:>9}\n",
            Num(r.position_sigma).to_string(),
            Sig(r.velocity_sigma).to_string(),
            r.estimator,
            if r.fell { "yes" } else { "no" },
            Sig(e.vx.rms).to_string(),
            Sig(e.vx.max).to_string(),
            Sig(e.z.rms).to_string(),
            Sig(e.z.max).to_string(),
            Sig(e.tracking_vx.rms).to_string(),
            Sig(e.tracking_vx.max).to_string(),
        );
    }
    s
}

/// The trajectory CSV's columns.
pub const COLUMNS: [&str; 27] = [
    "t",
    "x",
    "y",
    "z",
    "xd",
    "yd",
    "zd",
    "phase",
    "controller_phase",
    "thrust",
    "roll",
    "pitch",
    "yaw",
    "theta_x_cmd",
    "theta_y_cmd",
    "theta_x",
    "theta_y",
    "compression",
    "ground_fx",
    "ground_fy",
    "ground_fz",
    "push_x",
    "push_y",
    "ground",
    "target_vx",
    "target_vy",
    "impulse",
];

/// Writes the samples as CSV (atomically: `<path>.partial`, then renamed).
/// Units: SI (s, m, m/s, rad, N, N·s).
pub fn write_csv(samples: &[TickSample], path: &Path) -> Result<(), WriteError> {
    let mut file = CsvFile::create(path, COLUMNS)?;
    for s in samples {
        let p = &s.plant;
        let c = &s.command;
        let nums = [
            p.t,
            p.position[0],
            p.position[1],
            p.position[2],
            p.velocity[0],
            p.velocity[1],
            p.velocity[2],
        ];
        let mut line: Vec<String> = nums.iter().copied().map(num).collect();
        line.push(p.phase.name().into());
        line.push(c.phase.name().into());
        let rest = [
            c.thrust,
            c.roll,
            c.pitch,
            c.yaw,
            c.leg[0],
            c.leg[1],
            p.leg[0],
            p.leg[1],
            p.compression,
            p.ground_force[0],
            p.ground_force[1],
            p.ground_force[2],
            s.push[0],
            s.push[1],
            p.ground,
            s.target.v_x,
            s.target.v_y,
            p.impulse,
        ];
        line.extend(rest.iter().copied().map(num));
        file.record(&line)?;
    }
    file.commit()
}
