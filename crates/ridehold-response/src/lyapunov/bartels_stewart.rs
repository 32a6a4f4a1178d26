use nalgebra::{DMatrix, DVector};
use num_complex::Complex;

use super::SCHUR_MAX_ITERATIONS;
use crate::ResponseError;

/// The real Schur form $A = UTU^T$ of a square matrix: $U$ orthogonal, $T$ upper
/// quasi-triangular with $1\times1$ and $2\times2$ diagonal blocks (nalgebra's `try_schur`).
#[derive(Debug, Clone)]
pub struct RealSchur {
    u: DMatrix<f64>,
    t: DMatrix<f64>,
    /// Start index and size of each diagonal block.
    blocks: Vec<(usize, usize)>,
}

/// nalgebra's real Schur form of `a`, restarted when the double-shift QR iteration stalls
/// (nalgebra's iteration has no exceptional shifts). The full car with a road cut-off and the
/// weighting filters, 42 states with eigenvalues from 2.5 to 900 rad/s, stalls with the
/// deflation threshold at one ulp: a subdiagonal hovers at the rounding level of the small
/// eigenvalues. The restarts loosen the threshold to 8 and 64 ulps (a backward error still at
/// rounding level, and every result is certified afterwards), then try a Householder
/// similarity $H = I - 2vv^T$ with a fixed dense $v$: $A = HU'T(HU')^T$ from the Schur form
/// $U'TU'^T$ of $HAH$.
///
/// # Errors
/// [`ResponseError::SchurDidNotConverge`] when three restarts stall too.
fn schur_with_restarts(a: &DMatrix<f64>) -> Result<(DMatrix<f64>, DMatrix<f64>), ResponseError> {
    if let Some(s) = a.clone().try_schur(f64::EPSILON, SCHUR_MAX_ITERATIONS) {
        return Ok(s.unpack());
    }
    // a deflation threshold a few ulps looser: a subdiagonal that hovers at the rounding
    // level of a small eigenvalue beside large ones is then deflated
    for factor in [8.0, 64.0] {
        if let Some(s) = a
            .clone()
            .try_schur(factor * f64::EPSILON, SCHUR_MAX_ITERATIONS)
        {
            return Ok(s.unpack());
        }
    }
    let n = a.nrows();
    for seed in 1..=3u32 {
        // a dense unit vector from a fixed sequence (no randomness: results are reproducible)
        let v = DVector::from_fn(n, |i, _| {
            1.0 + ((i as f64 + 1.0) * (0.618_033_988_749_895 * f64::from(seed))).fract()
        });
        let v = &v / v.norm();
        let h = DMatrix::<f64>::identity(n, n) - (&v * v.transpose()) * 2.0;
        let similar = &h * a * &h;
        if let Some(s) = similar.try_schur(f64::EPSILON, SCHUR_MAX_ITERATIONS) {
            let (u, t) = s.unpack();
            return Ok((h * u, t));
        }
    }
    Err(ResponseError::SchurDidNotConverge {
        iterations: SCHUR_MAX_ITERATIONS,
    })
}

/// The real Schur form of `a` with its decoupled states deflated first: a row $i$ whose only
/// entry is its diagonal (a state driven by nothing else, as the road heights of a cut-off are)
/// makes $e_i^T$ a left eigenvector, so with those states $d$ last,
/// $PAP^T = \begin{bmatrix}A_{11} & A_{12}\\ 0 & D\end{bmatrix}$ with $D$ diagonal, and from
/// $A_{11} = U_1T_1U_1^T$ the Schur form is $U = P^T{\rm diag}(U_1, I)$,
/// $T = \begin{bmatrix}T_1 & U_1^TA_{12}\\ 0 & D\end{bmatrix}$. The QR iteration then never sees
/// their repeated eigenvalue: the full car with a cut-off of $10^{-3}$ cycle/m and the
/// weighting filters stalled on its four $-\omega_c$ (issue 35.3).
///
/// # Errors
/// As [`schur_with_restarts`].
fn schur_deflating_decoupled(
    a: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), ResponseError> {
    let n = a.nrows();
    let decoupled: Vec<bool> = (0..n)
        .map(|i| (0..n).all(|j| j == i || a[(i, j)] == 0.0))
        .collect();
    let count = decoupled.iter().filter(|&&d| d).count();
    if count == 0 || count == n {
        return schur_with_restarts(a);
    }
    // the order: coupled states first, decoupled ones last
    let order: Vec<usize> = (0..n)
        .filter(|&i| !decoupled[i])
        .chain((0..n).filter(|&i| decoupled[i]))
        .collect();
    let k = n - count;
    let permuted = DMatrix::from_fn(n, n, |i, j| a[(order[i], order[j])]);
    let (u1, t1) = schur_with_restarts(&permuted.view((0, 0), (k, k)).into_owned())?;
    let mut t = DMatrix::zeros(n, n);
    t.view_mut((0, 0), (k, k)).copy_from(&t1);
    t.view_mut((0, k), (k, count))
        .copy_from(&(u1.transpose() * permuted.view((0, k), (k, count))));
    for d in k..n {
        t[(d, d)] = permuted[(d, d)];
    }
    // U = P^T diag(U_1, I): row order[i] of U is row i of diag(U_1, I)
    let mut u = DMatrix::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            let block = if i < k && j < k {
                u1[(i, j)]
            } else if i == j {
                1.0
            } else {
                0.0
            };
            u[(order[i], j)] = block;
        }
    }
    Ok((u, t))
}

impl RealSchur {
    /// Decomposes `a` with a bounded number of QR iterations.
    ///
    /// # Errors
    /// [`ResponseError::Shape`] for a non-square matrix, [`ResponseError::NotFinite`] when it
    /// holds NaN or infinity, [`ResponseError::SchurDidNotConverge`] when the iterations run out.
    pub fn new(a: &DMatrix<f64>) -> Result<Self, ResponseError> {
        if !a.is_square() {
            return Err(ResponseError::Shape {
                quantity: "A",
                rows: a.nrows(),
                cols: a.ncols(),
                expected_rows: a.nrows(),
                expected_cols: a.nrows(),
            });
        }
        if !a.iter().all(|v| v.is_finite()) {
            return Err(ResponseError::NotFinite {
                quantity: "the state matrix A",
            });
        }
        let (u, t) = schur_deflating_decoupled(a)?;
        let n = t.nrows();
        let mut blocks = Vec::with_capacity(n);
        let mut i = 0;
        while i < n {
            if i + 1 < n && t[(i + 1, i)] != 0.0 {
                blocks.push((i, 2));
                i += 2;
            } else {
                blocks.push((i, 1));
                i += 1;
            }
        }
        Ok(RealSchur { u, t, blocks })
    }

    /// The orthogonal factor $U$.
    pub fn u(&self) -> &DMatrix<f64> {
        &self.u
    }

    /// The quasi-triangular factor $T$.
    pub fn t(&self) -> &DMatrix<f64> {
        &self.t
    }

    /// The eigenvalues of $A$, from the diagonal blocks of $T$.
    pub fn eigenvalues(&self) -> Vec<Complex<f64>> {
        let mut out = Vec::with_capacity(self.t.nrows());
        for &(i, s) in &self.blocks {
            if s == 1 {
                out.push(Complex::new(self.t[(i, i)], 0.0));
            } else {
                let (a, b, c, d) = (
                    self.t[(i, i)],
                    self.t[(i, i + 1)],
                    self.t[(i + 1, i)],
                    self.t[(i + 1, i + 1)],
                );
                let half_trace = 0.5 * (a + d);
                let disc = 0.25 * (a - d) * (a - d) + b * c;
                if disc >= 0.0 {
                    out.push(Complex::new(half_trace + disc.sqrt(), 0.0));
                    out.push(Complex::new(half_trace - disc.sqrt(), 0.0));
                } else {
                    out.push(Complex::new(half_trace, (-disc).sqrt()));
                    out.push(Complex::new(half_trace, -(-disc).sqrt()));
                }
            }
        }
        out
    }

    /// The eigenvalue with the largest real part.
    pub fn rightmost_eigenvalue(&self) -> Complex<f64> {
        self.eigenvalues()
            .into_iter()
            .fold(Complex::new(f64::NEG_INFINITY, 0.0), |m, z| {
                if z.re > m.re {
                    z
                } else {
                    m
                }
            })
    }

    /// `Ok` when every eigenvalue has a real part below $-100\,\varepsilon\|A\|_F$: a margin
    /// that the rounding of the Schur form cannot cross, so that an undamped mode, whose
    /// computed eigenvalues straddle the imaginary axis by rounding, is always reported.
    ///
    /// # Errors
    /// [`ResponseError::Unstable`] with the rightmost eigenvalue when its real part is beyond
    /// the margin on the right; [`ResponseError::StabilityUncertain`] when it is within the
    /// margin, where the sign of the real part is not determined.
    pub fn check_stable(&self) -> Result<(), ResponseError> {
        let z = self.rightmost_eigenvalue();
        let margin = self.stability_margin();
        if z.re < -margin {
            Ok(())
        } else if z.re <= margin {
            Err(ResponseError::StabilityUncertain {
                eigenvalue: z,
                margin,
            })
        } else {
            Err(ResponseError::Unstable { eigenvalue: z })
        }
    }

    /// The rounding margin $100\,\varepsilon\|T\|_F$ \[1/s\] within which the sign of a computed
    /// real part is not determined.
    pub fn stability_margin(&self) -> f64 {
        100.0 * f64::EPSILON * self.t.norm()
    }

    /// Solves $AP + PA^T + Q = 0$ for this $A$ (Bartels-Stewart): $Y = U^T P U$ solves
    /// $TY + YT^T = -U^TQU$, block by block from the bottom right.
    ///
    /// # Errors
    /// [`ResponseError::Unstable`] when $A$ is not asymptotically stable,
    /// [`ResponseError::Shape`] when `q` does not fit.
    #[allow(non_snake_case)]
    pub fn solve_lyapunov(&self, q: &DMatrix<f64>) -> Result<DMatrix<f64>, ResponseError> {
        let n = self.t.nrows();
        if q.nrows() != n || q.ncols() != n {
            return Err(ResponseError::Shape {
                quantity: "Q",
                rows: q.nrows(),
                cols: q.ncols(),
                expected_rows: n,
                expected_cols: n,
            });
        }
        self.check_stable()?;
        self.solve_stable(q)
    }

    /// [`Self::solve_lyapunov`] for a matrix whose stability the caller has certified
    /// otherwise (an augmented system whose spectrum is a certified plant's and fixed stable
    /// filters'): no eigenvalue test, which refuses modes within the rounding margin of the
    /// imaginary axis that the modal certificate accepts.
    ///
    /// # Errors
    /// [`ResponseError::Singular`] when a block's Sylvester equation is singular.
    #[allow(non_snake_case)]
    pub(crate) fn solve_stable(&self, q: &DMatrix<f64>) -> Result<DMatrix<f64>, ResponseError> {
        let n = self.t.nrows();
        let T = &self.t;
        let C = self.u.transpose() * q * &self.u;
        let mut Y = DMatrix::<f64>::zeros(n, n);
        let p = self.blocks.len();
        for kb in (0..p).rev() {
            let (k0, sk) = self.blocks[kb];
            for lb in (kb..p).rev() {
                let (l0, sl) = self.blocks[lb];
                // R = -C_kl - sum_{j>k} T_kj Y_jl - sum_{j>l} Y_kj T_lj^T
                let mut R = -C.view((k0, l0), (sk, sl)).into_owned();
                let kend = k0 + sk;
                if kend < n {
                    R -= T.view((k0, kend), (sk, n - kend)) * Y.view((kend, l0), (n - kend, sl));
                }
                let lend = l0 + sl;
                if lend < n {
                    R -= Y.view((k0, lend), (sk, n - lend))
                        * T.view((l0, lend), (sl, n - lend)).transpose();
                }
                // Small Sylvester: T_kk X + X T_ll^T = R
                small_sylvester(T, (k0, sk), (l0, sl), &R, false, &mut Y)?;
            }
        }
        let mut P = &self.u * Y * self.u.transpose();
        symmetrize(&mut P);
        Ok(P)
    }
}

impl RealSchur {
    /// Solves the adjoint equation $A^TL + LA + W = 0$ with the same factors: $Y = U^TLU$
    /// solves $T^TY + YT = -U^TWU$, block by block from the top left (the transposed order of
    /// the Lyapunov solve), for a matrix whose stability the caller has certified.
    ///
    /// # Errors
    /// [`ResponseError::Shape`] when `w` does not fit; [`ResponseError::Singular`] when a
    /// block's Sylvester equation is singular.
    #[allow(non_snake_case)]
    pub fn solve_adjoint(&self, w: &DMatrix<f64>) -> Result<DMatrix<f64>, ResponseError> {
        let n = self.t.nrows();
        if w.nrows() != n || w.ncols() != n {
            return Err(ResponseError::Shape {
                quantity: "W",
                rows: w.nrows(),
                cols: w.ncols(),
                expected_rows: n,
                expected_cols: n,
            });
        }
        let T = &self.t;
        let C = self.u.transpose() * w * &self.u;
        let mut Y = DMatrix::<f64>::zeros(n, n);
        let p = self.blocks.len();
        for kb in 0..p {
            let (k0, sk) = self.blocks[kb];
            for lb in 0..=kb {
                let (l0, sl) = self.blocks[lb];
                // R = -C_kl - sum_{j<k} T_jk^T Y_jl - sum_{j<l} Y_kj T_jl
                let mut R = -C.view((k0, l0), (sk, sl)).into_owned();
                if k0 > 0 {
                    R -= T.view((0, k0), (k0, sk)).transpose() * Y.view((0, l0), (k0, sl));
                }
                if l0 > 0 {
                    R -= Y.view((k0, 0), (sk, l0)) * T.view((0, l0), (l0, sl));
                }
                // T_kk^T X + X T_ll = R
                small_sylvester(T, (k0, sk), (l0, sl), &R, true, &mut Y)?;
            }
        }
        let mut L = &self.u * Y * self.u.transpose();
        symmetrize(&mut L);
        Ok(L)
    }
}

/// Solves one block equation of Bartels-Stewart, $T_{kk}X + XT_{ll}^T = R$ (or, `transposed`,
/// $T_{kk}^TX + XT_{ll} = R$) for the $1\times1$ or $2\times2$ diagonal blocks at `k` and `l`
/// (start, size), as one small linear system in $\mathrm{vec}\,X$, and writes $X$ and $X^T$ into
/// `y` (the solution is symmetric).
///
/// # Errors
/// [`ResponseError::Singular`] when the small system is.
#[allow(non_snake_case)]
fn small_sylvester(
    T: &DMatrix<f64>,
    (k0, sk): (usize, usize),
    (l0, sl): (usize, usize),
    R: &DMatrix<f64>,
    transposed: bool,
    y: &mut DMatrix<f64>,
) -> Result<(), ResponseError> {
    let t = |i: usize, j: usize| if transposed { T[(j, i)] } else { T[(i, j)] };
    let m = sk * sl;
    let mut S = DMatrix::<f64>::zeros(m, m);
    for c in 0..sl {
        for r in 0..sk {
            let row = c * sk + r;
            for r2 in 0..sk {
                S[(row, c * sk + r2)] += t(k0 + r, k0 + r2);
            }
            for c2 in 0..sl {
                S[(row, c2 * sk + r)] += t(l0 + c, l0 + c2);
            }
        }
    }
    let rhs = DVector::from_iterator(m, R.iter().copied());
    let x = S.lu().solve(&rhs).ok_or(ResponseError::Singular)?;
    for c in 0..sl {
        for r in 0..sk {
            let v = x[c * sk + r];
            y[(k0 + r, l0 + c)] = v;
            y[(l0 + c, k0 + r)] = v;
        }
    }
    Ok(())
}

/// Replaces `p` by $(P + P^T)/2$.
pub(crate) fn symmetrize(p: &mut DMatrix<f64>) {
    let n = p.nrows();
    for i in 0..n {
        for j in (i + 1)..n {
            let v = 0.5 * (p[(i, j)] + p[(j, i)]);
            p[(i, j)] = v;
            p[(j, i)] = v;
        }
    }
}

/// Solves $AP + PA^T + Q = 0$ by Bartels-Stewart on the real Schur form of `a`.
///
/// # Errors
/// [`ResponseError::Unstable`] (with the offending eigenvalue) when `a` is not asymptotically
/// stable; [`ResponseError::SchurDidNotConverge`]; [`ResponseError::Shape`].
pub fn bartels_stewart(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, ResponseError> {
    RealSchur::new(a)?.solve_lyapunov(q)
}
