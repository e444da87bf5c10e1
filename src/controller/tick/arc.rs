//! The arc estimator's part of the tick ([`Estimator::Arc`], docs/model.md
//! §8): the apex decision taken again on the descent's samples, the
//! touchdown's state predicted from the flight fit behind the fit's own
//! noise gate, and the swing fed forward through the modelled attitude lag.

use super::super::estimate::Estimator;
use super::super::flight::Stance;
use super::super::interface::{Measurement, Target};
use super::super::Lookup;
use super::{foot_direction, Controller, BIAS_WINDOW};

/// What an apex decision was taken from, so that the descent can take it
/// again on the fit's later samples ([`Estimator::Arc`]).
#[derive(Clone, Copy, Debug)]
pub(super) struct Redo {
    /// The decision tick (s).
    t: f64,
    /// The target then.
    target: Target,
    /// The angle the descent swing starts from (rad).
    from: [f64; 2],
    /// The per-plane state the decision updates, as before it.
    predicted: [Option<[f64; 5]>; 2],
    errors: [[f64; BIAS_WINDOW]; 2],
    fallback: [Option<Lookup>; 2],
}

impl Controller<'_> {
    /// The touchdown prediction's gate, in standard deviations of the
    /// fit's own noise estimate ([`crate::controller::ArcFit::noise_variance`]).
    pub const GATE: f64 = 5.0;

    /// At the apex tick `t` (s), with [`Estimator::Arc`]: marks the fit
    /// and keeps what the decision is taken from, for
    /// [`Controller::refine_descent`].
    pub(super) fn record_decision(&mut self, t: f64, target: Target) {
        self.redo = match self.estimator {
            Estimator::Arc { .. } => {
                self.fit.mark();
                Some(Redo {
                    t,
                    target,
                    from: self.desired,
                    predicted: self.predicted,
                    errors: self.errors,
                    fallback: self.fallback,
                })
            }
            Estimator::None => None,
        };
    }

    /// With [`Estimator::Arc`], at the first contact tick `t` (s): the
    /// state the mass is in now by the flight fit and the model — the
    /// fitted state at the last flight tick, carried by the held thrust to
    /// where the rest-length foot met the last foothold's level, then by
    /// the SLIP's stance (docs/model.md §3) on that foot to `t`. `None`
    /// (the measurement is used) without a fit or when the foot did not
    /// meet that level within the tick (the ground changed).
    pub(super) fn predict_contact(&self, t: f64, m: &Measurement) -> Option<([f64; 3], [f64; 3])> {
        let (t_f, s) = self.fit.latest()?;
        let var = self.fit.noise_variance()?;
        let span = t - t_f;
        let c = &self.config;
        let sigma = self
            .held
            .touchdown(s.position, s.velocity, span, c.l0, self.z_g)?;
        let (p, v) = self.held.propagate(s.position, s.velocity, sigma);
        let n = foot_direction(self.held.leg_at(sigma));
        // The foot where the leg's line meets the level (the plant's rule).
        let depth = p[2] - self.z_g;
        let l = if n[2] < 0.0 {
            (depth / -n[2]).min(c.l0)
        } else {
            c.l0
        };
        let stance = Stance {
            m: c.m,
            g: c.g,
            k: c.k,
            d: c.d,
            l0: c.l0,
            thrust: self.last.thrust,
            foot: [p[0] + l * n[0], p[1] + l * n[1], self.z_g],
        };
        let out = stance.propagate(p, v, span - sigma);
        // The gate: a measurement more than GATE fitted standard deviations
        // from the prediction (in any component: position, or velocity
        // scaled by sqrt(w) = σ_p/σ_v) says the flight was not the known
        // motion (a push) — the measurement is used.
        let finite = out.0.iter().chain(&out.1).all(|x| x.is_finite());
        (finite && self.within_gate(out, m, var)).then_some(out)
    }

    /// Whether the flight measurement `m` at `t` (s) is within the gate of
    /// the fit's prediction (the latest fitted state carried on by the held
    /// thrust); true when the fit cannot tell (too few samples, a
    /// non-finite sample).
    pub(super) fn fits_the_arc(&self, t: f64, m: &Measurement) -> bool {
        let (Some((t_f, s)), Some(var)) = (self.fit.latest(), self.fit.noise_variance()) else {
            return true;
        };
        let finite = m.position.iter().chain(&m.velocity).all(|x| x.is_finite());
        let predicted = self.held.propagate(s.position, s.velocity, t - t_f);
        !finite || self.within_gate(predicted, m, var)
    }

    /// Whether `m` is within [`Controller::GATE`] standard deviations of the
    /// predicted state `(p, v)` in every component, the position noise's
    /// variance being `var` (m²) and the velocity's `var/w`.
    pub(super) fn within_gate(
        &self,
        (p, v): ([f64; 3], [f64; 3]),
        m: &Measurement,
        var: f64,
    ) -> bool {
        let w = self.fit.weight();
        let bound = Self::GATE * Self::GATE * var;
        let off = p.iter().zip(&m.position).map(|(a, b)| (a - b) * (a - b));
        let off_v = v
            .iter()
            .zip(&m.velocity)
            .map(|(a, b)| w * (a - b) * (a - b));
        off.chain(off_v).all(|e| e <= bound)
    }

    /// A descent tick with [`Estimator::Arc`]: the apex decision again,
    /// on the state at the decision tick as the fit, with the descent's
    /// samples too, now has it (without noise the same decision up to
    /// rounding); its estimated apex time is kept. Stops for the hop once a
    /// sample leaves the fit's gate (a disturbance the fit does not know).
    pub(super) fn refine_descent(&mut self) {
        let (Some(redo), Some(s), Some(first)) =
            (self.redo, self.fit.at_mark(), self.apex.map(|a| a.t))
        else {
            return;
        };
        self.predicted = redo.predicted;
        self.errors = redo.errors;
        self.fallback = redo.fallback;
        let m = Measurement {
            position: s.position,
            velocity: s.velocity,
            contact: false,
            target: redo.target,
        };
        self.decide(redo.t, &m, redo.from);
        if let Some(a) = self.apex.as_mut() {
            a.t = first;
        }
    }

    /// The command that makes the modelled leg reach the swing's angle
    /// at the next tick: from `θ(t+dt) = θc + (θ(t) − θc) ρ`, `ρ =
    /// e^{−dt/τ}`, `θc = (θ_des(t + dt) − ρ θ(t))/(1 − ρ)`, within
    /// `±π/4`; `desired` itself without a lag model.
    pub(super) fn feed_forward(&self, t: f64, desired: [f64; 2]) -> [f64; 2] {
        if self.lag <= 0.0 {
            return desired;
        }
        let rho = libm::exp(-self.dt / self.lag);
        let next = [
            self.swing[0].angle(t + self.dt),
            self.swing[1].angle(t + self.dt),
        ];
        let limit = core::f64::consts::FRAC_PI_4;
        let mut out = desired;
        for ((c, &goal), &now) in out.iter_mut().zip(&next).zip(&self.realized) {
            let cmd = (goal - rho * now) / (1.0 - rho);
            *c = if cmd.is_finite() {
                cmd.clamp(-limit, limit)
            } else {
                goal
            };
        }
        out
    }
}
