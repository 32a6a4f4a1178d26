//! `ridehold spectrum`: the output PSDs of a vehicle file on its road.

use crate::{overrides, SpectrumArgs};
use ridehold_scenario::spectrum_report::{
    spectrum_csv, spectrum_figure, spectrum_json, spectrum_text,
};
use ridehold_scenario::vehicle_file::{self, load};

/// The most frequencies a spectrum takes.
const MAX_POINTS: usize = 1_000_000;

/// `ridehold spectrum FILE`.
pub(crate) fn spectrum_cmd(args: SpectrumArgs) -> Result<String, String> {
    if !(args.f_min > 0.0 && args.f_min.is_finite()) {
        return Err(format!(
            "--f-min: must be positive and finite, got {}",
            args.f_min
        ));
    }
    if !(args.f_max > args.f_min && args.f_max.is_finite()) {
        return Err(format!(
            "--f-max: must be finite and above --f-min ({}), got {}",
            args.f_min, args.f_max
        ));
    }
    if !(2..=MAX_POINTS).contains(&args.points) {
        return Err(format!(
            "--points: must be 2 to {MAX_POINTS}, got {}",
            args.points
        ));
    }
    let scenario = load(&args.file, &overrides(&args.road))?;
    let ex = scenario.excitation()?;
    let frequencies = ridehold_response::log_frequencies(args.f_min, args.f_max, args.points)
        .map_err(|e| format!("--f-min/--f-max: {e}"))?;
    let spectra = ridehold_response::output_spectra(&scenario.vehicle, &ex, &frequencies)
        .map_err(|e| vehicle_file::scenario_message(&args.file, &scenario, &e))?;
    let model = ridehold_vehicle::VehicleModel::model_name(&scenario.vehicle);
    if let Some(path) = &args.plot {
        let figure = spectrum_figure(model, &frequencies, &spectra).map_err(|e| e.to_string())?;
        ridehold_scenario::write_figure("--plot", path, &figure.svg)?;
    }
    if args.json {
        vehicle_file::to_json(&spectrum_json(&frequencies, &spectra))
    } else if args.csv {
        let mut text = spectrum_csv(&frequencies, &spectra);
        text.pop();
        Ok(text)
    } else {
        Ok(spectrum_text(model, &frequencies, &spectra))
    }
}
