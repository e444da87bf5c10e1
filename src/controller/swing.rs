//! Swing-leg trajectories of the flight phases (docs/model.md §3).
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
//!
//! Only `core` and `libm` are used here: the model and the embedded
//! [`controller`](crate::controller) share this module, and a test compiles
//! it as `#![no_std]` with the rest of the controller. Its indexing is into
//! the fixed coefficient array within the length [`Bezier::new`] checked.

#![allow(clippy::indexing_slicing)]

/// How the leg moves in flight.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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
        // Up to the cubic the unused power coefficients are zero.
        let a = &self.power;
        ((a[3] * s + a[2]) * s + a[1]) * s + a[0]
    }

    /// The slope `B'(s)`, zero outside `(0, 1)` (where [`Bezier::eval`]
    /// holds its end values), from the power basis.
    pub fn slope(&self, s: f64) -> f64 {
        if !(s > 0.0 && s < 1.0) {
            return 0.0;
        }
        let n = self.len - 1;
        let mut acc = 0.0;
        for j in (1..=n).rev() {
            acc = acc * s + j as f64 * self.power[j];
        }
        acc
    }

    /// Bounds on `|B'(s)|` and `|B''(s)|` over `[0, 1]`: the derivatives of
    /// a Bézier polynomial are Bézier polynomials with coefficients
    /// `n Δβ_i` and `n (n − 1) Δ²β_i`, bounded by their largest coefficient
    /// (convex hull property).
    pub fn derivative_bounds(&self) -> (f64, f64) {
        let c = self.coeffs();
        let n = (c.len() - 1) as f64;
        let d1 = c
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(0.0, f64::max);
        let d2 = c
            .windows(3)
            .map(|w| (w[2] - 2.0 * w[1] + w[0]).abs())
            .fold(0.0, f64::max);
        (n * d1, n * (n - 1.0) * d2)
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

/// `(sin θ, cos θ)` for a leg angle, without a call into the platform's
/// libm: Taylor polynomials on `|θ| ≤ π/4` (truncation below 7e-17
/// relative; shorter ones on `|θ| ≤ 0.1`, where a hop's angles lie), the co-angle `π/2 − |θ|` (Cody–Waite split of π/2) on
/// `π/4 < |θ| ≤ π/2`, and `libm`'s functions beyond. Within 2 ulp of the
/// correctly rounded values (tested against `f64::sin_cos`), deterministic
/// on every platform, `core` only (usable by the embedded controller).
#[inline]
pub fn sin_cos(theta: f64) -> (f64, f64) {
    const FRAC_PI_4: f64 = core::f64::consts::FRAC_PI_4;
    // π/2 = PIO2_HI + PIO2_LO, PIO2_HI with 33 significant bits (fdlibm's
    // pio2_1 and pio2_1t), so that PIO2_HI − |θ| is exact.
    const PIO2_HI: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
    const PIO2_LO: f64 = f64::from_bits(0x3DD0_B461_1A62_6331);
    let a = theta.abs();
    if a <= SMALL_ANGLE {
        return (sin_short(theta), cos_short(theta));
    }
    if a <= FRAC_PI_4 {
        return (sin_poly(theta), cos_poly(theta));
    }
    if a <= core::f64::consts::FRAC_PI_2 {
        let r = (PIO2_HI - a) + PIO2_LO;
        return (cos_poly(r).copysign(theta), sin_poly(r));
    }
    (libm::sin(theta), libm::cos(theta))
}

/// Below this angle (rad) four Taylor terms after the first do: the leg
/// angles of a hop (issue #14: |θ| ≤ 0.1 rad at the nominal orbit).
const SMALL_ANGLE: f64 = 0.1;

/// `sin x` for `|x| ≤ 0.1`: Taylor to `x⁹` (the next term, `x¹¹/11!`, is
/// below 2.6e-18 relative there).
#[inline]
fn sin_short(x: f64) -> f64 {
    const S: [f64; 4] = [-1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362_880.0];
    let z = x * x;
    x + x * z * (S[0] + z * (S[1] + z * (S[2] + z * S[3])))
}

/// `cos x` for `|x| ≤ 0.1`: Taylor to `x¹⁰` (the next term, `x¹²/12!`, is
/// below 2.1e-21 there).
#[inline]
fn cos_short(x: f64) -> f64 {
    const C: [f64; 4] = [1.0 / 24.0, -1.0 / 720.0, 1.0 / 40_320.0, -1.0 / 3_628_800.0];
    let z = x * x;
    let p = C[0] + z * (C[1] + z * (C[2] + z * C[3]));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + z * z * p)
}

/// `sin x` for `|x| ≤ π/4`: Taylor to `x¹⁵`.
#[inline]
fn sin_poly(x: f64) -> f64 {
    const S: [f64; 7] = [
        -1.0 / 6.0,
        1.0 / 120.0,
        -1.0 / 5040.0,
        1.0 / 362_880.0,
        -1.0 / 39_916_800.0,
        1.0 / 6_227_020_800.0,
        -1.0 / 1_307_674_368_000.0,
    ];
    let z = x * x;
    let p = S[0] + z * (S[1] + z * (S[2] + z * (S[3] + z * (S[4] + z * (S[5] + z * S[6])))));
    x + x * z * p
}

/// `cos x` for `|x| ≤ π/4`: Taylor to `x¹⁶`.
#[inline]
fn cos_poly(x: f64) -> f64 {
    const C: [f64; 7] = [
        1.0 / 24.0,
        -1.0 / 720.0,
        1.0 / 40_320.0,
        -1.0 / 3_628_800.0,
        1.0 / 479_001_600.0,
        -1.0 / 87_178_291_200.0,
        1.0 / 20_922_789_888_000.0,
    ];
    let z = x * x;
    let p = C[0] + z * (C[1] + z * (C[2] + z * (C[3] + z * (C[4] + z * (C[5] + z * C[6])))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    // Recover the rounding of 1 − z/2 (as fdlibm's __kernel_cos does).
    w + (((1.0 - w) - hz) + z * z * p)
}

/// The leg angle over one flight phase (the leg is massless, so the
/// commanded angle is the angle):
///
/// ```text
/// θ(t) = from + (to − from) B((t − t0)/duration)
/// ```
///
/// A held leg is `from = to`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegSwing {
    /// Angle at `t0` (rad).
    from: f64,
    /// Angle at and after `t0 + duration` (rad).
    to: f64,
    /// `sin to`, `cos to`, kept for the held part.
    sin_cos_to: (f64, f64),
    /// Start time (s).
    t0: f64,
    /// Swing duration (s) (> 0).
    duration: f64,
    /// `1/duration` (1/s).
    rate: f64,
    /// Swing polynomial.
    bezier: Bezier,
}

impl LegSwing {
    /// A swing from `from` to `to` (rad) starting at `t0` (s) and lasting
    /// `duration` (s) along `bezier`.
    pub fn new(from: f64, to: f64, t0: f64, duration: f64, bezier: Bezier) -> LegSwing {
        LegSwing {
            from,
            to,
            sin_cos_to: sin_cos(to),
            t0,
            duration,
            rate: 1.0 / duration,
            bezier,
        }
    }

    /// A leg held at `angle`.
    pub fn hold(angle: f64) -> LegSwing {
        LegSwing::new(angle, angle, 0.0, 1.0, Bezier::CUBIC)
    }

    /// The leg angle at time `t` (rad).
    #[inline]
    pub fn angle(&self, t: f64) -> f64 {
        if self.from == self.to {
            return self.to;
        }
        self.from + (self.to - self.from) * self.bezier.eval((t - self.t0) * self.rate)
    }

    /// `(sin θ(t), cos θ(t))`, without trigonometry once the leg holds.
    #[inline]
    pub fn sin_cos(&self, t: f64) -> (f64, f64) {
        if self.from == self.to || t >= self.t0 + self.duration {
            return self.sin_cos_to;
        }
        sin_cos(self.angle(t))
    }

    /// The leg's angular rate `θ̇(t)` (rad/s), zero before the swing starts
    /// and once it holds.
    pub fn rate(&self, t: f64) -> f64 {
        if self.from == self.to {
            return 0.0;
        }
        (self.to - self.from) * self.rate * self.bezier.slope((t - self.t0) * self.rate)
    }

    /// Bounds on the leg's angular rate (rad/s) and acceleration (rad/s²)
    /// over the swing, from the Bézier derivative bounds.
    pub fn rate_bounds(&self) -> (f64, f64) {
        if self.from == self.to {
            return (0.0, 0.0);
        }
        let span = (self.to - self.from).abs();
        let (d1, d2) = self.bezier.derivative_bounds();
        (span * d1 * self.rate, span * d2 * self.rate * self.rate)
    }

    /// The partial derivatives of the angle at a fixed time `t`,
    /// `∂θ(t)/∂(from, to, t0, duration)`, for the variational equations
    /// (docs/model.md §7):
    ///
    /// ```text
    /// σ = (t − t0)/T,  θ = from + (to − from) B(σ)
    /// ∂θ/∂from = 1 − B,  ∂θ/∂to = B
    /// ∂θ/∂t0 = −(to − from) B'(σ)/T,  ∂θ/∂T = −(to − from) B'(σ) σ/T
    /// ```
    ///
    /// `B'` is zero outside `(0, 1)`, where the angle holds.
    pub fn angle_partials(&self, t: f64) -> [f64; 4] {
        let sigma = (t - self.t0) * self.rate;
        let b = self.bezier.eval(sigma);
        let slope = (self.to - self.from) * self.bezier.slope(sigma) * self.rate;
        [1.0 - b, b, -slope, -slope * sigma]
    }

    /// The time the polynomial reaches its end, `t0 + duration` (s), held
    /// leg or not.
    pub fn nominal_end(&self) -> f64 {
        self.t0 + self.duration
    }

    /// The time the swing ends (s), where the right-hand side is not smooth;
    /// `None` for a held leg.
    pub fn end(&self) -> Option<f64> {
        (self.from != self.to).then_some(self.t0 + self.duration)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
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
    fn slope_is_the_derivative() {
        // Against central differences of `eval` (step 1e-6: error ~1e-12).
        for c in [
            &[0.0, 0.0, 1.0, 1.0][..],
            &[0.0, 0.3, 0.7, 1.0],
            &[0.0, 1.0],
            &[0.0, 0.2, 0.5, 0.9, 1.0, 1.0],
        ] {
            let b = Bezier::new(c).unwrap();
            for i in 1..100 {
                let s = i as f64 / 100.0;
                let h = 1e-6;
                let fd = (b.eval(s + h) - b.eval(s - h)) / (2.0 * h);
                assert!(
                    (b.slope(s) - fd).abs() < 1e-8,
                    "{c:?} at {s}: {} vs {fd}",
                    b.slope(s)
                );
            }
            assert_eq!((b.slope(0.0), b.slope(1.0), b.slope(1.5)), (0.0, 0.0, 0.0));
        }
        // Smoothstep: B'(s) = 6 s (1 − s).
        assert!((Bezier::CUBIC.slope(0.25) - 1.125).abs() < 1e-15);
        let swing = LegSwing::new(0.1, 0.3, 1.0, 0.5, Bezier::CUBIC);
        // θ̇ = (to − from)/T · B'((t − t0)/T) = 0.4 · 1.5 at the midpoint.
        assert!((swing.rate(1.25) - 0.6).abs() < 1e-15);
        assert_eq!((swing.rate(0.9), swing.rate(1.6)), (0.0, 0.0));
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
    fn sin_cos_within_two_ulp_of_libm() {
        // A deterministic sweep of [−π/2, π/2] plus the branch edges.
        let ulp = |v: f64| f64::EPSILON * v.abs().max(f64::MIN_POSITIVE);
        let mut worst: f64 = 0.0;
        let n = 200_000;
        let edges = [
            0.0,
            -0.0,
            core::f64::consts::FRAC_PI_4,
            core::f64::consts::FRAC_PI_2,
            -core::f64::consts::FRAC_PI_2,
            1e-300,
            SMALL_ANGLE,
            -SMALL_ANGLE,
            f64::from_bits(SMALL_ANGLE.to_bits() + 1),
            f64::from_bits(SMALL_ANGLE.to_bits() - 1),
        ];
        let sweep = (0..=n)
            .map(|i| -core::f64::consts::FRAC_PI_2 + core::f64::consts::PI * i as f64 / n as f64);
        // And the short polynomials' range, 0.1 rad, as densely.
        let short = (0..=n).map(|i| -SMALL_ANGLE + 2.0 * SMALL_ANGLE * i as f64 / n as f64);
        for x in edges.into_iter().chain(sweep).chain(short) {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            // Near a zero of cos the absolute error is what matters.
            let es = (s - s0).abs() / ulp(s0).max(1e-17);
            let ec = (c - c0).abs() / ulp(c0).max(1e-17);
            worst = worst.max(es).max(ec);
            assert!(
                es <= 2.0 && ec <= 2.0,
                "x = {x}: ({s}, {c}) vs ({s0}, {c0})"
            );
        }
        assert!(worst <= 2.0, "{worst}");
        // Beyond ±π/2 libm's functions are used.
        assert_eq!(sin_cos(2.0), (libm::sin(2.0), libm::cos(2.0)));
    }

    #[test]
    fn derivative_bounds_hold() {
        // Smoothstep: B' = 6 s (1 − s) ≤ 1.5, |B''| = |6 − 12 s| ≤ 6; the
        // hull bounds are 3 and 6.
        let (d1, d2) = Bezier::CUBIC.derivative_bounds();
        assert_eq!((d1, d2), (3.0, 6.0));
        for i in 0..=100 {
            let s = i as f64 / 100.0;
            assert!(6.0 * s * (1.0 - s) <= d1 && (6.0 - 12.0 * s).abs() <= d2);
        }
    }

    #[test]
    fn linear_is_identity() {
        let b = Bezier::new(&[0.0, 1.0]).unwrap();
        assert!((b.eval(0.3) - 0.3).abs() < 1e-16);
    }

    /// The hand partials of the angle against central differences of
    /// swings built with each argument moved by ±1e-6 (error ~1e-11).
    #[test]
    fn angle_partials_match_central_differences() {
        let b = Bezier::new(&[0.0, 0.3, 0.8, 1.0]).unwrap();
        let args = [0.25, -0.1, 0.4, 0.3];
        let swing = |a: [f64; 4]| LegSwing::new(a[0], a[1], a[2], a[3], b);
        for t in [0.35, 0.45, 0.55, 0.69, 0.75] {
            let hand = swing(args).angle_partials(t);
            for (j, &dj) in hand.iter().enumerate() {
                let h = 1e-6;
                let (mut p, mut m) = (args, args);
                p[j] += h;
                m[j] -= h;
                let fd = (swing(p).angle(t) - swing(m).angle(t)) / (2.0 * h);
                assert!((dj - fd).abs() < 1e-8, "t = {t}, arg {j}: {dj} vs {fd}");
            }
        }
        // Once held, only the end angle counts.
        let held = swing(args).angle_partials(0.8);
        assert!(held[0].abs() < 1e-15 && (held[1] - 1.0).abs() < 1e-15);
        assert_eq!((held[2], held[3]), (0.0, 0.0));
    }
}
