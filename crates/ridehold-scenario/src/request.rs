//! A request of `ridehold serve` (and of anything else that speaks JSON): a JSON object whose
//! `"parameters"` and `"road"` set a design and a road on a file's scenario, with the same
//! validation and one-line messages as a vehicle file's `[[case]]` tables.

use serde_json::{Map, Value};
use toml::Table;

use crate::Scenario;

/// The JSON object of a request body.
///
/// # Errors
/// One line: text that is not UTF-8 or not JSON (with its line and column), or JSON that is not
/// an object.
pub fn object(body: &[u8]) -> Result<Map<String, Value>, String> {
    let value: Value = serde_json::from_slice(body).map_err(|e| {
        format!(
            "malformed JSON at line {} column {}: {e}",
            e.line(),
            e.column()
        )
    })?;
    match value {
        Value::Object(m) => Ok(m),
        other => Err(format!(
            "the body must be a JSON object such as {{\"parameters\": {{...}}}}, got {}",
            kind(&other)
        )),
    }
}

/// Refuses a key of `body` outside `allowed`.
///
/// # Errors
/// One line naming the key and the keys allowed.
pub fn only(body: &Map<String, Value>, allowed: &[&str]) -> Result<(), String> {
    match body.keys().find(|k| !allowed.contains(&k.as_str())) {
        Some(k) => Err(format!(
            "{k}: unknown key; expected one of {}",
            allowed.join(", ")
        )),
        None => Ok(()),
    }
}

/// `base` with the design of `body["parameters"]` (parameter name to value \[SI\]) and the road
/// keys of `body["road"]` (the `[road]` keys of a vehicle file) in place of its own; the file's
/// load cases are not carried over.
///
/// # Errors
/// One line naming the key: a value that is not a number, an unknown or invalid parameter, a bad
/// road key.
pub fn design(base: &Scenario, body: &Map<String, Value>) -> Result<Scenario, String> {
    let mut t = Table::new();
    for key in ["parameters", "road"] {
        match body.get(key) {
            None | Some(Value::Null) => {}
            Some(Value::Object(m)) => {
                t.insert(key.into(), toml::Value::Table(table(key, m)?));
            }
            Some(other) => return Err(format!("{key}: expected an object, got {}", kind(other))),
        }
    }
    let mut s = crate::load_cases::apply(base, t)?;
    s.cases.clear();
    Ok(s)
}

/// A JSON object of numbers and strings as a TOML table; errors name `path.KEY`.
fn table(path: &str, m: &Map<String, Value>) -> Result<Table, String> {
    m.iter()
        .map(|(k, v)| {
            let value = match v {
                Value::Number(n) => toml::Value::Float(n.as_f64().unwrap_or(f64::NAN)),
                Value::String(s) => toml::Value::String(s.clone()),
                other => {
                    return Err(format!(
                        "{path}.{k}: expected a number or a string, got {}",
                        kind(other)
                    ))
                }
            };
            Ok((k.clone(), value))
        })
        .collect()
}

/// The kind of a JSON value, for messages.
pub fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}
