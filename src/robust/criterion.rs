//! When a closed-loop run *recovers* (docs/model.md §14), and why it does
//! not:
//!
//! ```text
//! listed apexes   a_1 (the start), a_2, a_3, …   (the run's true apexes, in order)
//! within          |v(a) − v_target| ≤ 0.05 m/s  and  |z(a) − h_d| ≤ 0.02 m
//! hops            n − 1, a_n the first listed apex from which every apex is within
//! recovered       no fall, compression ≤ s_max, at least three listed apexes, hops ≤ 2
//! ```
//!
//! The `2` is [`MAX_HOPS`] (the third listed apex, §14); `basin --hops N`
//! asks for `N` instead ([`Limits::max_hops`]), needing `N + 1` apexes.
//!
//! The velocity is the horizontal one, `(vx, vy)` against `(v_x, v_y)` of
//! the target (in the plane `vy = 0`). A run that is not recovered gets a
//! [`Reason`], the first that applies of: it fell ([`Reason::Fall`] with the
//! [`FallCause`]); the leg was compressed beyond its stroke `s_max` (the
//! hollow support bottoms out: a run the robot cannot make, although the
//! SLIP plant has no stop); the touchdown command that led to the last apex
//! out of tolerance (from the third listed on) was saturated at `±u_max`;
//! that apex missed the height while the commanded thrust sat at `F_min` or
//! `F_max` in a flight phase of the hop leading to it; else the run was
//! still converging at the end (timeout).

use crate::controller::Target;
use crate::sim::{ApexRecord, FallCause, SimResult};
use serde::Serialize;

/// Largest horizontal velocity error of a recovered apex (m/s).
pub const VEL_TOL: f64 = 0.05;
/// Largest height error of a recovered apex (m).
pub const HEIGHT_TOL: f64 = 0.02;
/// Most hops a recovered run may take (§14: from the third listed apex on,
/// the start being the first, every apex is within).
pub const MAX_HOPS: usize = 2;
/// Length of a run the criterion is judged over (s).
pub const DURATION: f64 = 8.0;
/// How close to a bound a commanded thrust counts as saturated (N).
const THRUST_AT_BOUND: f64 = 1e-9;

/// Why a run did not recover.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Reason {
    /// The robot fell, of this cause.
    Fall(FallCause),
    /// The leg was compressed beyond its stroke `s_max`.
    StrokeLimit,
    /// The touchdown command was saturated at `±u_max`.
    LegAngleLimit,
    /// The thrust was at a bound in the hop that missed the height.
    ThrustSaturated,
    /// Still converging at the end of the run.
    Timeout,
}

impl Reason {
    /// Every reason, falls first.
    pub fn all() -> impl Iterator<Item = Reason> {
        FallCause::ALL.into_iter().map(Reason::Fall).chain([
            Reason::StrokeLimit,
            Reason::LegAngleLimit,
            Reason::ThrustSaturated,
            Reason::Timeout,
        ])
    }

    /// The reason as files spell it: `fall:mass_on_ground`, `stroke_limit`,
    /// `leg_angle_limit`, `thrust_saturated`, `timeout`.
    pub fn name(self) -> String {
        match self {
            Reason::Fall(c) => format!("fall:{}", c.name()),
            Reason::StrokeLimit => "stroke_limit".into(),
            Reason::LegAngleLimit => "leg_angle_limit".into(),
            Reason::ThrustSaturated => "thrust_saturated".into(),
            Reason::Timeout => "timeout".into(),
        }
    }

    /// The reason of the spelling `name` ([`Reason::name`]).
    pub fn from_name(name: &str) -> Option<Reason> {
        Reason::all().find(|r| r.name() == name)
    }
}

impl std::fmt::Display for Reason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name())
    }
}

impl Serialize for Reason {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.name())
    }
}

/// The limits a run is judged against besides the target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Leg stroke (m).
    pub s_max: f64,
    /// Thrust bounds `F_min`, `F_max` (N).
    pub thrust: [f64; 2],
    /// Most hops a recovered run may take ([`MAX_HOPS`] by §14).
    pub max_hops: usize,
}

impl Limits {
    /// The limits of the model `params`.
    pub fn of(params: &crate::params::Params) -> Limits {
        Limits {
            s_max: params.s_max,
            thrust: [params.f_min, params.f_max],
            max_hops: MAX_HOPS,
        }
    }
}

/// The verdict on one run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Recovery {
    /// Whether it recovered.
    pub recovered: bool,
    /// `n − 1` for the first listed apex `a_n` from which every apex is
    /// within; `None` when it fell or its last apex is not within.
    pub hops: Option<usize>,
    /// Why it did not recover (`None` when it did).
    pub reason: Option<Reason>,
    /// Apexes listed (the start's included).
    pub apexes: usize,
    /// The last listed apex.
    pub last: ApexRecord,
}

/// Whether `a` is within the tolerances of `target`.
pub fn within(a: &ApexRecord, target: &Target) -> bool {
    let dv = (a.vx - target.v_x).hypot(a.vy - target.v_y);
    dv <= VEL_TOL && (a.z - target.h_d).abs() <= HEIGHT_TOL
}

/// Judges `result` against `target`: its listed apexes are `start`, then
/// the run's apexes after time `after` (s). For a run from an apex, `start`
/// is that apex and `after` is 0; after a push, `start` is the first apex
/// after the push and `after` its time.
pub fn assess(
    result: &SimResult,
    start: ApexRecord,
    after: f64,
    target: &Target,
    limits: &Limits,
) -> Recovery {
    let listed: Vec<ApexRecord> = std::iter::once(start)
        .chain(result.apexes.iter().copied().filter(|a| a.t > after))
        .collect();
    let last = *listed.last().unwrap_or(&start);
    // The tail of listed apexes within: from index `first` (0-based) on.
    let first = listed
        .iter()
        .rposition(|a| !within(a, target))
        .map_or(0, |i| i + 1);
    let hops = (!result.fell && first < listed.len()).then_some(first);
    let verdict = |reason: Option<Reason>| Recovery {
        recovered: reason.is_none(),
        hops,
        reason,
        apexes: listed.len(),
        last,
    };
    if let Some(e) = &result.failure {
        return verdict(Some(Reason::Fall(e.cause())));
    }
    if result.fell {
        // A fall without its error: never made by the tick loop.
        return verdict(Some(Reason::Fall(FallCause::Integrate)));
    }
    if result.max_compression > limits.s_max {
        return verdict(Some(Reason::StrokeLimit));
    }
    let checked = limits.max_hops + 1;
    if listed.len() >= checked && hops.is_some_and(|h| h <= limits.max_hops) {
        return verdict(None);
    }
    // The last apex out of tolerance that counts (from the third listed
    // on), or the end of the run when there are fewer apexes.
    let Some(bad) = (first >= checked && first >= 2).then(|| listed[first - 1]) else {
        return verdict(Some(Reason::Timeout));
    };
    let before = listed[first - 2].t;
    let dt = result
        .samples
        .windows(2)
        .next()
        .map_or(0.0, |w| w[1].plant.t - w[0].plant.t);
    let saturated_leg = result
        .decisions
        .iter()
        .any(|d| d.saturated && d.t >= listed[1].t - dt && d.t < bad.t);
    if saturated_leg {
        return verdict(Some(Reason::LegAngleLimit));
    }
    let [lo, hi] = limits.thrust;
    let at_bound = result.samples.iter().any(|s| {
        s.plant.t > before
            && s.plant.t < bad.t
            && s.plant.phase != crate::controller::Phase::Stance
            && (s.command.thrust <= lo + THRUST_AT_BOUND
                || s.command.thrust >= hi - THRUST_AT_BOUND)
    });
    if (bad.z - target.h_d).abs() > HEIGHT_TOL && at_bound {
        return verdict(Some(Reason::ThrustSaturated));
    }
    verdict(Some(Reason::Timeout))
}

/// The start apex `(z0, vx0)` of a run, as a listed apex at `t = 0`.
pub fn start_apex(z0: f64, vx0: f64) -> ApexRecord {
    ApexRecord {
        t: 0.0,
        x: 0.0,
        y: 0.0,
        z: z0,
        vx: vx0,
        vy: 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{FlagCounts, SimError};

    const TARGET: Target = Target {
        h_d: 1.1,
        v_x: 0.5,
        v_y: 0.0,
    };
    const LIMITS: Limits = Limits {
        s_max: 0.1,
        thrust: [15.25, 22.0],
        max_hops: MAX_HOPS,
    };

    /// A run whose apexes after the start have the velocities `vx` (one a
    /// second, at the target height).
    fn run_with(vx: &[f64]) -> SimResult {
        SimResult {
            fell: false,
            failure: None,
            t_end: DURATION,
            apexes: vx
                .iter()
                .enumerate()
                .map(|(i, &vx)| ApexRecord {
                    t: (i + 1) as f64,
                    x: 0.0,
                    y: 0.0,
                    z: 1.1,
                    vx,
                    vy: 0.0,
                })
                .collect(),
            decisions: Vec::new(),
            max_compression: 0.08,
            thrust_range: [15.25, 20.0],
            impulse: 0.0,
            distance: [0.0; 2],
            flags: FlagCounts::default(),
            touchdowns: vx.len(),
            footholds: Vec::new(),
            samples: Vec::new(),
        }
    }

    /// Hops are counted by hand on the listed apexes (start first).
    #[test]
    fn hops_count_from_the_start() {
        let start = start_apex(1.1, 0.9);
        let judge = |vx: &[f64]| assess(&run_with(vx), start, 0.0, &TARGET, &LIMITS);
        // Listed: 0.9 (out), 0.7 (out), 0.52 (in), … : a_3 is the first of
        // the tail, 2 hops.
        let r = judge(&[0.7, 0.52, 0.5, 0.5]);
        assert_eq!((r.recovered, r.hops, r.reason), (true, Some(2), None));
        assert_eq!(r.apexes, 5);
        // 0.049 m/s off is within; 0.0501 is not.
        let r = judge(&[0.549, 0.5, 0.5]);
        assert_eq!((r.recovered, r.hops), (true, Some(1)));
        let r = judge(&[0.5, 0.5501, 0.5, 0.5]);
        assert_eq!((r.recovered, r.hops), (false, Some(3)));
        assert_eq!(r.reason, Some(Reason::Timeout));
        // The last apex out: no hops.
        let r = judge(&[0.5, 0.5, 0.3]);
        assert_eq!((r.recovered, r.hops), (false, None));
        // Too few apexes to judge the third.
        let r = judge(&[0.5]);
        assert_eq!((r.recovered, r.reason), (false, Some(Reason::Timeout)));
        // A start at the target with every apex within: 0 hops.
        let r = assess(
            &run_with(&[0.5, 0.5]),
            start_apex(1.1, 0.5),
            0.0,
            &TARGET,
            &LIMITS,
        );
        assert_eq!((r.recovered, r.hops), (true, Some(0)));
        // With --hops 0 the tail must start at the start.
        let strict = Limits {
            max_hops: 0,
            ..LIMITS
        };
        let r = assess(&run_with(&[0.5, 0.5]), start, 0.0, &TARGET, &strict);
        assert_eq!((r.recovered, r.hops), (false, Some(1)));
    }

    /// The height is judged to 0.02 m, and falls and the stroke come first.
    #[test]
    fn heights_falls_and_the_stroke() {
        let start = start_apex(1.1, 0.5);
        let mut run = run_with(&[0.5, 0.5, 0.5]);
        run.apexes[2].z = 1.1 + 0.0201;
        let r = assess(&run, start, 0.0, &TARGET, &LIMITS);
        assert_eq!((r.recovered, r.hops), (false, None));
        run.apexes[2].z = 1.1 - 0.0199;
        assert!(assess(&run, start, 0.0, &TARGET, &LIMITS).recovered);
        run.max_compression = 0.1001;
        let r = assess(&run, start, 0.0, &TARGET, &LIMITS);
        assert_eq!(r.reason, Some(Reason::StrokeLimit));
        run.fell = true;
        run.failure = Some(SimError::MassOnGround { t: 2.5, x: 1.0 });
        let r = assess(&run, start, 0.0, &TARGET, &LIMITS);
        assert_eq!(r.reason, Some(Reason::Fall(FallCause::MassOnGround)));
        assert_eq!(r.hops, None);
    }

    /// Every reason reads back from its name, and no two share one.
    #[test]
    fn reason_names_round_trip() {
        let names: Vec<String> = Reason::all().map(Reason::name).collect();
        for (r, name) in Reason::all().zip(&names) {
            assert_eq!(Reason::from_name(name), Some(r));
        }
        let mut unique = names.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), names.len());
        assert_eq!(Reason::from_name("fall:"), None);
    }
}
