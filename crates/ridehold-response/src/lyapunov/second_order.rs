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
    // Row-major blocks; every small product below is a plain loop (no allocation per product).
    let fr: Vec<f64> = (0..n * n).map(|k| f[(k / n, k % n)]).collect();
    let hr: Vec<f64> = (0..n * n).map(|k| h[(k / n, k % n)]).collect();
    let q11: Vec<f64> = (0..n * n).map(|k| q[(k / n, k % n)]).collect();
    let q12: Vec<f64> = (0..n * n).map(|k| q[(k / n, n + k % n)]).collect();
    let q22: Vec<f64> = (0..n * n).map(|k| q[(n + k / n, n + k % n)]).collect();
    let mul = |a: &[f64], b: &[f64]| -> Vec<f64> {
        let mut c = vec![0.0; n * n];
        for i in 0..n {
            for m in 0..n {
                let aim = a[i * n + m];
                if aim != 0.0 {
                    for j in 0..n {
                        c[i * n + j] += aim * b[m * n + j];
                    }
                }
            }
        }
        c
    };
    let hq11 = mul(&hr, &q11);
    let fq11 = mul(&fr, &q11);
    let hq12 = mul(&hr, &q12);
    // (H Q11) H^T
    let mut hq11ht = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            let mut acc = 0.0;
            for m in 0..n {
                acc += hq11[i * n + m] * hr[j * n + m];
            }
            hq11ht[i * n + j] = acc;
        }
    }
    // sym: Q22 + (F Q11 + Q11 F^T)/2 + H Q11 H^T + H Q12 + Q12^T H^T; (Q11 F^T)_kl = (F Q11)_lk
    let sym_rhs = |k: usize, l: usize| {
        q22[k * n + l]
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
    let fv = |r: usize, c: usize| fr[r * n + c];
    let hv = |r: usize, c: usize| hr[r * n + c];
    let mut L = vec![0.0; m * m];
    let mut rhs = vec![0.0; m];
    for (row, &(k, l)) in pairs.iter().enumerate() {
        let out = &mut L[row * m..(row + 1) * m];
        if row < n_sym {
            rhs[row] = sym_rhs(k, l);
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
            rhs[row] = skew_rhs(k, l);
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
    // P11 (symmetric) and P12 = -Q11/2 + S, row-major
    let mut p11 = vec![0.0; n * n];
    for (idx, &(i, j)) in pairs[..n_sym].iter().enumerate() {
        p11[i * n + j] = x[idx];
        p11[j * n + i] = x[idx];
    }
    let mut p12: Vec<f64> = q11.iter().map(|v| -0.5 * v).collect();
    for (idx, &(i, j)) in pairs[n_sym..].iter().enumerate() {
        let s = x[n_sym + idx];
        p12[i * n + j] += s;
        p12[j * n + i] -= s;
    }
    // P22 = P11 F^T + P12 H^T - Q12
    let mut P = DMatrix::<f64>::zeros(2 * n, 2 * n);
    for i in 0..n {
        for j in 0..n {
            let mut acc = -q12[i * n + j];
            for m in 0..n {
                acc += p11[i * n + m] * fr[j * n + m] + p12[i * n + m] * hr[j * n + m];
            }
            P[(n + i, n + j)] = acc;
            P[(i, j)] = p11[i * n + j];
            P[(i, n + j)] = p12[i * n + j];
            P[(n + j, i)] = p12[i * n + j];
        }
    }
    symmetrize(&mut P);
    Ok(P)
}
