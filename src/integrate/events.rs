//! Guards: crossing directions and the bracketing root finder.

/// Which sign change of a guard fires its event.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// From negative to zero or positive.
    Rising,
    /// From positive to zero or negative.
    Falling,
    /// Either way.
    Either,
    /// From zero or positive to negative: the guard `g ≥ 0` of a region the
    /// system must not leave, which fires even when the integration starts
    /// on the region's boundary (a thrust branch entered at its bound).
    Leaving,
}

impl Direction {
    /// Whether the guard going from `a` to `b` crosses in this direction.
    /// A guard that starts at exactly zero has not crossed yet.
    #[inline]
    pub fn crosses(self, a: f64, b: f64) -> bool {
        match self {
            Direction::Rising => a < 0.0 && b >= 0.0,
            Direction::Falling => a > 0.0 && b <= 0.0,
            Direction::Either => (a < 0.0 && b >= 0.0) || (a > 0.0 && b <= 0.0),
            Direction::Leaving => a >= 0.0 && b < 0.0,
        }
    }
}

/// One guard of a [`System`](super::System).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventSpec {
    /// The crossing that fires the event.
    pub direction: Direction,
    /// Whether the integration stops there.
    pub terminal: bool,
    /// A finite bound `κ` on `|g''|` over the integration (guard units/s²),
    /// for guards that can dip through zero and back within one step. A
    /// guard lies above the chord between two samples `w` apart less
    /// `κ w²/8`; while that leaves room for a hidden crossing the step is
    /// bisected. `0` means "check at step ends only".
    pub curvature: f64,
}

impl EventSpec {
    /// A terminal event.
    pub const fn terminal(direction: Direction) -> EventSpec {
        EventSpec {
            direction,
            terminal: true,
            curvature: 0.0,
        }
    }

    /// A non-terminal event (recorded, integration goes on).
    pub const fn recorded(direction: Direction) -> EventSpec {
        EventSpec {
            direction,
            terminal: false,
            curvature: 0.0,
        }
    }

    /// The same event, sampled inside any step where a guard with
    /// `|g''| ≤ curvature` could cross zero unseen.
    pub const fn sampled(self, curvature: f64) -> EventSpec {
        EventSpec { curvature, ..self }
    }

    /// Whether a crossing in this direction could hide inside an interval
    /// of length `h` whose ends have guard values `a` and `b`, for a guard
    /// with `|g''| ≤ curvature` there. A dip below zero from positive ends
    /// and a bump above zero from negative ones each hold one crossing of
    /// either direction (down and back up, or up and back down), so every
    /// direction searches both.
    #[inline]
    pub(crate) fn may_hide(&self, curvature: f64, a: f64, b: f64, h: f64) -> bool {
        if curvature <= 0.0 {
            return false;
        }
        let sag = curvature * h * h / 8.0;
        let bump = a < 0.0 && b < 0.0 && -a.max(b) <= sag;
        match self.direction {
            // A region `g ≥ 0` is left from zero too.
            Direction::Leaving => (a >= 0.0 && b >= 0.0 && a.min(b) <= sag) || bump,
            Direction::Falling | Direction::Rising | Direction::Either => {
                (a > 0.0 && b > 0.0 && a.min(b) <= sag) || bump
            }
        }
    }
}

/// Refines a bracket `[a, b]` with `g(a) = ga`, `g(b) = gb` of opposite sign
/// (or `gb = 0`) by the Illinois variant of regula falsi (Dowell & Jarratt
/// 1971), with a bisection whenever an iteration fails to halve the bracket.
/// Returns the end of the final bracket that lies past the crossing (where
/// `g` has the sign of `gb`, or is zero), once the bracket is no wider than
/// `tol`, and the number of evaluations of `g`.
pub(crate) fn illinois(
    mut g: impl FnMut(f64) -> f64,
    mut a: f64,
    mut b: f64,
    mut ga: f64,
    mut gb: f64,
    tol: f64,
) -> (f64, usize) {
    let mut evals = 0;
    // `side` remembers which end was kept last time, for the Illinois halving.
    let mut side = 0i8;
    while b - a > tol && gb != 0.0 {
        let width = b - a;
        let mut c = (a * gb - b * ga) / (gb - ga);
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        let gc = g(c);
        evals += 1;
        if gc == 0.0 {
            return (c, evals);
        }
        if (gc > 0.0) == (gb > 0.0) {
            // Root in [a, c].
            b = c;
            gb = gc;
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            ga = gc;
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        }
        if b - a > 0.5 * width {
            // Slow progress: bisect once.
            let m = 0.5 * (a + b);
            let gm = g(m);
            evals += 1;
            if gm == 0.0 {
                return (m, evals);
            }
            if (gm > 0.0) == (gb > 0.0) {
                b = m;
                gb = gm;
            } else {
                a = m;
                ga = gm;
            }
            side = 0;
        }
        if evals > 200 {
            break;
        }
    }
    (b, evals)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn illinois_finds_cubic_root() {
        // x³ − 2 has its root at 2^(1/3).
        let want = 2f64.cbrt();
        let (r, n) = illinois(|x| 2.0 - x * x * x, 0.0, 2.0, 2.0, -6.0, 1e-12);
        assert!((r - want).abs() <= 1e-12, "{r} vs {want}");
        assert!(r >= want, "returned side must be past the crossing");
        assert!(n < 30, "{n} evaluations");
    }

    #[test]
    fn directions() {
        assert!(Direction::Falling.crosses(1.0, -1.0));
        assert!(Direction::Falling.crosses(1.0, 0.0));
        assert!(!Direction::Falling.crosses(0.0, -1.0));
        assert!(!Direction::Falling.crosses(-1.0, 1.0));
        assert!(Direction::Rising.crosses(-1.0, 0.0));
        assert!(Direction::Either.crosses(-1.0, 1.0));
        assert!(Direction::Either.crosses(1.0, -1.0));
        assert!(Direction::Leaving.crosses(0.0, -1e-300));
        assert!(Direction::Leaving.crosses(1.0, -1.0));
        assert!(!Direction::Leaving.crosses(0.0, 0.0));
        assert!(!Direction::Leaving.crosses(-1.0, -2.0));
        assert!(!Direction::Leaving.crosses(-1.0, 1.0));
    }
}
