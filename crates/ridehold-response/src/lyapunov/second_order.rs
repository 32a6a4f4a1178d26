#![allow(clippy::needless_range_loop)] // index loops over small matrices read as the formulas
use nalgebra::DMatrix;

use crate::linalg::{dot, lu_columns_into, lu_factor_into, lu_solve_columns, matmul_into};
use crate::simd::sized;
use crate::ResponseError;

mod cross_check;

/// The relative accuracy that every covariance is certified to, entrywise relative to
/// $\sqrt{P_{ii}P_{jj}}$ (so each output variance to this fraction of
/// $(\sum_i|c_i|\sigma_i)^2$).
///
/// How: one step of iterative refinement estimates the relative error of the reduced unknowns.
/// On the thesis's vehicles it is of order $10^{-15}$. Above [`CROSS_CHECK_ABOVE`] the problem
/// is ill-conditioned, and the refinement does not see rounding in the data of the reduced
/// system ($F$, $H$ and their products), so the equation is solved a second time in
/// mass-normalised coordinates and a rescaled time, which rounds differently; the two solutions
/// must agree to this tolerance, or the result is refused with [`ResponseError::Inaccurate`].
/// Such refusals happen only for models whose time scales span many orders of magnitude (a body
/// of milligrams, a damper of $10^9$ N s/m).
pub const CERTIFIED_TOLERANCE: f64 = 1e-7;

/// The refinement estimate of a factorised solve at or below which a further solve with the same
/// factor inherits the estimate instead of refining (about 45 ulps: the estimate of every
/// thesis vehicle is of order $10^{-15}$).
pub(crate) const INHERIT_BELOW: f64 = 1e-14;

/// The refinement estimate above which a solve is cross-checked (see [`CERTIFIED_TOLERANCE`]).
pub const CROSS_CHECK_ABOVE: f64 = 1e-12;

/// Solves $AP + PA^T + Q = 0$ for the state matrix of a mechanical system with $n$ degrees of
/// freedom, $A = \begin{bmatrix}0 & I\\ -F & -H\end{bmatrix}$, $F = M^{-1}K$, $H = M^{-1}C$,
/// reduced exactly to $n^2$ unknowns.
///
/// With $P = \begin{bmatrix}P_{11} & P_{12}\\ P_{12}^T & P_{22}\end{bmatrix}$ the block equations
/// give $P_{12} = -\tfrac12 Q_{11} + S$ with $S$ skew and $P_{22} = P_{11}F^T + P_{12}H^T - Q_{12}$;
/// what is left are $n(n+1)/2$ symmetric and $n(n-1)/2$ skew equations in the unknowns of
/// $P_{11}$ and $S$:
///
/// $$ FS - SF^T + HP_{11}F^T + FP_{11}H^T = Q_{22} + \tfrac12(FQ_{11} + Q_{11}F^T) + HQ_{11}H^T + HQ_{12} + Q_{12}^TH^T, $$
/// $$ P_{11}F^T - FP_{11} + SH^T + HS = Q_{12} - Q_{12}^T + \tfrac12(Q_{11}H^T - HQ_{11}). $$
///
/// For $n = 4$ that is a $16\times16$ system instead of the direct method's $36\times36$, and no
/// Schur decomposition: this is the fast path of every evaluation (`docs/design.md`).
///
/// It does not test stability: the caller certifies it (a positive-definite solution of a
/// uniquely solvable equation with $Q \succeq 0$ proves $A$ stable), or checks eigenvalues.
///
/// The solution is certified to [`CERTIFIED_TOLERANCE`] (a refinement estimate, and for an
/// ill-conditioned problem a second, differently rounded solve).
///
/// # Errors
/// [`ResponseError::Shape`] when the sizes do not fit, [`ResponseError::Singular`] when the
/// reduced system is singular (an eigenvalue pair with $\lambda_i + \lambda_j = 0$),
/// [`ResponseError::NotFinite`] for non-finite entries, [`ResponseError::Inaccurate`] when the
/// accuracy cannot be certified.
pub fn second_order(
    f: &DMatrix<f64>,
    h: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<DMatrix<f64>, ResponseError> {
    let n = f.nrows();
    for (quantity, m, rows) in [("F", f, n), ("H", h, n), ("Q", q, 2 * n)] {
        if m.shape() != (rows, rows) {
            return Err(ResponseError::Shape {
                quantity,
                rows: m.nrows(),
                cols: m.ncols(),
                expected_rows: rows,
                expected_cols: rows,
            });
        }
    }
    let rows = |m: &DMatrix<f64>| -> Vec<f64> {
        let c = m.ncols();
        (0..m.nrows() * c).map(|k| m[(k / c, k % c)]).collect()
    };
    // coordinates that F and H do not join are solved as separate blocks when Q does not join
    // them either (`blocks.rs`)
    let connected = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .filter(|&(i, j)| f[(i, j)] != 0.0 || h[(i, j)] != 0.0);
    let mut work = super::BlockSecondOrder::new(n, connected);
    let mut p = vec![0.0; 4 * n * n];
    work.solve(&rows(f), &rows(h), &rows(q), &mut p)?;
    Ok(DMatrix::from_row_slice(2 * n, 2 * n, &p))
}

/// The buffers of [`second_order`] for $n$ degrees of freedom, reused between solves: the
/// evaluator's hot path allocates nothing.
#[derive(Debug, Clone)]
pub(crate) struct SecondOrderWork {
    n: usize,
    /// Unknowns: $p_{ij}$ ($i \le j$) first, then $s_{ij}$ ($i < j$); equations in the same order.
    pairs: Vec<(usize, usize)>,
    /// The entries of the reduced matrix that are linear in $F$ (resp. $H$):
    /// `(entry, index into F, sign)`, found once from the structure.
    f_terms: Vec<(usize, usize, f64)>,
    h_terms: Vec<(usize, usize, f64)>,
    q11: Vec<f64>,
    q12: Vec<f64>,
    hq11: Vec<f64>,
    fq11: Vec<f64>,
    hq12: Vec<f64>,
    hq11ht: Vec<f64>,
    p11: Vec<f64>,
    p12: Vec<f64>,
    lhs: Vec<f64>,
    rhs: Vec<f64>,
    piv: Vec<usize>,
    /// The reduced matrix and right-hand side before factorisation, for the residual.
    lhs_copy: Vec<f64>,
    /// The factor rearranged for column-oriented solves (`linalg::lu_columns_into`).
    lhs_columns: Vec<f64>,
    rhs_copy: Vec<f64>,
    correction: Vec<f64>,
    /// The a-posteriori relative error estimate of the last solve.
    error_estimate: f64,
    /// Whether an ill-conditioned solve is cross-checked (not inside the cross-check itself).
    cross_check_allowed: bool,
    /// Whether `lhs` and `piv` hold the factor of the last successful solve, and that solve's
    /// refinement estimate.
    factored: bool,
    factor_estimate: f64,
    /// The coordinate scaling $D$ of the cross-check.
    scaling: Vec<f64>,
    /// The cross-check's solution (row-major $P$) when the last solve was cross-checked,
    /// empty otherwise.
    checked: Vec<f64>,
}

impl SecondOrderWork {
    pub(crate) fn new(n: usize) -> Self {
        let mut pairs = Vec::with_capacity(n * n);
        for i in 0..n {
            for j in i..n {
                pairs.push((i, j));
            }
        }
        for i in 0..n {
            for j in (i + 1)..n {
                pairs.push((i, j));
            }
        }
        let (f_terms, h_terms) = linear_terms(n, &pairs);
        let z = vec![0.0; n * n];
        SecondOrderWork {
            n,
            pairs,
            f_terms,
            h_terms,
            q11: z.clone(),
            q12: z.clone(),
            hq11: z.clone(),
            fq11: z.clone(),
            hq12: z.clone(),
            hq11ht: z.clone(),
            p11: z.clone(),
            p12: z,
            lhs: vec![0.0; n * n * n * n],
            rhs: vec![0.0; n * n],
            piv: vec![0; n * n],
            lhs_copy: vec![0.0; n * n * n * n],
            lhs_columns: vec![0.0; n * n * n * n],
            rhs_copy: vec![0.0; n * n],
            correction: vec![0.0; n * n],
            error_estimate: 0.0,
            cross_check_allowed: true,
            factored: false,
            factor_estimate: 0.0,
            scaling: Vec::with_capacity(n),
            checked: Vec::new(),
        }
    }

    /// Solves for the row-major $n\times n$ `f` $= F$ and `h` $= H$ and the row-major
    /// $2n\times 2n$ `q`, writing the row-major $P$ into `p` (symmetrised).
    #[allow(non_snake_case)]
    pub(crate) fn solve(
        &mut self,
        fr: &[f64],
        hr: &[f64],
        q: &[f64],
        p: &mut [f64],
    ) -> Result<(), ResponseError> {
        self.factored = false;
        self.reduced_rhs(fr, hr, q);
        self.factor(fr, hr)?;
        self.finish(fr, hr, q, p, true)?;
        self.factor_estimate = self.error_estimate;
        self.factored = true;
        Ok(())
    }

    /// As [`Self::solve`] for another right-hand side `q` with the same `fr` and `hr` as the
    /// last successful solve, whose factorisation it reuses: the adjoint equation of the
    /// gradients, $AY + YA^T + \tilde W = 0$ with the same $A$, costs one pair of triangular
    /// solves instead of a second factorisation. The refinement measures the conditioning of
    /// the matrix, which this solve shares: when the first solve's estimate was at the rounding
    /// level (at most [`INHERIT_BELOW`]) this one inherits it; above, it is refined (and
    /// cross-checked above [`CROSS_CHECK_ABOVE`]) like the first.
    ///
    /// # Errors
    /// As [`Self::solve`]; [`ResponseError::NotEvaluated`] when no solve succeeded before.
    pub(crate) fn solve_again(
        &mut self,
        fr: &[f64],
        hr: &[f64],
        q: &[f64],
        p: &mut [f64],
    ) -> Result<(), ResponseError> {
        if !self.factored {
            return Err(ResponseError::NotEvaluated);
        }
        let refine = self.factor_estimate > INHERIT_BELOW;
        self.solve_with_factor(fr, hr, q, p, refine)
    }

    /// As [`Self::solve`] for the `fr` and `hr` of the last successful solve and a new `q`
    /// (the same design on another road), to the same bits: the factor is the one
    /// [`Self::solve`] would form again, and the solution is refined as there. A solve without
    /// a factor factorises.
    ///
    /// # Errors
    /// As [`Self::solve`].
    pub(crate) fn solve_same_matrix(
        &mut self,
        fr: &[f64],
        hr: &[f64],
        q: &[f64],
        p: &mut [f64],
    ) -> Result<(), ResponseError> {
        if !self.factored {
            return self.solve(fr, hr, q, p);
        }
        self.solve_with_factor(fr, hr, q, p, true)?;
        self.factor_estimate = self.error_estimate;
        Ok(())
    }

    /// The reduced right-hand side of `q` solved with the kept factor, refined when `refine`.
    fn solve_with_factor(
        &mut self,
        fr: &[f64],
        hr: &[f64],
        q: &[f64],
        p: &mut [f64],
        refine: bool,
    ) -> Result<(), ResponseError> {
        self.reduced_rhs(fr, hr, q);
        self.rhs_copy.copy_from_slice(&self.rhs);
        self.finish(fr, hr, q, p, refine)
    }

    /// The reduced right-hand side of `q` into `rhs` (and `q11`, `q12`).
    fn reduced_rhs(&mut self, fr: &[f64], hr: &[f64], q: &[f64]) {
        // the bundled models' sizes as constants (`crate::simd::sized`)
        let n = self.n;
        sized!(n in [3, 4, 7] => self.reduced_rhs_sized(fr, hr, q, n))
    }

    #[inline(always)]
    fn reduced_rhs_sized(&mut self, fr: &[f64], hr: &[f64], q: &[f64], n: usize) {
        let w = 2 * n;
        for i in 0..n {
            for j in 0..n {
                self.q11[i * n + j] = q[i * w + j];
                self.q12[i * n + j] = q[i * w + n + j];
            }
        }
        matmul_into(hr, &self.q11, &mut self.hq11, n);
        matmul_into(fr, &self.q11, &mut self.fq11, n);
        matmul_into(hr, &self.q12, &mut self.hq12, n);
        // (H Q11) H^T
        for i in 0..n {
            for j in 0..n {
                let mut acc = 0.0;
                for m in 0..n {
                    acc += self.hq11[i * n + m] * hr[j * n + m];
                }
                self.hq11ht[i * n + j] = acc;
            }
        }
        let (q12, hq11, fq11, hq12, hq11ht) =
            (&self.q12, &self.hq11, &self.fq11, &self.hq12, &self.hq11ht);
        // sym: Q22 + (F Q11 + Q11 F^T)/2 + H Q11 H^T + H Q12 + Q12^T H^T; (Q11 F^T)_kl = (F Q11)_lk
        let sym_rhs = |k: usize, l: usize| {
            q[(n + k) * w + n + l]
                + 0.5 * (fq11[k * n + l] + fq11[l * n + k])
                + hq11ht[k * n + l]
                + hq12[k * n + l]
                + hq12[l * n + k]
        };
        // skew: Q12 - Q12^T + (Q11 H^T - H Q11)/2; (Q11 H^T)_kl = (H Q11)_lk
        let skew_rhs = |k: usize, l: usize| {
            q12[k * n + l] - q12[l * n + k] + 0.5 * (hq11[l * n + k] - hq11[k * n + l])
        };

        let n_sym = n * (n + 1) / 2;
        for (row, &(k, l)) in self.pairs.iter().enumerate() {
            self.rhs[row] = if row < n_sym {
                sym_rhs(k, l)
            } else {
                skew_rhs(k, l)
            };
        }
    }

    /// The reduced matrix of `fr` and `hr`, factorised in place (`lhs`, `piv`; its copy and
    /// the right-hand side's kept for the refinement).
    fn factor(&mut self, fr: &[f64], hr: &[f64]) -> Result<(), ResponseError> {
        let n = self.n;
        sized!(n in [3, 4, 7] => self.factor_sized(fr, hr, n))
    }

    #[allow(non_snake_case)]
    #[inline(always)]
    fn factor_sized(&mut self, fr: &[f64], hr: &[f64], n: usize) -> Result<(), ResponseError> {
        let n_sym = n * (n + 1) / 2;
        let m = n * n;
        let pairs = &self.pairs;
        let fv = |r: usize, c: usize| fr[r * n + c];
        let hv = |r: usize, c: usize| hr[r * n + c];
        let L = &mut self.lhs;
        // The bilinear block (symmetric equations, p unknowns); the linear blocks from the stencil.
        L.fill(0.0);
        for (row, &(k, l)) in pairs.iter().enumerate() {
            if row < n_sym {
                let out = &mut L[row * m..row * m + n_sym];
                // p_ij, E = e_i e_j^T (+ e_j e_i^T): (H E F^T + F E H^T)_kl
                for (col, &(i, j)) in pairs[..n_sym].iter().enumerate() {
                    let mut c = hv(k, i) * fv(l, j) + fv(k, i) * hv(l, j);
                    if i != j {
                        c += hv(k, j) * fv(l, i) + fv(k, j) * hv(l, i);
                    }
                    out[col] = c;
                }
            }
        }
        for &(dest, src, sign) in &self.f_terms {
            L[dest] += sign * fr[src];
        }
        for &(dest, src, sign) in &self.h_terms {
            L[dest] += sign * hr[src];
        }
        self.lhs_copy.copy_from_slice(L);
        self.rhs_copy.copy_from_slice(&self.rhs);
        // a failed factorisation or a non-finite solution is an overflow when the reduced
        // system itself is not finite (checked only then, on the copy), else singular
        let overflow = |copy: &[f64], b: &[f64]| {
            !(copy.iter().all(|v| v.is_finite()) && b.iter().all(|v| v.is_finite()))
        };
        let not_finite = ResponseError::NotFinite {
            quantity: "the reduced Lyapunov system",
        };
        if lu_factor_into(L, m, &mut self.piv).is_err() {
            return Err(if overflow(&self.lhs_copy, &self.rhs_copy) {
                not_finite
            } else {
                ResponseError::Singular
            });
        }
        lu_columns_into(L, m, &mut self.lhs_columns);
        Ok(())
    }

    /// Solves with the factor, refines once when `refine` (the certificate), and assembles $P$
    /// into `p`.
    fn finish(
        &mut self,
        fr: &[f64],
        hr: &[f64],
        q: &[f64],
        p: &mut [f64],
        refine: bool,
    ) -> Result<(), ResponseError> {
        let n = self.n;
        sized!(n in [3, 4, 7] => self.finish_sized(fr, hr, q, p, refine, n))
    }

    #[allow(non_snake_case)]
    #[inline(always)]
    fn finish_sized(
        &mut self,
        fr: &[f64],
        hr: &[f64],
        q: &[f64],
        p: &mut [f64],
        refine: bool,
        n: usize,
    ) -> Result<(), ResponseError> {
        let w = 2 * n;
        let n_sym = n * (n + 1) / 2;
        let m = n * n;
        let pairs = &self.pairs;
        let rhs = &mut self.rhs;
        let overflow = |copy: &[f64], b: &[f64]| {
            !(copy.iter().all(|v| v.is_finite()) && b.iter().all(|v| v.is_finite()))
        };
        let not_finite = ResponseError::NotFinite {
            quantity: "the reduced Lyapunov system",
        };
        lu_solve_columns(&self.lhs_columns, &self.piv, m, rhs);
        if !rhs.iter().all(|v| v.is_finite()) {
            return Err(if overflow(&self.lhs_copy, &self.rhs_copy) {
                not_finite
            } else {
                ResponseError::Singular
            });
        }
        // The accuracy estimate: one step of iterative refinement. The correction
        // d = L^-1 (b - L x) estimates the forward error of x (of order cond(L) eps |x| when
        // the system is ill-conditioned, eps |x| otherwise); x + d is kept. A further solve
        // with the factor of a system already certified at the rounding level inherits its
        // estimate (see `solve_again`).
        if refine {
            let mut x_max = 0.0f64;
            for i in 0..m {
                let row = &self.lhs_copy[i * m..(i + 1) * m];
                self.correction[i] = self.rhs_copy[i] - dot(row, rhs);
                x_max = x_max.max(rhs[i].abs());
            }
            lu_solve_columns(&self.lhs_columns, &self.piv, m, &mut self.correction);
            let mut d_max = 0.0f64;
            for (x, d) in rhs.iter_mut().zip(&self.correction) {
                d_max = d_max.max(d.abs());
                *x += d;
            }
            self.error_estimate = if x_max > 0.0 { d_max / x_max } else { 0.0 };
        } else {
            self.error_estimate = self.factor_estimate;
        }
        if !self.error_estimate.is_finite() {
            return Err(ResponseError::NotFinite {
                quantity: "the reduced Lyapunov solution",
            });
        }
        let x = &*rhs;
        let q12 = &self.q12;
        // P11 (symmetric) and P12 = -Q11/2 + S, row-major
        let (p11, p12) = (&mut self.p11, &mut self.p12);
        for (idx, &(i, j)) in pairs[..n_sym].iter().enumerate() {
            p11[i * n + j] = x[idx];
            p11[j * n + i] = x[idx];
        }
        for (d, v) in p12.iter_mut().zip(&self.q11) {
            *d = -0.5 * v;
        }
        for (idx, &(i, j)) in pairs[n_sym..].iter().enumerate() {
            let s = x[n_sym + idx];
            p12[i * n + j] += s;
            p12[j * n + i] -= s;
        }
        // P22 = P11 F^T + P12 H^T - Q12
        for i in 0..n {
            for j in 0..n {
                let mut acc = -q12[i * n + j];
                for m in 0..n {
                    acc += p11[i * n + m] * fr[j * n + m] + p12[i * n + m] * hr[j * n + m];
                }
                p[(n + i) * w + n + j] = acc;
                p[i * w + j] = p11[i * n + j];
                p[i * w + n + j] = p12[i * n + j];
                p[(n + j) * w + i] = p12[i * n + j];
            }
        }
        // symmetrise P22 (the other blocks are symmetric by construction)
        for i in 0..n {
            for j in (i + 1)..n {
                let a = (n + i) * w + n + j;
                let b = (n + j) * w + n + i;
                let v = 0.5 * (p[a] + p[b]);
                p[a] = v;
                p[b] = v;
            }
        }
        self.checked.clear();
        if self.error_estimate > CROSS_CHECK_ABOVE && self.cross_check_allowed {
            self.cross_check(fr, hr, q, p)?;
        }
        Ok(())
    }
}

/// The stencil of the linear blocks of the reduced matrix: which entries of $F$ and $H$, with
/// which sign, enter each entry. With $E$ the unit basis matrix of an unknown:
/// symmetric equations in $s_{ij}$: $(FE - EF^T)_{kl}$; skew equations in $p_{ij}$:
/// $(EF^T - FE)_{kl}$; skew equations in $s_{ij}$: $(EH^T + HE)_{kl}$.
#[allow(clippy::type_complexity)]
fn linear_terms(
    n: usize,
    pairs: &[(usize, usize)],
) -> (Vec<(usize, usize, f64)>, Vec<(usize, usize, f64)>) {
    let n_sym = n * (n + 1) / 2;
    let m = n * n;
    let (mut f_terms, mut h_terms) = (Vec::new(), Vec::new());
    for (row, &(k, l)) in pairs.iter().enumerate() {
        let base = row * m;
        if row < n_sym {
            // s_ij, E = e_i e_j^T - e_j e_i^T: (F E - E F^T)_kl
            for (c0, &(i, j)) in pairs[n_sym..].iter().enumerate() {
                let dest = base + n_sym + c0;
                if l == j {
                    f_terms.push((dest, k * n + i, 1.0));
                }
                if k == i {
                    f_terms.push((dest, l * n + j, -1.0));
                }
                if l == i {
                    f_terms.push((dest, k * n + j, -1.0));
                }
                if k == j {
                    f_terms.push((dest, l * n + i, 1.0));
                }
            }
        } else {
            // p_ij: (E F^T - F E)_kl
            for (col, &(i, j)) in pairs[..n_sym].iter().enumerate() {
                let dest = base + col;
                if k == i {
                    f_terms.push((dest, l * n + j, 1.0));
                }
                if l == j {
                    f_terms.push((dest, k * n + i, -1.0));
                }
                if i != j {
                    if k == j {
                        f_terms.push((dest, l * n + i, 1.0));
                    }
                    if l == i {
                        f_terms.push((dest, k * n + j, -1.0));
                    }
                }
            }
            // s_ij: (E H^T + H E)_kl
            for (c0, &(i, j)) in pairs[n_sym..].iter().enumerate() {
                let dest = base + n_sym + c0;
                if k == i {
                    h_terms.push((dest, l * n + j, 1.0));
                }
                if l == j {
                    h_terms.push((dest, k * n + i, 1.0));
                }
                if k == j {
                    h_terms.push((dest, l * n + i, -1.0));
                }
                if l == i {
                    h_terms.push((dest, k * n + j, -1.0));
                }
            }
        }
    }
    (f_terms, h_terms)
}
