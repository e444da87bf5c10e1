//! Thrust-saturation switches as events (docs/model.md §3, issue #14): the
//! map integrates each flight branch by branch of the clamped thrust. Each
//! case below broke a naive switch event; each is asserted against the
//! same map at `rtol = 1e-13`, whose steps are far too short to miss what
//! the default tolerance's steps might.

use slipsearch::integrate::{State, System};
use slipsearch::model::map::{Apex, PoincareMap};
use slipsearch::model::phases::{Flight, LegSwing, Phase, ThrustBranch, SWITCH_MIN};
use slipsearch::params::Params;

/// The same map at `rtol = 1e-13` (which agrees with 1e-14 to 3e-13).
fn tight(p: Params) -> Params {
    Params {
        rtol: 1e-13,
        atol: 1e-15,
        ..p
    }
}

/// `(Δz', Δv')` of the map at `p`'s tolerances from the tight map.
fn error(p: Params, apex: Apex, u: f64, h_d: f64) -> (f64, f64) {
    let a = PoincareMap::new(p).step(apex, u, h_d).unwrap();
    let b = PoincareMap::new(tight(p)).step(apex, u, h_d).unwrap();
    (a.z_next - b.z_next, a.v_next - b.v_next)
}

/// The minimiser grazing a bound: on the PogoX orbit of 1.1 m / 0.5 m/s
/// followed down in `k`, near 1049.5 N/m the ascent's minimiser touches
/// `F_max` from above at the thrust's release and, below it, dips under
/// `F_max` for a moment between two step ends. Integrating the held `F_max`
/// there (a naive branch) put the next apex 0.33 m high; the map must stay
/// on the tight map to its accuracy on both sides of the tangency.
#[test]
fn minimiser_grazing_a_bound_follows_the_tight_map() {
    let apex = Apex {
        z: 1.099424880342529,
        xd: 0.5,
    };
    let u = 0.058945087290952755;
    for i in 0..=20 {
        let k = 1049.0 + 0.05 * i as f64;
        let p = Params {
            k,
            ..Params::pogox()
        };
        let (dz, dv) = error(p, apex, u, 1.1);
        assert!(
            dz.abs() < 1e-8 && dv.abs() < 1e-8,
            "k = {k}: {dz:e}, {dv:e}"
        );
    }
}

/// A guard at exactly zero after a switch: at the apex `zd = 0` makes
/// `A_clf = 0`, so the minimiser is `F_ref = F_min` exactly. Descent starts
/// on `Free` with its `F_min` guard at zero, leaves through it at once onto
/// `AtMin`, whose guard then sits at exactly zero too, and must still fire
/// where the minimiser rises back through `F_min` later in descent.
#[test]
fn guard_at_exactly_zero_after_a_switch() {
    let p = Params::pogox();
    let (apex, u, h_d) = (
        Apex {
            z: 1.09977939,
            xd: 0.5,
        },
        0.035972830,
        1.1,
    );
    // The premise: the minimiser sits exactly on F_min at the apex.
    let leg = LegSwing::descent(&p, apex.z, 0.0, u, 0.0);
    let flight = Flight::new(&p, Phase::Descent, leg, h_d, 0.0);
    let mut y = State::<4>::zeros();
    y[1] = apex.z;
    y[2] = apex.xd;
    assert_eq!(flight.free_thrust(0.0, &y), p.f_min);
    let on = flight.on_branch_at(0.0, &y);
    assert_eq!(on.branch, ThrustBranch::Free);
    let mut g = [0.0; slipsearch::integrate::MAX_EVENTS];
    let held = on.after_switch(SWITCH_MIN);
    held.guards(0.0, &y, &mut g);
    assert_eq!((held.branch, g[SWITCH_MIN]), (ThrustBranch::AtMin, 0.0));
    // Issue #14's accuracy at the nominal orbit: 2e-9.
    let (dz, dv) = error(p, apex, u, h_d);
    assert!(dz.abs() < 2e-9 && dv.abs() < 2e-9, "{dz:e}, {dv:e}");
}

/// With `F_min = F_max` the thrust is that constant: no switch guards, and
/// the map agrees with the tight map. Checked against a physical invariant
/// as well: from apex to apex the mechanical energy `½ m v² + m g z`
/// changes by the thrust's work less the damper's and the massless leg's
/// spring energy lost at liftoff (docs/model.md §5).
#[test]
fn equal_bounds_never_switch() {
    let f = 18.0;
    let p = Params {
        f_min: f,
        f_max: f,
        ..Params::pogox()
    };
    let (apex, u, h_d) = (Apex { z: 1.1, xd: 0.5 }, 0.036, 1.1);
    let leg = LegSwing::descent(&p, apex.z, 0.0, u, 0.0);
    let flight = Flight::new(&p, Phase::Descent, leg, h_d, 0.0);
    let y = State::<4>::from_column_slice(&[0.0, apex.z, apex.xd, 0.0]);
    let on = flight.on_branch_at(0.0, &y);
    assert!(!on.switches());
    assert_eq!(System::<4>::events(&on).len(), 1);
    let (dz, dv) = error(p, apex, u, h_d);
    assert!(dz.abs() < 1e-8 && dv.abs() < 1e-8, "{dz:e}, {dv:e}");
    // Energy: with the thrust F along the leg everywhere, the mechanical
    // energy ½ m v² + m g z changes by the thrust's work less the losses.
    let s = PoincareMap::new(p).step(apex, u, h_d).unwrap();
    let energy = |z: f64, v: f64| p.m * (0.5 * v * v + p.g * z);
    let change = energy(s.z_next, s.v_next) - energy(apex.z, apex.xd);
    let balance = s.thrust_work - s.damper_work - s.spring_loss;
    assert!(
        (change - balance).abs() < 1e-7 * p.m * p.g * p.l0,
        "{change} vs {balance}"
    );
}
