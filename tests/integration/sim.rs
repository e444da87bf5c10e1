//! The closed loop does what the paper claims (issue #4's figures, planar
//! unless said, `pogox`, target 1.1 m and 0.5 m/s), and the plant is the
//! model: analytic flight, energy conserved without damping and thrust,
//! convergence to the Poincaré map as the tick rate grows, symmetry.

use slipsearch::controller::{Command, Flags, Phase, Target};
use slipsearch::model::map::PoincareMap;
use slipsearch::params::Params;
use slipsearch::sim::{
    self, ApexRecord, Ground, GroundStep, Noise, Plant, PlantEvent, Push, Retarget, Scenario,
    ScenarioField, SimResult, SlipPlant,
};

use crate::fixtures::{shipped_table, step_up, APEX, H_D, PUSH, TARGET};

fn run(scenario: &Scenario, spatial: bool) -> SimResult {
    let p = Params::pogox();
    let mut c = p.controller();
    c.lateral = spatial;
    let t = shipped_table();
    let r = sim::run(&p, c, t.gains(), scenario).unwrap();
    assert!(!r.fell, "fell: {:?}", r.failure);
    r
}

/// Index of the first apex after time `t`.
fn first_apex_after(apexes: &[ApexRecord], t: f64) -> usize {
    apexes
        .iter()
        .position(|a| a.t > t)
        .expect("an apex after t")
}

#[test]
fn steady_hopping_holds_the_target() {
    let r = run(&Scenario::new(10.0, TARGET), false);
    assert!(r.apexes.len() >= 6);
    for a in &r.apexes[2..] {
        assert!(
            (a.vx - 0.5).abs() < 0.01,
            "apex at {:.2} s: vx {}",
            a.t,
            a.vx
        );
        assert!((a.z - 1.1).abs() < 0.01, "apex at {:.2} s: z {}", a.t, a.z);
    }
    assert!(r.max_compression < Params::pogox().s_max);
    assert_eq!(r.flags, Default::default());
}

#[test]
fn a_push_in_flight_is_recovered_by_the_second_apex() {
    let mut sc = Scenario::new(10.0, TARGET);
    sc.pushes.push(PUSH);
    sc.record = true;
    let r = run(&sc, false);
    // The push falls in flight.
    for s in &r.samples {
        if (3.0..3.1).contains(&s.plant.t) {
            assert_ne!(
                s.plant.phase,
                Phase::Stance,
                "push during stance at {}",
                s.plant.t
            );
        }
    }
    let k = first_apex_after(&r.apexes, 3.1);
    // It did disturb the hop (1 N·s on 2.5 kg, amplified by A ≈ 2) …
    assert!((r.apexes[k].vx - 0.5).abs() > 0.2, "{:?}", r.apexes[k]);
    // … and the second apex after it is back on target.
    for a in &r.apexes[k + 1..] {
        assert!(
            (a.vx - 0.5).abs() < 0.05,
            "apex at {:.2} s: vx {}",
            a.t,
            a.vx
        );
    }
}

#[test]
fn a_step_up_keeps_the_world_apex_height() {
    let mut sc = Scenario::new(10.0, TARGET);
    sc.ground = step_up();
    sc.record = true;
    let r = run(&sc, false);
    let k = r.apexes.iter().position(|a| a.x > 2.0).unwrap();
    assert!(r.apexes.len() > k + 3);
    for a in &r.apexes[k + 1..] {
        assert!(
            (a.z - 1.1).abs() < 0.02,
            "apex at x = {:.2} m: z {}",
            a.x,
            a.z
        );
        assert!(
            (a.vx - 0.5).abs() < 0.05,
            "apex at x = {:.2} m: vx {}",
            a.x,
            a.vx
        );
    }
    // It stands on the step: the controller's foothold is the step's top.
    let last = r.decisions.last().unwrap();
    assert!((last.z_g - 0.12).abs() < 0.01, "{}", last.z_g);
    assert_eq!(r.samples.last().unwrap().plant.ground, 0.12);
}

#[test]
fn a_step_down_is_absorbed_too() {
    let mut sc = Scenario::new(10.0, TARGET);
    sc.ground = Ground::new(vec![GroundStep { x: 2.0, rise: -0.1 }]).unwrap();
    let r = run(&sc, false);
    let k = r.apexes.iter().position(|a| a.x > 2.0).unwrap();
    for a in &r.apexes[k + 1..] {
        assert!(
            (a.z - 1.1).abs() < 0.02 && (a.vx - 0.5).abs() < 0.05,
            "{a:?}"
        );
    }
}

#[test]
fn sideways_push_in_3d_is_recovered() {
    let mut sc = Scenario::new(10.0, TARGET);
    sc.pushes.push(Push {
        force: [0.0, 10.0],
        ..PUSH
    });
    let r = run(&sc, true);
    let k = first_apex_after(&r.apexes, 3.1);
    assert!(r.apexes[k].vy.abs() > 0.2, "{:?}", r.apexes[k]);
    for a in &r.apexes[k + 1..] {
        assert!(a.vy.abs() < 0.05, "apex at {:.2} s: vy {}", a.t, a.vy);
        assert!(
            (a.vx - 0.5).abs() < 0.05,
            "apex at {:.2} s: vx {}",
            a.t,
            a.vx
        );
    }
}

#[test]
fn a_diagonal_target_is_tracked_in_3d() {
    let target = Target {
        h_d: 1.1,
        v_x: 0.4,
        v_y: 0.3,
    };
    let r = run(&Scenario::new(10.0, target), true);
    for a in &r.apexes[2..] {
        assert!((a.vx - 0.4).abs() < 0.01, "{a:?}");
        assert!((a.vy - 0.3).abs() < 0.01, "{a:?}");
        assert!((a.z - 1.1).abs() < 0.01, "{a:?}");
    }
}

/// Sixty seconds with a 20 ms lag and noise, for each of six noise seeds:
/// no fall, and the apex velocity averaged over the six runs within 0.05
/// m/s of the target. (One run's mean is one draw: over seeds 1–6 the runs'
/// means spread over 0.44–0.49 m/s with `--estimator none`, 0.492–0.498
/// with the default estimator and its lag model, and a change of the gains in their seventh
/// digit moved a single run's by 0.02, so one seed alone sat on the bound.)
#[test]
fn sixty_seconds_with_lag_and_noise_without_falling() {
    let mut means = Vec::new();
    for seed in 1..=6 {
        let mut sc = Scenario::new(60.0, TARGET);
        sc.lag = 0.02;
        sc.noise = Noise {
            position: 0.005,
            velocity: 0.05,
            seed,
        };
        let r = run(&sc, false);
        assert!((r.t_end - 60.0).abs() < 1e-9);
        assert!(r.apexes.len() > 30);
        means.push(r.apexes.iter().map(|a| a.vx).sum::<f64>() / r.apexes.len() as f64);
    }
    let mean = means.iter().sum::<f64>() / means.len() as f64;
    assert!(
        (mean - 0.5).abs() < 0.05,
        "mean apex velocity {mean} ({means:?})"
    );
}

#[test]
fn a_target_change_is_reached_within_three_hops() {
    let mut sc = Scenario::new(15.0, Target { v_x: 0.0, ..TARGET });
    sc.retargets.push(Retarget {
        t: 2.0,
        v_x: 1.0,
        v_y: 0.0,
    });
    let r = run(&sc, false);
    let k = first_apex_after(&r.apexes, 2.0);
    // The apex after the change decides the first hop towards 1 m/s; the
    // third apex after the change ends the third hop.
    for a in &r.apexes[k + 2..] {
        assert!(
            (a.vx - 1.0).abs() < 0.05,
            "apex at {:.2} s: vx {}",
            a.t,
            a.vx
        );
    }
}

#[test]
fn the_controller_sees_the_plant_phase_at_every_tick() {
    let mut sc = Scenario::new(10.0, TARGET);
    sc.record = true;
    sc.pushes.push(PUSH);
    let r = run(&sc, false);
    for s in &r.samples {
        assert_eq!(s.command.phase, s.plant.phase, "at {} s", s.plant.t);
    }
}

/// Planar is the 3-D model without lateral motion: with no lateral target
/// or push the 3-D run stays in the plane exactly and agrees with the
/// planar one.
#[test]
fn three_d_without_lateral_motion_is_planar() {
    let mut sc = Scenario::new(10.0, TARGET);
    sc.pushes.push(PUSH);
    sc.record = true;
    let flat = run(&sc, false);
    let spatial = run(&sc, true);
    for s in &spatial.samples {
        assert_eq!(s.plant.position[1], 0.0);
        assert_eq!(s.plant.velocity[1], 0.0);
        assert_eq!(s.command.roll, 0.0);
    }
    assert_eq!(flat.apexes.len(), spatial.apexes.len());
    for (a, b) in flat.apexes.iter().zip(&spatial.apexes) {
        assert!(
            (a.vx - b.vx).abs() < 1e-8 && (a.z - b.z).abs() < 1e-8,
            "{a:?} vs {b:?}"
        );
    }
}

/// Mirror symmetry: the target −v gives the mirrored run (the table is
/// mirror-symmetric to about 1e-10).
#[test]
fn the_mirrored_target_gives_the_mirrored_run() {
    let fwd = run(&Scenario::new(6.0, TARGET), false);
    let back = run(
        &Scenario::new(
            6.0,
            Target {
                v_x: -0.5,
                ..TARGET
            },
        ),
        false,
    );
    assert_eq!(fwd.apexes.len(), back.apexes.len());
    for (a, b) in fwd.apexes.iter().zip(&back.apexes) {
        assert!(
            (a.vx + b.vx).abs() < 1e-6 && (a.x + b.x).abs() < 1e-6,
            "{a:?} vs {b:?}"
        );
        assert!((a.z - b.z).abs() < 1e-8);
    }
}

#[test]
fn runs_are_deterministic_per_seed() {
    let mut sc = Scenario::new(5.0, TARGET);
    sc.noise = Noise {
        position: 0.005,
        velocity: 0.05,
        seed: 7,
    };
    let a = run(&sc, false);
    assert_eq!(a, run(&sc, false));
    sc.noise.seed = 8;
    assert_ne!(a.apexes, run(&sc, false).apexes);
}

fn command(thrust: f64, leg: [f64; 2]) -> Command {
    Command {
        thrust,
        roll: leg[1],
        pitch: leg[0],
        yaw: 0.0,
        leg,
        phase: Phase::Descent,
        flags: Flags::default(),
    }
}

/// With no thrust the plant falls ballistically, and touches down where
/// the rest-length foot meets the ground: `z − l0 cos θ = 0`.
#[test]
fn plant_flight_is_ballistic_and_touches_down_on_time() {
    let p = Params::pogox();
    let theta = 0.1_f64;
    let mut plant = SlipPlant::new(&p, 1.1, [0.5, 0.2], 0.0, Ground::flat());
    let mut events = Vec::new();
    let cmd = command(0.0, [theta, 0.0]);
    plant.start_tick(&cmd, &mut events).unwrap();
    plant.advance(0.2, &cmd, [0.0; 2], &mut events).unwrap();
    let s = plant.snapshot();
    let t: f64 = 0.2;
    assert!((s.position[2] - (1.1 - 0.5 * p.g * t * t)).abs() < 1e-12);
    assert!((s.position[0] - 0.5 * t).abs() < 1e-12 && (s.position[1] - 0.2 * t).abs() < 1e-12);
    assert!(events.is_empty());
    plant.advance(1.0, &cmd, [0.0; 2], &mut events).unwrap();
    let t_td = (2.0 * (1.1 - p.l0 * theta.cos()) / p.g).sqrt();
    let td = events
        .iter()
        .find_map(|e| match e {
            PlantEvent::Touchdown { t, foot, .. } => Some((*t, *foot)),
            _ => None,
        })
        .unwrap();
    assert!((td.0 - t_td).abs() < 1e-10, "{} vs {t_td}", td.0);
    assert!((td.1[0] - (0.5 * t_td + p.l0 * theta.sin())).abs() < 1e-9);
    assert_eq!(td.1[2], 0.0);
}

/// Without damping and thrust the SLIP is conservative: the energy
/// `½ m |v|² + m g z + ½ k (l0 − l)²` is the same before and after stance.
#[test]
fn plant_conserves_energy_without_damping_and_thrust() {
    let mut p = Params::pogox();
    p.d = 0.0;
    p.f_min = 0.0;
    let mut plant = SlipPlant::new(&p, 1.0, [0.8, -0.3], 0.0, Ground::flat());
    let energy = |s: &sim::Snapshot| {
        let v2: f64 = s.velocity.iter().map(|v| v * v).sum();
        0.5 * p.m * v2 + p.m * p.g * s.position[2] + 0.5 * p.k * s.compression.powi(2)
    };
    let e0 = energy(&plant.snapshot());
    let mut events = Vec::new();
    let mut t = 0.0;
    let mut worst: f64 = 0.0;
    while t < 0.9 {
        t += 0.005;
        let cmd = command(0.0, [0.12, -0.05]);
        plant.start_tick(&cmd, &mut events).unwrap();
        plant.advance(t, &cmd, [0.0; 2], &mut events).unwrap();
        worst = worst.max((energy(&plant.snapshot()) - e0).abs());
    }
    assert!(events
        .iter()
        .any(|e| matches!(e, PlantEvent::Liftoff { .. })));
    assert!(worst < 1e-7 * e0, "energy drifted by {worst} J of {e0}");
}

/// As the tick rate grows the sampled loop's hop approaches the continuous
/// model's Poincaré map (with `p = 0` both use the same CLF solution; the
/// sampling errors are O(1/rate)).
#[test]
fn the_sampled_loop_converges_to_the_map() {
    let mut p = Params::pogox();
    p.p = 0.0;
    let t = shipped_table();
    let error = |rate: f64| {
        let mut c = p.controller();
        c.rate_hz = rate;
        let sc = Scenario::new(1.45, TARGET);
        let r = sim::run(&p, c, t.gains(), &sc).unwrap();
        let u = r.decisions[0].u[0];
        let want = PoincareMap::new(p).step(APEX, u, H_D).unwrap();
        let a = r.apexes[0];
        (a.z - want.z_next).abs().max((a.vx - want.v_next).abs())
    };
    // First order: ten times the rate, a tenth of the error (measured:
    // 1.9e-3, 1.9e-4, 1.9e-5 m/s at 200 Hz, 2 kHz, 20 kHz).
    let (slow, coarse, fine) = (error(200.0), error(2_000.0), error(20_000.0));
    assert!(fine < 5e-5, "{fine}");
    for (a, b) in [(slow, coarse), (coarse, fine)] {
        assert!(b < a / 5.0 && b > a / 20.0, "{slow} → {coarse} → {fine}");
    }
}

#[test]
fn bad_scenarios_are_refused() {
    let p = Params::pogox();
    let t = shipped_table();
    let c = p.controller();
    let cases: Vec<(Scenario, ScenarioField)> = vec![
        (Scenario::new(0.0, TARGET), ScenarioField::Duration),
        (Scenario::new(f64::NAN, TARGET), ScenarioField::Duration),
        (
            Scenario {
                lag: -1.0,
                ..Scenario::new(1.0, TARGET)
            },
            ScenarioField::Lag,
        ),
        (
            Scenario {
                lag_model: Some(f64::NAN),
                ..Scenario::new(1.0, TARGET)
            },
            ScenarioField::LagModel,
        ),
        (
            Scenario {
                pushes: vec![Push {
                    force: [1.0, 0.0],
                    start: 1.0,
                    duration: 0.0,
                }],
                ..Scenario::new(1.0, TARGET)
            },
            ScenarioField::Push,
        ),
        (
            Scenario::new(1.0, Target { v_y: 0.3, ..TARGET }),
            ScenarioField::Dimension,
        ),
    ];
    for (sc, what) in cases {
        let e = sim::run(&p, c, t.gains(), &sc).unwrap_err();
        // The library names the quantity; the command line adds its option.
        assert_eq!(e.field(), Some(what), "{e}");
    }
    assert!(Ground::new(vec![
        GroundStep { x: 1.0, rise: 0.1 },
        GroundStep { x: 1.0, rise: 0.1 }
    ])
    .is_err());
}

/// A step too high to clear: the foot strikes its riser and the run ends
/// as a fall, with the reason.
#[test]
fn a_wall_is_a_fall_with_its_reason() {
    let p = Params::pogox();
    let t = shipped_table();
    let mut sc = Scenario::new(10.0, TARGET);
    sc.ground = Ground::new(vec![GroundStep { x: 1.0, rise: 1.0 }]).unwrap();
    let r = sim::run(&p, p.controller(), t.gains(), &sc).unwrap();
    assert!(r.fell);
    let why = r.failure.unwrap().to_string();
    assert!(why.contains("riser"), "{why}");
    assert!(r.t_end < 10.0);
}

/// A push too strong to recover from ends the run as a fall with its
/// reason (here the push ends a rounding error before a tick, 3.0 + 0.3 ≠
/// 3.3 in floating point, which once stalled the plant).
#[test]
fn an_unrecoverable_push_is_a_fall_not_a_hang() {
    let p = Params::pogox();
    let t = shipped_table();
    let mut sc = Scenario::new(10.0, TARGET);
    sc.pushes.push(Push {
        force: [100.0, 0.0],
        start: 3.0,
        duration: 0.3,
    });
    let r = sim::run(&p, p.controller(), t.gains(), &sc).unwrap();
    assert!(r.fell);
    let why = r.failure.unwrap();
    assert!(
        matches!(why, sim::SimError::ApexBelowTouchdown { .. }),
        "{why}"
    );
    assert!(r.t_end > 3.0 && r.t_end < 4.0);
}

/// Wherever the step's edge falls relative to the hops, every touchdown is
/// on the ground under the foot (the leg's jump at a tick can carry the
/// foot over the edge), and a run either climbs or strikes the riser.
#[test]
fn footholds_are_on_the_ground_wherever_the_step_is() {
    let p = Params::pogox();
    let t = shipped_table();
    let mut strikes = 0;
    for i in 0..100 {
        for rise in [0.12, -0.1] {
            let x = 1.9 + 0.004 * i as f64;
            let mut sc = Scenario::new(8.0, TARGET);
            sc.ground = Ground::new(vec![GroundStep { x, rise }]).unwrap();
            let r = sim::run(&p, p.controller(), t.gains(), &sc).unwrap();
            for f in &r.footholds {
                assert_eq!(f[2], sc.ground.level(f[0]), "step at {x}: foothold {f:?}");
            }
            match r.failure {
                None => assert!(r.footholds.iter().any(|f| f[2] == rise), "step at {x}"),
                Some(sim::SimError::RiserStrike { .. }) => strikes += 1,
                Some(e) => panic!("step {rise} at {x}: {e}"),
            }
        }
    }
    eprintln!("{strikes} riser strikes in 200 runs");
    assert!(strikes < 20, "{strikes} riser strikes in 200 runs");
}

#[test]
fn runs_too_long_or_starting_in_the_ground_are_refused() {
    let p = Params::pogox();
    let t = shipped_table();
    let mut c = p.controller();
    let low = Scenario::new(1.0, Target { h_d: 0.3, ..TARGET });
    let e = sim::run(&p, c, t.gains(), &low).unwrap_err();
    assert!(e.to_string().contains("touchdown height"), "{e}");
    let mut long = Scenario::new(1e5, TARGET);
    long.record = true;
    let e = sim::run(&p, c, t.gains(), &long).unwrap_err();
    assert!(e.to_string().contains("ticks"), "{e}");
    c.rate_hz = 1e9;
    let e = sim::run(&p, c, t.gains(), &Scenario::new(10.0, TARGET)).unwrap_err();
    assert!(e.to_string().contains("ticks"), "{e}");
}

/// The bias correction removes the sampled loop's own small offset on the
/// SLIP plant (1.6e-3 m/s at 200 Hz) and leaves a push recovery as fast.
#[test]
fn bias_correction_removes_the_steady_offset() {
    let p = Params::pogox();
    let t = shipped_table();
    let mut c = p.controller();
    c.bias_correction = true;
    let mut sc = Scenario::new(12.0, TARGET);
    sc.pushes.push(PUSH);
    let r = sim::run(&p, c, t.gains(), &sc).unwrap();
    let k = first_apex_after(&r.apexes, 3.1);
    assert!(
        (r.apexes[k + 1].vx - 0.5).abs() < 0.05,
        "{:?}",
        r.apexes[k + 1]
    );
    for a in &r.apexes[k + 3..] {
        assert!((a.vx - 0.5).abs() < 2e-4, "{a:?}");
    }
    let plain = run(&Scenario::new(12.0, TARGET), false);
    let last = plain.apexes.last().unwrap();
    assert!((last.vx - 0.5).abs() > 1e-3, "{last:?}");
}
