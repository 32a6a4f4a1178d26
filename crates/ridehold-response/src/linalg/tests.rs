//! The kernels against plain formulas and against each other, and the vectorised copies
//! against the baseline ones (`simd.rs`).

use super::*;

/// The structured products against the dense one, on a matrix of the structure.
#[test]
fn state_products_match_dense() {
    for h in [4, 7, 3] {
        let w = 2 * h;
        let mut m = vec![0.0; w * w];
        for i in 0..h {
            m[i * w + h + i] = 0.5 + i as f64;
        }
        for k in h * w..w * w {
            m[k] = ((k * 31) % 17) as f64 - 8.0;
        }
        let x: Vec<f64> = (0..w * w).map(|k| ((k * 13) % 11) as f64 - 5.0).collect();
        let (mut dense, mut fast) = (vec![0.0; w * w], vec![0.0; w * w]);
        let close = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .all(|(x, y)| (x - y).abs() <= 1e-13 * (1.0 + x.abs()))
        };
        matmul_into(&m, &x, &mut dense, w);
        matmul_state_left(&m, &x, &mut fast, h);
        assert!(close(&dense, &fast), "M X, h = {h}");
        matmul_into(&x, &m, &mut dense, w);
        matmul_state_right(&x, &m, &mut fast, h);
        assert!(close(&dense, &fast), "X M, h = {h}");
    }
}

/// The column-oriented solve against the row-oriented one on a matrix needing pivots.
#[test]
fn column_solve_matches_row_solve() {
    for n in [4, 9, 16, 5] {
        let a: Vec<f64> = (0..n * n)
            .map(|k| (((k * 7919) % 23) as f64 - 11.0) + if k % (n + 1) == 0 { 0.1 } else { 0.0 })
            .collect();
        let mut lu = a.clone();
        let mut piv = vec![0; n];
        lu_factor_into(&mut lu, n, &mut piv).unwrap();
        let mut lut = vec![0.0; n * n];
        lu_columns_into(&lu, n, &mut lut);
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let (mut x, mut y) = (b.clone(), b.clone());
        lu_solve(&lu, &piv, n, &mut x);
        lu_solve_columns(&lut, &piv, n, &mut y);
        for i in 0..n {
            let residual: f64 = (0..n).map(|j| a[i * n + j] * y[j]).sum::<f64>() - b[i];
            assert!(residual.abs() < 1e-12, "n = {n}: residual {residual:e}");
            assert!((x[i] - y[i]).abs() < 1e-12 * (1.0 + x[i].abs()), "n = {n}");
        }
    }
}

#[test]
fn lu_solves_with_pivoting() {
    // Needs row swaps at every step.
    let a = [
        0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1e-3, 0.5, 4.0, 2.0, 1.0, 7.0, 0.0, 1.0,
    ];
    let x = [1.0, -2.0, 3.0, 0.5];
    let mut b = [0.0; 4];
    for r in 0..4 {
        b[r] = (0..4).map(|c| a[r * 4 + c] * x[c]).sum();
    }
    let mut lu = a;
    let piv = lu_factor(&mut lu, 4).unwrap();
    lu_solve(&lu, &piv, 4, &mut b);
    for k in 0..4 {
        assert!((b[k] - x[k]).abs() < 1e-13, "{b:?}");
    }
    let mut singular = [1.0, 2.0, 2.0, 4.0];
    assert!(matches!(
        lu_factor(&mut singular, 2),
        Err(ResponseError::Singular)
    ));
}

#[test]
fn matmul_and_positive_definiteness() {
    let a = [1.0, 2.0, 0.0, -1.0, 3.0, 1.0, 2.0, 0.5, 4.0];
    let b = [0.5, 1.0, -2.0, 0.0, 1.0, 3.0, 1.0, -1.0, 2.0];
    let mut c = [0.0; 9];
    matmul_into(&a, &b, &mut c, 3);
    // the fixed-size kernel agrees with the general one
    let a4: Vec<f64> = (0..16).map(|k| (k as f64 * 0.7).sin()).collect();
    let b4: Vec<f64> = (0..16).map(|k| (k as f64 * 1.3).cos()).collect();
    let mut c4 = [0.0; 16];
    matmul_into(&a4, &b4, &mut c4, 4);
    for i in 0..4 {
        for j in 0..4 {
            let want: f64 = (0..4).map(|k| a4[i * 4 + k] * b4[k * 4 + j]).sum();
            assert!((c4[i * 4 + j] - want).abs() < 1e-14);
        }
    }
    for i in 0..3 {
        for j in 0..3 {
            let want: f64 = (0..3).map(|k| a[i * 3 + k] * b[k * 3 + j]).sum();
            assert!((c[i * 3 + j] - want).abs() < 1e-14);
        }
    }
    // P = A A^T + I is positive definite; L L^T reproduces it.
    let mut p = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            p[i * 3 + j] = (0..3).map(|k| a[i * 3 + k] * a[j * 3 + k]).sum::<f64>()
                + if i == j { 1.0 } else { 0.0 };
        }
    }
    // its LDL^T factor (L D below the diagonal, 1/d on it) reproduces it
    let mut f = p;
    assert!(positive_definite_in_place(&mut f, 3));
    let d = |k: usize| 1.0 / f[k * 3 + k];
    let l = |i: usize, k: usize| match i.cmp(&k) {
        std::cmp::Ordering::Equal => 1.0,
        std::cmp::Ordering::Greater => f[i * 3 + k] / d(k),
        std::cmp::Ordering::Less => 0.0,
    };
    for i in 0..3 {
        assert!(d(i) > 0.0);
        for j in 0..=i {
            let ldlt: f64 = (0..=j).map(|k| l(i, k) * d(k) * l(j, k)).sum();
            assert!((ldlt - p[i * 3 + j]).abs() < 1e-12 * p[i * 3 + i]);
        }
    }
    // indefinite, singular (semi-definite) and non-finite matrices are not positive definite
    for mut not in [
        [1.0, 2.0, 2.0, 1.0],
        [1.0, 1.0, 1.0, 1.0],
        [1.0, 0.0, 0.0, f64::NAN],
    ] {
        assert!(!positive_definite_in_place(&mut not, 2), "{not:?}");
    }
}

/// Entries of mixed signs and magnitudes (six decades), so that a kernel rounding in another
/// order would show in the last bits.
fn mixed(len: usize, seed: u64) -> Vec<f64> {
    let mut state = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (0..len)
        .map(|_| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = (state >> 11) as f64 / (1u64 << 53) as f64;
            let decade = ((state >> 3) % 7) as i32 - 3;
            (2.0 * u - 1.0) * 10f64.powi(decade)
        })
        .collect()
}

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// Every dispatched kernel (AVX2 where the processor has it, `simd.rs`) against its body
/// compiled for the baseline, to the bit, at every specialised size and one general size.
/// On a processor without AVX2 both are the baseline code, and the test only checks the
/// dispatch's plumbing.
#[test]
fn vectorised_kernels_agree_to_the_bit() {
    for n in [4, 5, 6, 7, 8, 9, 14, 16, 28, 49] {
        let nn = n * n;
        let a = mixed(nn, n as u64);
        let b = mixed(nn, 100 + n as u64);
        let (mut fast, mut base) = (vec![0.0; nn], vec![0.0; nn]);
        matmul_into(&a, &b, &mut fast, n);
        matmul_any(&a, &b, &mut base, n);
        assert!(same_bits(&fast, &base), "matmul, n = {n}");

        let (mut lu, mut lu_base) = (a.clone(), a.clone());
        let (mut piv, mut piv_base) = (vec![0; n], vec![0; n]);
        lu_factor_into(&mut lu, n, &mut piv).unwrap();
        lu_factor_any(&mut lu_base, n, &mut piv_base).unwrap();
        assert!(same_bits(&lu, &lu_base) && piv == piv_base, "LU, n = {n}");

        let (mut x, mut x_base) = (b[..n].to_vec(), b[..n].to_vec());
        lu_solve(&lu, &piv, n, &mut x);
        lu_solve_any(&lu, &piv, n, &mut x_base);
        assert!(same_bits(&x, &x_base), "solve, n = {n}");

        let (mut rows, mut rows_base) = (b.clone(), b.clone());
        lu_solve_rows(&lu, &piv, n, &mut rows);
        lu_solve_rows_any(&lu, &piv, n, &mut rows_base);
        assert!(same_bits(&rows, &rows_base), "row solve, n = {n}");

        let (mut lut, mut lut_base) = (vec![0.0; nn], vec![0.0; nn]);
        lu_columns_into(&lu, n, &mut lut);
        lu_columns_any(&lu, n, &mut lut_base);
        assert!(same_bits(&lut, &lut_base), "columns, n = {n}");
        let (mut y, mut y_base) = (b[..n].to_vec(), b[..n].to_vec());
        lu_solve_columns(&lut, &piv, n, &mut y);
        lu_solve_columns_any(&lut, &piv, n, &mut y_base);
        assert!(same_bits(&y, &y_base), "column solve, n = {n}");

        // A A^T + I, positive definite
        let mut p = vec![0.0; nn];
        for i in 0..n {
            for j in 0..n {
                p[i * n + j] = (0..n).map(|k| a[i * n + k] * a[j * n + k]).sum::<f64>()
                    + if i == j { 1.0 } else { 0.0 };
            }
        }
        let (mut l, mut l_base) = (p.clone(), p);
        assert!(positive_definite_in_place(&mut l, n) && ldl_any(&mut l_base, n));
        assert!(same_bits(&l, &l_base), "LDL^T, n = {n}");
    }
    for h in [3, 4, 7] {
        let w = 2 * h;
        let mut m = mixed(w * w, 7 + h as u64);
        for i in 0..h {
            for j in 0..w {
                m[i * w + j] = if j == h + i { m[i * w + j] } else { 0.0 };
            }
        }
        let x = mixed(w * w, 17 + h as u64);
        let (mut fast, mut base) = (vec![0.0; w * w], vec![0.0; w * w]);
        matmul_state_left(&m, &x, &mut fast, h);
        state_left_any(&m, &x, &mut base, h);
        assert!(same_bits(&fast, &base), "M X, h = {h}");
        matmul_state_right(&x, &m, &mut fast, h);
        state_right_any(&x, &m, &mut base, h);
        assert!(same_bits(&fast, &base), "X M, h = {h}");
    }
}

/// The written-out column solves (4, 9 and 16 unknowns) against the loops they unroll, to the
/// bit, with and without zeros in the right-hand side (the skipped steps).
#[test]
fn unrolled_column_solves_equal_the_loops() {
    for n in [4, 9, 16] {
        let a = mixed(n * n, 11 + n as u64);
        let mut lu = a.clone();
        let mut piv = vec![0; n];
        lu_factor_into(&mut lu, n, &mut piv).unwrap();
        let mut lut = vec![0.0; n * n];
        lu_columns_into(&lu, n, &mut lut);
        let mut sparse = mixed(n, 13);
        for i in (0..n).step_by(3) {
            sparse[i] = 0.0;
        }
        for b in [mixed(n, 12), sparse] {
            let (mut x, mut y) = (b.clone(), b.clone());
            lu_solve_columns(&lut, &piv, n, &mut x);
            lu_solve_columns_sized(&lut, &piv, n, &mut y);
            assert!(same_bits(&x, &y), "n = {n}");
        }
    }
}

/// The row solve at the specialised sizes against the same code at a size unknown to the
/// compiler, to the bit.
#[test]
fn specialised_row_solves_equal_the_general_one() {
    for n in [4, 6, 8, 14] {
        let mut lu = mixed(n * n, 21 + n as u64);
        let mut piv = vec![0; n];
        lu_factor_into(&mut lu, n, &mut piv).unwrap();
        let b = mixed(n * n, 22);
        let (mut x, mut y) = (b.clone(), b);
        lu_solve_rows(&lu, &piv, n, &mut x);
        lu_solve_rows_sized(&lu, &piv, std::hint::black_box(n), &mut y);
        assert!(same_bits(&x, &y), "n = {n}");
    }
}

/// The products at every specialised size (two rows at a time, an odd size's last row alone)
/// against the plain triple loop, each entry summed from zero in the order of $k$ with fused
/// multiply-adds: the same bits.
#[test]
fn products_equal_the_plain_triple_loop() {
    for n in [4, 5, 6, 7, 8, 14, 16, 28] {
        let a = mixed(n * n, 200 + n as u64);
        let b = mixed(n * n, 300 + n as u64);
        let mut fast = vec![0.0; n * n];
        matmul_into(&a, &b, &mut fast, n);
        let plain: Vec<f64> = (0..n * n)
            .map(|e| {
                let (i, j) = (e / n, e % n);
                (0..n).fold(0.0, |acc, k| f64::mul_add(a[i * n + k], b[k * n + j], acc))
            })
            .collect();
        assert!(same_bits(&fast, &plain), "n = {n}");
    }
}
