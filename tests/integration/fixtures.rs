//! The set-ups the integration tests and the benchmarks share: the nominal
//! request (the paper's hardware target, a 1.1 m apex at 0.5 m/s, on the
//! `pogox` preset), the shipped gain table, and the closed-loop scenarios.
//!
//! Library code only (no test-only dependency), so that `benches/` can
//! include this file with `#[path]`.

use std::path::{Path, PathBuf};

use slipsearch::controller::{Measurement, Phase, Target};
use slipsearch::model::map::{Apex, PoincareMap};
use slipsearch::params::Params;
use slipsearch::sim::{self, Ground, GroundStep, Push, Scenario};
use slipsearch::solve::orbit::{self, Guess, Orbit, OrbitError, OrbitRequest, SolverSettings};
use slipsearch::table::load::GainTable;

/// Apex height of the nominal request (m).
pub const H_D: f64 = 1.1;
/// Forward velocity of the nominal request (m/s).
pub const V_D: f64 = 0.5;

/// The nominal orbit request.
pub const REQUEST: OrbitRequest = OrbitRequest { h_d: H_D, v_d: V_D };
/// An apex at the nominal height and velocity.
pub const APEX: Apex = Apex { z: H_D, xd: V_D };
/// The nominal request as the controller's target, in the plane.
pub const TARGET: Target = Target {
    h_d: H_D,
    v_x: V_D,
    v_y: 0.0,
};
/// The nominal request on the command line.
pub const REQUEST_ARGS: [&str; 4] = ["--height", "1.1", "--vel", "0.5"];

/// `command --height 1.1 --vel 0.5` followed by `extra`.
pub fn command_line(command: &str, extra: &[&str]) -> Vec<String> {
    std::iter::once(command)
        .chain(REQUEST_ARGS)
        .chain(extra.iter().copied())
        .map(str::to_owned)
        .collect()
}

/// `pogox` without its damper and thrust (`d = F_min = F_max = 0`): a
/// conservative model.
pub fn unpowered() -> Params {
    Params {
        d: 0.0,
        f_min: 0.0,
        f_max: 0.0,
        ..Params::pogox()
    }
}

/// The orbit for `request` from the neutral-point guess at the default
/// solver settings.
pub fn solve_orbit(map: &mut PoincareMap, request: OrbitRequest) -> Result<Orbit, OrbitError> {
    orbit::solve(
        map,
        request,
        Guess::NeutralPoint,
        &SolverSettings::default(),
    )
}

/// The shipped table of the `pogox` preset, `data/gains_pogox.csv`.
pub fn shipped_table_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data/gains_pogox.csv")
}

/// The shipped table, loaded.
pub fn shipped_table() -> GainTable {
    GainTable::from_csv_path(&shipped_table_path()).unwrap()
}

/// The push of the closed-loop scenarios: 10 N forward at 3 s for 0.1 s.
pub const PUSH: Push = Push {
    force: [10.0, 0.0],
    start: 3.0,
    duration: 0.1,
};

/// The ground of the step-up scenarios: a 0.12 m step at x = 2 m.
pub fn step_up() -> Ground {
    Ground::new(vec![GroundStep { x: 2.0, rise: 0.12 }]).unwrap()
}

/// The measurements a 10 s closed-loop run on the shipped table feeds its
/// controller (without noise): every phase, every transition.
pub fn recorded_measurements(target: Target) -> Vec<Measurement> {
    let p = Params::pogox();
    let table = shipped_table();
    let mut sc = Scenario::new(10.0, target);
    sc.record = true;
    let run = sim::run(&p, p.controller(), table.gains(), &sc).unwrap();
    assert!(!run.fell);
    run.samples
        .iter()
        .map(|s| Measurement {
            position: s.plant.position,
            velocity: s.plant.velocity,
            contact: s.plant.phase == Phase::Stance,
            target: s.target,
        })
        .collect()
}
