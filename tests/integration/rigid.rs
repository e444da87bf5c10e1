//! The rigid-body PogoX (issue #6): physical invariants of the model
//! (energy, momentum, impacts, the stance constraint, planarity), its limit
//! the SLIP's map, and the closed loop on it.

use slipsearch::controller::swing::Swing;
use slipsearch::controller::{Command, Flags, Phase};
use slipsearch::model::map::{Apex, PoincareMap};
use slipsearch::rigid::model::ix;
use slipsearch::rigid::{Contact, Drive, RigidParams, RigidPlant, RigidStart};
use slipsearch::sim::{Ground, Plant, PlantEvent};

use crate::fixtures::unpowered;

/// Relative energy and momentum error allowed (issue #6).
const CONSERVATION: f64 = 1e-9;
/// Foot speed after a plastic impact (m/s) (issue #6).
const IMPACT_FOOT_SPEED: f64 = 1e-12;
/// Drift of the pinned foot in stance (m) (issue #6).
const STANCE_DRIFT: f64 = 1e-9;

fn command(thrust: f64, roll: f64, pitch: f64) -> Command {
    Command {
        thrust,
        roll,
        pitch,
        yaw: 0.0,
        leg: [0.0; 2],
        phase: Phase::Descent,
        flags: Flags::default(),
    }
}

/// Advances `plant` to `t_end` in 1 ms chunks, calling `each` after every
/// chunk; returns the events (up to a fall, where it stops: a passive,
/// tumbling robot may come down on its body).
fn run_to(
    plant: &mut RigidPlant,
    t_end: f64,
    cmd: &Command,
    mut each: impl FnMut(&RigidPlant),
) -> Vec<PlantEvent> {
    let mut events = Vec::new();
    let n = (t_end / 1e-3).round() as usize;
    for i in 1..=n {
        let step = plant
            .start_tick(cmd, &mut events)
            .and_then(|()| plant.advance(i as f64 * 1e-3, cmd, [0.0; 2], &mut events));
        match step {
            Ok(()) => each(plant),
            Err(slipsearch::sim::SimError::MassOnGround { .. }) => break,
            Err(e) => panic!("{e}"),
        }
    }
    events
}

/// A tumbling start: every velocity non-zero, the leg off its rest length.
fn tumbling(p: &RigidParams, z: f64) -> RigidStart {
    let mut s = RigidStart::new([0.3, -0.2, z], [0.5, -0.3, 1.0], [0.2, -0.1]);
    s.rate = [1.0, -2.0, 0.5];
    s.joint = Some(p.rest_length() - 0.01);
    s.joint_rate = 0.2;
    s
}

#[test]
fn free_flight_conserves_energy_without_thrust_and_damping() {
    let mut p = RigidParams::pogox_rigid();
    p.d = 0.0;
    let mut plant = RigidPlant::new(&p, &tumbling(&p, 5.0), Drive::Passive, Ground::flat());
    let e0 = plant.model().energy(plant.state());
    let mut worst: f64 = 0.0;
    run_to(&mut plant, 0.8, &command(0.0, 0.0, 0.0), |pl| {
        let e = pl.model().energy(pl.state());
        worst = worst.max(((e - e0) / e0).abs());
    });
    // The leg oscillated: the energy moved between its forms.
    assert!(
        (plant.state()[ix::S] - p.rest_length()).abs() > 1e-3 || plant.state()[ix::SD].abs() > 1e-2
    );
    assert!(worst <= CONSERVATION, "relative energy error {worst:e}");
}

#[test]
fn momentum_is_conserved_without_gravity_and_thrust() {
    let mut p = RigidParams::pogox_rigid();
    p.g = 0.0;
    let mut plant = RigidPlant::new(&p, &tumbling(&p, 5.0), Drive::Passive, Ground::flat());
    let (l0, h0) = plant.model().momentum(plant.state());
    let (mut wl, mut wh): (f64, f64) = (0.0, 0.0);
    run_to(&mut plant, 1.0, &command(0.0, 0.0, 0.0), |pl| {
        let (l, h) = pl.model().momentum(pl.state());
        wl = wl.max((l - l0).norm() / l0.norm());
        wh = wh.max((h - h0).norm() / h0.norm());
    });
    // The damper dissipated energy meanwhile; momentum stays.
    assert!(wl <= CONSERVATION, "linear momentum error {wl:e}");
    assert!(wh <= CONSERVATION, "angular momentum error {wh:e}");
}

/// Drops the passive robot from a tilted apex and hops it once: impacts,
/// stance drift.
#[test]
fn impacts_are_plastic_and_the_stance_foot_stays_pinned() {
    let p = RigidParams::pogox_rigid();
    for (leg, rate, vx) in [
        ([0.1, 0.0], [0.0, 0.0, 0.0], 0.5),
        ([0.15, -0.1], [0.5, 1.0, -0.3], 0.8),
        ([-0.05, 0.05], [-1.0, 0.0, 0.2], -0.2),
    ] {
        let mut start = RigidStart::new([0.0, 0.0, 1.1], [vx, 0.1, 0.0], leg);
        start.rate = rate;
        let mut plant = RigidPlant::new(&p, &start, Drive::Passive, Ground::flat());
        let mut drift: f64 = 0.0;
        let mut stance_ticks = 0;
        let events = run_to(&mut plant, 1.2, &command(0.0, 0.0, 0.0), |pl| {
            if let Some(pin) = pl.pin() {
                stance_ticks += 1;
                drift = drift.max((pl.kinematics().foot - pin).norm());
            }
        });
        assert!(events
            .iter()
            .any(|e| matches!(e, PlantEvent::Liftoff { .. })));
        assert!(stance_ticks > 30, "{stance_ticks} stance samples");
        assert!(drift <= STANCE_DRIFT, "foot drift {drift:e} m");
        assert!(!plant.impacts().is_empty());
        // The first landing: a real loss (the 0.1 kg foot at ~4.6 m/s alone
        // carries ~1 J), far from all of it.
        let first = plant.impacts()[0];
        let loss = first.energy[0] - first.energy[1];
        assert!(loss > 0.5 && loss < 0.1 * first.energy[0], "{first:?}");
        assert_eq!(first.contact, Contact::Stick, "{first:?}");
        for i in plant.impacts() {
            // Never a gain (the later, softer landings too).
            assert!(i.energy[1] <= i.energy[0], "{i:?}");
            match i.contact {
                Contact::Stick => {
                    assert!(i.foot_speed <= IMPACT_FOOT_SPEED, "{i:?}");
                    assert!(i.impulse[2] > 0.0, "the ground pushes: {i:?}");
                }
                // A foot swinging back into the ground after liftoff,
                // sliding more than sinking: its sliding stops, it leaves
                // upwards, and the ground does not pull.
                Contact::Rebound => {
                    let [vx, vy, vz] = i.foot_velocity;
                    assert!(vx.hypot(vy) <= IMPACT_FOOT_SPEED && vz > 0.0, "{i:?}");
                    assert_eq!(i.impulse[2], 0.0, "{i:?}");
                }
            }
        }
    }
}

#[test]
fn the_planar_case_stays_planar() {
    let p = RigidParams::pogox_rigid();
    let start = RigidStart::new([0.0, 0.0, 1.1], [0.5, 0.0, 0.0], [0.1, 0.0]);
    for drive in [Drive::Passive, Drive::Attitude] {
        let mut plant = RigidPlant::new(&p, &start, drive, Ground::flat());
        let mut worst: f64 = 0.0;
        let cmd = command(16.0, 0.0, 0.12);
        let events = run_to(&mut plant, 1.5, &cmd, |pl| {
            let y = pl.state();
            // y, ẏ, the quaternion's x and z, ω_x, ω_z.
            for i in [ix::P + 1, ix::V + 1, ix::Q + 1, ix::Q + 3, ix::W, ix::W + 2] {
                worst = worst.max(y[i].abs());
            }
        });
        assert!(events
            .iter()
            .any(|e| matches!(e, PlantEvent::Liftoff { .. })));
        assert_eq!(worst, 0.0, "{drive:?}: out of plane by {worst:e}");
    }
}

/// One passive hop of the rigid model from the apex `(z, xd)` with the leg
/// held at `u`: the next apex `(z, xd)`.
fn rigid_hop(p: &RigidParams, z: f64, xd: f64, u: f64) -> (f64, f64) {
    let start = RigidStart::new([0.0, 0.0, z], [xd, 0.0, 0.0], [u, 0.0]);
    let mut plant = RigidPlant::new(p, &start, Drive::Passive, Ground::flat());
    let mut events = Vec::new();
    let cmd = command(0.0, 0.0, 0.0);
    for i in 1..3000 {
        plant
            .advance(i as f64 * 1e-3, &cmd, [0.0; 2], &mut events)
            .unwrap();
        if let Some(PlantEvent::Apex {
            position, velocity, ..
        }) = events.iter().find(|e| matches!(e, PlantEvent::Apex { .. }))
        {
            return (position[2], velocity[0]);
        }
    }
    panic!("no apex");
}

/// As the foot mass and the body's inertia vanish together (a body that
/// turns with its leg at no cost: the ideal attitude loop), one passive hop
/// approaches the SLIP's map (canonical SLIP: no thrust, leg held, no
/// damping), at first order in the scale.
#[test]
fn the_rigid_hop_approaches_the_slip_map_as_the_foot_mass_vanishes() {
    let mut slip = unpowered();
    slip.swing = Swing::Hold;
    let (z, xd, u) = (1.1, 0.5, 0.1);
    let mut map = PoincareMap::new(slip);
    let r = map.step(Apex { z, xd }, u, z).unwrap();
    let base = RigidParams::from_slip(&slip);
    let mut errors = Vec::new();
    for eps in [1.0, 0.1, 0.01, 0.001] {
        let mut p = base;
        p.foot_mass = base.foot_mass * eps;
        p.body_mass = slip.m - p.foot_mass;
        p.inertia = base.inertia.map(|i| i * eps);
        let (zn, vn) = rigid_hop(&p, z, xd, u);
        let err = (zn - r.z_next).abs().max((vn - r.v_next).abs());
        eprintln!(
            "eps {eps:e}: z' {zn:.9} (SLIP {:.9}), xd' {vn:.9} (SLIP {:.9}), error {err:.3e}",
            r.z_next, r.v_next
        );
        errors.push(err);
    }
    // The full-size foot matters (centimetres, tenths of m/s)...
    assert!(errors[0] > 1e-2, "{errors:?}");
    // ...and the error falls about tenfold per tenfold smaller foot.
    for w in errors.windows(2) {
        assert!(w[1] < 0.2 * w[0], "{errors:?}");
    }
    assert!(errors[3] < 2e-3 * errors[0].max(1.0), "{errors:?}");
}

mod closed_loop {
    use crate::fixtures::{shipped_table, step_up, PUSH, TARGET};
    use slipsearch::controller::{Command, Controller};
    use slipsearch::params::{Params, StanceAttitude};
    use slipsearch::rigid::{Contact, Drive, RigidParams, RigidPlant, RigidStart};
    use slipsearch::sim::{
        self, Ground, Plant, PlantEvent, Scenario, SimError, SimResult, Snapshot,
    };

    fn run(scenario: &Scenario) -> SimResult {
        run_with(scenario, false)
    }

    fn run_with(scenario: &Scenario, bias_correction: bool) -> SimResult {
        let table = shipped_table();
        let p = Params::pogox();
        let rigid = RigidParams::pogox_rigid();
        let mut c = p.controller();
        c.bias_correction = bias_correction;
        let r = slipsearch::rigid::run(&p, &rigid, c, table.gains(), scenario).unwrap();
        assert!(!r.fell, "fell: {:?}", r.failure);
        r
    }

    /// With the bias correction the rigid robot meets the figures
    /// against the target itself: 20 s on target, the push back within
    /// 0.1 m/s of 0.5 m/s within three apexes, the step within 5 cm.
    #[test]
    fn with_bias_correction_the_rigid_plant_holds_the_target() {
        let r = run_with(&Scenario::new(20.0, TARGET), true);
        for a in &r.apexes[6..] {
            assert!((a.vx - 0.5).abs() < 0.01, "apex {a:?}");
            assert!((a.z - 1.1).abs() < 0.01, "apex {a:?}");
        }
        let mut s = Scenario::new(12.0, TARGET);
        s.pushes.push(PUSH);
        let r = run_with(&s, true);
        let i = r.apexes.iter().position(|a| a.t > 3.1).unwrap();
        assert!(r.apexes[i].vx - 0.5 > 0.4, "{:?}", r.apexes[i]);
        for a in &r.apexes[i + 1..] {
            assert!((a.vx - 0.5).abs() < 0.1, "{a:?}");
        }
        let mut s = Scenario::new(12.0, TARGET);
        s.ground = step_up();
        let r = run_with(&s, true);
        assert!(r.footholds.iter().any(|f| f[2] == 0.12));
        for a in &r.apexes {
            assert!((a.z - 1.1).abs() < 0.05, "{a:?}");
        }
    }

    /// The steady apex velocity of undisturbed hopping on the rigid plant
    /// (m/s): the SLIP's gains leave it below the target by the S2S model
    /// mismatch (deadbeat: A + B K = 0, so the error settles at δ).
    fn steady(r: &SimResult) -> f64 {
        let tail = &r.apexes[r.apexes.len() - 4..];
        tail.iter().map(|a| a.vx).sum::<f64>() / tail.len() as f64
    }

    #[test]
    fn twenty_seconds_of_hopping_on_the_rigid_plant() {
        let r = run(&Scenario::new(20.0, TARGET));
        assert!(r.t_end >= 20.0 - 1e-9 && r.apexes.len() >= 13);
        let v = steady(&r);
        for a in &r.apexes[2..] {
            assert!((a.z - 1.1).abs() < 0.01, "apex {a:?}");
            assert!((a.vx - v).abs() < 0.01, "apex {a:?}, steady {v}");
        }
        // The mismatch: about 0.06 m/s below the target, and the
        // prediction error says so.
        assert!((0.42..0.46).contains(&v), "steady vx {v}");
        let e = sim::prediction_errors(&r);
        let late = e.steps[4..].iter().map(|s| s.delta[0].unwrap());
        for d in late {
            assert!(
                (d - (v - 0.5)).abs() < 0.02,
                "δ {d}, steady offset {}",
                v - 0.5
            );
        }
        assert!(e.max_abs < 0.08, "{}", e.max_abs);
        assert!(r.max_compression < 0.1);
    }

    /// The SLIP gains on the rigid plant of `p` over 20 s at the target:
    /// the result, and the wall-clock time it took (s).
    fn twenty_seconds(p: &Params) -> (SimResult, f64) {
        let table = shipped_table();
        let rigid = RigidParams::from_slip(p);
        let clock = std::time::Instant::now();
        // The paper's direct measurement, which the figures below were
        // measured with (the default estimator, fitted to the SLIP's
        // flight, moves the tracking stance's speed to 0.393 m/s).
        let r = slipsearch::rigid::run(p, &rigid, p.controller(), table.gains(), &{
            Scenario {
                estimator: slipsearch::controller::Estimator::None,
                ..Scenario::new(20.0, TARGET)
            }
        })
        .unwrap();
        (r, clock.elapsed().as_secs_f64())
    }

    /// Letting the body pivot freely in stance keeps the spin the impact
    /// gave it instead of braking it: a higher steady speed with the same
    /// gains (issue #11 measured 0.371 m/s tracking and ~0.409 m/s without
    /// stance torque at the old inertia (0.030, 0.030, 0.045) kg·m²; at
    /// today's, 0.411 and 0.437).
    #[test]
    fn a_free_stance_keeps_more_forward_speed_than_tracking() {
        let mut speeds = Vec::new();
        for mode in StanceAttitude::ALL {
            let mut p = Params::pogox();
            p.stance_attitude = mode;
            let (r, _) = twenty_seconds(&p);
            assert!(!r.fell, "{mode:?}: {:?}", r.failure);
            for a in &r.apexes[2..] {
                assert!((a.z - 1.1).abs() < 0.01, "{mode:?}: apex {a:?}");
            }
            speeds.push(steady(&r));
        }
        let (free, track) = (speeds[0], speeds[1]);
        eprintln!("steady vx: free {free:.4}, track {track:.4} m/s");
        assert!(free > track + 0.02, "free {free}, track {track}");
        assert!((0.40..0.43).contains(&track), "track {track}");
    }

    /// A foot of 1 g (the leg's joint then stiff, `d/μ` ≈ 15 000 1/s)
    /// hops 20 s on target height without falling, at today's inertia and
    /// at the old one, (0.030, 0.030, 0.045) kg·m², where the first landing
    /// rebounds (the bug of issue #11: there the foot passed through the
    /// floor and the run ended as a fall).
    #[test]
    fn a_light_foot_hops_for_twenty_seconds() {
        let mut p = Params::pogox();
        p.foot_mass = 0.001;
        let (r, wall) = twenty_seconds(&p);
        check_hops(&r);
        eprintln!(
            "foot 1 g: steady vx {:.4} m/s, {wall:.2} s wall",
            steady(&r)
        );
        // The old inertia, through the plant itself to count the rebounds.
        [p.inertia_xx, p.inertia_yy, p.inertia_zz] = [0.030, 0.030, 0.045];
        let rigid = RigidParams::from_slip(&p);
        let s = Scenario::new(20.0, TARGET);
        let start = RigidStart::new([0.0, 0.0, s.start_height], [0.5, 0.0, 0.0], [0.0, 0.0]);
        let mut plant = RigidPlant::new(&rigid, &start, Drive::Attitude, Ground::flat());
        let table = shipped_table();
        let ctl = Controller::new(p.controller(), table.gains(), 0.0).unwrap();
        let r = sim::run_plant(Borrowed(&mut plant), ctl, &s).unwrap();
        check_hops(&r);
        let impacts = plant.impacts();
        assert_eq!(impacts[0].contact, Contact::Rebound, "{:?}", impacts[0]);
        assert_eq!(impacts[1].contact, Contact::Stick, "{:?}", impacts[1]);
        assert!(impacts[1].t - impacts[0].t < 1e-4);
    }

    fn check_hops(r: &SimResult) {
        assert!(!r.fell, "fell: {:?}", r.failure);
        assert!(r.t_end >= 20.0 - 1e-9 && r.apexes.len() >= 13);
        let v = steady(r);
        for a in &r.apexes[2..] {
            assert!((a.z - 1.1).abs() < 0.01, "apex {a:?}");
            assert!((a.vx - v).abs() < 0.01, "apex {a:?}, steady {v}");
        }
    }

    /// A plant run by the tick loop and kept by the caller.
    struct Borrowed<'a>(&'a mut RigidPlant);

    impl Plant for Borrowed<'_> {
        fn snapshot(&self) -> Snapshot {
            self.0.snapshot()
        }
        fn start_tick(
            &mut self,
            cmd: &Command,
            events: &mut Vec<PlantEvent>,
        ) -> Result<(), SimError> {
            self.0.start_tick(cmd, events)
        }
        fn advance(
            &mut self,
            t_end: f64,
            cmd: &Command,
            force: [f64; 2],
            events: &mut Vec<PlantEvent>,
        ) -> Result<(), SimError> {
            self.0.advance(t_end, cmd, force, events)
        }
    }

    #[test]
    fn a_10_n_push_is_recovered_within_three_apexes() {
        let mut s = Scenario::new(12.0, TARGET);
        let base = steady(&run(&s));
        s.pushes.push(PUSH);
        let r = run(&s);
        let i = r.apexes.iter().position(|a| a.t > 3.0).unwrap();
        // The push shows at the first apex, is mostly gone by the second.
        assert!(r.apexes[i].vx - base > 0.4, "{:?}", r.apexes[i]);
        for a in &r.apexes[i + 1..] {
            assert!((a.vx - base).abs() < 0.1, "{a:?} vs steady {base}");
        }
        assert!((r.apexes[i + 2].vx - base).abs() < 0.02);
    }

    #[test]
    fn the_012_m_step_up_keeps_the_apex_within_5_cm() {
        let mut s = Scenario::new(12.0, TARGET);
        s.ground = step_up();
        let r = run(&s);
        assert!(r.footholds.iter().any(|f| f[2] == 0.12));
        for a in &r.apexes {
            assert!((a.z - 1.1).abs() < 0.05, "{a:?}");
        }
    }

    #[test]
    fn the_slip_plant_predicts_itself_better() {
        let table = shipped_table();
        let p = Params::pogox();
        let s = Scenario::new(10.0, TARGET);
        let slip = sim::run(&p, p.controller(), table.gains(), &s).unwrap();
        let e = sim::prediction_errors(&slip);
        let rigid = sim::prediction_errors(&run(&s));
        assert!(e.steps.len() >= 6);
        assert!(e.max_abs < 0.02, "SLIP δ {}", e.max_abs);
        assert!(rigid.max_abs > 5.0 * e.max_abs);
    }
}

/// A spring too soft to carry the robot: the body comes down to the
/// ground, and the run says so instead of sinking through it.
#[test]
fn a_leg_that_folds_is_a_fall() {
    use crate::fixtures::{shipped_table, TARGET};
    use slipsearch::sim::{self, Scenario};
    let table = shipped_table();
    let mut p = slipsearch::params::Params::pogox();
    p.k = 1.0;
    let rigid = RigidParams::from_slip(&p);
    let r = slipsearch::rigid::run(
        &p,
        &rigid,
        p.controller(),
        table.gains(),
        &Scenario::new(3.0, TARGET),
    )
    .unwrap();
    assert!(r.fell);
    assert!(
        matches!(r.failure, Some(sim::SimError::MassOnGround { .. })),
        "{:?}",
        r.failure
    );
    assert!(r.t_end < 1.5);
}

/// The unilateral plastic impact (docs/model.md §12, issue #11): the
/// complementarity problem on random states, and the light foot that
/// rebounds and lands again.
mod impact {
    use super::{command, run_to};
    use crate::util::Rng;
    use nalgebra::{Cholesky, Matrix2, Vector2};
    use slipsearch::params::Params;
    use slipsearch::rigid::{Contact, Drive, RigidParams, RigidPlant, RigidStart};
    use slipsearch::sim::Ground;

    /// Rounding allowed in the impact's velocities, relative to the
    /// largest foot speed involved (the solves are of condition up to
    /// `m_b/m_f` ≈ 2e4 for the lightest foot).
    const ROUNDING: f64 = 1e-10;

    /// Foot masses from the preset's down to a tenth of a gram.
    const FOOT_MASSES: [f64; 4] = [0.1, 0.01, 1e-3, 1e-4];

    /// A random robot state, the leg within a few centimetres of its rest
    /// length `rest`, the robot falling (its foot mostly moving down).
    fn random_start(rng: &mut Rng, rest: f64) -> RigidStart {
        let leg = [rng.uniform(-0.4, 0.4), rng.uniform(-0.3, 0.3)];
        let mut s = RigidStart::new(
            [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), 0.4],
            [
                rng.uniform(-1.5, 1.5),
                rng.uniform(-1.0, 1.0),
                rng.uniform(-3.0, -0.05),
            ],
            leg,
        );
        s.rate = [
            rng.uniform(-4.0, 4.0),
            rng.uniform(-4.0, 4.0),
            rng.uniform(-1.0, 1.0),
        ];
        s.joint = Some(rest + rng.uniform(-0.02, 0.01));
        s.joint_rate = rng.uniform(-1.0, 1.0);
        s
    }

    /// On random states and foot masses: `Λ_z ≥ 0`, `v⁺_t = 0`,
    /// `v⁺_z ≥ 0`, `Λ_z v⁺_z = 0`, no energy gained, each case's loss the
    /// closed form of the proof, the other case inadmissible (so the
    /// solution is the unique one), and the stick case bit for bit the
    /// full-stick formula of eq. 5.
    #[test]
    fn impacts_solve_the_unilateral_complementarity_problem() {
        let mut rng = Rng(0x5eed_1a5d);
        let (mut sticks, mut rebounds) = ([0usize; 4], [0usize; 4]);
        for (n, &mf) in FOOT_MASSES.iter().enumerate() {
            let mut p = Params::pogox();
            p.foot_mass = mf;
            let rp = RigidParams::from_slip(&p);
            let mut tried = 0;
            while sticks[n] + rebounds[n] < 400 {
                tried += 1;
                assert!(tried < 4000, "too few states with the foot moving down");
                let start = random_start(&mut rng, rp.rest_length());
                let plant = RigidPlant::new(&rp, &start, Drive::Passive, Ground::flat());
                let model = plant.model();
                let k = plant.kinematics();
                let v = k.foot_velocity();
                if v.z >= 0.0 {
                    continue;
                }
                let out = model.impact(&k).unwrap();
                // The foot's velocity after, from ν⁺ through J_f.
                let vp = k.jf * out.nu;
                let scale = v.norm();
                let tol = ROUNDING * scale;
                let lambda = out.impulse;
                assert!(lambda.z >= 0.0, "Λ_z = {} < 0", lambda.z);
                assert!(vp.x.hypot(vp.y) <= tol, "sliding after: {vp:?}");
                assert!(vp.z >= -tol, "foot still sinking: {vp:?}");
                assert!(
                    (lambda.z * vp.z).abs() <= tol * lambda.norm(),
                    "Λ_z v⁺_z = {:e}",
                    lambda.z * vp.z
                );
                // An independent W, from an explicit inverse of M.
                let m = model.mass_matrix(&k);
                let w = k.jf * m.try_inverse().unwrap() * k.jf.transpose();
                let kinetic = |nu: &slipsearch::rigid::model::Nu| 0.5 * nu.dot(&(m * nu));
                let loss = kinetic(&k.nu) - kinetic(&out.nu);
                let wtt = Matrix2::new(w[(0, 0)], w[(0, 1)], w[(1, 0)], w[(1, 1)]);
                let vt = Vector2::new(v.x, v.y);
                let wtt_inv_vt = wtt.try_inverse().unwrap() * vt;
                // The normal velocity the purely tangential impulse leaves,
                // and the full-stick impulse.
                let v_tilde = v.z - (w[(2, 0)] * wtt_inv_vt.x + w[(2, 1)] * wtt_inv_vt.y);
                let full = -(w.try_inverse().unwrap() * v);
                let e_scale = kinetic(&k.nu);
                match out.contact {
                    Contact::Stick => {
                        sticks[n] += 1;
                        assert!(vp.norm() <= tol, "{vp:?}");
                        assert!(v_tilde <= tol, "a rebound was admissible: ṽ_z = {v_tilde}");
                        let want = 0.5 * v.dot(&(w.try_inverse().unwrap() * v));
                        assert!((loss - want).abs() <= 1e-8 * e_scale, "{loss} vs {want}");
                        // The old full-stick formula, bit for bit.
                        let chol = Cholesky::new(m).unwrap();
                        let minv_jt = chol.solve(&k.jf.transpose());
                        let old = Cholesky::new(k.jf * minv_jt)
                            .unwrap()
                            .solve(&-(k.jf * k.nu));
                        assert_eq!(lambda, old);
                        assert_eq!(out.nu, k.nu + minv_jt * old);
                    }
                    Contact::Rebound => {
                        rebounds[n] += 1;
                        assert_eq!(lambda.z, 0.0);
                        assert!(vp.z > 0.0, "{vp:?}");
                        assert!((vp.z - v_tilde).abs() <= tol, "{} vs {v_tilde}", vp.z);
                        assert!(full.z < 0.0, "a stick was admissible: Λ*_z = {}", full.z);
                        let want = 0.5 * vt.dot(&wtt_inv_vt);
                        assert!((loss - want).abs() <= 1e-8 * e_scale, "{loss} vs {want}");
                        let lt = -wtt_inv_vt;
                        let got = Vector2::new(lambda.x, lambda.y);
                        assert!((got - lt).norm() <= 1e-8 * lt.norm(), "{got:?} vs {lt:?}");
                    }
                }
                assert!(loss >= -1e-12 * e_scale, "energy gained: {loss:e} J");
            }
        }
        eprintln!("sticks {sticks:?}, rebounds {rebounds:?} for foot masses {FOOT_MASSES:?}");
        // Both cases are exercised, the rebound the more often the lighter
        // the foot.
        assert!(sticks.iter().all(|&s| s > 50), "{sticks:?}");
        assert!(
            rebounds[2] > 20 && rebounds[3] > rebounds[0],
            "{rebounds:?}"
        );
    }

    /// A foot of a tenth of a gram landing from the nominal apex: stopping
    /// it outright would take a pull from the ground (the across-leg part
    /// of the impulse, which stops the body's swing about the foot, points
    /// down), so it rebounds, lands again microseconds later, and after a
    /// few ever smaller rebounds sticks — found each time as a crossing of
    /// the touchdown guard from above. The foot never sinks into the
    /// ground, no impact gains energy.
    #[test]
    fn a_light_foot_rebounds_and_lands_again() {
        let mut p = Params::pogox();
        p.foot_mass = 1e-4;
        let rp = RigidParams::from_slip(&p);
        let u = 0.036;
        let (roll, pitch) = slipsearch::controller::attitude([u, 0.0]);
        let start = RigidStart::new([0.0, 0.0, 1.1], [0.5, 0.0, 0.0], [u, 0.0]);
        let mut plant = RigidPlant::new(&rp, &start, Drive::Attitude, Ground::flat());
        let mut deepest: f64 = 0.0;
        run_to(&mut plant, 0.7, &command(15.25, roll, pitch), |pl| {
            deepest = deepest.min(pl.kinematics().foot.z);
        });
        assert!(plant.pin().is_some(), "not in stance at 0.7 s");
        let impacts = plant.impacts();
        let (last, rebounds) = impacts.split_last().unwrap();
        assert!(rebounds.len() >= 2, "{impacts:#?}");
        assert_eq!(last.contact, Contact::Stick, "{last:?}");
        assert!(last.foot_speed <= 1e-12, "{last:?}");
        for (i, r) in rebounds.iter().enumerate() {
            assert_eq!(r.contact, Contact::Rebound, "{r:?}");
            assert_eq!(r.impulse[2], 0.0);
            let [vx, vy, vz] = r.foot_velocity;
            assert!(vz > 0.0 && vx.hypot(vy) <= 1e-12, "{r:?}");
            // Each landing follows within 0.1 ms and is gentler.
            let next = &impacts[i + 1];
            assert!(next.t - r.t < 1e-4, "{r:?} then {next:?}");
            assert!(next.foot_velocity_before[2].abs() < r.foot_velocity_before[2].abs());
        }
        for i in impacts {
            assert!(i.energy[1] <= i.energy[0], "{i:?}");
        }
        // At most the guard's allowances below the level (nanometres).
        assert!(deepest > -2e-9, "the foot sank to {deepest:e} m");
    }
}

/// The rotors in stance (docs/model.md §12): with `stance_attitude =
/// free` no torque from touchdown to liftoff, so the body pivots freely
/// about the foot.
mod stance_attitude {
    use super::command;
    use nalgebra::{Matrix3, Vector3};
    use slipsearch::params::{Params, StanceAttitude};
    use slipsearch::rigid::{Drive, RigidParams, RigidPlant, RigidStart};
    use slipsearch::sim::{Ground, Plant, PlantEvent};

    /// One stance sample: time, angular momentum about the pin, the
    /// gravity moment about it, the attitude `R_WB`, the rotor torque (body
    /// axes), the rotor thrusts and the attitude loop's integral.
    struct Sample {
        t: f64,
        h: Vector3<f64>,
        gravity: Vector3<f64>,
        r: Matrix3<f64>,
        torque: Vector3<f64>,
        thrusts: [f64; 4],
        integral: [f64; 3],
    }

    /// What one landing from the apex (1.1 m, 0.5 m/s, the leg held at
    /// 0.1 rad by a constant command) gives in stance, sampled every
    /// 0.1 ms, the command renewed every 5 ms; and the integral 10 ms after
    /// liftoff.
    fn stance(mode: StanceAttitude) -> (Vec<Sample>, f64, [f64; 3]) {
        let mut p = Params::pogox();
        p.stance_attitude = mode;
        let rp = RigidParams::from_slip(&p);
        let u = 0.1;
        let (roll, pitch) = slipsearch::controller::attitude([u, 0.0]);
        let cmd = command(15.25, roll, pitch);
        let start = RigidStart::new([0.0, 0.0, 1.1], [0.5, 0.0, 0.0], [u, 0.0]);
        let mut plant = RigidPlant::new(&rp, &start, Drive::Attitude, Ground::flat());
        let (mb, mf, g) = (rp.body_mass, rp.foot_mass, rp.g);
        let mut events = Vec::new();
        let mut samples = Vec::new();
        let mut t_td = None;
        let mut t_lo = None;
        for i in 1..12_000 {
            let t = i as f64 * 1e-4;
            if i % 50 == 1 {
                plant.start_tick(&cmd, &mut events).unwrap();
            }
            plant.advance(t, &cmd, [0.0; 2], &mut events).unwrap();
            for e in &events {
                match *e {
                    PlantEvent::Touchdown { t, .. } if t_td.is_none() => t_td = Some(t),
                    PlantEvent::Liftoff { t, .. } if t_lo.is_none() => t_lo = Some(t),
                    _ => {}
                }
            }
            if let (Some(lo), true) = (t_lo, samples.len() > 10) {
                if t > lo + 0.01 {
                    let integral = plant.attitude_loop().integral();
                    return (samples, t_td.unwrap(), integral);
                }
                continue;
            }
            if let Some(pin) = plant.pin() {
                let model = plant.model();
                let k = plant.kinematics();
                let (l, h0) = model.momentum(plant.state());
                let (_, tau) = plant.rotors().wrench(&rp.airframe);
                samples.push(Sample {
                    t,
                    h: h0 - pin.cross(&l),
                    gravity: (k.body - pin).cross(&(Vector3::z() * (-mb * g)))
                        + (k.foot - pin).cross(&(Vector3::z() * (-mf * g))),
                    r: k.r,
                    torque: Vector3::from(tau),
                    thrusts: plant.rotors().thrusts,
                    integral: plant.attitude_loop().integral(),
                });
            }
        }
        panic!("no liftoff");
    }

    /// `ΔH_pin − ∫ moments dt` over the stance samples (trapezoid rule):
    /// gravity alone, or gravity and the rotor torque `R τ` (τ held over
    /// each 0.1 ms chunk as it is at its end: the loop updates at the start
    /// of a chunk). Thrust acts at the body's CoM along the leg, so it has
    /// no moment about the pin; the ground force acts at the pin.
    fn balance(s: &[Sample], with_torque: bool) -> Vector3<f64> {
        let mut integral = Vector3::zeros();
        for w in s.windows(2) {
            let dt = w[1].t - w[0].t;
            integral += (w[0].gravity + w[1].gravity) * (0.5 * dt);
            if with_torque {
                integral += (w[0].r + w[1].r) * w[1].torque * (0.5 * dt);
            }
        }
        s.last().unwrap().h - s[0].h - integral
    }

    #[test]
    fn a_free_stance_gives_no_rotor_torque_and_the_body_pivots_freely() {
        let (free, t_td, after) = stance(StanceAttitude::Free);
        let (track, _, _) = stance(StanceAttitude::Track);
        assert!(free.len() > 500 && track.len() > 500);
        // Free: four equal thrusts (the commanded total), hence no torque,
        // from the touchdown itself — the first stance sample comes before
        // the attitude loop's next period.
        assert!(
            free[0].t <= (t_td / 1e-3).ceil() * 1e-3,
            "{} {t_td}",
            free[0].t
        );
        for s in &free {
            assert!(
                s.thrusts.iter().all(|&f| f == s.thrusts[0]),
                "{:?}",
                s.thrusts
            );
            assert_eq!(s.thrusts.iter().sum::<f64>(), 15.25);
            assert_eq!(s.torque, Vector3::zeros());
            // The integral is frozen...
            assert_eq!(s.integral, free[0].integral);
        }
        // ...and runs again after liftoff.
        assert_ne!(after, free[0].integral);
        // The angular momentum about the pin changes by the gravity moment
        // alone (to the trapezoid's error, ~1e-8 N·m·s at 0.1 ms).
        let r = balance(&free, false);
        assert!(r.norm() < 1e-6, "free: ΔH − ∫M dt = {r:?}");
        // Track: the loop brakes the body's pivot, by a torque that the
        // same balance sees (and accounts for once the torque is in it).
        assert!(track.iter().any(|s| s.thrusts[0] != s.thrusts[1]));
        assert!(track.iter().any(|s| s.integral != track[0].integral));
        let r = balance(&track, false);
        assert!(r.norm() > 1e-3, "track: ΔH − ∫M dt = {r:?}");
        let r = balance(&track, true);
        assert!(r.norm() < 1e-6, "track: ΔH − ∫(M + τ) dt = {r:?}");
        eprintln!(
            "ΔH_y: free {:.6}, track {:.6} N·m·s; balance: free {:.1e}, track {:.1e} \
             without τ, {:.1e} with",
            free.last().unwrap().h.y - free[0].h.y,
            track.last().unwrap().h.y - track[0].h.y,
            balance(&free, false).norm(),
            balance(&track, false).norm(),
            balance(&track, true).norm()
        );
    }
}

/// Every rigid-plant key of `Params` reaches `RigidParams`; the preset is
/// the documented one and valid; validation refuses moments that no body
/// has.
#[test]
fn rigid_params_come_from_the_parameter_keys() {
    use slipsearch::params::{Params, StanceAttitude};
    let preset = RigidParams::pogox_rigid();
    preset.validate().unwrap();
    assert_eq!(preset.inertia, [0.013, 0.013, 0.010]);
    assert_eq!((preset.body_mass, preset.foot_mass), (2.4, 0.1));
    assert_eq!(preset.stance_attitude, StanceAttitude::Free);
    let mut p = Params::pogox();
    for set in [
        "m=3",
        "foot_mass=0.25",
        "inertia_xx=0.011",
        "inertia_yy=0.017",
        "inertia_zz=0.021",
        "rotor_arm=0.2",
        "rotor_min=0.5",
        "rotor_max=8",
        "rotor_c_tau=0.02",
        "attitude_rate=400",
        "attitude_kp=100",
        "attitude_kd=20",
        "attitude_ki=300",
        "stance_attitude=track",
    ] {
        p.apply_set(set).unwrap();
    }
    p.validate().unwrap();
    let r = RigidParams::from_slip(&p);
    r.validate().unwrap();
    assert_eq!((r.body_mass, r.foot_mass), (3.0 - 0.25, 0.25));
    assert_eq!(r.inertia, [0.011, 0.017, 0.021]);
    let a = r.airframe;
    assert_eq!(
        (a.arm, a.rotor_min, a.rotor_max, a.c_tau),
        (0.2, 0.5, 8.0, 0.02)
    );
    let g = r.attitude;
    assert_eq!((g.rate_hz, g.kp, g.kd, g.ki), (400.0, 100.0, 20.0, 300.0));
    assert_eq!(r.stance_attitude, StanceAttitude::Track);
    // A rod-like body: I_zz above I_xx + I_yy is no rigid body.
    let mut bad = preset;
    bad.inertia = [0.01, 0.01, 0.0201];
    let e = bad.validate().unwrap_err();
    assert_eq!((e.field, e.value), ("inertia[2]", 0.0201));
    assert!(e.to_string().contains("triangle inequality"), "{e}");
}
