//! The thesis set-ups used by several tables and figures, built once here.

use anyhow::Result;
use ridehold_optim::qcm::{comfort_reference_spring, equivalent_quarter_cars};
use ridehold_optim::studies::{speed_sweep, SweepPoint};
use ridehold_optim::{optimise, Optimum, Options};
use ridehold_response::{Correlation, Index, RoadExcitation};
use ridehold_road::{Iso8608Class, Road};
use ridehold_vehicle::closed_form::quarter_car as qc;
use ridehold_vehicle::{
    thesis, AxleParameters, PitchHalfCar, PitchHalfCarParameters, VehicleModel,
};

/// $(m_s, m_u, k_t)$ of the equivalent quarter car of `car`'s first corner, from the library's
/// split (`ridehold_optim::qcm`).
pub fn corner<V: VehicleModel>(car: &V) -> Result<(f64, f64, f64)> {
    let c = equivalent_quarter_cars(car)?
        .into_iter()
        .next()
        .ok_or_else(|| anyhow::anyhow!("{} has no corner", car.model_name()))?;
    Ok((c.sprung_mass, c.unsprung_mass, c.tyre_stiffness))
}

/// The section 3.5 QCM's $(m_s, m_u, k_t)$ (250 kg, 35 kg, 150 kN/m).
pub fn qcm_corner() -> Result<(f64, f64, f64)> {
    corner(&thesis::section_3_5(16e3, 1200.0)?)
}

/// The corner of the Table 4.1 roll car and of each axle of the symmetric Table 5.1 car:
/// $(m_s/2, m_u, k_t)$ = (300 kg, 40 kg, 110 kN/m).
pub fn table_4_1_corner() -> Result<(f64, f64, f64)> {
    corner(&thesis::table_4_1(10e3, 1000.0, 0.0)?)
}

/// Table 5.1's symmetric car with the comfort springs $\pi^2 m_{s,i}$ of Eq. (5.24); the
/// dampers (500 N s/m) are only a placeholder: every study varies them and starts from the QCM.
pub fn table_5_1_comfort() -> Result<PitchHalfCar> {
    let (ms, _, _) = table_4_1_corner()?;
    Ok(thesis::table_5_1(comfort_reference_spring(ms), 500.0)?)
}

/// The QCM comfort damper of either axle of [`table_5_1_comfort`], Eq. (3.30).
pub fn table_5_1_qcm_comfort_damping() -> Result<f64> {
    let (ms, mu, kt) = table_4_1_corner()?;
    Ok(qc::comfort_optimal_damping(
        ms,
        mu,
        kt,
        comfort_reference_spring(ms),
    ))
}

/// Table 5.1's car at the QCM road-holding optimum of each axle, Eqs. (3.34), (3.35).
pub fn table_5_1_road_holding() -> Result<PitchHalfCar> {
    let base = table_5_1_comfort()?;
    let (ms, mu, kt) = table_4_1_corner()?;
    let axle = AxleParameters {
        spring_stiffness: qc::road_holding_optimal_stiffness(ms, mu, kt),
        damping: qc::road_holding_optimal_damping(ms, mu, kt),
        ..base.parameters().front
    };
    Ok(PitchHalfCar::new(PitchHalfCarParameters {
        front: axle,
        rear: axle,
        ..*base.parameters()
    })?)
}

/// The ISO 8608 class B road of chapter 5 at `speed` \[m/s\].
pub fn class_b(speed: f64, correlation: Correlation) -> Result<RoadExcitation> {
    Ok(RoadExcitation::new(
        Road::from_class(Iso8608Class::B),
        speed,
        correlation,
    )?)
}

/// The reference rates of a pitch car's axles: the comfort springs $\pi^2 m_{s,i}$ (0.5 Hz,
/// Eq. 5.24) with the QCM comfort dampers (Eq. 3.30), and the QCM road-holding springs and
/// dampers (Eqs. 3.34, 3.35), with the sprung-mass split of Eqs. (5.22), (5.23).
pub struct References {
    /// $\pi^2 m_{s,i}$ \[N/m\].
    pub comfort_spring: [f64; 2],
    /// Eq. (3.30) at the comfort springs \[N s/m\].
    pub comfort_damper: [f64; 2],
    /// Eq. (3.34) \[N/m\].
    pub road_spring: [f64; 2],
    /// Eq. (3.35) \[N s/m\].
    pub road_damper: [f64; 2],
}

pub fn references(car: &PitchHalfCar) -> Result<References> {
    // the library's corners: the sprung-mass split of Eqs. (5.22), (5.23), front then rear
    let corners = equivalent_quarter_cars(car)?;
    let at = |i: usize, g: &dyn Fn(f64, f64, f64) -> f64| {
        let c = &corners[i];
        g(c.sprung_mass, c.unsprung_mass, c.tyre_stiffness)
    };
    let comfort_spring = [0, 1].map(|i| comfort_reference_spring(corners[i].sprung_mass));
    Ok(References {
        comfort_spring,
        comfort_damper: [0, 1].map(|i| {
            at(i, &|ms, mu, kt| {
                qc::comfort_optimal_damping(ms, mu, kt, comfort_spring[i])
            })
        }),
        road_spring: [0, 1].map(|i| at(i, &qc::road_holding_optimal_stiffness)),
        road_damper: [0, 1].map(|i| at(i, &qc::road_holding_optimal_damping)),
    })
}

/// `car` with the (front, rear) springs `k` and dampers `c`.
pub fn with_rates(car: &PitchHalfCar, k: [f64; 2], c: [f64; 2]) -> Result<PitchHalfCar> {
    let p = car.parameters();
    Ok(PitchHalfCar::new(PitchHalfCarParameters {
        front: AxleParameters {
            spring_stiffness: k[0],
            damping: c[0],
            ..p.front
        },
        rear: AxleParameters {
            spring_stiffness: k[1],
            damping: c[1],
            ..p.rear
        },
        ..*p
    })?)
}

/// The studies several outputs share, computed once per run: the speed sweeps of the Table 5.1
/// car (Figs. 5.8, 5.10 and the chapter 5 claims) and the 25 m/s optima of the Table 5.2 car
/// (Table 5.2, Figs. 5.11-5.15).
pub struct Shared {
    /// The speeds of the sweeps, 1 to 70 m/s.
    pub speeds: Vec<f64>,
    /// Comfort optima of the Table 5.1 car at its comfort springs, delayed input.
    pub comfort_sweep: Vec<SweepPoint<PitchHalfCar>>,
    /// Road-holding optima of the Table 5.1 car from its QCM optimum, delayed input.
    pub road_holding_sweep: Vec<SweepPoint<PitchHalfCar>>,
    /// The Table 5.2 car at its QCM comfort values (springs of Eq. 5.24, dampers of Eq. 3.30).
    pub table_5_2_qcm_comfort: PitchHalfCar,
    /// Its HCM comfort optimum at 25 m/s (the dampers vary).
    pub table_5_2_comfort: Optimum<PitchHalfCar>,
    /// The Table 5.2 car at its QCM road-holding values (Eqs. 3.34, 3.35).
    pub table_5_2_qcm_road_holding: PitchHalfCar,
    /// Its HCM road-holding optimum at 25 m/s (springs and dampers vary).
    pub table_5_2_road_holding: Optimum<PitchHalfCar>,
}

impl Shared {
    /// The largest $|c/c_{QCM} - 1|$ of the Table 5.1 comfort dampers over the sweep's speeds
    /// in `[from, below)` m/s, and the speed where it occurs.
    pub fn largest_comfort_deviation(&self, from: f64, below: f64) -> Result<(f64, f64)> {
        let c_ref = table_5_1_qcm_comfort_damping()?;
        Ok(self
            .comfort_sweep
            .iter()
            .filter(|p| p.speed >= from && p.speed < below)
            .flat_map(|p| {
                p.optimum
                    .parameters
                    .iter()
                    .map(move |(_, v)| ((v / c_ref - 1.0).abs(), p.speed))
            })
            .fold((0.0, f64::NAN), |m, x| if x.0 > m.0 { x } else { m }))
    }

    /// The largest $|\theta/\theta_{QCM} - 1|$ of the Table 5.1 road-holding optima from `from`
    /// m/s up.
    pub fn largest_road_holding_deviation(&self, from: f64) -> f64 {
        self.road_holding_sweep
            .iter()
            .filter(|p| p.speed >= from)
            .flat_map(|p| {
                p.optimum
                    .parameters
                    .iter()
                    .zip(&p.optimum.qcm.parameters)
                    .map(|((_, v), (_, q))| (v / q - 1.0).abs())
            })
            .fold(0.0, f64::max)
    }

    /// Runs the shared studies (class B, delayed input).
    pub fn compute() -> Result<Self> {
        let at25 = class_b(25.0, Correlation::Delayed)?;
        let speeds: Vec<f64> = (1..=70).map(f64::from).collect();
        let comfort_sweep = speed_sweep(
            &table_5_1_comfort()?,
            &at25,
            &Options::new(Index::Comfort),
            &speeds,
        )?;
        let road_holding_sweep = speed_sweep(
            &table_5_1_road_holding()?,
            &at25,
            &Options::new(Index::RoadHolding),
            &speeds,
        )?;
        let t52 = thesis::table_5_2_road_holding()?;
        let r = references(&t52)?;
        let table_5_2_qcm_comfort = with_rates(&t52, r.comfort_spring, r.comfort_damper)?;
        let table_5_2_qcm_road_holding = with_rates(&t52, r.road_spring, r.road_damper)?;
        Ok(Shared {
            table_5_2_comfort: optimise(
                &table_5_2_qcm_comfort,
                &at25,
                &Options::new(Index::Comfort),
            )?,
            table_5_2_road_holding: optimise(
                &table_5_2_qcm_road_holding,
                &at25,
                &Options::new(Index::RoadHolding),
            )?,
            speeds,
            comfort_sweep,
            road_holding_sweep,
            table_5_2_qcm_comfort,
            table_5_2_qcm_road_holding,
        })
    }
}
