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

use crate::linalg::{lu_factor, lu_solve};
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
    let mut m: Vec<f64> = a.as_slice().to_vec();
    let d = balance_in_place(&mut m, n);
    (DMatrix::from_vec(n, n, m), DVector::from_vec(d))
}

/// [`balance`] on a column-major slice, in place; returns the diagonal of $D$.
fn balance_in_place(m: &mut [f64], n: usize) -> Vec<f64> {
    let mut d = vec![1.0; n];
    for _ in 0..20 {
        let mut converged = true;
        for i in 0..n {
            // column i is m[i*n..(i+1)*n]; row i is m[i], m[n+i], ...
            let c: f64 =
                m[i * n..(i + 1) * n].iter().map(|v| v.abs()).sum::<f64>() - m[i * n + i].abs();
            let r: f64 = (0..n).map(|j| m[j * n + i].abs()).sum::<f64>() - m[i * n + i].abs();
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let total = c + r;
            let mut f = 1.0;
            let (mut c2, mut r2) = (c, r);
            while c2 < r2 / 2.0 {
                c2 *= 2.0;
                r2 /= 2.0;
                f *= 2.0;
            }
            while c2 >= r2 * 2.0 {
                c2 /= 2.0;
                r2 *= 2.0;
                f /= 2.0;
            }
            if c2 + r2 < 0.95 * total {
                converged = false;
                d[i] *= f;
                for v in &mut m[i * n..(i + 1) * n] {
                    *v *= f;
                }
                for j in 0..n {
                    m[j * n + i] /= f;
                }
            }
        }
        if converged {
            break;
        }
    }
    d
}

/// $U$ and $V$ of the degree-13 Padé approximant $r_{13}(M) = (V - U)^{-1}(V + U)$; the six
/// matrix products run on stack matrices for the state sizes of the bundled models.
fn pade13(m: &DMatrix<f64>) -> (Vec<f64>, Vec<f64>) {
    macro_rules! fixed {
        ($($s:literal),*) => {
            match m.nrows() {
                $($s => return pade13_fixed::<$s>(m),)*
                _ => {}
            }
        };
    }
    fixed!(2, 4, 6, 8, 10, 12, 14, 16);
    let n = m.nrows();
    let id = DMatrix::<f64>::identity(n, n);
    let m2 = m * m;
    let m4 = &m2 * &m2;
    let m6 = &m4 * &m2;
    let u = m
        * (&m6 * (&m6 * B13[13] + &m4 * B13[11] + &m2 * B13[9])
            + &m6 * B13[7]
            + &m4 * B13[5]
            + &m2 * B13[3]
            + &id * B13[1]);
    let v = &m6 * (&m6 * B13[12] + &m4 * B13[10] + &m2 * B13[8])
        + &m6 * B13[6]
        + &m4 * B13[4]
        + &m2 * B13[2]
        + &id * B13[0];
    let num = (0..n * n)
        .map(|k| v[(k / n, k % n)] + u[(k / n, k % n)])
        .collect();
    let den = (0..n * n)
        .map(|k| v[(k / n, k % n)] - u[(k / n, k % n)])
        .collect();
    (num, den)
}

/// Column-major `S x S` matrix on the stack: `m[j][i]` is row `i`, column `j`.
type Cols<const S: usize> = [[f64; S]; S];

/// $C = AB$ column by column: $C_{:,j} = \sum_k A_{:,k}B_{kj}$, contiguous axpys that the
/// compiler vectorises for a constant `S`.
fn mul<const S: usize>(a: &Cols<S>, b: &Cols<S>) -> Cols<S> {
    let mut c = [[0.0; S]; S];
    for j in 0..S {
        let cj = &mut c[j];
        for k in 0..S {
            let bkj = b[j][k];
            let ak = &a[k];
            for i in 0..S {
                cj[i] += ak[i] * bkj;
            }
        }
    }
    c
}

/// $\alpha_1X_1 + \alpha_2X_2 + \alpha_3X_3 + \alpha_0 I$.
fn combo<const S: usize>(x: [(&Cols<S>, f64); 3], identity: f64) -> Cols<S> {
    let mut c = [[0.0; S]; S];
    for j in 0..S {
        for i in 0..S {
            c[j][i] = x[0].1 * x[0].0[j][i] + x[1].1 * x[1].0[j][i] + x[2].1 * x[2].0[j][i];
        }
        c[j][j] += identity;
    }
    c
}

fn add<const S: usize>(a: &Cols<S>, b: &Cols<S>) -> Cols<S> {
    let mut c = *a;
    for j in 0..S {
        for i in 0..S {
            c[j][i] += b[j][i];
        }
    }
    c
}

fn pade13_fixed<const S: usize>(m: &DMatrix<f64>) -> (Vec<f64>, Vec<f64>) {
    let mut a: Cols<S> = [[0.0; S]; S];
    for (j, col) in a.iter_mut().enumerate() {
        col.copy_from_slice(m.column(j).as_slice());
    }
    let m2 = mul(&a, &a);
    let m4 = mul(&m2, &m2);
    let m6 = mul(&m4, &m2);
    let inner_u = combo([(&m6, B13[13]), (&m4, B13[11]), (&m2, B13[9])], 0.0);
    let outer_u = combo([(&m6, B13[7]), (&m4, B13[5]), (&m2, B13[3])], B13[1]);
    let u = mul(&a, &add(&mul(&m6, &inner_u), &outer_u));
    let inner_v = combo([(&m6, B13[12]), (&m4, B13[10]), (&m2, B13[8])], 0.0);
    let outer_v = combo([(&m6, B13[6]), (&m4, B13[4]), (&m2, B13[2])], B13[0]);
    let v = add(&mul(&m6, &inner_v), &outer_v);
    // row-major V + U and V - U
    let mut num = vec![0.0; S * S];
    let mut den = vec![0.0; S * S];
    for j in 0..S {
        for i in 0..S {
            num[i * S + j] = v[j][i] + u[j][i];
            den[i * S + j] = v[j][i] - u[j][i];
        }
    }
    (num, den)
}

/// The pieces shared by [`expm`] and [`expm_action`]: for $B = D^{-1}(At)D$ balanced and scaled
/// by $2^{-s}$, the Padé numerator $V + U$ and the LU factor of the denominator $V - U$.
struct ScaledPade {
    /// $V + U$, row-major.
    num: Vec<f64>,
    lu: Vec<f64>,
    piv: Vec<usize>,
    s: i32,
    d: DVector<f64>,
}

fn scaled_pade(a: &DMatrix<f64>, t: f64) -> Result<ScaledPade, ResponseError> {
    let n = a.nrows();
    let (bal, d) = balance(a);
    let mut m = bal * t;
    let norm1 = (0..n).map(|j| m.column(j).abs().sum()).fold(0.0, f64::max);
    if !norm1.is_finite() {
        return Err(ResponseError::Singular);
    }
    let s = if norm1 > THETA_13 {
        (norm1 / THETA_13).log2().ceil() as i32
    } else {
        0
    };
    if s > 0 {
        m /= 2f64.powi(s);
    }
    let (num, mut lu) = pade13(&m);
    let piv = lu_factor(&mut lu, n)?;
    Ok(ScaledPade { num, lu, piv, s, d })
}

/// $r = (V - U)^{-1}(V + U)$ as a matrix, column by column.
fn ratio(num: &[f64], lu: &[f64], piv: &[usize], n: usize) -> DMatrix<f64> {
    let mut r = DMatrix::<f64>::zeros(n, n);
    let mut col = vec![0.0; n];
    for c in 0..n {
        for (i, x) in col.iter_mut().enumerate() {
            *x = num[i * n + c];
        }
        lu_solve(lu, piv, n, &mut col);
        r.column_mut(c).copy_from_slice(&col);
    }
    r
}

/// The full matrix exponential $e^{A}$ by the same balanced scaling and squaring (used for the
/// block matrices of Fréchet derivatives in the gradients).
///
/// # Errors
/// [`ResponseError::Singular`] for non-finite input.
pub fn expm(a: &DMatrix<f64>) -> Result<DMatrix<f64>, ResponseError> {
    let n = a.nrows();
    let ScaledPade { num, lu, piv, s, d } = scaled_pade(a, 1.0)?;
    let mut r = ratio(&num, &lu, &piv, n);
    for _ in 0..s {
        r = &r * &r;
    }
    // undo the balancing: e^A = D e^B D^{-1}
    for i in 0..n {
        for j in 0..n {
            r[(i, j)] *= d[i] / d[j];
        }
    }
    if r.iter().all(|x| x.is_finite()) {
        Ok(r)
    } else {
        Err(ResponseError::Singular)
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
    let n = a.nrows();
    if t == 0.0 {
        return Ok(v.clone());
    }
    let ScaledPade { num, lu, piv, s, d } = scaled_pade(a, t)?;
    // y = D^{-1} v, then r^(2^s) y with r = den^{-1} num, then D y
    let mut y: Vec<f64> = v.iter().zip(d.iter()).map(|(x, di)| x / di).collect();
    let apps = 1usize << s.max(0);
    let mut buf = vec![0.0; n];
    if apps > 16 {
        // square r first: s - 4 squarings, then 16 applications
        let mut r = ratio(&num, &lu, &piv, n);
        for _ in 0..(s - 4) {
            r = &r * &r;
        }
        for _ in 0..16 {
            for (i, b) in buf.iter_mut().enumerate() {
                *b = (0..n).map(|j| r[(i, j)] * y[j]).sum();
            }
            y.copy_from_slice(&buf);
        }
    } else {
        for _ in 0..apps {
            for (i, b) in buf.iter_mut().enumerate() {
                *b = num[i * n..(i + 1) * n]
                    .iter()
                    .zip(&y)
                    .map(|(a, x)| a * x)
                    .sum();
            }
            lu_solve(&lu, &piv, n, &mut buf);
            y.copy_from_slice(&buf);
        }
    }
    if !y.iter().all(|x| x.is_finite()) {
        return Err(ResponseError::Singular);
    }
    Ok(DVector::from_iterator(
        n,
        y.iter().zip(d.iter()).map(|(x, di)| x * di),
    ))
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
        assert!(expm_action(&a, -1.0, &v).is_err());
        assert!(expm_action(&a, f64::NAN, &v).is_err());
    }
}
