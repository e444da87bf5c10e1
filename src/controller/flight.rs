//! The motion the controller knows over part of a tick: the mass under
//! gravity and its own held thrust along the leg, the leg following the
//! command directly or through the attitude loop's first-order lag
//! (docs/model.md §8); where that motion puts the touchdown; and the SLIP's
//! stance over the rest of the touchdown tick.
//!
//! ```text
//! θ(σ) = θc + (θ0 − θc) e^{−σ/τ}          (θ(σ) = θc for τ = 0)     σ: time since the tick (s)
//! a(σ) = (F_t/m) e(θ(σ)) − g ẑ,   e = −n(θ)
//! Δv(h) = ∫₀ʰ a dσ,   Δp(h) = v h + ∫₀ʰ (h − σ) a dσ
//! ```
//!
//! With `τ = 0` the acceleration is constant and the increments are exact
//! (`a h`, `a h²/2`); with a lag they are 5-point Gauss–Legendre sums
//! (exact for an acceleration of degree 9 in `σ`; over a 5 ms tick with
//! `τ` = 20 ms below 1e-12 m, m/s, with `τ` = 5 ms below 1e-8; tested
//! against the ODE).

use super::tick::foot_direction;

/// The thrust held over a tick and the leg it acts along.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeldThrust {
    /// Thrust over mass `F_t/m` (m/s²).
    pub specific: f64,
    /// Gravity `g` (m/s²).
    pub g: f64,
    /// The leg angles `(θx, θy)` at the tick (rad).
    pub from: [f64; 2],
    /// The commanded leg angles `θc` (rad).
    pub to: [f64; 2],
    /// The attitude lag `τ` (s); 0: the leg takes the command at once.
    pub lag: f64,
}

/// Gauss–Legendre nodes on `[0, 1]` and weights (5 points).
const GAUSS: [(f64, f64); 5] = [
    (0.046_910_077_030_668_004, 0.118_463_442_528_094_54),
    (0.230_765_344_947_158_45, 0.239_314_335_249_683_23),
    (0.5, 0.284_444_444_444_444_45),
    (0.769_234_655_052_841_6, 0.239_314_335_249_683_23),
    (0.953_089_922_969_332, 0.118_463_442_528_094_54),
];

impl HeldThrust {
    /// Whether the leg lags its command (`τ > 0`; a NaN `τ` does not).
    fn lagged(&self) -> bool {
        self.lag.partial_cmp(&0.0) == Some(core::cmp::Ordering::Greater)
    }

    /// The leg angles `σ` (s) into the tick (rad).
    pub fn leg_at(&self, sigma: f64) -> [f64; 2] {
        if !self.lagged() {
            return self.to;
        }
        let decay = libm::exp(-sigma / self.lag);
        [
            self.to[0] + (self.from[0] - self.to[0]) * decay,
            self.to[1] + (self.from[1] - self.to[1]) * decay,
        ]
    }

    /// The acceleration `σ` (s) into the tick (m/s²).
    pub fn accel_at(&self, sigma: f64) -> [f64; 3] {
        let n = foot_direction(self.leg_at(sigma));
        let a = self.specific;
        [-a * n[0], -a * n[1], -a * n[2] - self.g]
    }

    /// `(Δv, ∫₀ʰ (h − σ) a dσ)` over the first `h` (s) of the tick.
    pub fn increments(&self, h: f64) -> ([f64; 3], [f64; 3]) {
        if !self.lagged() {
            let a = self.accel_at(0.0);
            return (
                [a[0] * h, a[1] * h, a[2] * h],
                [0.5 * a[0] * h * h, 0.5 * a[1] * h * h, 0.5 * a[2] * h * h],
            );
        }
        let (mut dv, mut dp) = ([0.0; 3], [0.0; 3]);
        for (x, w) in GAUSS {
            let a = self.accel_at(x * h);
            for i in 0..3 {
                let (Some(dv), Some(dp), Some(&a)) = (dv.get_mut(i), dp.get_mut(i), a.get(i))
                else {
                    continue;
                };
                *dv += w * h * a;
                *dp += w * h * (1.0 - x) * h * a;
            }
        }
        (dv, dp)
    }

    /// The state `h` (s) into the tick from `(p, v)` at the tick.
    pub fn propagate(&self, p: [f64; 3], v: [f64; 3], h: f64) -> ([f64; 3], [f64; 3]) {
        let (dv, dp) = self.increments(h);
        let mut out = (p, v);
        for i in 0..3 {
            if let (Some(p), Some(v), Some(&dv), Some(&dp)) =
                (out.0.get_mut(i), out.1.get_mut(i), dv.get(i), dp.get(i))
            {
                *p += *v * h + dp;
                *v += dv;
            }
        }
        out
    }

    /// The time (s, in `[0, span]`) at which the rest-length foot, starting
    /// from the mass at `p` moving at `v`, reaches the level `z_g` (m):
    /// the first zero of `z(σ) + l0 n_z(θ(σ)) − z_g` (found by bisection
    /// to 1e-13 s; the touchdown guard of docs/model.md §3 falls through it
    /// once in a tick). `Some(0)` when the command's jump at the tick
    /// already put the foot at or below the level (the leg was above it at
    /// `from`); `None` if the foot does not reach the level within `span`
    /// (the ground changed) or was below it before the tick.
    pub fn touchdown(&self, p: [f64; 3], v: [f64; 3], span: f64, l0: f64, z_g: f64) -> Option<f64> {
        let guard = |sigma: f64| {
            let (q, _) = self.propagate(p, v, sigma);
            q[2] + l0 * foot_direction(self.leg_at(sigma))[2] - z_g
        };
        let before = p[2] + l0 * foot_direction(self.from)[2] - z_g;
        if !(before > 0.0 && span >= 0.0) {
            return None;
        }
        let at_tick = guard(0.0);
        if at_tick.is_nan() {
            return None;
        }
        if at_tick <= 0.0 {
            return Some(0.0);
        }
        let at_end = guard(span);
        if at_end.is_nan() || at_end > 0.0 {
            return None;
        }
        let (mut lo, mut hi) = (0.0, span);
        for _ in 0..64 {
            let mid = 0.5 * (lo + hi);
            if guard(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo < 1e-13 {
                break;
            }
        }
        Some(hi)
    }
}

/// The SLIP's stance (docs/model.md §3) with the thrust `thrust` (N) held:
/// `m pdd = (F_s + F_t) e − m g ẑ`, `F_s = k (l0 − l) − d ld`, `e = (p −
/// p_f)/l`, the foot at `foot`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stance {
    /// Mass `m` (kg).
    pub m: f64,
    /// Gravity `g` (m/s²).
    pub g: f64,
    /// Stiffness `k` (N/m).
    pub k: f64,
    /// Damping `d` (N·s/m).
    pub d: f64,
    /// Rest length `l0` (m).
    pub l0: f64,
    /// Thrust `F_t` (N).
    pub thrust: f64,
    /// The foot `p_f` (m).
    pub foot: [f64; 3],
}

impl Stance {
    /// Substeps of [`Stance::propagate`] (classical Runge–Kutta): over a
    /// 5 ms tick `ω h` ≈ 0.03 a substep for the pogox leg, an error of
    /// 2e-11 m, 1.2e-9 m/s (tested) — far below the sensor noise it is
    /// compared with.
    pub const SUBSTEPS: usize = 8;

    /// The acceleration at `(p, v)` (m/s²).
    fn accel(&self, p: [f64; 3], v: [f64; 3]) -> [f64; 3] {
        let r = [
            p[0] - self.foot[0],
            p[1] - self.foot[1],
            p[2] - self.foot[2],
        ];
        let l = libm::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
        if l.is_nan() || l <= 0.0 {
            return [0.0, 0.0, -self.g];
        }
        let e = [r[0] / l, r[1] / l, r[2] / l];
        let rate = e[0] * v[0] + e[1] * v[1] + e[2] * v[2];
        let f = (self.k * (self.l0 - l) - self.d * rate + self.thrust) / self.m;
        [f * e[0], f * e[1], f * e[2] - self.g]
    }

    /// The state `h` (s) on from `(p, v)`.
    pub fn propagate(&self, p: [f64; 3], v: [f64; 3], h: f64) -> ([f64; 3], [f64; 3]) {
        let step = h / Self::SUBSTEPS as f64;
        let (mut p, mut v) = (p, v);
        for _ in 0..Self::SUBSTEPS {
            let a1 = self.accel(p, v);
            let (p2, v2) = (axpy(p, v, 0.5 * step), axpy(v, a1, 0.5 * step));
            let a2 = self.accel(p2, v2);
            let (p3, v3) = (axpy(p, v2, 0.5 * step), axpy(v, a2, 0.5 * step));
            let a3 = self.accel(p3, v3);
            let (p4, v4) = (axpy(p, v3, step), axpy(v, a3, step));
            let a4 = self.accel(p4, v4);
            p = axpy(p, rk4_sum(v, v2, v3, v4), step / 6.0);
            v = axpy(v, rk4_sum(a1, a2, a3, a4), step / 6.0);
        }
        (p, v)
    }
}

/// `x + c y`.
fn axpy(x: [f64; 3], y: [f64; 3], c: f64) -> [f64; 3] {
    [x[0] + c * y[0], x[1] + c * y[1], x[2] + c * y[2]]
}

/// `k1 + 2 k2 + 2 k3 + k4`.
fn rk4_sum(k1: [f64; 3], k2: [f64; 3], k3: [f64; 3], k4: [f64; 3]) -> [f64; 3] {
    [
        k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0],
        k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1],
        k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2],
    ]
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;

    /// The lagged leg's flight as one ODE, `θ' = (θc − θ)/τ`, `v' = (F/m)
    /// e(θ) − g ẑ`, `p' = v`, integrated by classical RK4 with `steps`
    /// steps over `h`: independent of the closed-form leg and the
    /// quadrature of [`HeldThrust`].
    fn ode(
        held: &HeldThrust,
        p: [f64; 3],
        v: [f64; 3],
        h: f64,
        steps: usize,
    ) -> ([f64; 3], [f64; 3]) {
        // State: θx, θy, p (3), v (3).
        let f = |y: &[f64; 8]| -> [f64; 8] {
            let (sx, sy) = (libm::sin(y[0]), libm::sin(y[1]));
            let nz = libm::sqrt(1.0 - sx * sx - sy * sy);
            let a = held.specific;
            [
                (held.to[0] - y[0]) / held.lag,
                (held.to[1] - y[1]) / held.lag,
                y[5],
                y[6],
                y[7],
                -a * sx,
                -a * sy,
                a * nz - held.g,
            ]
        };
        let mut y = [
            held.from[0],
            held.from[1],
            p[0],
            p[1],
            p[2],
            v[0],
            v[1],
            v[2],
        ];
        let dt = h / steps as f64;
        let add = |y: &[f64; 8], k: &[f64; 8], c: f64| {
            let mut out = *y;
            for (o, k) in out.iter_mut().zip(k) {
                *o += c * k;
            }
            out
        };
        for _ in 0..steps {
            let k1 = f(&y);
            let k2 = f(&add(&y, &k1, 0.5 * dt));
            let k3 = f(&add(&y, &k2, 0.5 * dt));
            let k4 = f(&add(&y, &k3, dt));
            for i in 0..8 {
                y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        ([y[2], y[3], y[4]], [y[5], y[6], y[7]])
    }

    fn lagged(from: [f64; 2], to: [f64; 2], lag: f64) -> HeldThrust {
        HeldThrust {
            specific: 18.0 / 2.5,
            g: 9.81,
            from,
            to,
            lag,
        }
    }

    /// Over a 5 ms tick (and a skipped one, 10 ms) the held thrust's state
    /// is the finely integrated ODE of the lagged leg to 1e-12 (m, m/s;
    /// 1e-8 where the span is τ = 5 ms or longer), for lags from 5 to 100 ms
    /// and swings of the command up to 0.5 rad.
    #[test]
    fn held_thrust_is_the_lagged_leg_ode() {
        let (p, v) = ([0.3, -0.1, 0.8], [0.5, 0.05, -1.2]);
        for lag in [0.005, 0.02, 0.1] {
            for (from, to) in [
                ([0.1, 0.0], [-0.2, 0.0]),
                ([-0.3, 0.1], [0.2, -0.05]),
                ([0.0, 0.0], [0.0, 0.0]),
            ] {
                let held = lagged(from, to, lag);
                for h in [0.005, 0.01] {
                    let (pe, ve) = ode(&held, p, v, h, 4000);
                    let (pq, vq) = held.propagate(p, v, h);
                    let bound = if h >= lag { 1e-8 } else { 1e-12 };
                    for i in 0..3 {
                        let (ep, ev) = ((pq[i] - pe[i]).abs(), (vq[i] - ve[i]).abs());
                        assert!(ep < bound, "{lag} {h}: {pq:?} {pe:?}");
                        assert!(ev < bound, "{lag} {h}: {vq:?} {ve:?}");
                    }
                    // The leg itself: the closed form against the ODE's θ.
                    let theta = held.leg_at(h);
                    let decay = libm::exp(-h / lag);
                    assert!((theta[0] - (to[0] + (from[0] - to[0]) * decay)).abs() < 1e-15);
                }
            }
        }
    }

    /// Without a lag the leg is the command and the acceleration constant:
    /// the increments are `a h`, `a h²/2` exactly.
    #[test]
    fn without_a_lag_the_acceleration_is_constant() {
        let held = lagged([0.4, 0.0], [-0.1, 0.02], 0.0);
        assert_eq!(held.leg_at(0.003), [-0.1, 0.02]);
        let a = held.accel_at(0.0);
        let (dv, dp) = held.increments(0.005);
        for i in 0..3 {
            assert_eq!(dv[i], a[i] * 0.005);
            assert_eq!(dp[i], 0.5 * a[i] * 0.005 * 0.005);
        }
    }

    /// The touchdown is where the rest-length foot of the lagged leg meets
    /// the level (to 1e-12 m), within the span; `None` when it does not get
    /// there, `Some(0)` when the leg's jump at the tick put it below.
    #[test]
    fn touchdown_is_where_the_foot_meets_the_level() {
        let l0 = 0.35;
        let held = lagged([0.1, 0.0], [-0.2, 0.0], 0.02);
        let (p, v) = ([0.0, 0.0, 0.352], [0.5, 0.0, -1.5]);
        let s = held.touchdown(p, v, 0.005, l0, 0.0).unwrap();
        assert!(s > 0.0 && s < 0.005, "{s}");
        let (q, _) = ode(&held, p, v, s, 4000);
        let foot = q[2] + l0 * foot_direction(held.leg_at(s))[2];
        assert!(foot.abs() < 1e-12, "{foot}");
        // Too high to land within the tick.
        assert_eq!(held.touchdown([0.0, 0.0, 0.6], v, 0.005, l0, 0.0), None);
        // Below the level before the tick: not a touchdown of this flight.
        assert_eq!(held.touchdown([0.0, 0.0, 0.2], v, 0.005, l0, 0.0), None);
        // A command whose jump puts the foot through the level at once.
        let jump = lagged([0.6, 0.0], [0.0, 0.0], 0.0);
        let p = [0.0, 0.0, 0.3];
        assert!(p[2] + l0 * foot_direction(jump.from)[2] > 0.0);
        assert_eq!(jump.touchdown(p, v, 0.005, l0, 0.0), Some(0.0));
    }

    /// The stance propagation with its 8 substeps is the SLIP's stance
    /// integrated with 4096 to 3e-11 m, 3e-9 m/s (pogox leg, a 5 ms tick;
    /// measured 1.5e-11, 1.2e-9), and a
    /// spring without damping, gravity and thrust keeps its energy.
    #[test]
    fn stance_over_a_tick_converges() {
        let st = Stance {
            m: 2.5,
            g: 9.81,
            k: 4848.5,
            d: 15.0,
            l0: 0.35,
            thrust: 12.0,
            foot: [0.1, 0.0, 0.0],
        };
        let (p, v) = ([0.05, 0.0, 0.33], [0.6, 0.0, -1.0]);
        let (p8, v8) = st.propagate(p, v, 0.005);
        let step = 0.005 / 512.0;
        let (mut pf, mut vf) = (p, v);
        for _ in 0..512 {
            (pf, vf) = st.propagate(pf, vf, step);
        }
        for i in 0..3 {
            assert!((p8[i] - pf[i]).abs() < 3e-11, "{p8:?} {pf:?}");
            assert!((v8[i] - vf[i]).abs() < 3e-9, "{v8:?} {vf:?}");
        }
        let free = Stance {
            g: 0.0,
            d: 0.0,
            thrust: 0.0,
            ..st
        };
        let energy = |p: [f64; 3], v: [f64; 3]| {
            let r = [p[0] - 0.1, p[1], p[2]];
            let l = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
            0.5 * 2.5 * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
                + 0.5 * 4848.5 * (0.35 - l).powi(2)
        };
        let (q, w) = free.propagate(p, v, 0.005);
        assert!((energy(q, w) - energy(p, v)).abs() < 1e-9 * energy(p, v));
    }
}
