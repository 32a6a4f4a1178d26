//! Small dense kernels on row-major slices for the hot paths.
#![allow(clippy::needless_range_loop)] // index loops over small fixed-size matrices read as the formulas

use crate::ResponseError;

/// LU factorisation with partial pivoting of a row-major $n\times n$ matrix, in place; returns
/// the pivot rows.
pub(crate) fn lu_factor(a: &mut [f64], n: usize) -> Result<Vec<usize>, ResponseError> {
    let mut piv = Vec::with_capacity(n);
    for k in 0..n {
        let mut p = k;
        let mut best = a[k * n + k].abs();
        for r in (k + 1)..n {
            let v = a[r * n + k].abs();
            if v > best {
                best = v;
                p = r;
            }
        }
        if best == 0.0 || !best.is_finite() {
            return Err(ResponseError::Singular);
        }
        piv.push(p);
        if p != k {
            for c in 0..n {
                a.swap(k * n + c, p * n + c);
            }
        }
        let pivot = a[k * n + k];
        let (top, bottom) = a.split_at_mut((k + 1) * n);
        let prow = &top[k * n..(k + 1) * n];
        let prow_tail = &prow[k + 1..];
        for row in bottom.chunks_exact_mut(n) {
            let factor = row[k] / pivot;
            row[k] = factor;
            if factor != 0.0 {
                for (r, p) in row[k + 1..].iter_mut().zip(prow_tail) {
                    *r -= factor * p;
                }
            }
        }
    }
    Ok(piv)
}

/// Solves with a factor from [`lu_factor`], in place.
pub(crate) fn lu_solve(lu: &[f64], piv: &[usize], n: usize, b: &mut [f64]) {
    // Rows were swapped whole (multipliers included), so P is applied first.
    for (k, &p) in piv.iter().enumerate() {
        b.swap(k, p);
    }
    for r in 1..n {
        let row = &lu[r * n..r * n + r];
        let s: f64 = row.iter().zip(&b[..r]).map(|(l, x)| l * x).sum();
        b[r] -= s;
    }
    for k in (0..n).rev() {
        let row = &lu[k * n..(k + 1) * n];
        let s: f64 = row[k + 1..]
            .iter()
            .zip(&b[k + 1..])
            .map(|(u, x)| u * x)
            .sum();
        b[k] = (b[k] - s) / row[k];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lu_solves_with_pivoting() {
        // Needs row swaps at every step.
        let a = [
            0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1e-3, 0.5, 4.0, 2.0, 1.0, 7.0, 0.0, 1.0,
        ];
        let x = [1.0, -2.0, 3.0, 0.5];
        let mut b = [0.0; 4];
        for r in 0..4 {
            b[r] = (0..4).map(|c| a[r * 4 + c] * x[c]).sum();
        }
        let mut lu = a;
        let piv = lu_factor(&mut lu, 4).unwrap();
        lu_solve(&lu, &piv, 4, &mut b);
        for k in 0..4 {
            assert!((b[k] - x[k]).abs() < 1e-13, "{b:?}");
        }
        let mut singular = [1.0, 2.0, 2.0, 4.0];
        assert!(lu_factor(&mut singular, 2).is_err());
    }
}
