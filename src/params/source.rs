//! Where values come from: TOML files, single `--set key=value` overrides,
//! and the TOML text written back.

use std::path::Path;

use super::keys::{bad_value, number, parse_angle, toml_float, Field, ParamInfo, KEYS};
use super::{ParamError, Params, StanceAttitude};
use crate::controller::swing::{Bezier, Swing};
use crate::integrate::Method;

impl Params {
    /// Sets one parameter from a TOML value: the single path by which files
    /// and `--set` change the struct. Float keys take TOML floats or integers;
    /// `theta_n` also takes a string for [`parse_angle`] (`"10deg"`); `bezier`
    /// takes an array of 2 to 8 numbers; `swing` takes `"bezier"` or `"hold"`;
    /// `method` takes `"dp5"`, `"dop853"` or `"vern65"` (see
    /// [`Params::with_method`] for the tolerances it changes);
    /// `stance_attitude` takes `"free"` or `"track"`. Does not validate.
    pub fn set_value(&mut self, key: &str, value: &toml::Value) -> Result<(), ParamError> {
        let info = ParamInfo::lookup(key).ok_or_else(|| ParamError::UnknownKey {
            key: key.to_owned(),
        })?;
        let key = info.key;
        match info.field {
            Field::M => self.m = number(key, value)?,
            Field::G => self.g = number(key, value)?,
            Field::K => self.k = number(key, value)?,
            Field::D => self.d = number(key, value)?,
            Field::L0 => self.l0 = number(key, value)?,
            Field::SMax => self.s_max = number(key, value)?,
            Field::FMin => self.f_min = number(key, value)?,
            Field::FMax => self.f_max = number(key, value)?,
            Field::Gamma => self.gamma = number(key, value)?,
            Field::P => self.p = number(key, value)?,
            Field::ThetaN => {
                const EXPECTED: &str = "an angle: a number in radians or a string like \"10deg\"";
                self.theta_n = match value {
                    toml::Value::String(s) => {
                        parse_angle(s).ok_or_else(|| bad_value(key, value, EXPECTED))?
                    }
                    _ => number(key, value).map_err(|_| bad_value(key, value, EXPECTED))?,
                }
            }
            Field::CUp => self.c_up = number(key, value)?,
            Field::CDown => self.c_down = number(key, value)?,
            Field::Bezier => {
                const EXPECTED: &str = "an array of 2 to 8 numbers";
                let bad = || bad_value(key, value, EXPECTED);
                let array = value.as_array().ok_or_else(bad)?;
                let coeffs = array
                    .iter()
                    .map(|x| number(key, x).map_err(|_| bad()))
                    .collect::<Result<Vec<f64>, _>>()?;
                self.bezier = Bezier::new(&coeffs).ok_or_else(bad)?;
            }
            Field::Swing => {
                self.swing = [Swing::Bezier, Swing::Hold]
                    .into_iter()
                    .find(|mode| value.as_str() == Some(mode.name()))
                    .ok_or_else(|| bad_value(key, value, "\"bezier\" or \"hold\""))?;
            }
            Field::Method => {
                let method = value
                    .as_str()
                    .and_then(|s| s.parse::<Method>().ok())
                    .ok_or_else(|| bad_value(key, value, "\"dp5\", \"dop853\" or \"vern65\""))?;
                *self = self.with_method(method);
            }
            Field::Rtol => self.rtol = number(key, value)?,
            Field::Atol => self.atol = number(key, value)?,
            Field::FootMass => self.foot_mass = number(key, value)?,
            Field::InertiaXx => self.inertia_xx = number(key, value)?,
            Field::InertiaYy => self.inertia_yy = number(key, value)?,
            Field::InertiaZz => self.inertia_zz = number(key, value)?,
            Field::RotorArm => self.rotor_arm = number(key, value)?,
            Field::RotorMin => self.rotor_min = number(key, value)?,
            Field::RotorMax => self.rotor_max = number(key, value)?,
            Field::RotorCTau => self.rotor_c_tau = number(key, value)?,
            Field::AttitudeRate => self.attitude_rate = number(key, value)?,
            Field::AttitudeKp => self.attitude_kp = number(key, value)?,
            Field::AttitudeKd => self.attitude_kd = number(key, value)?,
            Field::AttitudeKi => self.attitude_ki = number(key, value)?,
            Field::StanceAttitude => {
                self.stance_attitude = StanceAttitude::ALL
                    .into_iter()
                    .find(|mode| value.as_str() == Some(mode.name()))
                    .ok_or_else(|| bad_value(key, value, "\"free\" or \"track\""))?;
            }
        }
        Ok(())
    }

    /// Applies one `--set key=value`. The argument is split at the first `=`
    /// and both sides are trimmed; the value is read as a TOML value
    /// (`6000`, `1e-9`, `nan`, `[0, 0.2, 0.8, 1]`, `"hold"`) or, when it is
    /// not one, taken as a plain string (so `swing=hold` and `theta_n=10deg`
    /// work unquoted). Does not validate: the caller validates once, after
    /// every override.
    pub fn apply_set(&mut self, arg: &str) -> Result<(), ParamError> {
        let malformed = || ParamError::MalformedSet {
            arg: arg.to_owned(),
        };
        let (key, text) = arg.split_once('=').ok_or_else(malformed)?;
        let (key, text) = (key.trim(), text.trim());
        if key.is_empty() {
            return Err(malformed());
        }
        let value = text
            .parse::<toml::Value>()
            .unwrap_or_else(|_| toml::Value::String(text.to_owned()));
        self.set_value(key, &value)
    }

    /// Reads a parameter file's text (`path` is only used in error messages)
    /// and validates the result. The file starts from the [`Params::pogox`]
    /// preset: keys it leaves out keep their preset values, so a file may hold
    /// only the keys it changes. Unknown keys and nested tables are refused.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Params, ParamError> {
        let params = Params::load_toml_str(text, path)?;
        params.validate()?;
        Ok(params)
    }

    /// Whether `text` (as [`Params::to_toml`] writes it, e.g. in a table's
    /// sidecar) holds exactly these parameters. Only the values count, not
    /// the comments or the layout of the text.
    pub fn matches_toml(&self, text: &str) -> bool {
        Params::load_toml_str(text, Path::new("")).is_ok_and(|found| found == *self)
    }

    /// These parameters with every rigid-plant key at its preset value:
    /// what the SLIP (its map, its tables) depends on.
    pub fn slip_model(&self) -> Params {
        let preset = Params::pogox();
        Params {
            foot_mass: preset.foot_mass,
            inertia_xx: preset.inertia_xx,
            inertia_yy: preset.inertia_yy,
            inertia_zz: preset.inertia_zz,
            rotor_arm: preset.rotor_arm,
            rotor_min: preset.rotor_min,
            rotor_max: preset.rotor_max,
            rotor_c_tau: preset.rotor_c_tau,
            attitude_rate: preset.attitude_rate,
            attitude_kp: preset.attitude_kp,
            attitude_kd: preset.attitude_kd,
            attitude_ki: preset.attitude_ki,
            stance_attitude: preset.stance_attitude,
            ..*self
        }
    }

    /// Whether `text` holds the same SLIP as these parameters: as
    /// [`Params::matches_toml`], the rigid-plant keys left out.
    pub fn matches_toml_slip(&self, text: &str) -> bool {
        Params::load_toml_str(text, Path::new(""))
            .is_ok_and(|found| found.slip_model() == self.slip_model())
    }

    /// Reads and validates a parameter file; see [`Params::from_toml_str`].
    pub fn from_file(path: &Path) -> Result<Params, ParamError> {
        let params = Params::load_file(path)?;
        params.validate()?;
        Ok(params)
    }

    /// The preset, or the preset overlaid with a file, then every `--set` in
    /// order (a later one wins), then validation. Only the final set is
    /// validated, so an override may repair a value the file got wrong.
    pub fn resolve(file: Option<&Path>, sets: &[String]) -> Result<Params, ParamError> {
        let mut params = match file {
            Some(path) => Params::load_file(path)?,
            None => Params::pogox(),
        };
        for arg in sets {
            params.apply_set(arg)?;
        }
        params.validate()?;
        Ok(params)
    }

    fn load_file(path: &Path) -> Result<Params, ParamError> {
        let text = crate::io::input::read_to_string(path, crate::io::input::InputKind::Params)
            .map_err(|source| ParamError::Read {
                path: path.to_owned(),
                source,
            })?;
        Params::load_toml_str(&text, path)
    }

    fn load_toml_str(text: &str, path: &Path) -> Result<Params, ParamError> {
        let table = text.parse::<toml::Table>().map_err(|e| ParamError::Toml {
            path: path.to_owned(),
            message: e.to_string().trim_end().to_owned(),
        })?;
        let mut params = Params::pogox();
        for (key, value) in &table {
            params.set_value(key, value)?;
        }
        Ok(params)
    }

    /// The parameters as a commented TOML file, one `key = value  # unit,
    /// description` line per key in the order of [`KEYS`].
    /// [`Params::from_toml_str`] reads it back to an identical struct: floats
    /// are written in Rust's shortest round-trip form.
    pub fn to_toml(&self) -> String {
        let lines: Vec<(String, String)> = KEYS
            .iter()
            .map(|info| {
                let value = match info.field {
                    Field::M => toml_float(self.m),
                    Field::G => toml_float(self.g),
                    Field::K => toml_float(self.k),
                    Field::D => toml_float(self.d),
                    Field::L0 => toml_float(self.l0),
                    Field::SMax => toml_float(self.s_max),
                    Field::FMin => toml_float(self.f_min),
                    Field::FMax => toml_float(self.f_max),
                    Field::Gamma => toml_float(self.gamma),
                    Field::P => toml_float(self.p),
                    Field::ThetaN => toml_float(self.theta_n),
                    Field::CUp => toml_float(self.c_up),
                    Field::CDown => toml_float(self.c_down),
                    Field::Bezier => {
                        let coeffs: Vec<String> = self
                            .bezier
                            .coeffs()
                            .iter()
                            .map(|&x| toml_float(x))
                            .collect();
                        format!("[{}]", coeffs.join(", "))
                    }
                    Field::Swing => format!("\"{}\"", self.swing.name()),
                    Field::Method => format!("\"{}\"", self.method.name()),
                    Field::Rtol => toml_float(self.rtol),
                    Field::Atol => toml_float(self.atol),
                    Field::FootMass => toml_float(self.foot_mass),
                    Field::InertiaXx => toml_float(self.inertia_xx),
                    Field::InertiaYy => toml_float(self.inertia_yy),
                    Field::InertiaZz => toml_float(self.inertia_zz),
                    Field::RotorArm => toml_float(self.rotor_arm),
                    Field::RotorMin => toml_float(self.rotor_min),
                    Field::RotorMax => toml_float(self.rotor_max),
                    Field::RotorCTau => toml_float(self.rotor_c_tau),
                    Field::AttitudeRate => toml_float(self.attitude_rate),
                    Field::AttitudeKp => toml_float(self.attitude_kp),
                    Field::AttitudeKd => toml_float(self.attitude_kd),
                    Field::AttitudeKi => toml_float(self.attitude_ki),
                    Field::StanceAttitude => format!("\"{}\"", self.stance_attitude.name()),
                };
                (format!("{} = {value}", info.key), info.comment())
            })
            .collect();
        let width = lines.iter().map(|(kv, _)| kv.len()).max().unwrap_or(0);
        let mut out = String::from(
            "# slipsearch parameters (docs/model.md §2), SI units; \
             keys left out keep their pogox values\n",
        );
        for (kv, comment) in &lines {
            out.push_str(&format!("{kv:<width$}  # {comment}\n"));
        }
        out
    }
}
