//! Tolerance studies (`tolerance_study`) against independent checks: the linearised bound
//! against the corners of the tolerance box, the Monte Carlo mean against Gauss-Legendre
//! quadrature of the index over one parameter's band, the yield against the sample quantile it
//! is set to, reproducibility by seed, and the refusals.

use ridehold_optim::{tolerance_study, Constraint, OptimError, ToleranceOptions};
use ridehold_response::{evaluate, Correlation, RoadExcitation};
use ridehold_road::{Iso8608Class, Road};
use ridehold_vehicle::{thesis, Vehicle, VehicleModel};

fn pitch() -> (Vehicle, RoadExcitation) {
    // the Table 5.2 car with softer dampers than its road-holding optimum: every index has a
    // slope in every damper
    let car: Vehicle = thesis::table_5_2(8497.0, 1000.0, 14944.0, 1500.0)
        .unwrap()
        .into();
    let ex = RoadExcitation::new(
        Road::from_class(Iso8608Class::B),
        25.0,
        Correlation::Delayed,
    )
    .unwrap();
    (car, ex)
}

fn options(samples: usize, seed: u64) -> ToleranceOptions {
    ToleranceOptions {
        samples,
        seed,
        constraints: Vec::new(),
        interrupt: None,
    }
}

/// The linearised worst case is the box's extreme to first order: at 1 % on both dampers the
/// largest J1 over the four corners (by `evaluate`) departs from the nominal by the linear
/// bound's amount to within 5 % of it (the second-order remainder, about t times the
/// curvature).
#[test]
fn the_linear_bound_is_the_extreme_corner_to_first_order() {
    let (car, ex) = pitch();
    let t = 0.01;
    let tolerances = vec![
        ("front.damping".to_string(), t),
        ("rear.damping".to_string(), t),
    ];
    let s = tolerance_study(&car, &ex, &tolerances, &options(200, 7)).unwrap();
    let (cf, cr) = (
        car.parameter("front.damping").unwrap(),
        car.parameter("rear.damping").unwrap(),
    );
    let mut corners = Vec::new();
    for a in [-1.0, 1.0] {
        for b in [-1.0, 1.0] {
            let v = car
                .with_parameters(
                    &["front.damping", "rear.damping"],
                    &[cf * (1.0 + a * t), cr * (1.0 + b * t)],
                )
                .unwrap();
            corners.push(evaluate(&v, &ex).unwrap().j1);
        }
    }
    let worst = corners.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let best = corners.iter().copied().fold(f64::INFINITY, f64::min);
    let j0 = s.j1.nominal;
    assert!(
        ((worst - j0) / (s.j1.linear_worst - j0) - 1.0).abs() < 0.05,
        "{worst} {:?}",
        s.j1
    );
    assert!(
        ((j0 - best) / (j0 - s.j1.linear_best) - 1.0).abs() < 0.05,
        "{best} {:?}",
        s.j1
    );
    // every sample lies in the box, whose extremes are its corners here (J1 is monotone in each
    // damper over so small a band)
    assert!(s.j1.max <= worst * (1.0 + 1e-12) && s.j1.min >= best * (1.0 - 1e-12));
}

/// The Monte Carlo mean of J1 over a 20 % band of one damper against the band's mean by
/// 16-point Gauss-Legendre quadrature of `evaluate`, within four standard errors.
#[test]
fn the_monte_carlo_mean_matches_quadrature_over_the_band() {
    let (car, ex) = pitch();
    let t = 0.2;
    let n = 4000;
    let s = tolerance_study(
        &car,
        &ex,
        &[("front.damping".to_string(), t)],
        &options(n, 3),
    )
    .unwrap();
    // nodes and weights of Gauss-Legendre on [-1, 1], 16 points (Abramowitz & Stegun 25.4.30)
    let half: [(f64, f64); 8] = [
        (0.0950125098376374, 0.1894506104550685),
        (0.2816035507792589, 0.1826034150449236),
        (0.4580167776572274, 0.1691565193950025),
        (0.6178762444026438, 0.1495959888165767),
        (0.755404408355003, 0.1246289712555339),
        (0.8656312023878318, 0.0951585116824928),
        (0.9445750230732326, 0.0622535239386479),
        (0.9894009349916499, 0.0271524594117541),
    ];
    let c0 = car.parameter("front.damping").unwrap();
    let j = |u: f64| {
        evaluate(
            &car.with_parameter("front.damping", c0 * (1.0 + t * u))
                .unwrap(),
            &ex,
        )
        .unwrap()
        .j1
    };
    let quad: f64 = half.iter().map(|(x, w)| w * (j(*x) + j(-*x))).sum::<f64>() / 2.0;
    let error = s.j1.std / (n as f64).sqrt();
    assert!(
        (s.j1.mean - quad).abs() < 4.0 * error,
        "{} vs {quad} (se {error})",
        s.j1.mean
    );
    // the variance of a uniform band, to first order: (e t J0)^2 / 3
    assert!(s.j1.std > 0.0 && s.j1.p95 > s.j1.mean && s.j1.max >= s.j1.p95);
}

/// The yield against a limit set at the sample's 95th percentile is the nearest rank's share,
/// and a seed gives the same study again.
#[test]
fn the_yield_counts_the_designs_within_the_limits_and_the_seed_repeats() {
    let (car, ex) = pitch();
    let tolerances = vec![
        ("front.damping".to_string(), 0.15),
        ("rear.spring_stiffness".to_string(), 0.1),
    ];
    let n = 1000;
    let s = tolerance_study(&car, &ex, &tolerances, &options(n, 11)).unwrap();
    let again = tolerance_study(&car, &ex, &tolerances, &options(n, 11)).unwrap();
    assert_eq!(s, again);
    let other = tolerance_study(&car, &ex, &tolerances, &options(n, 12)).unwrap();
    assert!(s.j1.mean.to_bits() != other.j1.mean.to_bits());
    let mut o = options(n, 11);
    o.constraints = vec![Constraint::new(&car, "j1", s.j1.p95).unwrap()];
    let y = tolerance_study(&car, &ex, &tolerances, &o).unwrap();
    // 950 of the 1000 samples lie at or below the 950th smallest
    assert!((y.yield_all - 0.95).abs() < 1e-15, "{}", y.yield_all);
    assert_eq!(y.yield_each.len(), 1);
    assert!((y.yield_each[0].1 - 0.95).abs() < 1e-15);
    assert!((s.yield_all - 1.0).abs() < 1e-15);
}

#[test]
fn bad_tolerances_are_refused() {
    let (car, ex) = pitch();
    let one = |name: &str, t: f64| vec![(name.to_string(), t)];
    assert!(matches!(
        tolerance_study(&car, &ex, &one("front.damping", 1.0), &options(10, 1)),
        Err(OptimError::BadTolerance { .. })
    ));
    assert!(matches!(
        tolerance_study(&car, &ex, &one("front.damping", 0.0), &options(10, 1)),
        Err(OptimError::BadTolerance { .. })
    ));
    assert!(matches!(
        tolerance_study(&car, &ex, &one("sprung_mass", 0.1), &options(10, 1)),
        Err(OptimError::NotADesignParameter { .. })
    ));
    assert!(matches!(
        tolerance_study(&car, &ex, &one("front.damping", 0.1), &options(0, 1)),
        Err(OptimError::BadTolerance { .. })
    ));
    let twice = vec![
        ("front.damping".to_string(), 0.1),
        ("front.damping".to_string(), 0.2),
    ];
    assert!(matches!(
        tolerance_study(&car, &ex, &twice, &options(10, 1)),
        Err(OptimError::Repeated { .. })
    ));
}
