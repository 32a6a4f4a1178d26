//! The action of the matrix exponential, $e^{At}b$, for the delayed-input noise term (Eq. 5.20).
#![allow(clippy::needless_range_loop)] // index loops over small fixed-size matrices read as the formulas
//!
//! Scaling and squaring with the degree-13 Padé approximant (Higham 2005, the algorithm behind
//! nalgebra's `exp()`), on the balanced matrix $B = D^{-1}AD$ with $D$ a diagonal of powers of two
//! (exact in floating point). Balancing matters here: the tyre rows of a vehicle's $A$ hold
//! $k_t/m_u \approx 4000$ s$^{-2}$ beside ones, so $\|At_d\|_1$ is hundreds while the spectral
//! radius is tens; balancing cuts the number of squarings from about eight to one or two. Only
//! the vector $e^{At}b$ is formed: the "squarings" are repeated solves with one LU factor of
//! $V - U$ when that is cheaper. Tested against nalgebra's `exp()` (`expm_action_matches_nalgebra`).

use nalgebra::{DMatrix, DVector};

use crate::linalg::{
    dot, lu_factor_into, lu_solve_rows, matmul_into, matmul_state_left, matmul_state_right,
};
use crate::ResponseError;

const B13: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];
const THETA_13: f64 = 5.371920351148152;

/// Diagonal balancing $B = D^{-1}AD$ with $D_{ii}$ powers of two (Parlett & Reinsch), bounded
/// to 20 sweeps. Returns $B$ and the diagonal of $D$.
pub fn balance(a: &DMatrix<f64>) -> (DMatrix<f64>, DVector<f64>) {
    let n = a.nrows();
    let mut m = row_major(a);
    let mut d = vec![1.0; n];
    balance_rows(&mut m, n, &mut d);
    (DMatrix::from_row_slice(n, n, &m), DVector::from_vec(d))
}

fn row_major(a: &DMatrix<f64>) -> Vec<f64> {
    let n = a.ncols();
    (0..a.nrows() * n).map(|k| a[(k / n, k % n)]).collect()
}

/// [`balance`] on a row-major slice, in place; writes the diagonal of $D$ into `d`.
fn balance_rows(m: &mut [f64], n: usize, d: &mut [f64]) {
    d.fill(1.0);
    for _ in 0..20 {
        let mut converged = true;
        for i in 0..n {
            // row i is m[i*n..(i+1)*n]; column i is m[i], m[n+i], ...
            let r: f64 =
                m[i * n..(i + 1) * n].iter().map(|v| v.abs()).sum::<f64>() - m[i * n + i].abs();
            let c: f64 = (0..n).map(|j| m[j * n + i].abs()).sum::<f64>() - m[i * n + i].abs();
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let total = c + r;
            if !total.is_finite() {
                continue;
            }
            // at most ~2100 halvings or doublings span the exponent range of f64
            let mut f: f64 = 1.0;
            let (mut c2, mut r2) = (c, r);
            for _ in 0..2200 {
                if c2 >= r2 / 2.0 {
                    break;
                }
                c2 *= 2.0;
                r2 /= 2.0;
                f *= 2.0;
            }
            for _ in 0..2200 {
                if c2 < r2 * 2.0 {
                    break;
                }
                c2 /= 2.0;
                r2 *= 2.0;
                f /= 2.0;
            }
            if !(f.is_finite() && f > 0.0) {
                continue;
            }
            if c2 + r2 < 0.95 * total {
                converged = false;
                d[i] *= f;
                // B = D^{-1} A D: column i times f, row i divided by f
                for j in 0..n {
                    m[j * n + i] *= f;
                }
                for v in &mut m[i * n..(i + 1) * n] {
                    *v /= f;
                }
            }
        }
        if converged {
            break;
        }
    }
}

/// Reusable buffers for $e^{At}v$ on row-major $n\times n$ matrices: [`ExpmWork::prepare`] forms
/// the balanced, scaled degree-13 Padé factor of $At$ once, [`ExpmWork::apply`] then costs a few
/// triangular solves per vector. No allocation after [`ExpmWork::new`].
#[derive(Debug, Clone)]
pub(crate) struct ExpmWork {
    n: usize,
    m: Vec<f64>,
    m2: Vec<f64>,
    m4: Vec<f64>,
    m6: Vec<f64>,
    t1: Vec<f64>,
    t2: Vec<f64>,
    u: Vec<f64>,
    /// $V + U$, row-major; after [`ExpmWork::prepare`] the ratio $r = (V - U)^{-1}(V + U)$,
    /// squared $s - 4$ times when $s > 4$.
    num: Vec<f64>,
    /// LU factor of $V - U$.
    lu: Vec<f64>,
    piv: Vec<usize>,
    /// Balancing diagonal $D$ (powers of two) and its reciprocals (exact).
    d: Vec<f64>,
    dinv: Vec<f64>,
    y: Vec<f64>,
    buf: Vec<f64>,
    s: i32,
    fixed_balance: bool,
    /// The time of the last successful [`ExpmWork::prepare`] (NaN before the first).
    t: f64,
    /// What [`ExpmWork::adjoint_frechet`] differentiates: the ratio $r$ before any squaring,
    /// and the polynomial parts $W_1 = b_{13}M_6 + b_{11}M_4 + b_9M_2$,
    /// $W = M_6W_1 + b_7M_6 + b_5M_4 + b_3M_2 + b_1I$ (so $U = MW$) and
    /// $Z_1 = b_{12}M_6 + b_{10}M_4 + b_8M_2$ of $V$.
    ratio: Vec<f64>,
    w1: Vec<f64>,
    w: Vec<f64>,
    z1: Vec<f64>,
    /// Work space of the adjoint, and the powers $R^kx$ of its low-rank route ($16n$).
    l: [Vec<f64>; 5],
    powers: Vec<f64>,
}

impl ExpmWork {
    pub(crate) fn new(n: usize) -> Self {
        let z = vec![0.0; n * n];
        ExpmWork {
            n,
            m: z.clone(),
            m2: z.clone(),
            m4: z.clone(),
            m6: z.clone(),
            t1: z.clone(),
            t2: z.clone(),
            u: z.clone(),
            num: z.clone(),
            lu: z,
            piv: vec![0; n],
            d: vec![1.0; n],
            dinv: vec![1.0; n],
            y: vec![0.0; n],
            buf: vec![0.0; n],
            s: 0,
            fixed_balance: false,
            t: f64::NAN,
            ratio: vec![0.0; n * n],
            w1: vec![0.0; n * n],
            w: vec![0.0; n * n],
            z1: vec![0.0; n * n],
            l: std::array::from_fn(|_| vec![0.0; n * n]),
            powers: vec![0.0; 16 * n],
        }
    }

    /// Balances once, on the row-major `a`, and keeps that $D$ for every later
    /// [`ExpmWork::prepare`]. $D$ only conditions the problem: the scaling is chosen from the norm
    /// of the matrix actually balanced, so the Padé error bound holds for any $D$; the masses and
    /// tyre rates that make $A$ unbalanced do not change with the springs and dampers.
    pub(crate) fn fix_balance(&mut self, a: &[f64]) {
        let n = self.n;
        self.m.copy_from_slice(&a[..n * n]);
        balance_rows(&mut self.m, n, &mut self.d);
        for (r, &d) in self.dinv.iter_mut().zip(&self.d) {
            *r = 1.0 / d;
        }
        self.fixed_balance = true;
    }

    /// Whether [`Self::fix_balance`] fixed the balancing.
    pub(crate) fn has_fixed_balance(&self) -> bool {
        self.fixed_balance
    }

    /// Forms the factor of $e^{At}$ for the row-major `a` and `t > 0`.
    pub(crate) fn prepare(&mut self, a: &[f64], t: f64) -> Result<(), ResponseError> {
        let n = self.n;
        self.t = f64::NAN;
        if !a[..n * n].iter().all(|v| v.is_finite()) {
            return Err(ResponseError::NotFinite {
                quantity: "the state matrix A",
            });
        }
        self.m.copy_from_slice(&a[..n * n]);
        if self.fixed_balance {
            // B = D^{-1} A D with the fixed D: a similarity, exact in binary floating point
            for i in 0..n {
                for j in 0..n {
                    self.m[i * n + j] *= self.d[j] * self.dinv[i];
                }
            }
        } else {
            balance_rows(&mut self.m, n, &mut self.d);
            for (r, &d) in self.dinv.iter_mut().zip(&self.d) {
                *r = 1.0 / d;
            }
        }
        for v in &mut self.m {
            *v *= t;
        }
        let norm1 = (0..n)
            .map(|j| (0..n).map(|i| self.m[i * n + j].abs()).sum::<f64>())
            .fold(0.0, f64::max);
        if !norm1.is_finite() {
            return Err(ResponseError::NotFinite { quantity: "A t_d" });
        }
        let s = if norm1 > THETA_13 {
            (norm1 / THETA_13).log2().ceil() as i32
        } else {
            0
        };
        if s > 0 {
            let scale = 2f64.powi(-s);
            for v in &mut self.m {
                *v *= scale;
            }
        }
        self.s = s;
        self.pade13();
        lu_factor_into(&mut self.lu, n, &mut self.piv)?;
        // r = (V - U)^{-1}(V + U) as a matrix (one solve with n right-hand sides), then
        // s - 4 squarings when s > 4: at most 16 products with a vector remain.
        lu_solve_rows(&self.lu, &self.piv, n, &mut self.num);
        self.ratio.copy_from_slice(&self.num);
        self.t = t;
        for _ in 0..(s - 4).max(0) {
            matmul_into(&self.num, &self.num, &mut self.t2, n);
            std::mem::swap(&mut self.num, &mut self.t2);
        }
        Ok(())
    }

    /// $U$ and $V$ of the degree-13 Padé approximant $r_{13}(M) = (V - U)^{-1}(V + U)$ of the
    /// prepared `m`: `num` $= V + U$ and `lu` $= V - U$ (before factorisation).
    fn pade13(&mut self) {
        let n = self.n;
        matmul_into(&self.m, &self.m, &mut self.m2, n);
        matmul_into(&self.m2, &self.m2, &mut self.m4, n);
        matmul_into(&self.m4, &self.m2, &mut self.m6, n);
        // U = M [M6 (b13 M6 + b11 M4 + b9 M2) + b7 M6 + b5 M4 + b3 M2 + b1 I]
        self.even_part(13);
        self.w1.copy_from_slice(&self.t1);
        self.w.copy_from_slice(&self.t2);
        matmul_into(&self.m, &self.t2, &mut self.u, n);
        // V = M6 (b12 M6 + b10 M4 + b8 M2) + b6 M6 + b4 M4 + b2 M2 + b0 I
        self.even_part(12);
        self.z1.copy_from_slice(&self.t1);
        for k in 0..n * n {
            self.num[k] = self.t2[k] + self.u[k];
            self.lu[k] = self.t2[k] - self.u[k];
        }
    }

    /// `t2` $= M_6(b_{d}M_6 + b_{d-2}M_4 + b_{d-4}M_2) + b_{d-6}M_6 + b_{d-8}M_4 + b_{d-10}M_2
    /// + b_{d-12}I$ for $d$ = 13 (the bracket of $U$) or 12 ($V$).
    fn even_part(&mut self, d: usize) {
        let n = self.n;
        let b = |k: usize| B13[d - k];
        for k in 0..n * n {
            self.t1[k] = b(0) * self.m6[k] + b(2) * self.m4[k] + b(4) * self.m2[k];
        }
        matmul_into(&self.m6, &self.t1, &mut self.t2, n);
        for k in 0..n * n {
            self.t2[k] += b(6) * self.m6[k] + b(8) * self.m4[k] + b(10) * self.m2[k];
        }
        for i in 0..n {
            self.t2[i * n + i] += b(12);
        }
    }

    /// `out` $= e^{At}v$ with the factor of the last [`ExpmWork::prepare`].
    pub(crate) fn apply(&mut self, v: &[f64], out: &mut [f64]) -> Result<(), ResponseError> {
        let n = self.n;
        // y = D^{-1} v, then r^(2^s) y, then D y
        for i in 0..n {
            self.y[i] = v[i] * self.dinv[i];
        }
        let apps = 1usize << self.s.clamp(0, 4);
        for _ in 0..apps {
            for (b, row) in self.buf.iter_mut().zip(self.num.chunks_exact(n)) {
                *b = dot(row, &self.y);
            }
            std::mem::swap(&mut self.y, &mut self.buf);
        }
        if !self.y.iter().all(|x| x.is_finite()) {
            return Err(ResponseError::NotFinite {
                quantity: "e^(A t_d) b",
            });
        }
        for i in 0..n {
            out[i] = self.y[i] * self.d[i];
        }
        Ok(())
    }

    /// `out` $= (e^{At})^Tv = D^{-1}(r^T)^{2^s}Dv$ with the factor of the last prepare.
    pub(crate) fn apply_transpose(
        &mut self,
        v: &[f64],
        out: &mut [f64],
    ) -> Result<(), ResponseError> {
        let n = self.n;
        for i in 0..n {
            self.y[i] = v[i] * self.d[i];
        }
        let apps = 1usize << self.s.clamp(0, 4);
        for _ in 0..apps {
            self.buf.fill(0.0);
            for (row, &yr) in self.num.chunks_exact(n).zip(&self.y) {
                for (b, &x) in self.buf.iter_mut().zip(row) {
                    *b += x * yr;
                }
            }
            std::mem::swap(&mut self.y, &mut self.buf);
        }
        if !self.y.iter().all(|x| x.is_finite()) {
            return Err(ResponseError::NotFinite {
                quantity: "e^(A^T t_d) v",
            });
        }
        for i in 0..n {
            out[i] = self.y[i] * self.dinv[i];
        }
        Ok(())
    }

    /// The time $t$ of the last successful [`ExpmWork::prepare`] (NaN before the first).
    pub(crate) fn prepared_time(&self) -> f64 {
        self.t
    }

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
    /// About 16 products of $n\times n$ matrices, against the $2n\times2n$ block exponential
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
        let (pairs, steps) = (left.len() / self.n.max(1), 1usize << self.s.clamp(0, 30));
        // the cheaper route for the squarings: 3N n^2 per factor against (3s - 1) n^3
        let low_rank =
            self.s <= 4 && 3 * pairs * steps <= (3 * self.s as usize).saturating_sub(1) * self.n;
        self.adjoint_frechet_via(left, right, out, low_rank)
    }

    /// [`Self::adjoint_frechet`] by the chosen route for the squarings (`low_rank` needs
    /// $s \le 4$).
    fn adjoint_frechet_via(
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
            let (a, c) = (&mut self.powers, &mut self.buf);
            for p in 0..pairs {
                for i in 0..n {
                    a[i] = left[p * n + i] * self.dinv[i];
                    c[i] = right[p * n + i] * self.d[i];
                }
                for k in 1..steps {
                    let (done, next) = a.split_at_mut(k * n);
                    let prev = &done[(k - 1) * n..];
                    for (o, row) in next[..n].iter_mut().zip(self.ratio.chunks_exact(n)) {
                        *o = dot(row, prev);
                    }
                }
                for m in 0..steps {
                    let ak = &a[(steps - 1 - m) * n..(steps - m) * n];
                    for (i, &av) in ak.iter().enumerate() {
                        if av != 0.0 {
                            for (gv, &cv) in g[i * n..(i + 1) * n].iter_mut().zip(c.iter()) {
                                *gv += av * cv;
                            }
                        }
                    }
                    if m + 1 < steps {
                        // c <- R^T c
                        self.y.fill(0.0);
                        for (row, &cr) in self.ratio.chunks_exact(n).zip(c.iter()) {
                            for (o, &r) in self.y.iter_mut().zip(row) {
                                *o += r * cr;
                            }
                        }
                        c.copy_from_slice(&self.y);
                    }
                }
            }
        } else {
            for p in 0..pairs {
                for i in 0..n {
                    let li = left[p * n + i] * self.dinv[i];
                    if li != 0.0 {
                        for j in 0..n {
                            g[i * n + j] += li * right[p * n + j] * self.d[j];
                        }
                    }
                }
            }
            rp.copy_from_slice(&self.ratio);
            for step in 0..self.s {
                matmul_into(g, rp, x, n);
                matmul_into(rp, g, y, n);
                for k in 0..nn {
                    g[k] = x[k] + y[k];
                }
                if step + 1 < self.s {
                    matmul_into(rp, rp, x, n);
                    std::mem::swap(rp, x);
                }
            }
        }
        // the polynomials' derivatives in the direction Gamma; rp, x, y, z are free
        // L2 = M G + G M (into rp), L4 = M2 L2 + L2 M2 (into x)
        let (m, m2, m4, m6) = (&self.m, &self.m2, &self.m4, &self.m6);
        // the products with M itself by its structure when it has that of a second-order state
        let half = state_half(m, n);
        let left = |a: &[f64], b: &[f64], c: &mut [f64]| match half {
            Some(h) => matmul_state_left(a, b, c, h),
            None => matmul_into(a, b, c, n),
        };
        let right = |a: &[f64], b: &[f64], c: &mut [f64]| match half {
            Some(h) => matmul_state_right(a, b, c, h),
            None => matmul_into(a, b, c, n),
        };
        left(m, g, y);
        right(g, m, z);
        sum2(rp, y, z);
        matmul_into(m2, rp, y, n);
        matmul_into(rp, m2, z, n);
        sum2(x, y, z);
        // L6 = M4 L2 + L4 M2 (into t1)
        let l6 = &mut self.t1;
        matmul_into(m4, rp, y, n);
        matmul_into(x, m2, z, n);
        sum2(l6, y, z);
        let b = |k: usize| B13[k];
        // L_W = L6 W1 + M6 L_W1 + L_W2, L_W1 = b13 L6 + b11 L4 + b9 L2, L_W2 = b7 L6 + b5 L4 + b3 L2
        lin3(z, [b(13), b(11), b(9)], [l6, x, rp]);
        matmul_into(m6, z, y, n);
        matmul_into(l6, &self.w1, z, n);
        add_lin3(y, z, [b(7), b(5), b(3)], [l6, x, rp]);
        // L_U = G W + M L_W (into u)
        let lu_ = &mut self.u;
        left(m, y, z);
        matmul_into(g, &self.w, lu_, n);
        for (l, &v) in lu_.iter_mut().zip(z.iter()) {
            *l += v;
        }
        // L_V = L6 Z1 + M6 L_Z1 + L_Z2, L_Z1 = b12 L6 + b10 L4 + b8 L2, L_Z2 = b6 L6 + b4 L4 + b2 L2
        lin3(z, [b(12), b(10), b(8)], [l6, x, rp]);
        matmul_into(m6, z, y, n);
        matmul_into(l6, &self.z1, z, n);
        add_lin3(y, z, [b(6), b(4), b(2)], [l6, x, rp]);
        // L_r = (V - U)^-1 (L_V + L_U - (L_V - L_U) r)
        for ((xv, &yv), &lv) in x.iter_mut().zip(y.iter()).zip(lu_.iter()) {
            *xv = yv - lv;
        }
        matmul_into(x, &self.ratio, z, n);
        for (((gv, &yv), &lv), &zv) in g.iter_mut().zip(y.iter()).zip(lu_.iter()).zip(z.iter()) {
            *gv = yv + lv - zv;
        }
        lu_solve_rows(&self.lu, &self.piv, n, g);
        let scale = self.t * 2f64.powi(-self.s);
        for i in 0..n {
            for j in 0..n {
                out[i * n + j] = scale * g[i * n + j] * self.d[i] * self.dinv[j];
            }
        }
        if out[..nn].iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(not_finite)
        }
    }

    /// The full $e^{At}$ (row-major, into `out`) with the factor of the last prepare.
    pub(crate) fn matrix(&mut self, out: &mut [f64]) {
        let n = self.n;
        // `num` holds r^(2^max(s-4, 0)); the remaining squarings
        self.t1.copy_from_slice(&self.num);
        for _ in 0..self.s.clamp(0, 4) {
            matmul_into(&self.t1, &self.t1, &mut self.t2, n);
            std::mem::swap(&mut self.t1, &mut self.t2);
        }
        // undo the balancing: e^A = D e^B D^{-1}
        for i in 0..n {
            for j in 0..n {
                out[i * n + j] = self.t1[i * n + j] * self.d[i] * self.dinv[j];
            }
        }
    }
}

/// $h$ when the row-major $n\times n$ `m` has the structure of a (balanced, scaled) second-order
/// state matrix, $\begin{bmatrix}0 & T\\ P & Q\end{bmatrix}$ with $T$ diagonal and $n = 2h$.
fn state_half(m: &[f64], n: usize) -> Option<usize> {
    let h = n / 2;
    let structured = n.is_multiple_of(2)
        && (0..h).all(|i| {
            (0..h).all(|j| m[i * n + j] == 0.0) && (0..h).all(|j| j == i || m[i * n + h + j] == 0.0)
        });
    structured.then_some(h)
}

/// `out` $= x + y$ elementwise.
fn sum2(out: &mut [f64], x: &[f64], y: &[f64]) {
    for ((o, &a), &b) in out.iter_mut().zip(x).zip(y) {
        *o = a + b;
    }
}

/// `out` $= c_0x_0 + c_1x_1 + c_2x_2$ elementwise.
fn lin3(out: &mut [f64], c: [f64; 3], x: [&[f64]; 3]) {
    for (((o, &a), &b), &d) in out.iter_mut().zip(x[0]).zip(x[1]).zip(x[2]) {
        *o = c[0] * a + c[1] * b + c[2] * d;
    }
}

/// `out` $\mathrel{+}= w + c_0x_0 + c_1x_1 + c_2x_2$ elementwise.
fn add_lin3(out: &mut [f64], w: &[f64], c: [f64; 3], x: [&[f64]; 3]) {
    for ((((o, &v), &a), &b), &d) in out.iter_mut().zip(w).zip(x[0]).zip(x[1]).zip(x[2]) {
        *o += v + c[0] * a + c[1] * b + c[2] * d;
    }
}

/// The full matrix exponential $e^{A}$ by the same balanced scaling and squaring (used for the
/// block matrices of Fréchet derivatives in the gradients).
///
/// # Errors
/// [`ResponseError::NotFinite`] for non-finite input or result.
pub fn expm(a: &DMatrix<f64>) -> Result<DMatrix<f64>, ResponseError> {
    let n = a.nrows();
    let mut work = ExpmWork::new(n);
    work.prepare(&row_major(a), 1.0)?;
    let mut out = vec![0.0; n * n];
    work.matrix(&mut out);
    if out.iter().all(|x| x.is_finite()) {
        Ok(DMatrix::from_row_slice(n, n, &out))
    } else {
        Err(ResponseError::NotFinite {
            quantity: "the matrix exponential",
        })
    }
}

/// $e^{At}v$ for a square `a`, time `t >= 0` and vector `v`.
///
/// # Errors
/// [`ResponseError::BadDelay`] for a negative or non-finite `t`; [`ResponseError::Singular`] if
/// the Padé denominator is singular (not for finite input).
pub fn expm_action(
    a: &DMatrix<f64>,
    t: f64,
    v: &DVector<f64>,
) -> Result<DVector<f64>, ResponseError> {
    if !(t.is_finite() && t >= 0.0) {
        return Err(ResponseError::BadDelay { value: t });
    }
    if t == 0.0 {
        return Ok(v.clone());
    }
    let n = a.nrows();
    let mut work = ExpmWork::new(n);
    work.prepare(&row_major(a), t)?;
    let mut out = vec![0.0; n];
    work.apply(v.as_slice(), &mut out)?;
    Ok(DVector::from_vec(out))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expm_action_matches_nalgebra() {
        // A lightly damped oscillator pair with stiff coupling, like a tyre row.
        #[rustfmt::skip]
        let a = DMatrix::from_row_slice(4, 4, &[
            0.0, 0.0, 1.0, 0.0,
            0.0, 0.0, 0.0, 1.0,
            -4000.0, 60.0, -50.0, 40.0,
            25.0, -30.0, 3.0, -4.0,
        ]);
        let v = DVector::from_vec(vec![1.0, -2.0, 0.5, 3.0]);
        for t in [0.0, 1e-4, 0.01, 0.1, 0.5, 2.6, 20.0] {
            let ours = expm_action(&a, t, &v).unwrap();
            let reference = (&a * t).exp() * &v;
            let err = (&ours - &reference).norm() / reference.norm().max(1e-300);
            assert!(err < 1e-12, "t = {t}: relative error {err:e}");
        }
    }

    #[test]
    fn expm_matches_nalgebra_on_a_block_matrix() {
        #[rustfmt::skip]
        let a = DMatrix::from_row_slice(4, 4, &[
            0.0, 0.0, 1.0, 0.0,
            0.0, 0.0, 0.0, 1.0,
            -4000.0, 60.0, -50.0, 40.0,
            25.0, -30.0, 3.0, -4.0,
        ]) * 0.1;
        let mut big = DMatrix::zeros(8, 8);
        big.view_mut((0, 0), (4, 4)).copy_from(&a);
        big.view_mut((4, 4), (4, 4)).copy_from(&a);
        big.view_mut((0, 4), (4, 4))
            .copy_from(&DMatrix::from_fn(4, 4, |i, j| (i as f64 - j as f64) * 0.3));
        let ours = expm(&big).unwrap();
        let reference = big.exp();
        assert!((&ours - &reference).norm() < 1e-12 * reference.norm());
    }

    /// The adjoint Fréchet derivative against nalgebra's exponential of the block matrix
    /// [[At, dA t], [0, At]], whose top-right block is the derivative of e^{At} in the direction
    /// dA: tr(E L) must equal tr(G dA), at times needing no, a few and more than four squarings (s = 0, 2, 4 and 7).
    #[test]
    fn adjoint_frechet_matches_the_block_exponential() {
        #[rustfmt::skip]
        let a = DMatrix::from_row_slice(4, 4, &[
            0.0, 0.0, 1.0, 0.0,
            0.0, 0.0, 0.0, 1.0,
            -4000.0, 60.0, -50.0, 40.0,
            25.0, -30.0, 3.0, -4.0,
        ]);
        // E = l1 r1^T + l2 r2^T
        let (l1, r1) = (
            DVector::from_vec(vec![1.0, -2.0, 0.5, 3.0]),
            DVector::from_vec(vec![0.3, 1.0, -1.5, 2.0]),
        );
        let (l2, r2) = (
            DVector::from_vec(vec![-0.7, 0.0, 2.0, 1.0]),
            DVector::from_vec(vec![1.0, 0.4, 0.0, -1.0]),
        );
        let e = &l1 * r1.transpose() + &l2 * r2.transpose();
        let left: Vec<f64> = l1.iter().chain(l2.iter()).copied().collect();
        let right: Vec<f64> = r1.iter().chain(r2.iter()).copied().collect();
        let da = DMatrix::from_fn(4, 4, |i, j| ((2 * i + 3 * j) % 5) as f64 * 0.7 - 1.1);
        for (t, balanced) in [(1e-3, false), (0.1, true), (0.5, false), (3.0, true)] {
            let mut work = ExpmWork::new(4);
            if balanced {
                work.fix_balance(&row_major(&a));
            }
            work.prepare(&row_major(&a), t).unwrap();
            let mut g = vec![0.0; 16];
            let few_squarings = work.s <= 4;
            let mut by = |low_rank: bool| {
                work.adjoint_frechet_via(&left, &right, &mut g, low_rank)
                    .unwrap();
                (0..4)
                    .flat_map(|i| (0..4).map(move |j| (i, j)))
                    .map(|(i, j)| g[i * 4 + j] * da[(j, i)])
                    .sum::<f64>()
            };
            let (ours, low_rank) = (by(false), by(few_squarings));
            let mut big = DMatrix::zeros(8, 8);
            big.view_mut((0, 0), (4, 4)).copy_from(&(&a * t));
            big.view_mut((4, 4), (4, 4)).copy_from(&(&a * t));
            big.view_mut((0, 4), (4, 4)).copy_from(&(&da * t));
            let l = big.exp().view((0, 4), (4, 4)).into_owned();
            let reference = (&e * &l).trace();
            let size = e.norm() * l.norm();
            for (route, value) in [("doubling", ours), ("low-rank", low_rank)] {
                assert!(
                    (value - reference).abs() < 1e-12 * size,
                    "t = {t} (s = {}), {route}: {value} against {reference}",
                    work.s
                );
            }
        }
    }

    #[test]
    fn transposed_action_matches_nalgebra() {
        #[rustfmt::skip]
        let a = DMatrix::from_row_slice(4, 4, &[
            0.0, 0.0, 1.0, 0.0,
            0.0, 0.0, 0.0, 1.0,
            -4000.0, 60.0, -50.0, 40.0,
            25.0, -30.0, 3.0, -4.0,
        ]);
        let v = DVector::from_vec(vec![1.0, -2.0, 0.5, 3.0]);
        for t in [1e-3, 0.1, 3.0] {
            let mut work = ExpmWork::new(4);
            work.fix_balance(&row_major(&a));
            work.prepare(&row_major(&a), t).unwrap();
            let mut out = vec![0.0; 4];
            work.apply_transpose(v.as_slice(), &mut out).unwrap();
            let reference = (&a * t).exp().transpose() * &v;
            let err = (DVector::from_vec(out) - &reference).norm() / reference.norm();
            assert!(err < 1e-12, "t = {t}: relative error {err:e}");
        }
    }

    #[test]
    fn balancing_is_a_similarity_with_powers_of_two() {
        let a = DMatrix::from_row_slice(3, 3, &[1.0, 1e4, 0.0, 1e-4, 2.0, 3e3, 0.0, 1e-3, 3.0]);
        let (b, d) = balance(&a);
        for i in 0..3 {
            assert!(d[i].log2().fract().abs() < f64::EPSILON);
            for j in 0..3 {
                let expected = a[(i, j)] * d[j] / d[i];
                assert!((b[(i, j)] - expected).abs() <= 1e-15 * expected.abs());
            }
        }
        assert!(b.norm() < a.norm());
    }

    #[test]
    fn rejects_bad_times() {
        let a = DMatrix::identity(2, 2);
        let v = DVector::from_element(2, 1.0);
        assert!(matches!(
            expm_action(&a, -1.0, &v),
            Err(ResponseError::BadDelay { .. })
        ));
        assert!(matches!(
            expm_action(&a, f64::NAN, &v),
            Err(ResponseError::BadDelay { .. })
        ));
    }
}
