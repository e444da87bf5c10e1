//! The vertical design analysis (docs/model.md §10) against independent truth:
//! the same vertical model integrated numerically with the crate's
//! Dormand–Prince integrator at a tight tolerance (phase by phase, events
//! located on the dense output), the conservative case in closed form from
//! energy alone, and the energy balance of a periodic hop with the damper's
//! dissipation integrated as a quadrature.

use slipsearch::analysis::design::{DesignError, Oscillator, SweepSpec, VerticalHop};
use slipsearch::integrate::{
    Direction, EventSpec, Integrator, Options, Span, State, Stop, System, MAX_EVENTS,
};
use slipsearch::params::Params;
use slipsearch::ErrorClass;

use crate::util::{slipsearch, Scratch};

/// Agreement asked of the closed form against the integration (m, s): the
/// issue's 1e-8.
const AGREE: f64 = 1e-8;
/// Integration tolerances for the reference: far tighter than `AGREE`
/// (the phases are short and smooth; flight is a parabola, which
/// Dormand–Prince integrates exactly).
const RTOL: f64 = 1e-13;
const ATOL: f64 = 1e-14;
/// Event bracket of the reference (s).
const EVENT_TOL: f64 = 1e-14;

/// The pogox hopper of docs/model.md §10: `F_lo = 0`, `d = 15 N·s/m`.
fn pogox() -> VerticalHop {
    VerticalHop::from_params(&Params::pogox())
}

// ---------------------------------------------------------------------
// The reference: the vertical model integrated numerically
// ---------------------------------------------------------------------

#[derive(Clone, Copy, PartialEq, Debug)]
enum Phase {
    Descent,
    Compression,
    Extension,
    Ascent,
}

/// State `(z, zd, D)`: height, velocity and the damper's dissipation
/// `∫ d zd² dt` as a quadrature.
struct Vertical {
    hop: VerticalHop,
    f_hi: f64,
    phase: Phase,
}

const FALLING: [EventSpec; 1] = [EventSpec::terminal(Direction::Falling)];
const RISING: [EventSpec; 1] = [EventSpec::terminal(Direction::Rising)];

impl System<3> for Vertical {
    fn rhs(&self, _t: f64, y: &State<3>, dy: &mut State<3>) {
        let p = &self.hop;
        let (z, zd) = (y[0], y[1]);
        let thrust = match self.phase {
            Phase::Descent | Phase::Compression => p.f_lo,
            Phase::Extension | Phase::Ascent => self.f_hi,
        };
        let leg = match self.phase {
            Phase::Compression | Phase::Extension => p.k * (p.l0 - z) - p.d * zd,
            _ => 0.0,
        };
        dy[0] = zd;
        dy[1] = (leg + thrust) / p.m - p.g;
        dy[2] = match self.phase {
            Phase::Compression | Phase::Extension => p.d * zd * zd,
            _ => 0.0,
        };
    }
    fn events(&self) -> &[EventSpec] {
        match self.phase {
            Phase::Compression => &RISING,
            _ => &FALLING,
        }
    }
    fn guards(&self, _t: f64, y: &State<3>, g: &mut [f64; MAX_EVENTS]) {
        let p = &self.hop;
        g[0] = match self.phase {
            Phase::Descent => y[0] - p.l0,
            Phase::Compression | Phase::Ascent => y[1],
            Phase::Extension => p.k * (p.l0 - y[0]) - p.d * y[1],
        };
    }
}

/// What the integration found: the duration of each phase reached, the
/// state at its end, and whether the last phase ended by its event.
#[derive(Debug)]
struct Reference {
    times: Vec<f64>,
    ends: Vec<State<3>>,
    completed: bool,
}

fn integrate(hop: VerticalHop, h: f64, f_hi: f64) -> Reference {
    let mut ig = Integrator::new(Options {
        event_tol: EVENT_TOL,
        ..Options::new(RTOL, ATOL)
    });
    let mut y = State::<3>::new(h, 0.0, 0.0);
    let mut reference = Reference {
        times: Vec::new(),
        ends: Vec::new(),
        completed: true,
    };
    for phase in [
        Phase::Descent,
        Phase::Compression,
        Phase::Extension,
        Phase::Ascent,
    ] {
        let sys = Vertical { hop, f_hi, phase };
        // Flight is monotone in its guard (a parabola to its vertex), so
        // its steps need no bound; stance steps are kept short against a
        // crossing hidden inside a step. A slow ascent may take long.
        let (t_end, h_max) = match phase {
            Phase::Descent | Phase::Ascent => (1e6, f64::INFINITY),
            Phase::Compression | Phase::Extension => (10.0, 1e-3),
        };
        let span = Span {
            t_end,
            breakpoints: &[],
            h_max,
        };
        let out = ig.solve(&sys, 0.0, y, span, &mut ()).expect("integration");
        reference.times.push(out.t);
        reference.ends.push(out.y);
        y = out.y;
        if out.stop == Stop::End {
            reference.completed = false;
            break;
        }
    }
    reference
}

/// Checks the closed-form hop against the integration, phase by phase.
fn assert_agrees(hop: VerticalHop, h: f64, f_hi: f64) {
    let closed = hop.hop(h, f_hi).expect("closed form");
    let num = integrate(hop, h, f_hi);
    assert!(num.completed, "the reference did not complete: {num:?}");
    let times = [
        closed.t_descent,
        closed.t_compression,
        closed.t_extension,
        closed.t_ascent,
    ];
    for (i, (a, b)) in times.iter().zip(&num.times).enumerate() {
        assert!(
            (a - b).abs() <= AGREE,
            "{hop:?}, h {h}, F_hi {f_hi}: phase {i} lasts {a} s in closed form, {b} s integrated"
        );
    }
    let pairs = [
        ("zd_td", closed.zd_td, num.ends[0][1]),
        ("z_bottom", closed.z_bottom, num.ends[1][0]),
        ("z_lo", closed.z_lo, num.ends[2][0]),
        ("zd_lo", closed.zd_lo, num.ends[2][1]),
        ("apex", closed.apex, num.ends[3][0]),
        ("damper_loss", closed.damper_loss, num.ends[3][2]),
    ];
    for (name, a, b) in pairs {
        assert!(
            (a - b).abs() <= AGREE * a.abs().max(1.0),
            "{hop:?}, h {h}, F_hi {f_hi}: {name} is {a} in closed form, {b} integrated"
        );
    }
}

// ---------------------------------------------------------------------
// Closed form against the integration
// ---------------------------------------------------------------------

#[test]
fn oscillator_matches_integration_in_every_damping_case() {
    // y'' + 2σ y' + ω0² y = 0 from (y0, v0), sampled over 0.2 s.
    struct Damped(f64, f64);
    impl System<3> for Damped {
        fn rhs(&self, _t: f64, y: &State<3>, dy: &mut State<3>) {
            dy[0] = y[1];
            dy[1] = -2.0 * self.0 * y[1] - self.1 * y[0];
            dy[2] = 0.0;
        }
    }
    // Under, critical (κ = 0 exactly: σ = 100, ω0² = 1e4), over, and
    // strongly over (μ t ≫ 1, the cancellation-free branch).
    for (sigma, w2) in [(3.0, 1939.4), (100.0, 1e4), (150.0, 1e4), (5000.0, 1e4)] {
        let osc = Oscillator::new(sigma, w2);
        let (y0, v0) = (-0.03, 2.5);
        let mut ig = Integrator::new(Options::new(RTOL, ATOL));
        let mut y = State::<3>::new(y0, v0, 0.0);
        let mut t = 0.0;
        for i in 1..=20 {
            let t1 = 0.01 * i as f64;
            let span = Span {
                t_end: t1,
                breakpoints: &[],
                h_max: 1e-3,
            };
            y = ig.solve(&Damped(sigma, w2), t, y, span, &mut ()).unwrap().y;
            t = t1;
            let (yc, vc) = osc.state(y0, v0, t);
            assert!(
                (yc - y[0]).abs() <= 1e-11 && (vc - y[1]).abs() <= 1e-9,
                "{:?} at t = {t}: closed ({yc}, {vc}), integrated ({}, {})",
                osc.damping,
                y[0],
                y[1]
            );
        }
    }
}

#[test]
fn hop_matches_integration_at_the_periodic_thrust() {
    let base = pogox();
    for (k, m, h) in [
        (4848.5, 2.5, 1.3),
        (2e3, 1.0, 1.3),
        (1e4, 5.0, 1.3),
        (6e3, 2.5, 0.5),
        (2e3, 2.5, 2.0),
    ] {
        let hop = VerticalHop { k, m, ..base };
        let need = hop.thrust_for_apex(h).unwrap();
        assert_agrees(hop, h, need.f_hi);
        // And the integrated hop is periodic to the same accuracy.
        let num = integrate(hop, h, need.f_hi);
        assert!((num.ends[3][0] - h).abs() <= AGREE, "k {k} m {m} h {h}");
    }
}

#[test]
fn hop_matches_integration_off_the_orbit_and_with_descending_thrust() {
    let base = VerticalHop {
        f_lo: 4.0,
        ..pogox()
    };
    for f_hi in [4.0, 8.0, 15.0, 22.0] {
        for h in [0.6, 1.1, 1.8] {
            assert_agrees(base, h, f_hi);
        }
    }
}

/// The closed form and the integration agree on the outcome: the same hop,
/// or no liftoff in either (the integration runs the extension 10 s).
/// Returns whether the mass lifted off.
fn assert_same_outcome(hop: VerticalHop, h: f64, f_hi: f64) -> bool {
    match hop.hop(h, f_hi) {
        Ok(_) => {
            assert_agrees(hop, h, f_hi);
            true
        }
        Err(DesignError::NoLiftoff { .. }) => {
            let num = integrate(hop, h, f_hi);
            assert!(
                !num.completed && num.times.len() == 3,
                "{hop:?}, h {h}, F_hi {f_hi}: no liftoff in closed form, but {num:?}"
            );
            false
        }
        Err(e) => panic!("{hop:?}, h {h}, F_hi {f_hi}: {e}"),
    }
}

#[test]
fn every_damping_regime_matches_integration() {
    // 2 sqrt(k m) = 220.2 N·s/m for the pogox leg. d = 200 is underdamped
    // with the first extremum of the leg force late in its phase cycle
    // (which once tripped the bracket); 220.2 is as near critical as
    // rounding allows; above that, overdamped.
    let base = pogox();
    let critical = 2.0 * (base.k * base.m).sqrt();
    let (mut lifted, mut settled) = (0, 0);
    for d in [0.0, 15.0, 100.0, 200.0, critical, 230.0, 300.0, 1000.0] {
        let hop = VerticalHop { d, ..base };
        for h in [0.6, 1.3] {
            for frac in [0.0, 0.3, 0.6, 0.9, 0.99] {
                if assert_same_outcome(hop, h, frac * hop.weight()) {
                    lifted += 1;
                } else {
                    settled += 1;
                }
            }
        }
    }
    // Both outcomes were exercised.
    assert!(
        lifted > 10 && settled > 10,
        "{lifted} lifted off, {settled} settled"
    );
}

#[test]
fn exactly_critical_legs_match_integration() {
    // κ = ω0² − σ² = 0 exactly: σ = d/(2m), ω0² = k/m in binary.
    for (m, k, d) in [(1.0, 1e4, 200.0), (2.5, 4e3, 200.0)] {
        let hop = VerticalHop { m, k, d, ..pogox() };
        let osc = Oscillator::new(d / (2.0 * m), k / m);
        assert_eq!(osc.kappa, 0.0);
        for frac in [0.0, 0.5, 0.9, 0.99] {
            assert_same_outcome(hop, 1.0, frac * hop.weight());
        }
        let need = hop.thrust_for_apex(1.0).unwrap();
        assert_agrees(hop, 1.0, need.f_hi);
    }
}

#[test]
fn overdamped_leg_at_its_periodic_thrust_matches_integration() {
    let over = VerticalHop {
        d: 300.0,
        ..pogox()
    };
    let need = over.thrust_for_apex(1.0).unwrap();
    assert!(need.twr > 0.9 && need.twr < 1.0, "{need:?}");
    assert_agrees(over, 1.0, need.f_hi);
}

#[test]
fn no_liftoff_agrees_with_integration() {
    // Heavy damping, little thrust: the mass settles on the spring.
    let hop = VerticalHop {
        d: 400.0,
        ..pogox()
    };
    let e = hop.hop(1.0, 5.0).unwrap_err();
    let DesignError::NoLiftoff { min_force, .. } = e else {
        panic!("{e}")
    };
    assert!(min_force > 0.0);
    let num = integrate(hop, 1.0, 5.0);
    assert!(!num.completed && num.times.len() == 3, "{num:?}");
}

// ---------------------------------------------------------------------
// Invariants
// ---------------------------------------------------------------------

#[test]
fn without_damping_the_descending_thrust_sustains_any_apex() {
    for f_lo in [0.0, 4.0, 15.0] {
        let hop = VerticalHop {
            d: 0.0,
            f_lo,
            ..pogox()
        };
        for h in [0.4, 0.8, 1.3, 2.0] {
            let need = hop.thrust_for_apex(h).unwrap();
            assert!(
                (need.f_hi - f_lo).abs() <= 1e-9,
                "F_lo {f_lo}, h {h}: F_hi = {}",
                need.f_hi
            );
            let apex = hop.apex_after(h, f_lo).unwrap();
            assert!((apex - h).abs() <= 1e-12, "{apex}");
        }
    }
}

#[test]
fn without_damping_the_apex_follows_from_energy_alone() {
    // d = 0: the leg lifts off at rest length, so the spring gives back all
    // it took. With z_b from ½ k (l0 − z_b)² = (m g − F_lo)(h − z_b) and the
    // thrust's work, m g (h' − h) = F_hi (h' − z_b) − F_lo (h − z_b).
    let hop = VerticalHop {
        d: 0.0,
        f_lo: 3.0,
        ..pogox()
    };
    let (m, g, k, l0, f_lo) = (hop.m, hop.g, hop.k, hop.l0, hop.f_lo);
    for h in [0.5, 1.3] {
        // s = l0 − z_b solves ½ k s² − (m g − F_lo) s − (m g − F_lo)(h − l0) = 0.
        let w = m * g - f_lo;
        let s = (w + (w * w + 2.0 * k * w * (h - l0)).sqrt()) / k;
        let z_b = l0 - s;
        for f_hi in [3.0, 10.0, 20.0] {
            let expected = (m * g * h - f_lo * (h - z_b) - f_hi * z_b) / (m * g - f_hi);
            let hop_ = hop.hop(h, f_hi).unwrap();
            assert!((hop_.z_bottom - z_b).abs() <= 1e-13, "{}", hop_.z_bottom);
            assert!(hop_.s_lo.abs() <= 1e-12, "{}", hop_.s_lo);
            assert!(
                (hop_.apex - expected).abs() <= 1e-12 * expected,
                "h {h}, F_hi {f_hi}: apex {} vs {expected}",
                hop_.apex
            );
        }
    }
}

#[test]
fn energy_balance_over_a_periodic_hop() {
    // Thrust work = damper loss + ½ k s_lo², with the damper loss from the
    // integration's quadrature (not from the closed form) and the thrust's
    // work (F_hi − F_lo)(h − z_b) from the integrated bottom.
    for (f_lo, k, m, h) in [
        (0.0, 4848.5, 2.5, 1.3),
        (5.0, 2e3, 2.5, 1.0),
        (2.0, 1e4, 4.0, 1.7),
    ] {
        let hop = VerticalHop {
            f_lo,
            k,
            m,
            ..pogox()
        };
        let need = hop.thrust_for_apex(h).unwrap();
        let num = integrate(hop, h, need.f_hi);
        let z_b = num.ends[1][0];
        let z_lo = num.ends[2][0];
        let work = (need.f_hi - f_lo) * (h - z_b);
        let damper = num.ends[3][2];
        let spring = 0.5 * k * (hop.l0 - z_lo).powi(2);
        let gap = (work - damper - spring).abs() / work;
        assert!(
            gap <= 1e-8,
            "F_lo {f_lo}, k {k}, m {m}, h {h}: work {work} J, damper {damper} J, spring \
             {spring} J"
        );
        // The report's own bookkeeping says the same.
        let r = hop.hop(h, need.f_hi).unwrap();
        assert!((r.thrust_work - r.damper_loss - r.spring_loss).abs() <= 1e-9 * work);
    }
}

#[test]
fn energy_balance_off_the_orbit() {
    // m g (h' − h) = W − D − ½ k s_lo² for any hop.
    let hop = VerticalHop {
        f_lo: 2.0,
        ..pogox()
    };
    for (h, f_hi) in [(1.0, 4.0), (1.0, 20.0), (1.6, 12.0)] {
        let r = hop.hop(h, f_hi).unwrap();
        let num = integrate(hop, h, f_hi);
        let lhs = hop.weight() * (r.apex - h);
        let rhs = r.thrust_work - num.ends[3][2] - r.spring_loss;
        assert!(
            (lhs - rhs).abs() <= 1e-8 * r.thrust_work.abs().max(1.0),
            "{lhs} vs {rhs}"
        );
    }
}

#[test]
fn apex_rises_with_thrust() {
    let hop = pogox();
    let mut last = 0.0;
    for i in 0..=48 {
        let f_hi = 0.5 * i as f64;
        let apex = hop.apex_after(1.2, f_hi).unwrap();
        assert!(apex > last, "F_hi {f_hi}: apex {apex} after {last}");
        last = apex;
    }
}

#[test]
fn needed_thrust_falls_as_the_stiffness_rises() {
    // The default case of the issue (d = 15 N·s/m, F_lo = 0), on a finer
    // stiffness grid than the figure's.
    let base = pogox();
    for m in [1.0, 2.0, 3.0, 4.0, 5.0] {
        let mut last = f64::INFINITY;
        for i in 0..=16 {
            let k = 2e3 + 500.0 * i as f64;
            let f = VerticalHop { k, m, ..base }
                .thrust_for_apex(1.3)
                .unwrap()
                .f_hi;
            assert!(
                f < last,
                "m {m}, k {k}: F_hi {f} ≥ {last} at the stiffness before"
            );
            last = f;
        }
    }
    for h in [0.5, 1.0, 1.5, 2.0] {
        let mut last = f64::INFINITY;
        for k in [2e3, 4e3, 6e3, 8e3, 1e4] {
            let twr = VerticalHop { k, ..base }.thrust_for_apex(h).unwrap().twr;
            assert!(twr < last, "h {h}, k {k}: TWR {twr}");
            last = twr;
        }
    }
}

#[test]
fn heavier_robots_need_more_thrust_but_a_smaller_ratio_is_not_implied() {
    // Panel (a): at every stiffness F_hi grows with the mass.
    let base = pogox();
    for k in [2e3, 6e3, 1e4] {
        let f: Vec<f64> = (1..=5)
            .map(|m| {
                VerticalHop {
                    k,
                    m: m as f64,
                    ..base
                }
                .thrust_for_apex(1.3)
                .unwrap()
                .f_hi
            })
            .collect();
        assert!(f.windows(2).all(|w| w[1] > w[0]), "k {k}: {f:?}");
    }
}

#[test]
fn sweep_covers_the_figure() {
    let spec = SweepSpec::paper();
    let points = slipsearch::analysis::design::sweep(&pogox(), &spec).unwrap();
    assert_eq!(points.len(), 5 * 5 + 5 * 16);
    for p in &points {
        let (need, hop) = p.outcome.as_ref().unwrap();
        let v = VerticalHop {
            k: p.k,
            m: p.m,
            ..pogox()
        };
        assert!((v.apex_after(p.h, need.f_hi).unwrap() - p.h).abs() <= 1e-9);
        assert!((need.twr - need.f_hi / (p.m * 9.81)).abs() <= 1e-15);
        assert_eq!(hop.f_hi, need.f_hi);
    }
}

// ---------------------------------------------------------------------
// Refusals and infeasibility
// ---------------------------------------------------------------------

#[test]
fn bad_fields_are_refused_by_name() {
    let base = pogox();
    let cases: [(&str, VerticalHop); 8] = [
        ("m", VerticalHop { m: 0.0, ..base }),
        (
            "m",
            VerticalHop {
                m: f64::NAN,
                ..base
            },
        ),
        ("g", VerticalHop { g: -9.81, ..base }),
        ("k", VerticalHop { k: 0.0, ..base }),
        ("d", VerticalHop { d: -1.0, ..base }),
        ("l0", VerticalHop { l0: 0.0, ..base }),
        ("f_lo", VerticalHop { f_lo: -1.0, ..base }),
        ("f_lo", VerticalHop { f_lo: 25.0, ..base }),
    ];
    for (name, hop) in cases {
        for e in [
            hop.thrust_for_apex(1.3).unwrap_err(),
            hop.apex_after(1.3, 5.0).unwrap_err(),
        ] {
            match &e {
                DesignError::Invalid { field, .. } => assert_eq!(*field, name, "{e}"),
                _ => panic!("{name}: {e}"),
            }
            assert!(e.is_input());
        }
    }
    let e = base.apex_after(1.3, f64::INFINITY).unwrap_err();
    assert!(
        matches!(e, DesignError::Invalid { field: "f_hi", .. }),
        "{e}"
    );
    let e = base.apex_after(1.3, -1.0).unwrap_err();
    assert!(
        matches!(e, DesignError::Invalid { field: "f_hi", .. }),
        "{e}"
    );
    let e = base.thrust_for_apex(f64::NAN).unwrap_err();
    assert!(
        matches!(
            e,
            DesignError::Invalid {
                field: "height",
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn infeasible_hops_are_typed_errors() {
    let base = pogox();
    let e = base.thrust_for_apex(0.35).unwrap_err();
    assert!(matches!(e, DesignError::ApexBelowTouchdown { .. }), "{e}");
    let e = base.apex_after(1.0, base.weight()).unwrap_err();
    assert!(matches!(e, DesignError::FliesAway { .. }), "{e}");
    // A soft spring: the stroke would pass the foot.
    let soft = VerticalHop { k: 100.0, ..base };
    let e = soft.thrust_for_apex(2.0).unwrap_err();
    assert!(matches!(e, DesignError::MassReachesGround { .. }), "{e}");
    // Heavily overdamped, touching down slowly: the mass creeps to rest.
    let creep = VerticalHop { d: 2000.0, ..base };
    let e = creep.thrust_for_apex(0.3501).unwrap_err();
    assert!(matches!(e, DesignError::NoBottom { .. }), "{e}");
    assert!(!e.is_input());
}

// ---------------------------------------------------------------------
// Command line
// ---------------------------------------------------------------------

/// Runs the binary: exit code, stdout, stderr; never a panic.
fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let out = slipsearch(args);
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    assert_ne!(out.status.code(), Some(101), "{args:?}: {stderr}");
    (
        out.status.code(),
        String::from_utf8(out.stdout).unwrap(),
        stderr,
    )
}

/// A number printed in JSON, read with Rust's correctly rounded parser.
fn json_number(json: &str, key: &str) -> f64 {
    let at = json
        .find(&format!("\"{key}\": "))
        .unwrap_or_else(|| panic!("{key}: {json}"));
    let rest = &json[at + key.len() + 4..];
    let end = rest.find([',', '\n', '}']).unwrap();
    rest[..end].trim().parse().unwrap()
}

#[test]
fn cli_thrust_json_is_the_periodic_thrust() {
    let (code, stdout, stderr) = run(&[
        "design", "thrust", "--height", "1.3", "--mass", "2.5", "--set", "k=6000", "--json",
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    assert_eq!(keys, ["f_hi", "twr"]);
    let (f_hi, twr) = (json_number(&stdout, "f_hi"), json_number(&stdout, "twr"));
    // The printed thrust makes the hop periodic, and its ratio is F/(m g).
    let hop = VerticalHop {
        k: 6000.0,
        ..pogox()
    };
    assert!((hop.apex_after(1.3, f_hi).unwrap() - 1.3).abs() <= 1e-9);
    assert_eq!(twr, f_hi / (2.5 * 9.81));
    // A little less thrust falls short.
    assert!(hop.apex_after(1.3, f_hi * (1.0 - 1e-6)).unwrap() < 1.3);
}

#[test]
fn cli_sweep_writes_the_csv_and_the_plot() {
    let dir = Scratch::new("design-cli-sweep");
    let csv = dir.join("design.csv");
    let svg = dir.join("design.svg");
    let (code, stdout, stderr) = run(&[
        "design",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
        "--heights",
        "0.5:2.0:0.5",
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stdout.contains("(a) smallest F_hi"), "{stdout}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(slipsearch::analysis::design::CSV_HEADER));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 5 * 5 + 5 * 4);
    // Each row's thrust is periodic for its own (k, m, h).
    for r in &rows {
        let [k, m, h, f_hi]: [f64; 4] = core::array::from_fn(|i| r[i + 1].parse().unwrap());
        let hop = VerticalHop { k, m, ..pogox() };
        assert!(
            (hop.apex_after(h, f_hi).unwrap() - h).abs() <= 1e-9,
            "{r:?}"
        );
    }
    let picture = std::fs::read_to_string(&svg).unwrap();
    assert!(picture.starts_with("<svg") && picture.contains("(a) F_hi"));
    // The first colour (#1F77B4) is m = 1 kg in (a) and k = 2000 N/m in
    // (b): one polyline each plus its legend sample, and a dot per point
    // (5 stiffnesses in (a), 4 heights in (b)).
    let first = |tag: &str| {
        picture
            .split('<')
            .filter(|e| e.starts_with(tag) && e.contains("#1F77B4"))
            .count()
    };
    assert_eq!(first("polyline"), 2 + 2);
    assert_eq!(first("circle"), 5 + 4);
    assert!(!dir.join("design.csv.partial").exists());
}

#[test]
fn cli_bad_input_names_the_parameter() {
    for (args, needle) in [
        (vec!["design", "thrust", "--height", "0.2"], "--height"),
        (vec!["design", "thrust", "--height", "nan"], "--height"),
        (
            vec!["design", "thrust", "--height", "1.3", "--mass", "-1"],
            "--mass",
        ),
        (
            vec!["design", "thrust", "--height", "1.3", "--f-lo", "30"],
            "--f-lo",
        ),
        (
            vec!["design", "thrust", "--height", "1.3", "--set", "d=-1"],
            "`d`",
        ),
        (
            vec!["design", "thrust", "--height", "1.3", "--set", "k=0"],
            "`k`",
        ),
        (vec!["design", "thrust"], "--height"),
        (vec!["design", "--masses", "0:2:1"], "--masses"),
        (vec!["design", "--stiffness", "-5"], "--stiffness"),
        (vec!["design", "--heights", "0.1,1.0"], "--heights"),
        (vec!["design", "--mass", "0"], "--mass"),
        (vec!["design", "--plot", "design.pdf"], ".pdf"),
    ] {
        let (code, stdout, stderr) = run(&args);
        assert_eq!(code, Some(2), "{args:?}: {stderr}");
        assert!(stdout.is_empty(), "{args:?}: printed {stdout}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
}
