//! Event-triggered Dormand–Prince 5(4) integration.
//!
//! One integrator core for every phase of every model: a [`System`] gives its
//! right-hand side and its guards, [`Dopri5::solve`] integrates it from `t0`
//! until a terminal event fires or `t_end` is reached, stepping exactly onto
//! breakpoints (where the right-hand side is not smooth) on the way.
//!
//! * Adaptive steps with PI control (Hairer, Nørsett & Wanner, *Solving ODEs
//!   I*, §II.4; Gustafsson 1991), FSAL, fourth-order dense output.
//! * Events: guards are checked at the ends of every accepted step. A guard
//!   that can dip through zero and back inside one step declares a bound `κ`
//!   on `|g''|`; it then lies above the chord between two samples less
//!   `κ w²/8`, and the step is bisected on the dense output until that bound
//!   rules out a hidden crossing in every piece, or a sign change shows. A
//!   sign change in the requested direction is bracketed and refined with
//!   the Illinois method to a bracket no wider than `event_tol` (1e-12 s by
//!   default); the reported event time is the side of the bracket past the
//!   crossing, so the next phase starts with its guard already crossed.
//! * The state is a fixed-size `SVector<f64, N>`: no heap allocation.

mod control;
mod events;
pub(crate) mod tableau;

pub use events::{Direction, EventSpec};

use control::PiControl;
use nalgebra::SVector;
use tableau::*;

/// The state of an `N`-dimensional system.
pub type State<const N: usize> = SVector<f64, N>;

/// Most guards one system may have.
pub const MAX_EVENTS: usize = 8;

/// A smooth system with guards, integrated by [`Dopri5`].
pub trait System<const N: usize> {
    /// `dy = f(t, y)`, written in place.
    fn rhs(&self, t: f64, y: &State<N>, dy: &mut State<N>);

    /// The guards this system watches (at most [`MAX_EVENTS`]).
    fn events(&self) -> &[EventSpec] {
        &[]
    }

    /// The values of all guards at `(t, y)`, written to `g[..events().len()]`;
    /// an event fires where its guard crosses zero in the direction of its
    /// [`EventSpec`].
    fn guards(&self, _t: f64, _y: &State<N>, _g: &mut [f64; MAX_EVENTS]) {}

    /// A bound on `|g''|` of guard `index` over `[ta, tb]`, for the search of
    /// crossings hidden inside a step; by default the event's fixed
    /// [`EventSpec::curvature`]. A system whose guard is curved only part of
    /// the time (a swing that ends) can give a sharper bound.
    fn curvature(&self, index: usize, _ta: f64, _tb: f64) -> f64 {
        self.events()[index].curvature
    }
}

/// Receives every accepted step and every non-terminal event.
pub trait Observer<const N: usize> {
    /// Called once per accepted step.
    fn step(&mut self, _step: &Step<'_, N>) {}
    /// Called when non-terminal event `index` fires at `(t, y)`.
    fn event(&mut self, _index: usize, _t: f64, _y: &State<N>) {}
}

/// The observer that ignores everything.
impl<const N: usize> Observer<N> for () {}

/// Tolerances and limits of the integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Relative tolerance of the local error (-).
    pub rtol: f64,
    /// Absolute tolerance of the local error (state units).
    pub atol: f64,
    /// Smallest step before the integration is declared failed (s).
    pub h_min: f64,
    /// Width of the bracket an event time is refined to (s).
    pub event_tol: f64,
    /// Whether steps are bisected in search of crossings hidden between
    /// samples, for guards with a curvature bound (see
    /// [`EventSpec::curvature`]). On by default; off only to show what it
    /// finds.
    pub hidden_crossings: bool,
    /// Most accepted steps in one call of [`Dopri5::solve`].
    pub max_steps: usize,
    /// How many leading state components enter the error norm. Trailing
    /// components that feed nothing back (quadratures such as a work
    /// integral) may be left out of step control, as CVODES does for
    /// quadratures with `errconQ = false`: they are then integrated with the
    /// steps the rest of the state needs.
    pub error_components: usize,
}

impl Options {
    /// Defaults with the given tolerances: `h_min = 1e-14` s (MODEL.md §3),
    /// `event_tol = 1e-12` s, hidden crossings searched, 10⁶ steps.
    pub fn new(rtol: f64, atol: f64) -> Options {
        Options {
            rtol,
            atol,
            h_min: 1e-14,
            event_tol: 1e-12,
            hidden_crossings: true,
            max_steps: 1_000_000,
            error_components: usize::MAX,
        }
    }
}

/// Where one call of [`Dopri5::solve`] must stop or step exactly.
#[derive(Clone, Copy, Debug)]
pub struct Span<'a> {
    /// Integrate no further than this time (s).
    pub t_end: f64,
    /// Times the integrator steps onto exactly (sorted; those outside
    /// `(t0, t_end)` are ignored) because the right-hand side is not smooth
    /// there. The slope is re-evaluated after each.
    pub breakpoints: &'a [f64],
    /// Largest step allowed (s).
    pub h_max: f64,
}

/// Why [`Dopri5::solve`] returned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stop {
    /// Terminal event `index` fired.
    Event(usize),
    /// `t_end` was reached.
    End,
}

/// The end of one call of [`Dopri5::solve`].
#[derive(Clone, Copy, Debug)]
pub struct Outcome<const N: usize> {
    /// Why it stopped.
    pub stop: Stop,
    /// Time reached (s).
    pub t: f64,
    /// State at `t`.
    pub y: State<N>,
}

/// Work counters, accumulated over calls until [`Dopri5::reset_stats`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Right-hand-side evaluations.
    pub rhs_evals: usize,
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Guard evaluations (sampling and root finding).
    pub guard_evals: usize,
}

/// Integration failures. Each carries the time at which it happened.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum IntegrateError {
    /// The step size control asked for a step below `h_min`.
    #[error("integration step fell to {h:e} s (below the limit) at t = {t:?} s")]
    StepSizeTooSmall { t: f64, h: f64 },
    /// The right-hand side produced a non-finite value.
    #[error("the right-hand side is not finite at t = {t:?} s")]
    NonFinite { t: f64 },
    /// More than `max_steps` accepted steps.
    #[error("more than {steps} integration steps without reaching t = {t_end:?} s")]
    TooManySteps { steps: usize, t_end: f64 },
    /// The system declares more guards than [`MAX_EVENTS`].
    #[error("a system may have at most {MAX_EVENTS} guards, this one has {count}")]
    TooManyEvents { count: usize },
}

/// The dense output of one accepted step: a quartic in `σ = (t − t0)/h`.
///
/// ```text
/// y(t0 + σ h) = r0 + σ (r1 + (1 − σ) (r2 + σ (r3 + (1 − σ) r4)))
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Dense<const N: usize> {
    t0: f64,
    h: f64,
    r: [State<N>; 5],
}

impl<const N: usize> Dense<N> {
    /// Start of the step (s).
    pub fn t0(&self) -> f64 {
        self.t0
    }

    /// End of the step (s).
    pub fn t1(&self) -> f64 {
        self.t0 + self.h
    }

    /// The state at `t` (meant for `t` inside the step).
    #[inline]
    pub fn eval(&self, t: f64) -> State<N> {
        let s = (t - self.t0) / self.h;
        let s1 = 1.0 - s;
        let r = &self.r;
        let mut y = State::<N>::zeros();
        for i in 0..N {
            y[i] = r[0][i] + s * (r[1][i] + s1 * (r[2][i] + s * (r[3][i] + s1 * r[4][i])));
        }
        y
    }
}

/// One accepted step, as an [`Observer`] sees it.
#[derive(Clone, Copy, Debug)]
pub struct Step<'a, const N: usize> {
    t0: f64,
    /// The end of the accepted step (the dense output spans it).
    t_full: f64,
    h: f64,
    y0: &'a State<N>,
    y_full: &'a State<N>,
    k1: &'a State<N>,
    k: &'a [State<N>; 5],
    /// Where the integration really went: `t_full`, or the time of a
    /// terminal event inside the step.
    t_end: f64,
    y_end: &'a State<N>,
}

impl<const N: usize> Step<'_, N> {
    /// Start of the step (s).
    pub fn t0(&self) -> f64 {
        self.t0
    }
    /// End of the step (s): the step's own end, or the time of the
    /// terminal event that ended the integration inside it.
    pub fn t1(&self) -> f64 {
        self.t_end
    }
    /// The state at [`Step::t1`].
    pub fn y1(&self) -> &State<N> {
        self.y_end
    }
    /// The slope `f(t1, y1)` at the end of the step (the FSAL evaluation);
    /// `None` when a terminal event cut the step short.
    pub fn slope_end(&self) -> Option<&State<N>> {
        (self.t_end == self.t_full).then_some(&self.k[4])
    }
    /// The step's dense output (computed on each call).
    pub fn dense(&self) -> Dense<N> {
        dense_output(self.t0, self.h, self.y0, self.y_full, self.k1, self.k)
    }
}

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
        let mut h = self.initial_step(sys, t, &y, &f, span.h_max)?;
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

/// The dense-output polynomial of an accepted step (Hairer's `CONTD5`).
#[inline]
fn dense_output<const N: usize>(
    t0: f64,
    h: f64,
    y0: &State<N>,
    y1: &State<N>,
    k1: &State<N>,
    k: &[State<N>; 5],
) -> Dense<N> {
    let [k3, k4, k5, k6, k7] = k;
    let mut r = [State::<N>::zeros(); 5];
    for i in 0..N {
        let dy = y1[i] - y0[i];
        let bspl = h * k1[i] - dy;
        r[0][i] = y0[i];
        r[1][i] = dy;
        r[2][i] = bspl;
        r[3][i] = dy - h * k7[i] - bspl;
        r[4][i] = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
    }
    Dense { t0, h, r }
}
