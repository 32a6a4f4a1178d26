//! The adjoint of the Fréchet derivative of the exponential, for the gradients' delayed terms:
//! the reverse derivative of the value's own balanced, scaled Padé factor (`docs/theory.md` §7).
#![allow(clippy::needless_range_loop)] // index loops over small fixed-size matrices read as the formulas

use super::{formed, ExpmWork, B13};
// the kernels' inlined forms: the whole derivative is compiled for the processor's vector width
use crate::linalg::{lu_solve_rows_any, matmul_any, state_left_any, state_right_any};
use crate::simd::{sized, vectorized};
use crate::ResponseError;

impl ExpmWork {
    /// The adjoint of the Fréchet derivative, for the factor of the last prepare: `out` $= G$
    /// with $\operatorname{tr}(E\,\mathrm d e^{At}) = \operatorname{tr}(G\,\mathrm dA)$ for
    /// every direction $\mathrm dA$, given $E = \sum_pl_pr_p^T$ by its factors, `left` and
    /// `right` holding the $l_p$ and the $r_p$ one after the other (`docs/theory.md` §9).
    ///
    /// It differentiates the approximant actually used for the value,
    /// $e^{At} \approx D\,r(M)^N D^{-1}$ with $M = D^{-1}AD\,t/N$, $N = 2^s$ and
    /// $r = (V - U)^{-1}(V + U)$, in reverse (Al-Mohy & Higham 2009 give the forward
    /// derivative of the same approximant, with the same backward-error bound):
    ///
    /// - the squarings: $\operatorname{tr}(\tilde E\,\mathrm d(R^N)) =
    ///   \operatorname{tr}(\Gamma\,\mathrm dR)$ with $\tilde E = D^{-1}ED$ and
    ///   $\Gamma = \sum_{k<N}R^k\tilde ER^{N-1-k}$, formed by doubling,
    ///   $\Gamma_{2m} = \Gamma_mR^m + R^m\Gamma_m$;
    /// - the Padé ratio: $\operatorname{tr}(\Gamma\,L_r(M, \mathrm dM)) =
    ///   \operatorname{tr}(L_r(M, \Gamma)\,\mathrm dM)$ (true of every power series, so of
    ///   $r$), with $L_r(M, \Gamma) = (V - U)^{-1}\bigl(L_V + L_U - (L_V - L_U)\,r\bigr)$ and
    ///   $L_U$, $L_V$ the derivatives of the polynomials in the direction $\Gamma$ from the
    ///   prepared powers;
    /// - the balancing and scaling: $G = \tfrac tN DL_r(M,\Gamma)D^{-1}$.
    ///
    /// About 12 products of $n\times n$ matrices (three of them with $M$'s structure) and the
    /// squarings' reversal, against the $2n\times2n$ block exponential
    /// $\exp\begin{bmatrix}At & Et\\ 0 & At\end{bmatrix}$ it replaces (tested against it).
    ///
    /// # Errors
    /// [`ResponseError::NotFinite`] before a successful prepare or for a non-finite result.
    pub(crate) fn adjoint_frechet(
        &mut self,
        left: &[f64],
        right: &[f64],
        out: &mut [f64],
    ) -> Result<(), ResponseError> {
        let pairs = left.len() / self.n.max(1);
        let low_rank = self.frechet_low_rank(pairs);
        self.adjoint_frechet_via(left, right, out, low_rank)
    }

    /// Whether [`Self::adjoint_frechet`] with `pairs` factors reverses the squarings by its
    /// low-rank route, for $s \le 4$: $3Nn^2$ multiply-adds per factor against $(3s - 1)n^3$ for
    /// the doubling, the low-rank ones weighted 4 (its products with a vector wait on each
    /// other, where the doubling's matrix products fill the vector units; measured on the half
    /// cars' $n = 8$, where the doubling is as fast for one factor and $s \le 2$ and faster
    /// otherwise).
    pub(super) fn frechet_low_rank(&self, pairs: usize) -> bool {
        let steps = 1usize << self.s.clamp(0, 30);
        self.s <= 4 && 4 * 3 * pairs * steps <= (3 * self.s as usize).saturating_sub(1) * self.n
    }

    /// [`Self::adjoint_frechet`] by the chosen route for the squarings (`low_rank` needs
    /// $s \le 4$).
    pub(super) fn adjoint_frechet_via(
        &mut self,
        left: &[f64],
        right: &[f64],
        out: &mut [f64],
        low_rank: bool,
    ) -> Result<(), ResponseError> {
        let work = self;
        vectorized!('a; work: &'a mut ExpmWork, left: &'a [f64], right: &'a [f64],
            out: &'a mut [f64], low_rank: bool => Result<(), ResponseError>,
            work.adjoint_frechet_body(left, right, out, low_rank))
    }

    /// [`Self::adjoint_frechet_via`]'s body, inlined into its dispatched copy (and called
    /// directly, the baseline copy, by the test that compares the two).
    #[inline(always)]
    pub(super) fn adjoint_frechet_body(
        &mut self,
        left: &[f64],
        right: &[f64],
        out: &mut [f64],
        low_rank: bool,
    ) -> Result<(), ResponseError> {
        let n = self.n;
        let nn = n * n;
        let not_finite = ResponseError::NotFinite {
            quantity: "the derivative of the matrix exponential",
        };
        if !self.t.is_finite() {
            return Err(not_finite);
        }
        let pairs = left.len() / n;
        if right.len() != left.len() || pairs * n != left.len() {
            return Err(not_finite);
        }
        let [g, rp, x, y, z] = &mut self.l;
        let steps = 1usize << self.s.clamp(0, 30);
        // the squarings, reversed: Gamma = sum_k R^k E~ R^(N-1-k), E~ = D^-1 E D =
        // sum_p (D^-1 l_p)(D r_p)^T; with few factors and squarings as N outer products of
        // a_k = R^k D^-1 l_p and c_m = (R^T)^m D r_p (2N matrix-vector products per factor),
        // else by doubling (three matrix products per squaring)
        g.fill(0.0);
        if low_rank && self.s <= 4 {
            let (ratio, d, dinv) = (&self.ratio, &self.d, &self.dinv);
            let (a, c, y) = (&mut self.powers, &mut self.buf, &mut self.y);
            // R^T in rp, free until the polynomials' derivatives
            let (rt, g) = (&mut *rp, &mut *g);
            sized!(n in [8, 6, 14] => low_rank_gamma(
                LowRank { ratio, d, dinv, left, right }, [a, c, y], rt, g, n, steps,
            ));
        } else {
            // E~ = sum_p (D^-1 l_p)(D r_p)^T, row by row
            for (lp, rp_) in left.chunks_exact(n).zip(right.chunks_exact(n)) {
                for (i, row) in g.chunks_exact_mut(n).enumerate() {
                    let li = lp[i] * self.dinv[i];
                    if li != 0.0 {
                        for ((gv, &r), &d) in row.iter_mut().zip(rp_).zip(&self.d) {
                            *gv = f64::mul_add(li * r, d, *gv);
                        }
                    }
                }
            }
            // R^(2^step): the ratio, then its squares, formed here unless the value's
            // `expect_applications` formed them
            // (for s <= 4 `num` is the ratio itself, so its squares are R^(2^k))
            let square = |k: usize| {
                formed(
                    &self.squares,
                    self.power_ready && self.s <= 4,
                    self.s,
                    n,
                    k.max(1),
                )
            };
            let shared = square(1).is_some();
            for step in 0..self.s as usize {
                let power: &[f64] = match (step, square(step)) {
                    (0, _) => &self.ratio,
                    (_, Some(p)) => p,
                    _ => rp,
                };
                matmul_any(g, power, x, n);
                matmul_any(power, g, y, n);
                sum2(g, x, y);
                if !shared && step + 1 < self.s as usize {
                    let from: &[f64] = if step == 0 { &self.ratio } else { rp };
                    matmul_any(from, from, x, n);
                    std::mem::swap(rp, x);
                }
            }
        }
        // the polynomials' derivatives in the direction Gamma; rp, x, y, z are free
        // L2 = M G + G M (into rp), L4 = M2 L2 + L2 M2 (into x)
        let (m, m2, m4, m6) = (&self.m, &self.m2, &self.m4, &self.m6);
        // the products with M itself by its structure when it has that of a second-order state
        // (found by the prepare)
        let half = self.half;
        product_with_m(Side::Left, half, m, g, y, n);
        product_with_m(Side::Right, half, g, m, z, n);
        sum2(rp, y, z);
        matmul_any(m2, rp, y, n);
        matmul_any(rp, m2, z, n);
        sum2(x, y, z);
        // L6 = M4 L2 + L4 M2 (into t1)
        let l6 = &mut self.t1;
        matmul_any(m4, rp, y, n);
        matmul_any(x, m2, z, n);
        sum2(l6, y, z);
        let b = |k: usize| B13[k];
        // L_W = L6 W1 + M6 L_W1 + L_W2, L_W1 = b13 L6 + b11 L4 + b9 L2, L_W2 = b7 L6 + b5 L4 + b3 L2
        lin3(z, [b(13), b(11), b(9)], [l6, x, rp]);
        matmul_any(m6, z, y, n);
        matmul_any(l6, &self.w1, z, n);
        add_lin3(y, z, [b(7), b(5), b(3)], [l6, x, rp]);
        // L_U = G W + M L_W (into u)
        let lu_ = &mut self.u;
        product_with_m(Side::Left, half, m, y, z, n);
        matmul_any(g, &self.w, lu_, n);
        for (l, &v) in lu_.iter_mut().zip(z.iter()) {
            *l += v;
        }
        // L_V = L6 Z1 + M6 L_Z1 + L_Z2, L_Z1 = b12 L6 + b10 L4 + b8 L2, L_Z2 = b6 L6 + b4 L4 + b2 L2
        lin3(z, [b(12), b(10), b(8)], [l6, x, rp]);
        matmul_any(m6, z, y, n);
        matmul_any(l6, &self.z1, z, n);
        add_lin3(y, z, [b(6), b(4), b(2)], [l6, x, rp]);
        // L_r = (V - U)^-1 (L_V + L_U - (L_V - L_U) r)
        for ((xv, &yv), &lv) in x.iter_mut().zip(y.iter()).zip(lu_.iter()) {
            *xv = yv - lv;
        }
        matmul_any(x, &self.ratio, z, n);
        for (((gv, &yv), &lv), &zv) in g.iter_mut().zip(y.iter()).zip(lu_.iter()).zip(z.iter()) {
            *gv = yv + lv - zv;
        }
        lu_solve_rows_any(&self.lu, &self.piv, n, g);
        let scale = self.t * 2f64.powi(-self.s);
        for ((orow, grow), &di) in out.chunks_exact_mut(n).zip(g.chunks_exact(n)).zip(&self.d) {
            for ((o, &gv), &dj) in orow.iter_mut().zip(grow).zip(&self.dinv) {
                *o = scale * gv * di * dj;
            }
        }
        if out[..nn].iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(not_finite)
        }
    }
}

/// $h$ when the row-major $n\times n$ `m` has the structure of a (balanced, scaled) second-order
/// state matrix, $\begin{bmatrix}0 & T\\ P & Q\end{bmatrix}$ with $T$ diagonal and $n = 2h$.
#[inline(always)]
pub(super) fn state_half(m: &[f64], n: usize) -> Option<usize> {
    let h = n / 2;
    let structured = n.is_multiple_of(2)
        && (0..h).all(|i| {
            (0..h).all(|j| m[i * n + j] == 0.0) && (0..h).all(|j| j == i || m[i * n + h + j] == 0.0)
        });
    structured.then_some(h)
}

/// Which factor of a product is the structured $M$ (see [`product_with_m`]).
#[derive(Clone, Copy)]
enum Side {
    /// $MX$.
    Left,
    /// $XM$.
    Right,
}

/// `c` $= ab$ where the structured $M$ is `a` (`Side::Left`) or `b` (`Side::Right`), by its
/// structure when it has that of a second-order state (`half`), else dense. A function, not a
/// closure: a closure is compiled apart from the dispatched body that calls it, for the
/// baseline instruction set, while an `#[inline(always)]` function is compiled into it.
#[inline(always)]
fn product_with_m(side: Side, half: Option<usize>, a: &[f64], b: &[f64], c: &mut [f64], n: usize) {
    match (side, half) {
        (Side::Left, Some(h)) => state_left_any(a, b, c, h),
        (Side::Right, Some(h)) => state_right_any(a, b, c, h),
        (_, None) => matmul_any(a, b, c, n),
    }
}

/// `out` $= x + y$ elementwise.
#[inline(always)]
fn sum2(out: &mut [f64], x: &[f64], y: &[f64]) {
    for ((o, &a), &b) in out.iter_mut().zip(x).zip(y) {
        *o = a + b;
    }
}

/// `out` $= c_0x_0 + c_1x_1 + c_2x_2$ elementwise.
#[inline(always)]
fn lin3(out: &mut [f64], c: [f64; 3], x: [&[f64]; 3]) {
    for (((o, &a), &b), &d) in out.iter_mut().zip(x[0]).zip(x[1]).zip(x[2]) {
        *o = f64::mul_add(c[2], d, f64::mul_add(c[1], b, c[0] * a));
    }
}

/// `out` $\mathrel{+}= w + c_0x_0 + c_1x_1 + c_2x_2$ elementwise.
#[inline(always)]
fn add_lin3(out: &mut [f64], w: &[f64], c: [f64; 3], x: [&[f64]; 3]) {
    for ((((o, &v), &a), &b), &d) in out.iter_mut().zip(w).zip(x[0]).zip(x[1]).zip(x[2]) {
        *o += f64::mul_add(c[2], d, f64::mul_add(c[1], b, f64::mul_add(c[0], a, v)));
    }
}

/// What [`low_rank_gamma`] reads: the ratio $R$, the balancing $D$ and $D^{-1}$, and the factors
/// $l_p$, $r_p$ of $E$ one after the other.
struct LowRank<'a> {
    ratio: &'a [f64],
    d: &'a [f64],
    dinv: &'a [f64],
    left: &'a [f64],
    right: &'a [f64],
}

/// `g` $\mathrel{+}= \Gamma = \sum_{k<N}R^k\tilde ER^{N-1-k}$ for $\tilde E = \sum_p(D^{-1}l_p)
/// (Dr_p)^T$, as $N$ outer products per factor of $a_k = R^kD^{-1}l_p$ and $c_m = (R^T)^mDr_p$
/// (`steps` $= N \le 16$; `work` holds the $a_k$ ($16n$), $c$ and one more vector; `rt`
/// receives $R^T$). Every product with a vector is a sum of matrix rows scaled by the vector's
/// entries (of $R^T$ for $Ra$), which vectorises where $n$ dot products would reduce across
/// lanes; inlined with `n` a constant for the bundled sizes, so that its loops unroll.
#[inline(always)]
fn low_rank_gamma(
    input: LowRank<'_>,
    work: [&mut [f64]; 3],
    rt: &mut [f64],
    g: &mut [f64],
    n: usize,
    steps: usize,
) {
    let LowRank {
        ratio,
        d,
        dinv,
        left,
        right,
    } = input;
    let [a, c, y] = work;
    let (ratio, rt, g) = (&ratio[..n * n], &mut rt[..n * n], &mut g[..n * n]);
    let (c, y) = (&mut c[..n], &mut y[..n]);
    for (i, row) in ratio.chunks_exact(n).enumerate() {
        for (j, &r) in row.iter().enumerate() {
            rt[j * n + i] = r;
        }
    }
    for (lp, rp) in left.chunks_exact(n).zip(right.chunks_exact(n)) {
        for i in 0..n {
            a[i] = lp[i] * dinv[i];
            c[i] = rp[i] * d[i];
        }
        for k in 1..steps {
            // a_k = R a_(k-1)
            let (done, rest) = a.split_at_mut(k * n);
            let (prev, out) = (&done[(k - 1) * n..], &mut rest[..n]);
            out.fill(0.0);
            for (row, &v) in rt.chunks_exact(n).zip(prev) {
                for (o, &r) in out.iter_mut().zip(row) {
                    *o = f64::mul_add(v, r, *o);
                }
            }
        }
        for m in 0..steps {
            let ak = &a[(steps - 1 - m) * n..(steps - m) * n];
            for (row, &av) in g.chunks_exact_mut(n).zip(ak) {
                for (gv, &cv) in row.iter_mut().zip(c.iter()) {
                    *gv = f64::mul_add(av, cv, *gv);
                }
            }
            if m + 1 < steps {
                // c <- R^T c
                y.fill(0.0);
                for (row, &cr) in ratio.chunks_exact(n).zip(c.iter()) {
                    for (o, &r) in y.iter_mut().zip(row) {
                        *o = f64::mul_add(r, cr, *o);
                    }
                }
                c.copy_from_slice(y);
            }
        }
    }
}
