//! The closed loop a robustness map runs: the embedded controller at its
//! tick rate against the SLIP or the rigid plant, as `slipsearch sim`
//! runs it, so that every cell of a map can be replayed with `sim`.

use crate::controller::{self, Gains};
use crate::params::Params;
use crate::rigid::RigidParams;
use crate::sim::{self, Scenario, ScenarioError, SimResult};
use crate::solve::plant::PlantKind;

/// The controller `config` reading `gains` against `plant` built on
/// `params`.
#[derive(Clone, Copy, Debug)]
pub struct ClosedLoop<'a> {
    /// The model (the SLIP's parameters; the rigid plant is built on them).
    pub params: &'a Params,
    /// The plant the controller drives.
    pub plant: PlantKind,
    /// The controller's constants (rate, `u_max`, planar or 3-D).
    pub config: controller::Config,
    /// The gain table it reads.
    pub gains: Gains<'a>,
}

impl ClosedLoop<'_> {
    /// Runs `scenario` (its start apex, target and pushes).
    pub fn run(&self, scenario: &Scenario) -> Result<SimResult, ScenarioError> {
        match self.plant {
            PlantKind::Slip => sim::run(self.params, self.config, self.gains, scenario),
            PlantKind::Rigid => {
                let rigid = RigidParams::from_slip(self.params);
                crate::rigid::run(self.params, &rigid, self.config, self.gains, scenario)
            }
        }
    }
}

/// The gains a closed loop towards `target` reads when no table is given:
/// the orbits at the nodes `slipsearch sim` solves for a run towards
/// `target` ([`SpotNodes::for_scenario`](crate::table::spot::SpotNodes::for_scenario)),
/// on the map of `on`, so that a replay with `sim` reads the same gains.
/// The command line and the Python package both solve them here.
pub fn spot_gains(
    params: &Params,
    on: PlantKind,
    target: crate::controller::Target,
    lateral: bool,
) -> Result<crate::table::spot::SpotTable, crate::rigid::RigidParamError> {
    use crate::table::spot::{SpotNodes, SpotTable};
    let nodes = SpotNodes::for_scenario(&Scenario::new(1.0, target), lateral);
    SpotTable::solve(params, on, &nodes.heights, &nodes.vels)
}
