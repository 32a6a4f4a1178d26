//! [`Lbfgs`] against argmin's own `LBFGS` (memory 8, More-Thuente): the same iterates to the
//! bit, on test functions of every size up to [`crate::point::CAPACITY`], with both parameter
//! types, through a line-search failure, and on the thesis's pitch car.

use std::cell::Cell;

use argmin::core::{CostFunction, Error, Executor, Gradient, OptimizationResult, State};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::LBFGS;
use proptest::prelude::*;

use super::*;
use crate::minimise::{COST_TOLERANCE, GRADIENT_TOLERANCE};
use crate::point::{Coordinates, Point};

/// $f(x) = \tfrac12 x^TAx + b^Tx + c\sum_i x_i^4$ with $A = LL^T + \delta I$, refusing (an
/// error) any point with $|x_i| >$ `radius`, the way a refused evaluation of a ride problem
/// stops a line search.
struct Quartic {
    a: Vec<Vec<f64>>,
    b: Vec<f64>,
    c: f64,
    radius: f64,
    calls: Cell<u64>,
}

impl Quartic {
    fn check(&self, x: &[f64]) -> Result<(), Error> {
        self.calls.set(self.calls.get() + 1);
        if x.iter().any(|v| v.abs() > self.radius) {
            return Err(Error::msg("outside the radius"));
        }
        Ok(())
    }
}

impl CostFunction for Quartic {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
        self.check(x)?;
        let mut f = 0.0;
        for (i, xi) in x.iter().enumerate() {
            let ax: f64 = self.a[i].iter().zip(x).map(|(a, v)| a * v).sum();
            f += 0.5 * xi * ax + self.b[i] * xi + self.c * xi.powi(4);
        }
        Ok(f)
    }
}

impl Gradient for Quartic {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, x: &Vec<f64>) -> Result<Vec<f64>, Error> {
        self.check(x)?;
        Ok((0..x.len())
            .map(|i| {
                let ax: f64 = self.a[i].iter().zip(x).map(|(a, v)| a * v).sum();
                ax + self.b[i] + 4.0 * self.c * x[i].powi(3)
            })
            .collect())
    }
}

/// [`Quartic`] on argmin's parameter type `P` (a [`Point`] or a `Vec<f64>`).
struct On<P>(Quartic, std::marker::PhantomData<P>);

impl<P: Coordinates> CostFunction for On<P> {
    type Param = P;
    type Output = f64;
    fn cost(&self, x: &P) -> Result<f64, Error> {
        self.0.cost(&x.as_slice().to_vec())
    }
}

impl<P: Coordinates> Gradient for On<P> {
    type Param = P;
    type Gradient = P;
    fn gradient(&self, x: &P) -> Result<P, Error> {
        Ok(P::from_slice(&self.0.gradient(&x.as_slice().to_vec())?))
    }
}

/// What a run found: iterations, why it stopped, the best and last points and costs (bits).
fn outcome<O, S, P: Coordinates>(
    r: &OptimizationResult<O, S, LbfgsState<P>>,
) -> (u64, String, Vec<u64>, u64, Vec<u64>, u64) {
    let s = r.state();
    let bits = |p: Option<&P>| {
        p.map_or(vec![], |p| {
            p.as_slice().iter().map(|v| v.to_bits()).collect()
        })
    };
    (
        s.get_iter(),
        format!("{:?}", s.get_termination_status()),
        bits(s.get_best_param()),
        s.get_best_cost().to_bits(),
        bits(s.get_param()),
        s.get_cost().to_bits(),
    )
}

/// Both solvers from `x0` on `make()`'s problem, with the library's tolerances; the outcome
/// of each and the evaluations each asked for.
#[allow(clippy::type_complexity)]
fn both<P>(
    make: impl Fn() -> Quartic,
    x0: &[f64],
) -> (
    (u64, String, Vec<u64>, u64, Vec<u64>, u64),
    (u64, String, Vec<u64>, u64, Vec<u64>, u64),
    u64,
    u64,
)
where
    P: Coordinates
        + argmin_math::ArgminAdd<P, P>
        + argmin_math::ArgminAdd<f64, P>
        + argmin_math::ArgminSub<P, P>
        + argmin_math::ArgminSub<f64, P>
        + argmin_math::ArgminMul<P, P>
        + argmin_math::ArgminMul<f64, P>
        + argmin_math::ArgminDot<P, f64>
        + argmin_math::ArgminL1Norm<f64>
        + argmin_math::ArgminL2Norm<f64>
        + argmin_math::ArgminSignum
        + argmin_math::ArgminZeroLike
        + argmin_math::ArgminMinMax,
    f64: argmin_math::ArgminMul<P, P>,
{
    let theirs = LBFGS::new(MoreThuenteLineSearch::new(), MEMORY)
        .with_tolerance_grad(GRADIENT_TOLERANCE)
        .unwrap()
        .with_tolerance_cost(COST_TOLERANCE)
        .unwrap();
    let a = Executor::new(On::<P>(make(), Default::default()), theirs)
        .configure(|s| s.param(P::from_slice(x0)).max_iters(200))
        .run()
        .unwrap();
    let ours = Lbfgs::new(GRADIENT_TOLERANCE, COST_TOLERANCE);
    let b = Executor::new(On::<P>(make(), Default::default()), ours)
        .configure(|s| s.param(P::from_slice(x0)).max_iters(200))
        .run()
        .unwrap();
    // argmin's loses its problem when the line search fails; ours keeps it
    let calls = |r: &Option<On<P>>| r.as_ref().map_or(u64::MAX, |p| p.0.calls.get());
    let (ca, cb) = (calls(&a.problem.problem), calls(&b.problem.problem));
    (outcome(&a), outcome(&b), ca, cb)
}

/// A random [`Quartic`] of `n` variables from `seed` (a linear congruential stream).
fn quartic(n: usize, seed: u64, c: f64, radius: f64) -> impl Fn() -> Quartic {
    move || {
        let mut s = seed;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let l: Vec<Vec<f64>> = (0..n).map(|_| (0..n).map(|_| next()).collect()).collect();
        let a = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        let llt: f64 = (0..n).map(|k| l[i][k] * l[j][k]).sum();
                        llt + if i == j { 0.05 } else { 0.0 }
                    })
                    .collect()
            })
            .collect();
        let b = (0..n).map(|_| 3.0 * next()).collect();
        Quartic {
            a,
            b,
            c,
            radius,
            calls: Cell::new(0),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The same iterations, stop, best and last points and costs to the bit, and the same
    /// evaluations, on random convex quartics of 1 to 8 variables (ill-conditioned ones take more
    /// than [`MEMORY`] iterations, so the memory is full and drops its oldest pair), on argmin's
    /// `Vec<f64>` and on [`Point`].
    #[test]
    fn every_iterate_is_argmins(
        n in 1usize..=8,
        seed in any::<u64>(),
        c in prop_oneof![Just(0.0), 1e-3..1.0f64],
        x0 in prop::collection::vec(-3.0..3.0f64, 8),
    ) {
        let make = quartic(n, seed, c, f64::INFINITY);
        let (a, b, ca, cb) = both::<Vec<f64>>(&make, &x0[..n]);
        prop_assert_eq!(&a, &b);
        // argmin asks again for the gradient at each accepted point, which `Lbfgs` takes
        // from its line search
        prop_assert_eq!(ca, cb + a.0);
        let (p, q, _, _) = both::<Point>(&make, &x0[..n]);
        prop_assert_eq!(&p, &q);
        prop_assert_eq!(&p, &a);
    }
}

/// The runs behind the property test do reach the full memory: an ill-conditioned quartic
/// takes more than [`MEMORY`] iterations, with the same result from both solvers.
#[test]
fn a_long_run_drops_its_oldest_pairs_as_argmin_does() {
    let make = quartic(8, 7, 0.0, f64::INFINITY);
    let (a, b, ca, cb) = both::<Point>(&make, &[2.0; 8]);
    assert!(a.0 > MEMORY as u64 + 2, "only {} iterations", a.0);
    assert_eq!(a, b);
    assert_eq!(ca, cb + a.0, "one gradient call fewer an iteration");
}

/// A line search that meets an evaluation error stops the run as argmin's does: the same
/// `SolverExit` message, iterations and best point.
#[test]
fn a_failed_line_search_stops_as_argmins() {
    // the first step from 2.9 overshoots the radius 3 of a steep quadratic
    let make = quartic(2, 11, 0.0, 3.0);
    let (a, b, ca, _) = both::<Point>(&make, &[2.9, -2.9]);
    assert!(a.1.contains("Line search terminated with"), "{}", a.1);
    assert!(a.1.contains("outside the radius"), "{}", a.1);
    assert_eq!(
        ca,
        u64::MAX,
        "argmin loses its problem in a failed line search"
    );
    assert_eq!(a, b);
}

/// On the thesis's pitch car (Table 5.2, delayed rear input), both indices, at a slow, a
/// middle and the highest speed of Fig. 5.8's sweep, from the QCM start and from a start far
/// from the optimum: argmin's iterates, stop and evaluations, to the bit.
#[test]
fn the_pitch_cars_optima_are_argmins() {
    use ridehold_response::{Correlation, Index, RoadExcitation};
    use ridehold_road::{Iso8608Class, Road};

    use crate::problem::{transforms, Boxed, Objective, Setup};

    let car = ridehold_vehicle::thesis::table_5_2(10e3, 1500.0, 10e3, 1500.0).unwrap();
    let names: Vec<String> = [
        "front.spring_stiffness",
        "front.damping",
        "rear.spring_stiffness",
        "rear.damping",
    ]
    .map(String::from)
    .to_vec();
    let ts = transforms(&names, &[]).unwrap();
    for index in [Index::RoadHolding, Index::Comfort] {
        let qcm = crate::qcm::qcm_optimum(&car, index, &names).unwrap();
        for start in [qcm, vec![40e3, 300.0, 3e3, 6000.0]] {
            let x0: Vec<f64> = start
                .iter()
                .zip(&ts)
                .map(|(&s, t)| t.unconstrained(s))
                .collect();
            for speed in [1.0, 25.0, 70.0] {
                let road = Road::from_class(Iso8608Class::B);
                let ex = RoadExcitation::new(road, speed, Correlation::Delayed).unwrap();
                let setup = Setup::new(&car, &ex, &names, &ts, false).unwrap();
                let f0 = setup.value_at(&x0, index).unwrap();
                let (ea, eb) = (Cell::new(0), Cell::new(0));
                let problem = |e| {
                    Boxed::<_, Point<4>>::new(setup.problem(Objective::Index(index), f0, None, e))
                };
                let theirs = LBFGS::new(MoreThuenteLineSearch::new(), MEMORY)
                    .with_tolerance_grad(GRADIENT_TOLERANCE)
                    .unwrap()
                    .with_tolerance_cost(COST_TOLERANCE)
                    .unwrap();
                let a = Executor::new(problem(&ea), theirs)
                    .configure(|s| s.param(Point::from_slice(&x0)).max_iters(500))
                    .run()
                    .unwrap();
                let ours = Lbfgs::new(GRADIENT_TOLERANCE, COST_TOLERANCE);
                let b = Executor::new(problem(&eb), ours)
                    .configure(|s| s.param(Point::from_slice(&x0)).max_iters(500))
                    .run()
                    .unwrap();
                let what = format!("{index:?} at {speed} m/s from {start:?}");
                assert_eq!(outcome(&a), outcome(&b), "{what}");
                assert_eq!(ea.get(), eb.get(), "{what}: evaluations");
                assert!(ea.get() > 3, "{what}: {} evaluations", ea.get());
                assert!(outcome(&a).1.contains("SolverConverged"), "{what}");
            }
        }
    }
}
