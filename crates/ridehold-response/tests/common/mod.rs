//! Shared test vehicles of the integration tests.
#![allow(dead_code)]

use ridehold_response::{Correlation, RoadExcitation};
use ridehold_road::{Iso8608Class, Road};
use ridehold_vehicle::*;

/// The quarter car of section 3.5 with the given spring and damper.
pub fn qcm(ks: f64, cs: f64) -> QuarterCar {
    QuarterCar::new(QuarterCarParameters {
        sprung_mass: 250.0,
        unsprung_mass: 35.0,
        tyre_stiffness: 150e3,
        spring_stiffness: ks,
        damping: cs,
    })
    .unwrap()
}

/// The Table 4.1 roll half car with the given spring, damper and bar.
pub fn roll(ks: f64, cs: f64, kr: f64) -> RollHalfCar {
    RollHalfCar::new(RollHalfCarParameters {
        sprung_mass: 600.0,
        roll_inertia: 1050.0,
        unsprung_mass: 40.0,
        tyre_stiffness: 110e3,
        half_track: 1.25,
        head_height: 0.6,
        spring_stiffness: ks,
        damping: cs,
        anti_roll_bar_stiffness: kr,
    })
    .unwrap()
}

/// The Table 5.2 pitch half car (b2 = L - b1, errata E9) at its HCM road-holding optimum.
pub fn pitch_table_5_2() -> PitchHalfCar {
    PitchHalfCar::new(PitchHalfCarParameters {
        sprung_mass: 600.0,
        pitch_inertia: 1100.0,
        cg_to_front_axle: 1.538,
        cg_to_rear_axle: 1.062,
        head_height: 0.6,
        front: AxleParameters {
            unsprung_mass: 26.0,
            tyre_stiffness: 105e3,
            spring_stiffness: 8497.0,
            damping: 1440.0,
        },
        rear: AxleParameters {
            unsprung_mass: 56.0,
            tyre_stiffness: 121e3,
            spring_stiffness: 14944.0,
            damping: 2125.0,
        },
    })
    .unwrap()
}

/// The Table 5.1 symmetric pitch half car with the same spring and damper on both axles.
pub fn pitch_symmetric(k: f64, c: f64) -> PitchHalfCar {
    let axle = AxleParameters {
        unsprung_mass: 40.0,
        tyre_stiffness: 110e3,
        spring_stiffness: k,
        damping: c,
    };
    PitchHalfCar::new(PitchHalfCarParameters {
        sprung_mass: 600.0,
        pitch_inertia: 1100.0,
        cg_to_front_axle: 1.25,
        cg_to_rear_axle: 1.25,
        head_height: 0.6,
        front: axle,
        rear: axle,
    })
    .unwrap()
}

/// An ISO class road at a speed.
pub fn class(c: Iso8608Class, v: f64, corr: Correlation) -> RoadExcitation {
    RoadExcitation::new(Road::from_class(c), v, corr).unwrap()
}
