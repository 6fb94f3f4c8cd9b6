//! Small dense linear algebra for the sizes of a skeleton (a few to a few dozen DOFs), where a
//! general library's set-up costs more than the work.

use crate::{Error, Result};

/// Solves `a x = b` in place (a: n x n row-major, destroyed; b becomes x) by Gaussian
/// elimination with partial pivoting. Fails when a pivot is below `1e-14` times the largest
/// entry of `a` (a singular or near-singular system).
pub fn solve_dense_in_place(a: &mut [f64], b: &mut [f64], n: usize) -> Result<()> {
    let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for col in 0..n {
        let pivot = (col..n)
            .max_by(|&i, &j| a[i * n + col].abs().total_cmp(&a[j * n + col].abs()))
            .unwrap_or(col);
        let p = a[pivot * n + col];
        if !(p.abs() > 1e-14 * scale) || !p.is_finite() {
            return Err(Error::invalid(format!("singular {n}x{n} system at row {col}")));
        }
        if pivot != col {
            for k in 0..n {
                a.swap(pivot * n + k, col * n + k);
            }
            b.swap(pivot, col);
        }
        for r in col + 1..n {
            let f = a[r * n + col] / p;
            if f != 0.0 {
                for k in col..n {
                    a[r * n + k] -= f * a[col * n + k];
                }
                b[r] -= f * b[col];
            }
        }
    }
    for col in (0..n).rev() {
        let mut s = b[col];
        for k in col + 1..n {
            s -= a[col * n + k] * b[k];
        }
        b[col] = s / a[col * n + col];
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_pivoting_system_and_refuses_a_singular_one() {
        let mut a = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let x = [1.0, -2.0, 0.5];
        let mut b = [2.0 * x[1] + x[2], x[0] + x[1], 3.0 * x[0] + x[2]];
        solve_dense_in_place(&mut a, &mut b, 3).unwrap();
        for k in 0..3 {
            assert!((b[k] - x[k]).abs() < 1e-14);
        }
        let mut s = [1.0, 2.0, 2.0, 4.0];
        assert!(solve_dense_in_place(&mut s, &mut [1.0, 2.0], 2).is_err());
    }
}
