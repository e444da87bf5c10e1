//! The embedded controller in closed loop against the rigid-body model:
//! the tick loop of [`crate::sim`] with a [`RigidPlant`] as the plant.

use super::params::RigidParams;
use super::plant::{Drive, RigidPlant, RigidStart};
use crate::controller::{self, Controller, Gains};
use crate::params::Params;
use crate::sim::{self, Scenario, ScenarioError, ScenarioField, SimResult};

/// Runs `scenario` with the controller `config` reading `gains` (designed
/// on the SLIP of `params`) against the rigid-body model `rigid`
/// ([`RigidPlant`]), started at the apex with the leg at `θn`. A scenario
/// `lag` delays the attitude setpoint before the attitude loop
/// ([`RigidPlant::set_lag`]).
pub fn run(
    params: &Params,
    rigid: &RigidParams,
    config: controller::Config,
    gains: Gains<'_>,
    scenario: &Scenario,
) -> Result<SimResult, ScenarioError> {
    sim::check_run(params, &config, scenario)?;
    rigid.validate().map_err(|e| ScenarioError::Invalid {
        field: ScenarioField::Plant,
        why: e.to_string(),
    })?;
    let v = scenario.start_velocity;
    let start = RigidStart::new(
        [0.0, 0.0, scenario.start_height],
        [v[0], v[1], 0.0],
        [params.theta_n, 0.0],
    );
    let mut plant = RigidPlant::new(rigid, &start, Drive::Attitude, scenario.ground.clone());
    plant.set_lag(scenario.lag);
    let z_g = scenario.ground.level(0.0);
    let ctl = Controller::new(config, gains, z_g)?
        .with_estimator(scenario.estimator)
        .with_attitude_lag(scenario.lag_model.unwrap_or(0.0));
    sim::run_plant(plant, ctl, scenario)
}
