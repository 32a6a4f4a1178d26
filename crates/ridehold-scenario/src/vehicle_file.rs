//! Vehicle files: TOML in, a validated vehicle and road scenario out.

use std::io::Read;
use std::path::Path;

use ridehold_response::{Correlation, RoadExcitation, RoadShape};
use ridehold_road::{Coherence, Iso8608Class, Road, RoadError};
use ridehold_vehicle::{Vehicle, VehicleError, VehicleModel};
use toml::{Table, Value};

/// A vehicle on a road at a speed: what every command works on.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The vehicle.
    pub vehicle: Vehicle,
    /// The road.
    pub road: Road,
    /// The class named in the file or on the command line, if any.
    pub class: Option<Iso8608Class>,
    /// Speed [m/s].
    pub speed: f64,
    /// Correlation of the wheel inputs.
    pub correlation: Correlation,
    /// The spectrum's shape: `[road] waviness` and `cutoff` (white velocity by default).
    pub shape: RoadShape,
    /// The coherence of the left and right tracks: `[road] coherence` and
    /// `coherence_corner` (independent by default).
    pub coherence: Coherence,
    /// The file's load cases (`[[case]]`, [`crate::load_cases`]); empty without them.
    pub cases: Vec<crate::load_cases::LoadCase>,
    /// The file's tolerances (`[tolerance]`, [`crate::tolerances`]): parameter name and
    /// relative spread; empty without them.
    pub tolerances: Vec<(String, f64)>,
}

impl Scenario {
    /// The road excitation.
    pub fn excitation(&self) -> Result<RoadExcitation, String> {
        self.excitation_at(self.speed)
    }

    /// The road in words: its class or level, and its shape beyond the white velocity.
    pub fn road_description(&self) -> String {
        let short = crate::report::short;
        let mut road = match self.class {
            Some(c) => format!(
                "ISO 8608 class {c} (Gd(n0) = {:.3e} m^3)",
                self.road.gd_n0()
            ),
            None => format!("Gd(n0) = {:.3e} m^3", self.road.gd_n0()),
        };
        if !self.shape.is_white() {
            road += &format!(
                ", waviness {}, cut-off {} cycle/m",
                short(self.shape.waviness()),
                short(self.shape.cutoff())
            );
        }
        match self.coherence {
            Coherence::Independent => {}
            Coherence::Isotropic => road += ", isotropic left-right coherence",
            Coherence::Rational { corner } => {
                road += &format!(", rational coherence (corner {} cycle/m)", short(corner));
            }
        }
        road
    }

    /// The road excitation at `speed` \[m/s\] (the file's road, correlation and shape).
    pub fn excitation_at(&self, speed: f64) -> Result<RoadExcitation, String> {
        RoadExcitation::new(self.road, speed, self.correlation)
            .map(|e| e.with_shape(self.shape).with_coherence(self.coherence))
            .map_err(|e| e.to_string())
    }
}

/// Command-line overrides of the file's `[road]` section.
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    /// `--speed`.
    pub speed: Option<f64>,
    /// `--road`.
    pub class: Option<String>,
    /// `--gd-n0`.
    pub gd_n0: Option<f64>,
}

/// The largest vehicle file read \[bytes\]: a vehicle is a few hundred bytes.
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// Reads and validates a vehicle file. Every error is one line naming the file and the field.
pub fn load(path: &Path, overrides: &Overrides) -> Result<Scenario, String> {
    let display = path.display();
    let file =
        std::fs::File::open(path).map_err(|e| format!("{display}: cannot read the file: {e}"))?;
    // read at most one byte past the limit: a huge file, /dev/zero or a pipe is refused, not
    // read into memory
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("{display}: cannot read the file: {e}"))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(format!(
            "{display}: the file is larger than {MAX_FILE_BYTES} bytes, the limit of a vehicle file"
        ));
    }
    let text = String::from_utf8(bytes)
        .map_err(|e| format!("{display}: the file is not UTF-8 text: {e}"))?;
    parse(&text, overrides).map_err(|e| format!("{display}: {e}"))
}

/// JSON text of a value (plain numbers and strings; an error here is reported, not a panic).
pub fn to_json(v: &serde_json::Value) -> Result<String, String> {
    serde_json::to_string_pretty(v).map_err(|e| format!("cannot format the JSON output: {e}"))
}

pub use crate::refusal_hints::{numerical_hint, refusal_hint, response_message, scenario_message};

/// Parses the text of a vehicle file.
pub fn parse(text: &str, overrides: &Overrides) -> Result<Scenario, String> {
    let mut table: Table = text.parse::<Table>().map_err(|e| {
        // toml's message spans several lines (with a source excerpt): keep one line.
        let msg = e.message().to_string();
        match e.span() {
            Some(span) => {
                let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
                format!("malformed TOML at line {line}: {msg}")
            }
            None => format!("malformed TOML: {msg}"),
        }
    })?;
    let model = match table.remove("model") {
        Some(Value::String(s)) => s,
        Some(other) => {
            return Err(format!(
                "model: expected a string, found {}",
                other.type_str()
            ))
        }
        None => {
            return Err(format!(
                "model: missing key (one of {})",
                ridehold_vehicle::MODELS.join(", ")
            ))
        }
    };
    let case_tables = crate::load_cases::take(&mut table)?;
    let road_table = match table.remove("road") {
        Some(Value::Table(t)) => t,
        Some(other) => {
            return Err(format!(
                "road: expected a table [road], found {}",
                other.type_str()
            ))
        }
        None => return Err("road: missing table [road] (class or gd_n0, and speed)".into()),
    };
    let names = Vehicle::parameter_names_of(&model).ok_or_else(|| {
        format!(
            "model: unknown model {model:?}: expected one of {}",
            ridehold_vehicle::MODELS.join(", ")
        )
    })?;
    let tolerances = crate::tolerances::take(&mut table, &model)?;
    let values = parameter_values(table, names, |n| {
        Vehicle::parameter_default(&model, n).is_some()
    })?;
    let vehicle = Vehicle::from_values(&model, |n| {
        values.iter().find(|(k, _)| k == n).map(|(_, v)| *v)
    })
    .map_err(vehicle_message)?;
    let (road, class, speed, correlation, shape, coherence) =
        road_section(road_table.clone(), &vehicle, overrides)?;
    let mut scenario = Scenario {
        vehicle,
        road,
        class,
        speed,
        correlation,
        shape,
        coherence,
        cases: Vec::new(),
        tolerances,
    };
    scenario.cases = crate::load_cases::cases(case_tables, &scenario, &road_table, overrides)?;
    Ok(scenario)
}

pub(crate) fn vehicle_message(e: VehicleError) -> String {
    match e {
        VehicleError::NotPositive { field, value } => {
            format!("{field}: must be a positive finite number, got {value}")
        }
        VehicleError::Negative { field, value } => {
            format!("{field}: must be a finite number >= 0, got {value}")
        }
        other => other.to_string(),
    }
}

/// The model's parameters from the file's keys: top-level numbers, and numbers in a section
/// `[front]` as `front.NAME`. One line naming the key for a missing section, a value that is
/// not a number, an unknown key, or a missing one (checked in that order).
fn parameter_values(
    table: Table,
    names: &[&str],
    optional: impl Fn(&str) -> bool,
) -> Result<Vec<(String, f64)>, String> {
    let sections: Vec<&str> = names
        .iter()
        .filter_map(|n| n.split_once('.').map(|p| p.0))
        .collect();
    for section in &sections {
        match table.get(*section) {
            Some(Value::Table(_)) => {}
            Some(other) => {
                return Err(format!(
                    "{section}: expected a table [{section}], found {}",
                    other.type_str()
                ))
            }
            None => {
                let keys: Vec<&str> = names
                    .iter()
                    .filter_map(|n| n.strip_prefix(&format!("{section}.")))
                    .collect();
                return Err(format!(
                    "{section}: missing table [{section}] ({})",
                    keys.join(", ")
                ));
            }
        }
    }
    let mut values = Vec::new();
    let mut entries: Vec<(String, Value)> = Vec::new();
    for (k, v) in table {
        match v {
            Value::Table(t) if sections.contains(&k.as_str()) => {
                entries.extend(t.into_iter().map(|(k2, v2)| (format!("{k}.{k2}"), v2)));
            }
            other => entries.push((k, other)),
        }
    }
    for (key, v) in entries {
        let value = match v {
            Value::Float(f) => f,
            Value::Integer(i) => i as f64,
            other if names.contains(&key.as_str()) => {
                return Err(format!(
                    "{key}: expected a number, found {}",
                    other.type_str()
                ))
            }
            _ => f64::NAN,
        };
        if !names.contains(&key.as_str()) {
            let prefix = key
                .rsplit_once('.')
                .map(|p| format!("{}.", p.0))
                .unwrap_or_default();
            let expected: Vec<&str> = names
                .iter()
                .filter(|n| n.starts_with(&prefix) && (!prefix.is_empty() || !n.contains('.')))
                .map(|n| n.strip_prefix(&prefix).unwrap_or(n))
                .collect();
            return Err(format!(
                "{key}: unknown key (expected one of {})",
                expected.join(", ")
            ));
        }
        values.push((key, value));
    }
    for n in names {
        if !optional(n) && !values.iter().any(|(k, _)| k == n) {
            return Err(format!("{n}: missing key"));
        }
    }
    Ok(values)
}

fn number(table: &Table, key: &str) -> Result<Option<f64>, String> {
    match table.get(key) {
        None => Ok(None),
        Some(Value::Float(f)) => Ok(Some(*f)),
        Some(Value::Integer(i)) => Ok(Some(*i as f64)),
        Some(other) => Err(format!(
            "road.{key}: expected a number, found {}",
            other.type_str()
        )),
    }
}

fn road_message(prefix: &str, e: RoadError) -> String {
    match e {
        RoadError::NotPositive { field, value } => format!("{prefix}{field}: must be a positive finite number, got {value}"),
        RoadError::UnknownClass { name } => format!("{prefix}class: unknown ISO 8608 class {name:?}: expected one of A, B, C, D, E, F, G, H"),
        e @ RoadError::IntensityOverflow { .. } => format!("{prefix}speed: {e}"),
        other => format!("{prefix}{other}"),
    }
}

pub(crate) type RoadSection = (
    Road,
    Option<Iso8608Class>,
    f64,
    Correlation,
    RoadShape,
    Coherence,
);

/// The number of wheel tracks of `vehicle`: a coherence between tracks needs two.
pub fn track_count(vehicle: &Vehicle) -> usize {
    let mut tracks: Vec<usize> = vehicle.contacts().iter().map(|c| c.track).collect();
    tracks.sort_unstable();
    tracks.dedup();
    tracks.len()
}

/// Whether two wheels of `vehicle` run in one track: only then are its inputs correlated (and
/// `[road] correlation` allowed).
pub fn shares_a_track(vehicle: &Vehicle) -> bool {
    let contacts = vehicle.contacts();
    contacts
        .iter()
        .enumerate()
        .any(|(i, a)| contacts[i + 1..].iter().any(|b| b.track == a.track))
}

/// The keys of a `[road]` table (and of a load case's road).
pub(crate) const ROAD_KEYS: &[&str] = &[
    "class",
    "gd_n0",
    "speed",
    "correlation",
    "waviness",
    "cutoff",
    "coherence",
    "coherence_corner",
];

pub(crate) fn road_section(
    t: Table,
    vehicle: &Vehicle,
    o: &Overrides,
) -> Result<RoadSection, String> {
    let shared_track = shares_a_track(vehicle);
    // a correlation only where two wheels share a track
    let allowed: Vec<&str> = ROAD_KEYS
        .iter()
        .copied()
        .filter(|k| shared_track || *k != "correlation")
        .collect();
    for k in t.keys() {
        if !allowed.contains(&k.as_str()) {
            let hint = if k == "correlation" {
                " (only a model with two wheels in one track, such as half-car-pitch, has correlated inputs)"
            } else {
                ""
            };
            return Err(format!(
                "road.{k}: unknown key{hint}; expected one of {}",
                allowed.join(", ")
            ));
        }
    }
    let file_class = match t.get("class") {
        None => None,
        Some(Value::String(s)) => Some(s.clone()),
        Some(other) => {
            return Err(format!(
                "road.class: expected a string such as \"C\", found {}",
                other.type_str()
            ))
        }
    };
    let file_gd = number(&t, "gd_n0")?;
    if file_class.is_some() && file_gd.is_some() {
        return Err("road: give either class or gd_n0, not both".into());
    }
    let (road, class) = if let Some(name) = &o.class {
        let c: Iso8608Class = name
            .parse()
            .map_err(|e| road_message("--road ", e).replace("--road class:", "--road:"))?;
        (Road::from_class(c), Some(c))
    } else if let Some(gd) = o.gd_n0 {
        (
            Road::from_gd_n0(gd)
                .map_err(|e| road_message("--", e).replace("--gd_n0", "--gd-n0"))?,
            None,
        )
    } else if let Some(name) = file_class {
        let c: Iso8608Class = name.parse().map_err(|e| road_message("road.", e))?;
        (Road::from_class(c), Some(c))
    } else if let Some(gd) = file_gd {
        (
            Road::from_gd_n0(gd).map_err(|e| road_message("road.", e))?,
            None,
        )
    } else {
        return Err("road: missing key class (ISO 8608 A-H) or gd_n0 [m^3]".into());
    };
    let speed = match (o.speed, number(&t, "speed")?) {
        (Some(v), _) => {
            road.velocity_intensity(v)
                .map_err(|e| road_message("--", e))?;
            v
        }
        (None, Some(v)) => {
            road.velocity_intensity(v)
                .map_err(|e| road_message("road.", e))?;
            v
        }
        (None, None) => return Err("road.speed: missing key (vehicle speed [m/s])".into()),
    };
    let correlation = match (shared_track, t.get("correlation")) {
        (true, None) => Correlation::Delayed,
        (true, Some(Value::String(s))) => parse_correlation("road.", s)?,
        (true, Some(other)) => {
            return Err(format!(
                "road.correlation: expected a string, found {}",
                other.type_str()
            ))
        }
        _ => Correlation::Uncorrelated,
    };
    // G_d(n) = G_d(n0) (n0^2 / (n^2 + cutoff^2))^(waviness/2): ISO 8608's w, a low cut-off
    let waviness = number(&t, "waviness")?.unwrap_or(2.0);
    if !(waviness > 1.0 && waviness < 5.0) {
        return Err(format!(
            "road.waviness: must be in (1, 5) (ISO 8608's w; 2 is a white road velocity), got {waviness}"
        ));
    }
    let cutoff = number(&t, "cutoff")?.unwrap_or(0.0);
    if !(cutoff.is_finite() && cutoff >= 0.0) {
        return Err(format!(
            "road.cutoff: must be a finite number >= 0 [cycle/m], got {cutoff}"
        ));
    }
    let shape = RoadShape::new(waviness, cutoff).map_err(|e| format!("road: {e}"))?;
    let coherence = coherence(&t, vehicle)?;
    Ok((road, class, speed, correlation, shape, coherence))
}

/// The correlation named `name` (`"delayed"`, `"in-phase"`); errors name the key behind
/// `prefix`.
///
/// # Errors
/// One line for an unknown name.
pub fn parse_correlation(prefix: &str, name: &str) -> Result<Correlation, String> {
    match name {
        "delayed" => Ok(Correlation::Delayed),
        "in-phase" => Ok(Correlation::InPhase),
        other => Err(format!(
            "{prefix}correlation: unknown correlation {other:?}: expected \"delayed\" or \"in-phase\""
        )),
    }
}

/// `[road] coherence` (`"independent"`, `"isotropic"`, `"rational"`) and `coherence_corner`
/// [cycle/m] (rational only).
fn coherence(t: &Table, vehicle: &Vehicle) -> Result<Coherence, String> {
    let corner = number(t, "coherence_corner")?;
    let model = match t.get("coherence") {
        None => None,
        Some(Value::String(s)) => Some(s.as_str()),
        Some(other) => {
            return Err(format!(
                "road.coherence: expected a string, found {}",
                other.type_str()
            ))
        }
    };
    parse_coherence("road.", model, corner, vehicle)
}

/// The coherence named `model` (`None`: independent) with the corner `corner` [cycle/m], for
/// `vehicle`; errors name the keys behind `prefix` (`"road."` in a file, `""` in Python).
///
/// # Errors
/// One line: an unknown model, a coherence on a one-track model, a corner without
/// `"rational"` or a rational coherence without a positive corner.
pub fn parse_coherence(
    prefix: &str,
    model: Option<&str>,
    corner: Option<f64>,
    vehicle: &Vehicle,
) -> Result<Coherence, String> {
    let model = model.unwrap_or("independent");
    if model != "independent" && track_count(vehicle) < 2 {
        return Err(format!(
            "{prefix}coherence: a coherence between left and right tracks needs a model with two tracks (half-car-roll or full-car); this model has one"
        ));
    }
    if model != "rational" && corner.is_some() {
        return Err(format!(
            "{prefix}coherence_corner: applies to coherence = \"rational\" only, not {model:?}"
        ));
    }
    match model {
        "independent" => Ok(Coherence::Independent),
        "isotropic" => Ok(Coherence::Isotropic),
        "rational" => {
            let corner = corner.ok_or_else(|| format!("{prefix}coherence_corner: missing key (the corner n_c [cycle/m] of coherence = \"rational\", where the coherence is 1/2)"))?;
            Coherence::rational(corner).map_err(|e| road_message(prefix, e))
        }
        other => Err(format!(
            "{prefix}coherence: unknown coherence {other:?}: expected \"independent\", \"isotropic\" or \"rational\""
        )),
    }
}
