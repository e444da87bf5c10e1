//! Small dense linear algebra for the bordered systems of continuation
//! (at most 3×3 here): Gaussian elimination with partial pivoting.

/// A square matrix, row-major.
pub type Matrix = Vec<Vec<f64>>;

/// Solves `a x = b` by Gaussian elimination with partial pivoting; `None`
/// when a pivot is zero or not finite (a singular matrix).
pub fn solve(mut a: Matrix, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    for col in 0..n {
        let pivot = (col..n).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if !(a[pivot][col].is_finite() && a[pivot][col] != 0.0) {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        let pivot_row = a[col].clone();
        for row in col + 1..n {
            let f = a[row][col] / pivot_row[col];
            for (v, p) in a[row].iter_mut().zip(&pivot_row).skip(col) {
                *v -= f * p;
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = vec![0.0; n];
    for row in (0..n).rev() {
        let s: f64 = (row + 1..n).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - s) / a[row][row];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// The determinant, by the same elimination (0 for an empty matrix's
/// neighbour, a zero pivot column).
pub fn det(mut a: Matrix) -> f64 {
    let n = a.len();
    let mut d = 1.0;
    for col in 0..n {
        let Some(pivot) = (col..n).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
        else {
            return 0.0;
        };
        if a[pivot][col] == 0.0 {
            return 0.0;
        }
        if pivot != col {
            a.swap(col, pivot);
            d = -d;
        }
        d *= a[col][col];
        let pivot_row = a[col].clone();
        for row in a.iter_mut().skip(col + 1) {
            let f = row[col] / pivot_row[col];
            for (v, p) in row.iter_mut().zip(&pivot_row).skip(col) {
                *v -= f * p;
            }
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 3×3 system with a known solution and its determinant by the rule
    /// of Sarrus; the first pivot is zero, so the rows must be swapped.
    #[test]
    fn solves_and_determines_a_known_system() {
        let a = vec![
            vec![0.0, 2.0, 1.0],
            vec![1.0, -1.0, 3.0],
            vec![2.0, 1.0, -1.0],
        ];
        let x_true = [1.0, -2.0, 0.5];
        let b: Vec<f64> = a
            .iter()
            .map(|r| r.iter().zip(x_true).map(|(a, x)| a * x).sum())
            .collect();
        let x = solve(a.clone(), b).expect("regular");
        for (x, t) in x.iter().zip(x_true) {
            assert!((x - t).abs() < 1e-14);
        }
        // Sarrus: 0·(1 − 3) − 2·(−1 − 6) + 1·(1 + 2) = 17.
        assert!((det(a) - 17.0).abs() < 1e-13);
        assert!(solve(vec![vec![1.0, 2.0], vec![2.0, 4.0]], vec![1.0, 1.0]).is_none());
    }
}
