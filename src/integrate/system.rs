//! What the integrator integrates: the state type, the [`System`] trait
//! (right-hand side, guards, breakpoints) and the [`Observer`] of accepted
//! steps.

use super::dense::Step;
use super::events::EventSpec;
use nalgebra::SVector;

/// The state of an `N`-dimensional system.
pub type State<const N: usize> = SVector<f64, N>;

/// Most guards one system may have.
pub const MAX_EVENTS: usize = 8;

/// A smooth system with guards, integrated by [`Integrator`](super::Integrator).
pub trait System<const N: usize> {
    /// `dy = f(t, y)`, written in place.
    fn rhs(&self, t: f64, y: &State<N>, dy: &mut State<N>);

    /// The guards this system watches (at most [`MAX_EVENTS`]).
    fn events(&self) -> &[EventSpec] {
        &[]
    }

    /// The values of all guards at `(t, y)`, written to `g[..events().len()]`;
    /// an event fires where its guard crosses zero in the direction of its
    /// [`EventSpec`].
    fn guards(&self, _t: f64, _y: &State<N>, _g: &mut [f64; MAX_EVENTS]) {}

    /// [`System::rhs`] and [`System::guards`] at one point: the slope at the
    /// end of a step, where the event search needs the guards too. A system
    /// whose guards share work with its right-hand side (a leg angle's
    /// sine and cosine, a thrust, a leg length) does it once; the results
    /// must be those of the two calls.
    #[inline]
    fn rhs_and_guards(&self, t: f64, y: &State<N>, dy: &mut State<N>, g: &mut [f64; MAX_EVENTS]) {
        self.rhs(t, y, dy);
        self.guards(t, y, g);
    }

    /// A bound on `|g''|` of guard `index` over `[ta, tb]`, for the search of
    /// crossings hidden inside a step; by default the event's fixed
    /// [`EventSpec::curvature`]. A system whose guard is curved only part of
    /// the time (a swing that ends) can give a sharper bound.
    fn curvature(&self, index: usize, _ta: f64, _tb: f64) -> f64 {
        self.events()[index].curvature
    }

    /// A bound on `|g''|` of guard `index` over a whole accepted step from
    /// `(t0, y0)` to `(t1, y1)`, for a guard whose curvature depends on the
    /// state; the search uses the smaller of this and
    /// [`System::curvature`]. By default `∞` (no further bound).
    fn curvature_over(
        &self,
        _index: usize,
        _t0: f64,
        _y0: &State<N>,
        _t1: f64,
        _y1: &State<N>,
    ) -> f64 {
        f64::INFINITY
    }
}

/// Receives every accepted step and every non-terminal event.
pub trait Observer<const N: usize> {
    /// Called once per accepted step.
    fn step(&mut self, _step: &Step<'_, N>) {}
    /// Called when non-terminal event `index` fires at `(t, y)`.
    fn event(&mut self, _index: usize, _t: f64, _y: &State<N>) {}
}

/// The observer that ignores everything.
impl<const N: usize> Observer<N> for () {}

/// Asserts that [`System::rhs_and_guards`] of `sys` at `(t, y)` gives
/// exactly the values of [`System::rhs`] and [`System::guards`], bit for
/// bit (for the systems that share work between them).
#[cfg(test)]
#[track_caller]
pub(crate) fn assert_rhs_and_guards_are_the_two_calls<const N: usize, S: System<N>>(
    sys: &S,
    t: f64,
    y: &State<N>,
) {
    let (mut dy, mut dy2) = (State::<N>::zeros(), State::<N>::zeros());
    let (mut g, mut g2) = ([0.0; MAX_EVENTS], [0.0; MAX_EVENTS]);
    sys.rhs(t, y, &mut dy);
    sys.guards(t, y, &mut g);
    sys.rhs_and_guards(t, y, &mut dy2, &mut g2);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(
        bits(dy.as_slice()),
        bits(dy2.as_slice()),
        "slope at t = {t}"
    );
    assert_eq!(bits(&g), bits(&g2), "guards at t = {t}");
}
