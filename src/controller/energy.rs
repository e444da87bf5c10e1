//! Vertical energy shaping: the CLF-QP thrust in closed form (docs/model.md §4,
//! paper eqs. 9–16).
//!
//! ```text
//! E   = ½ m zd² + m g_e z,   E_d = m g_e h_d,   η = E − E_d,   V = η²
//! dE/dt = f_η + g_η F_t,     f_η = −F_min zd,   g_η = zd cos θ
//! A_clf = 2 η g_η,           b_clf = −γ η² − 2 η f_η
//! min p (F_t − F_ref)² + δ²  s.t.  A_clf F_t = b_clf + δ,  F_min ≤ F_t ≤ F_max
//! F_t = clamp((p F_ref + A_clf b_clf) / (p + A_clf²), F_min, F_max)
//! ```
//!
//! The QP is one-dimensional and convex once `δ = A_clf F_t − b_clf` is
//! substituted, so clamping the unconstrained minimiser is exact. Where
//! `p + A_clf² = 0` (at the apex with `p = 0`) every `F_t` is optimal and
//! `clamp(F_ref)` is returned. Only `core` arithmetic is used here so that
//! the embedded controller can share it.

/// The constants of the energy controller for one desired apex height.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnergyShaping {
    /// Mass `m` (kg).
    pub m: f64,
    /// Equivalent gravity `g_e = g − F_min/m` (m/s²).
    pub g_e: f64,
    /// Desired energy `E_d = m g_e h_d` (J).
    pub e_d: f64,
    /// Lower thrust bound `F_min` (N).
    pub f_min: f64,
    /// Upper thrust bound `F_max` (N).
    pub f_max: f64,
    /// CLF convergence rate `γ` (1/s).
    pub gamma: f64,
    /// Smoothing weight `p` of the QP.
    pub p: f64,
}

/// The CLF equality `A_clf F_t = b_clf + δ` at one state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClfConstraint {
    /// `A_clf = 2 η g_η` (J·m/s).
    pub a: f64,
    /// `b_clf = −γ η² − 2 η f_η` (J²/s).
    pub b: f64,
}

impl EnergyShaping {
    /// The vertical energy `E = ½ m zd² + m g_e z` (J) at world height `z`
    /// (m) and vertical velocity `zd` (m/s).
    #[inline]
    pub fn energy(&self, z: f64, zd: f64) -> f64 {
        self.m * (0.5 * zd * zd + self.g_e * z)
    }

    /// The energy error `η = E − E_d` (J) at `(z, zd)`.
    #[inline]
    pub fn eta(&self, z: f64, zd: f64) -> f64 {
        self.energy(z, zd) - self.e_d
    }

    /// The CLF constraint at `(z, zd)` with the leg (and thrust) at an angle
    /// whose cosine is `cos_theta`.
    #[inline]
    pub fn constraint(&self, z: f64, zd: f64, cos_theta: f64) -> ClfConstraint {
        let eta = self.eta(z, zd);
        let f_eta = -self.f_min * zd;
        let g_eta = zd * cos_theta;
        ClfConstraint {
            a: 2.0 * eta * g_eta,
            b: -self.gamma * eta * eta - 2.0 * eta * f_eta,
        }
    }

    /// The QP's thrust (N) at `(z, zd)` with leg cosine `cos_theta` and
    /// reference thrust `f_ref` (N).
    #[inline]
    pub fn thrust(&self, z: f64, zd: f64, cos_theta: f64, f_ref: f64) -> f64 {
        let c = self.constraint(z, zd, cos_theta);
        let den = self.p + c.a * c.a;
        let f = if den > 0.0 {
            (self.p * f_ref + c.a * c.b) / den
        } else {
            f_ref
        };
        // `clamp` without its NaN and ordering checks (F_min ≤ F_max is
        // validated); a NaN state gives a NaN thrust, which the integrator
        // rejects.
        if f < self.f_min {
            self.f_min
        } else if f > self.f_max {
            self.f_max
        } else {
            f
        }
    }
}

/// The QP thrust and its partial derivatives at one state, for the
/// variational equations (docs/model.md §7, exact S2S).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThrustPartials {
    /// The clamped thrust `F_t` (N).
    pub f: f64,
    /// `∂F_t/∂z` (N/m), zero where the clamp holds the thrust at a bound.
    pub dz: f64,
    /// `∂F_t/∂zd` (N·s/m), zero where clamped.
    pub dzd: f64,
    /// `∂F_t/∂cos θ` (N), zero where clamped.
    pub dcos: f64,
}

impl EnergyShaping {
    /// The QP's minimiser before the clamp (N): where it crosses `F_min` or
    /// `F_max` the thrust's slope jumps (a saturation switch).
    #[inline]
    pub fn unclamped_thrust(&self, z: f64, zd: f64, cos_theta: f64, f_ref: f64) -> f64 {
        let c = self.constraint(z, zd, cos_theta);
        let den = self.p + c.a * c.a;
        if den > 0.0 {
            (self.p * f_ref + c.a * c.b) / den
        } else {
            f_ref
        }
    }

    /// [`EnergyShaping::thrust`] with its gradient: the clamp of
    /// [`EnergyShaping::free_partials`]. Outside `(F_min, F_max)` the clamp
    /// holds the thrust and its gradient is zero.
    #[inline]
    pub fn thrust_partials(&self, z: f64, zd: f64, cos_theta: f64, f_ref: f64) -> ThrustPartials {
        let free = self.free_partials(z, zd, cos_theta, f_ref);
        let f_free = free.f;
        // The clamp of `thrust`, on the same minimiser.
        let f = if f_free < self.f_min {
            self.f_min
        } else if f_free > self.f_max {
            self.f_max
        } else {
            f_free
        };
        if f_free > self.f_min && f_free < self.f_max {
            free
        } else {
            ThrustPartials {
                f,
                dz: 0.0,
                dzd: 0.0,
                dcos: 0.0,
            }
        }
    }

    /// The QP's minimiser before the clamp and its gradient, by hand (the
    /// smooth branch `Free` of the thrust, also past its bounds):
    ///
    /// ```text
    /// F = N/D,  N = p F_ref + a b,  D = p + a²
    /// dF = ((b − 2 a F) da + a db) / D
    /// a = 2 η zd c:          a_η = 2 zd c,          a_zd = 2 η c (direct),  a_c = 2 η zd
    /// b = −γ η² + 2 F_min η zd: b_η = −2 γ η + 2 F_min zd,  b_zd = 2 F_min η (direct)
    /// η_z = m g_e,  η_zd = m zd
    /// ```
    ///
    /// Where `p + A_clf² = 0` the minimiser is `F_ref`, with a zero gradient.
    #[inline]
    pub fn free_partials(&self, z: f64, zd: f64, cos_theta: f64, f_ref: f64) -> ThrustPartials {
        let c = self.constraint(z, zd, cos_theta);
        let den = self.p + c.a * c.a;
        if den <= 0.0 {
            return ThrustPartials {
                f: f_ref,
                dz: 0.0,
                dzd: 0.0,
                dcos: 0.0,
            };
        }
        let f_free = (self.p * f_ref + c.a * c.b) / den;
        let eta = self.eta(z, zd);
        let (eta_z, eta_zd) = (self.m * self.g_e, self.m * zd);
        let a_eta = 2.0 * zd * cos_theta;
        let b_eta = -2.0 * self.gamma * eta + 2.0 * self.f_min * zd;
        let da_z = a_eta * eta_z;
        let db_z = b_eta * eta_z;
        let da_zd = a_eta * eta_zd + 2.0 * eta * cos_theta;
        let db_zd = b_eta * eta_zd + 2.0 * self.f_min * eta;
        let da_c = 2.0 * eta * zd;
        let wa = (c.b - 2.0 * c.a * f_free) / den;
        let wb = c.a / den;
        ThrustPartials {
            f: f_free,
            dz: wa * da_z + wb * db_z,
            dzd: wa * da_zd + wb * db_zd,
            dcos: wa * da_c,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shaping() -> EnergyShaping {
        EnergyShaping {
            m: 2.5,
            g_e: 9.81 - 15.25 / 2.5,
            e_d: 2.5 * (9.81 - 15.25 / 2.5) * 1.1,
            f_min: 15.25,
            f_max: 22.0,
            gamma: 50.0,
            p: 1e-4,
        }
    }

    /// The closed form minimises the QP cost: no thrust on a fine grid over
    /// the bounds does better.
    #[test]
    fn closed_form_is_the_minimiser() {
        let s = shaping();
        for &(z, zd, c, f_ref) in &[
            (0.9, 1.2, 1.0, 15.25),
            (1.0, 0.4, 0.95, 18.0),
            (1.05, -0.8, 0.99, 20.0),
            (1.2, -0.1, 1.0, 16.0),
            (0.6, 2.0, 0.9, 15.25),
        ] {
            let f = s.thrust(z, zd, c, f_ref);
            let k = s.constraint(z, zd, c);
            let cost = |ft: f64| s.p * (ft - f_ref).powi(2) + (k.a * ft - k.b).powi(2);
            let best = (0..=20000)
                .map(|i| s.f_min + (s.f_max - s.f_min) * i as f64 / 20000.0)
                .map(cost)
                .fold(f64::INFINITY, f64::min);
            assert!(
                cost(f) <= best + 1e-12 * best.abs().max(1.0),
                "z={z} zd={zd}"
            );
        }
    }

    /// Where the equality can be met inside the bounds with `p = 0`, the
    /// energy decays at exactly the rate γ: dV/dt = −γ V.
    #[test]
    fn unsaturated_thrust_gives_rate_gamma() {
        let mut s = shaping();
        s.p = 0.0;
        let (z, zd, c) = (0.954, 1.0, 1.0); // η ≈ −0.1 J
        let f = s.thrust(z, zd, c, 0.0);
        assert!(f > s.f_min && f < s.f_max, "{f}");
        let eta = s.eta(z, zd);
        let de_dt = -s.f_min * zd + zd * c * f;
        let v_dot = 2.0 * eta * de_dt;
        assert!((v_dot + s.gamma * eta * eta).abs() < 1e-12 * (eta * eta));
    }

    /// The hand gradient against central differences (step 1e-7 of each
    /// argument: truncation and rounding both below 1e-6 relative), at
    /// states inside the clamp; zero where the thrust is clamped.
    #[test]
    fn thrust_partials_match_central_differences() {
        let s = shaping();
        let mut inside = 0;
        for &(z, zd, c) in &[
            (1.0, 0.4, 0.95),
            (1.05, -0.8, 0.99),
            (0.95, 0.3, 1.0),
            (1.08, -0.2, 0.97),
            (0.95, 1.0, 0.97),
            (1.1, -0.2, 1.0),
            (0.9, 1.2, 1.0),
        ] {
            let fp = s.thrust_partials(z, zd, c, s.f_min);
            assert_eq!(fp.f, s.thrust(z, zd, c, s.f_min));
            let h = 1e-7;
            let d = |dz: f64, dzd: f64, dc: f64| {
                (s.thrust(z + dz, zd + dzd, c + dc, s.f_min)
                    - s.thrust(z - dz, zd - dzd, c - dc, s.f_min))
                    / (2.0 * h)
            };
            let free = s.unclamped_thrust(z, zd, c, s.f_min);
            if free > s.f_min + 1e-3 && free < s.f_max - 1e-3 {
                inside += 1;
                for (hand, fd) in [
                    (fp.dz, d(h, 0.0, 0.0)),
                    (fp.dzd, d(0.0, h, 0.0)),
                    (fp.dcos, d(0.0, 0.0, h)),
                ] {
                    assert!(
                        (hand - fd).abs() <= 1e-6 * fd.abs().max(1.0),
                        "({z}, {zd}, {c}): {hand} vs {fd}"
                    );
                }
            } else if free < s.f_min - 1e-3 || free > s.f_max + 1e-3 {
                assert_eq!((fp.dz, fp.dzd, fp.dcos), (0.0, 0.0, 0.0));
            }
        }
        assert!(inside >= 2, "only {inside} states inside the clamp");
    }
}
