//! Which embedded Runge–Kutta pair the integrator steps with.

use std::fmt;
use std::str::FromStr;

/// The embedded Runge–Kutta pair of an [`Integrator`](super::Integrator).
///
/// All three share the event location, the breakpoints, the guards and the
/// PI step control; they differ in their tableau, their error estimate and
/// their dense output (each pair's own interpolant).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Method {
    /// Dormand–Prince 5(4), seven stages with FSAL (six evaluations per
    /// step), fourth-order dense output. The design's RK45; the default.
    #[default]
    Dp5,
    /// Dormand–Prince 8(5,3) of Hairer, Nørsett & Wanner (their DOP853):
    /// twelve evaluations per step, seventh-order dense output at three
    /// more.
    Dop853,
    /// Verner's efficient 6(5) pair (Verner 2010), nine stages with FSAL
    /// (eight evaluations per step), sixth-order dense output at three
    /// more.
    Vern65,
}

impl Method {
    /// Every method, in the order the CLI lists them.
    pub const ALL: [Method; 3] = [Method::Dp5, Method::Dop853, Method::Vern65];

    /// The default `(rtol, atol)` of this pair: for `dp5` the design's
    /// `(1e-10, 1e-12)`; for the others the tolerances at which the PogoX
    /// map is at least as accurate as with `dp5` at its defaults (measured
    /// against the same map at `rtol = 1e-13`: README, "Speed").
    pub const fn default_tolerances(self) -> (f64, f64) {
        match self {
            Method::Dp5 => (1e-10, 1e-12),
            Method::Dop853 => (2e-9, 1e-12),
            Method::Vern65 => (5e-9, 1e-12),
        }
    }

    /// The name the CLI, the parameter files and the JSON use.
    pub fn name(self) -> &'static str {
        match self {
            Method::Dp5 => "dp5",
            Method::Dop853 => "dop853",
            Method::Vern65 => "vern65",
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A name that is not one of [`Method::ALL`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown integration method {0:?}: use dp5, dop853 or vern65")]
pub struct UnknownMethod(pub String);

impl FromStr for Method {
    type Err = UnknownMethod;
    fn from_str(s: &str) -> Result<Method, UnknownMethod> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| UnknownMethod(s.to_owned()))
    }
}

impl serde::Serialize for Method {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> serde::Deserialize<'de> for Method {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Method, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for m in Method::ALL {
            assert_eq!(m.name().parse::<Method>(), Ok(m));
        }
        assert!("rk45".parse::<Method>().is_err());
    }
}
