//! The tick loop: the controller against a plant, with the command held
//! between ticks, and the checks every run makes before it starts.

use super::noise::Gaussian;
use super::plant::{Plant, PlantEvent};
use super::record::{ApexRecord, Decision, FlagCounts, SimResult, TickSample};
use super::scenario::{Scenario, ScenarioError, ScenarioField};
use super::slip::SlipPlant;
use crate::controller::{self, Controller, Gains, Measurement, Phase};
use crate::params::Params;

/// Most ticks one run may take.
pub const MAX_TICKS: f64 = 1e8;
/// Most ticks one run may take when it keeps its trajectory (about 250 B a
/// tick).
pub const MAX_RECORDED_TICKS: f64 = 2e6;

/// Runs `scenario` with the controller `config` reading `gains` against
/// the SLIP of `params`.
pub fn run(
    params: &Params,
    config: controller::Config,
    gains: Gains<'_>,
    scenario: &Scenario,
) -> Result<SimResult, ScenarioError> {
    check_run(params, &config, scenario)?;
    let plant = SlipPlant::new(
        params,
        scenario.start_height,
        scenario.start_velocity,
        scenario.lag,
        scenario.ground.clone(),
    );
    let z_g = scenario.ground.level(0.0);
    let ctl = Controller::new(config, gains, z_g)?
        .with_estimator(scenario.estimator)
        .with_attitude_lag(scenario.modelled_lag());
    Ok(run_with(plant, ctl, scenario))
}

/// The checks of a run common to every plant, before it is built: the
/// scenario's values, no lateral motion in a planar run, the number of
/// ticks, and the start apex above the touchdown height of the model
/// `params`.
pub fn check_run(
    params: &Params,
    config: &controller::Config,
    scenario: &Scenario,
) -> Result<(), ScenarioError> {
    scenario.validate()?;
    if !config.lateral
        && (scenario.target.v_y != 0.0
            || scenario.start_velocity[1] != 0.0
            || scenario.pushes.iter().any(|p| p.force[1] != 0.0)
            || scenario.retargets.iter().any(|r| r.v_y != 0.0))
    {
        return Err(ScenarioError::Lateral);
    }
    let ticks = scenario.duration * config.rate_hz;
    let limit = if scenario.record {
        MAX_RECORDED_TICKS
    } else {
        MAX_TICKS
    };
    if ticks.is_nan() || ticks > limit {
        return Err(ScenarioError::TooManyTicks {
            duration: scenario.duration,
            rate_hz: config.rate_hz,
            ticks,
            limit,
            recorded: scenario.record,
        });
    }
    // The foot must clear the ground at the start (docs/model.md §3).
    let n = controller::foot_direction([params.theta_n, 0.0]);
    let under = scenario.ground.level(params.l0 * n[0]);
    let z_td = under + params.l0 * -n[2];
    if scenario.start_height.is_nan() || scenario.start_height <= z_td {
        return Err(ScenarioError::Invalid {
            field: ScenarioField::Height,
            why: format!(
                "the start apex {:?} m is not above the touchdown height {} m (ground {under:?} m \
                 + l0 cos θn)",
                scenario.start_height,
                crate::number::Sig(z_td)
            ),
        });
    }
    Ok(())
}

/// Runs `scenario` with the controller `ctl` against `plant` (which must
/// start at the scenario's start state at `t = 0`): the tick loop behind
/// [`run`], for other plants (after [`check_run`], which needs the model's
/// parameters).
pub fn run_plant<P: Plant>(
    plant: P,
    ctl: Controller<'_>,
    scenario: &Scenario,
) -> Result<SimResult, ScenarioError> {
    scenario.validate()?;
    Ok(run_with(plant, ctl, scenario))
}

/// The tick loop.
fn run_with<P: Plant>(mut plant: P, mut ctl: Controller<'_>, scenario: &Scenario) -> SimResult {
    let dt = ctl.config().dt();
    let n_ticks = (scenario.duration / dt - 1e-9).ceil().max(1.0) as usize;
    let mut rng = Gaussian::new(scenario.noise.seed);
    let noise = scenario.noise;
    let start = plant.snapshot();
    let mut out = SimResult {
        fell: false,
        failure: None,
        t_end: 0.0,
        apexes: Vec::new(),
        decisions: Vec::new(),
        max_compression: 0.0,
        thrust_range: [f64::INFINITY, f64::NEG_INFINITY],
        impulse: 0.0,
        distance: [0.0; 2],
        flags: FlagCounts::default(),
        touchdowns: 0,
        footholds: Vec::new(),
        samples: Vec::new(),
    };
    // Push edges, where the plant's force changes.
    let mut edges: Vec<f64> = scenario
        .pushes
        .iter()
        .flat_map(|p| [p.start, p.start + p.duration])
        .collect();
    edges.sort_by(f64::total_cmp);
    let mut events = Vec::new();
    let mut last_decision = f64::NAN;
    for k in 0..n_ticks {
        let t = k as f64 * dt;
        let t_next = ((k + 1) as f64 * dt).min(scenario.duration);
        let snap = plant.snapshot();
        let target = scenario.target_at(t);
        let mut measurement = Measurement {
            position: snap.position,
            velocity: snap.velocity,
            contact: snap.phase == Phase::Stance,
            target,
        };
        if noise.position > 0.0 || noise.velocity > 0.0 {
            for x in &mut measurement.position {
                *x += noise.position * rng.normal();
            }
            for v in &mut measurement.velocity {
                *v += noise.velocity * rng.normal();
            }
        }
        let cmd = ctl.tick(&measurement);
        out.thrust_range[0] = out.thrust_range[0].min(cmd.thrust);
        out.thrust_range[1] = out.thrust_range[1].max(cmd.thrust);
        out.flags.invalid_measurement += cmd.flags.invalid_measurement as usize;
        if let Some(a) = ctl.apex() {
            if a.t != last_decision {
                last_decision = a.t;
                out.decisions.push(Decision::from_apex(a));
                out.flags.table_clamped += a.flags.table_clamped as usize;
                out.flags.table_failed += a.flags.table_failed as usize;
                out.flags.saturated += a.flags.saturated as usize;
            } else if let Some(last) = out.decisions.last_mut() {
                // The descent refined the decision (the flight-arc
                // estimator): keep the one the touchdown was made with.
                *last = Decision::from_apex(a);
            }
        }
        if scenario.record {
            out.samples.push(TickSample {
                plant: snap,
                command: cmd,
                push: scenario.force(t, t_next),
                target,
            });
        }
        // The period, split where a push starts or ends.
        let mut ta = t;
        let inner = edges.iter().copied().filter(|&e| e > t && e < t_next);
        let mut result = plant.start_tick(&cmd, &mut events);
        for tb in inner.chain([t_next]) {
            if result.is_err() {
                break;
            }
            result = plant.advance(tb, &cmd, scenario.force(ta, tb), &mut events);
            ta = tb;
        }
        for e in events.drain(..) {
            match e {
                PlantEvent::Apex {
                    t,
                    position,
                    velocity,
                } => out.apexes.push(ApexRecord {
                    t,
                    x: position[0],
                    y: position[1],
                    z: position[2],
                    vx: velocity[0],
                    vy: velocity[1],
                }),
                PlantEvent::Compression { compression } => {
                    out.max_compression = out.max_compression.max(compression)
                }
                PlantEvent::Touchdown { foot, .. } => {
                    out.touchdowns += 1;
                    out.footholds.push(foot);
                }
                PlantEvent::Liftoff { .. } => {}
            }
        }
        if let Err(e) = result {
            out.fell = true;
            out.failure = Some(e);
            break;
        }
    }
    let end = plant.snapshot();
    out.t_end = end.t;
    out.impulse = end.impulse - start.impulse;
    out.distance = [
        end.position[0] - start.position[0],
        end.position[1] - start.position[1],
    ];
    if scenario.record && !out.fell {
        // The final state, with the last command held.
        let command = *ctl.last_command();
        out.samples.push(TickSample {
            plant: end,
            command,
            push: [0.0; 2],
            target: scenario.target_at(end.t),
        });
    }
    out
}
