//! `ridehold sweep`: the optimum at each speed of a range, each speed kept whatever happens at
//! the others (a `status` and a `reason` per speed).

use std::fmt::Write;

use ridehold_optim::studies::{speed_sweep_kept, SweepOutcome};
use ridehold_optim::OptimError;
use ridehold_scenario::report::sweep_point_json;
use ridehold_scenario::vehicle_file::{load, to_json, Overrides};
use ridehold_vehicle::Vehicle;

use crate::design::{optim_message_for, options, progress_bar, write_summary_csv};
use crate::output::warn;
use crate::ranges::stepped_range;
use crate::SweepArgs;

/// `ridehold sweep FILE --speeds START:STOP:STEP`: every speed gets its row; the speeds without
/// an optimum are named on stderr, and the sweep fails only when none has one.
pub fn sweep_cmd(a: SweepArgs) -> Result<String, String> {
    let ov = Overrides {
        speed: None,
        class: a.road.clone(),
        gd_n0: a.gd_n0,
    };
    let s = load(&a.file, &ov)?;
    let speeds = stepped_range("--speeds", &a.speeds)?;
    if speeds[0] <= 0.0 {
        return Err("--speeds: speeds must be positive".into());
    }
    let ex = s.excitation()?;
    let mut opts = options(&a.design, &s.vehicle)?;
    if let Some(name) = &a.cases {
        return crate::cases::sweep_cases_cmd(&s, name, &opts, &speeds, a.json);
    }
    // the CSV has no columns for the file's own design: not evaluated at every speed
    opts.report_initial = a.json;
    let bar = progress_bar(speeds.len() as u64, "speeds");
    let mut table = Table::new(a.json);
    let mut failed: Vec<(f64, String)> = Vec::new();
    speed_sweep_kept(&s.vehicle, &ex, &opts, &speeds, |outcome| {
        if let Some(why) = table.push(&s.vehicle, outcome.speed, outcome) {
            failed.push(why);
        }
        bar.inc(1);
        Ok::<(), OptimError>(())
    })
    .map_err(optim_message_for(&s.vehicle))?;
    bar.finish_and_clear();
    if failed.len() == speeds.len() {
        let (v, why) = &failed[0];
        return Err(format!(
            "--speeds: no optimum at any speed; at {v} m/s: {why}"
        ));
    }
    if !failed.is_empty() {
        let list: Vec<String> = failed.iter().map(|(v, _)| v.to_string()).collect();
        warn(&format!(
            "--speeds: no optimum at {} of {} speeds ({} m/s): see the status and reason of each",
            failed.len(),
            speeds.len(),
            list.join(", ")
        ));
    }
    table.finish()
}

/// The one-line reason of a speed's failure.
fn reason(vehicle: &Vehicle, e: OptimError) -> String {
    optim_message_for(vehicle)(e)
}

/// `text` as a CSV field: no commas, quotes or line breaks.
fn field(text: &str) -> String {
    text.replace([',', '"', '\n'], ";")
}

/// The sweep's output as it grows: JSON objects, or CSV rows whose header comes from the first
/// optimum (a failed speed before it waits for it, to know its empty fields).
struct Table {
    json: Option<Vec<serde_json::Value>>,
    csv: String,
    columns: usize,
    waiting: Vec<(f64, &'static str, String)>,
}

impl Table {
    fn new(json: bool) -> Self {
        Table {
            json: json.then(Vec::new),
            csv: String::new(),
            columns: 0,
            waiting: Vec::new(),
        }
    }

    /// Adds a speed's row; for a speed without an optimum, returns it with the reason.
    fn push(
        &mut self,
        vehicle: &Vehicle,
        speed: f64,
        outcome: SweepOutcome<Vehicle>,
    ) -> Option<(f64, String)> {
        let status = outcome.status();
        let result = match outcome.result {
            Ok(o) => Ok(o),
            Err(e) => Err(reason(vehicle, e)),
        };
        let failed = result.as_ref().err().map(|why| (speed, why.clone()));
        match (self.json.as_mut(), result) {
            (Some(list), result) => {
                list.push(sweep_point_json(
                    speed,
                    status,
                    result.as_ref().map_err(|w| w.as_str()),
                ));
            }
            (None, Ok(o)) => {
                if self.csv.is_empty() {
                    self.header(&o);
                }
                // writing to a String cannot fail
                let _ = write!(self.csv, "{speed},{}", o.j);
                for (_, v) in &o.parameters {
                    let _ = write!(self.csv, ",{v}");
                }
                let _ = write!(
                    self.csv,
                    ",{},{},{},{},",
                    o.qcm.j,
                    o.qcm.penalty,
                    o.converged,
                    o.degenerate.is_some()
                );
                write_summary_csv(&mut self.csv, &o.design);
                let _ = writeln!(self.csv, ",{status},");
            }
            (None, Err(why)) => {
                self.waiting.push((speed, status, why));
                self.flush();
            }
        }
        failed
    }

    /// The CSV header from the first optimum, and the rows that waited for it.
    fn header(&mut self, o: &ridehold_optim::Optimum<Vehicle>) {
        let names: Vec<&str> = o.parameters.iter().map(|(n, _)| n.as_str()).collect();
        let wheels: Vec<String> = o
            .design
            .wheels
            .iter()
            .flat_map(|w| {
                [
                    format!("suspension_deflection.{}", w.wheel),
                    format!("tyre_load_ratio.{}", w.wheel),
                ]
            })
            .collect();
        self.csv = format!(
            "speed,j,{},qcm_j,qcm_penalty,converged,degenerate,j1,j2,{},status,reason\n",
            names.join(","),
            wheels.join(",")
        );
        self.columns = self.csv.matches(',').count() + 1;
        self.flush();
    }

    /// The failed rows waiting, once the header is known: the speed, empty fields, the status
    /// and the reason.
    fn flush(&mut self) {
        if self.columns == 0 {
            return;
        }
        for (speed, status, why) in self.waiting.drain(..) {
            let empty = ",".repeat(self.columns - 3);
            let _ = writeln!(self.csv, "{speed}{empty},{status},{}", field(&why));
        }
    }

    fn finish(mut self) -> Result<String, String> {
        if let Some(list) = self.json.take() {
            return to_json(&serde_json::Value::Array(list));
        }
        let mut out = self.csv;
        out.pop();
        Ok(out)
    }
}
