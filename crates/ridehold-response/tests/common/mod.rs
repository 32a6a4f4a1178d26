//! Shared test vehicles of the integration tests.
#![allow(dead_code)]

use ridehold_vehicle::*;

/// The quarter car of section 3.5 with the given spring and damper.
pub fn qcm(ks: f64, cs: f64) -> QuarterCar {
    thesis::section_3_5(ks, cs).unwrap()
}

/// The Table 4.1 roll half car with the given spring, damper and bar.
pub fn roll(ks: f64, cs: f64, kr: f64) -> RollHalfCar {
    thesis::table_4_1(ks, cs, kr).unwrap()
}

/// The Table 5.2 pitch half car (b2 = L - b1, errata E9) at its HCM road-holding optimum.
pub fn pitch_table_5_2() -> PitchHalfCar {
    thesis::table_5_2_road_holding().unwrap()
}

/// The Table 5.1 symmetric pitch half car with the same spring and damper on both axles.
pub fn pitch_symmetric(k: f64, c: f64) -> PitchHalfCar {
    thesis::table_5_1(k, c).unwrap()
}

/// An ISO 8608 class road (a test's own values, valid by construction).
pub fn class(
    class: ridehold_road::Iso8608Class,
    speed: f64,
    correlation: ridehold_response::Correlation,
) -> ridehold_response::RoadExcitation {
    ridehold_response::RoadExcitation::from_class(class, speed, correlation).unwrap()
}
