//! The rational coherence in the composed state (the sum and the difference of the tracks as
//! shaping filters, `composed/road.rs`) against the spectral route, which integrates the
//! cross-spectra $\gamma G_d$ directly: two independent computations of the same covariance.

use ridehold_response::{
    Composed, Correlation, Engine, Index, Measure, RideResponse, RoadExcitation, RoadShape,
    SpectralEngine,
};
use ridehold_road::{Coherence, Iso8608Class, Road};
use ridehold_vehicle::{FullCar, FullCarParameters, RollHalfCar, VehicleModel};

fn road(correlation: Correlation, shape: RoadShape, corner: f64) -> RoadExcitation {
    RoadExcitation::new(Road::from_class(Iso8608Class::B), 25.0, correlation)
        .unwrap()
        .with_shape(shape)
        .with_coherence(Coherence::rational(corner).unwrap())
}

/// The car of [`FullCar::example`] with the rear half track `rear` (unequal half tracks: the
/// four wheels on two tracks still, the rational coherence being between the tracks).
fn full_car(rear: f64) -> FullCar {
    let mut p: FullCarParameters = *FullCar::example().parameters();
    p.rear.half_track = rear;
    FullCar::new(p).unwrap()
}

/// Every value of two responses, named.
fn values(r: &RideResponse) -> Vec<(String, f64)> {
    let mut v = vec![
        ("j1".to_string(), r.j1),
        ("j2".to_string(), r.j2),
        ("vertical".to_string(), r.vertical_acceleration_rms),
        ("lateral".to_string(), r.lateral_acceleration_rms),
        ("fore-aft".to_string(), r.fore_aft_acceleration_rms),
    ];
    for w in &r.wheels {
        v.push((format!("{}.tyre_load", w.wheel), w.tyre_load_rms));
        v.push((format!("{}.travel", w.wheel), w.suspension_deflection_rms));
    }
    if let Some(iso) = &r.iso2631 {
        v.push(("iso2631".to_string(), iso.total));
    }
    v
}

/// The response of `car` on `ex` by the composed engine and by the spectral route.
fn routes<V: VehicleModel>(
    car: &V,
    ex: &RoadExcitation,
    weighted: bool,
) -> (RideResponse, RideResponse) {
    let composed = Composed::new(car, ex, &[], weighted)
        .unwrap()
        .response(&[])
        .unwrap();
    let spectral = SpectralEngine::new(car, ex, &[], weighted)
        .unwrap()
        .response(&[])
        .unwrap();
    (composed, spectral)
}

/// The composed and the spectral route agree to well within the spectral route's tolerance
/// (1e-10 on the variance; 1e-8 on an RMS value leaves room for the composed route's
/// certified 1e-9 and the quadrature's own error) on the full car with equal and unequal half
/// tracks and the roll half car, on a white road and with a cut-off, delayed and in phase,
/// with and without the ISO 2631-1 filters.
#[test]
fn the_composed_state_is_the_spectral_integral() {
    let roll: RollHalfCar = ridehold_vehicle::thesis::table_4_1(16e3, 1500.0, 5e3).unwrap();
    let mut compared = 0;
    for shape in [RoadShape::white(), RoadShape::new(2.0, 0.01).unwrap()] {
        for correlation in [Correlation::Delayed, Correlation::InPhase] {
            for weighted in [false, true] {
                for corner in [0.02, 0.2] {
                    let ex = road(correlation, shape, corner);
                    let cases = [
                        ("full car", routes(&full_car(0.75), &ex, weighted)),
                        (
                            "full car, rear half track 0.70 m",
                            routes(&full_car(0.70), &ex, weighted),
                        ),
                        ("roll half car", routes(&roll, &ex, weighted)),
                    ];
                    for (car, (composed, spectral)) in &cases {
                        for ((name, a), (_, b)) in values(composed).iter().zip(values(spectral)) {
                            assert!(
                                (a - b).abs() <= 1e-8 * b.abs(),
                                "{car}, {shape:?}, {correlation:?}, weighted {weighted}, corner {corner}: {name} {a} against {b}"
                            );
                            compared += 1;
                        }
                    }
                }
            }
        }
    }
    assert!(compared > 200, "{compared}");
}

/// The engine takes the composed state for the rational coherence, and its exact adjoint
/// gradient is the central difference of its values.
#[test]
fn the_composed_gradient_is_the_central_difference() {
    let car = full_car(0.72);
    for shape in [RoadShape::white(), RoadShape::new(2.0, 0.005).unwrap()] {
        let ex = road(Correlation::Delayed, shape, 0.05);
        let names = [
            "front.damping",
            "rear.spring_stiffness",
            "rear.anti_roll_bar_stiffness",
        ];
        let mut e = Engine::new(&car, &ex, &names, true).unwrap();
        assert!(matches!(e, Engine::Composed(_)), "{e:?}");
        let x0: Vec<f64> = names.iter().map(|n| car.parameter(n).unwrap()).collect();
        let measure = [
            (Measure::Index(Index::Comfort), 1.0),
            (Measure::Index(Index::RoadHolding), 1e-4),
            (Measure::Index(Index::ComfortIso2631), 0.5),
        ];
        e.response(&x0).unwrap();
        let (_, g) = e.gradient(&measure).unwrap();
        for k in 0..names.len() {
            let h = 1e-5 * x0[k];
            let mut value = |s: f64| {
                let mut x = x0.clone();
                x[k] += s * h;
                e.response(&x).unwrap();
                e.gradient(&measure).unwrap().0
            };
            let fd = (value(1.0) - value(-1.0)) / (2.0 * h);
            // central difference at h = 1e-5 p: O(h^2) truncation, rounding 1e-16 / 1e-5
            assert!(
                (g[k] - fd).abs() < 1e-6 * g[k].abs(),
                "{shape:?} {}: {} against {fd}",
                names[k],
                g[k]
            );
        }
    }
}
