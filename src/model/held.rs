//! The held thrust branches' switch guards and the bound on their curvature
//! (docs/model.md §3): what lets a held branch integrate its constant thrust
//! without a dip of the minimiser going unseen between two step ends.
//!
//! With `F_ref = F_min` and the CLF constraint `A = 2 η zd c`,
//! `b = −γ η² + 2 η F_min zd` (`c = cos θ`), the minimiser is
//! `F_free = (p F_min + A b)/(p + A²)`, so, since `p + A² > 0`,
//!
//! ```text
//! F_free − F_max  has the sign of  G_max = p (F_min − F_max) + A (b − F_max A)
//!                                        = p (F_min − F_max) − 2γ η³ zd c − 4 F_max η² zd² c² + 4 F_min η² zd² c
//! F_min − F_free  = 2 η² zd c (γ η + 2 F_min zd (c − 1)) / (p + A²)
//!                 has the sign of  G_min = γ η zd c + 2 F_min zd² c² − 2 F_min zd² c   (η ≠ 0)
//! ```
//!
//! (at `η = 0` the minimiser is `F_min` exactly, on the bound either way).
//! Both are polynomials in `(η, zd, c)`, whose derivatives along a flight
//! with the thrust held at a constant `F` are bounded:
//!
//! ```text
//! zd' = F c/m − g                 zd'' = −F s θ'/m
//! η'  = zd (F c − F_min)          η''  = zd' (F c − F_min) + zd F c'
//! c'  = −s θ'                     |c'| ≤ θ'max,  |c''| ≤ θ'max² + θ''max
//! ```
//!
//! with `c` within `[min(c0, c1) − θ'max w/2, max(c0, c1) + θ'max w/2]` over
//! the step (so `|F c/m − g|` and `|F c − F_min|` are bounded at that
//! range's ends: near `F_min`, `F c − F_min` is a few hundredths of a
//! newton, and near `m g` so is the net acceleration).
//!
//! Over a step of width `w` a quantity with `|q'| ≤ D` stays within
//! `max(|q(t0)|, |q(t1)|) + D w/2`; with those magnitudes each monomial's
//! second derivative is bounded term by term (the chain rule), and their
//! sum bounds `|G''|` over the step. The integrator bisects every step
//! where that bound leaves room for a crossing hidden between samples
//! (`integrate::EventSpec::may_hide`), so a held branch is left wherever
//! the minimiser leaves it, however briefly.

use crate::controller::energy::EnergyShaping;

/// Which bound a held branch holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Bound {
    /// `F_min`.
    Min,
    /// `F_max`.
    Max,
}

/// The held branch's switch guard at `(η, zd, c)`: `≥ 0` while the
/// minimiser stays beyond `bound` (`G_min` or `G_max` of the module docs).
#[inline]
pub(crate) fn guard(e: &EnergyShaping, bound: Bound, eta: f64, zd: f64, c: f64) -> f64 {
    let zc = zd * c;
    match bound {
        Bound::Min => zc * (e.gamma * eta + 2.0 * e.f_min * zd * (c - 1.0)),
        Bound::Max => {
            let a = 2.0 * eta * zc;
            let b = -e.gamma * eta * eta + 2.0 * eta * e.f_min * zd;
            e.p * (e.f_min - e.f_max) + a * (b - e.f_max * a)
        }
    }
}

/// The variables of a held guard at one end of a step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sample {
    /// Vertical velocity `zd` (m/s).
    pub zd: f64,
    /// Energy error `η = E − E_d` (J).
    pub eta: f64,
    /// `cos θ`.
    pub c: f64,
    /// `sin θ`.
    pub s: f64,
    /// The leg's rate `θ'` (rad/s).
    pub rate: f64,
}

/// A bound on `|G''|` of `bound`'s guard over a step of width `w` (s) on
/// which the thrust is held, with the guard's variables at its ends `ends`
/// and the leg's rate bounds `(θ'max, θ''max)` (rad/s, rad/s²) over the
/// swing; `g` gravity (m/s²).
///
/// The leg's rate over the step is within `max(|θ'(t0)|, |θ'(t1)|) +
/// θ''max w/2` (and `θ'max`), `|sin θ|` within its ends' plus that rate
/// times `w/2`; so `|c'| = |sin θ θ'|` and `|c''| ≤ θ'² + |sin θ| θ''max`
/// are bounded by the step's own motion, which for the small angles of a
/// hop is a tenth of what the swing's extreme rates would give.
pub(crate) fn curvature(
    e: &EnergyShaping,
    bound: Bound,
    g: f64,
    (rate_max, accel): (f64, f64),
    ends: [Sample; 2],
    w: f64,
) -> f64 {
    let f = match bound {
        Bound::Min => e.f_min,
        Bound::Max => e.f_max,
    };
    let [a, b] = ends;
    let half = 0.5 * w;
    let rate = (a.rate.abs().max(b.rate.abs()) + accel * half).min(rate_max);
    let sin = (a.s.abs().max(b.s.abs()) + rate * half).min(1.0);
    // |c'| over the step.
    let c_rate = sin * rate;
    // The cosine's range over the step, and with it the ranges of
    // `zd' = F c/m − g` and `η'/zd = F c − F_min` (linear in c, so bounded
    // at the range's ends).
    let c_lo = (a.c.min(b.c) - c_rate * half).max(-1.0);
    let c_hi = (a.c.max(b.c) + c_rate * half).min(1.0);
    let at_ends = |q: &dyn Fn(f64) -> f64| q(c_lo).abs().max(q(c_hi).abs());
    let dz1 = at_ends(&|c| f * c / e.m - g);
    let lever = at_ends(&|c| f * c - e.f_min);
    let f = f.abs();
    let z = a.zd.abs().max(b.zd.abs()) + dz1 * half;
    let de1 = z * lever;
    let h = a.eta.abs().max(b.eta.abs()) + de1 * half;
    // Per variable (η, zd, c, c − 1): magnitude, |first|, |second
    // derivative|: η'' = zd' (F c − F_min) + zd F c', zd'' = F c'/m,
    // c'' = −c θ'² − s θ''. `c − 1` is a variable of its own so that
    // `G_min`'s `2 F_min zd² c (c − 1)` is bounded as the small product it
    // is, not as the difference of two large terms.
    let c_dd = rate * rate + sin * accel;
    let x = [h, z, c_lo.abs().max(c_hi.abs()), 1.0 - c_lo];
    let d1 = [de1, dz1, c_rate, c_rate];
    let d2 = [dz1 * lever + z * f * c_rate, f * c_rate / e.m, c_dd, c_dd];
    let terms: &[(f64, [i32; 4])] = match bound {
        Bound::Min => &[(e.gamma, [1, 1, 1, 0]), (2.0 * e.f_min, [0, 2, 1, 1])],
        Bound::Max => &[
            (2.0 * e.gamma, [3, 1, 1, 0]),
            (4.0 * e.f_max, [2, 2, 2, 0]),
            (4.0 * e.f_min, [2, 2, 1, 0]),
        ],
    };
    terms
        .iter()
        .map(|&(q, exps)| q.abs() * monomial_curvature(exps, x, d1, d2))
        .sum()
}

/// A bound on `|M''|` for `M = Π x_k^{e_k}` from bounds on the variables'
/// magnitudes `x`, first derivatives `d1` and second derivatives `d2`:
///
/// ```text
/// M'' = Σ_k ∂_k M x_k'' + Σ_{k,l} ∂_k ∂_l M x_k' x_l'
/// ```
fn monomial_curvature<const K: usize>(e: [i32; K], x: [f64; K], d1: [f64; K], d2: [f64; K]) -> f64 {
    // x_k^j for j = 0..=3 (the exponents here are at most 3).
    let pows = x.map(|v| [1.0, v, v * v, v * v * v]);
    // Π x_k^{e_k − sub_k} (every exponent is ≥ 0 where it is used).
    let power = |sub: [i32; K]| -> f64 {
        (0..K)
            .map(|k| pows[k][(e[k] - sub[k]).clamp(0, 3) as usize])
            .product::<f64>()
    };
    let unit = |k: usize| {
        let mut u = [0; K];
        u[k] = 1;
        u
    };
    let mut sum = 0.0;
    for k in 0..K {
        if e[k] == 0 {
            continue;
        }
        let ek = f64::from(e[k]);
        sum += ek * power(unit(k)) * d2[k];
        if e[k] >= 2 {
            let mut two = [0; K];
            two[k] = 2;
            sum += ek * (ek - 1.0) * power(two) * d1[k] * d1[k];
        }
        for l in (k + 1)..K {
            if e[l] == 0 {
                continue;
            }
            let mut both = unit(k);
            both[l] = 1;
            sum += 2.0 * ek * f64::from(e[l]) * power(both) * d1[k] * d1[l];
        }
    }
    sum
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn pogox() -> EnergyShaping {
        crate::model::phases::energy_shaping(&crate::params::Params::pogox(), 1.1)
    }

    /// The guards have the sign of the minimiser's distance from the bound
    /// wherever `η ≠ 0`, on a grid of states around the orbit.
    #[test]
    fn guards_have_the_sign_of_the_minimiser_beyond_its_bound() {
        let e = pogox();
        let mut checked = 0;
        for i in 0..41 {
            for j in 0..41 {
                for &c in &[1.0, 0.99, 0.95, 0.8] {
                    let z = 0.5 + 0.02 * f64::from(i);
                    let zd = -4.0 + 0.2 * f64::from(j);
                    let free = e.unclamped_thrust(z, zd, c, e.f_min);
                    let eta = e.eta(z, zd);
                    let gmax = guard(&e, Bound::Max, eta, zd, c);
                    let gmin = guard(&e, Bound::Min, eta, zd, c);
                    // Only where the sign is clear of rounding.
                    if (free - e.f_max).abs() > 1e-9 {
                        assert_eq!(gmax > 0.0, free > e.f_max, "max at {z}, {zd}, {c}");
                        checked += 1;
                    }
                    if (free - e.f_min).abs() > 1e-9 && eta.abs() > 1e-9 {
                        assert_eq!(gmin > 0.0, free < e.f_min, "min at {z}, {zd}, {c}");
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 10_000);
    }

    /// The bound holds: along a held flight integrated finely (a ballistic
    /// arc with the thrust at each bound along a swinging leg), the guard's
    /// second difference never exceeds the bound over any window.
    #[test]
    fn the_bound_holds_along_a_held_flight() {
        let e = pogox();
        let p = crate::params::Params::pogox();
        let leg = crate::model::phases::LegSwing::descent(&p, 1.1, 0.0, 0.2, 0.0);
        let rates = leg.rate_bounds();
        for bound in [Bound::Min, Bound::Max] {
            let f = if bound == Bound::Min {
                e.f_min
            } else {
                e.f_max
            };
            // Classical RK4 at 1e-5 s on (zd, z, η), η integrated as
            // `η' = zd (F c − F_min)` so that it carries no cancellation
            // (near the apex η is ~1e-8 J on an energy of ~20 J, and the
            // bound is that tight).
            let dt = 1e-5;
            let rhs = |t: f64, y: [f64; 3]| {
                let (_, c) = leg.sin_cos(t);
                [f * c / e.m - p.g, y[0], y[0] * (f * c - e.f_min)]
            };
            let axpy = |y: [f64; 3], a: f64, k: [f64; 3]| [0, 1, 2].map(|i| y[i] + a * k[i]);
            let (mut y, mut t) = ([0.0, 1.1, e.eta(1.1, 0.0)], 0.0);
            let mut samples = Vec::new();
            while t < 0.35 {
                let (sn, c) = leg.sin_cos(t);
                samples.push((t, y[2], y[0], c, sn, leg.rate(t)));
                let k1 = rhs(t, y);
                let k2 = rhs(t + 0.5 * dt, axpy(y, 0.5 * dt, k1));
                let k3 = rhs(t + 0.5 * dt, axpy(y, 0.5 * dt, k2));
                let k4 = rhs(t + dt, axpy(y, dt, k3));
                y = [0, 1, 2].map(|i| y[i] + dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]));
                t += dt;
            }
            let step = 100; // windows of 1e-3 s
            let mut worst = 0.0f64;
            // (t, η, zd, c, s, θ')
            for w in samples.windows(2 * step + 1).step_by(step) {
                let g = |s: &(f64, f64, f64, f64, f64, f64)| guard(&e, bound, s.1, s.2, s.3);
                let sample = |s: &(f64, f64, f64, f64, f64, f64)| Sample {
                    zd: s.2,
                    eta: s.1,
                    c: s.3,
                    s: s.4,
                    rate: s.5,
                };
                let h = w[step].0 - w[0].0;
                let second = (g(&w[0]) - 2.0 * g(&w[step]) + g(&w[2 * step])) / (h * h);
                let (a, b) = (&w[0], &w[2 * step]);
                let kappa = curvature(&e, bound, p.g, rates, [sample(a), sample(b)], b.0 - a.0);
                assert!(
                    second.abs() <= kappa,
                    "{bound:?} at t = {}: {second} > {kappa}",
                    w[0].0
                );
                worst = worst.max(second.abs() / kappa);
            }
            // The bound is not loose either (it drives the work): at its
            // tightest 0.89 (F_min) and 0.55 (F_max) of it is reached.
            assert!(
                worst > 0.3,
                "{bound:?}: the bound is {} times the curvature",
                1.0 / worst
            );
        }
    }
}
