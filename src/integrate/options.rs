//! The integrator's tolerances and limits.

use super::method::Method;

/// Tolerances and limits of the integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// The embedded pair (Dormand–Prince 5(4) by default).
    pub method: Method,
    /// Relative tolerance of the local error (-).
    pub rtol: f64,
    /// Absolute tolerance of the local error (state units).
    pub atol: f64,
    /// Smallest step before the integration is declared failed (s).
    pub h_min: f64,
    /// Width of the bracket an event time is refined to (s).
    pub event_tol: f64,
    /// Whether steps are bisected in search of crossings hidden between
    /// samples, for guards with a curvature bound (see
    /// [`EventSpec::curvature`](super::EventSpec::curvature)). On by default; off only to show what it
    /// finds.
    pub hidden_crossings: bool,
    /// Most accepted steps in one call of [`Integrator::solve`](super::Integrator::solve).
    pub max_steps: usize,
    /// How many leading state components enter the error norm. Trailing
    /// components that feed nothing back (quadratures such as a work
    /// integral) may be left out of step control, as CVODES does for
    /// quadratures with `errconQ = false`: they are then integrated with the
    /// steps the rest of the state needs.
    pub error_components: usize,
}

impl Options {
    /// Defaults with the given tolerances: Dormand–Prince 5(4),
    /// `h_min = 1e-14` s (docs/model.md §3), `event_tol = 1e-12` s, hidden
    /// crossings searched, 10⁶ steps.
    pub fn new(rtol: f64, atol: f64) -> Options {
        Options {
            method: Method::Dp5,
            rtol,
            atol,
            h_min: 1e-14,
            event_tol: 1e-12,
            hidden_crossings: true,
            max_steps: 1_000_000,
            error_components: usize::MAX,
        }
    }
}
