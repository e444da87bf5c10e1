//! Dormand–Prince 5(4) ([`tableau::dp5`](crate::integrate::tableau::dp5)):
//! seven stages, the last the slope at the new point (FSAL), and Hairer's
//! `CONTD5` quartic dense output.

use std::cell::Cell;

use super::{Pair, Tol, Trial};
use crate::integrate::control::ControlSettings;
use crate::integrate::dense::Dense;
use crate::integrate::system::{State, System, MAX_EVENTS};
use crate::integrate::tableau::dp5::*;

/// The Dormand–Prince 5(4) pair.
pub(crate) struct Dp5;

impl<const N: usize> Pair<N> for Dp5 {
    /// Stages 2 to 7; the seventh is `f(t + h, y1)`.
    type Stages = [State<N>; 6];
    const ORDER: i32 = 5;
    const ATTEMPT_EVALS: usize = 6;
    /// Hairer's DOPRI5 with β = 0.04.
    /// Hairer's PI constants, with safety 0.875 instead of 0.9: with the
    /// thrust switches as events (no step lost on a kink) the PogoX map at
    /// the default `rtol = 1e-10` is then as accurate as it was with the
    /// kinks' small steps (1.6e-9 at the nominal orbit, 2.6e-9 with 0.9;
    /// README, Speed), for 1589 evaluations instead of 1535.
    const CONTROL: ControlSettings = ControlSettings::pi(5, 0.04, 0.2, 10.0).with_safety(0.875);

    /// Written as explicit loops over the components so that no
    /// temporaries are formed.
    #[inline]
    fn attempt<S: System<N>>(
        sys: &S,
        t: f64,
        y: &State<N>,
        f: &State<N>,
        h: f64,
        tol: &Tol,
    ) -> Trial<N, [State<N>; 6]> {
        let k1 = f;
        let mut k = [State::<N>::zeros(); 6];
        let mut yt = State::<N>::zeros();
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
        let mut g1 = [0.0; MAX_EVENTS];
        sys.rhs_and_guards(t + h, &y1, &mut k[5], &mut g1);
        let mut sum = 0.0;
        for i in 0..tol.n_err {
            let e = h
                * (E1 * k1[i]
                    + E3 * k[1][i]
                    + E4 * k[2][i]
                    + E5 * k[3][i]
                    + E6 * k[4][i]
                    + E7 * k[5][i]);
            let r = e / tol.scale(y[i], y1[i]);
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
        trial: &Trial<N, [State<N>; 6]>,
        _evals: &mut usize,
    ) -> (State<N>, [f64; MAX_EVENTS]) {
        (trial.stages[5], trial.g1)
    }

    /// Hairer's `CONTD5`: `r0 + σ (r1 + (1 − σ) (r2 + σ (r3 + (1 − σ) r4)))`.
    #[inline]
    fn dense<S: System<N>>(
        _sys: &S,
        t0: f64,
        h: f64,
        y0: &State<N>,
        f0: &State<N>,
        y1: &State<N>,
        f1: &State<N>,
        k: &[State<N>; 6],
        _evals: &Cell<usize>,
    ) -> Dense<N> {
        let [_, k3, k4, k5, k6, _] = k;
        let (k1, k7) = (f0, f1);
        let mut d = Dense::hermite(t0, h, 5);
        let r = &mut d.r;
        for i in 0..N {
            let dy = y1[i] - y0[i];
            let bspl = h * k1[i] - dy;
            r[0][i] = y0[i];
            r[1][i] = dy;
            r[2][i] = bspl;
            r[3][i] = dy - h * k7[i] - bspl;
            r[4][i] =
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
        d
    }
}
