//! The hints a numerical refusal carries: the parameters furthest from the bundled car of the
//! model, and a road cut-off far outside ISO 8608's band (the likely causes).

use std::path::Path;

use ridehold_vehicle::{Vehicle, VehicleModel};

use crate::Scenario;

/// One line for a response error of the vehicle in `file`. A numerical refusal (overflow, an
/// uncertified result, undecidable stability) also names the parameters that are furthest, in
/// orders of magnitude, from a thesis vehicle of the same model: the likely cause.
pub fn response_message(
    file: &Path,
    vehicle: &Vehicle,
    e: &ridehold_response::ResponseError,
) -> String {
    format!("{}: {e}{}", file.display(), numerical_hint(vehicle, e))
}

/// [`response_message`] with the road's hint too ([`refusal_hint`]).
pub fn scenario_message(file: &Path, s: &Scenario, e: &ridehold_response::ResponseError) -> String {
    format!("{}: {e}{}", file.display(), refusal_hint(s, e))
}

/// The hint of a numerical refusal on scenario `s`: the parameters furthest from the bundled
/// car ([`numerical_hint`]), and a `[road] cutoff` far outside ISO 8608's band, whose corner
/// $\omega_c = 2\pi n_c V$ then sets a time scale far from the car's (the likely cause
/// too; "" for errors that are not numerical refusals). No apostrophe in the text: the CLI
/// shortens what stands between two quotes.
pub fn refusal_hint(s: &Scenario, e: &ridehold_response::ResponseError) -> String {
    let mut hint = numerical_hint(&s.vehicle, e);
    let cutoff = s.shape.cutoff();
    let (low, high) = ridehold_road::ISO_BAND;
    let numerical = e.is_refusal();
    if numerical && cutoff > 0.0 && !(low / 10.0..=high).contains(&cutoff) {
        let corner = 2.0 * std::f64::consts::PI * cutoff * s.speed;
        hint += &format!(
            "; road.cutoff = {cutoff:e} cycle/m is far outside the ISO 8608 band ({low}-{high} cycle/m): its corner 2 pi n_c V = {corner:.3e} rad/s sets a time scale far from those of the car"
        );
    }
    hint
}

/// The hint of [`response_message`] ("" for errors that are not numerical refusals).
pub fn numerical_hint(vehicle: &Vehicle, e: &ridehold_response::ResponseError) -> String {
    if let ridehold_response::ResponseError::NonStationaryOutput { .. } = e {
        // the warp of unequal half tracks is stationary on a road with a long-wave cut-off
        return format!(
            "; one isotropic road surface makes it stationary (set road.coherence to isotropic: the real road), or a road with a cut-off (road.cutoff; ISO 8608 starts at {} cycle/m)",
            ridehold_road::ISO_BAND.0
        );
    }
    if !e.is_refusal() {
        return String::new();
    }
    let reference: Option<Vehicle> = match vehicle {
        Vehicle::QuarterCar(_) => ridehold_vehicle::thesis::section_3_5(16e3, 1200.0)
            .ok()
            .map(Vehicle::from),
        Vehicle::RollHalfCar(_) => ridehold_vehicle::thesis::table_4_1(10e3, 770.0, 7500.0)
            .ok()
            .map(Vehicle::from),
        Vehicle::PitchHalfCar(_) => ridehold_vehicle::thesis::table_5_2_road_holding()
            .ok()
            .map(Vehicle::from),
        Vehicle::FullCar(_) => Some(ridehold_vehicle::FullCar::example().into()),
        _ => None,
    };
    let Some(reference) = reference else {
        return String::new();
    };
    let mut far: Vec<(f64, &str, f64, f64)> = vehicle
        .parameter_names()
        .iter()
        .filter_map(|name| {
            let (v, r) = (
                vehicle.parameter(name).ok()?,
                reference.parameter(name).ok()?,
            );
            (v > 0.0 && r > 0.0).then(|| ((v / r).log10().abs(), *name, v, r))
        })
        .filter(|(orders, ..)| *orders >= 2.0)
        .collect();
    far.sort_by(|a, b| b.0.total_cmp(&a.0));
    if far.is_empty() {
        return String::new();
    }
    let list: Vec<String> = far
        .iter()
        .take(3)
        .map(|(_, name, v, r)| format!("{name} = {v:.3e} (reference car: {r})"))
        .collect();
    format!(
        "; furthest from the bundled car of this model: {}",
        list.join(", ")
    )
}
