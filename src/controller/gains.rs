//! The gain table as the controller reads it: borrowed node and cell arrays
//! and the bilinear look-up of `(u*, K, A, B)` (docs/model.md §8).
//!
//! The arrays can come from a [`GainTable`](crate::table::load::GainTable)
//! loaded at start-up ([`GainTable::gains`](crate::table::load::GainTable::gains))
//! or from the constants `slipsearch export --rust` writes
//! (`Gains::new(&HEIGHTS, &VELS, CONVERGED.as_flattened(), U_STAR.as_flattened(), …)`).
//! Cells are height-major: cell `(i, j)` (height `i`, velocity `j`) is at
//! index `i·nv + j`.
//!
//! Look-up, on the cell containing the query clamped to the grid:
//!
//! ```text
//! s = (h − h_i)/(h_{i+1} − h_i),  t = (v − v_j)/(v_{j+1} − v_j)
//! f = (1−s)·[(1−t) f_ij + t f_i,j+1] + s·[(1−t) f_i+1,j + t f_i+1,j+1]
//! ```
//!
//! Corners of zero weight are not read, so a query on a node or along a
//! grid line uses only the cells it lies on, and on a node the result is the
//! node's value bit for bit. Nothing here allocates or panics.

/// Why arrays do not form a gain table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GainsError {
    /// An axis has no nodes.
    EmptyAxis {
        /// `"h_d"` or `"v_d"`.
        axis: &'static str,
    },
    /// An axis node is not finite or not above the one before it.
    NotIncreasing {
        /// `"h_d"` or `"v_d"`.
        axis: &'static str,
        /// Index of the offending node.
        index: usize,
    },
    /// A cell array does not have `nh·nv` entries.
    Length {
        /// Which array.
        array: &'static str,
        /// `nh·nv`.
        expected: usize,
        /// Its length.
        found: usize,
    },
}

impl core::fmt::Display for GainsError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            GainsError::EmptyAxis { axis } => write!(f, "gain table: the {axis} axis is empty"),
            GainsError::NotIncreasing { axis, index } => write!(
                f,
                "gain table: {axis} node {index} is not finite or not above the node before it"
            ),
            GainsError::Length {
                array,
                expected,
                found,
            } => write!(
                f,
                "gain table: {array} has {found} cells, the grid has {expected}"
            ),
        }
    }
}

impl core::error::Error for GainsError {}

/// Why a look-up gave no gains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LookupError {
    /// The query is NaN or infinite.
    NotFinite {
        /// Queried height (m).
        h: f64,
        /// Queried velocity (m/s).
        v: f64,
    },
    /// A cell the interpolation needs (non-zero weight) has no orbit.
    FailedCell {
        /// Height index of the cell.
        i: usize,
        /// Velocity index of the cell.
        j: usize,
        /// Height of the cell (m).
        h_d: f64,
        /// Velocity of the cell (m/s).
        v_d: f64,
        /// The (clamped) query height (m).
        h: f64,
        /// The (clamped) query velocity (m/s).
        v: f64,
    },
    /// The interpolated gains are not finite (cell values near `f64::MAX`).
    Overflow {
        /// The (clamped) query height (m).
        h: f64,
        /// The (clamped) query velocity (m/s).
        v: f64,
    },
}

impl core::fmt::Display for LookupError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            LookupError::NotFinite { h, v } => write!(
                f,
                "gain-table query (h = {h:?} m, v = {v:?} m/s) is not finite"
            ),
            LookupError::FailedCell {
                i,
                j,
                h_d,
                v_d,
                h,
                v,
            } => write!(
                f,
                "gain-table cell ({i}, {j}) at h_d = {h_d:?} m, v_d = {v_d:?} m/s has no \
                 converged orbit (needed for the query h = {h:?} m, v = {v:?} m/s)"
            ),
            LookupError::Overflow { h, v } => write!(
                f,
                "gain-table interpolation at h = {h:?} m, v = {v:?} m/s overflowed"
            ),
        }
    }
}

impl core::error::Error for LookupError {}

/// The result of a look-up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lookup {
    /// Touchdown angle of the orbit `u*` (rad).
    pub u_star: f64,
    /// Deadbeat gain `K = −A/B` (rad/(m/s)).
    pub k: f64,
    /// `A = ∂xd'/∂xd` (-).
    pub a: f64,
    /// `B = ∂xd'/∂u` (m/s/rad).
    pub b: f64,
    /// The height used, after clamping (m).
    pub h: f64,
    /// The velocity used, after clamping (m/s).
    pub v: f64,
    /// The query was outside the grid on either axis: `clamped_h || clamped_v`.
    pub clamped: bool,
    /// The height was outside `[h_0, h_last]` and was clamped.
    pub clamped_h: bool,
    /// The velocity was outside `[v_0, v_last]` and was clamped.
    pub clamped_v: bool,
}

/// A gain table borrowed from arrays: nodes of the height axis `h_d` (m)
/// and the velocity axis `v_d` (m/s), and per cell the `converged` flag,
/// `u*` (rad), `K` (rad/(m/s)), `A` (-) and `B` (m/s/rad). `Copy`: it is
/// two words per array.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains<'a> {
    heights: &'a [f64],
    vels: &'a [f64],
    dh: f64,
    dv: f64,
    converged: &'a [bool],
    u_star: &'a [f64],
    k: &'a [f64],
    a: &'a [f64],
    b: &'a [f64],
}

impl<'a> Gains<'a> {
    /// A table from its arrays, checked: both axes non-empty, finite and
    /// strictly increasing (they need not be regular), every cell array
    /// `heights.len()·vels.len()` long. Failed cells (`converged` false) may
    /// hold anything; they are never read.
    pub fn new(
        heights: &'a [f64],
        vels: &'a [f64],
        converged: &'a [bool],
        u_star: &'a [f64],
        k: &'a [f64],
        a: &'a [f64],
        b: &'a [f64],
    ) -> Result<Gains<'a>, GainsError> {
        let dh = check_axis("h_d", heights)?;
        let dv = check_axis("v_d", vels)?;
        let expected = heights.len().saturating_mul(vels.len());
        let arrays = [
            ("u_star", u_star.len()),
            ("K", k.len()),
            ("A", a.len()),
            ("B", b.len()),
            ("converged", converged.len()),
        ];
        for (array, found) in arrays {
            if found != expected {
                return Err(GainsError::Length {
                    array,
                    expected,
                    found,
                });
            }
        }
        Ok(Gains::from_validated(
            heights, vels, dh, dv, converged, u_star, k, a, b,
        ))
    }

    /// A table whose arrays [`Gains::new`] would accept, with its mean
    /// steps, unchecked (for tables validated when loaded).
    #[allow(clippy::too_many_arguments)]
    pub(crate) const fn from_validated(
        heights: &'a [f64],
        vels: &'a [f64],
        dh: f64,
        dv: f64,
        converged: &'a [bool],
        u_star: &'a [f64],
        k: &'a [f64],
        a: &'a [f64],
        b: &'a [f64],
    ) -> Gains<'a> {
        Gains {
            heights,
            vels,
            dh,
            dv,
            converged,
            u_star,
            k,
            a,
            b,
        }
    }

    /// The height nodes (m).
    pub fn heights(&self) -> &'a [f64] {
        self.heights
    }

    /// The velocity nodes (m/s).
    pub fn vels(&self) -> &'a [f64] {
        self.vels
    }

    /// Bilinear look-up of `(u*, K, A, B)` at height `h` (m) and velocity
    /// `v` (m/s), clamped to the grid and flagged where it was.
    pub fn lookup(&self, h: f64, v: f64) -> Result<Lookup, LookupError> {
        if !h.is_finite() || !v.is_finite() {
            return Err(LookupError::NotFinite { h, v });
        }
        let (hc, clamped_h) = clamp(h, self.heights);
        let (vc, clamped_v) = clamp(v, self.vels);
        let (i0, i1, s) = locate(hc, self.heights, self.dh);
        let (j0, j1, t) = locate(vc, self.vels, self.dv);
        let nv = self.vels.len();
        // A corner is used when `lerp` reads it: the near node unless the
        // fraction is exactly 1, the far node unless it is exactly 0.
        let corners = [
            (i0, j0, s != 1.0 && t != 1.0),
            (i0, j1, s != 1.0 && t != 0.0),
            (i1, j0, s != 0.0 && t != 1.0),
            (i1, j1, s != 0.0 && t != 0.0),
        ];
        for (i, j, used) in corners {
            if used && !self.converged.get(i * nv + j).copied().unwrap_or(false) {
                return Err(LookupError::FailedCell {
                    i,
                    j,
                    h_d: node(self.heights, i),
                    v_d: node(self.vels, j),
                    h: hc,
                    v: vc,
                });
            }
        }
        let at = |f: &[f64]| {
            let cell = |i: usize, j: usize| f.get(i * nv + j).copied().unwrap_or(f64::NAN);
            let row = |i: usize| lerp(cell(i, j0), cell(i, j1), t);
            lerp(row(i0), row(i1), s)
        };
        let out = Lookup {
            u_star: at(self.u_star),
            k: at(self.k),
            a: at(self.a),
            b: at(self.b),
            h: hc,
            v: vc,
            clamped: clamped_h || clamped_v,
            clamped_h,
            clamped_v,
        };
        if out.u_star.is_finite() && out.k.is_finite() && out.a.is_finite() && out.b.is_finite() {
            Ok(out)
        } else {
            Err(LookupError::Overflow { h: hc, v: vc })
        }
    }
}

/// Checks an axis; its mean step (`0` for a single node).
fn check_axis(axis: &'static str, nodes: &[f64]) -> Result<f64, GainsError> {
    let (Some(&first), Some(&last)) = (nodes.first(), nodes.last()) else {
        return Err(GainsError::EmptyAxis { axis });
    };
    let mut previous = f64::NEG_INFINITY;
    for (index, &x) in nodes.iter().enumerate() {
        // Written so that a NaN fails.
        if !(x.is_finite() && x > previous) {
            return Err(GainsError::NotIncreasing { axis, index });
        }
        previous = x;
    }
    let n = nodes.len();
    Ok(if n < 2 {
        0.0
    } else {
        (last - first) / (n - 1) as f64
    })
}

/// Node `i`, or NaN past the end (never, for indices from [`locate`]).
fn node(nodes: &[f64], i: usize) -> f64 {
    nodes.get(i).copied().unwrap_or(f64::NAN)
}

/// `(1−t) a + t b`, using only `a` at `t = 0` and only `b` at `t = 1` (so
/// a failed neighbour of zero weight is never read, and nodes are exact).
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    if t == 0.0 {
        a
    } else if t == 1.0 {
        b
    } else {
        (1.0 - t) * a + t * b
    }
}

/// Clamps a finite `x` to `[nodes[0], nodes[last]]`; whether it had to.
fn clamp(x: f64, nodes: &[f64]) -> (f64, bool) {
    let lo = nodes.first().copied().unwrap_or(x);
    let hi = nodes.last().copied().unwrap_or(x);
    let c = x.max(lo).min(hi);
    (c, c != x)
}

/// The cell `[nodes[i0], nodes[i1]]` holding `x` (already clamped) and the
/// fraction of the way across it. A single node gives `(0, 0, 0)`.
fn locate(x: f64, nodes: &[f64], step: f64) -> (usize, usize, f64) {
    let n = nodes.len();
    if n < 2 {
        return (0, 0, 0.0);
    }
    // The mean step gives the cell of a regular axis up to rounding; then
    // walk to the nodes' actual values (a few nodes at most when regular).
    let guess = libm::floor((x - node(nodes, 0)) / step);
    // `as` saturates (and maps NaN to 0).
    let mut i = (guess.max(0.0) as usize).min(n - 2);
    while i > 0 && x < node(nodes, i) {
        i -= 1;
    }
    while i < n - 2 && x >= node(nodes, i + 1) {
        i += 1;
    }
    let (a, b) = (node(nodes, i), node(nodes, i + 1));
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    (i, i + 1, t)
}
