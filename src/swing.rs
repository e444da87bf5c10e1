//! Swing-leg trajectories of the flight phases (MODEL.md §3).
//!
//! The leg is massless, so the commanded leg angle is the leg angle. In
//! [`Swing::Bezier`] mode the leg moves along a Bézier polynomial in
//! normalised time `s ∈ [0, 1]`:
//!
//! ```text
//! ascent:   θ(t) = θ_lo + (θn − θ_lo) B((t − t_lo)/T_up),    T_up   = c_up · zd_lo / g_e
//! descent:  θ(t) = θn   + (u  − θn)   B((t − t_apex)/T_down), T_down = c_down · sqrt(2 (z_apex − z_td(u)) / g_e)
//! B(s)   = Σ_i β_i C(n, i) s^i (1 − s)^(n − i),  s clamped to [0, 1]
//! ```
//!
//! In [`Swing::Hold`] mode (the canonical SLIP) the leg holds the touchdown
//! angle all through descent and the liftoff angle all through ascent.

use serde::{Deserialize, Serialize};

/// How the leg moves in flight.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Swing {
    /// Bézier swing from the liftoff angle to `θn` (ascent) and from `θn` to
    /// the touchdown command `u` (descent).
    Bezier,
    /// Canonical SLIP: the leg is held at the touchdown angle `u` throughout
    /// descent and at the liftoff angle throughout ascent.
    Hold,
}

impl Swing {
    /// The name used in parameter files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Swing::Bezier => "bezier",
            Swing::Hold => "hold",
        }
    }
}

/// A Bézier polynomial of degree 1 to [`Bezier::MAX_COEFFS`]` − 1` in
/// Bernstein form, stored inline (`Copy`, no heap).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bezier {
    coeffs: [f64; Bezier::MAX_COEFFS],
    len: usize,
}

impl Bezier {
    /// Most coefficients a swing polynomial may have (degree 7).
    pub const MAX_COEFFS: usize = 8;

    /// The default cubic `[0, 0, 1, 1]`: zero slope at both ends.
    pub const CUBIC: Bezier = Bezier {
        coeffs: [0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        len: 4,
    };

    /// Builds a polynomial from 2 to [`Bezier::MAX_COEFFS`] coefficients;
    /// `None` for any other count. Whether the coefficients are sensible
    /// (start at 0, end at 1, finite) is checked by parameter validation.
    pub fn new(coeffs: &[f64]) -> Option<Bezier> {
        if coeffs.len() < 2 || coeffs.len() > Self::MAX_COEFFS {
            return None;
        }
        let mut c = [0.0; Self::MAX_COEFFS];
        c[..coeffs.len()].copy_from_slice(coeffs);
        Some(Bezier {
            coeffs: c,
            len: coeffs.len(),
        })
    }

    /// The coefficients `β_0 … β_n`.
    pub fn coeffs(&self) -> &[f64] {
        &self.coeffs[..self.len]
    }

    /// `B(s)` with `s` clamped to `[0, 1]`, by de Casteljau's algorithm
    /// (numerically stable for every degree stored here).
    #[inline]
    pub fn eval(&self, s: f64) -> f64 {
        let s = s.clamp(0.0, 1.0);
        let mut b = self.coeffs;
        let n = self.len;
        for r in 1..n {
            for i in 0..n - r {
                b[i] += s * (b[i + 1] - b[i]);
            }
        }
        b[0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cubic_is_smoothstep() {
        // [0, 0, 1, 1] in Bernstein form is 3 s² − 2 s³ (the smoothstep).
        for i in 0..=20 {
            let s = i as f64 / 20.0;
            let want = 3.0 * s * s - 2.0 * s * s * s;
            assert!((Bezier::CUBIC.eval(s) - want).abs() < 1e-15, "s = {s}");
        }
        assert_eq!(Bezier::CUBIC.eval(-1.0), 0.0);
        assert_eq!(Bezier::CUBIC.eval(2.0), 1.0);
    }

    #[test]
    fn linear_is_identity() {
        let b = Bezier::new(&[0.0, 1.0]).unwrap();
        assert!((b.eval(0.3) - 0.3).abs() < 1e-16);
    }
}
