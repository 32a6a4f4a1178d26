//! The reports of `ridehold road-fit`: each track's ISO 8608 fit as text, JSON, a `[road]`
//! table to paste into a vehicle file, and a figure of the PSD with the class bands and the
//! fitted lines.

use ridehold_road::{BandCoherence, Iso8608Class, ProfileFit, REFERENCE_SPATIAL_FREQUENCY};
use serde_json::{json, Value};

/// One fitted track: its name and its fit.
pub type TrackFit = (String, ProfileFit);

/// Every track of `profile` fitted over `band` (ISO 8608's when `None`), with a cut-off when
/// `cutoff`, and the coherence of two tracks: what `road-fit` and Python's `road_fit` report.
///
/// # Errors
/// The fit's, as one line naming the profile `source` and the track.
pub fn fit_tracks(
    source: &str,
    profile: &crate::profile_file::MeasuredProfile,
    band: Option<(f64, f64)>,
    cutoff: bool,
) -> Result<(Vec<TrackFit>, Option<Vec<BandCoherence>>), String> {
    let fits = profile
        .tracks
        .iter()
        .map(|(name, heights)| {
            let mut fit = ridehold_road::fit_profile(heights, profile.dx, band)
                .map_err(|e| format!("{source}: {name}: {e}"))?;
            if cutoff {
                fit.cutoff = Some(
                    ridehold_road::fit_cutoff(&fit)
                        .map_err(|e| format!("{source}: {name}: {e}"))?,
                );
            }
            Ok((name.clone(), fit))
        })
        .collect::<Result<Vec<_>, String>>()?;
    let coherence = match profile.tracks.as_slice() {
        [(_, left), (_, right)] => Some(
            ridehold_road::fit_coherence(left, right, profile.dx, band)
                .map_err(|e| format!("{source}: {e}"))?,
        ),
        _ => None,
    };
    Ok((fits, coherence))
}

/// The class as a letter, or `beyond H`.
fn class_name(class: Option<Iso8608Class>) -> String {
    class.map_or_else(|| "beyond H".to_string(), |c| c.to_string())
}

/// `road-fit --json`: per track, the class and both fits with their 95 % intervals, the band,
/// the third-octave averages and the Welch setup; the coherence of two tracks per third
/// octave (`null` for one track).
pub fn road_fit_json(
    source: &str,
    fits: &[TrackFit],
    coherence: Option<&[BandCoherence]>,
) -> Value {
    let tracks: Vec<Value> = fits
        .iter()
        .map(|(name, f)| {
            let mut track = json!({
                "track": name,
                "class": class_name(f.class),
                "gd_n0": f.gd_n0,
                "fitted": {"gd_n0": f.shaped_gd_n0, "waviness": f.waviness},
                "band": {"n_min": f.band.0, "n_max": f.band.1},
                "third_octaves": f.bands,
                "welch": {"segment": f.segment, "segment_length": f.segment as f64 * f.dx, "segments": f.segments},
            });
            if let Some(c) = &f.cutoff {
                track["fitted_cutoff"] = json!(c);
            }
            track
        })
        .collect();
    let first = &fits[0].1;
    json!({
        "profile": source,
        "dx": first.dx,
        "length": first.length,
        "tracks": tracks,
        "coherence": coherence,
    })
}

/// The text report: per track, the class with $w = 2$ and the fit with $w$ free; the
/// coherence of two tracks at each octave's centre.
pub fn road_fit_text(
    source: &str,
    fits: &[TrackFit],
    coherence: Option<&[BandCoherence]>,
) -> String {
    let first = &fits[0].1;
    let mut out = format!(
        "{source}: {:.2} m at dx = {} m; band {}-{} cycle/m in {} third octaves, Welch segments of {} samples ({} m), {} averaged\n",
        first.length,
        crate::report::short(first.dx),
        first.band.0,
        crate::report::short(first.band.1),
        first.bands.len(),
        first.segment,
        crate::report::short(first.segment as f64 * first.dx),
        first.segments
    );
    for (name, f) in fits {
        let (a, b) = f.gd_n0.interval;
        let (wa, wb) = f.waviness.interval;
        let (sa, sb) = f.shaped_gd_n0.interval;
        out += &format!(
            "  {name}: ISO 8608 class {}: Gd(n0) = {:.3e} m^3 (95 %: {a:.3e} to {b:.3e}) with w = 2\n",
            class_name(f.class),
            f.gd_n0.value
        );
        out += &format!(
            "  {name}: fitted w = {:.3} (95 %: {wa:.3} to {wb:.3}), Gd(n0) = {:.3e} m^3 ({sa:.3e} to {sb:.3e})\n",
            f.waviness.value, f.shaped_gd_n0.value
        );
        if let Some(c) = &f.cutoff {
            let (na, nb) = c.cutoff.interval;
            let (wa, wb) = c.waviness.interval;
            out += &format!(
                "  {name}: with a cut-off: n_c = {:.4} cycle/m (95 %: {na:.4} to {nb:.4}), w = {:.3} ({wa:.3} to {wb:.3}), Gd(n0) = {:.3e} m^3\n",
                c.cutoff.value, c.waviness.value, c.gd_n0.value
            );
        }
    }
    if let Some(c) = coherence {
        let octaves: Vec<String> = c
            .iter()
            .step_by(3)
            .map(|b| format!("{:.3} at {:.3}", b.coherence, b.centre))
            .collect();
        out += &format!(
            "  coherence of {} and {} (cycle/m): {}\n",
            fits[0].0,
            fits[1].0,
            octaves.join(", ")
        );
    }
    out.pop();
    out
}

/// `road-fit --toml`: the first track's fitted road as a `[road]` table (the fit with $w$
/// free), the class fit beside it as a comment; the speed is the vehicle file's to give.
pub fn road_fit_toml(source: &str, fits: &[TrackFit]) -> String {
    let (name, f) = &fits[0];
    if let Some(c) = &f.cutoff {
        return format!(
            "# fitted from {source} (track {name}) with a cut-off; with w = 2 and none it is ISO 8608 class {} at gd_n0 = {:.4e}\n[road]\ngd_n0 = {:.4e}\nwaviness = {:.3}\ncutoff = {:.4e}\nspeed = 25.0  # set the speed [m/s]",
            class_name(f.class),
            f.gd_n0.value,
            c.gd_n0.value,
            c.waviness.value,
            c.cutoff.value
        );
    }
    format!(
        "# fitted from {source} (track {name}); with w = 2 it is ISO 8608 class {} at gd_n0 = {:.4e}\n[road]\ngd_n0 = {:.4e}\nwaviness = {:.3}\nspeed = 25.0  # set the speed [m/s]",
        class_name(f.class),
        f.gd_n0.value,
        f.shaped_gd_n0.value,
        f.waviness.value
    )
}

/// The figure: each track's Welch estimate and third-octave averages, the class bounds of
/// ISO 8608 (dashed), and the fitted lines.
///
/// # Errors
/// The plotting library's.
pub fn road_fit_figure(
    source: &str,
    fits: &[TrackFit],
) -> Result<ridehold_plot::Figure, ridehold_plot::PlotError> {
    ridehold_plot::register_fonts()?;
    let (lo, hi) = fits[0].1.band;
    let line = |gd: f64, w: f64| -> Vec<(f64, f64)> {
        [lo, hi]
            .iter()
            .map(|&n| (n, gd * (n / REFERENCE_SPATIAL_FREQUENCY).powf(-w)))
            .collect()
    };
    let mut lines = Vec::new();
    for class in Iso8608Class::ALL {
        lines.push(ridehold_plot::Line {
            label: format!("class {class} upper bound"),
            points: line(class.upper_bound(), 2.0),
            dashed: true,
        });
    }
    for (name, f) in fits {
        lines.push(ridehold_plot::Line {
            label: format!("{name}: Welch"),
            points: f.psd.iter().copied().filter(|p| p.1 > 0.0).collect(),
            dashed: false,
        });
        lines.push(ridehold_plot::Line {
            label: format!("{name}: third octaves"),
            points: f.bands.iter().map(|b| (b.centre, b.psd)).collect(),
            dashed: false,
        });
        lines.push(ridehold_plot::Line {
            label: format!("{name}: fit, w = {:.2}", f.waviness.value),
            points: line(f.shaped_gd_n0.value, f.waviness.value),
            dashed: false,
        });
    }
    ridehold_plot::chart(
        &format!("{source}: displacement PSD and ISO 8608 classes"),
        "spatial frequency n [cycle/m]",
        "Gd(n) [m^3]",
        &lines,
        &[],
        true,
        true,
    )
}
