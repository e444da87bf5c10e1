//! The Runge–Kutta order conditions on rooted trees, for the tests of the
//! tableaux (Butcher 1963; Hairer, Nørsett & Wanner, *Solving ODEs I*,
//! §II.2, Theorem 2.13).
//!
//! A method with stages `c`, matrix `a` and weights `b` is of order `p` if,
//! for every rooted tree `t` with at most `p` vertices,
//!
//! ```text
//! Σ_i b_i Φ_i(t) = 1/γ(t),
//! Φ_i(•) = 1,   Φ_i([t1, …, tm]) = Π_k Σ_j a_ij Φ_j(t_k),
//! γ(•)   = 1,   γ([t1, …, tm])   = ρ(t) Π_k γ(t_k),
//! ```
//!
//! where `[t1, …, tm]` is the tree whose root carries the subtrees `t_k` and
//! `ρ(t)` is its number of vertices. A continuous extension
//! `y(t0 + θh) = y0 + h Σ_i b_i(θ) k_i` is of order `q` if
//! `Σ_i b_i(θ) Φ_i(t) = θ^ρ(t)/γ(t)` for every tree with `ρ(t) ≤ q`
//! (HNW I, §II.6, Theorem 6.1).
//!
//! The trees are enumerated, not listed by hand: the trees of order `n` are
//! the multisets of trees whose orders sum to `n − 1`, hung under a new
//! root. Their counts (1, 1, 2, 4, 9, 20, 48, 115 for `n = 1…8`) and the
//! identity `Σ_{ρ(t)=n} n!/(σ(t) γ(t)) = (n − 1)!` are checked below.

/// One rooted tree.
#[derive(Clone, Debug)]
pub struct Tree {
    /// Number of vertices `ρ(t)`.
    pub order: usize,
    /// The density `γ(t)`.
    pub gamma: f64,
    /// The symmetry `σ(t)` (order of the automorphism group).
    pub sigma: f64,
    /// The subtrees of the root, as indices into the list [`trees`] returns,
    /// in non-decreasing order (so every tree appears once).
    pub children: Vec<usize>,
}

/// Every rooted tree with at most `max_order` vertices, by order.
pub fn trees(max_order: usize) -> Vec<Tree> {
    let mut all: Vec<Tree> = Vec::new();
    for n in 1..=max_order {
        let below = all.len();
        let mut found = Vec::new();
        multisets(&all[..below], 0, n - 1, &mut Vec::new(), &mut found);
        for children in found {
            let gamma = n as f64 * children.iter().map(|&c| all[c].gamma).product::<f64>();
            let mut sigma: f64 = children.iter().map(|&c| all[c].sigma).product();
            let mut run = 1;
            for w in children.windows(2) {
                run = if w[0] == w[1] { run + 1 } else { 1 };
                sigma *= run as f64;
            }
            all.push(Tree {
                order: n,
                gamma,
                sigma,
                children,
            });
        }
    }
    all
}

/// The non-decreasing index lists, from `start` on, of trees whose orders
/// sum to `left`.
fn multisets(
    trees: &[Tree],
    start: usize,
    left: usize,
    current: &mut Vec<usize>,
    out: &mut Vec<Vec<usize>>,
) {
    if left == 0 {
        out.push(current.clone());
        return;
    }
    for (i, t) in trees.iter().enumerate().skip(start) {
        if t.order <= left {
            current.push(i);
            multisets(trees, i, left - t.order, current, out);
            current.pop();
        }
    }
}

/// A tableau's matrix `a` as rows (any number of stages `s`; row `i` may be
/// full: explicitness is not assumed).
pub type Matrix = Vec<Vec<f64>>;

/// The elementary weights `Φ_i(t)` of one tableau for every tree up to an
/// order.
pub struct Conditions {
    pub trees: Vec<Tree>,
    phi: Vec<Vec<f64>>,
}

impl Conditions {
    /// The conditions of every tree with at most `max_order` vertices.
    pub fn new(max_order: usize, a: &Matrix) -> Self {
        let trees = trees(max_order);
        let phi = stage_weights(&trees, a);
        Conditions { trees, phi }
    }

    /// The largest residual `|Σ_i w_i Φ_i(t) − θ^ρ/γ|` among the trees of
    /// each order (entry `k` for order `k + 1`), for the weights `w` at `θ`
    /// (`θ = 1` for the weights of a step, other `θ` for a continuous
    /// extension).
    pub fn residuals(&self, w: &[f64], theta: f64) -> Vec<f64> {
        let top = self.trees.iter().map(|t| t.order).max().unwrap_or(0);
        let mut worst = vec![0.0_f64; top];
        for (t, p) in self.trees.iter().zip(&self.phi) {
            let sum: f64 = w.iter().zip(p).map(|(x, y)| x * y).sum();
            let exact = theta.powi(t.order as i32) / t.gamma;
            let k = t.order - 1;
            worst[k] = worst[k].max((sum - exact).abs());
        }
        worst
    }

    /// Asserts `expect` of the weights `w` at `θ` (the trees must reach
    /// `expect.order + 1`) and returns the residuals by order.
    pub fn assert_order(&self, name: &str, w: &[f64], theta: f64, expect: Expect) -> Vec<f64> {
        let Expect { order, tol, miss } = expect;
        let r = self.residuals(w, theta);
        for (k, rk) in r.iter().enumerate().take(order) {
            assert!(
                *rk < tol,
                "{name} (θ = {theta}): order-{} residual {rk:e} ≥ {tol:e}",
                k + 1
            );
        }
        assert!(
            r[order] > miss,
            "{name} (θ = {theta}): order {} holds too ({:e}); is the order mislabelled?",
            order + 1,
            r[order]
        );
        r
    }
}

/// `Φ_i(t)` for every tree (outer index, as in `trees`) and stage `i`.
fn stage_weights(trees: &[Tree], a: &Matrix) -> Vec<Vec<f64>> {
    let s = a.len();
    let mut phi: Vec<Vec<f64>> = Vec::with_capacity(trees.len());
    // a Φ(t) for each tree so far.
    let mut aphi: Vec<Vec<f64>> = Vec::with_capacity(trees.len());
    for t in trees {
        let mut p = vec![1.0; s];
        for &c in &t.children {
            for (pi, ai) in p.iter_mut().zip(&aphi[c]) {
                *pi *= ai;
            }
        }
        let ap = a
            .iter()
            .map(|row| row.iter().zip(&p).map(|(x, y)| x * y).sum())
            .collect();
        phi.push(p);
        aphi.push(ap);
    }
    phi
}

/// Residuals by order, for the test log: `1: 2.1e-17, 2: …`.
pub fn show(r: &[f64]) -> String {
    let parts: Vec<String> = r
        .iter()
        .enumerate()
        .map(|(k, x)| format!("{}: {x:.1e}", k + 1))
        .collect();
    parts.join(", ")
}

/// `|Σ_j a_ij − c_i|`, the largest over the rows.
pub fn row_sum_defect(a: &Matrix, c: &[f64]) -> f64 {
    a.iter()
        .zip(c)
        .map(|(row, ci)| (row.iter().sum::<f64>() - ci).abs())
        .fold(0.0, f64::max)
}

/// What a set of weights should satisfy: every condition up to `order` to
/// `tol`, and some condition of order `order + 1` missed by more than
/// `miss` (the order is exactly `order`, so a pair cannot be mislabelled).
#[derive(Clone, Copy, Debug)]
pub struct Expect {
    pub order: usize,
    pub tol: f64,
    pub miss: f64,
}

/// The unit weights `e_j` on `s` stages (`y1 = y0 + h k_j`).
pub fn unit(s: usize, j: usize) -> Vec<f64> {
    let mut e = vec![0.0; s];
    e[j] = 1.0;
    e
}

/// The continuous weights `b_i(θ)` of a dense output in Hairer's nested form
/// (the one `DOPRI5`'s `CONTD5` and `DOP853`'s `CONTD8` evaluate),
///
/// ```text
/// y(θ) = r0 + θ (r1 + θ1 (r2 + θ (r3 + θ1 (r4 + θ (r5 + θ1 (r6 + θ r7)))))),  θ1 = 1 − θ,
/// ```
///
/// given `r_m = h Σ_i R[m − 1][i] k_i` for `m ≥ 1` (`r0 = y0`). Returns
/// `b_i(θ)` such that `y(θ) = y0 + h Σ_i b_i(θ) k_i`. Any number of `r`.
pub fn nested_weights(r: &[Vec<f64>], theta: f64) -> Vec<f64> {
    let (last, outer) = r.split_last().expect("at least r1");
    let mut w = last.clone();
    // Innermost first: w ← R_m + f_m w. The factor after r_m (m from 1) is
    // θ1 for odd m and θ for even m; `outer[k]` is r_{k+1}.
    for (k, row) in outer.iter().enumerate().rev() {
        let f = if k % 2 == 0 { 1.0 - theta } else { theta };
        for (wi, ri) in w.iter_mut().zip(row) {
            *wi = ri + f * *wi;
        }
    }
    for wi in &mut w {
        *wi *= theta;
    }
    w
}

#[cfg(test)]
mod tests {
    use super::super::dp5::*;
    use super::*;

    /// The number of rooted trees with `n` vertices (OEIS A000081).
    const A000081: [usize; 8] = [1, 1, 2, 4, 9, 20, 48, 115];

    #[test]
    fn tree_counts_are_those_of_oeis_a000081() {
        let all = trees(8);
        for (n, want) in A000081.iter().enumerate() {
            let got = all.iter().filter(|t| t.order == n + 1).count();
            assert_eq!(got, *want, "trees of order {}", n + 1);
        }
    }

    /// `α(t) = n!/(σ(t) γ(t))` counts the monotone labellings of `t`, and
    /// there are `(n − 1)!` of them over all trees of order `n` (HNW I,
    /// §II.2, Exercise 3 / the recursive labelling argument), a check of
    /// both `γ` and `σ`.
    #[test]
    fn labellings_add_up_to_factorials() {
        let all = trees(8);
        let fact = |n: usize| (1..=n).map(|k| k as f64).product::<f64>();
        for n in 1..=8 {
            let sum: f64 = all
                .iter()
                .filter(|t| t.order == n)
                .map(|t| fact(n) / (t.sigma * t.gamma))
                .sum();
            assert!((sum - fact(n - 1)).abs() < 1e-9, "n = {n}: {sum}");
        }
    }

    /// The classical Runge–Kutta method is of order 4 exactly: a check of
    /// the checker on the textbook case.
    #[test]
    fn classical_rk4_is_fourth_order() {
        let a = vec![
            vec![0.0; 4],
            vec![0.5, 0.0, 0.0, 0.0],
            vec![0.0, 0.5, 0.0, 0.0],
            vec![0.0, 0.0, 1.0, 0.0],
        ];
        let cond = Conditions::new(5, &a);
        let b = [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0];
        let expect = Expect {
            order: 4,
            tol: 1e-15,
            miss: 1e-4,
        };
        cond.assert_order("RK4", &b, 1.0, expect);
    }

    fn dp5() -> (Vec<f64>, Matrix, Vec<f64>, Vec<f64>) {
        let c = vec![0.0, C2, C3, C4, C5, 1.0, 1.0];
        let b = vec![A71, 0.0, A73, A74, A75, A76, 0.0];
        let mut a = vec![vec![0.0; 7]; 7];
        a[1][0] = A21;
        a[2][..2].copy_from_slice(&[A31, A32]);
        a[3][..3].copy_from_slice(&[A41, A42, A43]);
        a[4][..4].copy_from_slice(&[A51, A52, A53, A54]);
        a[5][..5].copy_from_slice(&[A61, A62, A63, A64, A65]);
        a[6][..6].copy_from_slice(&b[..6]);
        let e = [E1, 0.0, E3, E4, E5, E6, E7];
        let bhat = b.iter().zip(e).map(|(x, y)| x - y).collect();
        (c, a, b, bhat)
    }

    /// Residuals of DP5's conditions: seen ≤ 4.4e-16 (rationals of O(10)
    /// rounded to f64).
    const DP5_TOL: f64 = 2e-15;

    /// Dormand–Prince 5(4): `b` of order 5, `b̂ = b − e` of order 4; one
    /// coefficient off by 1e-13 (relative) fails the tolerance.
    #[test]
    fn dp5_pair_is_of_order_5_and_4() {
        let (c, a, b, bhat) = dp5();
        assert!(row_sum_defect(&a, &c) < 1e-15);
        let cond = Conditions::new(6, &a);
        let expect = |order| Expect {
            order,
            tol: DP5_TOL,
            miss: 1e-6,
        };
        let r = cond.assert_order("dp5 b", &b, 1.0, expect(5));
        eprintln!("dp5 b: {}", show(&r));
        let r = cond.assert_order("dp5 b̂", &bhat, 1.0, expect(4));
        eprintln!("dp5 b̂: {}", show(&r));

        let mut bad = a.clone();
        bad[4][2] *= 1.0 + 1e-13;
        let r = Conditions::new(6, &bad).residuals(&b, 1.0);
        assert!(r[..5].iter().any(|&x| x > DP5_TOL), "{}", show(&r));
    }

    /// The fourth-order dense output of `DOPRI5` (Shampine's `D` weights, the
    /// nested form of `dense.rs` with `r1 = y1 − y0`, `r2 = h k1 − r1`,
    /// `r3 = r1 − h k7 − r2`, `r4 = h Σ D k`) is of order 4 at every θ tried
    /// and equals `b` at θ = 1.
    #[test]
    fn dp5_dense_output_is_fourth_order() {
        let (_, a, b, _) = dp5();
        let cond = Conditions::new(5, &a);
        let (e1, e7) = (unit(7, 0), unit(7, 6));
        let r2: Vec<f64> = (0..7).map(|i| e1[i] - b[i]).collect();
        let r3: Vec<f64> = (0..7).map(|i| b[i] - e7[i] - r2[i]).collect();
        let d = vec![D1, 0.0, D3, D4, D5, D6, D7];
        let r = vec![b.clone(), r2, r3, d];
        for theta in [0.1, 0.3, 0.5, 0.7, 0.9] {
            let w = nested_weights(&r, theta);
            let expect = Expect {
                order: 4,
                tol: DP5_TOL,
                miss: 1e-6,
            };
            cond.assert_order("dp5 dense", &w, theta, expect);
        }
        let w = nested_weights(&r, 1.0);
        for (x, y) in w.iter().zip(&b) {
            assert!((x - y).abs() < 1e-15);
        }
    }
}
