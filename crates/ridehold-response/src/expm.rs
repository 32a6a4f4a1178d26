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

use crate::linalg::{dot, lu_factor_into, lu_solve_rows, matmul_into, matmul_state_left};
use crate::simd::vectorized;
use crate::ResponseError;
use frechet::state_half;

mod blocks;
mod frechet;

pub(crate) use blocks::BlockExpm;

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
    /// The squares $q^2, q^4, \dots, q^{2^{\min(s,4)}}$ of `num` ($q = r$ for $s \le 4$, the
    /// adjoint's doubling reuses them), the last the whole balanced, scaled exponential
    /// $r^{2^s}$, when [`Self::expect_applications`] formed them for the factor of the last
    /// prepare (`power_ready`).
    squares: Vec<f64>,
    power_ready: bool,
    /// $h$ when the prepared `m` has the structure of a second-order state
    /// ([`frechet::state_half`]): its products with $M$ take the structured kernels, in the
    /// Padé factor and in its adjoint.
    half: Option<usize>,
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
            squares: vec![0.0; 4 * n * n],
            power_ready: false,
            half: None,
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
        self.power_ready = false;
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
            squarings(norm1 / THETA_13)
        } else {
            0
        };
        if s > 0 {
            // 2^-s, exact (s <= 1022 for a finite norm)
            let scale = f64::from_bits(((1023 - s) as u64) << 52);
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
        // the products with M itself by its structure when it has that of a second-order
        // state (half the work: the same sums, the skipped terms being exact zeros)
        self.half = state_half(&self.m, n);
        let half = self.half;
        let left = |a: &[f64], b: &[f64], c: &mut [f64]| match half {
            Some(h) => matmul_state_left(a, b, c, h),
            None => matmul_into(a, b, c, n),
        };
        left(&self.m, &self.m, &mut self.m2);
        matmul_into(&self.m2, &self.m2, &mut self.m4, n);
        matmul_into(&self.m4, &self.m2, &mut self.m6, n);
        // U = M [M6 (b13 M6 + b11 M4 + b9 M2) + b7 M6 + b5 M4 + b3 M2 + b1 I]
        self.even_part(13);
        self.w1.copy_from_slice(&self.t1);
        self.w.copy_from_slice(&self.t2);
        left(&self.m, &self.t2, &mut self.u);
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

    /// Forms the whole $r^{2^s}$ for the factor of the last prepare when `count` more
    /// products with vectors are to come (and an adjoint Fréchet derivative with `count`
    /// factors) and the squarings it costs ($n^3$ each) cost less than the
    /// $2^{\min(s,4)} - 1$ extra products with a vector ($n^2$ each) that every
    /// [`Self::apply`] or [`Self::apply_transpose`] saves then: the gradient's many delayed
    /// terms. The squarings it costs are $\min(s, 4)$, or one when that derivative takes its
    /// doubling route with $s \le 4$, which forms the first $s - 1$ of them anyway
    /// ([`Self::adjoint_frechet`]). The value is unchanged to rounding (the same powers of $r$).
    pub(crate) fn expect_applications(&mut self, count: usize) {
        let n = self.n;
        let squarings = self.s.clamp(0, 4) as usize;
        // the doubling reuses these squares only for s <= 4 (above, `num` is already squared)
        let extra = if self.s <= 4 && !self.frechet_low_rank(count) {
            1
        } else {
            squarings
        };
        if self.power_ready
            || !self.t.is_finite()
            || squarings == 0
            || count * ((1 << squarings) - 1) <= extra * n
        {
            return;
        }
        let nn = n * n;
        matmul_into(&self.num, &self.num, &mut self.squares[..nn], n);
        for k in 1..squarings {
            let (done, next) = self.squares.split_at_mut(k * nn);
            let previous = &done[(k - 1) * nn..];
            matmul_into(previous, previous, &mut next[..nn], n);
        }
        self.power_ready = true;
    }

    /// `out` $= e^{At}v$ with the factor of the last [`ExpmWork::prepare`].
    pub(crate) fn apply(&mut self, v: &[f64], out: &mut [f64]) -> Result<(), ResponseError> {
        let n = self.n;
        // y = D^{-1} v, then r^(2^s) y, then D y
        for i in 0..n {
            self.y[i] = v[i] * self.dinv[i];
        }
        let (apps, matrix) = match formed(&self.squares, self.power_ready, self.s, n, 0) {
            Some(p) => (1, p),
            None => (1usize << self.s.clamp(0, 4), &self.num[..]),
        };
        for _ in 0..apps {
            for (b, row) in self.buf.iter_mut().zip(matrix.chunks_exact(n)) {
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
        let work = self;
        vectorized!('a; work: &'a mut ExpmWork, v: &'a [f64], out: &'a mut [f64]
            => Result<(), ResponseError>, work.apply_transpose_body(v, out))
    }

    /// [`Self::apply_transpose`]'s body, inlined into its dispatched copy.
    #[inline(always)]
    fn apply_transpose_body(&mut self, v: &[f64], out: &mut [f64]) -> Result<(), ResponseError> {
        let n = self.n;
        for i in 0..n {
            self.y[i] = v[i] * self.d[i];
        }
        let (apps, matrix) = match formed(&self.squares, self.power_ready, self.s, n, 0) {
            Some(p) => (1, p),
            None => (1usize << self.s.clamp(0, 4), &self.num[..]),
        };
        match n {
            8 => transpose_applications::<8>(matrix, &mut self.y, apps),
            6 => transpose_applications::<6>(matrix, &mut self.y, apps),
            14 => transpose_applications::<14>(matrix, &mut self.y, apps),
            _ => {
                for _ in 0..apps {
                    self.buf.fill(0.0);
                    for (row, &yr) in matrix.chunks_exact(n).zip(&self.y) {
                        for (b, &x) in self.buf.iter_mut().zip(row) {
                            *b = f64::mul_add(x, yr, *b);
                        }
                    }
                    std::mem::swap(&mut self.y, &mut self.buf);
                }
            }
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

/// `y` $\leftarrow (M^T)^{\text{apps}}y$ for the row-major $S\times S$ `matrix` $M$ at a size known
/// at compile time, in registers: each application the sum of $M$'s rows scaled by $y$'s
/// entries, the same operations in the same order as [`ExpmWork::apply_transpose`]'s loop for
/// any size.
#[inline(always)]
fn transpose_applications<const S: usize>(matrix: &[f64], y: &mut [f64], apps: usize) {
    let m = &matrix[..S * S];
    let mut x = [0.0; S];
    x.copy_from_slice(&y[..S]);
    for _ in 0..apps {
        let mut b = [0.0; S];
        for r in 0..S {
            let yr = x[r];
            for j in 0..S {
                b[j] = f64::mul_add(m[r * S + j], yr, b[j]);
            }
        }
        x = b;
    }
    y[..S].copy_from_slice(&x);
}

/// $\lceil\log_2 x\rceil$ for a finite $x > 1$, from the bits: the exponent of $x$, plus one
/// unless $x$ is a power of two (exact, where `x.log2().ceil()` can round a value just above a
/// power of two down to it).
fn squarings(x: f64) -> i32 {
    let bits = x.to_bits();
    let exponent = ((bits >> 52) & 0x7ff) as i32 - 1023;
    if bits & ((1u64 << 52) - 1) == 0 {
        exponent
    } else {
        exponent + 1
    }
}

/// What [`ExpmWork::expect_applications`] formed: $q^{2^k}$ ($q$ = `num`) for
/// $1 \le k \le \min(s, 4)$, and for `k = 0` the last, the whole balanced, scaled exponential;
/// `None` when it formed nothing or `k` is out of range.
#[inline(always)]
fn formed(squares: &[f64], ready: bool, s: i32, n: usize, k: usize) -> Option<&[f64]> {
    let (nn, top) = (n * n, s.clamp(0, 4) as usize);
    let k = if k == 0 { top } else { k };
    (ready && (1..=top).contains(&k)).then(|| &squares[(k - 1) * nn..k * nn])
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
mod tests;
