//! The thesis's reference vehicles, defined once: the tests, benchmarks, examples and the
//! reproduction (`cargo xtask reproduce`) all build them from here, and the bundled files in
//! `examples/vehicles/` are tested against them (`ridehold-cli`'s `tests/cli.rs`).
//!
//! The rates are arguments because every study varies them; the masses, tyres and geometry are the
//! thesis's. Each function validates like the model's constructor.

use crate::{
    AxleParameters, PitchHalfCar, PitchHalfCarParameters, QuarterCar, QuarterCarParameters,
    RollHalfCar, RollHalfCarParameters, VehicleError, VehicleModel,
};

/// Head height $l$ \[m\] of Table 4.1, used for the pitch cars too (chapter 5 gives none).
pub const HEAD_HEIGHT: f64 = 0.6;

/// The quarter car of section 3.5: $m_s = 250$ kg, $m_u = 35$ kg, $k_t = 150$ kN/m.
///
/// # Errors
/// The constructor's validation of `spring_stiffness` \[N/m\] and `damping` \[N s/m\].
pub fn section_3_5(spring_stiffness: f64, damping: f64) -> Result<QuarterCar, VehicleError> {
    QuarterCar::new(QuarterCarParameters {
        sprung_mass: 250.0,
        unsprung_mass: 35.0,
        tyre_stiffness: 150e3,
        spring_stiffness,
        damping,
    })
}

/// The roll half car of Table 4.1 (per-wheel values): $m_s = 600$ kg, $I_x = 1050$ kg m$^2$,
/// $m_u = 40$ kg, $k_t = 110$ kN/m, $a = 1.25$ m, $l = 0.6$ m.
///
/// # Errors
/// The constructor's validation of the spring \[N/m\], damper \[N s/m\] and bar \[N/m\].
pub fn table_4_1(
    spring_stiffness: f64,
    damping: f64,
    anti_roll_bar_stiffness: f64,
) -> Result<RollHalfCar, VehicleError> {
    RollHalfCar::new(RollHalfCarParameters {
        sprung_mass: 600.0,
        roll_inertia: 1050.0,
        unsprung_mass: 40.0,
        tyre_stiffness: 110e3,
        half_track: 1.25,
        head_height: HEAD_HEIGHT,
        spring_stiffness,
        damping,
        anti_roll_bar_stiffness,
    })
}

/// The symmetric pitch half car of Table 5.1 with spring `k` \[N/m\] and damper `c` \[N s/m\] on
/// both axles: $m_s = 600$ kg, $I_y = 1100$ kg m$^2$, $b_1 = b_2 = 1.25$ m, $m_f = m_r = 40$ kg,
/// $k_{tf} = k_{tr} = 110$ kN/m, $l$ = [`HEAD_HEIGHT`].
///
/// # Errors
/// The constructor's validation of the rates.
pub fn table_5_1(k: f64, c: f64) -> Result<PitchHalfCar, VehicleError> {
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
        head_height: HEAD_HEIGHT,
        head_ahead: 0.0,
        front: axle,
        rear: axle,
    })
}

/// The 60 % front / 40 % rear car of section 5.2.2 (case 2): Table 5.1 with $b_1 = 1.5$ m,
/// $b_2 = 1.0$ m, the front unsprung mass and tyre 20 % up ($m_f = 48$ kg, $k_{tf} = 132$ kN/m)
/// and the rear 20 % down ($m_r = 32$ kg, $k_{tr} = 88$ kN/m), with the given rates.
///
/// # Errors
/// The constructor's validation of the rates.
pub fn section_5_2_2(
    front_spring: f64,
    front_damper: f64,
    rear_spring: f64,
    rear_damper: f64,
) -> Result<PitchHalfCar, VehicleError> {
    pitch(
        (1.0, 1.5),
        (48.0, 132e3, front_spring, front_damper),
        (32.0, 88e3, rear_spring, rear_damper),
    )
}

/// The asymmetric pitch half car of Table 5.2 with the given rates: $m_s = 600$ kg,
/// $I_y = 1100$ kg m$^2$, $b_1 = 1.062$ m, $b_2 = L - b_1 = 1.538$ m (the printed $b_2$ does not
/// add up to $L = 2.6$ m: errata E9), $m_f = 26$ kg, $m_r = 56$ kg, $k_{tf} = 105$ kN/m,
/// $k_{tr} = 121$ kN/m, $l$ = [`HEAD_HEIGHT`].
///
/// # Errors
/// The constructor's validation of the rates.
pub fn table_5_2(
    front_spring: f64,
    front_damper: f64,
    rear_spring: f64,
    rear_damper: f64,
) -> Result<PitchHalfCar, VehicleError> {
    pitch(
        (1.538, 1.062),
        (26.0, 105e3, front_spring, front_damper),
        (56.0, 121e3, rear_spring, rear_damper),
    )
}

/// Table 5.2 as printed: the QCM and HCM rates of the asymmetric car, front then rear
/// (`[front, rear]`), springs \[N/m\], dampers \[N s/m\]. The reproduction compares against these
/// (`docs/results/table-5-2.md`); they are data of the thesis, not of ridehold.
pub mod table_5_2_printed {
    /// Comfort springs $k_{i,QCM,J_1} = \pi^2 m_{s,i}$ (Eq. 5.24).
    pub const QCM_COMFORT_SPRING: [f64; 2] = [2420.0, 3502.0];
    /// QCM comfort dampers (Eq. 3.30 at those springs).
    pub const QCM_COMFORT_DAMPER: [f64; 2] = [123.3, 204.4];
    /// HCM comfort dampers at the comfort springs.
    pub const HCM_COMFORT_DAMPER: [f64; 2] = [182.2, 207.5];
    /// QCM road-holding springs (Eq. 3.34).
    pub const QCM_ROAD_SPRING: [f64; 2] = [9058.0, 14246.0];
    /// QCM road-holding dampers (Eq. 3.35).
    pub const QCM_ROAD_DAMPER: [f64; 2] = [1417.0, 2089.0];
    /// HCM road-holding springs.
    pub const HCM_ROAD_SPRING: [f64; 2] = [8497.0, 14944.0];
    /// HCM road-holding dampers.
    pub const HCM_ROAD_DAMPER: [f64; 2] = [1440.0, 2125.0];
}

/// The comfort minimum of Fig. 5.7 (case 3: the symmetric Table 5.1 car with the comfort
/// springs of Eq. 5.24, delayed input, 25 m/s) as printed: $(c_f, c_r)$ over the QCM comfort
/// damper.
pub const FIG_5_7_COMFORT_MINIMUM: (f64, f64) = (1.197, 1.097);

/// [`table_5_2`] at the thesis's printed HCM road-holding optimum: $k_f = 8497$,
/// $k_r = 14944$ N/m, $c_f = 1440$, $c_r = 2125$ N s/m.
///
/// # Errors
/// None for these values; the signature is [`table_5_2`]'s.
pub fn table_5_2_road_holding() -> Result<PitchHalfCar, VehicleError> {
    use table_5_2_printed::{HCM_ROAD_DAMPER as C, HCM_ROAD_SPRING as K};
    table_5_2(K[0], C[0], K[1], C[1])
}

/// Section 5.3's first sensitivity case (Fig. 5.14): `car` with a body 40 kg lighter.
///
/// # Errors
/// The model's validation of the new mass (a body of 40 kg or less).
pub fn section_5_3_lighter_body(car: &PitchHalfCar) -> Result<PitchHalfCar, VehicleError> {
    car.with_parameter("sprung_mass", car.parameters().sprung_mass - 40.0)
}

/// Section 5.3's second sensitivity case (Fig. 5.15): `car` with both tyres 15 % softer.
///
/// # Errors
/// None for a valid car; the signature is the model's.
pub fn section_5_3_softer_tyres(car: &PitchHalfCar) -> Result<PitchHalfCar, VehicleError> {
    let p = car.parameters();
    car.with_parameter("front.tyre_stiffness", 0.85 * p.front.tyre_stiffness)?
        .with_parameter("rear.tyre_stiffness", 0.85 * p.rear.tyre_stiffness)
}

/// A pitch car with the Table 5.1 body: `(b2, b1)` and per axle
/// `(unsprung mass, tyre, spring, damper)`.
fn pitch(
    (b2, b1): (f64, f64),
    front: (f64, f64, f64, f64),
    rear: (f64, f64, f64, f64),
) -> Result<PitchHalfCar, VehicleError> {
    let axle = |(m, kt, k, c): (f64, f64, f64, f64)| AxleParameters {
        unsprung_mass: m,
        tyre_stiffness: kt,
        spring_stiffness: k,
        damping: c,
    };
    PitchHalfCar::new(PitchHalfCarParameters {
        sprung_mass: 600.0,
        pitch_inertia: 1100.0,
        cg_to_front_axle: b2,
        cg_to_rear_axle: b1,
        head_height: HEAD_HEIGHT,
        head_ahead: 0.0,
        front: axle(front),
        rear: axle(rear),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::VehicleModel;

    #[test]
    fn the_vehicles_are_the_thesis_s() {
        let t = table_5_2_road_holding().unwrap();
        let p = t.parameters();
        assert!((t.wheelbase() - 2.6).abs() < 1e-12);
        assert!(p.front.unsprung_mass - 26.0 == 0.0 && p.rear.tyre_stiffness - 121e3 == 0.0);
        // section 5.2.2: the front axle carries b1/L = 60 % of the body (Eq. 5.22)
        let c2 = section_5_2_2(1e4, 1e3, 1e4, 1e3).unwrap();
        let q = c2.parameters();
        let front_share = q.cg_to_rear_axle / c2.wheelbase();
        assert!((front_share - 0.6).abs() < 1e-12);
        assert!(table_4_1(10e3, 1e3, 0.0).is_ok());
        assert!(matches!(
            table_4_1(10e3, 1e3, -1.0),
            Err(VehicleError::Negative { .. })
        ));
        assert!(matches!(
            section_3_5(16e3, 0.0),
            Err(VehicleError::NotPositive { .. })
        ));
        let sym = table_5_1(1e4, 1e3).unwrap();
        assert!(sym.parameter("head_height").unwrap() - HEAD_HEIGHT == 0.0);
    }
}
