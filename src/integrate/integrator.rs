//! The stepper: adaptive steps of an embedded pair with PI step control,
//! breakpoints and event location on the dense output.

use std::cell::Cell;

use super::control::PiControl;
use super::dense::{Dense, Interpolant, Step};
use super::events::{self, EventSpec};
use super::method::Method;
use super::options::Options;
use super::outcome::{IntegrateError, Outcome, Span, Stats, Stop};
use super::pairs::{Dop853, Dp5, Pair, Tol, Vern65};
use super::system::{Observer, State, System, MAX_EVENTS};

/// The event-triggered integrator, stepping with the pair of
/// [`Options::method`]. Holds only options and counters; the state lives on
/// the stack of [`Integrator::solve`].
#[derive(Clone, Debug)]
pub struct Integrator {
    opts: Options,
    stats: Stats,
}

impl Integrator {
    /// An integrator with the given options.
    pub fn new(opts: Options) -> Integrator {
        Integrator {
            opts,
            stats: Stats::default(),
        }
    }

    /// The options in use.
    pub fn options(&self) -> &Options {
        &self.opts
    }

    /// Work done since construction or the last reset.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Clears the work counters.
    pub fn reset_stats(&mut self) {
        self.stats = Stats::default();
    }

    /// Integrates `sys` from `(t0, y0)` until a terminal event or
    /// `span.t_end`, reporting accepted steps and non-terminal events to
    /// `observer`.
    pub fn solve<const N: usize, S, O>(
        &mut self,
        sys: &S,
        t0: f64,
        y0: State<N>,
        span: Span<'_>,
        observer: &mut O,
    ) -> Result<Outcome<N>, IntegrateError>
    where
        S: System<N>,
        O: Observer<N> + ?Sized,
    {
        self.solve_from(sys, t0, y0, span, None, observer)
    }

    /// [`Integrator::solve`] starting with the step `h0` (s) instead of the
    /// estimated initial step, e.g. the [`Outcome::h_next`] of the call that
    /// integrated up to `t0`, when the integration goes on across a point
    /// where only the slope's derivatives jump (a thrust switch). `None`, or
    /// a step that is not a positive number, estimates it.
    pub fn solve_from<const N: usize, S, O>(
        &mut self,
        sys: &S,
        t0: f64,
        y0: State<N>,
        span: Span<'_>,
        h0: Option<f64>,
        observer: &mut O,
    ) -> Result<Outcome<N>, IntegrateError>
    where
        S: System<N>,
        O: Observer<N> + ?Sized,
    {
        match self.opts.method {
            Method::Dp5 => self.run::<Dp5, N, S, O>(sys, t0, y0, span, h0, observer),
            Method::Dop853 => self.run::<Dop853, N, S, O>(sys, t0, y0, span, h0, observer),
            Method::Vern65 => self.run::<Vern65, N, S, O>(sys, t0, y0, span, h0, observer),
        }
    }

    /// [`Integrator::solve_from`] with the pair `P`.
    fn run<P: Pair<N>, const N: usize, S, O>(
        &mut self,
        sys: &S,
        t0: f64,
        y0: State<N>,
        span: Span<'_>,
        h0: Option<f64>,
        observer: &mut O,
    ) -> Result<Outcome<N>, IntegrateError>
    where
        S: System<N>,
        O: Observer<N> + ?Sized,
    {
        let specs = sys.events();
        if specs.len() > MAX_EVENTS {
            return Err(IntegrateError::TooManyEvents { count: specs.len() });
        }
        let opts = self.opts;
        let mut t = t0;
        let mut y = y0;
        if t >= span.t_end {
            return Ok(Outcome {
                stop: Stop::End,
                t,
                y,
                h_next: h0.unwrap_or(f64::NAN),
            });
        }
        let mut f = State::<N>::zeros();
        self.eval(sys, t, &y, &mut f);
        let mut g_prev = [0.0; MAX_EVENTS];
        if !specs.is_empty() {
            sys.guards(t, &y, &mut g_prev);
            self.stats.guard_evals += 1;
        }
        let mut bp = span
            .breakpoints
            .iter()
            .copied()
            .filter(move |&b| b > t0)
            .peekable();
        let mut h = match h0 {
            Some(h) if h > 0.0 && h.is_finite() => h.min(span.h_max),
            _ => self.initial_step(sys, t, &y, &f, span.h_max, P::ORDER)?,
        };
        let mut ctl = PiControl::new(P::CONTROL);
        let tol = Tol {
            rtol: opts.rtol,
            atol: opts.atol,
            n_err: opts.error_components.clamp(1, N.max(1)),
        };
        let mut steps = 0usize;
        loop {
            // The next time that must be hit exactly.
            let mut target = span.t_end;
            let mut at_breakpoint = false;
            while let Some(&b) = bp.peek() {
                if b <= t {
                    bp.next();
                } else {
                    if b < target {
                        target = b;
                        at_breakpoint = true;
                    }
                    break;
                }
            }
            // A target closer than the smallest step counts as reached.
            if target - t <= opts.h_min {
                if at_breakpoint {
                    bp.next();
                    self.eval(sys, t, &y, &mut f);
                    continue;
                }
                return Ok(Outcome {
                    stop: Stop::End,
                    t,
                    y,
                    h_next: h,
                });
            }
            h = h.min(span.h_max);
            // Land exactly on the target; stretch slightly rather than leave
            // a sliver of a step behind.
            let landing = t + 1.01 * h >= target;
            if landing {
                h = target - t;
            }
            if h < opts.h_min {
                return Err(IntegrateError::StepSizeTooSmall { t, h });
            }
            let trial = P::attempt(sys, t, &y, &f, h, &tol);
            self.stats.rhs_evals += P::ATTEMPT_EVALS;
            let err = trial.err;
            if !err.is_finite() {
                h *= 0.1;
                if h < opts.h_min {
                    return Err(IntegrateError::NonFinite { t });
                }
                self.stats.rejected += 1;
                ctl.reject();
                continue;
            }
            let h_next = ctl.next(h, err);
            if err > 1.0 {
                self.stats.rejected += 1;
                h = h_next;
                continue;
            }
            // Accepted.
            self.stats.accepted += 1;
            steps += 1;
            let t1 = if landing { target } else { t + h };
            let mut evals = 0;
            let (f1, g1) = P::end_slope(sys, t + h, &trial, &mut evals);
            let y1 = trial.y1;
            let interp = Accepted::<P, N, S> {
                sys,
                t0: t,
                h,
                y0: &y,
                f0: &f,
                y1: &y1,
                f1: &f1,
                stages: &trial.stages,
                evals: Cell::new(evals),
            };
            let step = Step {
                t0: t,
                t_full: t1,
                y_full: &y1,
                f_full: &f1,
                interp: &interp,
                t_end: t1,
                y_end: &y1,
            };
            // The guards at the step's end came with its slope, unless the
            // step landed on a target that `t + h` misses by a rounding.
            let g_end = (t1 == t + h).then_some(g1);
            let event = self.locate_events(sys, &y, &step, g_end, &mut g_prev, observer);
            if let Some((index, te, ye)) = event {
                // The observer sees the step up to the event only.
                observer.step(&Step {
                    t_end: te,
                    y_end: &ye,
                    ..step
                });
                self.stats.rhs_evals += interp.evals.get();
                return Ok(Outcome {
                    stop: Stop::Event(index),
                    t: te,
                    y: ye,
                    h_next,
                });
            }
            observer.step(&step);
            self.stats.rhs_evals += interp.evals.get();
            t = t1;
            y = y1;
            f = f1;
            if landing {
                if !at_breakpoint {
                    return Ok(Outcome {
                        stop: Stop::End,
                        t,
                        y,
                        h_next,
                    });
                }
                bp.next();
                // The slope may jump at a breakpoint.
                self.eval(sys, t, &y, &mut f);
            }
            if steps >= opts.max_steps {
                return Err(IntegrateError::TooManySteps {
                    steps,
                    t_end: span.t_end,
                });
            }
            h = h_next;
        }
    }

    #[inline]
    fn eval<const N: usize, S: System<N>>(
        &mut self,
        sys: &S,
        t: f64,
        y: &State<N>,
        dy: &mut State<N>,
    ) {
        self.stats.rhs_evals += 1;
        sys.rhs(t, y, dy);
    }

    /// Initial step size (Hairer, Nørsett & Wanner, §II.4, and `HINIT` of
    /// their DOPRI5): an explicit Euler probe to estimate the second
    /// derivative, repeated at the larger step while the estimate's cap of
    /// 100 probe steps binds; `order` is the pair's.
    fn initial_step<const N: usize, S: System<N>>(
        &mut self,
        sys: &S,
        t: f64,
        y: &State<N>,
        f: &State<N>,
        h_max: f64,
        order: i32,
    ) -> Result<f64, IntegrateError> {
        let (rtol, atol) = (self.opts.rtol, self.opts.atol);
        let n_err = self.opts.error_components.min(N);
        let sc = y.map(|v| atol + rtol * v.abs());
        let norm2 = |v: &State<N>| -> f64 { (0..n_err).map(|i| (v[i] / sc[i]).powi(2)).sum() };
        let dnf = norm2(f);
        let dny = norm2(y);
        if !(dnf.is_finite() && dny.is_finite()) {
            return Err(IntegrateError::NonFinite { t });
        }
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(h_max);
        // Hairer's estimate caps the step at 100 times the probe's, whose
        // second difference was measured at the probe's scale. Where the
        // cap binds (a state with components at zero, such as `x` and `zd`
        // at an apex, has their scale `atol`, which makes the first guess
        // tiny), the probe is taken again at the capped step: at most
        // `PROBES` evaluations in all.
        let mut f1 = State::<N>::zeros();
        for _ in 0..PROBES {
            self.eval(sys, t + h, &(y + f * h), &mut f1);
            let der2 = norm2(&(f1 - f)).sqrt() / h;
            let der12 = der2.max(dnf.sqrt());
            let h1 = if der12 <= 1e-15 {
                (h * 1e-3).max(1e-6)
            } else {
                (0.01 / der12).powf(1.0 / order as f64)
            };
            let capped = 100.0 * h < h1;
            h = (100.0 * h).min(h1).min(h_max);
            if !capped || h >= h_max {
                break;
            }
        }
        if h.is_finite() {
            Ok(h)
        } else {
            Err(IntegrateError::NonFinite { t })
        }
    }

    /// Checks every guard over the accepted step, bisecting it on the dense
    /// output as long as a guard's curvature bound leaves room for a crossing
    /// hidden between two samples (all guards are evaluated together
    /// anyway), reports the
    /// non-terminal events to `observer` in time order and returns the first
    /// terminal event, if any, with its time and state. `g1` are the guards
    /// at the step's end if known. Updates `g_prev` to the guard values at
    /// the end of the step.
    fn locate_events<const N: usize, S, O>(
        &mut self,
        sys: &S,
        y0: &State<N>,
        step: &Step<'_, N>,
        g1: Option<[f64; MAX_EVENTS]>,
        g_prev: &mut [f64; MAX_EVENTS],
        observer: &mut O,
    ) -> Option<(usize, f64, State<N>)>
    where
        S: System<N>,
        O: Observer<N> + ?Sized,
    {
        let specs = sys.events();
        let n_ev = specs.len();
        if n_ev == 0 {
            return None;
        }
        let (t0, t1) = (step.t0, step.t_full);
        let g_end = g1.unwrap_or_else(|| {
            let mut g = [0.0; MAX_EVENTS];
            sys.guards(t1, step.y_full, &mut g);
            g
        });
        self.stats.guard_evals += 1;
        // The state-dependent bounds over the whole step, once.
        let mut over = [f64::INFINITY; MAX_EVENTS];
        if self.opts.hidden_crossings {
            for (i, k) in over.iter_mut().enumerate().take(n_ev) {
                *k = sys.curvature_over(i, t0, y0, t1, step.y_full);
            }
        }
        let hidden = self.opts.hidden_crossings;
        // The common case: no sign change and no room for a hidden one.
        if (0..n_ev).all(|i| {
            !specs[i].direction.crosses(g_prev[i], g_end[i])
                && !may_hide(
                    hidden,
                    sys,
                    specs,
                    &over,
                    i,
                    (t0, t1),
                    (g_prev[i], g_end[i]),
                )
        }) {
            g_prev[..n_ev].copy_from_slice(&g_end[..n_ev]);
            return None;
        }
        let mut search = Search {
            sys,
            specs,
            step,
            observer,
            over,
            hidden_crossings: hidden,
            event_tol: self.opts.event_tol,
            dense: None,
            splits: 0,
            guard_evals: 0,
        };
        let whole = Interval {
            ta: t0,
            tb: t1,
            ga: *g_prev,
            gb: g_end,
        };
        let event = search.interval(&whole, 0);
        self.stats.guard_evals += search.guard_evals;
        if event.is_none() {
            g_prev[..n_ev].copy_from_slice(&g_end[..n_ev]);
        }
        event
    }
}

/// Whether guard `i` of `sys` (specs `specs`) could cross and come back
/// unseen over `(ta, tb)`, where it is `(ga, gb)`: within the smaller of
/// its time-only bound and the step's state-dependent one, `over[i]`
/// (never, with the search of hidden crossings off).
#[inline]
fn may_hide<const N: usize, S: System<N>>(
    hidden_crossings: bool,
    sys: &S,
    specs: &[EventSpec],
    over: &[f64; MAX_EVENTS],
    i: usize,
    (ta, tb): (f64, f64),
    (ga, gb): (f64, f64),
) -> bool {
    hidden_crossings && specs[i].may_hide(sys.curvature(i, ta, tb).min(over[i]), ga, gb, tb - ta)
}

/// Most Euler probes of the initial-step estimate (each a right-hand-side
/// evaluation; each lets the step grow 100-fold).
const PROBES: usize = 3;

/// Deepest bisection of a step in the search for hidden crossings
/// (2⁻⁴⁰ of the step: far below any event tolerance).
const MAX_DEPTH: usize = 40;

/// Most bisections of one step (a bound on the work whatever the guard's
/// curvature bound; with a valid bound a step needs a handful).
const MAX_SPLITS: usize = 256;

/// A piece of an accepted step with the guard values at its ends.
#[derive(Clone, Copy, Debug)]
struct Interval {
    ta: f64,
    tb: f64,
    ga: [f64; MAX_EVENTS],
    gb: [f64; MAX_EVENTS],
}

/// The search of one accepted step for crossings, hidden ones included:
/// a depth-first bisection on the call stack, earlier half first, so that
/// events come out in time order.
struct Search<'a, 'o, const N: usize, S, O: ?Sized> {
    sys: &'a S,
    specs: &'a [EventSpec],
    step: &'a Step<'a, N>,
    observer: &'o mut O,
    /// The state-dependent curvature bounds over the whole step.
    over: [f64; MAX_EVENTS],
    hidden_crossings: bool,
    event_tol: f64,
    /// The step's dense output, built the first time it is needed.
    dense: Option<Dense<N>>,
    splits: usize,
    guard_evals: usize,
}

impl<const N: usize, S: System<N>, O: Observer<N> + ?Sized> Search<'_, '_, N, S, O> {
    fn dense(&mut self) -> &Dense<N> {
        let step = self.step;
        self.dense.get_or_insert_with(|| step.dense())
    }

    /// Whether guard `i` could cross and come back unseen between `ta` and
    /// `tb`, where it is `ga` and `gb`.
    fn may_hide(&self, i: usize, ta: f64, tb: f64, ga: f64, gb: f64) -> bool {
        may_hide(
            self.hidden_crossings,
            self.sys,
            self.specs,
            &self.over,
            i,
            (ta, tb),
            (ga, gb),
        )
    }

    /// The guards at `t` on the step's dense output.
    fn guards_at(&mut self, t: f64) -> [f64; MAX_EVENTS] {
        let mut g = [0.0; MAX_EVENTS];
        let y = self.dense().eval(t);
        self.sys.guards(t, &y, &mut g);
        self.guard_evals += 1;
        g
    }

    /// Searches `iv`, `depth` bisections deep: reports its non-terminal
    /// events to the observer in time order and returns the first terminal
    /// one, if any, with its time and state.
    fn interval(&mut self, iv: &Interval, depth: usize) -> Option<(usize, f64, State<N>)> {
        let n_ev = self.specs.len();
        let width = iv.tb - iv.ta;
        let hidden = self.splits < MAX_SPLITS
            && (0..n_ev).any(|i| self.may_hide(i, iv.ta, iv.tb, iv.ga[i], iv.gb[i]));
        if hidden && depth < MAX_DEPTH && width > self.event_tol {
            self.splits += 1;
            // Bisect: the sag bound shrinks as width², so this ends
            // quickly unless a guard grazes zero.
            let mut tm = iv.ta + 0.5 * width;
            let mut gm = self.guards_at(tm);
            // A guard exactly zero at the split would hide which side it
            // goes on to (a dip that starts there and comes back up inside
            // the half unseen): split a little earlier instead.
            if (0..n_ev).any(|i| gm[i] == 0.0 && iv.ga[i] != 0.0 && iv.gb[i] != 0.0) {
                tm = iv.ta + 0.5 * width * (1.0 - 1.0 / 1024.0);
                gm = self.guards_at(tm);
            }
            let left = Interval {
                tb: tm,
                gb: gm,
                ..*iv
            };
            if let Some(event) = self.interval(&left, depth + 1) {
                return Some(event);
            }
            let right = Interval {
                ta: tm,
                ga: gm,
                ..*iv
            };
            return self.interval(&right, depth + 1);
        }
        // Crossings in this sub-interval, refined, in time order.
        let mut found: [(f64, usize); MAX_EVENTS] = [(f64::INFINITY, 0); MAX_EVENTS];
        let mut n_found = 0;
        for i in 0..n_ev {
            if self.specs[i].direction.crosses(iv.ga[i], iv.gb[i]) {
                let d = *self.dense();
                let sys = self.sys;
                let mut g = [0.0; MAX_EVENTS];
                let (root, evals) = events::illinois(
                    |t| {
                        sys.guards(t, &d.eval(t), &mut g);
                        g[i]
                    },
                    iv.ta,
                    iv.tb,
                    iv.ga[i],
                    iv.gb[i],
                    self.event_tol,
                );
                self.guard_evals += evals;
                found[n_found] = (root, i);
                n_found += 1;
            }
        }
        let found = &mut found[..n_found];
        found.sort_by(|a, b| a.0.total_cmp(&b.0));
        for &(te, i) in found.iter() {
            let ye = if te == self.step.t_full {
                *self.step.y_full
            } else {
                self.dense().eval(te)
            };
            if self.specs[i].terminal {
                return Some((i, te, ye));
            }
            self.observer.event(i, te, &ye);
        }
        None
    }
}

/// An accepted step's data, from which its dense output is built on demand.
struct Accepted<'a, P: Pair<N>, const N: usize, S> {
    sys: &'a S,
    t0: f64,
    h: f64,
    y0: &'a State<N>,
    f0: &'a State<N>,
    y1: &'a State<N>,
    f1: &'a State<N>,
    stages: &'a P::Stages,
    /// Evaluations made for this step beyond the attempt's.
    evals: Cell<usize>,
}

impl<P: Pair<N>, const N: usize, S: System<N>> Interpolant<N> for Accepted<'_, P, N, S> {
    fn dense(&self) -> Dense<N> {
        P::dense(
            self.sys,
            self.t0,
            self.h,
            self.y0,
            self.f0,
            self.y1,
            self.f1,
            self.stages,
            &self.evals,
        )
    }
}
