//! Which contacts press: the small linear complementarity problem of unilateral contacts,
//! solved by enumerating the active sets (a handful of contacts at most).

use crate::linalg::solve_dense_in_place;
use crate::{Error, Result};

/// The largest number of contacts in touch at once that the enumeration takes (2^k sets).
pub(crate) const MAX_CONTACTS: usize = 12;

/// Solves `a = A lambda + b, lambda >= 0, a >= 0, lambda_i a_i = 0` for `k` contacts (A: k x k
/// row-major, the contacts' inverse effective mass J M^-1 J^T (1/kg or 1/(kg m^2)); b: their
/// stabilised normal accelerations without contact force (m/s^2)).
///
/// The active sets are tried from all contacts down to none; the first whose multipliers are
/// all non-negative and whose released contacts do not accelerate into their surfaces wins
/// (for a positive definite A there is exactly one). Where rounding leaves none exact, the set with the smallest
/// violation is taken and `Ok(false)` says so. Writes lambda (N) and the active flags.
pub(crate) fn solve_contacts(a: &[f64], b: &[f64], k: usize, lambda: &mut [f64], active: &mut [bool]) -> Result<bool> {
    if k > MAX_CONTACTS {
        return Err(Error::invalid(format!(
            "forward simulation: {k} contacts in touch at once, more than the {MAX_CONTACTS} the contact solver takes"
        )));
    }
    let scale = b.iter().fold(1e-300f64, |m, v| m.max(v.abs()));
    let tol = 1e-10 * scale;
    let mut masks: Vec<u32> = (0..1u32 << k).collect();
    masks.sort_by_key(|m| std::cmp::Reverse(m.count_ones()));
    let mut best: Option<(f64, u32, Vec<f64>)> = None;
    let mut sub = vec![0.0; k * k];
    let mut x = vec![0.0; k];
    for mask in masks {
        let members: Vec<usize> = (0..k).filter(|&i| mask & (1 << i) != 0).collect();
        let s = members.len();
        for (r, &i) in members.iter().enumerate() {
            for (c, &j) in members.iter().enumerate() {
                sub[r * s + c] = a[i * k + j];
            }
            x[r] = -b[i];
        }
        if s > 0 && solve_dense_in_place(&mut sub[..s * s], &mut x[..s], s).is_err() {
            continue;
        }
        let mut full = vec![0.0; k];
        for (r, &i) in members.iter().enumerate() {
            full[i] = x[r];
        }
        // violation: negative multipliers of active contacts, negative accelerations of the rest
        let mut violation = 0.0f64;
        for i in 0..k {
            if mask & (1 << i) != 0 {
                violation = violation.max(-full[i]);
            } else {
                let acc = b[i] + (0..k).map(|j| a[i * k + j] * full[j]).sum::<f64>();
                violation = violation.max(-acc / (1.0 + a[i * k + i]));
            }
        }
        if violation <= tol {
            write(&full, mask, lambda, active);
            return Ok(true);
        }
        if best.as_ref().is_none_or(|(v, _, _)| violation < *v) {
            best = Some((violation, mask, full));
        }
    }
    match best {
        Some((_, mask, full)) => {
            write(&full, mask, lambda, active);
            Ok(false)
        }
        None => Err(Error::invalid(
            "forward simulation: no set of contacts gives a solvable system (dependent contacts)",
        )),
    }
}

fn write(full: &[f64], mask: u32, lambda: &mut [f64], active: &mut [bool]) {
    for i in 0..full.len() {
        active[i] = mask & (1 << i) != 0;
        lambda[i] = if active[i] { full[i].max(0.0) } else { 0.0 };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pulling_contact_is_released_and_a_pressing_one_holds() {
        // two decoupled contacts: the first would need a pull (b > 0: it separates on its own),
        // the second presses (b < 0: it would penetrate)
        let a = [2.0, 0.0, 0.0, 4.0];
        let (mut l, mut act) = ([0.0; 2], [false; 2]);
        assert!(solve_contacts(&a, &[3.0, -8.0], 2, &mut l, &mut act).unwrap());
        assert_eq!(act, [false, true]);
        assert_eq!(l, [0.0, 2.0]);
        // coupled: holding both would pull on the first; released, the second alone presses
        let a = [1.0, 0.9, 0.9, 1.0];
        assert!(solve_contacts(&a, &[-0.5, -1.0], 2, &mut l, &mut act).unwrap());
        assert_eq!(act, [false, true]);
        assert!((l[1] - 1.0).abs() < 1e-15);
        // the first's acceleration with the second's force is >= 0
        assert!(-0.5 + 0.9 * l[1] >= 0.0);
        assert!(solve_contacts(&[1.0; 169], &[0.0; 13], 13, &mut [0.0; 13], &mut [false; 13]).is_err());
    }
}
