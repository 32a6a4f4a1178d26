//! `ridehold road` and `ridehold simulate`.

use std::io::Write;

use ridehold_response::{
    simulate, simulate_runs, ResponseError, Simulation, SimulationOptions, SimulationSummary,
};
use ridehold_road::{
    synthesize_shaped, Coherence, CoherentStream, Iso8608Class, Road, RoadError, RoadShape,
    ISO_BAND, MAX_SAMPLES,
};
use ridehold_vehicle::VehicleModel;

use crate::output::{fixed, Failure};
use crate::{overrides, RoadFitArgs, RoadProfileArgs, SimulateArgs};
use ridehold_scenario::report::{
    agreement, relative_error, simulation_json, standard_score, AGREEMENT_SIGMAS,
};
use ridehold_scenario::road_fit_report::{
    road_fit_figure, road_fit_json, road_fit_text, road_fit_toml,
};
use ridehold_scenario::vehicle_file::{load, scenario_message, to_json, Scenario};

fn road_error(e: RoadError) -> Failure {
    Failure::from(road_message(e))
}

fn road_message(e: RoadError) -> String {
    match e {
        RoadError::NotPositive { field, value } => {
            let flag = match field {
                "gd_n0" => "--gd-n0",
                "n_min" => "--n-min",
                "n_max" => "--n-max",
                "dx" => "--dx",
                "length" => "--length",
                other => other,
            };
            format!("{flag}: must be a positive finite number, got {value}")
        }
        RoadError::UnknownClass { name } => {
            format!("--class: unknown ISO 8608 class {name:?}: expected one of A-H")
        }
        RoadError::TooLong { .. } => format!("--length: {e}"),
        RoadError::EmptyBand { low, high } => format!(
            "--n-min/--n-max: the band [{low}, {high}] cycle/m holds no frequency of the grid"
        ),
        other => other.to_string(),
    }
}

/// Writes the profile to `out` as it is formatted (no text of the whole profile in memory).
pub fn road_cmd(a: RoadProfileArgs, out: &mut dyn Write) -> Result<(), Failure> {
    let road = match (&a.class, a.gd_n0) {
        (Some(c), _) => Road::from_class(c.parse::<Iso8608Class>().map_err(road_error)?),
        (None, Some(g)) => Road::from_gd_n0(g).map_err(road_error)?,
        (None, None) => return Err(Failure::from("--class or --gd-n0 is required".to_string())),
    };
    if !(a.waviness > 1.0 && a.waviness < 5.0) {
        return Err(format!(
            "--waviness: must be in (1, 5) (ISO 8608's w; 2 is a white road velocity), got {}",
            a.waviness
        )
        .into());
    }
    if !(a.cutoff.is_finite() && a.cutoff >= 0.0) {
        return Err(format!(
            "--cutoff: must be a finite number >= 0 [cycle/m], got {}",
            a.cutoff
        )
        .into());
    }
    let shape = RoadShape::new(a.waviness, a.cutoff).map_err(road_error)?;
    if !(1..=2).contains(&a.tracks) {
        return Err(format!("--tracks: 1 or 2, got {}", a.tracks).into());
    }
    if !(a.length.is_finite() && a.length > 0.0) {
        return Err(format!(
            "--length: must be a positive finite number, got {}",
            a.length
        )
        .into());
    }
    if !(a.dx.is_finite() && a.dx > 0.0) || a.dx >= a.length {
        return Err(format!("--dx: must be positive and below the length, got {}", a.dx).into());
    }
    let samples = a.length / a.dx;
    if samples.is_nan() || samples > MAX_SAMPLES as f64 {
        return Err(format!(
            "--length: {} m at --dx {} m is {samples:.3e} samples, beyond the limit of {MAX_SAMPLES} (at most {:.4e} m at this spacing)",
            a.length,
            a.dx,
            MAX_SAMPLES as f64 * a.dx
        )
        .into());
    }
    let band = (
        a.n_min.unwrap_or(ISO_BAND.0),
        a.n_max.unwrap_or(ISO_BAND.1.min(0.5 / a.dx)),
    );
    if let Some((coherence, separation)) = coherence_of(&a)? {
        return coherent_tracks(&a, &road, shape, coherence, separation, band, out);
    }
    let profiles: Vec<_> = (0..a.tracks)
        .map(|t| {
            synthesize_shaped(
                &road,
                shape,
                a.length,
                a.dx,
                band,
                a.seed.wrapping_add(t as u64),
            )
        })
        .collect::<Result<_, _>>()
        .map_err(road_error)?;
    let count = (a.length / a.dx + 1e-9).floor() as usize + 1;
    out.write_all(if a.tracks == 2 {
        b"x,r1,r2\n"
    } else {
        b"x,r\n"
    })?;
    for j in 0..count.min(profiles[0].heights.len()) {
        write!(out, "{}", j as f64 * a.dx)?;
        for p in &profiles {
            write!(out, ",{:.9e}", p.heights[j])?;
        }
        out.write_all(b"\n")?;
    }
    out.flush()?;
    Ok(())
}

/// `--coherence`, `--track-separation` and `--coherence-corner`: `None` for independent tracks.
fn coherence_of(a: &RoadProfileArgs) -> Result<Option<(Coherence, f64)>, Failure> {
    let model = a.coherence.as_deref().unwrap_or("independent");
    if a.coherence_corner.is_some() && model != "rational" {
        return Err("--coherence-corner: applies to --coherence rational only"
            .to_string()
            .into());
    }
    if a.track_separation.is_some() && model != "isotropic" {
        return Err("--track-separation: applies to --coherence isotropic only"
            .to_string()
            .into());
    }
    if model != "independent" && a.tracks != 2 {
        return Err(format!(
            "--coherence: a coherence between tracks needs --tracks 2, got {}",
            a.tracks
        )
        .into());
    }
    let coherence = match model {
        "independent" => return Ok(None),
        "isotropic" => Coherence::Isotropic,
        "rational" => {
            let corner = a.coherence_corner.ok_or_else(|| {
                "--coherence-corner: required by --coherence rational (the corner n_c [cycle/m] where the coherence is 1/2)".to_string()
            })?;
            Coherence::rational(corner).map_err(|e| {
                format!(
                    "--coherence-corner: {}",
                    e.to_string().replace("coherence_corner ", "")
                )
            })?
        }
        other => {
            return Err(format!(
            "--coherence: unknown coherence {other:?}: expected independent, isotropic or rational"
        )
            .into())
        }
    };
    let separation = match (coherence, a.track_separation) {
        (Coherence::Isotropic, None) => {
            return Err("--track-separation: required by --coherence isotropic (the lateral distance between the tracks [m])".to_string().into())
        }
        (_, Some(b)) if !(b.is_finite() && b > 0.0) => {
            return Err(format!("--track-separation: must be a positive finite number [m], got {b}").into())
        }
        (_, b) => b.unwrap_or(1.0),
    };
    Ok(Some((coherence, separation)))
}

/// Two coherent tracks `separation` \[m\] apart, streamed ([`CoherentStream`]: Gaussian
/// heights, any length in bounded memory).
fn coherent_tracks(
    a: &RoadProfileArgs,
    road: &Road,
    shape: RoadShape,
    coherence: Coherence,
    separation: f64,
    band: (f64, f64),
    out: &mut dyn Write,
) -> Result<(), Failure> {
    let lateral = [0.5 * separation, -0.5 * separation];
    let mut pair = CoherentStream::new(road, shape, coherence, &lateral, a.dx, band, a.seed)
        .map_err(road_error)?;
    let count = (a.length / a.dx + 1e-9).floor() as usize + 1;
    out.write_all(b"x,r1,r2\n")?;
    let mut h = [0.0; 2];
    for j in 0..count {
        pair.next_into(&mut h);
        writeln!(out, "{},{:.9e},{:.9e}", j as f64 * a.dx, h[0], h[1])?;
    }
    out.flush()?;
    Ok(())
}

/// `ridehold road-fit PROFILE.csv`: each track's ISO 8608 fit as text, JSON or a `[road]`
/// table, and the figure on request.
pub fn road_fit_cmd(a: RoadFitArgs) -> Result<String, String> {
    let source = a.profile.display().to_string();
    let profile = ridehold_scenario::profile_file::read_profile(&a.profile)?;
    let band = match (a.n_min, a.n_max) {
        (None, None) => None,
        (lo, hi) => {
            let lo = lo.unwrap_or(ISO_BAND.0);
            let hi = hi.unwrap_or(ISO_BAND.1);
            if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo < hi) {
                return Err(format!(
                    "--n-min/--n-max: the band must be 0 < n_min < n_max, got [{lo}, {hi}] cycle/m"
                ));
            }
            Some((lo, hi))
        }
    };
    let (fits, coherence) =
        ridehold_scenario::road_fit_report::fit_tracks(&source, &profile, band, a.cutoff)?;
    let coherence = coherence.as_deref();
    if let Some(path) = &a.plot {
        let figure = road_fit_figure(&source, &fits).map_err(|e| e.to_string())?;
        ridehold_scenario::write_figure("--plot", path, &figure.svg)?;
    }
    Ok(if a.json {
        to_json(&road_fit_json(&source, &fits, coherence))?
    } else if a.toml {
        road_fit_toml(&source, &fits)
    } else {
        road_fit_text(&source, &fits, coherence)
    })
}

/// `ridehold simulate`: one drive, or `--seeds N` independent drives, against the covariance.
pub fn simulate_cmd(a: SimulateArgs) -> Result<String, String> {
    let s = load(&a.file, &overrides(&a.road))?;
    let ex = s.excitation()?;
    if a.seeds == 0 {
        return Err("--seeds: must be at least 1, got 0".to_string());
    }
    if a.seeds > 1 && a.histories.is_some() {
        return Err("--histories: writes the histories of one drive; drop --seeds".to_string());
    }
    let opts = SimulationOptions {
        duration: a.duration,
        seed: a.seed,
        band: a.n_min.zip(a.n_max),
        history_every: if a.histories.is_some() { 10 } else { 0 },
        ..SimulationOptions::default()
    };
    let message = |e| simulation_message(&a, &s, e);
    if let Some(path) = &a.profile {
        return profile_drive(&a, &s, path, &opts);
    }
    let summary = if a.seeds > 1 {
        simulate_runs(&s.vehicle, &ex, &opts, a.seeds).map_err(message)?
    } else {
        let sim = simulate(&s.vehicle, &ex, &opts).map_err(message)?;
        if let Some(path) = &a.histories {
            write_histories(path, &sim)?;
        }
        sim.summary()
    };
    if let Some(w) = &summary.band_warning {
        crate::output::warn(w);
    }
    if a.json {
        return to_json(&simulation_json(&s, &summary, a.duration, a.seed));
    }
    Ok(simulation_table(&s, &summary, &a, a.duration))
}

/// `simulate --profile`: the drive over a measured profile, its RMS values with their
/// standard errors beside the covariance of the file's model road.
fn profile_drive(
    a: &SimulateArgs,
    s: &Scenario,
    path: &std::path::Path,
    opts: &SimulationOptions,
) -> Result<String, String> {
    let profile = ridehold_scenario::profile_file::read_profile(path)?;
    let heights: Vec<Vec<f64>> = profile.tracks.iter().map(|(_, h)| h.clone()).collect();
    let ex = s.excitation()?;
    let sim = ridehold_response::simulate_profile(&s.vehicle, &ex, &heights, profile.dx, opts)
        .map_err(|e| match e {
            e @ (ResponseError::ProfileTracks { .. } | ResponseError::DurationTooShort { .. }) => {
                format!("--profile: {}: {e}", path.display())
            }
            other => simulation_message(a, s, other),
        })?;
    if let Some(histories) = &a.histories {
        write_histories(histories, &sim)?;
    }
    let summary = sim.summary();
    let duration = sim.steps as f64 * sim.dt;
    if a.json {
        let mut v = simulation_json(s, &summary, duration, a.seed);
        v["profile"] = serde_json::Value::from(path.display().to_string());
        v["agrees"] = serde_json::Value::Null;
        v["seed"] = serde_json::Value::Null;
        return to_json(&v);
    }
    let table = simulation_table(s, &summary, a, duration);
    let (head, rest) = table.split_once('\n').unwrap_or((&table, ""));
    let head = head.replace(&format!(", seed {})", a.seed), ")");
    let body = rest.rsplit_once('\n').map_or(rest, |(b, _)| b);
    Ok(format!(
        "{head}\n  over the profile {} ({:.1} m at dx = {} m); the covariance is the file's [road], for comparison\n{body}",
        path.display(),
        (profile.tracks[0].1.len() - 1) as f64 * profile.dx,
        profile.dx
    ))
}

/// A simulation's error as one line naming the option it comes from.
fn simulation_message(a: &SimulateArgs, s: &Scenario, e: ResponseError) -> String {
    match e {
        e @ (ResponseError::BadDuration { .. }
        | ResponseError::DurationTooShort { .. }
        | ResponseError::BadTransient { .. }
        | ResponseError::SimulationTooLong { .. }) => format!("--duration: {e}"),
        e @ (ResponseError::BadBand { .. } | ResponseError::BandMissesDynamics { .. }) => {
            format!("--n-min/--n-max: {e}")
        }
        e @ ResponseError::Road(RoadError::KernelTooLong { .. }) => {
            format!("--n-min/--n-max: {e}")
        }
        other => scenario_message(&a.file, s, &other),
    }
}

/// The histories of one drive as CSV: `t` and every output, every 10th step.
fn write_histories(path: &std::path::Path, sim: &Simulation) -> Result<(), String> {
    let cannot = |e: std::io::Error| format!("--histories: cannot write {}: {e}", path.display());
    let file = std::fs::File::create(path).map_err(cannot)?;
    let mut w = std::io::BufWriter::new(file);
    let mut write_all = || -> std::io::Result<()> {
        writeln!(w, "t,{}", sim.output_names.join(","))?;
        for (t, ys) in &sim.histories {
            write!(w, "{t}")?;
            for y in ys {
                write!(w, ",{y:.9e}")?;
            }
            w.write_all(b"\n")?;
        }
        w.flush()
    };
    write_all().map_err(cannot)
}

/// The text table: each value simulated, its standard error, the covariance, the relative
/// difference and the standard score, then whether all agree within three standard errors.
fn simulation_table(
    s: &Scenario,
    sim: &SimulationSummary,
    a: &SimulateArgs,
    duration: f64,
) -> String {
    let drives = if sim.runs > 1 {
        format!("{} drives, seeds from {}", sim.runs, a.seed)
    } else {
        format!("seed {}", a.seed)
    };
    let mut out = format!(
        "{} simulated for {} s at {} m/s (band {:.4}-{:.2} cycle/m = {:.3}-{:.1} Hz, dt = {:.3e} s, {drives})\n",
        s.vehicle.model_name(),
        crate::output::short(duration),
        crate::output::short(s.speed),
        sim.band.0,
        sim.band.1,
        sim.band.0 * s.speed,
        sim.band.1 * s.speed,
        sim.dt,
    );
    let (m, e, c) = (&sim.simulated, &sim.standard_error, &sim.covariance);
    // the label column fits the longest wheel name (`front_right`)
    let width = m
        .wheels
        .iter()
        .map(|w| w.wheel.len() + 14)
        .fold(18, usize::max);
    out += &format!(
        "  {:<width$} {:>12} {:>12} {:>14} {:>12}   {:>6}\n",
        "", "simulated", "+-", "covariance", "difference", "z"
    );
    let mut row = |name: &str, x: f64, se: f64, y: f64| {
        let difference = relative_error(x, y)
            .map(|r| format!("{:+.3}", 100.0 * r))
            .unwrap_or_else(|| "-".into());
        let z = standard_score(x, se, y)
            .map(|z| format!("{z:+.2}"))
            .unwrap_or_else(|| "-".into());
        out += &format!(
            "  {name:<width$} {:>12} {:>12} {:>14} {difference:>12} % {z:>6}\n",
            fixed(x, 6),
            fixed(se, 6),
            fixed(y, 6)
        );
    };
    row("J1 [m/s^2]", m.j1, e.j1, c.j1);
    if let Some(w) = &sim.iso2631_covariance {
        let total = sim.iso2631_simulated.total;
        row(
            "ISO 2631-1 [m/s^2]",
            total,
            sim.iso2631_standard_error.total,
            w.total,
        );
    }
    row("J2 [N]", m.j2, e.j2, c.j2);
    for ((wm, we), wc) in m.wheels.iter().zip(&e.wheels).zip(&c.wheels) {
        row(
            &format!("tyre load {} [N]", wc.wheel),
            wm.tyre_load_rms,
            we.tyre_load_rms,
            wc.tyre_load_rms,
        );
    }
    let (within, largest) = agreement(sim);
    let errors = if sim.runs > 1 {
        "the spread of the drives"
    } else {
        "batch means"
    };
    out += &format!(
        "  covariance within {AGREEMENT_SIGMAS} standard errors ({errors}) plus {} % for the band of every value: {} (largest |z| {largest:.2})",
        100.0 * ridehold_response::BAND_ALLOWANCE,
        if within { "yes" } else { "no" }
    );
    out
}
