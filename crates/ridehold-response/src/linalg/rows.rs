//! Solves with a matrix right-hand side by rows, with a factor from
//! [`lu_factor_into`](super::lu_factor_into): the exponential's Padé ratio and its adjoint.
#![allow(clippy::needless_range_loop)] // index loops over small fixed-size matrices read as the formulas

use crate::simd::vectorized;

/// Solves $AX = B$ for a row-major $n\times n$ right-hand side `b` with a factor from
/// [`lu_factor_into`](super::lu_factor_into), in place: every step is an axpy across a whole
/// row of $B$, so the solve is vectorised and free of the dependency chains of one right-hand
/// side at a time.
pub(crate) fn lu_solve_rows(lu: &[f64], piv: &[usize], n: usize, b: &mut [f64]) {
    vectorized!('a; lu: &'a [f64], piv: &'a [usize], n: usize, b: &'a mut [f64] => (),
        lu_solve_rows_any(lu, piv, n, b))
}

#[inline(always)]
pub(crate) fn lu_solve_rows_any(lu: &[f64], piv: &[usize], n: usize, b: &mut [f64]) {
    // the sizes of the bundled models' exponentials (the half cars' 8 states, the full car's
    // blocks of 8 and 6 and its 14): constant lengths the compiler unrolls
    match n {
        8 => lu_solve_rows_fixed::<8>(lu, piv, b),
        6 => lu_solve_rows_fixed::<6>(lu, piv, b),
        14 => lu_solve_rows_fixed::<14>(lu, piv, b),
        4 => lu_solve_rows_fixed::<4>(lu, piv, b),
        _ => lu_solve_rows_sized(lu, piv, n, b),
    }
}

/// The row interchanges `piv` of a factor from [`lu_factor_into`](super::lu_factor_into)
/// applied, in order, to the rows of the row-major $n\times n$ `b`.
#[inline(always)]
fn permute_rows(piv: &[usize], n: usize, b: &mut [f64]) {
    for (k, &p) in piv.iter().enumerate() {
        if p != k {
            for c in 0..n {
                b.swap(k * n + c, p * n + c);
            }
        }
    }
}

/// [`lu_solve_rows_sized`] for a size known at compile time, each row of the result summed in
/// registers and stored once (the same operations in the same order, to the bit).
#[inline(always)]
fn lu_solve_rows_fixed<const S: usize>(lu: &[f64], piv: &[usize], b: &mut [f64]) {
    let (lu, piv, b) = (&lu[..S * S], &piv[..S], &mut b[..S * S]);
    permute_rows(piv, S, b);
    for r in 1..S {
        let (done, rest) = b.split_at_mut(r * S);
        let mut x = [0.0; S];
        x.copy_from_slice(&rest[..S]);
        for k in 0..r {
            let l = lu[r * S + k];
            if l != 0.0 {
                let y = &done[k * S..(k + 1) * S];
                for j in 0..S {
                    x[j] = f64::mul_add(-l, y[j], x[j]);
                }
            }
        }
        rest[..S].copy_from_slice(&x);
    }
    for k in (0..S).rev() {
        let (head, tail) = b.split_at_mut((k + 1) * S);
        let mut x = [0.0; S];
        x.copy_from_slice(&head[k * S..]);
        for j in (k + 1)..S {
            let u = lu[k * S + j];
            if u != 0.0 {
                let y = &tail[(j - k - 1) * S..(j - k) * S];
                for c in 0..S {
                    x[c] = f64::mul_add(-u, y[c], x[c]);
                }
            }
        }
        let d = lu[k * S + k];
        for v in x.iter_mut() {
            *v /= d;
        }
        head[k * S..].copy_from_slice(&x);
    }
}

#[inline(always)]
pub(super) fn lu_solve_rows_sized(lu: &[f64], piv: &[usize], n: usize, b: &mut [f64]) {
    let (lu, piv, b) = (&lu[..n * n], &piv[..n], &mut b[..n * n]);
    permute_rows(piv, n, b);
    for r in 1..n {
        let (done, rest) = b.split_at_mut(r * n);
        let br = &mut rest[..n];
        for k in 0..r {
            let l = lu[r * n + k];
            if l != 0.0 {
                for (x, y) in br.iter_mut().zip(&done[k * n..(k + 1) * n]) {
                    *x = f64::mul_add(-l, *y, *x);
                }
            }
        }
    }
    for k in (0..n).rev() {
        let (head, tail) = b.split_at_mut((k + 1) * n);
        let bk = &mut head[k * n..];
        for j in (k + 1)..n {
            let u = lu[k * n + j];
            if u != 0.0 {
                for (x, y) in bk.iter_mut().zip(&tail[(j - k - 1) * n..(j - k) * n]) {
                    *x = f64::mul_add(-u, *y, *x);
                }
            }
        }
        let d = lu[k * n + k];
        for x in bk.iter_mut() {
            *x /= d;
        }
    }
}
