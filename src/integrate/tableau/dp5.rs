//! The Dormand–Prince 5(4) tableau (Dormand & Prince 1980, *J. Comput. Appl.
//! Math.* 6:19–26), with the dense-output coefficients of Hairer, Nørsett &
//! Wanner, *Solving ODEs I* (2nd ed.), §II.6 and their code `DOPRI5`.
//!
//! ```text
//!   0   |
//!  1/5  | 1/5
//!  3/10 | 3/40        9/40
//!  4/5  | 44/45      −56/15      32/9
//!  8/9  | 19372/6561 −25360/2187 64448/6561 −212/729
//!   1   | 9017/3168  −355/33     46732/5247  49/176  −5103/18656
//!   1   | 35/384      0          500/1113   125/192  −2187/6784   11/84
//! ------+---------------------------------------------------------------------
//!   b   | 35/384      0          500/1113   125/192  −2187/6784   11/84    0
//!   b̂   | 5179/57600  0          7571/16695 393/640  −92097/339200 187/2100 1/40
//! ```
//!
//! The last stage is evaluated at the new point (FSAL: first same as last),
//! so an accepted step costs six right-hand-side evaluations.

pub const C2: f64 = 1.0 / 5.0;
pub const C3: f64 = 3.0 / 10.0;
pub const C4: f64 = 4.0 / 5.0;
pub const C5: f64 = 8.0 / 9.0;

pub const A21: f64 = 1.0 / 5.0;
pub const A31: f64 = 3.0 / 40.0;
pub const A32: f64 = 9.0 / 40.0;
pub const A41: f64 = 44.0 / 45.0;
pub const A42: f64 = -56.0 / 15.0;
pub const A43: f64 = 32.0 / 9.0;
pub const A51: f64 = 19372.0 / 6561.0;
pub const A52: f64 = -25360.0 / 2187.0;
pub const A53: f64 = 64448.0 / 6561.0;
pub const A54: f64 = -212.0 / 729.0;
pub const A61: f64 = 9017.0 / 3168.0;
pub const A62: f64 = -355.0 / 33.0;
pub const A63: f64 = 46732.0 / 5247.0;
pub const A64: f64 = 49.0 / 176.0;
pub const A65: f64 = -5103.0 / 18656.0;
pub const A71: f64 = 35.0 / 384.0;
pub const A73: f64 = 500.0 / 1113.0;
pub const A74: f64 = 125.0 / 192.0;
pub const A75: f64 = -2187.0 / 6784.0;
pub const A76: f64 = 11.0 / 84.0;

/// Error weights `b − b̂`.
pub const E1: f64 = 71.0 / 57600.0;
pub const E3: f64 = -71.0 / 16695.0;
pub const E4: f64 = 71.0 / 1920.0;
pub const E5: f64 = -17253.0 / 339200.0;
pub const E6: f64 = 22.0 / 525.0;
pub const E7: f64 = -1.0 / 40.0;

/// Dense-output weights of the fourth-order continuous extension.
pub const D1: f64 = -12715105075.0 / 11282082432.0;
pub const D3: f64 = 87487479700.0 / 32700410799.0;
pub const D4: f64 = -10690763975.0 / 1880347072.0;
pub const D5: f64 = 701980252875.0 / 199316789632.0;
pub const D6: f64 = -1453857185.0 / 822651844.0;
pub const D7: f64 = 69997945.0 / 29380423.0;

#[cfg(test)]
mod tests {
    use super::*;

    const B: [f64; 7] = [A71, 0.0, A73, A74, A75, A76, 0.0];
    const C: [f64; 7] = [0.0, C2, C3, C4, C5, 1.0, 1.0];

    fn a() -> [[f64; 7]; 7] {
        let mut a = [[0.0; 7]; 7];
        a[1][0] = A21;
        a[2][..2].copy_from_slice(&[A31, A32]);
        a[3][..3].copy_from_slice(&[A41, A42, A43]);
        a[4][..4].copy_from_slice(&[A51, A52, A53, A54]);
        a[5][..5].copy_from_slice(&[A61, A62, A63, A64, A65]);
        a[6][..6].copy_from_slice(&[A71, 0.0, A73, A74, A75, A76]);
        a
    }

    #[test]
    fn rows_sum_to_nodes() {
        let a = a();
        for i in 0..7 {
            let s: f64 = a[i].iter().sum();
            assert!((s - C[i]).abs() < 1e-14, "row {i}");
        }
    }

    /// The order conditions of a fifth-order method (Butcher trees up to
    /// order 5, the "bushy" and "tall" ones that catch a wrong coefficient).
    #[test]
    fn fifth_order_conditions() {
        let a = a();
        let dot = |u: &[f64; 7], v: &[f64; 7]| (0..7).map(|i| u[i] * v[i]).sum::<f64>();
        let pow = |k: i32| {
            let mut v = [0.0; 7];
            for i in 0..7 {
                v[i] = C[i].powi(k);
            }
            v
        };
        let amul = |v: &[f64; 7]| {
            let mut w = [0.0; 7];
            for i in 0..7 {
                w[i] = (0..7).map(|j| a[i][j] * v[j]).sum();
            }
            w
        };
        for k in 0..5 {
            // Σ b c^k = 1/(k+1)
            assert!(
                (dot(&B, &pow(k)) - 1.0 / (k as f64 + 1.0)).abs() < 1e-14,
                "k={k}"
            );
        }
        // Σ b A c = 1/6, Σ b A c² = 1/12, Σ b A A c = 1/24, Σ b A A A c = 1/120
        let ac = amul(&pow(1));
        assert!((dot(&B, &ac) - 1.0 / 6.0).abs() < 1e-14);
        assert!((dot(&B, &amul(&pow(2))) - 1.0 / 12.0).abs() < 1e-14);
        assert!((dot(&B, &amul(&ac)) - 1.0 / 24.0).abs() < 1e-14);
        assert!((dot(&B, &amul(&amul(&ac))) - 1.0 / 120.0).abs() < 1e-14);
        assert!((dot(&B, &amul(&pow(3))) - 1.0 / 20.0).abs() < 1e-14);
        // Σ b c A c = 1/8, Σ b c² A c = 1/10
        let mut cac = [0.0; 7];
        let mut c2ac = [0.0; 7];
        for i in 0..7 {
            cac[i] = C[i] * ac[i];
            c2ac[i] = C[i] * C[i] * ac[i];
        }
        assert!((dot(&B, &cac) - 1.0 / 8.0).abs() < 1e-14);
        assert!((dot(&B, &c2ac) - 1.0 / 10.0).abs() < 1e-14);
    }

    /// The embedded weights b̂ = b − e are of order 4 and sum to one.
    #[test]
    fn embedded_weights_are_fourth_order() {
        let e = [E1, 0.0, E3, E4, E5, E6, E7];
        let mut bh = [0.0; 7];
        for i in 0..7 {
            bh[i] = B[i] - e[i];
        }
        for k in 0..4 {
            let s: f64 = (0..7).map(|i| bh[i] * C[i].powi(k)).sum();
            assert!((s - 1.0 / (k as f64 + 1.0)).abs() < 1e-14, "k={k}");
        }
    }
}
