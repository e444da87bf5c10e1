//! The dense output of an accepted step and the step as an observer sees
//! it.

use super::system::State;
use super::tableau::dp5::*;

/// The dense output of one accepted step: a quartic in `σ = (t − t0)/h`.
///
/// ```text
/// y(t0 + σ h) = r0 + σ (r1 + (1 − σ) (r2 + σ (r3 + (1 − σ) r4)))
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Dense<const N: usize> {
    pub(super) t0: f64,
    pub(super) h: f64,
    pub(super) r: [State<N>; 5],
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

/// One accepted step, as an [`Observer`](super::Observer) sees it.
#[derive(Clone, Copy, Debug)]
pub struct Step<'a, const N: usize> {
    pub(super) t0: f64,
    /// The end of the accepted step (the dense output spans it).
    pub(super) t_full: f64,
    pub(super) h: f64,
    pub(super) y0: &'a State<N>,
    pub(super) y_full: &'a State<N>,
    pub(super) k1: &'a State<N>,
    pub(super) k: &'a [State<N>; 5],
    /// Where the integration really went: `t_full`, or the time of a
    /// terminal event inside the step.
    pub(super) t_end: f64,
    pub(super) y_end: &'a State<N>,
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
