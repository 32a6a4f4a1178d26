//! The grid and the sweeps against point-by-point evaluation.

use ridehold_optim::studies::grid;
use ridehold_optim::OptimError;
use ridehold_response::{evaluate_with, Correlation, Index, Solver};
use ridehold_road::Iso8608Class;
use ridehold_vehicle::*;

/// The prepared-evaluator grid (design parameters) and the general grid (a mass) agree with
/// Bartels-Stewart point by point; the layout is row-major in y then x.
#[test]
fn grids_match_pointwise_evaluation() {
    let car = thesis::table_5_2_road_holding().unwrap();
    let ex =
        ridehold_response::RoadExcitation::from_class(Iso8608Class::B, 25.0, Correlation::Delayed)
            .unwrap();
    let xs = [4e3, 9e3, 30e3];
    let ys = [500.0, 1500.0];
    for (index, (xname, yname)) in [
        (
            Index::RoadHolding,
            ("front.spring_stiffness", "front.damping"),
        ),
        (Index::Comfort, ("rear.damping", "sprung_mass")),
    ] {
        let ys: Vec<f64> = if yname == "sprung_mass" {
            vec![450.0, 700.0]
        } else {
            ys.to_vec()
        };
        let g = grid(&car, &ex, index, (xname, &xs), (yname, &ys)).unwrap();
        assert_eq!(g.len(), 6);
        for (iy, &y) in ys.iter().enumerate() {
            for (ix, &x) in xs.iter().enumerate() {
                let v = car
                    .with_parameter(yname, y)
                    .unwrap()
                    .with_parameter(xname, x)
                    .unwrap();
                let want = index.of(&evaluate_with(&v, &ex, Solver::BartelsStewart).unwrap());
                let got = g[iy * xs.len() + ix];
                assert!((got - want).abs() < 1e-9 * want, "{xname}={x}, {yname}={y}");
            }
        }
    }
    // a value the model rejects is the model's error on both paths
    for (x, y) in [
        ("front.damping", "rear.damping"),
        ("front.damping", "sprung_mass"),
    ] {
        let e = grid(&car, &ex, Index::Comfort, (x, &[-1.0]), (y, &[600.0])).unwrap_err();
        assert!(
            matches!(e, OptimError::Vehicle(VehicleError::NotPositive { ref field, .. }) if field == "front.damping"),
            "{e:?}"
        );
    }
}

/// The speed sweep moves one prepared engine from speed to speed; its optima are, to the bit,
/// those of `optimise` at each speed with the same warm start (an engine prepared afresh on each
/// road), on the pitch car (road holding and ISO 2631-1 comfort) and the full car (comfort).
#[test]
fn a_sweep_is_optimise_at_each_speed() {
    use ridehold_optim::studies::speed_sweep;
    use ridehold_optim::{optimise, Options};
    fn check<V: VehicleModel>(car: &V, index: Index) {
        let ex = ridehold_response::RoadExcitation::from_class(
            Iso8608Class::B,
            25.0,
            Correlation::Delayed,
        )
        .unwrap();
        let options = Options::new(index);
        let speeds = [5.0, 17.5, 30.0];
        let swept = speed_sweep(car, &ex, &options, &speeds).unwrap();
        let mut opts = options.clone();
        for (point, &speed) in swept.iter().zip(&speeds) {
            let road = ridehold_response::RoadExcitation::from_class(
                Iso8608Class::B,
                speed,
                Correlation::Delayed,
            )
            .unwrap();
            let alone = optimise(car, &road, &opts).unwrap();
            assert_eq!(
                format!("{:?}", point.optimum),
                format!("{alone:?}"),
                "{} at {speed} m/s",
                car.model_name()
            );
            opts.start = Some(alone.parameters.iter().map(|(_, v)| *v).collect());
            opts.vary = Some(alone.parameters.iter().map(|(n, _)| n.clone()).collect());
        }
    }
    check(
        &thesis::table_5_2_road_holding().unwrap(),
        Index::RoadHolding,
    );
    check(&FullCar::example(), Index::Comfort);
    // the composed engine (ISO 2631-1 weighting filters), whose report responses come from the
    // general path and are then reused by the next speed's evaluations in place
    check(
        &thesis::table_5_2_road_holding().unwrap(),
        Index::ComfortIso2631,
    );
}

/// `speed_sweep_each` hands the points over in the order of the speeds, each as `speed_sweep`
/// finds it (to the bit); the first error of the callback ends the sweep there (no later speed
/// is optimised), and an optimisation's error comes out converted into the caller's type.
#[test]
fn a_streamed_sweep_is_the_sweep_and_stops_at_the_first_error() {
    use ridehold_optim::studies::{speed_sweep, speed_sweep_each};
    use ridehold_optim::Options;
    #[derive(Debug)]
    enum Stop {
        Optim(OptimError),
        Enough,
    }
    impl From<OptimError> for Stop {
        fn from(e: OptimError) -> Self {
            Stop::Optim(e)
        }
    }
    let car = thesis::table_5_2_road_holding().unwrap();
    let ex =
        ridehold_response::RoadExcitation::from_class(Iso8608Class::B, 25.0, Correlation::Delayed)
            .unwrap();
    let options = Options::new(Index::RoadHolding);
    let speeds = [5.0, 10.0, 15.0, 20.0];
    let swept = speed_sweep(&car, &ex, &options, &speeds).unwrap();
    let mut seen = Vec::new();
    let stopped = speed_sweep_each(&car, &ex, &options, &speeds, |p| {
        seen.push(format!("{} {:?}", p.speed, p.optimum));
        if seen.len() == 2 {
            Err(Stop::Enough)
        } else {
            Ok(())
        }
    });
    assert!(matches!(stopped, Err(Stop::Enough)), "{stopped:?}");
    let expected: Vec<String> = swept[..2]
        .iter()
        .map(|p| format!("{} {:?}", p.speed, p.optimum))
        .collect();
    assert_eq!(seen, expected);
    let unknown = Options {
        vary: Some(vec!["front.nothing".into()]),
        ..options
    };
    let mut calls = 0;
    let failed = speed_sweep_each(&car, &ex, &unknown, &speeds, |_| {
        calls += 1;
        Ok::<(), Stop>(())
    });
    assert!(
        matches!(
            failed,
            Err(Stop::Optim(OptimError::NotADesignParameter { .. }))
        ),
        "{failed:?}"
    );
    assert_eq!(calls, 0);
}

/// A sweep that does not report the vehicle's own design (`Options::report_initial`, what
/// `ridehold sweep` does for its CSV, which has no column for it) finds the same optima, to
/// the bit, with the same QCM baseline, and reports no own design; by default every point
/// reports it, the response of the unchanged vehicle at that speed.
#[test]
fn a_sweep_without_the_own_design_finds_the_same_optima() {
    use ridehold_optim::studies::speed_sweep;
    use ridehold_optim::{Optimum, Options};
    let car = thesis::table_5_2_road_holding().unwrap();
    let ex =
        ridehold_response::RoadExcitation::from_class(Iso8608Class::B, 25.0, Correlation::Delayed)
            .unwrap();
    let speeds = [5.0, 17.5, 30.0];
    let options = Options::new(Index::RoadHolding);
    let with = speed_sweep(&car, &ex, &options, &speeds).unwrap();
    let without = speed_sweep(
        &car,
        &ex,
        &Options {
            report_initial: false,
            ..options.clone()
        },
        &speeds,
    )
    .unwrap();
    for ((a, b), &speed) in with.iter().zip(&without).zip(&speeds) {
        assert!(b.optimum.initial.is_none());
        let own = a.optimum.initial.as_ref().expect("reported by default");
        let road = ridehold_response::RoadExcitation::from_class(
            Iso8608Class::B,
            speed,
            Correlation::Delayed,
        )
        .unwrap();
        let direct = ridehold_response::evaluate(&car, &road).unwrap();
        assert!(
            (own.j2 - direct.j2).abs() <= 1e-12 * direct.j2,
            "{speed} m/s"
        );
        let without_own = |o: &Optimum<_>| {
            format!(
                "{:?}",
                Optimum {
                    initial: None,
                    ..o.clone()
                }
            )
        };
        assert_eq!(
            without_own(&a.optimum),
            without_own(&b.optimum),
            "{speed} m/s"
        );
    }
}

/// Issue 35.6: a grid the spectral route would take hours over is refused before it starts,
/// naming the estimate; a small one on the same road runs.
#[test]
fn a_grid_beyond_the_time_budget_is_refused_up_front() {
    let car = FullCar::example();
    let road = ridehold_response::RoadExcitation::new(
        ridehold_road::Road::from_class(Iso8608Class::B),
        25.0,
        Correlation::Delayed,
    )
    .unwrap()
    .with_shape(ridehold_response::RoadShape::new(2.5, 0.0).unwrap());
    let xs: Vec<f64> = (0..1000).map(|k| 1000.0 + k as f64).collect();
    let ys: Vec<f64> = (0..1000).map(|k| 1000.0 + k as f64).collect();
    // (computed, the million points would take hours: the test would not end)
    match grid(
        &car,
        &road,
        Index::Comfort,
        ("front.damping", &xs),
        ("rear.damping", &ys),
    ) {
        Err(OptimError::BadRange { reason, .. }) => {
            assert!(
                reason.contains("budget") && reason.contains("spectral"),
                "{reason}"
            )
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
    let small = grid(
        &car,
        &road,
        Index::Comfort,
        ("front.damping", &xs[..3]),
        ("rear.damping", &ys[..3]),
    )
    .unwrap();
    assert_eq!(small.len(), 9);
}
