//! Bracketed scalar root finding: Brent's method (R. P. Brent, *Algorithms
//! for Minimization without Derivatives*, Prentice-Hall 1973, ch. 4; the
//! `zeroin` of Forsythe, Malcolm & Moler 1977).
//!
//! ```text
//! given a < b (or b < a) with f(a) f(b) ≤ 0:
//!   keep a bracket [b, c] with |f(b)| ≤ |f(c)|, f(b) f(c) ≤ 0
//!   try inverse quadratic interpolation (or the secant) through a, b, c;
//!   accept the trial point only if it falls inside the bracket and the
//!   step shrinks at least half as fast as bisection would; else bisect
//!   stop when |c − b|/2 ≤ 2 ε |b| + xtol/2, or f(b) = 0
//! ```
//!
//! Brent's method never leaves the bracket, so it converges whatever the
//! function does inside it (in at most about `(log2 (|b − a|/tol))²`
//! evaluations, usually far fewer); with `xtol = 0` it stops at a bracket a
//! few ulp wide.

use crate::ErrorClass;

/// Why [`brent`] could not find a root.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum RootError {
    /// `f(a)` and `f(b)` have the same strict sign: no bracket.
    #[error("no sign change between f({a:?}) = {fa:?} and f({b:?}) = {fb:?}")]
    NotBracketed { a: f64, b: f64, fa: f64, fb: f64 },
    /// A bound or a function value is NaN or infinite.
    #[error("non-finite value in the root bracket: f({x:?}) = {fx:?}")]
    NonFinite { x: f64, fx: f64 },
    /// More than [`MAX_ITERATIONS`] evaluations (cannot happen with finite
    /// values; kept so that no loop is unbounded).
    #[error("no convergence in {MAX_ITERATIONS} iterations, bracket [{a:?}, {b:?}]")]
    NoConvergence { a: f64, b: f64 },
}

/// A bracket without a root, or one that does not close, is a failed
/// search, not input.
impl ErrorClass for RootError {
    fn is_input(&self) -> bool {
        false
    }
}

/// Most function evaluations of one [`brent`] call.
pub const MAX_ITERATIONS: usize = 400;

/// A root of `f` in the bracket `[a, b]` (either order), where `fa = f(a)`
/// and `fb = f(b)` are given and have opposite signs (or one is zero).
/// `xtol ≥ 0` is the absolute width the bracket is refined to on top of
/// `4 ε |x|`; `0` means machine precision. Returns the end of the final
/// bracket with the smaller `|f|`.
///
/// `f` may fail: its error is returned at once. Errors of the method itself
/// come back as `E::from(RootError)`.
pub fn brent<E, F>(f: F, a: f64, b: f64, fa: f64, fb: f64, xtol: f64) -> Result<f64, E>
where
    F: FnMut(f64) -> Result<f64, E>,
    E: From<RootError>,
{
    brent_with_value(f, a, b, fa, fb, xtol).map(|(x, _)| x)
}

/// [`brent`], returning the root `x` with the value `f(x)` found there.
pub fn brent_with_value<E, F>(
    mut f: F,
    a: f64,
    b: f64,
    fa: f64,
    fb: f64,
    xtol: f64,
) -> Result<(f64, f64), E>
where
    F: FnMut(f64) -> Result<f64, E>,
    E: From<RootError>,
{
    for (x, fx) in [(a, fa), (b, fb)] {
        if !(x.is_finite() && fx.is_finite()) {
            return Err(RootError::NonFinite { x, fx }.into());
        }
    }
    if fa == 0.0 {
        return Ok((a, fa));
    }
    if fb == 0.0 {
        return Ok((b, fb));
    }
    if (fa > 0.0) == (fb > 0.0) {
        return Err(RootError::NotBracketed { a, b, fa, fb }.into());
    }
    let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..MAX_ITERATIONS {
        if (fb > 0.0) == (fc > 0.0) {
            // Keep the root between b and c.
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * xtol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return Ok((b, fb));
        }
        if e.abs() < tol || fa.abs() <= fb.abs() {
            // The last step was too small: bisect.
            d = m;
            e = m;
        } else {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                // Secant.
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                // Inverse quadratic interpolation.
                let qa = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b)?;
        if !fb.is_finite() {
            return Err(RootError::NonFinite { x: b, fx: fb }.into());
        }
    }
    Err(RootError::NoConvergence { a: b, b: c }.into())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solve(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
        brent::<RootError, _>(|x| Ok(f(x)), a, b, f(a), f(b), 0.0).unwrap()
    }

    #[test]
    fn finds_known_roots_to_machine_precision() {
        let r = solve(|x| x * x - 2.0, 0.0, 2.0);
        assert!((r - 2f64.sqrt()).abs() <= 2.0 * f64::EPSILON * 2f64.sqrt());
        let r = solve(f64::cos, 1.0, 2.0);
        assert!((r - core::f64::consts::FRAC_PI_2).abs() <= 4e-16);
        // A root at a bracket end, and a reversed bracket.
        assert_eq!(solve(|x| x - 1.0, 1.0, 3.0), 1.0);
        let r = solve(|x| x.powi(3) - 8.0, 5.0, 0.0);
        assert!((r - 2.0).abs() <= 1e-15);
    }

    #[test]
    fn refuses_a_missing_bracket() {
        let e = brent::<RootError, _>(|x| Ok(x * x + 1.0), -1.0, 1.0, 2.0, 2.0, 0.0);
        assert!(matches!(e, Err(RootError::NotBracketed { .. })));
    }

    #[test]
    fn a_discontinuity_is_located() {
        // No root, only a jump at 0.3: Brent still narrows onto it.
        let f = |x: f64| if x < 0.3 { -1.0 } else { 1.0 };
        let r = solve(f, 0.0, 1.0);
        assert!((r - 0.3).abs() < 1e-15);
    }
}
