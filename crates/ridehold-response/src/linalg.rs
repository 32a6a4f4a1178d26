//! Small dense kernels on row-major slices for the hot paths.
#![allow(clippy::needless_range_loop)] // index loops over small fixed-size matrices read as the formulas

use crate::simd::{sized, vectorized};
use crate::ResponseError;

mod rows;
mod structured;
#[cfg(test)]
use rows::lu_solve_rows_sized;
pub(crate) use rows::{lu_solve_rows, lu_solve_rows_any};
#[cfg(test)]
pub(crate) use structured::matmul_state_right;
pub(crate) use structured::{matmul_state_left, state_left_any, state_right_any};

/// LU factorisation with partial pivoting of a row-major $n\times n$ matrix, in place; returns
/// the pivot rows.
#[cfg(test)]
pub(crate) fn lu_factor(a: &mut [f64], n: usize) -> Result<Vec<usize>, ResponseError> {
    let mut piv = vec![0; n];
    lu_factor_into(a, n, &mut piv)?;
    Ok(piv)
}

/// [`lu_factor`] writing the pivot rows into `piv` (length $n$): no allocation. Specialised for
/// the sizes of the bundled models (4, 8 and 16 unknowns for the half cars; 7, 14 and 49 for the
/// full car's coordinates, state and reduced Lyapunov system, 8 and 6 for the states of its two
/// independent groups), where the compiler then unrolls the row operations into full-width
/// vector code.
pub(crate) fn lu_factor_into(
    a: &mut [f64],
    n: usize,
    piv: &mut [usize],
) -> Result<(), ResponseError> {
    vectorized!('a; a: &'a mut [f64], n: usize, piv: &'a mut [usize] => Result<(), ResponseError>,
        lu_factor_any(a, n, piv))
}

#[inline(always)]
fn lu_factor_any(a: &mut [f64], n: usize, piv: &mut [usize]) -> Result<(), ResponseError> {
    match n {
        4 => lu_factor_sized(a, 4, piv),
        8 => lu_factor_sized(a, 8, piv),
        6 => lu_factor_sized(a, 6, piv),
        16 => lu_factor_fixed::<16>(a, piv),
        7 => lu_factor_sized(a, 7, piv),
        14 => lu_factor_sized(a, 14, piv),
        49 => lu_factor_sized(a, 49, piv),
        _ => lu_factor_sized(a, n, piv),
    }
}

/// [`lu_factor_sized`] for a size known at compile time, with the same operations in the same
/// order on every entry that matters (so the same factor, to the bit): the multipliers wait in a
/// separate array while every row update runs over the whole row (the eliminated entries are
/// zeros), a fixed length that the compiler unrolls into full-width vector code (the reduced
/// Lyapunov system of the half cars: 25 % faster than over the trailing part of each row).
#[inline(always)]
fn lu_factor_fixed<const S: usize>(a: &mut [f64], piv: &mut [usize]) -> Result<(), ResponseError> {
    let a = &mut a[..S * S];
    let piv = &mut piv[..S];
    let mut multipliers = [[0.0f64; S]; S];
    for k in 0..S {
        let p = pivot_row(a, S, k)?;
        piv[k] = p;
        if p != k {
            let (head, tail) = a.split_at_mut(p * S);
            head[k * S..(k + 1) * S].swap_with_slice(&mut tail[..S]);
            multipliers.swap(k, p);
        }
        let inverse = 1.0 / a[k * S + k];
        let (top, bottom) = a.split_at_mut((k + 1) * S);
        let mut prow = [0.0; S];
        prow.copy_from_slice(&top[k * S..(k + 1) * S]);
        for (row, l) in bottom.chunks_exact_mut(S).zip(&mut multipliers[k + 1..]) {
            let factor = row[k] * inverse;
            l[k] = factor;
            if factor != 0.0 {
                for (r, &pv) in row.iter_mut().zip(&prow) {
                    *r = f64::mul_add(-factor, pv, *r);
                }
            }
            row[k] = 0.0;
        }
    }
    for (r, l) in multipliers.iter().enumerate() {
        a[r * S..r * S + r].copy_from_slice(&l[..r]);
    }
    Ok(())
}

/// The row of the largest entry of column $k$ at or below the diagonal (partial pivoting).
///
/// # Errors
/// [`ResponseError::Singular`] when that column is zero or not finite.
#[inline(always)]
fn pivot_row(a: &[f64], n: usize, k: usize) -> Result<usize, ResponseError> {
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
    Ok(p)
}

#[inline(always)]
fn lu_factor_sized(a: &mut [f64], n: usize, piv: &mut [usize]) -> Result<(), ResponseError> {
    let a = &mut a[..n * n];
    let piv = &mut piv[..n];
    for k in 0..n {
        let p = pivot_row(a, n, k)?;
        piv[k] = p;
        if p != k {
            for c in 0..n {
                a.swap(k * n + c, p * n + c);
            }
        }
        // one division per column; the multipliers by the reciprocal (one rounding more, which
        // the refinement of every solve sees)
        let inverse = 1.0 / a[k * n + k];
        let (top, bottom) = a.split_at_mut((k + 1) * n);
        let prow = &top[k * n..(k + 1) * n];
        let prow_tail = &prow[k + 1..];
        for row in bottom.chunks_exact_mut(n) {
            let factor = row[k] * inverse;
            row[k] = factor;
            if factor != 0.0 {
                for (r, p) in row[k + 1..].iter_mut().zip(prow_tail) {
                    *r = f64::mul_add(-factor, *p, *r);
                }
            }
        }
    }
    Ok(())
}

/// $A = \begin{bmatrix}0 & I\\ -F & -H\end{bmatrix}$ ($2n\times 2n$, row-major, into `a`) from the
/// row-major $n\times n$ `f` $= M^{-1}K$ and `h` $= M^{-1}C$.
pub(crate) fn second_order_state_into(f: &[f64], h: &[f64], n: usize, a: &mut [f64]) {
    // the bundled models' sizes as constants (`crate::simd::sized`)
    sized!(n in [4, 7] => state_into_sized(f, h, n, a))
}

#[inline(always)]
fn state_into_sized(f: &[f64], h: &[f64], n: usize, a: &mut [f64]) {
    let w = 2 * n;
    let (f, h, a) = (&f[..n * n], &h[..n * n], &mut a[..w * w]);
    for i in 0..n {
        for j in 0..n {
            a[i * w + j] = 0.0;
            a[i * w + n + j] = if i == j { 1.0 } else { 0.0 };
            a[(n + i) * w + j] = -f[i * n + j];
            a[(n + i) * w + n + j] = -h[i * n + j];
        }
    }
}

/// $C = AB$ for row-major $n\times n$ matrices, into `c`: rows of $C$ as contiguous axpys of rows
/// of $B$, which the compiler vectorises.
pub(crate) fn matmul_into(a: &[f64], b: &[f64], c: &mut [f64], n: usize) {
    vectorized!('a; a: &'a [f64], b: &'a [f64], c: &'a mut [f64], n: usize => (),
        matmul_any(a, b, c, n))
}

#[inline(always)]
pub(crate) fn matmul_any(a: &[f64], b: &[f64], c: &mut [f64], n: usize) {
    match n {
        4 => return matmul_fixed::<4>(a, b, c),
        8 => return matmul_fixed::<8>(a, b, c),
        6 => return matmul_fixed::<6>(a, b, c),
        16 => return matmul_fixed::<16>(a, b, c),
        7 => return matmul_fixed::<7>(a, b, c),
        14 => return matmul_fixed::<14>(a, b, c),
        28 => return matmul_fixed::<28>(a, b, c),
        _ => {}
    }
    for (ci, ai) in c[..n * n].chunks_exact_mut(n).zip(a.chunks_exact(n)) {
        ci.fill(0.0);
        for (&aik, bk) in ai.iter().zip(b.chunks_exact(n)) {
            if aik != 0.0 {
                for (c, b) in ci.iter_mut().zip(bk) {
                    *c = f64::mul_add(aik, *b, *c);
                }
            }
        }
    }
}

/// [`matmul_into`] for a size known at compile time: the row loop unrolls into full-width
/// vector operations (the state sizes of the bundled models and their block matrices), two
/// rows of $C$ at a time so that each row of $B$ is loaded once for both and the two rows' sums
/// run side by side;
/// every entry is the same sum in the same order as one row at a time, to the bit.
#[inline(always)]
fn matmul_fixed<const S: usize>(a: &[f64], b: &[f64], c: &mut [f64]) {
    rows_times::<S>(&a[..S * S], &b[..S * S], &mut c[..S * S]);
}

/// `c` $= AB$ for the rows of $A$ in `a` (as many as `c` has) and the $S\times S$ `b`: two
/// rows at a time ([`two_rows`]), the last of an odd count alone, every entry the same sum.
#[inline(always)]
pub(crate) fn rows_times<const S: usize>(a: &[f64], b: &[f64], c: &mut [f64]) {
    // where an odd count's last row starts
    let start = c.len().saturating_sub(S);
    let mut pairs = c.chunks_exact_mut(2 * S);
    for (p, cp) in (&mut pairs).enumerate() {
        let (a0, a1) = (&a[2 * p * S..][..S], &a[(2 * p + 1) * S..][..S]);
        let (r0, r1) = two_rows::<S>(a0, a1, b, 0);
        cp[..S].copy_from_slice(&r0);
        cp[S..].copy_from_slice(&r1);
    }
    let last = pairs.into_remainder();
    if !last.is_empty() {
        last.copy_from_slice(&one_row::<S>(&a[start..start + S], b));
    }
}

/// The row $\sum_ka_kb_k$ of a row `a` times the rows $b_k$ of the $S\times S$ `b`, summed
/// from zero in the order of $k$ with fused multiply-adds: the last row of an odd count left by
/// [`two_rows`], the same sums.
#[inline(always)]
fn one_row<const S: usize>(a: &[f64], b: &[f64]) -> [f64; S] {
    let mut row = [0.0; S];
    for k in 0..S {
        let ak = a[k];
        for j in 0..S {
            row[j] = f64::mul_add(ak, b[k * S + j], row[j]);
        }
    }
    row
}

/// The rows $\sum_{k\ge k_0}a_{0k}b_k$ and $\sum_{k\ge k_0}a_{1k}b_k$ of two rows `a0`, `a1`
/// times the rows $b_k$ of the $S\times S$ `b`, each summed from zero in the order of $k$ with
/// fused multiply-adds (the sums of one row at a time, to the bit).
#[inline(always)]
pub(crate) fn two_rows<const S: usize>(
    a0: &[f64],
    a1: &[f64],
    b: &[f64],
    k0: usize,
) -> ([f64; S], [f64; S]) {
    let (mut r0, mut r1) = ([0.0; S], [0.0; S]);
    for k in k0..S {
        let (x0, x1) = (a0[k], a1[k]);
        let bk = &b[k * S..(k + 1) * S];
        for j in 0..S {
            r0[j] = f64::mul_add(x0, bk[j], r0[j]);
            r1[j] = f64::mul_add(x1, bk[j], r1[j]);
        }
    }
    (r0, r1)
}

/// Whether the symmetric row-major $n\times n$ matrix `a` is positive definite: every pivot
/// $d_j$ of its factorisation $A = LDL^T$ ($L$ unit lower triangular, no pivoting) is positive
/// and finite. The same test as a Cholesky factor's (whose pivots are $\sqrt{d_j}$), without
/// the square roots and with one division per column, which the columns wait for in turn.
/// Overwrites the strict lower triangle of `a` with $LD$ and the diagonal with $1/d_j$.
pub(crate) fn positive_definite_in_place(a: &mut [f64], n: usize) -> bool {
    vectorized!('a; a: &'a mut [f64], n: usize => bool, ldl_any(a, n))
}

/// [`positive_definite_in_place`] with the bundled models' state sizes as constants.
#[inline(always)]
fn ldl_any(a: &mut [f64], n: usize) -> bool {
    match n {
        8 => ldl_sized(a, 8),
        6 => ldl_sized(a, 6),
        14 => ldl_sized(a, 14),
        _ => ldl_sized(a, n),
    }
}

#[inline(always)]
fn ldl_sized(a: &mut [f64], n: usize) -> bool {
    let a = &mut a[..n * n];
    for j in 0..n {
        // row j holds c_jk = l_jk d_k (k < j); the diagonal of the rows above, 1/d_k
        let mut d = a[j * n + j];
        for k in 0..j {
            let c = a[j * n + k];
            d -= c * c * a[k * n + k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let dinv = 1.0 / d;
        a[j * n + j] = dinv;
        for i in (j + 1)..n {
            let mut c = a[i * n + j];
            for k in 0..j {
                c -= a[i * n + k] * a[j * n + k] * a[k * n + k];
            }
            a[i * n + j] = c;
        }
    }
    true
}

/// Solves with a factor from [`lu_factor_into`], in place (specialised like it).
pub(crate) fn lu_solve(lu: &[f64], piv: &[usize], n: usize, b: &mut [f64]) {
    vectorized!('a; lu: &'a [f64], piv: &'a [usize], n: usize, b: &'a mut [f64] => (),
        lu_solve_any(lu, piv, n, b))
}

#[inline(always)]
fn lu_solve_any(lu: &[f64], piv: &[usize], n: usize, b: &mut [f64]) {
    match n {
        4 => lu_solve_sized(lu, piv, 4, b),
        8 => lu_solve_sized(lu, piv, 8, b),
        16 => lu_solve_sized(lu, piv, 16, b),
        7 => lu_solve_sized(lu, piv, 7, b),
        14 => lu_solve_sized(lu, piv, 14, b),
        49 => lu_solve_sized(lu, piv, 49, b),
        _ => lu_solve_sized(lu, piv, n, b),
    }
}

#[inline(always)]
fn lu_solve_sized(lu: &[f64], piv: &[usize], n: usize, b: &mut [f64]) {
    let (lu, piv, b) = (&lu[..n * n], &piv[..n], &mut b[..n]);
    // Rows were swapped whole (multipliers included), so P is applied first.
    for (k, &p) in piv.iter().enumerate() {
        b.swap(k, p);
    }
    for r in 1..n {
        let s = dot(&lu[r * n..r * n + r], &b[..r]);
        b[r] -= s;
    }
    for k in (0..n).rev() {
        let row = &lu[k * n..(k + 1) * n];
        let s = dot(&row[k + 1..], &b[k + 1..]);
        b[k] = (b[k] - s) / row[k];
    }
}

/// The factor of [`lu_factor_into`] rearranged for [`lu_solve_columns`]: transposed (row $k$ of
/// `out` is column $k$ of the factor, contiguous) with the reciprocals of the pivots on the
/// diagonal.
pub(crate) fn lu_columns_into(lu: &[f64], n: usize, out: &mut [f64]) {
    vectorized!('a; lu: &'a [f64], n: usize, out: &'a mut [f64] => (),
        lu_columns_any(lu, n, out))
}

#[inline(always)]
fn lu_columns_any(lu: &[f64], n: usize, out: &mut [f64]) {
    match n {
        16 => return lu_columns_fixed::<16>(lu, out),
        9 => return lu_columns_fixed::<9>(lu, out),
        4 => return lu_columns_fixed::<4>(lu, out),
        49 => return lu_columns_fixed::<49>(lu, out),
        _ => {}
    }
    for (i, row) in lu[..n * n].chunks_exact(n).enumerate() {
        for (j, &v) in row.iter().enumerate() {
            out[j * n + i] = v;
        }
    }
    for k in 0..n {
        out[k * n + k] = 1.0 / lu[k * n + k];
    }
}

/// [`lu_columns_into`] for a size known at compile time (unrolled: a third of the time).
#[inline(always)]
fn lu_columns_fixed<const S: usize>(lu: &[f64], out: &mut [f64]) {
    let (lu, out) = (&lu[..S * S], &mut out[..S * S]);
    for (j, col) in out.chunks_exact_mut(S).enumerate() {
        for (i, o) in col.iter_mut().enumerate() {
            *o = lu[i * S + j];
        }
        col[j] = 1.0 / lu[j * S + j];
    }
}

/// [`lu_solve`] with the rearranged factor of [`lu_columns_into`], column by column: each step
/// is one axpy over the rest of the vector (vectorised, and free of the dot products' chains of
/// dependent additions and of divisions), for the reduced Lyapunov systems solved twice per
/// evaluation (specialised for their sizes: 4, 9, 16 and 49 unknowns).
pub(crate) fn lu_solve_columns(lut: &[f64], piv: &[usize], n: usize, b: &mut [f64]) {
    vectorized!('a; lut: &'a [f64], piv: &'a [usize], n: usize, b: &'a mut [f64] => (),
        lu_solve_columns_any(lut, piv, n, b))
}

#[inline(always)]
fn lu_solve_columns_any(lut: &[f64], piv: &[usize], n: usize, b: &mut [f64]) {
    match n {
        4 => lu_solve_columns_4(lut, piv, b),
        9 => lu_solve_columns_9(lut, piv, b),
        16 => lu_solve_columns_16(lut, piv, b),
        49 => lu_solve_columns_sized(lut, piv, 49, b),
        _ => lu_solve_columns_sized(lut, piv, n, b),
    }
}

#[inline(always)]
fn lu_solve_columns_sized(lut: &[f64], piv: &[usize], n: usize, b: &mut [f64]) {
    let (lut, piv, b) = (&lut[..n * n], &piv[..n], &mut b[..n]);
    for (k, &p) in piv.iter().enumerate() {
        b.swap(k, p);
    }
    // L y = b, unit diagonal: column k of L below the diagonal
    for k in 0..n {
        let (head, tail) = b.split_at_mut(k + 1);
        let bk = head[k];
        if bk != 0.0 {
            for (x, &l) in tail.iter_mut().zip(&lut[k * n + k + 1..(k + 1) * n]) {
                *x = f64::mul_add(-l, bk, *x);
            }
        }
    }
    // U x = y: column k of U above the diagonal
    for k in (0..n).rev() {
        let (head, tail) = b.split_at_mut(k);
        let bk = tail[0] * lut[k * n + k];
        tail[0] = bk;
        if bk != 0.0 {
            for (x, &u) in head.iter_mut().zip(&lut[k * n..k * n + k]) {
                *x = f64::mul_add(-u, bk, *x);
            }
        }
    }
}

/// The forward substitution of [`lu_solve_columns_sized`] for `$s` unknowns, one step per
/// listed constant column.
macro_rules! forward_steps {
    ($x:ident, $lut:ident, $s:literal; $($k:literal)*) => {$(
        let bk = $x[$k];
        if bk != 0.0 {
            for i in ($k + 1)..$s {
                $x[i] = f64::mul_add(-$lut[$k * $s + i], bk, $x[i]);
            }
        }
    )*};
}

/// The back substitution of [`lu_solve_columns_sized`] for `$s` unknowns, one step per listed
/// constant column.
macro_rules! backward_steps {
    ($x:ident, $lut:ident, $s:literal; $($k:literal)*) => {$(
        let bk = $x[$k] * $lut[$k * $s + $k];
        $x[$k] = bk;
        if bk != 0.0 {
            for i in 0..$k {
                $x[i] = f64::mul_add(-$lut[$k * $s + i], bk, $x[i]);
            }
        }
    )*};
}

/// [`lu_solve_columns_sized`] at the sizes of the bundled models' reduced systems (16 unknowns
/// for the half cars and the full car's bounce-pitch block, 9 for its roll-warp block, 4 for
/// the quarter car) with every step written out, so that the unknowns stay in registers: the
/// same operations in the same order (to the bit, tested), 185 ns to 107 ns for 16 unknowns.
macro_rules! unrolled_column_solve {
    ($name:ident, $s:literal; $($k:literal)*; $($r:literal)*) => {
        // the last column's forward step (and the first's backward one) has nothing below (above)
        #[allow(clippy::reversed_empty_ranges)]
        #[inline(always)]
        fn $name(lut: &[f64], piv: &[usize], b: &mut [f64]) {
            let lut = &lut[..$s * $s];
            let mut x = [0.0; $s];
            x.copy_from_slice(&b[..$s]);
            for (k, &p) in piv[..$s].iter().enumerate() {
                x.swap(k, p);
            }
            forward_steps!(x, lut, $s; $($k)*);
            backward_steps!(x, lut, $s; $($r)*);
            b[..$s].copy_from_slice(&x);
        }
    };
}

unrolled_column_solve!(lu_solve_columns_16, 16;
    0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15; 15 14 13 12 11 10 9 8 7 6 5 4 3 2 1 0);
unrolled_column_solve!(lu_solve_columns_9, 9; 0 1 2 3 4 5 6 7 8; 8 7 6 5 4 3 2 1 0);
unrolled_column_solve!(lu_solve_columns_4, 4; 0 1 2 3; 3 2 1 0);

/// $a^Tb$ over the shorter length with four independent partial sums (a fixed order, so the
/// result is deterministic): a sequential sum waits on every addition's latency, four chains
/// keep the floating-point units busy and vectorise.
#[inline(always)]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let len = a.len().min(b.len());
    let (a, b) = (&a[..len], &b[..len]);
    let mut acc = [0.0; 4];
    let mut ca = a.chunks_exact(4);
    let mut cb = b.chunks_exact(4);
    for (x, y) in (&mut ca).zip(&mut cb) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    let mut s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for (x, y) in ca.remainder().iter().zip(cb.remainder()) {
        s += x * y;
    }
    s
}

#[cfg(test)]
mod tests;
