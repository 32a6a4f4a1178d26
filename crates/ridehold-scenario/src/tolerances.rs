//! Tolerances of a vehicle file (`[tolerance]`: relative spreads of design parameters, such as
//! `"front.damping" = 0.1` for ±10 %) and the report of a tolerance study
//! (`ridehold_optim::tolerance_study`): the object `eval --tolerance --json` prints under
//! `"tolerance"`.

use ridehold_optim::{Spread, ToleranceStudy};
use ridehold_vehicle::Vehicle;
use serde_json::{json, Value};
use toml::Table;

/// The `[tolerance]` table of `table`, removed from it: each key a parameter of `vehicle`'s
/// model, each value a relative tolerance in (0, 1).
///
/// # Errors
/// One line naming `tolerance.KEY`: not a table, an unknown parameter, a value that is not a
/// number or not in (0, 1).
pub(crate) fn take(table: &mut Table, model: &str) -> Result<Vec<(String, f64)>, String> {
    let t = match table.remove("tolerance") {
        None => return Ok(Vec::new()),
        Some(toml::Value::Table(t)) => t,
        Some(other) => {
            return Err(format!(
                "tolerance: expected a table [tolerance] of relative spreads, found {}",
                other.type_str()
            ))
        }
    };
    let names = Vehicle::parameter_names_of(model).unwrap_or(&[]);
    t.into_iter()
        .map(|(k, v)| {
            if !names.contains(&k.as_str()) {
                return Err(format!(
                    "tolerance.{k}: unknown parameter of the {model} model (expected one of {})",
                    names.join(", ")
                ));
            }
            let x = match v {
                toml::Value::Float(f) => f,
                toml::Value::Integer(i) => i as f64,
                other => {
                    return Err(format!(
                        "tolerance.{k}: expected a number, found {}",
                        other.type_str()
                    ))
                }
            };
            if !(x.is_finite() && x > 0.0 && x < 1.0) {
                return Err(format!(
                    "tolerance.{k}: a relative tolerance must be above 0 and below 1 (0.1 is 10 %), got {x}"
                ));
            }
            Ok((k, x))
        })
        .collect()
}

/// One index's spread as JSON.
fn spread_json(s: &Spread) -> Value {
    json!({
        "nominal": s.nominal, "linear_worst": s.linear_worst, "linear_best": s.linear_best,
        "mean": s.mean, "std": s.std, "p95": s.p95, "min": s.min, "max": s.max,
    })
}

/// `"tolerance"` of `eval --tolerance --json`.
pub fn tolerance_json(t: &ToleranceStudy) -> Value {
    let spreads: serde_json::Map<String, Value> = t
        .tolerances
        .iter()
        .map(|(n, p, s)| (n.clone(), json!({"nominal": p, "tolerance": s})))
        .collect();
    let each: serde_json::Map<String, Value> = t
        .yield_each
        .iter()
        .map(|(n, y)| (n.clone(), json!(y)))
        .collect();
    json!({
        "distribution": "uniform",
        "samples": t.samples,
        "seed": t.seed,
        "parameters": spreads,
        "j1": spread_json(&t.j1),
        "j2": spread_json(&t.j2),
        "iso2631": spread_json(&t.iso2631),
        "yield": {"all": t.yield_all, "constraints": each},
    })
}

/// The text of `eval --tolerance`.
pub fn tolerance_text(t: &ToleranceStudy) -> String {
    let short = crate::report::short;
    let list: Vec<String> = t
        .tolerances
        .iter()
        .map(|(n, p, s)| format!("{n} {} within {} %", short(*p), short(100.0 * s)))
        .collect();
    let mut out = format!(
        "tolerances, each uniform in its band ({} designs, seed {}): {}\n",
        t.samples,
        t.seed,
        list.join(", ")
    );
    out += "  index                     nominal  linear best linear worst      MC mean       MC std       MC p95       MC max\n";
    for (name, s, digits) in [
        ("J1 [m/s^2]", &t.j1, 6),
        ("ISO 2631-1 total [m/s^2]", &t.iso2631, 6),
        ("J2 [N]", &t.j2, 3),
    ] {
        let f = |x: f64| format!("{x:.digits$}");
        out += &format!(
            "  {name:<24} {:>9} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12}\n",
            f(s.nominal),
            f(s.linear_best),
            f(s.linear_worst),
            f(s.mean),
            f(s.std),
            f(s.p95),
            f(s.max)
        );
    }
    if !t.yield_each.is_empty() {
        let each: Vec<String> = t
            .yield_each
            .iter()
            .map(|(n, y)| format!("{n} {:.2} %", 100.0 * y))
            .collect();
        out += &format!(
            "  yield: {:.2} % of the designs meet every limit ({})\n",
            100.0 * t.yield_all,
            each.join(", ")
        );
    }
    out.pop();
    out
}
