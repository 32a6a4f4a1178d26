//! The response of every load case of a file ([`crate::load_cases`]) and the duty cycle over
//! them: the objects `eval --json` prints under `"cases"` and `"duty_cycle"`.

use ridehold_response::{Iso2631, ResponseError, RideResponse};
use serde_json::{json, Value};

use crate::load_cases::LoadCase;
use crate::report::{eval_json, weighted_response};
use crate::vehicle_file::scenario_message;

/// One case's response: its J1, J2 and per-wheel values, and its ISO 2631-1 values or their
/// refusal.
#[derive(Debug, Clone)]
pub struct CaseResponse<'a> {
    /// The case.
    pub case: &'a LoadCase,
    /// Its response.
    pub response: RideResponse,
    /// Its ISO 2631-1 values, or why they are not certified.
    pub iso2631: Result<Iso2631, ResponseError>,
}

/// The response of every case of `cases`, in the file's order.
///
/// # Errors
/// One line naming the file, the case and the reason for the first case whose response is
/// refused.
pub fn respond<'a>(
    file: &std::path::Path,
    cases: &'a [LoadCase],
) -> Result<Vec<CaseResponse<'a>>, String> {
    cases
        .iter()
        .map(|case| {
            let s = &case.scenario;
            let ex = s
                .excitation()
                .map_err(|e| format!("{}: case {}: {e}", file.display(), case.name))?;
            let (response, iso2631) = weighted_response(&s.vehicle, &ex).map_err(|e| {
                scenario_message(file, s, &e).replacen(": ", &format!(": case {}: ", case.name), 1)
            })?;
            Ok(CaseResponse {
                case,
                response,
                iso2631,
            })
        })
        .collect()
}

/// The duty cycle over the cases: each index's mean weighted by the cases' shares, and its
/// largest value over the cases.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DutyCycle {
    /// $\sum_i w_iJ_{1,i} / \sum_i w_i$ \[m/s²\].
    pub mean_j1: f64,
    /// The same for $J_2$ \[N\].
    pub mean_j2: f64,
    /// The same for the ISO 2631-1 total \[m/s²\]; `None` when a case's is not certified.
    pub mean_iso2631: Option<f64>,
    /// $\max_i J_{1,i}$ \[m/s²\].
    pub worst_j1: f64,
    /// $\max_i J_{2,i}$ \[N\].
    pub worst_j2: f64,
    /// $\max_i$ of the ISO 2631-1 total \[m/s²\]; `None` when a case's is not certified.
    pub worst_iso2631: Option<f64>,
}

impl DutyCycle {
    /// The duty cycle of `cases` (at least one).
    pub fn new(cases: &[CaseResponse<'_>]) -> Self {
        let total: f64 = cases.iter().map(|c| c.case.weight).sum();
        let mean = |f: &dyn Fn(&CaseResponse<'_>) -> f64| {
            cases.iter().map(|c| c.case.weight * f(c)).sum::<f64>() / total
        };
        let worst = |f: &dyn Fn(&CaseResponse<'_>) -> f64| {
            cases.iter().map(f).fold(f64::NEG_INFINITY, f64::max)
        };
        let iso: Option<Vec<f64>> = cases
            .iter()
            .map(|c| c.iso2631.as_ref().ok().map(|i| i.total))
            .collect();
        DutyCycle {
            mean_j1: mean(&|c| c.response.j1),
            mean_j2: mean(&|c| c.response.j2),
            mean_iso2631: iso.as_ref().map(|v| {
                v.iter()
                    .zip(cases)
                    .map(|(t, c)| c.case.weight * t)
                    .sum::<f64>()
                    / total
            }),
            worst_j1: worst(&|c| c.response.j1),
            worst_j2: worst(&|c| c.response.j2),
            worst_iso2631: iso.map(|v| v.into_iter().fold(f64::NEG_INFINITY, f64::max)),
        }
    }

    /// `"duty_cycle"` of `eval --json`: `{"mean": {j1, j2, iso2631}, "worst": {...}}` (an
    /// uncertified ISO total is left out).
    pub fn json(&self) -> Value {
        let mut v = json!({
            "mean": {"j1": self.mean_j1, "j2": self.mean_j2},
            "worst": {"j1": self.worst_j1, "j2": self.worst_j2},
        });
        if let (Some(m), Some(w)) = (self.mean_iso2631, self.worst_iso2631) {
            v["mean"]["iso2631"] = json!(m);
            v["worst"]["iso2631"] = json!(w);
        }
        v
    }
}

/// `"cases"` of `eval --json`: each case's `eval --json` object with its `name`, `weight`,
/// `share` of the duty cycle, and the `masses` and `parameters` it was given.
pub fn cases_json(cases: &[CaseResponse<'_>]) -> Value {
    let total: f64 = cases.iter().map(|c| c.case.weight).sum();
    Value::Array(
        cases
            .iter()
            .map(|c| {
                let mut v = eval_json(&c.case.scenario, &c.response, &c.iso2631);
                v["name"] = json!(c.case.name);
                v["weight"] = json!(c.case.weight);
                v["share"] = json!(c.case.weight / total);
                v["masses"] = Value::Array(
                    c.case
                        .masses
                        .iter()
                        .map(|m| json!({"mass": m.mass, "x": m.x, "z": m.z}))
                        .collect(),
                );
                v["parameters"] = c
                    .case
                    .parameters
                    .iter()
                    .map(|(n, x)| (n.clone(), json!(x)))
                    .collect::<serde_json::Map<_, _>>()
                    .into();
                v
            })
            .collect(),
    )
}

/// `optimise --cases mean|worst --json`: the aggregate at the optimum and at the file's design,
/// the parameters, and every case with its index, its design summary at both and its
/// constraints.
pub fn cases_optimum_json(o: &ridehold_optim::CasesOptimum) -> Value {
    use crate::report::{index_name, index_unit, object, summary_json};
    let cases: Vec<Value> = o
        .cases
        .iter()
        .map(|c| {
            json!({
                "name": c.name,
                "weight": c.weight,
                "j": c.j,
                "j_initial": c.j_initial,
                "design": summary_json(&c.design),
                "initial": summary_json(&c.initial),
                "constraints": c.constraints,
            })
        })
        .collect();
    json!({
        "objective": index_name(o.index),
        "cases_aggregate": o.aggregate,
        "j": o.j,
        "j_initial": o.j_initial,
        "unit": index_unit(o.index),
        "parameters": object(&o.parameters),
        "evaluations": o.evaluations,
        "iterations": o.iterations,
        "converged": o.converged,
        "termination": o.termination,
        "on_bound": o.on_bound,
        "cases": cases,
    })
}

/// The load cases of `s` as the optimiser takes them: each case's vehicle on its road.
///
/// # Errors
/// One line naming the case for a road the excitation refuses.
pub fn optimiser_cases(
    s: &crate::Scenario,
) -> Result<Vec<ridehold_optim::LoadCase<ridehold_vehicle::Vehicle>>, String> {
    s.cases
        .iter()
        .map(|c| {
            Ok(ridehold_optim::LoadCase {
                name: c.name.clone(),
                weight: c.weight,
                vehicle: c.scenario.vehicle.clone(),
                excitation: c
                    .scenario
                    .excitation()
                    .map_err(|e| format!("case {}: {e}", c.name))?,
            })
        })
        .collect()
}

/// The aggregate named by `--cases` (`mean`, `worst`).
///
/// # Errors
/// One line naming `--cases` for another name, or for a file without cases.
pub fn aggregate(name: &str, s: &crate::Scenario) -> Result<ridehold_optim::Aggregate, String> {
    let a = match name {
        "mean" => ridehold_optim::Aggregate::Mean,
        "worst" => ridehold_optim::Aggregate::Worst,
        other => return Err(format!("--cases: expected mean or worst, got {other:?}")),
    };
    if s.cases.is_empty() {
        return Err(
            "--cases: the file has no load cases ([[case]] tables with a name, a weight, masses and overrides)"
                .into(),
        );
    }
    Ok(a)
}

/// One point of `pareto --cases --json`: the aggregated comfort measure and $J_2$, the
/// parameters, the status and every case at the point (its `j` the front's weighted sum); a
/// weight without a point as `{"weight", "status", "reason"}`.
pub fn cases_front_point_json(
    weight: f64,
    status: &str,
    point: Result<&ridehold_optim::CasesParetoPoint, &str>,
) -> Value {
    use crate::report::{object, summary_json};
    match point {
        Ok(p) => {
            let cases: Vec<Value> = p
                .cases
                .iter()
                .map(|c| {
                    let mut v = json!({"name": c.name, "weight": c.weight, "j": c.j, "design": summary_json(&c.design), "constraints": c.constraints});
                    if let Some(t) = c.iso2631_total {
                        v["iso2631_total"] = json!(t);
                    }
                    v
                })
                .collect();
            json!({"weight": weight, "comfort": p.comfort, "j2": p.j2, "parameters": object(&p.parameters), "converged": p.converged, "status": status, "cases": cases})
        }
        Err(why) => json!({"weight": weight, "status": status, "reason": why}),
    }
}

/// The CSV header of `pareto --cases`: the weight, the aggregated `comfort` column's name and
/// J2, the varied `parameters`, `converged`, each case's J1 and J2, the status and the reason.
pub fn cases_front_csv_header(comfort: &str, parameters: &[String], cases: &[&str]) -> String {
    let per_case: Vec<String> = cases.iter().map(|c| format!("j1.{c},j2.{c}")).collect();
    format!(
        "weight,{comfort},j2,{},converged,{},status,reason",
        parameters.join(","),
        per_case.join(",")
    )
}

/// One CSV row of `pareto --cases` under [`cases_front_csv_header`] with `parameters` varied
/// and `cases` cases: a weight without a point has empty fields, its status and its reason.
pub fn cases_front_csv_row(
    weight: f64,
    status: &str,
    point: Result<&ridehold_optim::CasesParetoPoint, &str>,
    parameters: usize,
    cases: usize,
) -> String {
    match point {
        Ok(p) => {
            let values: Vec<String> = p.parameters.iter().map(|v| v.1.to_string()).collect();
            let js: Vec<String> = p
                .cases
                .iter()
                .map(|c| format!("{},{}", c.design.j1, c.design.j2))
                .collect();
            format!(
                "{weight},{},{},{},{},{},{status},",
                p.comfort,
                p.j2,
                values.join(","),
                p.converged,
                js.join(",")
            )
        }
        Err(why) => format!(
            "{weight}{},{status},{}",
            ",".repeat(parameters + 2 * cases + 3),
            why.replace([',', '"', '\n'], ";")
        ),
    }
}
