//! The Dormand–Prince 5(4) stepper with PI step control, breakpoints and
//! event location on the dense output.

use super::control::PiControl;
use super::dense::{Dense, Step};
use super::events;
use super::options::Options;
use super::outcome::{IntegrateError, Outcome, Span, Stats, Stop};
use super::system::{Observer, State, System, MAX_EVENTS};
use super::tableau::dp5::*;

/// The Dormand–Prince 5(4) integrator. Holds only options and counters; the
/// state lives on the stack of [`Dopri5::solve`].
#[derive(Clone, Debug)]
pub struct Dopri5 {
    opts: Options,
    stats: Stats,
}

impl Dopri5 {
    /// An integrator with the given options.
    pub fn new(opts: Options) -> Dopri5 {
        Dopri5 {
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

    /// [`Dopri5::solve`] starting with the step `h0` (s) instead of the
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
            _ => self.initial_step(sys, t, &y, &f, span.h_max)?,
        };
        let mut ctl = PiControl::dopri5();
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
            let (y1, f1, err, k) = self.try_step(sys, t, &y, &f, h);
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
            let step = Step {
                t0: t,
                t_full: t1,
                h,
                y0: &y,
                y_full: &y1,
                k1: &f,
                k: &k,
                t_end: t1,
                y_end: &y1,
            };
            if let Some((index, te, ye)) = self.locate_events(sys, &step, &mut g_prev, observer) {
                // The observer sees the step up to the event only.
                observer.step(&Step {
                    t_end: te,
                    y_end: &ye,
                    ..step
                });
                return Ok(Outcome {
                    stop: Stop::Event(index),
                    t: te,
                    y: ye,
                    h_next,
                });
            }
            observer.step(&step);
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

    /// One Dormand–Prince step of size `h` from `(t, y)` with slope `f`:
    /// the new state, its slope (FSAL), the scaled error norm and the
    /// interior stages needed for dense output. Written as explicit loops
    /// over the components so that no temporaries are formed.
    #[inline]
    fn try_step<const N: usize, S: System<N>>(
        &mut self,
        sys: &S,
        t: f64,
        y: &State<N>,
        f: &State<N>,
        h: f64,
    ) -> (State<N>, State<N>, f64, [State<N>; 5]) {
        let k1 = f;
        let mut k = [State::<N>::zeros(); 6];
        let mut yt = State::<N>::zeros();
        // Six evaluations, counted at once.
        self.stats.rhs_evals += 6;
        for i in 0..N {
            yt[i] = y[i] + h * (A21 * k1[i]);
        }
        sys.rhs(t + C2 * h, &yt, &mut k[0]);
        for i in 0..N {
            yt[i] = y[i] + h * (A31 * k1[i] + A32 * k[0][i]);
        }
        sys.rhs(t + C3 * h, &yt, &mut k[1]);
        for i in 0..N {
            yt[i] = y[i] + h * (A41 * k1[i] + A42 * k[0][i] + A43 * k[1][i]);
        }
        sys.rhs(t + C4 * h, &yt, &mut k[2]);
        for i in 0..N {
            yt[i] = y[i] + h * (A51 * k1[i] + A52 * k[0][i] + A53 * k[1][i] + A54 * k[2][i]);
        }
        sys.rhs(t + C5 * h, &yt, &mut k[3]);
        for i in 0..N {
            yt[i] = y[i]
                + h * (A61 * k1[i] + A62 * k[0][i] + A63 * k[1][i] + A64 * k[2][i] + A65 * k[3][i]);
        }
        sys.rhs(t + h, &yt, &mut k[4]);
        let mut y1 = State::<N>::zeros();
        for i in 0..N {
            y1[i] = y[i]
                + h * (A71 * k1[i] + A73 * k[1][i] + A74 * k[2][i] + A75 * k[3][i] + A76 * k[4][i]);
        }
        sys.rhs(t + h, &y1, &mut k[5]);
        let (rtol, atol) = (self.opts.rtol, self.opts.atol);
        let n_err = self.opts.error_components.min(N);
        let mut sum = 0.0;
        for i in 0..n_err {
            let e = h
                * (E1 * k1[i]
                    + E3 * k[1][i]
                    + E4 * k[2][i]
                    + E5 * k[3][i]
                    + E6 * k[4][i]
                    + E7 * k[5][i]);
            let (a, b) = (y[i].abs(), y1[i].abs());
            // `f64::max` handles NaN, which costs; a NaN here makes `err`
            // NaN anyway, and the step is rejected.
            let sc = atol + rtol * if a > b { a } else { b };
            let r = e / sc;
            sum += r * r;
        }
        let err = (sum / n_err as f64).sqrt();
        let [_, k3, k4, k5, k6, k7] = k;
        (y1, k7, err, [k3, k4, k5, k6, k7])
    }

    /// Initial step size (Hairer, Nørsett & Wanner, §II.4, and `HINIT` of
    /// their DOPRI5): one explicit Euler probe to estimate the second
    /// derivative.
    fn initial_step<const N: usize, S: System<N>>(
        &mut self,
        sys: &S,
        t: f64,
        y: &State<N>,
        f: &State<N>,
        h_max: f64,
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
        let mut f1 = State::<N>::zeros();
        self.eval(sys, t + h, &(y + f * h), &mut f1);
        let der2 = norm2(&(f1 - f)).sqrt() / h;
        let der12 = der2.max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(1.0 / 5.0)
        };
        let h = (100.0 * h).min(h1).min(h_max);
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
    /// terminal event, if any, with its time and state. Updates `g_prev` to
    /// the guard values at the end of the step.
    fn locate_events<const N: usize, S, O>(
        &mut self,
        sys: &S,
        step: &Step<'_, N>,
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
        let mut g_end = [0.0; MAX_EVENTS];
        sys.guards(t1, step.y_full, &mut g_end);
        self.stats.guard_evals += 1;
        let may_hide = |i: usize, ta: f64, tb: f64, ga: f64, gb: f64| {
            self.opts.hidden_crossings
                && specs[i].may_hide(sys.curvature(i, ta, tb), ga, gb, tb - ta)
        };
        // The common case: no sign change and no room for a hidden one.
        if (0..n_ev).all(|i| {
            !specs[i].direction.crosses(g_prev[i], g_end[i])
                && !may_hide(i, t0, t1, g_prev[i], g_end[i])
        }) {
            g_prev[..n_ev].copy_from_slice(&g_end[..n_ev]);
            return None;
        }
        let mut dense: Option<Dense<N>> = None;
        // Sub-intervals still to check, latest last so that the earliest is
        // popped first: events come out in time order.
        let mut stack = [Interval {
            ta: t0,
            tb: t1,
            ga: *g_prev,
            gb: g_end,
            depth: 0,
        }; MAX_DEPTH + 1];
        let mut len = 1;
        let mut splits = 0;
        while len > 0 {
            len -= 1;
            let iv = stack[len];
            let width = iv.tb - iv.ta;
            let hidden = splits < MAX_SPLITS
                && (0..n_ev).any(|i| may_hide(i, iv.ta, iv.tb, iv.ga[i], iv.gb[i]));
            if hidden && iv.depth < MAX_DEPTH && width > self.opts.event_tol {
                splits += 1;
                // Bisect: the sag bound shrinks as width², so this ends
                // quickly unless a guard grazes zero.
                let tm = iv.ta + 0.5 * width;
                let ym = dense.get_or_insert_with(|| step.dense()).eval(tm);
                let mut gm = [0.0; MAX_EVENTS];
                sys.guards(tm, &ym, &mut gm);
                self.stats.guard_evals += 1;
                let depth = iv.depth + 1;
                stack[len] = Interval {
                    ta: tm,
                    tb: iv.tb,
                    ga: gm,
                    gb: iv.gb,
                    depth,
                };
                stack[len + 1] = Interval {
                    ta: iv.ta,
                    tb: tm,
                    ga: iv.ga,
                    gb: gm,
                    depth,
                };
                len += 2;
                continue;
            }
            // Crossings in this sub-interval, refined, in time order.
            let mut found: [(f64, usize); MAX_EVENTS] = [(f64::INFINITY, 0); MAX_EVENTS];
            let mut n_found = 0;
            for i in 0..n_ev {
                if specs[i].direction.crosses(iv.ga[i], iv.gb[i]) {
                    let d = *dense.get_or_insert_with(|| step.dense());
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
                        self.opts.event_tol,
                    );
                    self.stats.guard_evals += evals;
                    found[n_found] = (root, i);
                    n_found += 1;
                }
            }
            let found = &mut found[..n_found];
            found.sort_by(|a, b| a.0.total_cmp(&b.0));
            for &(te, i) in found.iter() {
                let ye = if te == t1 {
                    *step.y_full
                } else {
                    dense.get_or_insert_with(|| step.dense()).eval(te)
                };
                if specs[i].terminal {
                    return Some((i, te, ye));
                }
                observer.event(i, te, &ye);
            }
        }
        g_prev[..n_ev].copy_from_slice(&g_end[..n_ev]);
        None
    }
}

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
    depth: usize,
}
