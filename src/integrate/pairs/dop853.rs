//! Dormand–Prince 8(5,3) ([`tableau::dop853`](crate::integrate::tableau::dop853)):
//! twelve stages, the slope at the new point evaluated once the step is
//! accepted (FSAL), the combined 5th/3rd-order error estimate of `DOP853`
//! and its seventh-order dense output (`CONTD8`, three more stages).

use std::cell::Cell;

use super::{combine, unrolled_stages, Pair, Tol, Trial};
use crate::integrate::control::ControlSettings;
use crate::integrate::dense::Dense;
use crate::integrate::system::{State, System, MAX_EVENTS};
use crate::integrate::tableau::dop853::*;

/// The Dormand–Prince 8(5,3) pair.
pub(crate) struct Dop853;

impl<const N: usize> Pair<N> for Dop853 {
    /// `k1 … k12`.
    type Stages = [State<N>; STAGES];
    const ORDER: i32 = 8;
    const ATTEMPT_EVALS: usize = STAGES - 1;
    /// `DOP853`'s defaults: exponent 1/8, no Lund stabilisation (β = 0),
    /// steps changing by a factor in [1/3, 6].
    const CONTROL: ControlSettings = ControlSettings::pi(8, 0.0, 0.333, 6.0);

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
        unrolled_stages!(
            sys,
            t,
            y,
            h,
            (C, A),
            k,
            0,
            [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11]
        );
        // The update's slope Σ B k, kept for the 3rd-order estimate.
        let slope = combine(&B, &k);
        let mut y1 = State::<N>::zeros();
        for n in 0..N {
            y1[n] = y[n] + h * slope[n];
        }
        let er = combine(&ER, &k);
        let (mut e5, mut e3) = (0.0, 0.0);
        for n in 0..tol.n_err {
            let sk = tol.scale(y[n], y1[n]);
            let dy = slope[n];
            let low = BHH[0] * k[BHH_STAGES[0]][n]
                + BHH[1] * k[BHH_STAGES[1]][n]
                + BHH[2] * k[BHH_STAGES[2]][n];
            let r3 = (dy - low) / sk;
            let r5 = er[n] / sk;
            e3 += r3 * r3;
            e5 += r5 * r5;
        }
        let deno = e5 + 0.01 * e3;
        let deno = if deno > 0.0 { deno } else { 1.0 };
        Trial {
            y1,
            err: h.abs() * e5 * (1.0 / (tol.n_err as f64 * deno)).sqrt(),
            stages: k,
            g1: [0.0; MAX_EVENTS],
        }
    }

    #[inline]
    fn end_slope<S: System<N>>(
        sys: &S,
        t1: f64,
        trial: &Trial<N, [State<N>; STAGES]>,
        evals: &mut usize,
    ) -> (State<N>, [f64; MAX_EVENTS]) {
        let mut f1 = State::<N>::zeros();
        let mut g1 = [0.0; MAX_EVENTS];
        sys.rhs_and_guards(t1, &trial.y1, &mut f1, &mut g1);
        *evals += 1;
        (f1, g1)
    }

    /// `CONTD8`: `r0 + σ (r1 + (1 − σ) (r2 + σ (r3 + (1 − σ) (r4 + σ (r5
    /// + (1 − σ) (r6 + σ r7))))))`, after the stages 14 to 16.
    fn dense<S: System<N>>(
        sys: &S,
        t0: f64,
        h: f64,
        y0: &State<N>,
        _f0: &State<N>,
        y1: &State<N>,
        f1: &State<N>,
        k12: &[State<N>; STAGES],
        evals: &Cell<usize>,
    ) -> Dense<N> {
        let mut k = [State::<N>::zeros(); 16];
        k[..STAGES].copy_from_slice(k12);
        k[STAGES] = *f1;
        unrolled_stages!(sys, t0, y0, h, (C_EXTRA, A_EXTRA), k, STAGES + 1, [0, 1, 2]);
        evals.set(evals.get() + 3);
        let mut d = Dense::hermite(t0, h, 8);
        let r = &mut d.r;
        for n in 0..N {
            let dy = y1[n] - y0[n];
            let bspl = h * k[0][n] - dy;
            r[0][n] = y0[n];
            r[1][n] = dy;
            r[2][n] = bspl;
            r[3][n] = dy - h * k[STAGES][n] - bspl;
        }
        for (row, dj) in D.iter().enumerate() {
            let sum = combine(dj, &k);
            for n in 0..N {
                r[4 + row][n] = h * sum[n];
            }
        }
        d
    }
}
