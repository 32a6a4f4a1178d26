//! The thesis's figures as SVG, drawn with plotters from library results. Text uses the embedded
//! DejaVu Sans (via ab_glyph), so the files are identical on every machine.

use anyhow::{anyhow, Result};
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use ridehold_response::{
    evaluate, output_psd, simulate, Correlation, RoadExcitation, SimulationOptions, StateSpace,
};
use ridehold_road::{synthesize, welch_psd, Iso8608Class, Road};
use ridehold_vehicle::closed_form::{quarter_car as qc, roll_half_car as rc};
use ridehold_vehicle::{
    thesis, QuarterCarParameters, RollHalfCar, RollHalfCarParameters, Vehicle, VehicleModel,
};

use crate::vehicles::{class_b, table_5_1_qcm_comfort_damping, table_5_1_road_holding, Shared};
use crate::Artifact;

const FONT: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");
pub(crate) const SIZE: (u32, u32) = (800, 520);
const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(80, 80, 80),
];

pub(crate) fn err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("plotting: {e:?}")
}

/// One line of a figure: label, points, dashed.
pub(crate) struct Line {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub dashed: bool,
}

/// A line chart with labelled axes, optional log axes and a legend.
pub(crate) fn chart(
    title: &str,
    x_label: &str,
    y_label: &str,
    lines: &[Line],
    markers: &[(String, (f64, f64))],
    log_x: bool,
    log_y: bool,
) -> Result<String> {
    let all: Vec<(f64, f64)> = lines
        .iter()
        .flat_map(|l| l.points.iter().copied())
        .chain(markers.iter().map(|m| m.1))
        .collect();
    let (mut x0, mut x1) = all
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
    let (mut y0, mut y1) = all
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
    if !log_y {
        let pad = 0.05 * (y1 - y0).max(1e-12);
        y0 -= pad;
        y1 += pad;
    }
    if !log_x && x1 <= x0 {
        x1 = x0 + 1.0;
    }
    if log_x {
        x0 = x0.max(1e-300);
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        macro_rules! draw {
            ($xr:expr, $yr:expr) => {{
                let mut c = ChartBuilder::on(&root)
                    .caption(title, ("sans-serif", 20))
                    .margin(12)
                    .x_label_area_size(45)
                    .y_label_area_size(70)
                    .build_cartesian_2d($xr, $yr)
                    .map_err(err)?;
                let y_fmt = |v: &f64| tick_label(*v, log_y);
                let x_fmt = |v: &f64| tick_label(*v, log_x);
                c.configure_mesh()
                    .y_label_formatter(&y_fmt)
                    .x_label_formatter(&x_fmt)
                    .x_desc(x_label)
                    .y_desc(y_label)
                    .label_style(("sans-serif", 13))
                    .axis_desc_style(("sans-serif", 15))
                    .draw()
                    .map_err(err)?;
                for (i, l) in lines.iter().enumerate() {
                    let colour = COLOURS[i % COLOURS.len()];
                    let style = ShapeStyle::from(&colour).stroke_width(2);
                    if l.dashed {
                        c.draw_series(DashedLineSeries::new(l.points.iter().copied(), 8, 5, style))
                            .map_err(err)?
                            .label(l.label.as_str())
                            .legend(move |(x, y)| {
                                PathElement::new(vec![(x, y), (x + 20, y)], colour)
                            });
                    } else {
                        c.draw_series(LineSeries::new(l.points.iter().copied(), style))
                            .map_err(err)?
                            .label(l.label.as_str())
                            .legend(move |(x, y)| {
                                PathElement::new(vec![(x, y), (x + 20, y)], colour)
                            });
                    }
                }
                for (label, p) in markers {
                    let marker = EmptyElement::at(*p)
                        + Circle::new((0, 0), 5, BLACK.filled())
                        + Text::new(label.clone(), (9, -14), ("sans-serif", 12));
                    c.draw_series(std::iter::once(marker)).map_err(err)?;
                }
                if lines.iter().any(|l| !l.label.is_empty()) {
                    c.configure_series_labels()
                        .background_style(WHITE.mix(0.85))
                        .border_style(BLACK)
                        .label_font(("sans-serif", 13))
                        .draw()
                        .map_err(err)?;
                }
            }};
        }
        match (log_x, log_y) {
            (true, true) => draw!((x0..x1).log_scale(), (y0..y1).log_scale()),
            (true, false) => draw!((x0..x1).log_scale(), y0..y1),
            (false, true) => draw!(x0..x1, (y0..y1).log_scale()),
            (false, false) => draw!(x0..x1, y0..y1),
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Tick labels: powers of ten as `1e-5` on log axes, up to four significant digits otherwise.
fn tick_label(v: f64, log: bool) -> String {
    if log {
        let e = v.log10().round();
        if (v / 10f64.powf(e) - 1.0).abs() < 1e-6 {
            return format!("1e{e}");
        }
        return format!("{v:.1e}");
    }
    let t = format!("{v:.4}");
    let t = t.trim_end_matches('0').trim_end_matches('.').to_string();
    if t == "-0" {
        "0".into()
    } else {
        t
    }
}

fn svg(name: &str, contents: String) -> Artifact {
    Artifact {
        name: name.to_string(),
        contents,
    }
}

fn log_grid(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a * (b / a).powf(i as f64 / (n - 1) as f64))
        .collect()
}

/// Registers the embedded font as plotters' "sans-serif" (idempotent).
pub(crate) fn register_fonts() -> Result<()> {
    register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| anyhow!("the embedded font is invalid"))
}

/// Every figure, in a fixed order, with a progress line for each.
pub fn all(shared: &Shared) -> Result<Vec<Artifact>> {
    register_fonts()?;
    let mut out = Vec::new();
    let mut push = |a: Artifact| {
        println!("  figure {}", a.name);
        out.push(a);
    };

    // Fig. 2.1: a class B profile, 100 m.
    let road_b = Road::from_class(Iso8608Class::B);
    let p = synthesize(&road_b, 100.0, 0.05, (0.011, 2.83), 1)?;
    let pts: Vec<(f64, f64)> = p
        .heights
        .iter()
        .enumerate()
        .take(2001)
        .map(|(j, h)| (j as f64 * p.dx, 1e3 * h))
        .collect();
    push(svg(
        "fig-2-1.svg",
        chart(
            "Fig. 2.1: ISO 8608 class B road profile (seed 1)",
            "distance x [m]",
            "height r [mm]",
            &[Line {
                label: String::new(),
                points: pts,
                dashed: false,
            }],
            &[],
            false,
            false,
        )?,
    ));

    // Fig. 2.2 and 2.3: class PSDs of displacement and of its slope.
    let ns = log_grid(0.01, 10.0, 60);
    let disp: Vec<Line> = Iso8608Class::ALL
        .iter()
        .map(|&c| {
            let r = Road::from_class(c);
            Line {
                label: format!("class {c}"),
                points: ns.iter().map(|&n| (n, r.displacement_psd(n))).collect(),
                dashed: false,
            }
        })
        .collect();
    push(svg(
        "fig-2-2.svg",
        chart(
            "Fig. 2.2: ISO 8608 displacement PSD by class (geometric means)",
            "spatial frequency n [cycle/m]",
            "G_d(n) [m^3]",
            &disp,
            &[],
            true,
            true,
        )?,
    ));
    let slope: Vec<Line> = Iso8608Class::ALL
        .iter()
        .map(|&c| {
            let r = Road::from_class(c);
            Line {
                label: format!("class {c}"),
                points: ns
                    .iter()
                    .map(|&n| {
                        (
                            n,
                            (2.0 * std::f64::consts::PI * n).powi(2) * r.displacement_psd(n),
                        )
                    })
                    .collect(),
                dashed: false,
            }
        })
        .collect();
    push(svg(
        "fig-2-3.svg",
        chart(
            "Fig. 2.3: PSD of the road slope (flat: white road velocity)",
            "spatial frequency n [cycle/m]",
            "(2 pi n)^2 G_d(n) [m]",
            &slope,
            &[],
            true,
            true,
        )?,
    ));

    // Issue 4: the estimated PSD of a long synthesised class B profile on the class lines.
    let long = synthesize(&road_b, 50_000.0, 0.05, (0.011, 10.0), 2)?;
    let est: Vec<(f64, f64)> = welch_psd(&long.heights, long.dx, 8192)
        .into_iter()
        .filter(|(n, _)| *n >= 0.011 && *n <= 10.0)
        .collect();
    let class_line = |gd: f64| -> Vec<(f64, f64)> {
        ns.iter()
            .filter(|&&n| n >= 0.011)
            .map(|&n| (n, gd * (n / 0.1).powi(-2)))
            .collect()
    };
    push(svg(
        "fig-2-1-psd.svg",
        chart(
            "Welch estimate of a synthesised class B profile (50 km) on the class lines",
            "spatial frequency n [cycle/m]",
            "G_d(n) [m^3]",
            &[
                Line {
                    label: "estimate (Hann, 8192 samples, 50 % overlap)".into(),
                    points: est,
                    dashed: false,
                },
                Line {
                    label: "class B, G_d(n0) = 64e-6 m^3".into(),
                    points: class_line(64e-6),
                    dashed: false,
                },
                Line {
                    label: "class bounds A/B and B/C".into(),
                    points: class_line(32e-6),
                    dashed: true,
                },
                Line {
                    label: String::new(),
                    points: class_line(128e-6),
                    dashed: true,
                },
            ],
            &[],
            true,
            true,
        )?,
    ));

    // Figs. 4.4 and 4.7: the Table 4.1 vehicle against the bar stiffness.
    let base = *thesis::table_4_1(10e3, 1000.0, 0.0)?.parameters();
    let ex_c = RoadExcitation::new(
        Road::from_class(Iso8608Class::C),
        25.0,
        Correlation::Uncorrelated,
    )?;
    let q = ex_c.intensity();
    let j1_min = rc::comfort_index(
        &RollHalfCarParameters {
            damping: rc::comfort_optimal_damping(&base),
            ..base
        },
        q,
    );
    let c_qcm1 = qc::comfort_optimal_damping(300.0, 40.0, 110e3, 10e3);
    let krs: Vec<f64> = (0..=60).map(|i| 250.0 * i as f64).collect();
    let hcm: Vec<(f64, f64)> = krs
        .iter()
        .map(|&kr| {
            let p = RollHalfCarParameters {
                anti_roll_bar_stiffness: kr,
                ..base
            };
            (
                kr / 1e3,
                rc::comfort_index(
                    &RollHalfCarParameters {
                        damping: rc::comfort_optimal_damping(&p),
                        ..p
                    },
                    q,
                ) / j1_min,
            )
        })
        .collect();
    let qcm: Vec<(f64, f64)> = krs
        .iter()
        .map(|&kr| {
            (
                kr / 1e3,
                rc::comfort_index(
                    &RollHalfCarParameters {
                        anti_roll_bar_stiffness: kr,
                        damping: c_qcm1,
                        ..base
                    },
                    q,
                ) / j1_min,
            )
        })
        .collect();
    push(svg(
        "fig-4-4.svg",
        chart(
            "Fig. 4.4: comfort against the anti-roll bar (k_s = 10 kN/m)",
            "anti-roll bar stiffness k_r [kN/m]",
            "J1 / J1,min",
            &[
                Line {
                    label: "optimal damping of this model, Eq. (4.28)".into(),
                    points: hcm,
                    dashed: false,
                },
                Line {
                    label: "QCM damping, Eq. (3.30)".into(),
                    points: qcm,
                    dashed: true,
                },
            ],
            &[],
            false,
            false,
        )?,
    ));
    let kcrit = rc::critical_anti_roll_bar_stiffness(&base);
    let (k_q, c_q) = (
        qc::road_holding_optimal_stiffness(300.0, 40.0, 110e3),
        qc::road_holding_optimal_damping(300.0, 40.0, 110e3),
    );
    let j2_min = {
        let (k, c) = (
            rc::road_holding_optimal_stiffness(&base),
            rc::road_holding_optimal_damping(&base),
        );
        rc::road_holding_index(
            &RollHalfCarParameters {
                spring_stiffness: k,
                damping: c,
                ..base
            },
            q,
        )
    };
    let krs2: Vec<f64> = krs.iter().copied().filter(|&k| k < 0.98 * kcrit).collect();
    let hcm2: Vec<(f64, f64)> = krs2
        .iter()
        .map(|&kr| {
            let p = RollHalfCarParameters {
                anti_roll_bar_stiffness: kr,
                ..base
            };
            let (k, c) = (
                rc::road_holding_optimal_stiffness(&p),
                rc::road_holding_optimal_damping(&p),
            );
            (
                kr / 1e3,
                rc::road_holding_index(
                    &RollHalfCarParameters {
                        spring_stiffness: k,
                        damping: c,
                        ..p
                    },
                    q,
                ) / j2_min,
            )
        })
        .collect();
    let qcm2: Vec<(f64, f64)> = krs2
        .iter()
        .map(|&kr| {
            (
                kr / 1e3,
                rc::road_holding_index(
                    &RollHalfCarParameters {
                        anti_roll_bar_stiffness: kr,
                        spring_stiffness: k_q,
                        damping: c_q,
                        ..base
                    },
                    q,
                ) / j2_min,
            )
        })
        .collect();
    push(svg(
        "fig-4-7.svg",
        chart(
            &format!(
                "Fig. 4.7: road holding against the bar (k_r,crit = {:.0} N/m)",
                kcrit
            ),
            "anti-roll bar stiffness k_r [kN/m]",
            "J2 / J2,min(k_r = 0)",
            &[
                Line {
                    label: "optimal k_s, c_s of this model, Eqs. (4.31), (4.32)".into(),
                    points: hcm2,
                    dashed: false,
                },
                Line {
                    label: "QCM k_s, c_s, Eqs. (3.34), (3.35)".into(),
                    points: qcm2,
                    dashed: true,
                },
            ],
            &[],
            false,
            false,
        )?,
    ));

    // Figs. 4.3, 4.5, 4.6: the Table 4.1 car against one rate, without and with the bar; dots at
    // this model's optimum, labelled "QCM" markers at the QCM value.
    {
        let ex = ex_c;
        let j = |p: RollHalfCarParameters| -> Result<(f64, f64)> {
            let r = evaluate(&RollHalfCar::new(p)?, &ex)?;
            Ok((r.j1, r.j2))
        };
        let cs_grid: Vec<f64> = (0..=80).map(|i| 200.0 + 25.0 * i as f64).collect();
        let mut lines43 = Vec::new();
        let mut marks43 = Vec::new();
        let mut lines46 = Vec::new();
        let mut marks46 = Vec::new();
        let mut lines45 = Vec::new();
        let mut marks45 = Vec::new();
        let ks_grid: Vec<f64> = (0..=80).map(|i| 500.0 + 250.0 * i as f64).collect();
        for (kr, tag) in [(0.0, "without bar"), (7500.0, "with k_r = 7.5 kN/m")] {
            let p = RollHalfCarParameters {
                anti_roll_bar_stiffness: kr,
                ..base
            };
            // Fig. 4.3: J1 against c_s at k_s = 10 kN/m
            let c1 = rc::comfort_optimal_damping(&p);
            let j1min = j(RollHalfCarParameters { damping: c1, ..p })?.0;
            let mut pts = Vec::new();
            for &c in &cs_grid {
                pts.push((c, j(RollHalfCarParameters { damping: c, ..p })?.0 / j1min));
            }
            lines43.push(Line {
                label: tag.into(),
                points: pts,
                dashed: kr > 0.0,
            });
            marks43.push(("HCM".to_string(), (c1, 1.0)));
            marks43.push((
                "QCM".to_string(),
                (
                    c_qcm1,
                    j(RollHalfCarParameters {
                        damping: c_qcm1,
                        ..p
                    })?
                    .0 / j1min,
                ),
            ));
            // Figs. 4.5, 4.6: J2 against k_s (at the HCM damping) and against c_s (at the HCM spring)
            let (k2, c2) = (
                rc::road_holding_optimal_stiffness(&p),
                rc::road_holding_optimal_damping(&p),
            );
            let j2min = j(RollHalfCarParameters {
                spring_stiffness: k2,
                damping: c2,
                ..p
            })?
            .1;
            let mut pk = Vec::new();
            for &k in &ks_grid {
                pk.push((
                    k / 1e3,
                    j(RollHalfCarParameters {
                        spring_stiffness: k,
                        damping: c2,
                        ..p
                    })?
                    .1 / j2_min,
                ));
            }
            lines45.push(Line {
                label: tag.into(),
                points: pk,
                dashed: kr > 0.0,
            });
            marks45.push(("HCM".to_string(), (k2 / 1e3, j2min / j2_min)));
            marks45.push((
                "QCM".to_string(),
                (
                    k_q / 1e3,
                    j(RollHalfCarParameters {
                        spring_stiffness: k_q,
                        damping: c2,
                        ..p
                    })?
                    .1 / j2_min,
                ),
            ));
            let mut pc = Vec::new();
            for &c in cs_grid.iter().filter(|&&c| c >= 800.0) {
                pc.push((
                    c,
                    j(RollHalfCarParameters {
                        spring_stiffness: k2,
                        damping: c,
                        ..p
                    })?
                    .1 / j2_min,
                ));
            }
            lines46.push(Line {
                label: tag.into(),
                points: pc,
                dashed: kr > 0.0,
            });
            marks46.push(("HCM".to_string(), (c2, j2min / j2_min)));
            marks46.push((
                "QCM".to_string(),
                (
                    c_q,
                    j(RollHalfCarParameters {
                        spring_stiffness: k2,
                        damping: c_q,
                        ..p
                    })?
                    .1 / j2_min,
                ),
            ));
        }
        push(svg(
            "fig-4-3.svg",
            chart(
                "Fig. 4.3: comfort against damping, Table 4.1, k_s = 10 kN/m",
                "damping c_s [N s/m]",
                "J1 / J1,min",
                &lines43,
                &marks43,
                false,
                false,
            )?,
        ));
        push(svg(
            "fig-4-5.svg",
            chart(
                "Fig. 4.5: road holding against stiffness (at this model's optimal damping)",
                "spring stiffness k_s [kN/m]",
                "J2 / J2,min(k_r = 0)",
                &lines45,
                &marks45,
                false,
                false,
            )?,
        ));
        push(svg(
            "fig-4-6.svg",
            chart(
                "Fig. 4.6: road holding against damping (at this model's optimal spring)",
                "damping c_s [N s/m]",
                "J2 / J2,min(k_r = 0)",
                &lines46,
                &marks46,
                false,
                false,
            )?,
        ));
    }

    // Figs. 3.4 and 3.6: the QCM of section 3.5.
    {
        let (ms, mu, kt) = (250.0, 35.0, 150e3);
        let ks: Vec<f64> = (1..=60).map(|i| 1000.0 * i as f64).collect();
        let opt: Vec<(f64, f64)> = ks
            .iter()
            .map(|&k| (k / 1e3, qc::comfort_optimal_damping(ms, mu, kt, k)))
            .collect();
        push(svg(
            "fig-3-4.svg",
            chart(
                "Fig. 3.4: comfort-optimal damping against stiffness, Eq. (3.30)",
                "spring stiffness k_s [kN/m]",
                "c*_s,J1 [N s/m]",
                &[Line {
                    label: String::new(),
                    points: opt,
                    dashed: false,
                }],
                &[],
                false,
                false,
            )?,
        ));
        let q = ex_c.intensity();
        let (k2, c2) = (
            qc::road_holding_optimal_stiffness(ms, mu, kt),
            qc::road_holding_optimal_damping(ms, mu, kt),
        );
        let p = |k: f64, c: f64| QuarterCarParameters {
            sprung_mass: ms,
            unsprung_mass: mu,
            tyre_stiffness: kt,
            spring_stiffness: k,
            damping: c,
        };
        let j2min = qc::road_holding_index(&p(k2, c2), q);
        // J1 normalised by its optimum at the road-holding spring (J1's global minimum is 0, Eq. 3.29)
        let j1ref = qc::comfort_index(&p(k2, qc::comfort_optimal_damping(ms, mu, kt, k2)), q);
        let mut lines = Vec::new();
        for (k, tag) in [
            (0.5 * k2, "k_s = 0.5 k*_J2"),
            (k2, "k_s = k*_J2"),
            (2.0 * k2, "k_s = 2 k*_J2"),
        ] {
            let pts: Vec<(f64, f64)> = log_grid(150.0, 8000.0, 120)
                .into_iter()
                .map(|c| {
                    (
                        qc::comfort_index(&p(k, c), q) / j1ref,
                        qc::road_holding_index(&p(k, c), q) / j2min,
                    )
                })
                .collect();
            lines.push(Line {
                label: format!("{tag}, c_s from 150 to 8000 N s/m"),
                points: pts,
                dashed: true,
            });
        }
        // the front over (k, c): minimise J2 for each J1 level via the optimal damping envelope
        let mut front = Vec::new();
        for k in log_grid(1000.0, 2.0 * k2, 80) {
            // for a given k, the Pareto-optimal c lies between c*_J1(k) and c*_J2
            for c in log_grid(
                qc::comfort_optimal_damping(ms, mu, kt, k).min(c2),
                qc::comfort_optimal_damping(ms, mu, kt, k).max(c2),
                40,
            ) {
                front.push((
                    qc::comfort_index(&p(k, c), q) / j1ref,
                    qc::road_holding_index(&p(k, c), q) / j2min,
                ));
            }
        }
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut envelope: Vec<(f64, f64)> = Vec::new();
        let mut best = f64::INFINITY;
        for (x, y) in front.into_iter().rev() {
            if y < best {
                best = y;
                envelope.push((x, y));
            }
        }
        envelope.reverse();
        lines.insert(
            0,
            Line {
                label: "Pareto front (non-dominated designs)".into(),
                points: envelope,
                dashed: false,
            },
        );
        push(svg(
            "fig-3-6.svg",
            chart(
                "Fig. 3.6: comfort / road-holding front of the section 3.5 QCM",
                "J1 / J1*(k*_J2)",
                "J2 / J2,min",
                &lines,
                &[("(1, 1)".to_string(), (1.0, 1.0))],
                false,
                false,
            )?,
        ));
    }

    // Figs. 5.8 and 5.10: optima of the symmetric car against speed, delayed input.
    let sweep = &shared.comfort_sweep;
    let c_ref = table_5_1_qcm_comfort_damping();
    let series = |k: usize| -> Vec<(f64, f64)> {
        sweep
            .iter()
            .map(|p| (p.speed, p.optimum.parameters[k].1 / c_ref))
            .collect()
    };
    push(svg(
        "fig-5-8.svg",
        chart(
            "Fig. 5.8: comfort-optimal damping against speed (Table 5.1, delayed)",
            "speed V [m/s]",
            "c* / c*_QCM",
            &[
                Line {
                    label: "front c_f".into(),
                    points: series(0),
                    dashed: false,
                },
                Line {
                    label: "rear c_r".into(),
                    points: series(1),
                    dashed: true,
                },
            ],
            &[],
            false,
            false,
        )?,
    ));
    let sym_rh = table_5_1_road_holding()?;
    let axle_rh = sym_rh.parameters().front;
    let sweep2 = &shared.road_holding_sweep;
    let (kq, cq) = (axle_rh.spring_stiffness, axle_rh.damping);
    let s2 = |k: usize, r: f64| -> Vec<(f64, f64)> {
        sweep2
            .iter()
            .map(|p| (p.speed, p.optimum.parameters[k].1 / r))
            .collect()
    };
    push(svg(
        "fig-5-10.svg",
        chart(
            "Fig. 5.10: road-holding optima against speed (Table 5.1, delayed)",
            "speed V [m/s]",
            "optimum / QCM optimum",
            &[
                Line {
                    label: "front k_f".into(),
                    points: s2(0, kq),
                    dashed: false,
                },
                Line {
                    label: "rear k_r".into(),
                    points: s2(2, kq),
                    dashed: false,
                },
                Line {
                    label: "front c_f".into(),
                    points: s2(1, cq),
                    dashed: true,
                },
                Line {
                    label: "rear c_r".into(),
                    points: s2(3, cq),
                    dashed: true,
                },
            ],
            &[],
            false,
            false,
        )?,
    ));

    // Issue 4: every model, simulated against covariance, over speed.
    let qcm_car = thesis::section_3_5(16e3, 1200.0)?;
    let roll_car = RollHalfCar::new(RollHalfCarParameters {
        damping: 770.0,
        anti_roll_bar_stiffness: 7500.0,
        ..base
    })?;
    let models: Vec<(&str, Vehicle, Correlation)> = vec![
        ("QCM", qcm_car.into(), Correlation::Uncorrelated),
        ("roll half car", roll_car.into(), Correlation::Uncorrelated),
        (
            "pitch half car (delayed)",
            sym_rh.into(),
            Correlation::Delayed,
        ),
    ];
    let mut dev = Vec::new();
    for (mi, (name, car, corr)) in models.iter().enumerate() {
        let mut d1 = Vec::new();
        let mut d2 = Vec::new();
        for (i, v) in [5.0, 10.0, 20.0, 30.0, 45.0, 60.0].into_iter().enumerate() {
            let ex = RoadExcitation::new(Road::from_class(Iso8608Class::C), v, *corr)?;
            let s = simulate(
                car,
                &ex,
                &SimulationOptions {
                    duration: 300.0,
                    seed: 200 + 10 * mi as u64 + i as u64,
                    ..Default::default()
                },
            )?;
            d1.push((v, 100.0 * (s.simulated.j1 / s.covariance.j1 - 1.0)));
            d2.push((v, 100.0 * (s.simulated.j2 / s.covariance.j2 - 1.0)));
        }
        dev.push(Line {
            label: format!("{name}: J1"),
            points: d1,
            dashed: false,
        });
        dev.push(Line {
            label: format!("{name}: J2"),
            points: d2,
            dashed: true,
        });
    }
    push(svg(
        "fig-sim-rms.svg",
        chart(
            "Simulated (300 s) minus covariance RMS, class C, every model",
            "speed V [m/s]",
            "simulated / covariance - 1 [%]",
            &dev,
            &[],
            false,
            false,
        )?,
    ));

    // Issue 4: PSD of the body acceleration of every model, simulated against |H|^2 S.
    for (mi, (name, car, corr)) in models.iter().enumerate() {
        let ex25 = RoadExcitation::new(Road::from_class(Iso8608Class::C), 25.0, *corr)?;
        let s = simulate(
            car,
            &ex25,
            &SimulationOptions {
                duration: 600.0,
                seed: 5 + mi as u64,
                history_every: 1,
                ..Default::default()
            },
        )?;
        let acc: Vec<f64> = s.histories.iter().map(|(_, y)| y[0]).collect();
        let est: Vec<(f64, f64)> = welch_psd(&acc, s.dt, 16384)
            .into_iter()
            .filter(|(f, _)| *f >= 0.2 && *f <= 100.0)
            .collect();
        let state = StateSpace::new(&car.system(), &car.outputs())?;
        let tracks = ex25.tracks(&car.contacts());
        let model: Vec<(f64, f64)> = log_grid(0.2, 100.0, 300)
            .into_iter()
            .map(|f| Ok((f, output_psd(&state, &tracks, ex25.intensity(), 0, f)?)))
            .collect::<Result<_>>()?;
        let file = [
            "fig-sim-psd-qcm.svg",
            "fig-sim-psd-roll.svg",
            "fig-sim-psd-pitch.svg",
        ][mi];
        push(svg(
            file,
            chart(
                &format!(
                    "{name}: vertical acceleration PSD, simulation (600 s) against |H(i w)|^2 S"
                ),
                "frequency f [Hz]",
                "PSD of vertical acceleration [(m/s^2)^2/Hz]",
                &[
                    Line {
                        label: "simulation, Welch estimate".into(),
                        points: est,
                        dashed: false,
                    },
                    Line {
                        label: "covariance model |H|^2 2q".into(),
                        points: model,
                        dashed: true,
                    },
                ],
                &[],
                true,
                true,
            )?,
        ));
    }

    // Issue 4: simulated against covariance RMS over speed, Table 5.2 delayed.
    let t52 = thesis::table_5_2(8497.0, 1440.0, 14944.0, 2125.0)?;
    let mut simd = Vec::new();
    for (i, v) in [5.0, 10.0, 20.0, 30.0, 45.0, 60.0].into_iter().enumerate() {
        let ex = class_b(v, Correlation::Delayed)?;
        let s = simulate(
            &t52,
            &ex,
            &SimulationOptions {
                duration: 300.0,
                seed: 100 + i as u64,
                ..Default::default()
            },
        )?;
        simd.push((
            format!("{:+.1} %", 100.0 * (s.simulated.j2 / s.covariance.j2 - 1.0)),
            (v, s.simulated.j2 / v.sqrt()),
        ));
    }
    let cov_line = (2..=70)
        .map(|v| {
            let v = f64::from(v);
            Ok((
                v,
                evaluate(&t52, &class_b(v, Correlation::Delayed)?)?.j2 / v.sqrt(),
            ))
        })
        .collect::<Result<Vec<(f64, f64)>>>()?;
    push(svg(
        "fig-sim-j2.svg",
        chart(
            "Simulated (dots, 300 s) against covariance J2, Table 5.2, class B, delayed",
            "speed V [m/s]",
            "J2 / sqrt(V) [N s^0.5 m^-0.5]",
            &[Line {
                label: "covariance analysis".into(),
                points: cov_line,
                dashed: false,
            }],
            &simd,
            false,
            false,
        )?,
    ));
    Ok(out)
}
