//! argmin's parameter and gradient vectors without the heap: [`Point`], up to [`CAPACITY`]
//! transformed parameters in place.
//!
//! argmin's L-BFGS does its vector algebra by value: every `sub`, `mul` or `add` of the two-loop
//! recursion, of the line search and of the state's bookkeeping returns a new vector. With
//! argmin-math's `Vec<f64>` each is an allocation, about forty per evaluation of a four-parameter
//! problem, a few per cent of a speed sweep (`docs/performance.md`). A [`Point`] is a copy on the
//! stack. Every operation is the `Vec<f64>` backend's, element by element in the same order, so
//! an optimisation gives the same bits with either type (tested below and by the sweeps).

use argmin_math::{
    ArgminAdd, ArgminDot, ArgminL1Norm, ArgminL2Norm, ArgminMinMax, ArgminMul, ArgminSignum,
    ArgminSub, ArgminZeroLike,
};

/// The most transformed parameters a [`Point`] holds: every bundled model's design parameters
/// (six for the full car) with room; a larger problem runs on `Vec<f64>`. A problem of up to
/// four ([`Point<4>`]: the half cars' springs and dampers) runs on a smaller point, which argmin
/// moves faster (its state holds six of them).
pub(crate) const CAPACITY: usize = 8;

/// What [`crate::minimise`] needs of argmin's parameter type besides argmin-math's traits:
/// conversion from and to a slice.
pub(crate) trait Coordinates: Clone {
    /// The vector holding `x`.
    fn from_slice(x: &[f64]) -> Self;
    /// Its entries.
    fn as_slice(&self) -> &[f64];
}

impl Coordinates for Vec<f64> {
    fn from_slice(x: &[f64]) -> Self {
        x.to_vec()
    }
    fn as_slice(&self) -> &[f64] {
        self
    }
}

/// Up to `N` transformed parameters, in place.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Point<const N: usize = CAPACITY> {
    len: usize,
    v: [f64; N],
}

impl<const N: usize> Point<N> {
    /// The point with `len` entries `f(i)`.
    #[inline]
    fn from_fn(len: usize, f: impl Fn(usize) -> f64) -> Self {
        let mut v = [0.0; N];
        for (i, x) in v[..len].iter_mut().enumerate() {
            *x = f(i);
        }
        Point { len, v }
    }

    /// The entries of `self` and `other` pairwise combined by `f`; the lengths must agree
    /// (as the `Vec<f64>` backend asserts).
    #[inline]
    fn zip(&self, other: &Self, f: impl Fn(f64, f64) -> f64) -> Self {
        assert_eq!(self.len, other.len, "points of different lengths");
        Point::from_fn(self.len, |i| f(self.v[i], other.v[i]))
    }
}

impl<const N: usize> Coordinates for Point<N> {
    /// # Panics
    /// For more than `N` entries ([`crate::minimise`] chooses a large enough type).
    fn from_slice(x: &[f64]) -> Self {
        assert!(x.len() <= N, "a point holds at most {N} entries");
        Point::from_fn(x.len(), |i| x[i])
    }
    fn as_slice(&self) -> &[f64] {
        &self.v[..self.len]
    }
}

impl<const N: usize> ArgminAdd<Point<N>, Point<N>> for Point<N> {
    #[inline]
    fn add(&self, other: &Point<N>) -> Point<N> {
        self.zip(other, |a, b| a + b)
    }
}

impl<const N: usize> ArgminAdd<f64, Point<N>> for Point<N> {
    #[inline]
    fn add(&self, other: &f64) -> Point<N> {
        Point::from_fn(self.len, |i| self.v[i] + other)
    }
}

impl<const N: usize> ArgminSub<Point<N>, Point<N>> for Point<N> {
    #[inline]
    fn sub(&self, other: &Point<N>) -> Point<N> {
        self.zip(other, |a, b| a - b)
    }
}

impl<const N: usize> ArgminSub<f64, Point<N>> for Point<N> {
    #[inline]
    fn sub(&self, other: &f64) -> Point<N> {
        Point::from_fn(self.len, |i| self.v[i] - other)
    }
}

impl<const N: usize> ArgminMul<Point<N>, Point<N>> for Point<N> {
    #[inline]
    fn mul(&self, other: &Point<N>) -> Point<N> {
        self.zip(other, |a, b| a * b)
    }
}

impl<const N: usize> ArgminMul<f64, Point<N>> for Point<N> {
    #[inline]
    fn mul(&self, other: &f64) -> Point<N> {
        Point::from_fn(self.len, |i| self.v[i] * other)
    }
}

/// A scalar times a point (the line search's scaled add).
impl<const N: usize> ArgminMul<Point<N>, Point<N>> for f64 {
    #[inline]
    fn mul(&self, other: &Point<N>) -> Point<N> {
        Point::from_fn(other.len, |i| other.v[i] * self)
    }
}

impl<const N: usize> ArgminDot<Point<N>, f64> for Point<N> {
    #[inline]
    fn dot(&self, other: &Point<N>) -> f64 {
        self.as_slice()
            .iter()
            .zip(other.as_slice())
            .map(|(a, b)| a * b)
            .sum()
    }
}

impl<const N: usize> ArgminL1Norm<f64> for Point<N> {
    #[inline]
    fn l1_norm(&self) -> f64 {
        self.as_slice().iter().map(|a| a.abs()).sum()
    }
}

impl<const N: usize> ArgminL2Norm<f64> for Point<N> {
    #[inline]
    fn l2_norm(&self) -> f64 {
        self.as_slice()
            .iter()
            .map(|a| a.powi(2))
            .sum::<f64>()
            .sqrt()
    }
}

impl<const N: usize> ArgminSignum for Point<N> {
    #[inline]
    fn signum(mut self) -> Self {
        for x in &mut self.v[..self.len] {
            *x = x.signum();
        }
        self
    }
}

impl<const N: usize> ArgminZeroLike for Point<N> {
    #[inline]
    fn zero_like(&self) -> Self {
        Point::from_fn(self.len, |_| 0.0)
    }
}

impl<const N: usize> ArgminMinMax for Point<N> {
    fn min(x: &Self, y: &Self) -> Self {
        x.zip(y, |a, b| if a < b { a } else { b })
    }
    fn max(x: &Self, y: &Self) -> Self {
        x.zip(y, |a, b| if a > b { a } else { b })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use argmin_math::ArgminScaledAdd;
    use proptest::prelude::*;

    /// Two vectors of one length, with signed zeros, infinities and NaN among the entries.
    fn pair() -> impl Strategy<Value = (Vec<f64>, Vec<f64>, f64)> {
        let entry = prop_oneof![
            8 => -1e6..1e6f64,
            1 => Just(0.0),
            1 => Just(-0.0),
            1 => Just(f64::INFINITY),
            1 => Just(f64::NAN),
        ];
        (1..=CAPACITY).prop_flat_map(move |n| {
            (
                prop::collection::vec(entry.clone(), n),
                prop::collection::vec(entry.clone(), n),
                -1e3..1e3f64,
            )
        })
    }

    /// The same bits, or both NaN (Rust leaves a NaN's sign and payload unspecified, so two
    /// compilations of one expression may differ there).
    fn bits(a: f64, b: f64) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    fn same(p: &Point, v: &[f64]) -> bool {
        p.as_slice().len() == v.len() && p.as_slice().iter().zip(v).all(|(&a, &b)| bits(a, b))
    }

    proptest! {
        /// Every operation argmin's L-BFGS and More-Thuente line search use gives the bits of
        /// argmin-math's `Vec<f64>` backend.
        #[test]
        fn every_operation_is_the_vec_backends((a, b, s) in pair()) {
            let (pa, pb) = (Point::from_slice(&a), Point::from_slice(&b));
            prop_assert!(same(&pa, &a));
            prop_assert!(same(&pa.add(&pb), &ArgminAdd::<Vec<f64>, Vec<f64>>::add(&a, &b)));
            prop_assert!(same(&pa.add(&s), &ArgminAdd::<f64, Vec<f64>>::add(&a, &s)));
            prop_assert!(same(&pa.sub(&pb), &ArgminSub::<Vec<f64>, Vec<f64>>::sub(&a, &b)));
            prop_assert!(same(&pa.sub(&s), &ArgminSub::<f64, Vec<f64>>::sub(&a, &s)));
            prop_assert!(same(&pa.mul(&pb), &ArgminMul::<Vec<f64>, Vec<f64>>::mul(&a, &b)));
            prop_assert!(same(&pa.mul(&s), &ArgminMul::<f64, Vec<f64>>::mul(&a, &s)));
            prop_assert!(same(
                &pa.scaled_add(&s, &pb),
                &ArgminScaledAdd::<Vec<f64>, f64, Vec<f64>>::scaled_add(&a, &s, &b)
            ));
            let dot: f64 = ArgminDot::<Vec<f64>, f64>::dot(&a, &b);
            prop_assert!(bits(pa.dot(&pb), dot));
            let l1: f64 = a.l1_norm();
            prop_assert!(bits(pa.l1_norm(), l1));
            let l2: f64 = a.l2_norm();
            prop_assert!(bits(pa.l2_norm(), l2));
            prop_assert!(same(&pa.signum(), &a.clone().signum()));
            prop_assert!(same(&pa.zero_like(), &a.zero_like()));
            prop_assert!(same(&Point::min(&pa, &pb), &<Vec<f64> as ArgminMinMax>::min(&a, &b)));
            prop_assert!(same(&Point::max(&pa, &pb), &<Vec<f64> as ArgminMinMax>::max(&a, &b)));
            // the smaller point of the half cars' problems, the same generic code
            if a.len() <= 4 {
                let (qa, qb) = (Point::<4>::from_slice(&a), Point::<4>::from_slice(&b));
                let (small, large) = (qa.scaled_add(&s, &qb), pa.scaled_add(&s, &pb));
                prop_assert!(small.as_slice().iter().zip(large.as_slice()).all(|(&x, &y)| bits(x, y)));
                prop_assert!(bits(qa.dot(&qb), dot));
            }
        }
    }
}
