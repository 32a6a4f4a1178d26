//! `ridehold spectrum`: the output PSDs of a vehicle file on its road, as JSON, CSV, a text
//! summary and a figure. The numbers are the library's ([`ridehold_response::output_spectra`]).

use ridehold_response::OutputSpectrum;
use serde_json::{json, Map, Value};

/// `spectrum --json`: `{"frequency": [...], "outputs": {NAME: {"psd", "unit",
/// "cumulative_rms", "transmissibility"}}}` (the weighted outputs have no transmissibility).
pub fn spectrum_json(frequencies: &[f64], spectra: &[OutputSpectrum]) -> Value {
    let outputs: Map<String, Value> = spectra
        .iter()
        .map(|s| {
            let mut v = json!({
                "psd": s.psd,
                "unit": format!("({})^2/Hz", s.unit),
                "cumulative_rms": s.cumulative_rms,
            });
            if !s.transmissibility.is_empty() {
                v["transmissibility"] = json!(s.transmissibility);
                v["transmissibility_unit"] = json!(format!("({})/m", s.unit));
            }
            (s.name.clone(), v)
        })
        .collect();
    json!({"frequency": frequencies, "frequency_unit": "Hz", "outputs": outputs})
}

/// `spectrum --csv`: one row per frequency; per output its PSD, cumulative RMS and (unweighted)
/// transmissibility.
pub fn spectrum_csv(frequencies: &[f64], spectra: &[OutputSpectrum]) -> String {
    let mut out = "frequency".to_string();
    for s in spectra {
        out += &format!(",{0}.psd,{0}.cumulative_rms", s.name);
        if !s.transmissibility.is_empty() {
            out += &format!(",{}.transmissibility", s.name);
        }
    }
    out.push('\n');
    for (k, f) in frequencies.iter().enumerate() {
        out += &f.to_string();
        for s in spectra {
            out += &format!(",{},{}", s.psd[k], s.cumulative_rms[k]);
            if let Some(t) = s.transmissibility.get(k) {
                out += &format!(",{t}");
            }
        }
        out.push('\n');
    }
    out
}

/// The frequency below which `share` of the band's variance lies (by the cumulative RMS).
fn below(frequencies: &[f64], s: &OutputSpectrum, share: f64) -> f64 {
    let total = s.cumulative_rms.last().copied().unwrap_or(0.0).powi(2);
    let k = s
        .cumulative_rms
        .iter()
        .position(|c| c * c >= share * total)
        .unwrap_or(frequencies.len() - 1);
    frequencies[k]
}

/// The text summary: per output, the RMS over the band, the frequency of the PSD's peak and
/// those below which half and nine tenths of the band's variance lie.
pub fn spectrum_text(model: &str, frequencies: &[f64], spectra: &[OutputSpectrum]) -> String {
    let (low, high) = (frequencies[0], frequencies[frequencies.len() - 1]);
    let mut out = format!(
        "{model}: output PSDs from {low} to {high} Hz ({} points; --json or --csv for the curves)\n",
        frequencies.len()
    );
    out += &format!(
        "  {:<36} {:>12} {:>8} {:>12} {:>10} {:>10}\n",
        "output", "band RMS", "unit", "peak [Hz]", "50 % [Hz]", "90 % [Hz]"
    );
    for s in spectra {
        let peak = (0..s.psd.len())
            .max_by(|&a, &b| s.psd[a].total_cmp(&s.psd[b]))
            .map(|k| frequencies[k])
            .unwrap_or(f64::NAN);
        out += &format!(
            "  {:<36} {:>12.6} {:>8} {:>12.3} {:>10.3} {:>10.3}\n",
            s.name,
            s.cumulative_rms.last().copied().unwrap_or(0.0),
            s.unit,
            peak,
            below(frequencies, s, 0.5),
            below(frequencies, s, 0.9)
        );
    }
    out.pop();
    out
}

/// The figure of `spectrum --plot`: the head accelerations' PSDs on log axes, unweighted solid
/// and ISO 2631-1 weighted dashed (the tyre loads and travels have other units: see the CSV).
///
/// # Errors
/// The plotting library's.
pub fn spectrum_figure(
    model: &str,
    frequencies: &[f64],
    spectra: &[OutputSpectrum],
) -> Result<ridehold_plot::Figure, ridehold_plot::PlotError> {
    ridehold_plot::register_fonts()?;
    let lines: Vec<ridehold_plot::Line> = spectra
        .iter()
        .filter(|s| s.unit == "m/s^2" && s.psd.iter().any(|&p| p > 0.0))
        .map(|s| ridehold_plot::Line {
            label: s.name.replace('_', " "),
            points: frequencies
                .iter()
                .zip(&s.psd)
                .filter(|(_, &p)| p > 0.0)
                .map(|(&f, &p)| (f, p))
                .collect(),
            dashed: s.name.ends_with("_weighted"),
        })
        .collect();
    ridehold_plot::chart(
        &format!("{model}: head acceleration PSDs"),
        "frequency [Hz]",
        "PSD [(m/s^2)^2/Hz]",
        &lines,
        &[],
        true,
        true,
    )
}
