//! Products with a balanced, scaled second-order state matrix
//! $M = \begin{bmatrix}0 & T\\ P & Q\end{bmatrix}$ ($T$ diagonal) on either side, by its
//! structure: about half the work of a dense product, the same sums in the same order (the
//! skipped terms are exact zeros). The exponential's Padé factor and its adjoint use them.
#![allow(clippy::needless_range_loop)] // index loops over small fixed-size matrices read as the formulas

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

/// [`state_left`] for a size known at compile time, each row summed in registers (the same
/// sums in the same order).
#[inline(always)]
fn state_left_fixed<const W: usize>(m: &[f64], x: &[f64], c: &mut [f64]) {
    let h = W / 2;
    let (m, x, c) = (&m[..W * W], &x[..W * W], &mut c[..W * W]);
    for (i, ci) in c.chunks_exact_mut(W).enumerate() {
        let mut row = [0.0; W];
        if i < h {
            let t = m[i * W + h + i];
            for j in 0..W {
                row[j] = t * x[(h + i) * W + j];
            }
        } else {
            for k in 0..W {
                let mik = m[i * W + k];
                for j in 0..W {
                    row[j] = f64::mul_add(mik, x[k * W + j], row[j]);
                }
            }
        }
        ci.copy_from_slice(&row);
    }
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

/// [`state_right`] for a size known at compile time, each row summed in registers (the same
/// sums in the same order).
#[inline(always)]
fn state_right_fixed<const W: usize>(x: &[f64], m: &[f64], c: &mut [f64]) {
    let h = W / 2;
    let (m, x, c) = (&m[..W * W], &x[..W * W], &mut c[..W * W]);
    for (ci, xi) in c.chunks_exact_mut(W).zip(x.chunks_exact(W)) {
        let mut row = [0.0; W];
        for k in h..W {
            let xik = xi[k];
            for j in 0..W {
                row[j] = f64::mul_add(xik, m[k * W + j], row[j]);
            }
        }
        for j in 0..h {
            row[h + j] = f64::mul_add(xi[j], m[j * W + h + j], row[h + j]);
        }
        ci.copy_from_slice(&row);
    }
}
