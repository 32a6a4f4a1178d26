//! `ridehold report`: one self-contained HTML document of a vehicle file, to send to a
//! colleague: the parameters, the modes and static checks, the response at the file's road with
//! every wheel, a speed table, the output PSDs, the road-holding and comfort optima, a Pareto
//! front and a speed sweep. Figures are inline SVG; nothing is loaded from outside, and the page
//! prints on A4. The numbers are the library's; this module lays them out.

use std::fmt::Write;

use ridehold_optim::studies::speed_sweep_kept;
use ridehold_optim::{optimise, pareto_front, DesignSummary, OptimError, Options};
use ridehold_response::{Index, Iso2631, ResponseError, RideResponse};
use ridehold_vehicle::VehicleModel;

use crate::modes_report::ModesReport;
use crate::report::{optim_message, weighted_response};
use crate::vehicle_file::Scenario;

/// The speeds of the report's speed table and sweep, as fractions of the file's speed.
const SPEED_FACTORS: [f64; 6] = [0.4, 0.6, 0.8, 1.0, 1.2, 1.6];
/// The points of the report's Pareto front.
const PARETO_POINTS: usize = 7;

/// Text with `&`, `<`, `>` and `"` escaped for HTML.
pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A number as the tables print it: 4 significant digits, scientific beyond the readable range.
fn num(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if !(1e-3..1e6).contains(&v.abs()) {
        format!("{v:.3e}")
    } else {
        let digits = (3 - v.abs().log10().floor() as i32).max(0) as usize;
        format!("{v:.digits$}")
    }
}

/// An HTML table of `header` and `rows`.
fn table(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut out = String::from("<table><thead><tr>");
    for h in header {
        let _ = write!(out, "<th>{}</th>", escape(h));
    }
    out += "</tr></thead><tbody>";
    for row in rows {
        out += "<tr>";
        for cell in row {
            // numbers right, words left
            let number = cell.starts_with(|c: char| c.is_ascii_digit() || c == '-');
            let class = if number { "" } else { " class=\"t\"" };
            let _ = write!(out, "<td{class}>{}</td>", escape(cell));
        }
        out += "</tr>";
    }
    out + "</tbody></table>\n"
}

/// The whole report of `s` read from `source` (its name, as shown).
///
/// # Errors
/// The response's or the optimiser's errors at the file's road, as one line.
pub fn html_report(s: &Scenario, source: &str) -> Result<String, String> {
    let v = &s.vehicle;
    let ex = s.excitation()?;
    let (r, iso) = weighted_response(v, &ex).map_err(|e| e.to_string())?;
    let mut body = format!(
        "<h1>{} — ridehold report</h1>\n<p class=\"lead\">{} on {} at {} m/s, {} inputs.</p>\n",
        escape(v.model_name()),
        escape(source),
        escape(&s.road_description()),
        num(s.speed),
        crate::report::correlation_name(s.correlation)
    );
    body += &section("Response at the file's road", &response_html(s, &r, &iso));
    body += &section("Vibration modes and static checks", &modes_html(v)?);
    body += &section("Over speed, the file's design", &speed_table(s)?);
    body += &section("Output spectra", &spectra_html(s)?);
    body += &section("Optima", &optima_html(s)?);
    body += &section("Comfort against road holding", &pareto_html(s, &r)?);
    body += &section("Road-holding optimum over speed", &sweep_html(s)?);
    body += &section("Parameters", &parameters_html(v)?);
    Ok(document(v.model_name(), &body))
}

fn document(model: &str, body: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>{} — ridehold report</title><style>{STYLE}</style></head>\n<body>\n{body}\
         <footer>ridehold {} — every value computed by the library; \
         <code>ridehold eval --verify</code> checks them against the spectral integral.</footer>\n\
         </body></html>\n",
        escape(model),
        env!("CARGO_PKG_VERSION")
    )
}

const STYLE: &str = "body{font-family:sans-serif;max-width:60rem;margin:2rem auto;padding:0 1rem;\
color:#222;line-height:1.4}h1{font-size:1.6rem}h2{font-size:1.2rem;border-bottom:1px solid #ccc;\
margin-top:2rem}table{border-collapse:collapse;margin:0.5rem 0 1rem}th,td{padding:0.2rem 0.6rem;\
border-bottom:1px solid #e5e5e5;text-align:right}th:first-child,td:first-child,td.t{text-align:left}\
.lead{color:#555}figure{margin:0}svg{max-width:100%;height:auto}footer{margin-top:3rem;color:#777;\
font-size:0.85rem}@media print{body{max-width:none;margin:0}section{break-inside:avoid}\
@page{size:A4;margin:15mm}}";

fn section(title: &str, html: &str) -> String {
    format!("<section><h2>{}</h2>\n{html}</section>\n", escape(title))
}

fn response_html(s: &Scenario, r: &RideResponse, iso: &Result<Iso2631, ResponseError>) -> String {
    let mut rows = vec![
        vec!["J1, comfort [m/s^2]".into(), num(r.j1)],
        vec![
            "vertical at the head [m/s^2]".into(),
            num(r.vertical_acceleration_rms),
        ],
        vec![
            "angular at the head [m/s^2]".into(),
            num(r.angular_acceleration_rms),
        ],
        vec!["J2, road holding [N]".into(), num(r.j2)],
    ];
    match iso {
        Ok(i) => rows.push(vec![
            "ISO 2631-1 weighted total [m/s^2]".into(),
            format!("{} ({})", num(i.total), i.comfort),
        ]),
        Err(e) => rows.push(vec!["ISO 2631-1".into(), format!("not certified: {e}")]),
    }
    let mut out = table(&["quantity", "RMS"], &rows);
    let wheels: Vec<Vec<String>> = r
        .wheels
        .iter()
        .zip(s.vehicle.static_wheel_loads())
        .map(|(w, load)| {
            vec![
                w.wheel.clone(),
                num(1e3 * w.suspension_deflection_rms),
                num(w.tyre_load_rms),
                num(load),
                num(w.tyre_load_rms / load),
                format!("{:.2e}", w.lift_off_probability(load)),
            ]
        })
        .collect();
    out += &table(
        &[
            "wheel",
            "travel RMS [mm]",
            "tyre load RMS [N]",
            "static load [N]",
            "ratio",
            "lift-off",
        ],
        &wheels,
    );
    out
}

fn modes_html(v: &ridehold_vehicle::Vehicle) -> Result<String, String> {
    let m = ModesReport::new(v).map_err(|e| e.to_string())?;
    let rows: Vec<Vec<String>> = m
        .modes
        .iter()
        .map(|mode| {
            vec![
                mode.name.clone(),
                num(mode.frequency),
                if mode.overdamped {
                    "overdamped".into()
                } else {
                    num(mode.damping_ratio)
                },
            ]
        })
        .collect();
    let mut out = table(&["mode", "natural frequency [Hz]", "damping ratio"], &rows);
    let corners: Vec<Vec<String>> = m
        .statics
        .corners
        .iter()
        .map(|c| {
            vec![
                c.corner.clone(),
                num(1e3 * c.spring_sag),
                num(c.tyre_load),
                num(c.ride_frequency),
                num(c.wheel_hop_frequency),
                num(c.damping_ratio),
            ]
        })
        .collect();
    out += &table(
        &[
            "corner",
            "spring sag [mm]",
            "tyre load [N]",
            "ride [Hz]",
            "wheel hop [Hz]",
            "damping ratio",
        ],
        &corners,
    );
    if let Some(r) = &m.statics.roll {
        let share = r
            .front_share
            .map(|f| format!(", {:.1} % front", 100.0 * f))
            .unwrap_or_default();
        let _ = writeln!(
            out,
            "<p>Roll stiffness {} N m/rad (wheels held{share}); roll gradient {} deg/g per metre of roll arm.</p>",
            num(r.stiffness),
            num(r.gradient_per_metre)
        );
    }
    if let Some(ratio) = m.pitch_bounce_ratio {
        let _ = writeln!(out, "<p>Pitch/bounce frequency ratio {}.</p>", num(ratio));
    }
    Ok(out)
}

fn speed_table(s: &Scenario) -> Result<String, String> {
    let mut rows = Vec::new();
    for f in SPEED_FACTORS {
        let speed = f * s.speed;
        let ex = s.excitation_at(speed)?;
        let (r, iso) = weighted_response(&s.vehicle, &ex).map_err(|e| e.to_string())?;
        rows.push(vec![
            num(speed),
            num(r.j1),
            iso.map(|i| num(i.total))
                .unwrap_or_else(|_| "refused".into()),
            num(r.j2),
        ]);
    }
    Ok(table(
        &["speed [m/s]", "J1 [m/s^2]", "ISO 2631-1 [m/s^2]", "J2 [N]"],
        &rows,
    ))
}

fn spectra_html(s: &Scenario) -> Result<String, String> {
    let ex = s.excitation()?;
    let frequencies =
        ridehold_response::log_frequencies(0.1, 100.0, 400).map_err(|e| e.to_string())?;
    let spectra = ridehold_response::output_spectra(&s.vehicle, &ex, &frequencies)
        .map_err(|e| e.to_string())?;
    let figure =
        crate::spectrum_report::spectrum_figure(s.vehicle.model_name(), &frequencies, &spectra)
            .map_err(|e| e.to_string())?;
    Ok(format!(
        "<figure>{}</figure>\n<p>The head accelerations' PSDs, unweighted (solid) and ISO 2631-1 \
         weighted (dashed). <code>ridehold spectrum</code> gives every output's curve.</p>\n",
        strip_prolog(&figure.svg)
    ))
}

/// An SVG document as an element to inline: without its XML declaration.
fn strip_prolog(svg: &str) -> &str {
    match svg.find("<svg") {
        Some(i) => &svg[i..],
        None => svg,
    }
}

fn summary_cells(d: &DesignSummary) -> String {
    d.wheels
        .iter()
        .map(|w| {
            format!(
                "{}: {} mm, {}",
                w.wheel,
                num(1e3 * w.suspension_deflection_rms),
                num(w.tyre_load_ratio)
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

fn optima_html(s: &Scenario) -> Result<String, String> {
    let ex = s.excitation()?;
    let mut rows = Vec::new();
    for (label, index) in [
        ("road holding (J2)", Index::RoadHolding),
        ("comfort (J1)", Index::Comfort),
        ("comfort (ISO 2631-1)", Index::ComfortIso2631),
    ] {
        let o = optimise(&s.vehicle, &ex, &Options::new(index)).map_err(optim_message)?;
        let parameters = o
            .parameters
            .iter()
            .map(|(n, v)| format!("{n} = {}", num(*v)))
            .collect::<Vec<_>>()
            .join(", ");
        rows.push(vec![
            label.to_string(),
            parameters,
            num(o.design.j1),
            num(o.design.j2),
            summary_cells(&o.design),
            if o.degenerate.is_some() {
                "degenerate (a rate ran to 0)".into()
            } else if o.converged {
                "converged".into()
            } else {
                "not converged".into()
            },
        ]);
    }
    Ok(table(
        &[
            "optimum of",
            "parameters [SI]",
            "J1 [m/s^2]",
            "J2 [N]",
            "per wheel: travel RMS, tyre-load ratio",
            "status",
        ],
        &rows,
    ))
}

/// The front, with the file's design `own` (its response at the file's road) marked.
fn pareto_html(s: &Scenario, own: &RideResponse) -> Result<String, String> {
    let ex = s.excitation()?;
    let front = pareto_front(
        &s.vehicle,
        &ex,
        &Options::new(Index::Comfort),
        PARETO_POINTS,
    )
    .map_err(optim_message)?;
    let line = ridehold_plot::Line {
        label: "Pareto front".into(),
        points: front.iter().map(|p| (p.j1, p.j2)).collect(),
        dashed: false,
    };
    let markers = vec![("the file's design".to_string(), (own.j1, own.j2))];
    ridehold_plot::register_fonts().map_err(|e| e.to_string())?;
    let figure = ridehold_plot::chart(
        "J1 against J2",
        "J1 [m/s^2]",
        "J2 [N]",
        &[line],
        &markers,
        false,
        false,
    )
    .map_err(|e| e.to_string())?;
    let rows: Vec<Vec<String>> = front
        .iter()
        .map(|p| {
            vec![
                num(p.weight),
                num(p.j1),
                num(p.j2),
                summary_cells(&p.design),
            ]
        })
        .collect();
    Ok(format!(
        "<figure>{}</figure>\n{}",
        strip_prolog(&figure.svg),
        table(
            &[
                "comfort weight w",
                "J1 [m/s^2]",
                "J2 [N]",
                "per wheel: travel RMS, tyre-load ratio"
            ],
            &rows
        )
    ))
}

fn sweep_html(s: &Scenario) -> Result<String, String> {
    let ex = s.excitation()?;
    let speeds: Vec<f64> = SPEED_FACTORS.iter().map(|f| f * s.speed).collect();
    let mut rows = Vec::new();
    speed_sweep_kept(
        &s.vehicle,
        &ex,
        &Options::new(Index::RoadHolding),
        &speeds,
        |p| {
            let status = p.status();
            rows.push(match p.result {
                Ok(o) => vec![
                    num(p.speed),
                    o.parameters
                        .iter()
                        .map(|(n, v)| format!("{n} = {}", num(*v)))
                        .collect::<Vec<_>>()
                        .join(", "),
                    num(o.j),
                    status.into(),
                ],
                Err(e) => vec![num(p.speed), optim_message(e), String::new(), status.into()],
            });
            Ok::<(), OptimError>(())
        },
    )
    .map_err(optim_message)?;
    Ok(table(
        &["speed [m/s]", "optimum [SI]", "J2 [N]", "status"],
        &rows,
    ))
}

fn parameters_html(v: &ridehold_vehicle::Vehicle) -> Result<String, String> {
    let rows = v
        .parameter_names()
        .iter()
        .map(|n| {
            let value = v.parameter(n).map_err(|e| e.to_string())?;
            Ok(vec![
                n.to_string(),
                num(value),
                ridehold_vehicle::parameter_unit(n).to_string(),
                if v.design_parameters().contains(n) {
                    "design".into()
                } else {
                    String::new()
                },
            ])
        })
        .collect::<Result<Vec<_>, String>>()?;
    Ok(table(&["parameter", "value", "unit", ""], &rows))
}
