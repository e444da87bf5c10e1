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
    /// The same polynomial in the power basis, `B(s) = Σ_i a_i s^i`, for
    /// Horner evaluation.
    power: [f64; Bezier::MAX_COEFFS],
    len: usize,
}

impl Bezier {
    /// Most coefficients a swing polynomial may have (degree 7).
    pub const MAX_COEFFS: usize = 8;

    /// The default cubic `[0, 0, 1, 1]`: zero slope at both ends.
    pub const CUBIC: Bezier = Bezier {
        coeffs: [0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        // 3 s² − 2 s³
        power: [0.0, 0.0, 3.0, -2.0, 0.0, 0.0, 0.0, 0.0],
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
        // Power basis: a_j = C(n, j) Σ_{i ≤ j} (−1)^(j−i) C(j, i) β_i.
        let n = coeffs.len() - 1;
        let mut power = [0.0; Self::MAX_COEFFS];
        for (j, a) in power.iter_mut().enumerate().take(n + 1) {
            let sum: f64 = (0..=j)
                .map(|i| {
                    let sign = if (j - i) % 2 == 0 { 1.0 } else { -1.0 };
                    sign * binomial(j, i) * coeffs[i]
                })
                .sum();
            *a = binomial(n, j) * sum;
        }
        Some(Bezier {
            coeffs: c,
            power,
            len: coeffs.len(),
        })
    }

    /// The coefficients `β_0 … β_n`.
    pub fn coeffs(&self) -> &[f64] {
        &self.coeffs[..self.len]
    }

    /// `B(s)` with `s` clamped to `[0, 1]`: up to the cubic by Horner's rule
    /// in the power basis (fast, and exact at both ends for the default
    /// `[0, 0, 1, 1]`), above it by de Casteljau's algorithm, which keeps
    /// `B(1) = β_n` exactly for every degree.
    #[inline]
    pub fn eval(&self, s: f64) -> f64 {
        if self.len > 4 {
            return self.eval_de_casteljau(s);
        }
        let s = s.clamp(0.0, 1.0);
        let mut b = 0.0;
        for &a in self.power[..self.len].iter().rev() {
            b = b * s + a;
        }
        b
    }

    /// `B(s)` by de Casteljau's algorithm, the reference evaluation.
    pub fn eval_de_casteljau(&self, s: f64) -> f64 {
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

/// The binomial coefficient `C(n, k)` for the small `n` used here.
fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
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
    fn power_basis_matches_de_casteljau() {
        let cases: [&[f64]; 4] = [
            &[0.0, 0.0, 1.0, 1.0],
            &[0.0, 0.3, 0.7, 1.0],
            &[0.0, 1.0],
            &[0.0, 0.5, 1.0],
        ];
        for c in cases {
            let b = Bezier::new(c).unwrap();
            for i in 0..=100 {
                let s = i as f64 / 100.0;
                let (h, d) = (b.eval(s), b.eval_de_casteljau(s));
                assert!((h - d).abs() < 1e-15, "{c:?} at {s}: {h} vs {d}");
            }
            assert_eq!(b.eval(1.0), 1.0, "{c:?}");
        }
        assert_eq!(Bezier::new(&[0.0, 0.0, 1.0, 1.0]).unwrap(), Bezier::CUBIC);
    }

    #[test]
    fn linear_is_identity() {
        let b = Bezier::new(&[0.0, 1.0]).unwrap();
        assert!((b.eval(0.3) - 0.3).abs() < 1e-16);
    }
}
