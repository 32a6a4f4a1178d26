//! `cross_check`: the engine's response against the spectral integral, and the spectral
//! route's continuity across waviness 2, where the route changes from the exact covariance of
//! the composed state to the quadrature.

mod common;

use common::*;
use ridehold_response::{cross_check, evaluate, evaluate_weighted, Correlation, RoadShape};
use ridehold_road::Iso8608Class;

/// On the delayed pitch car, white, with a cut-off and on waviness 2.5, the weighted response
/// agrees with the second route well inside the certified tolerance (the covariance is
/// certified to 1e-7 on a variance; measured agreement about 1e-10).
#[test]
fn the_engine_agrees_with_the_spectral_integral() {
    let car = pitch_table_5_2();
    let road = class(Iso8608Class::B, 25.0, Correlation::Delayed);
    for shape in [
        RoadShape::white(),
        RoadShape::new(2.0, 0.011).unwrap(),
        RoadShape::new(2.5, 0.0).unwrap(),
    ] {
        let ex = road.with_shape(shape);
        let r = evaluate_weighted(&car, &ex).unwrap();
        let c = cross_check(&car, &ex, &r).unwrap();
        // J1, J2, four head components, two wheels by two quantities, four ISO values
        assert_eq!(c.checks.len(), 14, "{shape:?}");
        let worst = c.worst().unwrap();
        assert!(
            c.passed() && worst.relative_difference() < 1e-9,
            "{shape:?}: {worst:?}"
        );
    }
}

/// A response moved by 1e-6 in one RMS value (2e-6 in its variance) fails the check, and the
/// check names it.
#[test]
fn a_wrong_value_fails_the_check_and_is_named() {
    let car = pitch_table_5_2();
    let ex = class(Iso8608Class::B, 25.0, Correlation::Delayed);
    let mut r = evaluate_weighted(&car, &ex).unwrap();
    r.wheels[1].tyre_load_rms *= 1.0 + 1e-6;
    let c = cross_check(&car, &ex, &r).unwrap();
    assert!(!c.passed());
    let worst = c.worst().unwrap();
    assert_eq!(worst.quantity, "tyre_load_rms.rear");
    assert!(
        (worst.relative_difference() - 2e-6).abs() < 1e-8,
        "{worst:?}"
    );
}

/// A head component that is rounding next to J1 (pitch of the symmetric car on in-phase
/// inputs) is held to J1's variance, not to its own digits.
#[test]
fn a_component_at_rounding_level_is_held_to_its_group() {
    let car = pitch_symmetric(20e3, 1500.0);
    let ex = class(Iso8608Class::B, 25.0, Correlation::InPhase);
    let r = evaluate(&car, &ex).unwrap();
    assert!(r.angular_acceleration_rms < 1e-6 * r.j1, "{r:?}");
    let c = cross_check(&car, &ex, &r).unwrap();
    assert!(c.passed(), "{:?}", c.worst());
}

/// The route changes at w = 2 (the composed state's exact covariance) and on either side
/// (the spectral quadrature to 1e-10). J1 is smooth in w, so the value at 2 must equal the
/// mean of its neighbours at 2 -/+ 1e-5 to the curvature term h^2 J''/2 (about 1e-11 here):
/// a quadrature error of the size the tolerance once allowed (1e-7) would show as a jump.
#[test]
fn j1_does_not_jump_across_waviness_two() {
    let car = pitch_table_5_2();
    let road = class(Iso8608Class::B, 25.0, Correlation::Delayed);
    let j1 = |w: f64| {
        evaluate(&car, &road.with_shape(RoadShape::new(w, 0.0).unwrap()))
            .unwrap()
            .j1
    };
    let h = 1e-5;
    let (below, at, above) = (j1(2.0 - h), j1(2.0), j1(2.0 + h));
    let mid = 0.5 * (below + above);
    assert!((at / mid - 1.0).abs() < 1e-9, "{below} {at} {above}");
    // and the slope is the same on both sides (no kink either)
    let (left, right) = ((at - below) / h, (above - at) / h);
    assert!((left / right - 1.0).abs() < 1e-3, "{left} {right}");
}
