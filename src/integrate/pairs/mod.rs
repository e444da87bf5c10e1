//! The embedded pairs as the stepper sees them: one [`Pair`] per
//! [`Method`](super::Method), each with its attempt (stages, new state,
//! scaled error), its slope at the new point, its dense output and its step
//! control settings. The stepper ([`Integrator`](super::Integrator)) is
//! generic over the pair, so each is compiled into its own loop.

use std::cell::Cell;

use super::control::ControlSettings;
use super::dense::Dense;
use super::system::{State, System, MAX_EVENTS};

mod dop853;
mod dp5;
mod vern65;

pub(crate) use dop853::Dop853;
pub(crate) use dp5::Dp5;
pub(crate) use vern65::Vern65;

/// The tolerances of the error norm.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tol {
    pub rtol: f64,
    pub atol: f64,
    /// Leading components in the norm (at most `N`, at least 1).
    pub n_err: usize,
}

impl Tol {
    /// The weight `atol + rtol max(|a|, |b|)` of a component that goes from
    /// `a` to `b`. `f64::max` handles NaN, which costs; a NaN here makes the
    /// error NaN anyway, and the step is rejected.
    #[inline(always)]
    pub fn scale(&self, a: f64, b: f64) -> f64 {
        let (a, b) = (a.abs(), b.abs());
        self.atol + self.rtol * if a > b { a } else { b }
    }
}

/// One attempted step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Trial<const N: usize, K> {
    /// The new state.
    pub y1: State<N>,
    /// The scaled error norm (accepted when ≤ 1).
    pub err: f64,
    /// The stages, for the end slope and the dense output.
    pub stages: K,
    /// The guards at `(t + h, y1)`, where the pair's last stage is the
    /// slope there (FSAL); otherwise [`Pair::end_slope`] gives them.
    pub g1: [f64; MAX_EVENTS],
}

/// An embedded Runge–Kutta pair.
pub(crate) trait Pair<const N: usize> {
    /// The stages an attempt keeps.
    type Stages: Copy;
    /// The order that the initial-step estimate assumes (Hairer's `IORD`).
    const ORDER: i32;
    /// Right-hand-side evaluations of one attempt.
    const ATTEMPT_EVALS: usize;
    /// The PI controller's settings.
    const CONTROL: ControlSettings;

    /// One step of size `h` from `(t, y)` with slope `f`.
    fn attempt<S: System<N>>(
        sys: &S,
        t: f64,
        y: &State<N>,
        f: &State<N>,
        h: f64,
        tol: &Tol,
    ) -> Trial<N, Self::Stages>;

    /// The slope at the end of an accepted step, `f(t + h, y1)`, and the
    /// guards there; counts in `evals` the evaluations it needed (none for
    /// a pair whose last stage is that slope).
    fn end_slope<S: System<N>>(
        sys: &S,
        t1: f64,
        trial: &Trial<N, Self::Stages>,
        evals: &mut usize,
    ) -> (State<N>, [f64; MAX_EVENTS]);

    /// The dense output of an accepted step; counts in `evals` the
    /// evaluations its extra stages needed.
    #[allow(clippy::too_many_arguments, reason = "the whole accepted step")]
    fn dense<S: System<N>>(
        sys: &S,
        t0: f64,
        h: f64,
        y0: &State<N>,
        f0: &State<N>,
        y1: &State<N>,
        f1: &State<N>,
        stages: &Self::Stages,
        evals: &Cell<usize>,
    ) -> Dense<N>;
}

/// One explicit stage: `out = f(t + c h, y + h Σ_j row[j] k[j])` over the
/// stages `k` already known (the entries of `row` past them are zero).
#[inline(always)]
#[allow(clippy::too_many_arguments, reason = "one stage's whole input")]
pub(super) fn stage<const N: usize, const W: usize, S: System<N>>(
    sys: &S,
    t: f64,
    y: &State<N>,
    h: f64,
    c: f64,
    row: &[f64; W],
    k: &[State<N>],
    out: &mut State<N>,
) {
    let acc = combine(row, k);
    let mut yt = State::<N>::zeros();
    for n in 0..N {
        yt[n] = y[n] + h * acc[n];
    }
    sys.rhs(t + c * h, &yt, out);
}

/// The explicit stages `k[first + m] = f(t + c[m] h, y + h Σ_j a[m][j] k[j])`
/// for the listed rows `m` of `(c, a)`, each over the stages before it,
/// written out one by one: each row is then a constant where it is summed,
/// so its zero weights and the loop over the stages fold away (a loop over
/// the rows kept them as data: 12 % of `dop853`'s instructions).
macro_rules! unrolled_stages {
    ($sys:expr, $t:expr, $y:expr, $h:expr, ($c:expr, $a:expr), $k:expr, $first:expr, [$($m:literal),*]) => {
        $({
            let (done, rest) = $k.split_at_mut($first + $m);
            $crate::integrate::pairs::stage($sys, $t, $y, $h, $c[$m], &$a[$m], done, &mut rest[0]);
        })*
    };
}
pub(super) use unrolled_stages;

/// `Σ_j w[j] k[j]` over the stages `k` (at most `W` of them), skipping zero
/// weights. The stages are the outer loop, so that each weight is tested
/// once and the components are summed together; each component still adds
/// its terms in stage order, as a loop over one component would.
#[inline(always)]
pub(super) fn combine<const N: usize, const W: usize>(w: &[f64; W], k: &[State<N>]) -> State<N> {
    let mut acc = State::<N>::zeros();
    for (&wj, kj) in w.iter().zip(k) {
        if wj != 0.0 {
            for n in 0..N {
                acc[n] += wj * kj[n];
            }
        }
    }
    acc
}
