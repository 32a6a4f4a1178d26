//! The exponential and its action against nalgebra's, and the adjoint derivative against the
//! block exponential.

use super::*;

/// A lightly damped oscillator pair with stiff coupling, like a tyre row.
fn tyre_like() -> DMatrix<f64> {
    #[rustfmt::skip]
    let a = DMatrix::from_row_slice(4, 4, &[
        0.0, 0.0, 1.0, 0.0,
        0.0, 0.0, 0.0, 1.0,
        -4000.0, 60.0, -50.0, 40.0,
        25.0, -30.0, 3.0, -4.0,
    ]);
    a
}

#[test]
fn expm_action_matches_nalgebra() {
    let a = tyre_like();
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
    let a = tyre_like() * 0.1;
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
    let a = tyre_like();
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
    let a = tyre_like();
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

/// With the whole power formed for many products ([`ExpmWork::expect_applications`]), both
/// actions agree with nalgebra's exponential and with the repeated products to rounding; the
/// power is formed only when the squarings cost less than the products they save, and a new
/// prepare drops it.
#[test]
fn the_formed_power_acts_as_the_repeated_products() {
    let a = tyre_like();
    let v = [1.0, -2.0, 0.5, 3.0];
    for t in [0.05, 0.4, 3.0] {
        let mut work = ExpmWork::new(4);
        work.fix_balance(&row_major(&a));
        work.prepare(&row_major(&a), t).unwrap();
        let squarings = work.s.clamp(0, 4) as usize;
        assert!(squarings > 0, "t = {t} needs squarings for this test");
        let (mut by_products, mut by_products_t) = (vec![0.0; 4], vec![0.0; 4]);
        work.apply(&v, &mut by_products).unwrap();
        work.apply_transpose(&v, &mut by_products_t).unwrap();
        // few products: formed only when count (2^q - 1) > q n, or > n when the Fréchet
        // derivative takes its doubling route (which forms the squares anyway)
        let doubling = work.s <= 4 && !work.frechet_low_rank(1);
        let extra = if doubling { 1 } else { squarings };
        work.expect_applications(1);
        assert_eq!(work.power_ready, (1 << squarings) - 1 > extra * 4);
        work.expect_applications(100);
        assert!(work.power_ready);
        let (mut formed, mut formed_t) = (vec![0.0; 4], vec![0.0; 4]);
        work.apply(&v, &mut formed).unwrap();
        work.apply_transpose(&v, &mut formed_t).unwrap();
        let e = (&a * t).exp();
        let vv = DVector::from_row_slice(&v);
        for (ours, chain, reference) in [
            (&formed, &by_products, &e * &vv),
            (&formed_t, &by_products_t, e.transpose() * &vv),
        ] {
            let scale = reference.norm();
            let err = (DVector::from_row_slice(ours) - &reference).norm() / scale;
            assert!(err < 1e-12, "t = {t}: {err:e} against nalgebra");
            let apart = (DVector::from_row_slice(ours) - DVector::from_row_slice(chain)).norm();
            assert!(
                apart < 1e-13 * scale,
                "t = {t}: {apart:e} from the products"
            );
        }
        work.prepare(&row_major(&a), t * 1.5).unwrap();
        assert!(!work.power_ready);
    }
}

/// The derivative and the transposed action run as one copy compiled for the processor's vector width
/// (`crate::simd`): it performs the roundings of the baseline copy (the bodies called from
/// this test, compiled without those instructions) in the same order, so both agree to the bit,
/// on a second-order 8-state matrix (the structured products), by both squaring routes and
/// with the power formed.
#[test]
fn the_dispatched_copies_equal_the_baseline_to_the_bit() {
    let n = 8;
    let h = n / 2;
    // a second-order state matrix [0 I; -F -H]
    let mut a = vec![0.0; n * n];
    for i in 0..h {
        a[i * n + h + i] = 1.0;
        for j in 0..h {
            let f = ((3 * i + 5 * j) % 7) as f64 * 40.0 - 90.0 + if i == j { 900.0 } else { 0.0 };
            let d = ((2 * i + j) % 5) as f64 * 0.8 - 1.0 + if i == j { 12.0 } else { 0.0 };
            a[(h + i) * n + j] = -f;
            a[(h + i) * n + h + j] = -d;
        }
    }
    let left: Vec<f64> = (0..2 * n)
        .map(|k| ((k * 7) % 11) as f64 * 0.3 - 1.2)
        .collect();
    let right: Vec<f64> = (0..2 * n)
        .map(|k| ((k * 5) % 13) as f64 * 0.2 - 1.1)
        .collect();
    let v: Vec<f64> = (0..n).map(|k| k as f64 * 0.5 - 1.5).collect();
    let same = |x: &[f64], y: &[f64]| x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits());
    for t in [0.004, 0.05, 0.3, 2.0] {
        let mut work = ExpmWork::new(n);
        work.fix_balance(&a);
        work.prepare(&a, t).unwrap();
        for low_rank in [false, work.s <= 4] {
            let (mut fast, mut base) = (vec![0.0; n * n], vec![0.0; n * n]);
            work.adjoint_frechet_via(&left, &right, &mut fast, low_rank)
                .unwrap();
            work.adjoint_frechet_body(&left, &right, &mut base, low_rank)
                .unwrap();
            assert!(same(&fast, &base), "t = {t}, low rank {low_rank}");
        }
        for count in [1, 100] {
            work.expect_applications(count);
            let (mut fast, mut base) = (vec![0.0; n], vec![0.0; n]);
            work.apply_transpose(&v, &mut fast).unwrap();
            work.apply_transpose_body(&v, &mut base).unwrap();
            assert!(
                same(&fast, &base),
                "t = {t}, e^(A^T t) v, {count} applications"
            );
        }
    }
}

/// The number of squarings is $\lceil\log_2(\|M\|_1/\theta_{13})\rceil$ exactly: at powers of
/// two, one ulp either side of them, and between them (against `log2().ceil()`, which agrees
/// away from the powers of two).
#[test]
fn squarings_are_the_ceiling_of_the_logarithm() {
    for e in [1i32, 2, 3, 7, 30, 100, 1000, 1021] {
        let p = 2f64.powi(e);
        assert_eq!(squarings(p), e, "2^{e}");
        assert_eq!(
            squarings(f64::from_bits(p.to_bits() + 1)),
            e + 1,
            "just above 2^{e}"
        );
        assert_eq!(
            squarings(f64::from_bits(p.to_bits() - 1)),
            e,
            "just below 2^{e}"
        );
        let between = 1.5 * p;
        assert_eq!(squarings(between), between.log2().ceil() as i32);
    }
    assert_eq!(squarings(f64::from_bits(1f64.to_bits() + 1)), 1);
    assert_eq!(squarings(f64::MAX), 1024);
}

/// The transposed action at the specialised sizes (8, 6 and 14 states: the rows held in
/// registers) against nalgebra's exponential, with and without the formed power. 1e-12
/// relative, as for 4 states above: the errors measured are at most 7.3e-15.
#[test]
fn transposed_action_matches_nalgebra_at_the_bundled_sizes() {
    for n in [6, 8, 14] {
        let h = n / 2;
        // a second-order state matrix [0 I; -F -H]
        let a = DMatrix::from_fn(n, n, |i, j| match (i < h, j < h) {
            (true, true) => 0.0,
            (true, false) => f64::from(u8::from(j == i + h)),
            (false, true) => {
                -(if i - h == j { 900.0 } else { 0.0 } + ((3 * i + 5 * j) % 7) as f64 * 20.0)
            }
            (false, false) => -(if i == j { 12.0 } else { 0.0 } + ((2 * i + j) % 5) as f64 * 0.4),
        });
        let v = DVector::from_fn(n, |i, _| i as f64 * 0.5 - 1.5);
        for t in [0.01, 0.3, 2.0] {
            let reference = (&a * t).exp().transpose() * &v;
            for count in [0, 100] {
                let mut work = ExpmWork::new(n);
                work.fix_balance(&row_major(&a));
                work.prepare(&row_major(&a), t).unwrap();
                work.expect_applications(count);
                let mut out = vec![0.0; n];
                work.apply_transpose(v.as_slice(), &mut out).unwrap();
                let err = (DVector::from_vec(out) - &reference).norm() / reference.norm();
                assert!(
                    err < 1e-12,
                    "n = {n}, t = {t}, {count} applications: {err:e}"
                );
            }
        }
    }
}
