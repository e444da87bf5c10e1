//! The parameter a branch is continued in: a key of the parameter table
//! (docs/model.md §2), the request's `h_d` or `v_d`, or the canonical
//! SLIP's angle of attack `attack_deg`.

use crate::params::{ParamError, Params, KEYS};
use crate::ErrorClass;

/// Whether `key` is the rigid plant's (its description says so), which the
/// SLIP's map does not read.
fn rigid(key: &str) -> bool {
    crate::params::ParamInfo::lookup(key).is_some_and(|i| i.description.starts_with("rigid plant"))
}

/// A parameter to continue in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ContinuationParam {
    /// A real-valued key of the parameter table (set through
    /// [`Params::set_value`], validated at every value).
    Key(&'static str),
    /// The desired apex height `h_d` (m).
    HeightD,
    /// The desired apex forward velocity `v_d` (m/s).
    VelD,
    /// The canonical SLIP's angle of attack from the ground (deg).
    AttackDeg,
}

/// Why a name is not a parameter to continue in.
#[derive(Debug, thiserror::Error)]
pub enum ParamKeyError {
    /// Not a key, nor `h_d`, `v_d`, `attack_deg`.
    #[error(
        "unknown parameter `{name}` to continue in; valid are h_d, v_d and the real-valued keys \
         {}",
        numeric_keys().join(", ")
    )]
    Unknown {
        /// The name given.
        name: String,
    },
    /// A key whose value is not a real number (`swing`, `bezier`, …).
    #[error(
        "parameter `{key}` is not a real number ({expected}): a branch needs a real-valued \
         parameter, e.g. k, d, f_max, gamma, m, h_d or v_d"
    )]
    NotReal {
        /// The key.
        key: &'static str,
        /// What it takes.
        expected: &'static str,
    },
    /// A rigid-plant key: the SLIP's orbit does not depend on it.
    #[error("parameter `{key}` is the rigid plant's; the SLIP's orbit does not depend on it")]
    Rigid {
        /// The key.
        key: &'static str,
    },
    /// `attack_deg` belongs to the canonical model, the keys to the SLIP.
    #[error("{what}")]
    WrongModel {
        /// Which way round.
        what: &'static str,
    },
    /// A value of the range breaks the parameter's rule.
    #[error("at {value}: {source}")]
    Value {
        /// The value.
        value: f64,
        /// The rule broken.
        #[source]
        source: ParamError,
    },
}

/// Every one of these is input.
impl ErrorClass for ParamKeyError {
    fn is_input(&self) -> bool {
        true
    }
}

/// The real-valued keys of the SLIP.
fn numeric_keys() -> Vec<&'static str> {
    let mut p = Params::pogox();
    KEYS.iter()
        .map(|i| i.key)
        .filter(|k| !rigid(k))
        .filter(|k| p.set_value(k, &toml::Value::Float(0.5)).is_ok())
        .collect()
}

impl ContinuationParam {
    /// The parameter `name` of the SLIP (`canonical = false`) or of the
    /// canonical SLIP (`canonical = true`, which takes `attack_deg` only).
    pub fn parse(name: &str, canonical: bool) -> Result<ContinuationParam, ParamKeyError> {
        let param = match name {
            "h_d" => ContinuationParam::HeightD,
            "v_d" => ContinuationParam::VelD,
            "attack_deg" => ContinuationParam::AttackDeg,
            _ => {
                let info = crate::params::ParamInfo::lookup(name).ok_or_else(|| {
                    ParamKeyError::Unknown {
                        name: name.to_owned(),
                    }
                })?;
                if rigid(info.key) {
                    return Err(ParamKeyError::Rigid { key: info.key });
                }
                let mut p = Params::pogox();
                if let Err(ParamError::BadValue { expected, .. }) =
                    p.set_value(info.key, &toml::Value::Float(0.5))
                {
                    return Err(ParamKeyError::NotReal {
                        key: info.key,
                        expected,
                    });
                }
                ContinuationParam::Key(info.key)
            }
        };
        match (canonical, param) {
            (true, ContinuationParam::AttackDeg) | (false, ContinuationParam::Key(_)) => Ok(param),
            (false, ContinuationParam::HeightD | ContinuationParam::VelD) => Ok(param),
            (true, _) => Err(ParamKeyError::WrongModel {
                what: "the canonical model (--model seyfarth2003) is continued in attack_deg, the \
                       angle of attack from the ground (deg)",
            }),
            (false, ContinuationParam::AttackDeg) => Err(ParamKeyError::WrongModel {
                what: "attack_deg is the canonical SLIP's angle of attack: add --model \
                       seyfarth2003",
            }),
        }
    }

    /// The name as given on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ContinuationParam::Key(k) => k,
            ContinuationParam::HeightD => "h_d",
            ContinuationParam::VelD => "v_d",
            ContinuationParam::AttackDeg => "attack_deg",
        }
    }

    /// `params` with a key set to `value` and validated; unchanged for
    /// `h_d`, `v_d` and `attack_deg`.
    pub fn apply(self, params: &Params, value: f64) -> Result<Params, ParamKeyError> {
        let mut p = *params;
        if let ContinuationParam::Key(key) = self {
            let wrap = |source| ParamKeyError::Value { value, source };
            p.set_value(key, &toml::Value::Float(value)).map_err(wrap)?;
            p.validate().map_err(wrap)?;
        }
        Ok(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_resolve_and_bad_ones_are_refused() {
        assert_eq!(
            ContinuationParam::parse("k", false).unwrap(),
            ContinuationParam::Key("k")
        );
        assert!(matches!(
            ContinuationParam::parse("swing", false),
            Err(ParamKeyError::NotReal { key: "swing", .. })
        ));
        assert!(matches!(
            ContinuationParam::parse("kk", false),
            Err(ParamKeyError::Unknown { .. })
        ));
        let keys = numeric_keys();
        assert!(keys.contains(&"f_max") && !keys.contains(&"bezier"));
        let p = ContinuationParam::Key("k")
            .apply(&Params::pogox(), 6000.0)
            .unwrap();
        assert_eq!(p.k, 6000.0);
        assert!(ContinuationParam::Key("k")
            .apply(&Params::pogox(), -1.0)
            .is_err());
    }
}
