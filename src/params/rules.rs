//! The validation rules of every parameter (docs/model.md §2).

use super::keys::{short, Field, ParamInfo, KEYS};
use super::{ParamError, Params, ATOL_MAX, ATOL_MIN, KEYS_INERTIA, RTOL_MAX, RTOL_MIN};

/// Checks `ok` for a finite `x`; a non-finite `x` is refused first.
fn rule(
    key: &'static str,
    x: f64,
    ok: bool,
    rule: impl FnOnce() -> String,
) -> Result<(), ParamError> {
    let rule = if !x.is_finite() {
        "must be finite".to_owned()
    } else if !ok {
        rule()
    } else {
        return Ok(());
    };
    Err(ParamError::Invalid {
        key,
        value: format!("{x:?}"),
        rule,
    })
}

impl Params {
    /// Checks every field against the rule in its documentation, in the order
    /// of [`KEYS`], and reports the first one broken. Non-finite values are
    /// refused everywhere.
    pub fn validate(&self) -> Result<(), ParamError> {
        KEYS.iter().try_for_each(|info| self.check(info))
    }

    fn check(&self, info: &ParamInfo) -> Result<(), ParamError> {
        let key = info.key;
        let positive = |x: f64| rule(key, x, x > 0.0, || "must be > 0".to_owned());
        let non_negative = |x: f64| rule(key, x, x >= 0.0, || "must be ≥ 0".to_owned());
        let fraction = |x: f64| {
            rule(key, x, x > 0.0 && x <= 1.0, || {
                "must be in (0, 1]".to_owned()
            })
        };
        match info.field {
            Field::M => positive(self.m),
            Field::G => positive(self.g),
            Field::K => positive(self.k),
            Field::D => non_negative(self.d),
            Field::L0 => positive(self.l0),
            Field::SMax => rule(
                key,
                self.s_max,
                self.s_max > 0.0 && self.s_max <= self.l0,
                || format!("must be in (0, l0] = (0, {:?}] m", self.l0),
            ),
            Field::FMin => {
                non_negative(self.f_min)?;
                let weight = self.m * self.g;
                let ok = self.f_min < weight && self.g_e() > 0.0;
                rule(key, self.f_min, ok, || {
                    format!(
                        "must be < m g = {:?} N so that the equivalent gravity g − f_min/m is positive",
                        short(weight)
                    )
                })
            }
            Field::FMax => rule(key, self.f_max, self.f_max >= self.f_min, || {
                format!("must be ≥ f_min = {:?} N", self.f_min)
            }),
            Field::Gamma => positive(self.gamma),
            Field::P => non_negative(self.p),
            Field::ThetaN => rule(
                key,
                self.theta_n,
                self.theta_n.abs() < core::f64::consts::FRAC_PI_2,
                || "must be in (−π/2, π/2), i.e. |theta_n| < 90deg".to_owned(),
            ),
            Field::CUp => fraction(self.c_up),
            Field::CDown => fraction(self.c_down),
            Field::Bezier => {
                let c = self.bezier.coeffs();
                let broken = if c.iter().any(|x| !x.is_finite()) {
                    Some("every coefficient must be finite")
                } else if c.first() != Some(&0.0) {
                    Some("the first coefficient must be 0")
                } else if c.last() != Some(&1.0) {
                    Some("the last coefficient must be 1")
                } else {
                    None
                };
                match broken {
                    None => Ok(()),
                    Some(rule) => Err(ParamError::Invalid {
                        key,
                        value: format!("{c:?}"),
                        rule: rule.to_owned(),
                    }),
                }
            }
            Field::Swing | Field::Method => Ok(()),
            Field::Rtol => rule(
                key,
                self.rtol,
                (RTOL_MIN..=RTOL_MAX).contains(&self.rtol),
                || {
                    format!(
                        "must be in [{RTOL_MIN:e}, {RTOL_MAX:e}]: tighter is below double \
                         precision, looser breaks the orbit's energy balance and the printed digits"
                    )
                },
            ),
            Field::Atol => rule(
                key,
                self.atol,
                (ATOL_MIN..=ATOL_MAX).contains(&self.atol),
                || {
                    format!(
                        "must be in [{ATOL_MIN:e}, {ATOL_MAX:e}]: smaller overflows the error \
                         weights of components near zero, larger breaks the orbit's energy balance"
                    )
                },
            ),
            // That it is below `m` is the rigid model's check (its body
            // mass), so that a SLIP of any mass keeps the preset foot.
            Field::FootMass => positive(self.foot_mass),
            Field::InertiaXx => self.check_inertia(key, 0),
            Field::InertiaYy => self.check_inertia(key, 1),
            Field::InertiaZz => self.check_inertia(key, 2),
            Field::RotorArm => positive(self.rotor_arm),
            Field::RotorMin => non_negative(self.rotor_min),
            Field::RotorMax => rule(key, self.rotor_max, self.rotor_max > self.rotor_min, || {
                format!("must be > rotor_min = {:?} N", self.rotor_min)
            }),
            Field::RotorCTau => positive(self.rotor_c_tau),
            Field::AttitudeRate => positive(self.attitude_rate),
            Field::AttitudeKp => non_negative(self.attitude_kp),
            Field::AttitudeKd => non_negative(self.attitude_kd),
            Field::AttitudeKi => non_negative(self.attitude_ki),
            Field::StanceAttitude => Ok(()),
        }
    }

    /// The principal moments `(inertia_xx, inertia_yy, inertia_zz)` (kg·m²).
    pub fn inertia(&self) -> [f64; 3] {
        [self.inertia_xx, self.inertia_yy, self.inertia_zz]
    }

    /// Moment `i` of the inertia: > 0, and, when the other two are valid,
    /// at most their sum (the triangle inequality every rigid body's
    /// principal moments obey: `I_zz = ∫(x² + y²) dm ≤ I_xx + I_yy`, equal
    /// for a flat plate). The sum may round a few ulp below an exact
    /// decimal (0.3 + 0.6 = 0.8999999999999999), so it gets that much room.
    fn check_inertia(&self, key: &'static str, i: usize) -> Result<(), ParamError> {
        let moments = self.inertia();
        let x = moments[i];
        rule(key, x, x > 0.0, || "must be > 0".to_owned())?;
        let (a, b) = match i {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        };
        let others = [moments[a], moments[b]];
        if !others.iter().all(|y| y.is_finite() && *y > 0.0) {
            // Reported at their own keys.
            return Ok(());
        }
        let sum = others[0] + others[1];
        rule(key, x, x <= sum * (1.0 + 4.0 * f64::EPSILON), || {
            format!(
                "must be ≤ {} + {} = {:?} + {:?} = {:?} kg·m²: principal moments of inertia \
                 obey the triangle inequality",
                KEYS_INERTIA[a],
                KEYS_INERTIA[b],
                others[0],
                others[1],
                short(sum)
            )
        })
    }
}
