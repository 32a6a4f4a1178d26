//! Load cases of a vehicle file (`[[case]]`): the car driven alone and laden, on smooth and rough
//! roads, each a share of the duty cycle.
//!
//! ```toml
//! [[case]]
//! name = "laden"
//! weight = 0.3                       # share of the duty cycle (1 when not given)
//! class = "C"                        # the case's road: any [road] key (or a [case.road] table)
//! speed = 20.0
//! masses = [{ mass = 75.0, x = -0.4, z = 0.2 }]   # [kg; m ahead of, above the file's centre of gravity]
//! parameters = { "rear.tyre_stiffness" = 2.2e5 }  # overrides, applied before the masses
//! ```
//!
//! A case's vehicle is the file's with the overrides, then the masses
//! (`ridehold_vehicle::load_case`: the centre of gravity, the inertias by parallel axes, the
//! axle distances and the head, fixed to the body). Its road is the file's `[road]` with the
//! case's keys in place of the file's (a case's `class` replaces the file's `gd_n0`, and the
//! converse). The command line's `--road`, `--gd-n0` and `--speed` override every case as they
//! override the file.

use ridehold_vehicle::load_case::{with_point_masses, PointMass};
use ridehold_vehicle::VehicleModel;
use toml::{Table, Value};

use crate::vehicle_file::{road_section, vehicle_message, Overrides, Scenario, ROAD_KEYS};

/// One load case.
#[derive(Debug, Clone)]
pub struct LoadCase {
    /// `name`, unique in the file.
    pub name: String,
    /// `weight`: the case's share of the duty cycle (positive; 1 when not given).
    pub weight: f64,
    /// `masses`: the point masses added to the body.
    pub masses: Vec<PointMass>,
    /// `parameters`: the overrides, by name, applied before the masses.
    pub parameters: Vec<(String, f64)>,
    /// The case's vehicle on the case's road.
    pub scenario: Scenario,
}

/// The keys of a `[[case]]` table besides the road's.
const CASE_KEYS: &[&str] = &["name", "weight", "masses", "parameters", "road"];

/// The `[[case]]` tables of `table`, removed from it.
///
/// # Errors
/// One line when `case` is not an array of tables.
pub(crate) fn take(table: &mut Table) -> Result<Vec<Table>, String> {
    let items = match table.remove("case") {
        None => return Ok(Vec::new()),
        Some(Value::Array(items)) => items,
        Some(other) => {
            return Err(format!(
                "case: expected [[case]] tables, found {}",
                other.type_str()
            ))
        }
    };
    items
        .into_iter()
        .enumerate()
        .map(|(i, v)| match v {
            Value::Table(t) => Ok(t),
            other => Err(format!(
                "case[{i}]: expected a [[case]] table, found {}",
                other.type_str()
            )),
        })
        .collect()
}

/// The load cases of `tables` on the file's scenario `base`, whose `[road]` table is `road`.
///
/// # Errors
/// One line naming the case and the key: a missing or repeated name, a weight that is not
/// positive, an unknown key or parameter, a mass without a position or off the centre plane,
/// and the vehicle's and the road's own validation of the case.
pub(crate) fn cases(
    tables: Vec<Table>,
    base: &Scenario,
    road: &Table,
    overrides: &Overrides,
) -> Result<Vec<LoadCase>, String> {
    let mut out: Vec<LoadCase> = Vec::with_capacity(tables.len());
    for (i, t) in tables.into_iter().enumerate() {
        let name = match t.get("name") {
            Some(Value::String(s)) if !s.trim().is_empty() => s.clone(),
            Some(Value::String(_)) => return Err(format!("case[{i}].name: must not be empty")),
            Some(other) => {
                return Err(format!(
                    "case[{i}].name: expected a string, found {}",
                    other.type_str()
                ))
            }
            None => return Err(format!("case[{i}].name: missing key (every case is named)")),
        };
        if out.iter().any(|c| c.name == name) {
            return Err(format!(
                "case {name}: the name is given twice; name each case once"
            ));
        }
        let case = one(&name, t, base, road, overrides).map_err(|e| format!("case {name}: {e}"))?;
        out.push(case);
    }
    Ok(out)
}

/// The case `name` of table `t` (errors without the case's name).
fn one(
    name: &str,
    mut t: Table,
    base: &Scenario,
    road: &Table,
    overrides: &Overrides,
) -> Result<LoadCase, String> {
    for k in t.keys() {
        if !CASE_KEYS.contains(&k.as_str()) && !ROAD_KEYS.contains(&k.as_str()) {
            return Err(format!(
                "{k}: unknown key; expected one of {}, {}",
                CASE_KEYS.join(", "),
                ROAD_KEYS.join(", ")
            ));
        }
    }
    let weight = match t.get("weight") {
        None => 1.0,
        Some(v) => number("weight", v)?,
    };
    if !(weight.is_finite() && weight > 0.0) {
        return Err(format!(
            "weight: must be a positive finite number (the case's share of the duty cycle), got {weight}"
        ));
    }
    let parameters = overrides_of(t.remove("parameters"), &base.vehicle)?;
    let masses = masses_of(t.remove("masses"), &base.vehicle)?;
    let (names, values): (Vec<&str>, Vec<f64>) =
        parameters.iter().map(|(n, v)| (n.as_str(), *v)).unzip();
    let vehicle = base
        .vehicle
        .with_parameters(&names, &values)
        .map_err(|e| format!("parameters.{}", vehicle_message(e)))?;
    let vehicle = with_point_masses(&vehicle, &masses).map_err(|e| {
        let field = vehicle_message(e);
        if field.starts_with("masses[") {
            field
        } else {
            format!("the masses make {field}")
        }
    })?;
    let road = case_road(&mut t, road)?;
    let (road, class, speed, correlation, shape, coherence) =
        road_section(road, &vehicle, overrides)?;
    Ok(LoadCase {
        name: name.to_string(),
        weight,
        masses,
        parameters,
        scenario: Scenario {
            vehicle,
            road,
            class,
            speed,
            correlation,
            shape,
            coherence,
            cases: Vec::new(),
            tolerances: base.tolerances.clone(),
        },
    })
}

/// `s` with the load cases of `tables` (each a `[[case]]` table) in place of its own, on `s`'s
/// road as it stands (the Python package's `Vehicle.with_cases`).
///
/// # Errors
/// As the cases of a file.
pub fn with_cases(s: &Scenario, tables: Vec<Table>) -> Result<Scenario, String> {
    let mut out = s.clone();
    out.cases = Vec::new();
    out.cases = cases(tables, &out, &road_table(s), &Overrides::default())?;
    Ok(out)
}

/// The `[road]` table of `s`'s road: its level, speed, correlation (where two wheels share a
/// track), shape and coherence.
fn road_table(s: &Scenario) -> Table {
    let mut t = Table::new();
    match s.class {
        Some(c) => t.insert("class".into(), Value::String(c.to_string())),
        None => t.insert("gd_n0".into(), Value::Float(s.road.gd_n0())),
    };
    t.insert("speed".into(), Value::Float(s.speed));
    if crate::vehicle_file::shares_a_track(&s.vehicle) {
        let name = crate::report::correlation_name(s.correlation);
        t.insert("correlation".into(), Value::String(name.into()));
    }
    t.insert("waviness".into(), Value::Float(s.shape.waviness()));
    t.insert("cutoff".into(), Value::Float(s.shape.cutoff()));
    if !s.coherence.is_independent() {
        t.insert("coherence".into(), Value::String(s.coherence.name().into()));
    }
    if let ridehold_road::Coherence::Rational { corner } = s.coherence {
        t.insert("coherence_corner".into(), Value::Float(corner));
    }
    t
}

/// `s` with the keys of one case table `t` (its `parameters`, `masses` and road keys), without
/// a name or a weight: a design and a road on the file's scenario (a request of
/// `ridehold serve`). Errors name the key alone.
pub(crate) fn apply(s: &Scenario, t: Table) -> Result<Scenario, String> {
    one("request", t, s, &road_table(s), &Overrides::default()).map(|c| c.scenario)
}

/// A number of key `key`.
fn number(key: &str, v: &Value) -> Result<f64, String> {
    match v {
        Value::Float(f) => Ok(*f),
        Value::Integer(i) => Ok(*i as f64),
        other => Err(format!(
            "{key}: expected a number, found {}",
            other.type_str()
        )),
    }
}

/// The file's `[road]` with the case's road keys (in a `road` table or on the case itself) in
/// place of the file's: a level (`class` or `gd_n0`) replaces the other.
fn case_road(t: &mut Table, file: &Table) -> Result<Table, String> {
    let mut keys = match t.remove("road") {
        None => Table::new(),
        Some(Value::Table(r)) => r,
        Some(other) => {
            return Err(format!(
                "road: expected a table, found {}",
                other.type_str()
            ))
        }
    };
    for k in ROAD_KEYS {
        if let Some(v) = t.remove(*k) {
            if keys.insert(k.to_string(), v).is_some() {
                return Err(format!(
                    "{k}: given twice, on the case and in its road table"
                ));
            }
        }
    }
    let mut road = file.clone();
    if keys.contains_key("class") || keys.contains_key("gd_n0") {
        road.remove("class");
        road.remove("gd_n0");
    }
    road.extend(keys);
    Ok(road)
}

/// `parameters = { NAME = VALUE, ... }`: names of `vehicle`'s parameters.
fn overrides_of(
    v: Option<Value>,
    vehicle: &ridehold_vehicle::Vehicle,
) -> Result<Vec<(String, f64)>, String> {
    let table = match v {
        None => return Ok(Vec::new()),
        Some(Value::Table(t)) => t,
        Some(other) => {
            return Err(format!(
                "parameters: expected a table of parameter values, found {}",
                other.type_str()
            ))
        }
    };
    let known = vehicle.parameter_names();
    table
        .into_iter()
        .map(|(k, v)| {
            if !known.contains(&k.as_str()) {
                return Err(format!(
                    "parameters.{k}: unknown parameter of the {} model (expected one of {})",
                    vehicle.model_name(),
                    known.join(", ")
                ));
            }
            Ok((k.clone(), number(&format!("parameters.{k}"), &v)?))
        })
        .collect()
}

/// `masses = [{ mass, x, z }, ...]`: each needs its mass and both coordinates; a lateral
/// position `y` other than 0 is refused (every model keeps its centre of gravity on the centre
/// line).
fn masses_of(
    v: Option<Value>,
    vehicle: &ridehold_vehicle::Vehicle,
) -> Result<Vec<PointMass>, String> {
    let items = match v {
        None => return Ok(Vec::new()),
        Some(Value::Array(items)) => items,
        Some(other) => {
            return Err(format!(
                "masses: expected an array of {{ mass, x, z }} tables, found {}",
                other.type_str()
            ))
        }
    };
    items
        .into_iter()
        .enumerate()
        .map(|(i, item)| {
            let Value::Table(t) = item else {
                return Err(format!(
                    "masses[{i}]: expected a table {{ mass, x, z }}, found {}",
                    item.type_str()
                ));
            };
            let key = |k: &str, what: &str| -> Result<f64, String> {
                let v = t.get(k).ok_or_else(|| {
                    format!("masses[{i}].{k}: missing key ({what}); every mass needs mass, x and z")
                })?;
                number(&format!("masses[{i}].{k}"), v)
            };
            for k in t.keys() {
                if !["mass", "x", "z", "y"].contains(&k.as_str()) {
                    return Err(format!(
                        "masses[{i}].{k}: unknown key; expected mass, x, z"
                    ));
                }
            }
            if let Some(y) = t.get("y") {
                let y = number(&format!("masses[{i}].y"), y)?;
                if y != 0.0 {
                    return Err(format!(
                        "masses[{i}].y: an off-centre mass ({y} m left of the centre line) is not supported: the {} model keeps its centre of gravity on the centre line",
                        vehicle.model_name()
                    ));
                }
            }
            Ok(PointMass {
                mass: key("mass", "[kg]")?,
                x: key("x", "[m] ahead of the file's centre of gravity")?,
                z: key("z", "[m] above the file's centre of gravity")?,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle_file::parse;

    const FULL_CAR: &str = include_str!("../../../examples/vehicles/full-car.toml");

    fn with(cases: &str) -> Result<Scenario, String> {
        parse(&format!("{FULL_CAR}\n{cases}"), &Overrides::default())
    }

    /// A case inherits the file's road and replaces only what it names; the masses move the
    /// centre of gravity as `load_case` computes.
    #[test]
    #[allow(clippy::float_cmp)] // the file's numbers, copied exactly
    fn a_case_takes_the_file_road_and_its_own_keys() {
        let s = with(
            "[[case]]\nname = \"alone\"\n\n[[case]]\nname = \"laden\"\nweight = 3\nclass = \"C\"\nspeed = 20.0\nmasses = [{ mass = 75.0, x = -0.4, z = 0.2 }, { mass = 40.0, x = -1.8, z = 0.1 }]\nparameters = { \"rear.tyre_stiffness\" = 2.2e5 }\n",
        )
        .unwrap();
        assert_eq!(s.cases.len(), 2);
        let (alone, laden) = (&s.cases[0].scenario, &s.cases[1].scenario);
        assert_eq!(alone.vehicle, s.vehicle);
        assert_eq!((alone.speed, alone.class), (s.speed, s.class));
        assert_eq!(s.cases[1].weight, 3.0);
        assert_eq!(laden.speed, 20.0);
        assert_eq!(laden.class.map(|c| c.to_string()), Some("C".into()));
        assert_eq!(laden.correlation, s.correlation);
        assert_eq!(
            laden.vehicle.parameter("rear.tyre_stiffness").unwrap(),
            2.2e5
        );
        assert_eq!(
            laden.vehicle.parameter("sprung_mass").unwrap(),
            1150.0 + 115.0
        );
        let x_bar = (75.0 * -0.4 + 40.0 * -1.8) / 1265.0;
        let a = laden.vehicle.parameter("cg_to_front_axle").unwrap();
        assert!((a - (1.03 - x_bar)).abs() < 1e-14);
    }

    /// Every bad case is one line naming the case and the key.
    #[test]
    fn bad_cases_name_the_case_and_the_key() {
        let cases = [
            ("[[case]]\nname = \"a\"\nweight = 0", "case a: weight:"),
            ("[[case]]\nname = \"a\"\nweight = -1", "case a: weight:"),
            (
                "[[case]]\nname = \"a\"\n[[case]]\nname = \"a\"",
                "case a: the name is given twice",
            ),
            ("[[case]]\nweight = 1", "case[0].name: missing key"),
            (
                "[[case]]\nname = \"a\"\nmasses = [{ mass = 75.0, x = 0.1 }]",
                "case a: masses[0].z: missing key",
            ),
            (
                "[[case]]\nname = \"a\"\nmasses = [{ mass = 75.0, x = 0.1, z = 0.0, y = 0.3 }]",
                "case a: masses[0].y: an off-centre mass",
            ),
            (
                "[[case]]\nname = \"a\"\nmasses = [{ mass = -5.0, x = 0.1, z = 0.0 }]",
                "case a: masses[0].mass: must be a positive",
            ),
            (
                "[[case]]\nname = \"a\"\nparameters = { \"rear.dampers\" = 1.0 }",
                "case a: parameters.rear.dampers: unknown parameter",
            ),
            (
                "[[case]]\nname = \"a\"\nparameters = { \"rear.damping\" = -1.0 }",
                "case a: parameters.rear.damping: must be a positive",
            ),
            (
                "[[case]]\nname = \"a\"\nclass = \"Q\"",
                "case a: road.class: unknown ISO 8608 class",
            ),
            (
                "[[case]]\nname = \"a\"\nclass = \"C\"\ngd_n0 = 1e-6",
                "case a: road: give either class or gd_n0",
            ),
            (
                "[[case]]\nname = \"a\"\nmass = 3",
                "case a: mass: unknown key",
            ),
            (
                "[[case]]\nname = \"a\"\nmasses = [{ mass = 3000.0, x = 3.0, z = 0.0 }]",
                "case a: the masses make cg_to_front_axle: must be a positive",
            ),
        ];
        for (text, start) in cases {
            let e = with(text).unwrap_err();
            assert!(e.starts_with(start), "{text}: {e}");
            assert!(!e.contains('\n'), "{e}");
        }
    }
}
