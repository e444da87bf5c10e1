//! The viability kernel of the open-loop SLIP map (docs/model.md §14, after
//! Heim & Spröwitz, "Beyond basins of attraction: quantifying robustness of
//! natural dynamics", IEEE T-RO 2019, and their `vibly`): the largest set of
//! apex states from which some sequence of touchdown angles in `±u_max`
//! never fails, on a grid.
//!
//! ```text
//! states   s = (z, xd) on the grid Z × X          actions   u on the grid U ⊂ [−u_max, u_max]
//! Q(s, u)  the grid state nearest to P(s, u; h_d), or failure when the step fails (a fall),
//!          compresses the leg beyond s_max, or lands outside the grid (half a step beyond
//!          its end nodes)
//! K_0      every state;   K_{n+1} = { s ∈ K_n : Q(s, u) ∈ K_n for some u }   until K_{n+1} = K_n
//! ```
//!
//! `P` is the map of §5: the SLIP with the energy controller towards `h_d`
//! in flight and the touchdown angle as the input, no S2S feedback. The
//! transition table is computed in parallel (one row of states per task)
//! and the iteration is serial, so the kernel does not depend on the thread
//! count. Landing outside the grid counts as failure: the kernel is that of
//! the grid, a subset of the true one near its edges.

use super::basin::BasinGrid;
use crate::model::map::{Apex, PoincareMap};
use crate::params::Params;
use rayon::prelude::*;
use serde::Serialize;

/// What a kernel is computed on.
#[derive(Clone, Debug, PartialEq)]
pub struct ViabilityRequest {
    /// The apex states: heights `z` (m) and velocities `xd` (m/s).
    pub grid: BasinGrid,
    /// Touchdown angles (rad), each within `±u_max`.
    pub angles: Vec<f64>,
    /// Desired apex height of the energy controller (m).
    pub h_d: f64,
}

/// The kernel on a grid.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Kernel {
    /// Whether each state is viable, in grid order (`z` outer, `xd` inner).
    pub viable: Vec<bool>,
    /// The grid state each state and angle leads to (`None`: failure),
    /// state-major: `next[s * angles + a]`.
    #[serde(skip)]
    pub next: Vec<Option<usize>>,
    /// Iterations to the fixed point.
    pub iterations: usize,
}

impl Kernel {
    /// Viable states.
    pub fn size(&self) -> usize {
        self.viable.iter().filter(|&&v| v).count()
    }
}

/// Number of touchdown angles [`default_angles`] spreads.
pub const DEFAULT_ANGLES: usize = 41;

/// The touchdown angles tried when none are given: [`DEFAULT_ANGLES`]
/// evenly spaced from `−u_max` to `u_max` (rad).
pub fn default_angles(u_max: f64) -> Vec<f64> {
    let half = (DEFAULT_ANGLES / 2) as f64;
    (0..DEFAULT_ANGLES)
        .map(|i| u_max * (i as f64 / half - 1.0))
        .collect()
}

/// The grid node nearest `x` on the increasing `nodes`, or `None` beyond
/// half a spacing past either end (a single node: within 1e-9 of it).
pub fn nearest(nodes: &[f64], x: f64) -> Option<usize> {
    let n = nodes.len();
    if n == 0 || !x.is_finite() {
        return None;
    }
    if n == 1 {
        return ((x - nodes[0]).abs() <= 1e-9).then_some(0);
    }
    let lo = nodes[0] - 0.5 * (nodes[1] - nodes[0]);
    let hi = nodes[n - 1] + 0.5 * (nodes[n - 1] - nodes[n - 2]);
    if x < lo || x > hi {
        return None;
    }
    // The first node whose upper edge (midpoint to the next) is ≥ x.
    let i = nodes.windows(2).position(|w| x <= 0.5 * (w[0] + w[1]));
    Some(i.unwrap_or(n - 1))
}

/// The transition table `Q(s, u)` of `request` on `params`, on `threads`
/// workers.
pub fn transitions(
    params: &Params,
    request: &ViabilityRequest,
    pool: &rayon::ThreadPool,
) -> Vec<Option<usize>> {
    let g = &request.grid;
    let (zs, vs) = (&g.z0.values, &g.vx0.values);
    let rows: Vec<Vec<Option<usize>>> = pool.install(|| {
        zs.par_iter()
            .map(|&z| {
                let mut map = PoincareMap::new(*params);
                let mut row = Vec::with_capacity(vs.len() * request.angles.len());
                for &xd in vs {
                    for &u in &request.angles {
                        let next = map.step(Apex { z, xd }, u, request.h_d).ok().and_then(|r| {
                            if r.max_compression > params.s_max {
                                return None;
                            }
                            let a = r.apex();
                            Some(nearest(zs, a.z)? * vs.len() + nearest(vs, a.xd)?)
                        });
                        row.push(next);
                    }
                }
                row
            })
            .collect()
    });
    rows.into_iter().flatten().collect()
}

/// The kernel of the transition table `next` (`actions` per state).
pub fn kernel_of(next: Vec<Option<usize>>, actions: usize) -> Kernel {
    let states = next.len() / actions.max(1);
    let mut viable = vec![true; states];
    let mut iterations = 0;
    loop {
        iterations += 1;
        let fresh: Vec<bool> = (0..states)
            .map(|s| {
                viable[s]
                    && next[s * actions..(s + 1) * actions]
                        .iter()
                        .any(|t| t.is_some_and(|t| viable[t]))
            })
            .collect();
        if fresh == viable {
            break;
        }
        viable = fresh;
    }
    Kernel {
        viable,
        next,
        iterations,
    }
}

/// The kernel of `request` on `params`, the table on `threads` workers.
pub fn kernel(
    params: &Params,
    request: &ViabilityRequest,
    threads: usize,
) -> Result<Kernel, crate::table::TableWriteError> {
    let pool = super::basin::pool(threads)?;
    let next = transitions(params, request, &pool);
    Ok(kernel_of(next, request.angles.len()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_bins_to_the_midpoints() {
        let nodes = [0.0, 1.0, 3.0];
        let cases = [
            (-0.5, Some(0)),
            (-0.5001, None),
            (0.5, Some(0)),
            (0.5001, Some(1)),
            (2.0, Some(1)),
            (2.0001, Some(2)),
            (4.0, Some(2)),
            (4.0001, None),
            (f64::NAN, None),
        ];
        for (x, want) in cases {
            assert_eq!(nearest(&nodes, x), want, "{x}");
        }
        assert_eq!(nearest(&[2.0], 2.0), Some(0));
        assert_eq!(nearest(&[2.0], 2.1), None);
    }

    /// Whether `s` can reach a state on a cycle of the graph `next`
    /// (`actions` edges a state, `None` a failure), by search: the
    /// definition of viability on a finite graph, computed without the
    /// kernel's iteration.
    fn reaches_a_cycle(next: &[Option<usize>], actions: usize, s: usize) -> bool {
        let n = next.len() / actions;
        let succ = |s: usize| {
            next[s * actions..(s + 1) * actions]
                .iter()
                .flatten()
                .copied()
        };
        let reach_from = |s: usize| {
            let mut seen = vec![false; n];
            let mut stack: Vec<usize> = succ(s).collect();
            while let Some(t) = stack.pop() {
                if !std::mem::replace(&mut seen[t], true) {
                    stack.extend(succ(t));
                }
            }
            seen
        };
        let from_s = reach_from(s);
        (0..n).any(|t| (t == s || from_s[t]) && reach_from(t)[t])
    }

    #[test]
    fn the_kernel_is_the_set_that_reaches_a_cycle() {
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut draw = |n: u64| {
            x ^= x >> 12;
            x ^= x << 25;
            x ^= x >> 27;
            x.wrapping_mul(0x2545_F491_4F6C_DD1D) % n
        };
        for _ in 0..200 {
            let (states, actions) = (1 + draw(12) as usize, 1 + draw(3) as usize);
            let next: Vec<Option<usize>> = (0..states * actions)
                .map(|_| {
                    // About half the actions fail.
                    (draw(2) == 0).then(|| draw(states as u64) as usize)
                })
                .collect();
            let k = kernel_of(next.clone(), actions);
            for s in 0..states {
                assert_eq!(
                    k.viable[s],
                    reaches_a_cycle(&next, actions, s),
                    "{next:?} {s}"
                );
            }
        }
    }
}
