//! `ridehold modes`: the vibration modes and the static checks of a vehicle file, as JSON and
//! as text. The numbers are the library's ([`ridehold_response::modes`],
//! [`ridehold_vehicle::statics::statics`]).

use ridehold_response::{Mode, ResponseError};
use ridehold_vehicle::statics::Statics;
use ridehold_vehicle::{Vehicle, VehicleModel};
use serde_json::{json, Map, Value};

use crate::report::short;

/// The modes and statics of `vehicle`, with the pitch/bounce ratio.
pub struct ModesReport {
    /// The model's name.
    pub model: &'static str,
    /// Every mode, oscillatory first.
    pub modes: Vec<Mode>,
    /// The static checks.
    pub statics: Statics,
    /// Olley's pitch/bounce frequency ratio, where the model has both modes.
    pub pitch_bounce_ratio: Option<f64>,
}

impl ModesReport {
    /// The report of `vehicle`.
    ///
    /// # Errors
    /// The modes' ([`ridehold_response::modes`]) and the statics' (a vehicle error).
    pub fn new(vehicle: &Vehicle) -> Result<Self, ResponseError> {
        let modes = ridehold_response::modes(vehicle)?;
        Ok(ModesReport {
            model: vehicle.model_name(),
            pitch_bounce_ratio: ridehold_response::pitch_bounce_ratio(&modes),
            statics: ridehold_vehicle::statics::statics(vehicle)?,
            modes,
        })
    }

    /// `modes --json`: `{"model", "modes": [...], "overdamped": [...], "static": {...}, "units"}`.
    pub fn json(&self) -> Value {
        let (oscillatory, overdamped): (Vec<&Mode>, Vec<&Mode>) =
            self.modes.iter().partition(|m| !m.overdamped);
        let s = &self.statics;
        json!({
            "model": self.model,
            "modes": oscillatory.iter().map(|m| json!({
                "name": m.name,
                "frequency": m.frequency,
                "damping_ratio": m.damping_ratio,
                "damped_frequency": m.damped_frequency,
                "shape": shape_json(m),
            })).collect::<Vec<_>>(),
            "overdamped": overdamped.iter().map(|m| json!({
                "name": m.name,
                "frequency": m.frequency,
                "time_constant": 1.0 / (2.0 * std::f64::consts::PI * m.frequency),
                "shape": shape_json(m),
            })).collect::<Vec<_>>(),
            "static": {
                "corners": s.corners.iter().map(|c| json!({
                    "corner": c.corner,
                    "spring_sag": c.spring_sag,
                    "tyre_deflection": c.tyre_deflection,
                    "tyre_load": c.tyre_load,
                    "ride_frequency": c.ride_frequency,
                    "wheel_hop_frequency": c.wheel_hop_frequency,
                    "damping_ratio": c.damping_ratio,
                })).collect::<Vec<_>>(),
                "roll": s.roll.as_ref().map(|r| json!({
                    "stiffness": r.stiffness,
                    "front_share": r.front_share,
                    "gradient_per_metre": r.gradient_per_metre,
                })),
                "pitch_bounce_ratio": self.pitch_bounce_ratio,
            },
            "units": {
                "frequency": "Hz", "damped_frequency": "Hz", "time_constant": "s",
                "spring_sag": "m", "tyre_deflection": "m", "tyre_load": "N",
                "ride_frequency": "Hz", "wheel_hop_frequency": "Hz",
                "stiffness": "N m/rad", "gradient_per_metre": "deg/g per m of roll arm",
                "phase": "deg",
            },
        })
    }

    /// The text table of `ridehold modes`.
    pub fn text(&self) -> String {
        let mut out = format!(
            "{}: vibration modes (eigenvalues of the first-order system; shape = share of the kinetic energy)\n",
            self.model
        );
        out += &format!(
            "  {:<26} {:>9} {:>7} {:>9}   shape\n",
            "mode", "f_n [Hz]", "zeta", "f_d [Hz]"
        );
        for m in self.modes.iter().filter(|m| !m.overdamped) {
            out += &format!(
                "  {:<26} {:>9.3} {:>7.3} {:>9.3}   {}\n",
                m.name,
                m.frequency,
                m.damping_ratio,
                m.damped_frequency,
                shape_text(m)
            );
        }
        for m in self.modes.iter().filter(|m| m.overdamped) {
            out += &format!(
                "  {:<26} overdamped: time constant {} s   {}\n",
                m.name,
                short(1.0 / (2.0 * std::f64::consts::PI * m.frequency)),
                shape_text(m)
            );
        }
        out += &self.statics_text();
        out.pop();
        out
    }

    fn statics_text(&self) -> String {
        let mut out = format!(
            "static checks (g = {} m/s^2)\n  {:<8} {:>16} {:>20} {:>14} {:>10} {:>15} {:>6}\n",
            ridehold_vehicle::GRAVITY,
            "corner",
            "spring sag [mm]",
            "tyre deflection [mm]",
            "tyre load [N]",
            "ride [Hz]",
            "wheel hop [Hz]",
            "zeta"
        );
        for c in &self.statics.corners {
            out += &format!(
                "  {:<8} {:>16.1} {:>20.2} {:>14.1} {:>10.3} {:>15.2} {:>6.3}\n",
                c.corner,
                1e3 * c.spring_sag,
                1e3 * c.tyre_deflection,
                c.tyre_load,
                c.ride_frequency,
                c.wheel_hop_frequency,
                c.damping_ratio
            );
        }
        if let Some(r) = &self.statics.roll {
            let share = r
                .front_share
                .map(|f| format!(", front {:.1} %", 100.0 * f))
                .unwrap_or_default();
            out += &format!(
                "  roll stiffness {} N m/rad (wheels held{share}); roll gradient {:.3} deg/g per metre of roll arm\n",
                short(r.stiffness),
                r.gradient_per_metre
            );
        }
        if let Some(ratio) = self.pitch_bounce_ratio {
            out += &format!("  pitch/bounce frequency ratio {ratio:.3}\n");
        }
        out
    }
}

fn shape_json(m: &Mode) -> Value {
    let map: Map<String, Value> = m
        .shape
        .iter()
        .map(|e| {
            (
                e.coordinate.to_string(),
                json!({"amplitude": e.amplitude, "phase": e.phase, "energy": e.energy}),
            )
        })
        .collect();
    Value::Object(map)
}

/// The coordinates holding at least 5 % of the energy, largest first.
fn shape_text(m: &Mode) -> String {
    let mut entries: Vec<_> = m.shape.iter().filter(|e| e.energy >= 0.05).collect();
    entries.sort_by(|a, b| b.energy.total_cmp(&a.energy));
    entries
        .iter()
        .map(|e| format!("{} {:.0} %", e.coordinate, 100.0 * e.energy))
        .collect::<Vec<_>>()
        .join(", ")
}
