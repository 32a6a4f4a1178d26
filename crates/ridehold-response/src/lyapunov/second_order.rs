#![allow(clippy::needless_range_loop)] // index loops over small matrices read as the formulas
use nalgebra::DMatrix;

use super::bartels_stewart::symmetrize;
use crate::linalg::{lu_factor, lu_solve};
use crate::ResponseError;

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
/// # Errors
/// [`ResponseError::Dimension`] when the sizes do not fit, [`ResponseError::Singular`] when the
/// reduced system is singular (an eigenvalue pair with $\lambda_i + \lambda_j = 0$).
#[allow(non_snake_case)]
pub fn second_order(
    f: &DMatrix<f64>,
    h: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<DMatrix<f64>, ResponseError> {
    let n = f.nrows();
    if !f.is_square() || h.shape() != (n, n) || q.shape() != (2 * n, 2 * n) {
        return Err(ResponseError::Dimension {
            what: format!(
                "F is {:?}, H is {:?}, Q is {:?}",
                f.shape(),
                h.shape(),
                q.shape()
            ),
        });
    }
    let Q11 = q.view((0, 0), (n, n));
    let Q12 = q.view((0, n), (n, n));
    let Q22 = q.view((n, n), (n, n));
    let Ht = h.transpose();
    let Ft = f.transpose();
    let HQ12 = h * Q12;
    let sym_rhs = Q22 + (f * Q11 + Q11 * &Ft) * 0.5 + h * Q11 * &Ht + &HQ12 + HQ12.transpose();
    let skew_rhs = Q12 - Q12.transpose() + (Q11 * &Ht - h * Q11) * 0.5;

    let n_sym = n * (n + 1) / 2;
    let m = n * n;
    // Unknowns: p_ij (i <= j) first, then s_ij (i < j). Equations: symmetric (k <= l), then skew (k < l).
    let mut pairs = Vec::with_capacity(m);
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
    // Row-major copies: the coefficient loops below are the hot path.
    let fr: Vec<f64> = (0..n * n).map(|k| f[(k / n, k % n)]).collect();
    let hr: Vec<f64> = (0..n * n).map(|k| h[(k / n, k % n)]).collect();
    let fv = |r: usize, c: usize| fr[r * n + c];
    let hv = |r: usize, c: usize| hr[r * n + c];
    let mut L = vec![0.0; m * m];
    let mut rhs = vec![0.0; m];
    for (row, &(k, l)) in pairs.iter().enumerate() {
        let out = &mut L[row * m..(row + 1) * m];
        if row < n_sym {
            rhs[row] = sym_rhs[(k, l)];
            // p_ij, E = e_i e_j^T (+ e_j e_i^T): (H E F^T + F E H^T)_kl
            for (col, &(i, j)) in pairs[..n_sym].iter().enumerate() {
                let mut c = hv(k, i) * fv(l, j) + fv(k, i) * hv(l, j);
                if i != j {
                    c += hv(k, j) * fv(l, i) + fv(k, j) * hv(l, i);
                }
                out[col] = c;
            }
            // s_ij, E = e_i e_j^T - e_j e_i^T: (F E - E F^T)_kl, nonzero only for l in {i, j}
            // or k in {i, j}.
            for (c0, &(i, j)) in pairs[n_sym..].iter().enumerate() {
                let mut c = 0.0;
                if l == j {
                    c += fv(k, i);
                }
                if k == i {
                    c -= fv(l, j);
                }
                if l == i {
                    c -= fv(k, j);
                }
                if k == j {
                    c += fv(l, i);
                }
                out[n_sym + c0] = c;
            }
        } else {
            rhs[row] = skew_rhs[(k, l)];
            // p_ij: (E F^T - F E)_kl
            for (col, &(i, j)) in pairs[..n_sym].iter().enumerate() {
                let mut c = 0.0;
                if k == i {
                    c += fv(l, j);
                }
                if l == j {
                    c -= fv(k, i);
                }
                if i != j {
                    if k == j {
                        c += fv(l, i);
                    }
                    if l == i {
                        c -= fv(k, j);
                    }
                }
                out[col] = c;
            }
            // s_ij: (E H^T + H E)_kl
            for (c0, &(i, j)) in pairs[n_sym..].iter().enumerate() {
                let mut c = 0.0;
                if k == i {
                    c += hv(l, j);
                }
                if l == j {
                    c += hv(k, i);
                }
                if k == j {
                    c -= hv(l, i);
                }
                if l == i {
                    c -= hv(k, j);
                }
                out[n_sym + c0] = c;
            }
        }
    }
    let piv = lu_factor(&mut L, m)?;
    lu_solve(&L, &piv, m, &mut rhs);
    if !rhs.iter().all(|v| v.is_finite()) {
        return Err(ResponseError::Singular);
    }
    let x = rhs;
    let pairs_sym = &pairs[..n_sym];
    let pairs_skew = &pairs[n_sym..];
    let mut P11 = DMatrix::<f64>::zeros(n, n);
    for (idx, &(i, j)) in pairs_sym.iter().enumerate() {
        P11[(i, j)] = x[idx];
        P11[(j, i)] = x[idx];
    }
    let mut P12 = Q11 * -0.5;
    for (idx, &(i, j)) in pairs_skew.iter().enumerate() {
        let s = x[n_sym + idx];
        P12[(i, j)] += s;
        P12[(j, i)] -= s;
    }
    let P22 = &P11 * Ft + &P12 * Ht - Q12;
    let mut P = DMatrix::<f64>::zeros(2 * n, 2 * n);
    P.view_mut((0, 0), (n, n)).copy_from(&P11);
    P.view_mut((0, n), (n, n)).copy_from(&P12);
    P.view_mut((n, 0), (n, n)).copy_from(&P12.transpose());
    P.view_mut((n, n), (n, n)).copy_from(&P22);
    symmetrize(&mut P);
    Ok(P)
}
