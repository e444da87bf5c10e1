//! PI step-size control (Gustafsson 1991; Hairer, Nørsett & Wanner,
//! *Solving ODEs I*, §IV.2, as in their DOPRI5 and DOP853).
//!
//! ```text
//! h_new = h · clamp( safe · err^(−α) · err_old^β ,  fac_min, fac_max ),   α = 1/q − 0.75 β
//! ```
//!
//! with `q` the exponent of the pair's error estimate (5 for DOPRI5, 8 for
//! DOP853) and `safe` 0.9 unless the pair says otherwise. After a rejection the next step may not grow.

/// The constants of the PI controller of one pair.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ControlSettings {
    alpha: f64,
    beta: f64,
    fac_min: f64,
    fac_max: f64,
    safe: f64,
}

impl ControlSettings {
    /// `α = 1/q − 0.75 β`, steps changing by a factor in `[fac_min, fac_max]`.
    pub(crate) const fn pi(q: u32, beta: f64, fac_min: f64, fac_max: f64) -> ControlSettings {
        ControlSettings {
            alpha: 1.0 / q as f64 - 0.75 * beta,
            beta,
            fac_min,
            fac_max,
            safe: 0.9,
        }
    }

    /// The same with safety factor `safe` instead of Hairer's 0.9.
    pub(crate) const fn with_safety(self, safe: f64) -> ControlSettings {
        ControlSettings { safe, ..self }
    }
}

/// The state of the PI controller between steps.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PiControl {
    alpha: f64,
    beta: f64,
    safe: f64,
    fac_min: f64,
    fac_max: f64,
    /// `ln err_old`, the previous accepted error (at least 1e-4).
    ln_err_old: f64,
    rejected: bool,
}

impl PiControl {
    /// A controller with the given settings.
    pub(crate) fn new(s: ControlSettings) -> PiControl {
        PiControl {
            alpha: s.alpha,
            beta: s.beta,
            safe: s.safe,
            fac_min: s.fac_min,
            fac_max: s.fac_max,
            ln_err_old: 1e-4f64.ln(),
            rejected: false,
        }
    }

    /// The next step after a step of size `h` with scaled error `err`
    /// (accepted when `err ≤ 1`, which the caller decides).
    pub(crate) fn next(&mut self, h: f64, err: f64) -> f64 {
        let ln_err = err.max(1e-16).ln();
        if err <= 1.0 {
            let mut fac = self.safe * (self.beta * self.ln_err_old - self.alpha * ln_err).exp();
            fac = fac.clamp(self.fac_min, self.fac_max);
            if self.rejected {
                fac = fac.min(1.0);
            }
            self.ln_err_old = ln_err.max(1e-4f64.ln());
            self.rejected = false;
            h * fac
        } else {
            self.rejected = true;
            let fac = (self.safe * (-self.alpha * ln_err).exp()).max(self.fac_min);
            h * fac
        }
    }

    /// Notes a step rejected for another reason (a non-finite error).
    pub(crate) fn reject(&mut self) {
        self.rejected = true;
    }
}
