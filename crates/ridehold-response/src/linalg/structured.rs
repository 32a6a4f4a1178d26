//! Products with a balanced, scaled second-order state matrix
//! $M = \begin{bmatrix}0 & T\\ P & Q\end{bmatrix}$ ($T$ diagonal) on either side, by its
//! structure: about half the work of a dense product, the same sums in the same order (the
//! skipped terms are exact zeros). The exponential's Padé factor and its adjoint use them.
#![allow(clippy::needless_range_loop)] // index loops over small fixed-size matrices read as the formulas

use super::{rows_times, two_rows};
use crate::simd::vectorized;

/// [`state_left_any`] dispatched on its own: the exponential's Padé factor (`expm.rs`), and the
/// tests that compare its two copies.
pub(crate) fn matmul_state_left(m: &[f64], x: &[f64], c: &mut [f64], h: usize) {
    vectorized!('a; m: &'a [f64], x: &'a [f64], c: &'a mut [f64], h: usize => (),
        state_left_any(m, x, c, h))
}

/// $C = MX$ for a row-major $2h\times 2h$ `m` of the structure of a balanced, scaled
/// second-order state matrix, $M = \begin{bmatrix}0 & T\\ P & Q\end{bmatrix}$ with $T$ diagonal
/// (`expm.rs`), and any row-major `x`: the top rows are scaled rows of $X$, about half the
/// work of [`matmul_into`](super::matmul_into). Inlined into its callers' dispatched copies
/// (the adjoint Fréchet derivative, `expm/frechet.rs`).
#[inline(always)]
pub(crate) fn state_left_any(m: &[f64], x: &[f64], c: &mut [f64], h: usize) {
    match h {
        4 => state_left_fixed::<8>(m, x, c),
        3 => state_left_fixed::<6>(m, x, c),
        7 => state_left_fixed::<14>(m, x, c),
        _ => state_left(m, x, c, 2 * h),
    }
}

#[inline(always)]
fn state_left(m: &[f64], x: &[f64], c: &mut [f64], w: usize) {
    let h = w / 2;
    let (m, x, c) = (&m[..w * w], &x[..w * w], &mut c[..w * w]);
    for (i, ci) in c.chunks_exact_mut(w).enumerate() {
        if i < h {
            let t = m[i * w + h + i];
            for (o, &v) in ci.iter_mut().zip(&x[(h + i) * w..(h + i + 1) * w]) {
                *o = t * v;
            }
        } else {
            ci.fill(0.0);
            for (&mik, xk) in m[i * w..(i + 1) * w].iter().zip(x.chunks_exact(w)) {
                for (o, &v) in ci.iter_mut().zip(xk) {
                    *o = f64::mul_add(mik, v, *o);
                }
            }
        }
    }
}

/// [`state_left`] for a size known at compile time, the bottom rows two at a time
/// ([`rows_times`]: the same sums in the same order).
#[inline(always)]
fn state_left_fixed<const W: usize>(m: &[f64], x: &[f64], c: &mut [f64]) {
    let h = W / 2;
    let (m, x, c) = (&m[..W * W], &x[..W * W], &mut c[..W * W]);
    let (top, bottom) = c.split_at_mut(h * W);
    for (i, ci) in top.chunks_exact_mut(W).enumerate() {
        let t = m[i * W + h + i];
        for (o, &v) in ci.iter_mut().zip(&x[(h + i) * W..(h + i + 1) * W]) {
            *o = t * v;
        }
    }
    rows_times::<W>(&m[h * W..], x, bottom);
}

/// [`state_right_any`] dispatched on its own (the tests compare its two copies).
#[cfg(test)]
pub(crate) fn matmul_state_right(x: &[f64], m: &[f64], c: &mut [f64], h: usize) {
    vectorized!('a; x: &'a [f64], m: &'a [f64], c: &'a mut [f64], h: usize => (),
        state_right_any(x, m, c, h))
}

/// $C = XM$ for `m` of the structure of [`state_left_any`]: only the bottom rows of $M$ and the
/// diagonal of $T$ enter.
#[inline(always)]
pub(crate) fn state_right_any(x: &[f64], m: &[f64], c: &mut [f64], h: usize) {
    match h {
        4 => state_right_fixed::<8>(x, m, c),
        3 => state_right_fixed::<6>(x, m, c),
        7 => state_right_fixed::<14>(x, m, c),
        _ => state_right(x, m, c, 2 * h),
    }
}

#[inline(always)]
fn state_right(x: &[f64], m: &[f64], c: &mut [f64], w: usize) {
    let h = w / 2;
    let (m, x, c) = (&m[..w * w], &x[..w * w], &mut c[..w * w]);
    for (ci, xi) in c.chunks_exact_mut(w).zip(x.chunks_exact(w)) {
        ci.fill(0.0);
        for (&xik, mk) in xi[h..].iter().zip(m[h * w..].chunks_exact(w)) {
            for (o, &v) in ci.iter_mut().zip(mk) {
                *o = f64::mul_add(xik, v, *o);
            }
        }
        for j in 0..h {
            ci[h + j] = f64::mul_add(xi[j], m[j * w + h + j], ci[h + j]);
        }
    }
}

/// [`state_right`] for a size known at compile time, two rows at a time ([`two_rows`] over the
/// bottom rows of $M$, then the diagonal of $T$: the same sums in the same order).
#[inline(always)]
fn state_right_fixed<const W: usize>(x: &[f64], m: &[f64], c: &mut [f64]) {
    let h = W / 2;
    let (m, x, c) = (&m[..W * W], &x[..W * W], &mut c[..W * W]);
    // W = 2h rows: whole pairs, no row left over
    for (p, cp) in c.chunks_exact_mut(2 * W).enumerate() {
        let (x0, x1) = (&x[2 * p * W..][..W], &x[(2 * p + 1) * W..][..W]);
        let (mut r0, mut r1) = two_rows::<W>(x0, x1, m, h);
        diagonal(x0, m, &mut r0);
        diagonal(x1, m, &mut r1);
        cp[..W].copy_from_slice(&r0);
        cp[W..].copy_from_slice(&r1);
    }
}

/// `row` $\mathrel{+}=$ the terms of $T$'s diagonal in row `xi` of $XM$ (a function, not a
/// closure: a closure is compiled apart from the dispatched body, for the baseline).
#[inline(always)]
fn diagonal<const W: usize>(xi: &[f64], m: &[f64], row: &mut [f64; W]) {
    let h = W / 2;
    for j in 0..h {
        row[h + j] = f64::mul_add(xi[j], m[j * W + h + j], row[h + j]);
    }
}
