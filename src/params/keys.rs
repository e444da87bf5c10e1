//! The key table (docs/model.md §2): one row per parameter, and the value
//! conversions every path into the struct shares.

use super::ParamError;

/// One row of the parameter table of docs/model.md §2.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParamInfo {
    /// The key in parameter files and in `--set key=value`.
    pub key: &'static str,
    /// SI unit, `-` for dimensionless.
    pub unit: &'static str,
    /// What the parameter is.
    pub description: &'static str,
    pub(super) field: Field,
}

impl ParamInfo {
    /// The row for `key`, if there is one.
    pub fn lookup(key: &str) -> Option<&'static ParamInfo> {
        KEYS.iter().find(|info| info.key == key)
    }

    /// `unit, description` for the TOML file, or only the description when
    /// dimensionless.
    pub(super) fn comment(&self) -> String {
        if self.unit == "-" {
            self.description.to_owned()
        } else {
            format!("{}, {}", self.unit, self.description)
        }
    }
}

/// The struct field a key names. Private: it lets every `match` over the keys
/// be exhaustive, so a key cannot be listed without being handled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Field {
    M,
    G,
    K,
    D,
    L0,
    SMax,
    FMin,
    FMax,
    Gamma,
    P,
    ThetaN,
    CUp,
    CDown,
    Bezier,
    Swing,
    Method,
    Rtol,
    Atol,
    FootMass,
    InertiaXx,
    InertiaYy,
    InertiaZz,
    RotorArm,
    RotorMin,
    RotorMax,
    RotorCTau,
    AttitudeRate,
    AttitudeKp,
    AttitudeKd,
    AttitudeKi,
    StanceAttitude,
}

const fn row(
    key: &'static str,
    unit: &'static str,
    description: &'static str,
    field: Field,
) -> ParamInfo {
    ParamInfo {
        key,
        unit,
        description,
        field,
    }
}

/// Every parameter key, in the order of the table of docs/model.md §2. Validation
/// checks the fields in this order, so the first bad key is the one reported.
pub const KEYS: &[ParamInfo] = &[
    row("m", "kg", "mass", Field::M),
    row("g", "m/s²", "gravity", Field::G),
    row("k", "N/m", "leg stiffness", Field::K),
    row("d", "N·s/m", "leg damping", Field::D),
    row("l0", "m", "leg rest length, CoM to foot", Field::L0),
    row("s_max", "m", "leg stroke limit", Field::SMax),
    row("f_min", "N", "minimum total thrust", Field::FMin),
    row("f_max", "N", "maximum total thrust", Field::FMax),
    row("gamma", "1/s", "CLF convergence rate", Field::Gamma),
    row("p", "J²·s⁻²·N⁻²", "CLF-QP smoothing weight", Field::P),
    row(
        "theta_n",
        "rad",
        "neutral leg angle at apex, from the vertical",
        Field::ThetaN,
    ),
    row("c_up", "-", "ascent swing fraction", Field::CUp),
    row("c_down", "-", "descent swing fraction", Field::CDown),
    row(
        "bezier",
        "-",
        "swing Bézier coefficients, 2 to 8, first 0, last 1",
        Field::Bezier,
    ),
    row(
        "swing",
        "-",
        "swing mode: bezier, or hold = canonical SLIP",
        Field::Swing,
    ),
    row(
        "method",
        "-",
        "integration pair: dp5 (Dormand–Prince 5(4), default), dop853 or vern65",
        Field::Method,
    ),
    row("rtol", "-", "relative integration tolerance", Field::Rtol),
    row(
        "atol",
        "state units",
        "absolute integration tolerance",
        Field::Atol,
    ),
    // The rigid-body plant only (docs/model.md §12); the SLIP ignores them.
    row(
        "foot_mass",
        "kg",
        "rigid plant: foot mass, the leg's sliding part",
        Field::FootMass,
    ),
    row(
        "inertia_xx",
        "kg·m²",
        "rigid plant: body inertia about its roll axis",
        Field::InertiaXx,
    ),
    row(
        "inertia_yy",
        "kg·m²",
        "rigid plant: body inertia about its pitch axis",
        Field::InertiaYy,
    ),
    row(
        "inertia_zz",
        "kg·m²",
        "rigid plant: body inertia about its yaw axis",
        Field::InertiaZz,
    ),
    row(
        "rotor_arm",
        "m",
        "rigid plant: arm length, centre to rotor axis",
        Field::RotorArm,
    ),
    row(
        "rotor_min",
        "N",
        "rigid plant: least thrust of one rotor",
        Field::RotorMin,
    ),
    row(
        "rotor_max",
        "N",
        "rigid plant: greatest thrust of one rotor",
        Field::RotorMax,
    ),
    row(
        "rotor_c_tau",
        "m",
        "rigid plant: rotor drag torque per newton of thrust",
        Field::RotorCTau,
    ),
    row(
        "attitude_rate",
        "Hz",
        "rigid plant: attitude-loop rate",
        Field::AttitudeRate,
    ),
    row(
        "attitude_kp",
        "1/s²",
        "rigid plant: attitude-loop proportional gain",
        Field::AttitudeKp,
    ),
    row(
        "attitude_kd",
        "1/s",
        "rigid plant: attitude-loop rate gain",
        Field::AttitudeKd,
    ),
    row(
        "attitude_ki",
        "1/s³",
        "rigid plant: attitude-loop integral gain",
        Field::AttitudeKi,
    ),
    row(
        "stance_attitude",
        "-",
        "rigid plant: rotors in stance: free = no torque, or track",
        Field::StanceAttitude,
    ),
];

/// `", "`-separated list of every key, for the unknown-key message.
pub(super) fn key_list() -> String {
    KEYS.iter()
        .map(|info| info.key)
        .collect::<Vec<_>>()
        .join(", ")
}

/// `" (description, unit)"` for error messages; the unit is left out when
/// dimensionless.
pub(super) fn describe(key: &str) -> String {
    match ParamInfo::lookup(key) {
        Some(info) if info.unit == "-" => format!(" ({})", info.description),
        Some(info) => format!(" ({}, {})", info.description, info.unit),
        None => String::new(),
    }
}

/// Parses an angle: a plain number is radians, a number followed by `deg`
/// (optionally after a space) is degrees and is converted to radians.
/// Surrounding whitespace is ignored; the number uses Rust's `f64` syntax.
///
/// ```text
/// "0.1" → 0.1    "10deg" → 10π/180    "-5.5 deg" → −5.5π/180    "abc", "deg" → None
/// ```
///
/// Non-finite results (`nan`, `inf`, `nandeg`, `1e309`) give `None`, so a
/// caller only ever receives a finite angle; range checks (such as
/// |θn| < π/2) remain the caller's.
pub fn parse_angle(s: &str) -> Option<f64> {
    let s = s.trim();
    let angle = match s.strip_suffix("deg") {
        Some(number) => number.trim_end().parse::<f64>().ok()?.to_radians(),
        None => s.parse::<f64>().ok()?,
    };
    angle.is_finite().then_some(angle)
}

/// A number for a float key; TOML integers are accepted.
pub(super) fn number(key: &'static str, value: &toml::Value) -> Result<f64, ParamError> {
    match *value {
        toml::Value::Float(x) => Ok(x),
        toml::Value::Integer(i) => Ok(i as f64),
        _ => Err(bad_value(key, value, "a number")),
    }
}

pub(super) fn bad_value(
    key: &'static str,
    value: &toml::Value,
    expected: &'static str,
) -> ParamError {
    ParamError::BadValue {
        key,
        value: value.to_string(),
        expected,
    }
}

/// An `f64` as a TOML float that reads back to the same bits: Rust's shortest
/// round-trip form (`{:?}` always has a `.` or an exponent, e.g. `15.0`,
/// `1e-10`), and TOML's spelling of the non-finite values.
pub(super) fn toml_float(x: f64) -> String {
    if x.is_nan() {
        "nan".to_owned()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.to_owned()
    } else {
        format!("{x:?}")
    }
}

/// A derived number for an error message, rounded to 12 significant digits
/// so that `2.5 · 9.81` reads `24.525` (write it with `{:?}`).
pub(crate) fn short(x: f64) -> f64 {
    format!("{x:.11e}").parse::<f64>().unwrap_or(x)
}
