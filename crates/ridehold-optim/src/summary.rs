//! What every result reports about a design, whichever index was optimised.

use ridehold_response::RideResponse;
use ridehold_vehicle::VehicleModel;
use serde::Serialize;

/// J1, J2 and the per-wheel RMS values of one design: what every result reports for its optimum
/// and for the user's own design.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignSummary {
    /// $J_1$ [m/s$^2$].
    pub j1: f64,
    /// $J_2$ \[N\].
    pub j2: f64,
    /// Per wheel: RMS travel, RMS dynamic tyre load and its ratio to the static load.
    pub wheels: Vec<WheelSummary>,
}

/// The per-wheel part of a [`DesignSummary`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WheelSummary {
    /// The wheel's name.
    pub wheel: String,
    /// RMS suspension deflection (travel) \[m\].
    pub suspension_deflection_rms: f64,
    /// RMS dynamic tyre load \[N\].
    pub tyre_load_rms: f64,
    /// RMS dynamic tyre load over the static wheel load ([`VehicleModel::static_wheel_loads`]).
    pub tyre_load_ratio: f64,
}

impl DesignSummary {
    /// The summary of `vehicle` from its response `r`.
    pub fn new<V: VehicleModel>(vehicle: &V, r: &RideResponse) -> Self {
        let loads = vehicle.static_wheel_loads();
        DesignSummary {
            j1: r.j1,
            j2: r.j2,
            wheels: r
                .wheels
                .iter()
                .enumerate()
                .map(|(i, w)| WheelSummary {
                    wheel: w.wheel.clone(),
                    suspension_deflection_rms: w.suspension_deflection_rms,
                    tyre_load_rms: w.tyre_load_rms,
                    tyre_load_ratio: w.tyre_load_rms / loads.get(i).copied().unwrap_or(f64::NAN),
                })
                .collect(),
        }
    }
}
