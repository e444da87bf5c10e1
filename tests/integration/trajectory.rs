//! A sampled hop against momentum balance: over one periodic step the
//! ground force and the thrust together carry the weight and leave the
//! horizontal momentum unchanged.

use slipsearch::model::map::PoincareMap;
use slipsearch::model::phases::Phase;
use slipsearch::model::trajectory::sample_step;
use slipsearch::params::Params;

use crate::fixtures::{solve_orbit, H_D, REQUEST};

#[test]
fn impulses_balance_over_a_periodic_hop() {
    let p = Params::pogox();
    let mut map = PoincareMap::new(p);
    let o = solve_orbit(&mut map, REQUEST).unwrap();
    let dt = 1e-5;
    let (report, samples) = sample_step(&mut map, o.apex(), o.u_star, H_D, dt).unwrap();
    // Phases in order, time on the grid.
    let order = |ph: Phase| match ph {
        Phase::Descent => 0,
        Phase::Stance => 1,
        Phase::Ascent => 2,
    };
    assert!(samples
        .windows(2)
        .all(|w| order(w[0].phase) <= order(w[1].phase)));
    assert!(samples
        .windows(2)
        .all(|w| (w[1].t - w[0].t - dt).abs() < 1e-12));
    let total = report.t_descent + report.t_stance + report.t_ascent;
    assert!((samples.last().unwrap().t - total).abs() <= dt);
    // Rectangle-rule impulses (force jumps at touchdown and liftoff limit
    // the rule to O(dt)).
    let (mut jz, mut jx) = (0.0, 0.0);
    for s in &samples {
        jz += (s.ground_force[1] + s.thrust * s.theta.cos()) * dt;
        jx += (s.ground_force[0] - s.thrust * s.theta.sin()) * dt;
    }
    let weight = p.m * p.g * total;
    assert!((jz - weight).abs() < 1e-3 * weight, "{jz} vs {weight}");
    // Horizontal: the velocity returns to v_d.
    assert!(jx.abs() < 1e-3 * weight, "{jx}");
    // The foot pushes, never pulls, and only in stance.
    for s in &samples {
        match s.phase {
            Phase::Stance => assert!(s.ground_force[1] >= -1e-9),
            _ => assert_eq!(s.ground_force, [0.0, 0.0]),
        }
        assert!(s.thrust >= p.f_min && s.thrust <= p.f_max);
    }
}
