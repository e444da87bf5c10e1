//! The dense output of an accepted step and the step as an observer sees
//! it.

use super::system::State;

/// Most coefficient vectors of a dense output (DOP853's degree 7).
pub(crate) const MAX_TERMS: usize = 8;

/// The dense output of one accepted step: a polynomial in
/// `σ = (t − t0)/h` of degree at most 7, in one of two nested
/// forms,
///
/// ```text
/// Hermite: y = r0 + σ (r1 + (1 − σ) (r2 + σ (r3 + (1 − σ) (r4 + …))))   (Dormand–Prince)
/// power:   y = r0 + σ (r1 + σ (r2 + σ (r3 + …)))                         (Verner)
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Dense<const N: usize> {
    pub(super) t0: f64,
    pub(super) h: f64,
    /// Number of coefficient vectors in use.
    pub(super) terms: usize,
    /// Whether the odd levels are multiplied by `1 − σ` (Hermite form) or
    /// by `σ` (power form).
    pub(super) hermite: bool,
    pub(super) r: [State<N>; MAX_TERMS],
}

impl<const N: usize> Dense<N> {
    /// A Hermite-form output of `terms` coefficients, all zero.
    pub(super) fn hermite(t0: f64, h: f64, terms: usize) -> Dense<N> {
        Dense {
            t0,
            h,
            terms,
            hermite: true,
            r: [State::<N>::zeros(); MAX_TERMS],
        }
    }

    /// A power-form output of `terms` coefficients, all zero.
    pub(super) fn power(t0: f64, h: f64, terms: usize) -> Dense<N> {
        Dense {
            hermite: false,
            ..Dense::hermite(t0, h, terms)
        }
    }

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
        let odd = if self.hermite { 1.0 - s } else { s };
        let r = &self.r[..self.terms];
        let mut y = State::<N>::zeros();
        for i in 0..N {
            let mut acc = r[r.len() - 1][i];
            for j in (0..r.len() - 1).rev() {
                acc = r[j][i] + if j % 2 == 0 { s } else { odd } * acc;
            }
            y[i] = acc;
        }
        y
    }
}

/// What builds a step's dense output on demand: the pair's stages and, for
/// pairs whose interpolant needs extra stages, the system.
pub(super) trait Interpolant<const N: usize> {
    /// The dense output of the step.
    fn dense(&self) -> Dense<N>;
}

/// One accepted step, as an [`Observer`](super::Observer) sees it.
#[derive(Clone, Copy)]
pub struct Step<'a, const N: usize> {
    pub(super) t0: f64,
    /// The end of the accepted step (the dense output spans it).
    pub(super) t_full: f64,
    pub(super) y_full: &'a State<N>,
    /// The slope at `t_full`.
    pub(super) f_full: &'a State<N>,
    pub(super) interp: &'a dyn Interpolant<N>,
    /// Where the integration really went: `t_full`, or the time of a
    /// terminal event inside the step.
    pub(super) t_end: f64,
    pub(super) y_end: &'a State<N>,
}

impl<const N: usize> std::fmt::Debug for Step<'_, N> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Step")
            .field("t0", &self.t0)
            .field("t1", &self.t_end)
            .field("y1", self.y_end)
            .finish_non_exhaustive()
    }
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
        (self.t_end == self.t_full).then_some(self.f_full)
    }
    /// The step's dense output (computed on each call; for DOP853 and
    /// Vern65 it costs three right-hand-side evaluations).
    pub fn dense(&self) -> Dense<N> {
        self.interp.dense()
    }
}
