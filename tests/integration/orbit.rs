//! Periodic orbits and their S2S linearisation against physical invariants
//! and independent computations.

use slipsearch::model::map::{Apex, MapError, PoincareMap};
use slipsearch::model::phases::Phase;
use slipsearch::params::Params;
use slipsearch::solve::fd::FdSteps;
use slipsearch::solve::orbit::{self, Guess, Orbit, OrbitError, OrbitRequest, SolverSettings};
use slipsearch::solve::s2s::{self, S2s};

use crate::fixtures::{solve_orbit, unpowered, APEX, H_D, REQUEST, V_D};

fn solve_with(params: Params, h_d: f64, v_d: f64) -> (Orbit, S2s) {
    let mut map = PoincareMap::new(params);
    let o = solve_orbit(&mut map, OrbitRequest { h_d, v_d }).expect("orbit");
    assert!(o.converged, "h_d {h_d} v_d {v_d}: {o:?}");
    let s = s2s::linearize(&mut map, &o, FdSteps::default()).expect("s2s");
    (o, s)
}

fn solve(h_d: f64, v_d: f64) -> (Orbit, S2s) {
    solve_with(Params::pogox(), h_d, v_d)
}

/// The paper's hardware target: 1.1 m apex at 0.5 m/s.
#[test]
fn orbit_is_a_fixed_point_of_the_map() {
    let (o, s) = solve(H_D, V_D);
    assert!(o.residual <= 1e-9);
    // Re-evaluate the map independently of the solver at the orbit.
    let mut map = PoincareMap::new(Params::pogox());
    let r = map.step(o.apex(), o.u_star, H_D).unwrap();
    assert!((r.z_next - o.z_star).abs() <= 1e-9);
    assert!((r.v_next - 0.5).abs() <= 1e-9);
    // The energy controller holds the apex within 1 cm of h_d.
    assert!(o.height_error.abs() < 0.01, "{}", o.height_error);
    assert!(o.warnings.is_empty(), "{:?}", o.warnings);
    // docs/model.md §7: velocity eigenvalue ≈ A > 1 (open-loop unstable), the
    // height eigenvalue ≈ 0 under the energy controller.
    assert!(s.a > 1.0, "A = {}", s.a);
    assert!((s.eigenvalues[0].re - s.a).abs() < 1e-3 * s.a);
    assert!(s.eigenvalues[1].re.abs() < 1e-3);
    assert_eq!(s.k, -s.a / s.b);
    // Deadbeat: A + B K = 0.
    assert!((s.a + s.b * s.k).abs() < 1e-12);
}

/// Over one periodic step the thrust's work equals the damper's dissipation
/// plus the spring energy ½ k s_lo² left in the massless leg at liftoff
/// (docs/model.md §3), to 1e-6 relative.
#[test]
fn energy_balance_on_periodic_orbits() {
    for &(h, v) in &[(1.1, 0.5), (0.8, 0.0), (1.3, -1.0)] {
        let (o, _) = solve(h, v);
        let st = &o.step;
        let lost = st.damper_work + st.spring_loss;
        let rel = (st.thrust_work - lost).abs() / st.thrust_work;
        assert!(
            rel < 1e-6,
            "h {h} v {v}: W_t {} vs {lost} ({rel:e})",
            st.thrust_work
        );
        // The spring energy is really there: the leg is compressed at liftoff.
        assert!(st.s_lo > 0.0);
    }
}

/// Mirror symmetry x → −x: u*(−v) = −u*(v), z* equal, A, B and K equal.
#[test]
fn mirror_symmetry() {
    for &v in &[0.3, 1.0] {
        let (p, sp) = solve(1.1, v);
        let (m, sm) = solve(1.1, -v);
        assert!(
            (p.u_star + m.u_star).abs() < 1e-10,
            "{} {}",
            p.u_star,
            m.u_star
        );
        assert!((p.z_star - m.z_star).abs() < 1e-10);
        assert!((sp.a - sm.a).abs() < 1e-6 * sp.a.abs());
        assert!((sp.b - sm.b).abs() < 1e-6 * sp.b.abs());
        assert!((sp.k - sm.k).abs() < 1e-6 * sp.k.abs());
        assert!((sp.bz + sm.bz).abs() < 1e-6 + 1e-4 * sp.bz.abs());
    }
}

/// Hopping in place has the symmetric solution u* = 0.
#[test]
fn in_place_orbit_is_symmetric() {
    let (o, s) = solve(1.1, 0.0);
    assert_eq!(o.u_star, 0.0);
    assert_eq!(o.step.v_next, 0.0);
    assert!(o.step.step_length.abs() < 1e-15);
    // J is block-diagonal at the symmetric orbit: height and velocity
    // decouple.
    assert!(
        s.j[0][1].abs() < 1e-6 && s.j[1][0].abs() < 1e-6,
        "{:?}",
        s.j
    );
}

/// The orbit is converged in the integration tolerance: 100× tighter rtol
/// moves u* by less than 1e-8.
#[test]
fn tighter_tolerance_moves_u_star_little() {
    let (o, _) = solve(H_D, V_D);
    let mut tight = Params::pogox();
    tight.rtol = 1e-12;
    tight.atol = 1e-14;
    let (t, _) = solve_with(tight, H_D, V_D);
    assert!(
        (o.u_star - t.u_star).abs() < 1e-8,
        "{} vs {}",
        o.u_star,
        t.u_star
    );
    assert!((o.z_star - t.z_star).abs() < 1e-8);
}

/// Halving the finite-difference steps moves A and B by less than 1e-6
/// relative, far below the digits printed.
#[test]
fn fd_step_halving() {
    for &(h, v) in &[(1.1, 0.5), (0.9, -1.2)] {
        let (o, s) = solve(h, v);
        let mut map = PoincareMap::new(Params::pogox());
        let half = s2s::linearize(&mut map, &o, FdSteps::default().scaled(0.5)).unwrap();
        for (name, a, b) in [("A", s.a, half.a), ("B", s.b, half.b), ("K", s.k, half.k)] {
            let rel = (a - b).abs() / a.abs();
            assert!(rel < 1e-6, "h {h} v {v}: {name} {a} vs {b} ({rel:e})");
        }
    }
}

/// The neutral-point guess and continuation from the in-place orbit agree.
#[test]
fn continuation_agrees_with_neutral_point_guess() {
    let (o, _) = solve(1.1, 1.0);
    let mut map = PoincareMap::new(Params::pogox());
    let settings = SolverSettings::default();
    let mut at = solve_orbit(&mut map, OrbitRequest { h_d: 1.1, v_d: 0.0 }).unwrap();
    for i in 1..=10 {
        at = orbit::solve(
            &mut map,
            OrbitRequest {
                h_d: 1.1,
                v_d: 0.1 * i as f64,
            },
            Guess::At {
                z: at.z_star,
                u: at.u_star,
            },
            &settings,
        )
        .unwrap();
        assert!(at.converged);
    }
    assert!((at.u_star - o.u_star).abs() < 1e-9);
}

#[test]
fn unreachable_height_is_flagged() {
    // With F_max = 18 N the thrust's surplus over F_min cannot replace what
    // the damper takes at 1.1 m: the hop decays towards the touchdown height
    // and the result says so instead of claiming a 1.1 m orbit.
    let mut p = Params::pogox();
    p.f_max = 18.0;
    let mut map = PoincareMap::new(p);
    let o = solve_orbit(&mut map, OrbitRequest { h_d: 1.1, v_d: 0.0 }).unwrap();
    assert!(o.height_error < -0.01, "{}", o.height_error);
    assert!(
        matches!(
            o.warnings.first(),
            Some(orbit::OrbitWarning::Unreachable { .. })
        ),
        "{:?}",
        o.warnings
    );
}

#[test]
fn conservative_model_is_detected() {
    let mut map = PoincareMap::new(unpowered());
    let e = solve_orbit(&mut map, REQUEST).unwrap_err();
    assert_eq!(e, OrbitError::Conservative);
}

#[test]
fn map_failures_are_typed() {
    let mut map = PoincareMap::new(Params::pogox());
    // Apex below touchdown height.
    let e = map.step(Apex { z: 0.3, xd: 0.0 }, 0.0, 1.1).unwrap_err();
    assert!(matches!(e, MapError::ApexBelowTouchdown { z_td, .. } if z_td == 0.35));
    // A fall of 300 m takes longer than 10 s at g_e = 3.71 m/s².
    let e = map
        .step(Apex { z: 300.0, xd: 0.0 }, 0.0, 300.0)
        .unwrap_err();
    assert_eq!(
        e,
        MapError::PhaseTimeout {
            phase: Phase::Descent
        }
    );
    // A soft leg lets the mass reach the ground.
    let mut soft = Params::pogox();
    soft.k = 20.0;
    let e = PoincareMap::new(soft)
        .step(Apex { z: 1.1, xd: 0.0 }, 0.0, 1.1)
        .unwrap_err();
    assert!(
        matches!(
            e,
            MapError::MassHitGround {
                phase: Phase::Stance,
                ..
            }
        ),
        "{e:?}"
    );
    // Non-finite input and a leg beyond horizontal.
    assert!(matches!(
        map.step(
            Apex {
                z: f64::NAN,
                xd: 0.0
            },
            0.0,
            1.1
        ),
        Err(MapError::NonFiniteInput { name: "z", .. })
    ));
    assert!(matches!(
        map.step(Apex { z: 1.1, xd: 0.0 }, 1.6, 1.1),
        Err(MapError::AngleOutOfRange { .. })
    ));
}

/// Pinned work of one map step at the default tolerances, so that a change
/// to the integrator or the model that costs evaluations shows.
#[test]
fn map_work_pinned() {
    let mut map = PoincareMap::new(Params::pogox());
    let r = map.step(APEX, 0.036, H_D).unwrap();
    let fast = map.next_apex(APEX, 0.036, H_D).unwrap();
    // The quadratures take no part in step control: the same trajectory.
    assert_eq!((r.z_next, r.v_next), (fast.z_next, fast.v_next));
    assert_eq!(r.rhs_evals, fast.rhs_evals);
    assert_eq!(r.rhs_evals, PINNED_MAP_EVALS);
}
const PINNED_MAP_EVALS: usize = 1701;

/// A swing that carries the foot through the ground and out again before
/// the leg reaches its touchdown angle: neutral angle 0.3 rad ahead,
/// touchdown command 0.3 rad behind, apex between `l0 cos 0.3` and `l0`.
/// The foot is lowest as the leg passes the vertical, so the guard dips
/// through zero and back within about 10 ms, inside one integration step;
/// that first, downward crossing is the touchdown. Checked against a fixed-step RK4 integration
/// of the same flight on a 10 µs grid.
#[test]
fn touchdown_on_a_swing_dip_is_found() {
    use slipsearch::integrate::{Integrator, Options, Span, State, Stop, System};
    use slipsearch::model::map::FLIGHT_H_MAX;
    use slipsearch::model::phases::{Flight, LegSwing, N};
    // Without thrust the flight is a polynomial and the step control takes
    // steps as long as the 20 ms bound, longer than the dip.
    let p = swing_through_vertical();
    let (z0, u, h_d) = (0.346, -0.3, 0.346);
    let leg = LegSwing::descent(&p, z0, 0.0, u, 0.0);
    let flight = Flight::new(&p, Phase::Descent, leg, h_d, 0.0);
    let guard = |t: f64, y: &State<N>| y[1] - p.l0 * leg.angle(t).cos();
    let mut y = State::<N>::zeros();
    y[1] = z0;
    let (h, mut t) = (1e-5, 0.0);
    let mut g_prev = guard(t, &y);
    let mut k = [State::<N>::zeros(); 4];
    let t_td = loop {
        flight.rhs(t, &y, &mut k[0]);
        flight.rhs(t + h / 2.0, &(y + k[0] * (h / 2.0)), &mut k[1]);
        flight.rhs(t + h / 2.0, &(y + k[1] * (h / 2.0)), &mut k[2]);
        flight.rhs(t + h, &(y + k[2] * h), &mut k[3]);
        y += (k[0] + k[1] * 2.0 + k[2] * 2.0 + k[3]) * (h / 6.0);
        t += h;
        let g = guard(t, &y);
        if g_prev > 0.0 && g <= 0.0 {
            break t - h * g / (g - g_prev);
        }
        g_prev = g;
        assert!(t < 1.0, "no touchdown in the reference");
    };
    // The reference touches down mid-swing, with the leg near vertical.
    let t_end_swing = leg.end().unwrap();
    assert!(t_td < t_end_swing, "{t_td}");
    assert!(leg.angle(t_td).abs() < 0.2, "{}", leg.angle(t_td));

    // The descent as the map integrates it: same options, breakpoint, step
    // bound.
    let mut ig = Integrator::new(Options::new(p.rtol, p.atol));
    let mut y0 = State::<N>::zeros();
    y0[1] = z0;
    let span = Span {
        t_end: 10.0,
        breakpoints: &[t_end_swing],
        h_max: FLIGHT_H_MAX,
    };
    let out = ig.solve(&flight, 0.0, y0, span, &mut ()).unwrap();
    assert_eq!(out.stop, Stop::Event(0));
    assert!((out.t - t_td).abs() < 1e-6, "{} vs {t_td}", out.t);
    // Without the search for hidden crossings the step passes over the dip.
    let mut blind = Options::new(p.rtol, p.atol);
    blind.hidden_crossings = false;
    let out = Integrator::new(blind)
        .solve(&flight, 0.0, y0, span, &mut ())
        .unwrap();
    assert!(
        out.t > t_td + 1e-3,
        "the dip was seen without sampling: {}",
        out.t
    );
}

/// From a poor first guess Newton lands on a spurious fixed point whose apex
/// skims just above the touchdown height (docs/model.md §6); it is flagged, and
/// the default first guess finds the real orbit.
#[test]
fn spurious_orbit_is_flagged() {
    let mut map = PoincareMap::new(Params::pogox());
    let settings = SolverSettings::default();
    let poor = orbit::solve(&mut map, REQUEST, Guess::At { z: 0.36, u: 0.05 }, &settings).unwrap();
    assert!(poor.converged);
    let clearance = poor.z_star - 0.35 * poor.u_star.cos();
    assert!(clearance > 0.0 && clearance < 0.01, "{clearance}");
    assert!(
        matches!(
            poor.warnings.first(),
            Some(orbit::OrbitWarning::Spurious { .. })
        ),
        "{:?}",
        poor.warnings
    );
    let good = solve_orbit(&mut map, REQUEST).unwrap();
    assert!(good.warnings.is_empty() && good.height_error.abs() < 0.01);
}

/// A glancing touchdown: with no thrust the descent is ballistic, so the
/// touchdown guard has a closed form; the foot enters the ground 46 µm deep
/// for 1.9 ms as the swinging leg passes the vertical. The map must take
/// that first contact as the touchdown (found by a 1 µs scan of the closed
/// form, refined by bisection).
#[test]
fn glancing_touchdown_matches_closed_form() {
    use slipsearch::model::phases::LegSwing;
    let p = swing_through_vertical();
    let (z0, u) = (0.35326, -0.3);
    let leg = LegSwing::descent(&p, z0, 0.0, u, 0.0);
    let guard = |t: f64| z0 - 0.5 * p.g * t * t - p.l0 * leg.angle(t).cos();
    let (mut a, mut t) = (0.0, 0.0);
    while guard(t) > 0.0 {
        a = t;
        t += 1e-6;
    }
    let mut b = t;
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if guard(m) > 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    let r = PoincareMap::new(p)
        .step(Apex { z: z0, xd: -0.5 }, u, z0)
        .map(|r| r.t_descent)
        .or_else(|e| match e {
            // Whatever follows the glancing contact, the descent ended there.
            MapError::NoAscent { .. } | MapError::MassHitGround { .. } => Ok(f64::NAN),
            e => Err(e),
        })
        .unwrap();
    assert!(b < 0.03 && leg.angle(b).abs() < 0.1, "reference {b}");
    assert!((r - b).abs() < 1e-9, "map {r} vs closed form {b}");
}

/// Swing fractions near zero are valid parameters: the breakpoint then
/// falls closer than the smallest step and counts as reached, and the map
/// tends continuously to the instantaneous swing.
#[test]
fn tiny_swing_fractions() {
    let next = |key: &str, c: f64| {
        let mut p = Params::pogox();
        match key {
            "c_up" => p.c_up = c,
            _ => p.c_down = c,
        }
        PoincareMap::new(p).step(APEX, 0.03, H_D).unwrap()
    };
    for key in ["c_up", "c_down"] {
        let (a, b) = (next(key, 1e-16), next(key, 1e-7));
        assert!(
            (a.v_next - b.v_next).abs() < 1e-6,
            "{key}: {} vs {}",
            a.v_next,
            b.v_next
        );
        assert!((a.z_next - b.z_next).abs() < 1e-6, "{key}");
    }
}

/// A held leg with a constant thrust and no damping is conservative too:
/// refused, not iterated on a singular Jacobian.
#[test]
fn conservative_with_constant_thrust_is_detected() {
    let mut p = Params::pogox();
    p.swing = slipsearch::controller::swing::Swing::Hold;
    p.d = 0.0;
    p.f_min = 5.0;
    p.f_max = 5.0;
    let e = solve_orbit(&mut PoincareMap::new(p), REQUEST).unwrap_err();
    assert_eq!(e, OrbitError::Conservative);
}

/// Whatever continuation meets on the way, the orbit returned is for the
/// velocity requested (or an error), never for an intermediate one.
#[test]
fn continuation_never_answers_another_velocity() {
    let mut p = Params::pogox();
    p.k = 2000.0;
    let request = OrbitRequest { h_d: 0.7, v_d: 6.0 };
    match solve_orbit(&mut PoincareMap::new(p), request) {
        Ok(o) => assert_eq!(o.request, request),
        Err(e) => assert!(matches!(
            e,
            OrbitError::Map { .. } | OrbitError::ContinuationStopped { .. }
        )),
    }
}

/// The foot must clear the ground at the apex as well: with the leg at
/// θn = 0 an apex below l0 is refused even when l0 cos u lies below it.
#[test]
fn foot_in_the_ground_at_apex_is_refused() {
    let e = PoincareMap::new(Params::pogox())
        .step(Apex { z: 0.345, xd: 1.0 }, 0.3, 1.1)
        .unwrap_err();
    assert!(
        matches!(e, MapError::ApexBelowTouchdown { z_td, .. } if z_td == 0.35),
        "{e:?}"
    );
}

/// No thrust (a ballistic flight) and a neutral angle 0.3 rad ahead, so a
/// touchdown command behind swings the foot through its lowest point.
fn swing_through_vertical() -> Params {
    let mut p = Params::pogox();
    p.theta_n = 0.3;
    p.f_min = 0.0;
    p.f_max = 0.0;
    p
}

/// The orbit checks its energy balance (docs/model.md §5: the thrust's
/// work goes to the damper and the leg's lost spring energy): at the
/// default tolerance it holds to 1e-8 of the thrust work; integrated far
/// too loosely (a map built without validation, as a library user could)
/// the solve is not called converged and says why. Whether Newton
/// converges at all on a map this loose depends on the request (without the
/// descent's step cap such a map is rough, and at 1.1 m / 0.5 m/s the line
/// search now fails first, and at `rtol = 3e-3` in place Newton stops
/// at a residual of 1.02e-9: not converged, but not what this test is
/// about), so the loose solves are of hops in place where Newton's
/// residual meets its tolerance and the energy balance is what fails.
#[test]
fn an_orbit_whose_energy_does_not_balance_is_not_converged() {
    use slipsearch::solve::orbit::OrbitWarning;
    let p = Params::pogox();
    let o = solve_orbit(&mut PoincareMap::new(p), REQUEST).unwrap();
    let s = &o.step;
    let imbalance = s.thrust_work - s.damper_work - s.spring_loss;
    assert!(
        o.converged && imbalance.abs() < 1e-8 * s.thrust_work,
        "{imbalance}"
    );
    for (rtol, h_d) in [(1e-3, 1.1), (1e-2, 1.0)] {
        let loose = Params { rtol, ..p };
        let in_place = OrbitRequest { h_d, v_d: 0.0 };
        let o = solve_orbit(&mut PoincareMap::new(loose), in_place).unwrap();
        assert!(!o.converged, "rtol {rtol}");
        assert!(
            o.warnings
                .iter()
                .any(|w| matches!(w, OrbitWarning::EnergyImbalance { .. })),
            "rtol {rtol}: {:?}",
            o.warnings
        );
    }
}
