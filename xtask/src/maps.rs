//! The contour maps of chapters 3 and 5 and Appendix B (J over two rates, normalised by the QCM
//! optima), and the speed studies of section 5.3 (Figs. 5.11-5.15), from library results.
//!
//! Every map is a grid of the library's `studies::grid` (the prepared evaluator), drawn as a grey
//! scale of $J/J_\min$ (darkest at the minimum, as in the thesis) with contour lines by marching
//! squares, the optimum of `optimise` over the two mapped rates as a dot and, where the thesis
//! prints the location of its minimum, that location as a cross.

use std::fmt::Write;

use anyhow::Result;
use plotters::prelude::*;
use ridehold_optim::studies::grid;
use ridehold_optim::{optimise, Options};
use ridehold_response::{
    evaluate, frequency_response, Correlation, Evaluator, Index, RoadExcitation, StateSpace,
};
use ridehold_road::{Iso8608Class, Road};
use ridehold_vehicle::closed_form::quarter_car as qc;
use ridehold_vehicle::{thesis, PitchHalfCar, VehicleModel};

use crate::figures::{chart, err, Line, SIZE};
use crate::vehicles::{class_b, references, table_5_1_comfort, with_rates, Shared};
use crate::Artifact;

/// Grid points per axis of every map.
const POINTS: usize = 41;
/// Contour levels of $J/J_\min$.
const LEVELS: [f64; 7] = [1.005, 1.01, 1.02, 1.05, 1.1, 1.25, 1.5];
/// Contour colours, warm near the minimum and cool far from it: an ordered sequence, which the
/// line-chart palette of `figures` is not.
const LEVEL_COLOURS: [RGBColor; 7] = [
    RGBColor(214, 39, 40),
    RGBColor(255, 127, 14),
    RGBColor(188, 189, 34),
    RGBColor(44, 160, 44),
    RGBColor(23, 190, 207),
    RGBColor(31, 119, 180),
    RGBColor(148, 103, 189),
];

/// What the report says about one figure: the thesis's statement and ridehold's result.
pub struct Note {
    /// File name.
    pub file: String,
    /// Thesis figure.
    pub figure: String,
    /// What the thesis shows or claims.
    pub thesis: String,
    /// What ridehold computes, with the numbers.
    pub computed: String,
}

/// A map of `values` (row-major in `ys`, then `xs`) as grey levels of $J/J_\min$ with contours.
#[allow(clippy::too_many_arguments)]
fn heat_map(
    title: &str,
    x_label: &str,
    y_label: &str,
    xs: &[f64],
    ys: &[f64],
    values: &[f64],
    optimum: Option<(f64, f64)>,
    thesis: Option<(f64, f64)>,
    style: &MapStyle,
) -> Result<String> {
    let jmin = values.iter().copied().fold(f64::INFINITY, f64::min);
    let rel: Vec<f64> = values.iter().map(|v| v / jmin).collect();
    let nx = xs.len();
    let (x0, x1) = (xs[0], xs[nx - 1]);
    let (y0, y1) = (ys[0], ys[ys.len() - 1]);
    let (dx, dy) = (
        (x1 - x0) / (nx - 1) as f64,
        (y1 - y0) / (ys.len() - 1) as f64,
    );
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut c = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(x0 - dx / 2.0..x1 + dx / 2.0, y0 - dy / 2.0..y1 + dy / 2.0)
            .map_err(err)?;
        c.configure_mesh()
            .disable_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 15))
            .draw()
            .map_err(err)?;
        // grey: ln(J/Jmin) over [0, ln min(max J/Jmin, top)], darkest at the minimum
        let top = rel.iter().copied().fold(1.0, f64::max).min(style.grey_top);
        let span = top.ln().max(1e-12);
        c.draw_series(rel.iter().enumerate().map(|(k, &r)| {
            let (ix, iy) = (k % nx, k / nx);
            let t = (r.ln() / span).clamp(0.0, 1.0);
            let g = (40.0 + 215.0 * t).round() as u8;
            Rectangle::new(
                [
                    (xs[ix] - dx / 2.0, ys[iy] - dy / 2.0),
                    (xs[ix] + dx / 2.0, ys[iy] + dy / 2.0),
                ],
                RGBColor(g, g, g).filled(),
            )
        }))
        .map_err(err)?;
        for (level, colour) in style.levels.iter().zip(LEVEL_COLOURS) {
            let segments = contour(xs, ys, &rel, *level);
            if segments.is_empty() {
                continue;
            }
            let style = ShapeStyle::from(&colour).stroke_width(2);
            c.draw_series(
                segments
                    .into_iter()
                    .map(move |(a, b)| PathElement::new(vec![a, b], style)),
            )
            .map_err(err)?
            .label(format!("J/J_min = {level}"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
        }
        if let Some((label, points)) = &style.overlay {
            c.draw_series(DashedLineSeries::new(
                points.iter().copied(),
                8,
                5,
                ShapeStyle::from(&WHITE).stroke_width(2),
            ))
            .map_err(err)?
            .label(label.as_str())
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
        }
        if let Some(p) = optimum {
            c.draw_series(std::iter::once(
                EmptyElement::at(p)
                    + Circle::new((0, 0), 6, WHITE.filled())
                    + Circle::new((0, 0), 4, BLACK.filled())
                    + Text::new(
                        format!("optimum ({:.3}, {:.3})", p.0, p.1),
                        (9, -16),
                        ("sans-serif", 13).into_font().color(&WHITE),
                    ),
            ))
            .map_err(err)?;
        }
        if let Some(p) = thesis {
            c.draw_series(std::iter::once(
                EmptyElement::at(p)
                    + Cross::new((0, 0), 6, ShapeStyle::from(&RED).stroke_width(2))
                    + Text::new(
                        format!("thesis ({:.3}, {:.3})", p.0, p.1),
                        (9, 6),
                        ("sans-serif", 13).into_font().color(&RED),
                    ),
            ))
            .map_err(err)?;
        }
        c.configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 12))
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Contour levels, grey range and an optional overlaid curve of a map.
struct MapStyle {
    levels: Vec<f64>,
    grey_top: f64,
    overlay: Option<(String, Vec<(f64, f64)>)>,
}

impl Default for MapStyle {
    fn default() -> Self {
        MapStyle {
            levels: LEVELS.to_vec(),
            grey_top: 1.5,
            overlay: None,
        }
    }
}

type Point = (f64, f64);

/// Marching squares: the segments of the level line `level` of `z` (row-major in `ys`, then
/// `xs`), linearly interpolated on the cell edges; saddles resolved by the cell's mean.
fn contour(xs: &[f64], ys: &[f64], z: &[f64], level: f64) -> Vec<(Point, Point)> {
    let nx = xs.len();
    let mut out = Vec::new();
    for iy in 0..ys.len() - 1 {
        for ix in 0..nx - 1 {
            // corners counter-clockwise from the lower left
            let corners = [
                (xs[ix], ys[iy], z[iy * nx + ix]),
                (xs[ix + 1], ys[iy], z[iy * nx + ix + 1]),
                (xs[ix + 1], ys[iy + 1], z[(iy + 1) * nx + ix + 1]),
                (xs[ix], ys[iy + 1], z[(iy + 1) * nx + ix]),
            ];
            let mut hits = Vec::with_capacity(4);
            for e in 0..4 {
                let (a, b) = (corners[e], corners[(e + 1) % 4]);
                if (a.2 < level) != (b.2 < level) {
                    let t = (level - a.2) / (b.2 - a.2);
                    hits.push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
                }
            }
            match hits.len() {
                2 => out.push((hits[0], hits[1])),
                4 => {
                    let mean = corners.iter().map(|c| c.2).sum::<f64>() / 4.0;
                    if (mean < level) == (corners[0].2 < level) {
                        out.push((hits[0], hits[3]));
                        out.push((hits[1], hits[2]));
                    } else {
                        out.push((hits[0], hits[1]));
                        out.push((hits[2], hits[3]));
                    }
                }
                _ => {}
            }
        }
    }
    out
}

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}

/// One normalised map of a pitch car over (front, rear) springs or dampers, with its optimum.
struct PitchMap<'a> {
    file: &'a str,
    figure: &'a str,
    case: &'a str,
    car: PitchHalfCar,
    excitation: RoadExcitation,
    index: Index,
    /// `true`: the springs are mapped (dampers held), `false`: the dampers.
    springs: bool,
    /// The reference (front, rear) values of the mapped rates.
    reference: [f64; 2],
    range: (f64, f64),
    thesis_minimum: Option<(f64, f64)>,
    thesis: &'a str,
}

fn pitch_map(m: PitchMap) -> Result<(Artifact, Note)> {
    let names = if m.springs {
        ["front.spring_stiffness", "rear.spring_stiffness"]
    } else {
        ["front.damping", "rear.damping"]
    };
    let rx = linspace(m.range.0, m.range.1, POINTS);
    let xs: Vec<f64> = rx.iter().map(|r| r * m.reference[0]).collect();
    let ys: Vec<f64> = rx.iter().map(|r| r * m.reference[1]).collect();
    let values = grid(
        &m.car,
        &m.excitation,
        m.index,
        (names[0], &xs),
        (names[1], &ys),
    )?;
    let mut options = Options::new(m.index);
    options.vary = Some(names.iter().map(|s| s.to_string()).collect());
    let best = optimise(&m.car, &m.excitation, &options)?;
    let opt = (
        best.vehicle.parameter(names[0])? / m.reference[0],
        best.vehicle.parameter(names[1])? / m.reference[1],
    );
    let inside = |v: f64| v >= m.range.0 && v <= m.range.1;
    let (j_name, unit) = match m.index {
        Index::Comfort => ("J1", "m/s^2"),
        Index::RoadHolding => ("J2", "N"),
    };
    let (sym, what) = if m.springs {
        ("k", "stiffness")
    } else {
        ("c", "damping")
    };
    let reference = match (m.index, m.springs) {
        (Index::Comfort, true) => "k_susp (0.5 Hz)",
        (Index::Comfort, false) => "the QCM comfort optimum",
        (Index::RoadHolding, _) => "the QCM road-holding optimum",
    };
    let svg = heat_map(
        &format!("{}: {} over {what}, {}", m.figure, j_name, m.case),
        &format!("{sym}_f / {sym}_f,ref"),
        &format!("{sym}_r / {sym}_r,ref"),
        &rx,
        &rx,
        &values,
        (inside(opt.0) && inside(opt.1)).then_some(opt),
        m.thesis_minimum,
        &MapStyle::default(),
    )?;
    let j_ref = {
        let mut v = m.car;
        for (n, r) in names.iter().zip(m.reference) {
            v = v.with_parameter(n, r)?;
        }
        m.index.of(&evaluate(&v, &m.excitation)?)
    };
    let computed = format!(
        "optimum of {j_name} over ({sym}_f, {sym}_r) at ({:.3}, {:.3}) times {reference} ({:.1}, {:.1}); {j_name} = {:.5} {unit} there, {:.4} % below its value at (1, 1); {} evaluations of L-BFGS. Grid {POINTS} x {POINTS} over {}-{}.",
        opt.0,
        opt.1,
        m.reference[0],
        m.reference[1],
        best.j,
        // the optimum is never above the reference but for rounding: no "-0.0000 %"
        (100.0 * (1.0 - best.j / j_ref)).max(0.0),
        best.evaluations,
        m.range.0,
        m.range.1,
    );
    Ok((
        Artifact {
            name: m.file.into(),
            contents: svg,
        },
        Note {
            file: m.file.into(),
            figure: m.figure.into(),
            thesis: m.thesis.into(),
            computed,
        },
    ))
}

/// One case of chapter 5: name, vehicle, road, the three figures, the thesis's statements, and
/// the minima the thesis prints.
type Case<'a> = (
    &'a str,
    PitchHalfCar,
    RoadExcitation,
    [&'a str; 3],
    [&'a str; 3],
    [Option<(f64, f64)>; 3],
);

/// Every map, and the notes for the report.
pub fn all(shared: &Shared) -> Result<(Vec<Artifact>, Vec<Note>)> {
    crate::figures::register_fonts()?;
    let mut artifacts = Vec::new();
    let mut notes = Vec::new();
    let mut push = |(a, n): (Artifact, Note)| {
        println!("  figure {}", a.name);
        artifacts.push(a);
        notes.push(n);
    };

    // Chapter 3: the section 3.5 QCM over (k_s, c_s).
    let qcm_road = RoadExcitation::new(
        Road::from_class(Iso8608Class::C),
        25.0,
        Correlation::Uncorrelated,
    )?;
    let qcm = thesis::section_3_5(16e3, 1200.0)?;
    let ks = linspace(2e3, 60e3, POINTS);
    let cs = linspace(200.0, 6000.0, POINTS);
    for (file, figure, index, thesis) in [
        (
            "fig-3-3.svg",
            "Fig. 3.3",
            Index::Comfort,
            "J1 over k_s and c_s: the global minimum lies at k_s -> 0 (Eq. 3.29), with c_s,opt proportional to k_s (Eq. 3.30).",
        ),
        (
            "fig-3-5.svg",
            "Fig. 3.5",
            Index::RoadHolding,
            "J2 over k_s and c_s with one interior global optimum, Eqs. (3.34), (3.35).",
        ),
    ] {
        let values = grid(&qcm, &qcm_road, index, ("spring_stiffness", &ks), ("damping", &cs))?;
        let kx: Vec<f64> = ks.iter().map(|k| k / 1e3).collect();
        let (optimum, computed) = match index {
            Index::Comfort => {
                let (jmin, at) = values
                    .iter()
                    .enumerate()
                    .fold((f64::INFINITY, 0), |b, (i, &v)| if v < b.0 { (v, i) } else { b });
                (
                    None,
                    format!(
                        "the grid minimum J1 = {jmin:.4} m/s^2 lies on the lowest spring, k_s = {:.0} N/m, c_s = {:.0} N s/m; along the valley c_s = k_s sqrt((m_s + m_u)/k_t) (Eq. 3.30) J1 falls like sqrt(k_s) (Eq. 3.16 at the optimum). Class C, 25 m/s.",
                        ks[at % POINTS],
                        cs[at / POINTS]
                    ),
                )
            }
            Index::RoadHolding => {
                let (k, c) = (
                    qc::road_holding_optimal_stiffness(250.0, 35.0, 150e3),
                    qc::road_holding_optimal_damping(250.0, 35.0, 150e3),
                );
                (
                    Some((k / 1e3, c)),
                    format!(
                        "optimum at k_s = {k:.1} N/m, c_s = {c:.1} N s/m (Eqs. 3.34, 3.35; the L-BFGS optimum agrees to 1e-6, `tests/optimise.rs`). Class C, 25 m/s."
                    ),
                )
            }
            #[allow(unreachable_patterns)]
            _ => (None, String::new()),
        };
        let j = if index == Index::Comfort { "J1" } else { "J2" };
        let style = match index {
            Index::Comfort => MapStyle {
                levels: vec![1.5, 2.0, 3.0, 4.0, 6.0, 8.0],
                grey_top: 8.0,
                overlay: Some((
                    "c_s,opt(k_s), Eq. (3.30)".into(),
                    ks.iter()
                        .map(|&k| (k / 1e3, qc::comfort_optimal_damping(250.0, 35.0, 150e3, k)))
                        .filter(|p| p.1 <= cs[POINTS - 1])
                        .collect(),
                )),
            },
            _ => MapStyle {
                levels: vec![1.01, 1.02, 1.05, 1.1, 1.25, 1.5, 2.0],
                grey_top: 2.0,
                overlay: None,
            },
        };
        let svg = heat_map(
            &format!("{figure}: {j} of the section 3.5 QCM over (k_s, c_s)"),
            "spring stiffness k_s [kN/m]",
            "damping c_s [N s/m]",
            &kx,
            &cs,
            &values,
            optimum,
            None,
            &style,
        )?;
        push((
            Artifact {
                name: file.into(),
                contents: svg,
            },
            Note {
                file: file.into(),
                figure: figure.into(),
                thesis: thesis.into(),
                computed,
            },
        ));
    }

    // Chapter 5, case 1: Table 5.1 symmetric, in-phase inputs.
    let in_phase = class_b(25.0, Correlation::InPhase)?;
    let delayed = class_b(25.0, Correlation::Delayed)?;
    let sym = table_5_1_comfort()?;
    let r1 = references(&sym);
    // Fig. 5.2: J1 over the springs, each axle at its QCM comfort damper for that spring (Eq. 3.30)
    {
        let rx = linspace(0.05, 2.0, POINTS);
        let p = sym.parameters();
        let axles = [p.front, p.rear];
        let l = p.cg_to_front_axle + p.cg_to_rear_axle;
        let split = [
            p.sprung_mass * p.cg_to_rear_axle / l,
            p.sprung_mass * p.cg_to_front_axle / l,
        ];
        let names = [
            "front.spring_stiffness",
            "front.damping",
            "rear.spring_stiffness",
            "rear.damping",
        ];
        let mut eval = Evaluator::new(&sym, &in_phase, &names)?;
        let damper = |i: usize, k: f64| {
            qc::comfort_optimal_damping(
                split[i],
                axles[i].unsprung_mass,
                axles[i].tyre_stiffness,
                k,
            )
        };
        let mut values = Vec::with_capacity(POINTS * POINTS);
        for &ry in &rx {
            for &rxv in &rx {
                let (kf, kr) = (rxv * r1.comfort_spring[0], ry * r1.comfort_spring[1]);
                values.push(eval.evaluate(&[kf, damper(0, kf), kr, damper(1, kr)])?.j1);
            }
        }
        let jmin = values.iter().copied().fold(f64::INFINITY, f64::min);
        let svg = heat_map(
            "Fig. 5.2: J1 over stiffness at the QCM comfort dampers, case 1 (symmetric, in phase)",
            "k_f / k_susp",
            "k_r / k_susp",
            &rx,
            &rx,
            &values,
            None,
            Some((0.0, 0.0)),
            &MapStyle {
                levels: vec![1.1, 1.25, 1.5, 2.0, 3.0, 4.0],
                grey_top: 4.0,
                overlay: None,
            },
        )?;
        push((
            Artifact {
                name: "fig-5-2.svg".into(),
                contents: svg,
            },
            Note {
                file: "fig-5-2.svg".into(),
                figure: "Fig. 5.2".into(),
                thesis: "J1 over the normalised springs with the optimal dampers; global minimum at (0.000, 0.000).".into(),
                computed: format!(
                    "J1 falls monotonically towards the softest springs; the grid minimum {jmin:.4} m/s^2 is at the corner (0.05, 0.05) of the grid, as the thesis says: the comfort optimum of the springs is zero (Eq. 3.29), so chapter 5 holds them at k_susp = pi^2 m_s,i (0.5 Hz). Dampers at Eq. (3.30) for each spring; class B, 25 m/s, in phase."
                ),
            },
        ));
    }
    // Cases 1-3 of section 5.2 and Appendix B: for each, J1 over the dampers at the comfort
    // springs, J2 over the springs at the QCM dampers and over the dampers at the QCM springs.
    // the rates of these two are replaced by the references of each map below
    let c2 = thesis::section_5_2_2(1.0, 1.0, 1.0, 1.0)?;
    let t52 = thesis::table_5_2_road_holding()?;
    let cases: [Case; 4] = [
        (
            "case 1 (symmetric, in phase)",
            sym,
            in_phase,
            ["Fig. 5.3", "Fig. 5.4a", "Fig. 5.4b"],
            [
                "J1 over the dampers normalised by the QCM comfort optimum; minimum at (1.000, 1.000).",
                "J2 over the springs normalised by the QCM road-holding optimum, dampers at the QCM optimum; darkest point at the global minimum.",
                "J2 over the dampers, springs at the QCM optimum.",
            ],
            [Some((1.0, 1.0)), None, None],
        ),
        (
            "case 2 (60/40, in phase)",
            c2,
            in_phase,
            ["Fig. 5.5", "Fig. 5.6a", "Fig. 5.6b"],
            [
                "J1 over the dampers of the 60/40 car, springs at 0.5 Hz per axle (Eq. 5.24); minimum at (1.000, 1.000): the QCM optimum.",
                "J2 over the springs of the 60/40 car, dampers at the QCM optimum.",
                "J2 over the dampers of the 60/40 car, springs at the QCM optimum.",
            ],
            [Some((1.0, 1.0)), None, None],
        ),
        (
            "case 3 (symmetric, delayed, 25 m/s)",
            sym,
            delayed,
            ["Fig. 5.7", "Fig. 5.9a", "Fig. 5.9b"],
            [
                "J1 over the dampers with the wheelbase delay t_d = L/V = 0.1 s; minimum at (1.197, 1.097).",
                "J2 over the springs with the delay (the caption says zero lag: errata E14).",
                "J2 over the dampers with the delay.",
            ],
            [Some((1.197, 1.097)), None, None],
        ),
        (
            "Table 5.2, delayed, 25 m/s",
            t52,
            delayed,
            ["Fig. B0.1", "Fig. B0.2a", "Fig. B0.2b"],
            [
                "J1 of the Table 5.2 car over the dampers at 25 m/s (the caption says 'against speed', errata E18); Table 5.2 puts the optimum at c_f = 182.2, c_r = 207.5 N s/m against the QCM's 123.3, 204.4.",
                "J2 of the Table 5.2 car over the springs; Table 5.2: k_f = 8497, k_r = 14944 N/m against the QCM's 9058, 14246.",
                "J2 of the Table 5.2 car over the dampers; Table 5.2: c_f = 1440, c_r = 2125 N s/m against the QCM's 1417, 2089.",
            ],
            [
                Some((182.2 / 123.3, 207.5 / 204.4)),
                Some((8497.0 / 9058.0, 14944.0 / 14246.0)),
                Some((1440.0 / 1417.0, 2125.0 / 2089.0)),
            ],
        ),
    ];
    for (case, car, excitation, figures, thesis, marks) in cases {
        let r = references(&car);
        let comfort = with_rates(&car, r.comfort_spring, r.comfort_damper)?;
        let road_holding = with_rates(&car, r.road_spring, r.road_damper)?;
        let setups = [
            (comfort, Index::Comfort, false, r.comfort_damper, (0.3, 2.5)),
            (
                road_holding,
                Index::RoadHolding,
                true,
                r.road_spring,
                (0.3, 2.0),
            ),
            (
                road_holding,
                Index::RoadHolding,
                false,
                r.road_damper,
                (0.3, 2.0),
            ),
        ];
        for (i, (car, index, springs, reference, range)) in setups.into_iter().enumerate() {
            let file = format!(
                "fig-{}.svg",
                figures[i]
                    .trim_start_matches("Fig. ")
                    .replace('.', "-")
                    .to_lowercase()
            );
            push(pitch_map(PitchMap {
                file: &file,
                figure: figures[i],
                case,
                car,
                excitation,
                index,
                springs,
                reference,
                range,
                thesis_minimum: marks[i],
                thesis: thesis[i],
            })?);
        }
    }
    let (a, n) = frequency_responses()?;
    for x in a {
        println!("  figure {}", x.name);
        artifacts.push(x);
    }
    notes.extend(n);
    let (a, n) = speed_studies(shared)?;
    for x in a {
        println!("  figure {}", x.name);
        artifacts.push(x);
    }
    notes.extend(n);
    Ok((artifacts, notes))
}

/// Fig. 3.2: the QCM's frequency responses to the road velocity (Eqs. 3.22, 3.23), normalised
/// by their peaks, for the section 3.5 QCM.
fn frequency_responses() -> Result<(Vec<Artifact>, Vec<Note>)> {
    let car = thesis::section_3_5(16e3, 1200.0)?;
    let ex = RoadExcitation::new(
        Road::from_class(Iso8608Class::C),
        25.0,
        Correlation::Uncorrelated,
    )?;
    let p = car.parameters();
    let (ms, mu, kt, ks) = (
        p.sprung_mass,
        p.unsprung_mass,
        p.tyre_stiffness,
        p.spring_stiffness,
    );
    let state = StateSpace::new(&car.system(), &car.outputs())?;
    let tracks = ex.tracks(&car.contacts());
    let freqs: Vec<f64> = (0..=400)
        .map(|i| 0.1 * 10f64.powf(2.5 * f64::from(i) / 400.0))
        .collect();
    let mut artifacts = Vec::new();
    let mut notes = Vec::new();
    for (file, figure, output, label, eq) in [
        (
            "fig-3-2a.svg",
            "Fig. 3.2a",
            "body_acceleration",
            "|H_J1| = |z_s'' / r'|",
            "3.22",
        ),
        (
            "fig-3-2b.svg",
            "Fig. 3.2b",
            "tyre_load",
            "|H_J2| = |k_t (r - z_u) / r'|",
            "3.23",
        ),
    ] {
        let k = state
            .outputs
            .iter()
            .position(|o| o.name == output)
            .ok_or_else(|| anyhow::anyhow!("the quarter car has no output {output}"))?;
        let mags = freqs
            .iter()
            .map(|&f| Ok(frequency_response(&state, &tracks, k, f)?[0].norm()))
            .collect::<Result<Vec<f64>>>()?;
        let (peak, at) = mags
            .iter()
            .enumerate()
            .fold((0.0, 0), |b, (i, &m)| if m > b.0 { (m, i) } else { b });
        let svg = chart(
            &format!("{figure}: FRF of the section 3.5 QCM, Eq. ({eq}), normalised by its peak"),
            "frequency f [Hz]",
            "|H| / |H|_max",
            &[Line {
                label: label.into(),
                points: freqs
                    .iter()
                    .zip(&mags)
                    .map(|(&f, &m)| (f, m / peak))
                    .collect(),
                dashed: false,
            }],
            &[],
            true,
            true,
        )?;
        artifacts.push(Artifact {
            name: file.into(),
            contents: svg,
        });
        notes.push(Note {
            file: file.into(),
            figure: figure.into(),
            thesis: "FRF magnitudes of a generic QCM, normalised by their peaks, with resonances near the natural frequencies.".into(),
            computed: format!(
                "Eq. ({eq}) from the state space (`frequency_response`, tested against the printed transfer functions, errata E17): peak {peak:.4e} at {:.2} Hz; body mode sqrt(k_s k_t/((k_s + k_t) m_s))/(2 pi) = {:.2} Hz, wheel-hop mode sqrt((k_s + k_t)/m_u)/(2 pi) = {:.2} Hz.",
                freqs[at],
                (ks * kt / ((ks + kt) * ms)).sqrt() / (2.0 * std::f64::consts::PI),
                ((ks + kt) / mu).sqrt() / (2.0 * std::f64::consts::PI),
            ),
        });
    }
    Ok((artifacts, notes))
}

/// Figs. 5.11-5.15: the Table 5.2 car over speed with the HCM optima of 25 m/s against the QCM
/// values, and the sensitivity to a 40 kg lighter body and 15 % softer tyres.
fn speed_studies(shared: &Shared) -> Result<(Vec<Artifact>, Vec<Note>)> {
    let qcm_comfort = shared.table_5_2_qcm_comfort;
    let hcm_comfort = shared.table_5_2_comfort.vehicle;
    let qcm_road = shared.table_5_2_qcm_road_holding;
    let hcm_road = shared.table_5_2_road_holding.vehicle;
    let speeds = &shared.speeds;
    let curve = |car: &PitchHalfCar, index: Index, scaled: bool| -> Result<Vec<(f64, f64)>> {
        speeds
            .iter()
            .map(|&v| {
                let j = index.of(&evaluate(car, &class_b(v, Correlation::Delayed)?)?);
                Ok((v, if scaled { j / v.sqrt() } else { j }))
            })
            .collect()
    };
    let line = |label: &str, points: Vec<(f64, f64)>, dashed: bool| Line {
        label: label.into(),
        points,
        dashed,
    };
    let mut artifacts = Vec::new();
    let mut notes = Vec::new();
    let mut add = |file: &str, svg: String, figure: &str, thesis: &str, computed: String| {
        artifacts.push(Artifact {
            name: file.into(),
            contents: svg,
        });
        notes.push(Note {
            file: file.into(),
            figure: figure.into(),
            thesis: thesis.into(),
            computed,
        });
    };
    // relative difference of two curves over a speed range
    let spread = |a: &[(f64, f64)], b: &[(f64, f64)], from: f64| -> (f64, f64) {
        a.iter()
            .zip(b)
            .filter(|(p, _)| p.0 >= from)
            .map(|(p, q)| 100.0 * (q.1 / p.1 - 1.0))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), d| {
                (lo.min(d), hi.max(d))
            })
    };
    let hcm_j1 = curve(&hcm_comfort, Index::Comfort, false)?;
    let qcm_j1 = curve(&qcm_comfort, Index::Comfort, false)?;
    add(
        "fig-5-11.svg",
        chart(
            "Fig. 5.11: J1 of the Table 5.2 car against speed (class B, delayed)",
            "speed V [m/s]",
            "J1 [m/s^2]",
            &[
                line("HCM comfort dampers (25 m/s)", hcm_j1.clone(), false),
                line("QCM comfort dampers", qcm_j1.clone(), true),
            ],
            &[],
            false,
            false,
        )?,
        "Fig. 5.11",
        "J1 against speed with the HCM optimum of 25 m/s (solid) and the QCM optimum (dashed); the sqrt(V) growth hides the difference.",
        format!(
            "J1 grows like sqrt(V) as the road-velocity intensity q = pi G_vv V does (Eq. 2.7 with errata E1), modulated by the wheelbase filter; J1 at 25 m/s: {:.4} (HCM) and {:.4} (QCM) m/s^2.",
            hcm_j1[24].1, qcm_j1[24].1
        ),
    );
    let hcm_s1 = curve(&hcm_comfort, Index::Comfort, true)?;
    let qcm_s1 = curve(&qcm_comfort, Index::Comfort, true)?;
    let (lo, hi) = spread(&hcm_s1, &qcm_s1, 10.0);
    add(
        "fig-5-12.svg",
        chart(
            "Fig. 5.12: J1 / sqrt(V) of the Table 5.2 car against speed",
            "speed V [m/s]",
            "J1 / sqrt(V) [m/s^2 / sqrt(m/s)]",
            &[
                line("HCM comfort dampers (25 m/s)", hcm_s1.clone(), false),
                line("QCM comfort dampers", qcm_s1.clone(), true),
            ],
            &[],
            false,
            false,
        )?,
        "Fig. 5.12",
        "J1 / sqrt(V): variations of about 20 % with speed; above 10 m/s the HCM dampers reduce J1 by about 2 % against the QCM's.",
        format!(
            "above 10 m/s the QCM dampers give {lo:+.2} % to {hi:+.2} % more J1 than the HCM dampers of 25 m/s (chapter-5.md lists single speeds); J1/sqrt(V) varies by {:.0} % over 10-70 m/s.",
            {
                let v: Vec<f64> = hcm_s1.iter().filter(|p| p.0 >= 10.0).map(|p| p.1).collect();
                let (a, b) = v.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
                100.0 * (b / a - 1.0)
            }
        ),
    );
    let hcm_s2 = curve(&hcm_road, Index::RoadHolding, true)?;
    let qcm_s2 = curve(&qcm_road, Index::RoadHolding, true)?;
    let (lo, hi) = spread(&hcm_s2, &qcm_s2, 1.0);
    add(
        "fig-5-13.svg",
        chart(
            "Fig. 5.13: J2 / sqrt(V) of the Table 5.2 car against speed",
            "speed V [m/s]",
            "J2 / sqrt(V) [N / sqrt(m/s)]",
            &[
                line("HCM road-holding optimum (25 m/s)", hcm_s2.clone(), false),
                line("QCM road-holding optimum", qcm_s2.clone(), true),
            ],
            &[],
            false,
            false,
        )?,
        "Fig. 5.13",
        "J2 / sqrt(V) (the caption says 'comfort index J2'): about 0.5 % variation with speed, and about 0.01 % between HCM and QCM.",
        format!(
            "the QCM values give {lo:+.4} % to {hi:+.4} % more J2 than the HCM optimum of 25 m/s over 1-70 m/s; J2/sqrt(V) itself varies by {:.2} % over 10-70 m/s.",
            {
                let v: Vec<f64> = hcm_s2.iter().filter(|p| p.0 >= 10.0).map(|p| p.1).collect();
                let (a, b) = v.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
                100.0 * (b / a - 1.0)
            }
        ),
    );
    // Sensitivity: a 40 kg lighter body, 15 % softer tyres, at the HCM settings.
    let light =
        |c: &PitchHalfCar| c.with_parameter("sprung_mass", c.parameters().sprung_mass - 40.0);
    let soft = |c: &PitchHalfCar| -> Result<PitchHalfCar, ridehold_vehicle::VehicleError> {
        let p = c.parameters();
        c.with_parameter("front.tyre_stiffness", 0.85 * p.front.tyre_stiffness)?
            .with_parameter("rear.tyre_stiffness", 0.85 * p.rear.tyre_stiffness)
    };
    for (file_stem, figure, what, thesis, variant) in [
        (
            "fig-5-14",
            "Fig. 5.14",
            "sprung mass 40 kg lower",
            "with a 40 kg lighter body J1 rises by about 4 % at all speeds; J2 changes its trend with speed, more than the HCM-QCM difference.",
            0usize,
        ),
        (
            "fig-5-15",
            "Fig. 5.15",
            "tyre stiffness 15 % lower",
            "with 15 % softer tyres both indices keep their trends ('nearly invariant contour curves').",
            1usize,
        ),
    ] {
        let vc = if variant == 0 { light(&hcm_comfort)? } else { soft(&hcm_comfort)? };
        let vr = if variant == 0 { light(&hcm_road)? } else { soft(&hcm_road)? };
        let a1 = curve(&vc, Index::Comfort, true)?;
        let a2 = curve(&vr, Index::RoadHolding, true)?;
        let (l1, h1) = spread(&hcm_s1, &a1, 1.0);
        let (l2, h2) = spread(&hcm_s2, &a2, 1.0);
        for (suffix, index_name, base, changed, unit) in [
            ("a", "J1", &hcm_s1, &a1, "m/s^2 / sqrt(m/s)"),
            ("b", "J2", &hcm_s2, &a2, "N / sqrt(m/s)"),
        ] {
            let file = format!("{file_stem}{suffix}.svg");
            let svg = chart(
                &format!("{figure}{suffix}: {index_name} / sqrt(V), HCM optimum and {what}"),
                "speed V [m/s]",
                &format!("{index_name} / sqrt(V) [{unit}]"),
                &[
                    line("HCM optimum (25 m/s), Table 5.2", base.to_vec(), false),
                    line(what, changed.to_vec(), true),
                ],
                &[],
                false,
                false,
            )?;
            let computed = format!(
                "{what}: J1 changes by {l1:+.2} % to {h1:+.2} %, J2 by {l2:+.2} % to {h2:+.2} % over 1-70 m/s (HCM settings of 25 m/s held)."
            );
            add(&file, svg, &format!("{figure}{suffix}"), thesis, computed);
        }
    }
    Ok((artifacts, notes))
}

/// The report's section for the maps and the speed studies.
pub fn report(notes: &[Note]) -> String {
    let mut s = String::new();
    for n in notes {
        let _ = write!(
            s,
            "### {}\n\n![{}]({})\n\n- **Thesis.** {}\n- **ridehold.** {}\n\n",
            n.figure, n.figure, n.file, n.thesis, n.computed
        );
    }
    s
}
