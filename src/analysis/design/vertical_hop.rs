//! One vertical hop with bang-bang thrust, phase by phase in closed form,
//! and the thrust that makes it periodic.
//!
//! The mass hops straight up and down (θ = 0) on a massless spring-damper
//! leg of rest length `l0`, its foot at `z = 0`. The thrust is `F_lo` while
//! the mass descends (`zd < 0`) and `F_hi` while it ascends (`zd > 0`), so
//! one hop from an apex at height `h` is four phases, each linear with
//! constant forcing:
//!
//! ```text
//! descent      m zdd = F_lo − m g                        apex h → touchdown z = l0
//! compression  m zdd = k (l0 − z) − d zd + F_lo − m g    touchdown → bottom, zd = 0
//! extension    m zdd = k (l0 − z) − d zd + F_hi − m g    bottom → liftoff, F_s = 0
//! ascent       m zdd = F_hi − m g                        liftoff → apex h'
//! F_s = k (l0 − z) − d zd        (leg force; the ground can only push)
//! ```
//!
//! Flight is a parabola. In stance, with `y = z − z_eq`,
//! `z_eq = l0 + (F − m g)/k`, `σ = d/(2m)`, `ω0² = k/m`, the motion is the
//! damped oscillator [`Oscillator`] in closed form. Touchdown and apex are
//! roots of quadratics, solved exactly. The bottom (`zd` rises to 0) and
//! liftoff (`F_s` falls to 0) are the first falling zero of a
//! [`Transient`](super::oscillator::Transient) of that oscillator. The
//! periodic condition `h' = h` is solved for `F_hi` by [`brent`]: `h'` rises
//! monotonically with `F_hi` and grows without bound as `F_hi → m g`.
//!
//! Over one hop, with `z_b` the bottom and `s_lo = l0 − z_lo` the
//! compression the massless leg keeps at liftoff,
//!
//! ```text
//! m g (h' − h) = W_thrust − D − ½ k s_lo²,    W_thrust = F_hi (h' − z_b) − F_lo (h − z_b)
//! ```
//!
//! where `D = ∫ d zd² dt` is the damper's dissipation; on a periodic hop
//! the thrust's work pays exactly for the damper and the spring energy lost.

use super::oscillator::Oscillator;
use crate::number::Sig;
use crate::params::{short, Params};
use crate::solve::brent::{brent, RootError};
use crate::ErrorClass;
use serde::Serialize;

/// The vertical hopper of the design analysis, in SI units.
///
/// Fields are public; every method validates them first (see
/// [`VerticalHop::validate`]) and refuses bad ones with
/// [`DesignError::Invalid`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct VerticalHop {
    /// Total mass `m` (kg). Must be > 0.
    pub m: f64,
    /// Gravity `g` (m/s²). Must be > 0.
    pub g: f64,
    /// Leg stiffness `k` (N/m). Must be > 0.
    pub k: f64,
    /// Leg damping `d` (N·s/m). Must be ≥ 0.
    pub d: f64,
    /// Leg rest length `l0`, mass to foot (m): touchdown happens at
    /// `z = l0`. Must be > 0.
    pub l0: f64,
    /// Thrust while descending `F_lo` (N), in flight and in compression.
    /// Must be ≥ 0 and < `m g` (or the mass would not come down).
    pub f_lo: f64,
}

/// Why a design computation failed. Each variant carries the numbers
/// involved and says what to change.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// A parameter or input that breaks its rule.
    #[error("invalid `{field}` = {value:?}: {rule}")]
    Invalid {
        /// The field or input, as the docs and command line name it.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The rule broken, with the numbers it involves.
        rule: String,
    },
    /// The apex is not above the touchdown height.
    #[error(
        "apex height {h:?} m is not above the touchdown height l0 = {l0:?} m: give a higher apex"
    )]
    ApexBelowTouchdown {
        /// Apex height (m).
        h: f64,
        /// Leg rest length (m).
        l0: f64,
    },
    /// An overdamped leg lets the mass creep towards its rest compression
    /// without ever stopping: the stroke has no bottom.
    #[error(
        "the leg never stops compressing: with d = {d:?} N·s/m it is overdamped and the mass \
         creeps to rest at z = {} m; lower the damping d",
        Sig(*z_rest)
    )]
    NoBottom {
        /// Damping (N·s/m).
        d: f64,
        /// The height the mass creeps towards (m).
        z_rest: f64,
    },
    /// The bottom of the stroke is at or below the foot.
    #[error(
        "the mass reaches the ground: the stroke bottoms at z = {} m (compression \
         {} m ≥ l0); stiffen the leg k or lower the apex",
        Sig(*z_bottom),
        Sig(*compression)
    )]
    MassReachesGround {
        /// Height of the bottom (m).
        z_bottom: f64,
        /// Compression at the bottom (m).
        compression: f64,
    },
    /// The leg force never falls to zero: the mass does not leave the
    /// ground.
    #[error(
        "no liftoff with F_hi = {} N: the leg force never falls below {} N, so \
         the mass settles on the spring; raise F_hi",
        Sig(*f_hi),
        Sig(*min_force)
    )]
    NoLiftoff {
        /// Ascending thrust (N).
        f_hi: f64,
        /// The smallest leg force after the bottom (N): the limit it
        /// settles to, or its lowest dip.
        min_force: f64,
    },
    /// With `F_hi ≥ m g` the ascent never stops: no apex.
    #[error(
        "F_hi = {} N is not below the weight m g = {} N: the ascent never reaches \
         an apex (the robot flies); give F_hi < m g",
        Sig(*f_hi),
        Sig(*weight)
    )]
    FliesAway {
        /// Ascending thrust (N).
        f_hi: f64,
        /// `m g` (N).
        weight: f64,
    },
    /// No ascending thrust below the weight sustains the apex.
    #[error(
        "no thrust F_hi below the weight m g = {} N sustains a {h:?} m apex: {why}",
        Sig(*weight)
    )]
    Unsustainable {
        /// Apex height (m).
        h: f64,
        /// `m g` (N).
        weight: f64,
        /// What happens near `F_hi = m g`.
        why: String,
    },
    /// The apex jumps past `h` where liftoff first becomes possible, so no
    /// `F_hi` gives `h' = h` exactly.
    #[error(
        "no F_hi gives a periodic {h:?} m apex: the hop first lifts off at F_hi ≈ {} N, \
         already with an apex of {} m (a heavily damped leg); lower d or the apex",
        Sig(*f_hi),
        Sig(*apex)
    )]
    NoPeriodicThrust {
        /// Apex height asked for (m).
        h: f64,
        /// The liftoff threshold (N).
        f_hi: f64,
        /// The apex just above the threshold (m).
        apex: f64,
    },
    /// A root bracket failed (a defect, reported rather than hidden).
    #[error("root finding failed: {0}")]
    Root(#[from] RootError),
}

/// A parameter or request that breaks a rule is input; a hop that is
/// infeasible for valid input, or a root search that fails, is not.
impl ErrorClass for DesignError {
    fn is_input(&self) -> bool {
        matches!(
            self,
            DesignError::Invalid { .. } | DesignError::ApexBelowTouchdown { .. }
        )
    }
}

fn invalid(field: &'static str, value: f64, rule: impl Into<String>) -> DesignError {
    DesignError::Invalid {
        field,
        value,
        rule: rule.into(),
    }
}

/// `Ok` for a finite `value` that keeps its `rule` (`ok`); a non-finite one
/// is refused first.
pub(super) fn check(
    field: &'static str,
    value: f64,
    ok: bool,
    rule: &str,
) -> Result<(), DesignError> {
    if !value.is_finite() {
        Err(invalid(field, value, "must be finite"))
    } else if !ok {
        Err(invalid(field, value, rule))
    } else {
        Ok(())
    }
}

/// The half of a hop before the bottom of the stroke.
struct Down {
    /// Apex to touchdown (s).
    t_descent: f64,
    /// Velocity at touchdown (m/s, negative).
    zd_td: f64,
    /// Touchdown to bottom (s).
    t_compression: f64,
    /// Height at the bottom (m).
    z_bottom: f64,
    /// Damper dissipation in compression (J).
    loss: f64,
}

/// One vertical hop from an apex at rest, phase by phase, in closed form.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Hop {
    /// Starting apex height `h` (m).
    pub h: f64,
    /// Ascending thrust `F_hi` (N).
    pub f_hi: f64,
    /// Descent: apex to touchdown (s).
    pub t_descent: f64,
    /// Compression: touchdown to the bottom of the stroke (s).
    pub t_compression: f64,
    /// Extension: bottom to liftoff (s).
    pub t_extension: f64,
    /// Ascent: liftoff to the next apex (s).
    pub t_ascent: f64,
    /// Vertical velocity at touchdown (m/s, negative: downward).
    pub zd_td: f64,
    /// Height of the mass at the bottom of the stroke (m).
    pub z_bottom: f64,
    /// Largest compression `l0 − z_bottom` (m).
    pub max_compression: f64,
    /// Height of the mass at liftoff (m).
    pub z_lo: f64,
    /// Vertical velocity at liftoff (m/s, positive: upward).
    pub zd_lo: f64,
    /// Compression left in the massless leg at liftoff `l0 − z_lo` (m).
    pub s_lo: f64,
    /// The next apex height `h'` (m).
    pub apex: f64,
    /// Work of the thrust over the hop, `F_hi (h' − z_b) − F_lo (h − z_b)` (J).
    pub thrust_work: f64,
    /// Energy dissipated by the damper `∫ d zd² dt` (J), from the
    /// oscillator's energy `½ m y'² + ½ k y²` at the ends of each stance
    /// part (it decays at exactly the rate `d y'²`).
    pub damper_loss: f64,
    /// Spring energy that leaves with the massless leg, `½ k s_lo²` (J).
    pub spring_loss: f64,
}

impl Hop {
    /// Total stance time (s).
    pub fn t_stance(&self) -> f64 {
        self.t_compression + self.t_extension
    }

    /// Apex to apex (s).
    pub fn period(&self) -> f64 {
        self.t_descent + self.t_stance() + self.t_ascent
    }
}

/// The thrust a periodic hop needs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ThrustNeed {
    /// The smallest ascending thrust `F_hi` that sustains the apex (N).
    pub f_hi: f64,
    /// Its thrust-to-weight ratio `F_hi/(m g)` (-).
    pub twr: f64,
}

/// How close to `h` the apex of a periodic hop must come (m): the root in
/// `F_hi` is refined to machine precision, which leaves the apex within
/// about 1e-13 m; anything looser means the apex jumps (see
/// [`DesignError::NoPeriodicThrust`]).
pub const APEX_TOL: f64 = 1e-9;

impl VerticalHop {
    /// The vertical hopper of `params` (`m`, `g`, `k`, `d`, `l0`) with the
    /// descending thrust of docs/model.md §10, `F_lo = 0`.
    pub fn from_params(params: &Params) -> VerticalHop {
        VerticalHop {
            m: params.m,
            g: params.g,
            k: params.k,
            d: params.d,
            l0: params.l0,
            f_lo: 0.0,
        }
    }

    /// Weight `m g` (N).
    pub fn weight(&self) -> f64 {
        self.m * self.g
    }

    /// Checks every field against the rule in its documentation.
    pub fn validate(&self) -> Result<(), DesignError> {
        check("m", self.m, self.m > 0.0, "the mass must be > 0 kg")?;
        check("g", self.g, self.g > 0.0, "gravity must be > 0 m/s²")?;
        check("k", self.k, self.k > 0.0, "the stiffness must be > 0 N/m")?;
        check("d", self.d, self.d >= 0.0, "the damping must be ≥ 0 N·s/m")?;
        check("l0", self.l0, self.l0 > 0.0, "the leg length must be > 0 m")?;
        let weight = self.weight();
        check(
            "f_lo",
            self.f_lo,
            self.f_lo >= 0.0 && self.f_lo < weight,
            &format!(
                "the descending thrust must be in [0, m g) = [0, {}) N, or the mass \
                 does not come down",
                Sig(weight)
            ),
        )
    }

    fn check_apex(&self, h: f64) -> Result<(), DesignError> {
        // The closed forms square the touchdown speed and multiply energies:
        // a height whose energy m g h (or whose squared energy) overflows
        // has no finite answer.
        let energy = self.m * self.g * h;
        check(
            "height",
            h,
            (energy * energy).is_finite(),
            "is so high that its energy m g h overflows: give a physical apex height",
        )?;
        if h <= self.l0 {
            return Err(DesignError::ApexBelowTouchdown { h, l0: self.l0 });
        }
        Ok(())
    }

    fn oscillator(&self) -> Oscillator {
        Oscillator::new(self.d / (2.0 * self.m), self.k / self.m)
    }

    /// Stance under constant thrust `f`: equilibrium height `z_eq` (m).
    fn z_eq(&self, f: f64) -> f64 {
        self.l0 + (f - self.weight()) / self.k
    }

    /// Descent and compression, which do not depend on `F_hi`.
    fn down(&self, h: f64) -> Result<Down, DesignError> {
        let a_lo = self.g - self.f_lo / self.m;
        let drop = h - self.l0;
        let zd_td = -(2.0 * a_lo * drop).sqrt();
        let t_descent = (2.0 * drop / a_lo).sqrt();
        let osc = self.oscillator();
        let z_eq = self.z_eq(self.f_lo);
        let y0 = self.l0 - z_eq;
        // The bottom: zd rises through 0, i.e. −zd falls through 0.
        let t_c = osc
            .transient(y0, zd_td, 0.0, 0.0, -1.0)
            .first_fall()?
            .ok_or(DesignError::NoBottom {
                d: self.d,
                z_rest: z_eq,
            })?;
        let (y_b, v_b) = osc.state(y0, zd_td, t_c);
        let z_bottom = z_eq + y_b;
        if z_bottom <= 0.0 {
            return Err(DesignError::MassReachesGround {
                z_bottom,
                compression: self.l0 - z_bottom,
            });
        }
        let energy = |y: f64, v: f64| 0.5 * self.m * v * v + 0.5 * self.k * y * y;
        Ok(Down {
            t_descent,
            zd_td,
            t_compression: t_c,
            z_bottom,
            loss: energy(y0, zd_td) - energy(y_b, v_b),
        })
    }

    /// One hop from an apex at rest at height `h` (m) with ascending thrust
    /// `f_hi` (N), phase by phase.
    pub fn hop(&self, h: f64, f_hi: f64) -> Result<Hop, DesignError> {
        self.validate()?;
        self.check_apex(h)?;
        check(
            "f_hi",
            f_hi,
            f_hi >= 0.0,
            "the ascending thrust must be ≥ 0 N",
        )?;
        let weight = self.weight();
        if f_hi >= weight {
            return Err(DesignError::FliesAway {
                f_hi,
                weight: short(weight),
            });
        }
        self.up(h, f_hi, &self.down(h)?)
    }

    /// Extension and ascent with `F_hi` after `down`.
    fn up(&self, h: f64, f_hi: f64, down: &Down) -> Result<Hop, DesignError> {
        let z_bottom = down.z_bottom;
        let osc = self.oscillator();
        let z_eq = self.z_eq(f_hi);
        let y0 = z_bottom - z_eq;
        // Leg force F_s = k (l0 − z) − d zd = (m g − F_hi) − k y − d y'.
        let force = osc.transient(y0, 0.0, self.weight() - f_hi, -self.k, -self.d);
        let no_liftoff = || DesignError::NoLiftoff {
            f_hi,
            min_force: force.infimum(),
        };
        let t_extension = force.first_fall()?.ok_or_else(no_liftoff)?;
        let (y_lo, zd_lo) = osc.state(y0, 0.0, t_extension);
        if zd_lo <= 0.0 {
            return Err(no_liftoff());
        }
        let z_lo = z_eq + y_lo;
        let a_hi = self.g - f_hi / self.m;
        let t_ascent = zd_lo / a_hi;
        let apex = z_lo + zd_lo * zd_lo / (2.0 * a_hi);
        let energy = |y: f64, v: f64| 0.5 * self.m * v * v + 0.5 * self.k * y * y;
        let loss_up = energy(y0, 0.0) - energy(y_lo, zd_lo);
        let s_lo = self.l0 - z_lo;
        Ok(Hop {
            h,
            f_hi,
            t_descent: down.t_descent,
            t_compression: down.t_compression,
            t_extension,
            t_ascent,
            zd_td: down.zd_td,
            z_bottom,
            max_compression: self.l0 - z_bottom,
            z_lo,
            zd_lo,
            s_lo,
            apex,
            thrust_work: f_hi * (apex - z_bottom) - self.f_lo * (h - z_bottom),
            damper_loss: down.loss + loss_up,
            spring_loss: 0.5 * self.k * s_lo * s_lo,
        })
    }

    /// The apex after one hop from `h` (m) with ascending thrust `f_hi` (N).
    pub fn apex_after(&self, h: f64, f_hi: f64) -> Result<f64, DesignError> {
        self.hop(h, f_hi).map(|hop| hop.apex)
    }

    /// The smallest ascending thrust `F_hi` whose hop from an apex at `h`
    /// (m) returns to `h`: the root of `h'(F_hi) − h` on `[F_lo, m g)`.
    ///
    /// `h'` rises with `F_hi`; at `F_hi = F_lo` the hop loses energy to the
    /// damper and the leg (`h' ≤ h`, with equality when `d = 0`, when
    /// `F_lo` itself is the answer), and `h' → ∞` as `F_hi → m g`. The
    /// bracket is found by halving the gap to `m g`, then refined by
    /// [`brent`] to machine precision. A thrust at which the mass does not
    /// lift off counts as too little.
    pub fn thrust_for_apex(&self, h: f64) -> Result<ThrustNeed, DesignError> {
        self.validate()?;
        self.check_apex(h)?;
        let weight = self.weight();
        let down = self.down(h)?;
        // The residual h' − h; no liftoff is "too little", marked by a
        // negative value of the size of the drop.
        let below = -(h - self.l0);
        let residual = |f_hi: f64| -> Result<f64, DesignError> {
            match self.up(h, f_hi, &down) {
                Ok(hop) => Ok(hop.apex - h),
                Err(DesignError::NoLiftoff { .. }) => Ok(below),
                Err(e) => Err(e),
            }
        };
        let need = |f_hi: f64| ThrustNeed {
            f_hi,
            twr: f_hi / weight,
        };
        let r_lo = residual(self.f_lo)?;
        if r_lo >= -APEX_TOL * 1e-3 {
            // Nothing is lost (d = 0): the descending thrust suffices.
            return Ok(need(self.f_lo));
        }
        let (mut lo, mut f_lo_val) = (self.f_lo, r_lo);
        let gap = weight - self.f_lo;
        let mut bracket = None;
        for j in 1..=60 {
            let f = weight - gap * 0.5f64.powi(j);
            if f >= weight {
                break;
            }
            let r = residual(f)?;
            if r >= 0.0 {
                bracket = Some((lo, f, f_lo_val, r));
                break;
            }
            (lo, f_lo_val) = (f, r);
        }
        let Some((a, b, fa, fb)) = bracket else {
            let why = match self.hop(h, lo) {
                Err(e) => e.to_string(),
                Ok(hop) => format!(
                    "at F_hi = {} N the apex is still only {} m",
                    Sig(lo),
                    Sig(hop.apex)
                ),
            };
            return Err(DesignError::Unsustainable {
                h,
                weight: short(weight),
                why,
            });
        };
        let f_hi = brent(residual, a, b, fa, fb, 0.0)?;
        let f_hi = if f_hi < self.f_lo { self.f_lo } else { f_hi };
        let r = residual(f_hi)?;
        if r.abs() > APEX_TOL {
            // The root is a jump at the liftoff threshold: report the
            // apex just above it.
            let above = [f_hi, f_hi * (1.0 + 4.0 * f64::EPSILON)]
                .iter()
                .find_map(|&f| self.hop(h, f).ok())
                .map_or(f64::NAN, |hop| hop.apex);
            return Err(DesignError::NoPeriodicThrust {
                h,
                f_hi,
                apex: above,
            });
        }
        Ok(need(f_hi))
    }
}
