//! The integrator on problems with known answers (harmonic oscillator,
//! ballistic flight, a guard that crosses zero twice inside one step,
//! polynomials its dense output must reproduce), with each pair.

use slipsearch::integrate::{
    Direction, EventSpec, IntegrateError, Integrator, Method, Observer, Options, Span, State, Step,
    Stop, System, MAX_EVENTS,
};
use std::f64::consts::PI;

/// `x'' = −ω² x`, exact solution `x = cos ωt`, `v = −ω sin ωt`.
struct Harmonic {
    omega: f64,
}

impl System<2> for Harmonic {
    fn rhs(&self, _t: f64, y: &State<2>, dy: &mut State<2>) {
        dy[0] = y[1];
        dy[1] = -self.omega * self.omega * y[0];
    }
}

/// Ballistic flight `z'' = −g` with the touchdown guard `z` falling.
struct Ballistic {
    g: f64,
}

const TOUCHDOWN: [EventSpec; 1] = [EventSpec::terminal(Direction::Falling)];

impl System<2> for Ballistic {
    fn rhs(&self, _t: f64, y: &State<2>, dy: &mut State<2>) {
        dy[0] = y[1];
        dy[1] = -self.g;
    }
    fn events(&self) -> &[EventSpec] {
        &TOUCHDOWN
    }
    fn guards(&self, _t: f64, y: &State<2>, g: &mut [f64; MAX_EVENTS]) {
        g[0] = y[0];
    }
}

/// An integrator with `method` at the given tolerances.
fn integrator(method: Method, rtol: f64, atol: f64) -> Integrator {
    Integrator::new(Options {
        method,
        ..Options::new(rtol, atol)
    })
}

/// How closely `method`'s dense output reproduces a polynomial of its
/// order, relative to the step's `h |f|`: rounding only, ~1e-15 for the
/// Dormand–Prince pairs; Verner's interpolant has coefficients up to ~4e3
/// in magnitude that cancel, which leaves ~1e-11 of rounding in `f64`
/// (`integrate::tableau::vern65`'s order tests see the same residuals).
fn rounding_floor(method: Method) -> f64 {
    match method {
        Method::Vern65 => 2e-11,
        _ => 1e-14,
    }
}

/// The event time accuracy (s) on the test problems here, whose steps are
/// up to 0.5 s long with slopes up to 10: the event tolerance 1e-12 s, or
/// Verner's interpolant's rounding floor.
fn event_tol(method: Method) -> f64 {
    match method {
        Method::Vern65 => 1e-11,
        _ => 1e-12,
    }
}

fn span(t_end: f64, h_max: f64) -> Span<'static> {
    Span {
        t_end,
        breakpoints: &[],
        h_max,
    }
}

#[test]
fn harmonic_global_error_within_tolerance() {
    // One period; the global error must stay within the tolerance asked
    // for (rtol · |y| + atol), for three tolerances.
    for (method, &(rtol, atol)) in Method::ALL.iter().flat_map(|&m| {
        [(1e-6, 1e-8), (1e-8, 1e-10), (1e-10, 1e-12)]
            .iter()
            .map(move |t| (m, t))
    }) {
        let sys = Harmonic { omega: 2.0 * PI };
        let mut ig = integrator(method, rtol, atol);
        let out = ig
            .solve(
                &sys,
                0.0,
                State::<2>::new(1.0, 0.0),
                span(1.0, f64::INFINITY),
                &mut (),
            )
            .unwrap();
        assert_eq!(out.stop, Stop::End);
        assert_eq!(out.t, 1.0);
        println!(
            "{method} rtol {rtol:e}: errors {:e} {:e}",
            (out.y[0] - 1.0).abs(),
            out.y[1].abs() / (2.0 * PI)
        );
        let err_x = (out.y[0] - 1.0).abs();
        let err_v = out.y[1].abs() / (2.0 * PI);
        assert!(
            err_x <= rtol + atol,
            "{method} rtol {rtol}: x error {err_x:e}"
        );
        assert!(
            err_v <= rtol + atol,
            "{method} rtol {rtol}: v error {err_v:e}"
        );
    }
}

#[test]
fn harmonic_step_counts_pinned() {
    // Pinned so that a change to the step control or tableau shows.
    let sys = Harmonic { omega: 2.0 * PI };
    let mut ig = Integrator::new(Options::new(1e-10, 1e-12));
    ig.solve(
        &sys,
        0.0,
        State::<2>::new(1.0, 0.0),
        span(1.0, f64::INFINITY),
        &mut (),
    )
    .unwrap();
    let s = ig.stats();
    println!("{s:?}");
    assert_eq!(
        (s.accepted, s.rejected, s.rhs_evals),
        (PINNED_ACCEPTED, PINNED_REJECTED, PINNED_EVALS)
    );
}
const PINNED_ACCEPTED: usize = 222;
const PINNED_REJECTED: usize = 0;
const PINNED_EVALS: usize = 1335;

/// On a smooth problem at a tight tolerance the higher orders pay: DOP853
/// needs fewer evaluations than Verner 6(5), which needs fewer than DP5
/// (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.10: the 8th-order
/// pair wins below about 1e-7).
#[test]
fn higher_orders_take_fewer_evaluations_when_tight() {
    let sys = Harmonic { omega: 2.0 * PI };
    let evals = Method::ALL.map(|m| {
        let mut ig = integrator(m, 1e-11, 1e-13);
        ig.solve(
            &sys,
            0.0,
            State::<2>::new(1.0, 0.0),
            span(1.0, f64::INFINITY),
            &mut (),
        )
        .unwrap();
        ig.stats().rhs_evals
    });
    println!("dp5, dop853, vern65: {evals:?}");
    let [dp5, dop853, vern65] = evals;
    assert!(dop853 < vern65 && vern65 < dp5, "{evals:?}");
}

/// `y' = (q + 1) t^q` has the solution `y = t^(q+1)`: a pair whose dense
/// output is of order `p` reproduces it inside every step up to rounding
/// for `q + 1 ≤ p`, and not for `q + 1 = p + 1` (so the order is what the
/// pair claims, not more). DP5's interpolant is of order 4, Verner's of 6,
/// DOP853's of 7.
#[test]
fn dense_output_is_exact_for_polynomials_of_its_order() {
    struct Power(i32);
    impl System<1> for Power {
        fn rhs(&self, t: f64, _y: &State<1>, dy: &mut State<1>) {
            dy[0] = f64::from(self.0 + 1) * t.powi(self.0);
        }
    }
    struct Worst {
        degree: i32,
        err: f64,
    }
    impl Observer<1> for Worst {
        fn step(&mut self, s: &Step<'_, 1>) {
            let d = s.dense();
            for j in 1..8 {
                let t = s.t0() + (s.t1() - s.t0()) * f64::from(j) / 8.0;
                self.err = self.err.max((d.eval(t)[0] - t.powi(self.degree)).abs());
            }
        }
    }
    for (method, order) in [(Method::Dp5, 4), (Method::Vern65, 6), (Method::Dop853, 7)] {
        let worst = |degree: i32| {
            let mut w = Worst { degree, err: 0.0 };
            // Coarse steps (h ≤ 0.25) so that a missing order shows.
            integrator(method, 1e-3, 1e-3)
                .solve(
                    &Power(degree - 1),
                    0.0,
                    State::<1>::new(0.0),
                    span(1.0, 0.25),
                    &mut w,
                )
                .unwrap();
            w.err
        };
        let (exact, next) = (worst(order), worst(order + 1));
        println!(
            "{method}: degree {order} {exact:e}, degree {} {next:e}",
            order + 1
        );
        assert!(
            exact < rounding_floor(method),
            "{method}: degree {order} off by {exact:e}"
        );
        assert!(
            next > 100.0 * rounding_floor(method),
            "{method}: degree {} off by only {next:e}",
            order + 1
        );
    }
}

/// Between step ends the dense output of each pair follows `cos 2πt` to
/// within a few times the tolerance.
#[test]
fn dense_output_follows_the_harmonic_oscillator() {
    struct Worst(f64);
    impl Observer<2> for Worst {
        fn step(&mut self, s: &Step<'_, 2>) {
            let d = s.dense();
            for j in 1..10 {
                let t = s.t0() + (s.t1() - s.t0()) * f64::from(j) / 10.0;
                self.0 = self.0.max((d.eval(t)[0] - (2.0 * PI * t).cos()).abs());
            }
        }
    }
    for method in Method::ALL {
        let mut w = Worst(0.0);
        integrator(method, 1e-8, 1e-10)
            .solve(
                &Harmonic { omega: 2.0 * PI },
                0.0,
                State::<2>::new(1.0, 0.0),
                span(1.0, f64::INFINITY),
                &mut w,
            )
            .unwrap();
        println!("{method}: dense error {:e}", w.0);
        assert!(w.0 <= 1e-7, "{method}: dense error {:e}", w.0);
    }
}

#[test]
fn ballistic_touchdown_exact() {
    // z(t) = z0 + v0 t − g t²/2 is a quadratic, which every pair's dense
    // output reproduces exactly: the touchdown time is exact up to the
    // event tolerance of 1e-12 s (Verner's rounding floor for vern65).
    let (g, z0, v0): (f64, f64, f64) = (9.81, 1.1, 0.7);
    let exact = (v0 + (v0 * v0 + 2.0 * g * z0).sqrt()) / g;
    for (method, h_max) in Method::ALL
        .into_iter()
        .flat_map(|m| [(m, f64::INFINITY), (m, 0.05)])
    {
        let mut ig = integrator(method, 1e-10, 1e-12);
        let out = ig
            .solve(
                &Ballistic { g },
                0.0,
                State::<2>::new(z0, v0),
                span(10.0, h_max),
                &mut (),
            )
            .unwrap();
        assert_eq!(out.stop, Stop::Event(0));
        assert!(
            (out.t - exact).abs() <= event_tol(method),
            "{method} h_max {h_max}: {} vs {exact}",
            out.t
        );
        // Reported on the far side of the crossing.
        assert!(out.y[0] <= 0.0 && out.y[0] > -10.0 * event_tol(method));
    }
}

/// A guard that dips below zero for 20 ms, inside one 50 ms step of a
/// system the step control would otherwise cross in one huge step.
struct Dip;

const DIP_EVENTS: [EventSpec; 2] = [
    EventSpec::terminal(Direction::Falling).sampled(DIP_CURVATURE),
    EventSpec::recorded(Direction::Either).sampled(DIP_CURVATURE),
];
/// `|g''|` of `(t − a)(t − b)`.
const DIP_CURVATURE: f64 = 2.0;
const DIP_DOWN: f64 = 0.475;
const DIP_UP: f64 = 0.495;

impl System<1> for Dip {
    fn rhs(&self, _t: f64, _y: &State<1>, dy: &mut State<1>) {
        dy[0] = 1.0;
    }
    fn events(&self) -> &[EventSpec] {
        &DIP_EVENTS
    }
    fn guards(&self, t: f64, _y: &State<1>, g: &mut [f64; MAX_EVENTS]) {
        g[0] = (t - DIP_DOWN) * (t - DIP_UP);
        g[1] = g[0];
    }
}

#[derive(Default)]
struct Record {
    steps: Vec<(f64, f64)>,
    events: Vec<(usize, f64)>,
}

impl<const N: usize> Observer<N> for Record {
    fn step(&mut self, s: &Step<'_, N>) {
        self.steps.push((s.t0(), s.t1()));
    }
    fn event(&mut self, i: usize, t: f64, _y: &State<N>) {
        self.events.push((i, t));
    }
}

/// A guard that watches one direction finds its crossing inside a dip
/// from positive ends (`Rising`: the way back up) or a bump from negative
/// ones (`Falling`: the way back down), though both ends are on one side.
#[test]
fn one_direction_guards_search_dips_and_bumps() {
    const DOWN: f64 = 0.43;
    const UP: f64 = 0.46;
    struct OneWay(Direction, f64);
    impl System<1> for OneWay {
        fn rhs(&self, _t: f64, _y: &State<1>, dy: &mut State<1>) {
            dy[0] = 1.0;
        }
        fn events(&self) -> &[EventSpec] {
            const RISING: [EventSpec; 1] = [EventSpec::recorded(Direction::Rising).sampled(2.0)];
            const FALLING: [EventSpec; 1] = [EventSpec::recorded(Direction::Falling).sampled(2.0)];
            match self.0 {
                Direction::Rising => &RISING,
                _ => &FALLING,
            }
        }
        fn guards(&self, t: f64, _y: &State<1>, g: &mut [f64; MAX_EVENTS]) {
            g[0] = self.1 * (t - DOWN) * (t - UP);
        }
    }
    for method in Method::ALL {
        // `Rising` on the dip `(t − 0.43)(t − 0.46)`, `Falling` on the
        // bump `−(t − 0.43)(t − 0.46)`: each crosses its way at 0.46 only.
        for sys in [
            OneWay(Direction::Rising, 1.0),
            OneWay(Direction::Falling, -1.0),
        ] {
            let mut rec = Record::default();
            // Steps of 0.1 from 0: [0.4, 0.5] holds the dip, its ends
            // positive (negative for the bump).
            integrator(method, 1e-10, 1e-12)
                .solve_from(
                    &sys,
                    0.0,
                    State::<1>::new(0.0),
                    span(1.0, 0.1),
                    Some(0.1),
                    &mut rec,
                )
                .unwrap();
            assert!(rec.steps.iter().any(|&(a, b)| a < DOWN && UP < b));
            assert_eq!(
                rec.events.len(),
                1,
                "{method} {:?}: {:?}",
                sys.0,
                rec.events
            );
            assert!(
                (rec.events[0].1 - UP).abs() <= 1e-12,
                "{method} {:?}",
                sys.0
            );
        }
    }
}

#[test]
fn double_crossing_inside_one_step() {
    // Without the falling (terminal) guard: both crossings recorded.
    struct Either;
    impl System<1> for Either {
        fn rhs(&self, _t: f64, _y: &State<1>, dy: &mut State<1>) {
            dy[0] = 1.0;
        }
        fn events(&self) -> &[EventSpec] {
            &DIP_EVENTS[1..]
        }
        fn guards(&self, t: f64, y: &State<1>, g: &mut [f64; MAX_EVENTS]) {
            Dip.guards(t, y, g);
        }
    }
    for method in Method::ALL {
        let mut ig = integrator(method, 1e-10, 1e-12);
        let mut rec = Record::default();
        // Steps of 0.05 from 0 (the solution is exact at any step): the
        // step [0.45, 0.5] holds both crossings, and its first bisection
        // lands on the first exactly.
        let out = ig
            .solve_from(
                &Either,
                0.0,
                State::<1>::new(0.0),
                span(1.0, 0.05),
                Some(0.05),
                &mut rec,
            )
            .unwrap();
        assert_eq!(out.stop, Stop::End);
        assert_eq!(rec.events.len(), 2, "{method}: {:?}", rec.events);
        assert!((rec.events[0].1 - DIP_DOWN).abs() <= 1e-12, "{method}");
        assert!((rec.events[1].1 - DIP_UP).abs() <= 1e-12, "{method}");
        // Both crossings lie inside one accepted step.
        assert!(rec.steps.iter().any(|&(a, b)| a < DIP_DOWN && DIP_UP < b));

        // With it: the downward crossing stops the integration.
        let mut ig = integrator(method, 1e-10, 1e-12);
        let out = ig
            .solve(&Dip, 0.0, State::<1>::new(0.0), span(1.0, 0.05), &mut ())
            .unwrap();
        assert_eq!(out.stop, Stop::Event(0));
        assert!((out.t - DIP_DOWN).abs() <= 1e-12, "{method}: {}", out.t);
        assert!((out.y[0] - DIP_DOWN).abs() <= 1e-12, "{method}");
    }
}

#[test]
fn breakpoints_are_hit_exactly() {
    let sys = Harmonic { omega: 1.0 };
    let bps = [0.123456789, 0.5];
    for method in Method::ALL {
        let mut rec = Record::default();
        integrator(method, 1e-8, 1e-10)
            .solve(
                &sys,
                0.0,
                State::<2>::new(1.0, 0.0),
                Span {
                    t_end: 1.0,
                    breakpoints: &bps,
                    h_max: f64::INFINITY,
                },
                &mut rec,
            )
            .unwrap();
        for b in bps {
            assert!(
                rec.steps.iter().any(|&(_, t1)| t1 == b),
                "{method}: breakpoint {b} not hit"
            );
        }
    }
}

/// `y' = y²`, `y(0) = 1` blows up at `t = 1`: the step size control must
/// give up with a typed error near the singularity, not loop or panic.
#[test]
fn blow_up_is_a_typed_error() {
    struct Riccati;
    impl System<1> for Riccati {
        fn rhs(&self, _t: f64, y: &State<1>, dy: &mut State<1>) {
            dy[0] = y[0] * y[0];
        }
    }
    for method in Method::ALL {
        let err = integrator(method, 1e-10, 1e-12)
            .solve(
                &Riccati,
                0.0,
                State::<1>::new(1.0),
                span(2.0, f64::INFINITY),
                &mut (),
            )
            .unwrap_err();
        match err {
            IntegrateError::StepSizeTooSmall { t, h } => {
                assert!(
                    (t - 1.0).abs() < 1e-6 && h < 1e-14,
                    "{method}: t = {t}, h = {h}"
                )
            }
            IntegrateError::NonFinite { t } => {
                assert!((t - 1.0).abs() < 1e-6, "{method}: t = {t}")
            }
            other => panic!("{method}: unexpected {other:?}"),
        }
    }
}

/// A dip of 4.7 ms and 5.5 µm depth inside one 20 ms step: found by the
/// curvature-bound bisection wherever it falls in the step.
#[test]
fn short_shallow_dip_is_found() {
    struct Short {
        down: f64,
    }
    const WIDTH: f64 = 4.7e-3;
    const EVENTS: [EventSpec; 1] = [EventSpec::terminal(Direction::Falling).sampled(2.0)];
    impl System<1> for Short {
        fn rhs(&self, _t: f64, _y: &State<1>, dy: &mut State<1>) {
            dy[0] = 1.0;
        }
        fn events(&self) -> &[EventSpec] {
            &EVENTS
        }
        fn guards(&self, t: f64, _y: &State<1>, g: &mut [f64; MAX_EVENTS]) {
            g[0] = (t - self.down) * (t - self.down - WIDTH);
        }
    }
    for (method, i) in Method::ALL
        .into_iter()
        .flat_map(|m| (0..50).map(move |i| (m, i)))
    {
        let down = 0.4 + 0.0013 * i as f64;
        let mut ig = integrator(method, 1e-10, 1e-12);
        let out = ig
            .solve(
                &Short { down },
                0.0,
                State::<1>::new(0.0),
                span(1.0, 0.02),
                &mut (),
            )
            .unwrap();
        assert_eq!(out.stop, Stop::Event(0), "{method}: dip at {down} missed");
        assert!(
            (out.t - down).abs() <= 1e-12,
            "{method}: {} vs {down}",
            out.t
        );
    }
}
