//! Verner's efficient 6(5) pair ([`tableau::vern65`](crate::integrate::tableau::vern65)):
//! nine stages, the last the slope at the new point (FSAL), and its
//! sixth-order interpolant (three more stages).

use std::cell::Cell;

use super::{combine, unrolled_stages, Pair, Tol, Trial};
use crate::integrate::control::ControlSettings;
use crate::integrate::dense::Dense;
use crate::integrate::system::{State, System, MAX_EVENTS};
use crate::integrate::tableau::vern65::*;

/// Verner's 6(5) pair.
pub(crate) struct Vern65;

impl<const N: usize> Pair<N> for Vern65 {
    /// `k1 … k9`; `k9 = f(t + h, y1)`.
    type Stages = [State<N>; STAGES];
    const ORDER: i32 = 6;
    const ATTEMPT_EVALS: usize = STAGES - 1;
    /// Exponent 1/6 of the 5th-order estimate, with DOPRI5's β = 0.04.
    const CONTROL: ControlSettings = ControlSettings::pi(6, 0.04, 0.2, 10.0);

    #[inline]
    fn attempt<S: System<N>>(
        sys: &S,
        t: f64,
        y: &State<N>,
        f: &State<N>,
        h: f64,
        tol: &Tol,
    ) -> Trial<N, [State<N>; STAGES]> {
        let mut k = [State::<N>::zeros(); STAGES];
        k[0] = *f;
        // Stages 2 to 8; the ninth is at y1 itself.
        unrolled_stages!(sys, t, y, h, (C, A), k, 0, [1, 2, 3, 4, 5, 6, 7]);
        let slope = combine(&B, &k[..STAGES - 1]);
        let mut y1 = State::<N>::zeros();
        for n in 0..N {
            y1[n] = y[n] + h * slope[n];
        }
        let mut g1 = [0.0; MAX_EVENTS];
        sys.rhs_and_guards(t + h, &y1, &mut k[STAGES - 1], &mut g1);
        let e = combine(&E, &k);
        let mut sum = 0.0;
        for n in 0..tol.n_err {
            let r = h * e[n] / tol.scale(y[n], y1[n]);
            sum += r * r;
        }
        Trial {
            y1,
            err: (sum / tol.n_err as f64).sqrt(),
            stages: k,
            g1,
        }
    }

    #[inline]
    fn end_slope<S: System<N>>(
        _sys: &S,
        _t1: f64,
        trial: &Trial<N, [State<N>; STAGES]>,
        _evals: &mut usize,
    ) -> (State<N>, [f64; MAX_EVENTS]) {
        (trial.stages[STAGES - 1], trial.g1)
    }

    /// `y0 + σ (q1 + σ (q2 + … + σ q6))`, `q_p = h Σ_i BI[i][p − 1] k_i`,
    /// after the stages 10 to 12.
    fn dense<S: System<N>>(
        sys: &S,
        t0: f64,
        h: f64,
        y0: &State<N>,
        _f0: &State<N>,
        _y1: &State<N>,
        _f1: &State<N>,
        k9: &[State<N>; STAGES],
        evals: &Cell<usize>,
    ) -> Dense<N> {
        let mut k = [State::<N>::zeros(); 12];
        k[..STAGES].copy_from_slice(k9);
        unrolled_stages!(sys, t0, y0, h, (C_EXTRA, A_EXTRA), k, STAGES, [0, 1, 2]);
        evals.set(evals.get() + 3);
        let mut d = Dense::power(t0, h, DEG + 1);
        let r = &mut d.r;
        r[0] = *y0;
        for p in 0..DEG {
            // Stage by stage, all components together (each component adds
            // its terms in stage order).
            let mut acc = State::<N>::zeros();
            for (bi, ki) in BI.iter().zip(&k) {
                for n in 0..N {
                    acc[n] += bi[p] * ki[n];
                }
            }
            for n in 0..N {
                r[p + 1][n] = h * acc[n];
            }
        }
        d
    }
}
