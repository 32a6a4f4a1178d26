//! The contour maps of chapters 3 and 5 and Appendix B (J over two rates, normalised by the QCM
//! optima), and the speed studies of section 5.3 (Figs. 5.11-5.15), from library results.
//!
//! Every map is a grid of the library's `studies::grid` (the prepared evaluator), drawn as a grey
//! scale of $J/J_\min$ (darkest at the minimum, as in the thesis) with contour lines by marching
//! squares, the optimum of `optimise` over the two mapped rates as a dot and, where the thesis
//! prints the location of its minimum, that location as a cross.

use std::fmt::Write;

use anyhow::Result;
use ridehold_optim::studies::grid;
use ridehold_optim::{optimise, Options};
use ridehold_response::{evaluate, Correlation, Evaluator, Index, RoadExcitation};
use ridehold_road::{Iso8608Class, Road};
use ridehold_vehicle::closed_form::quarter_car as qc;
use ridehold_vehicle::{thesis, PitchHalfCar, VehicleModel};

use crate::heat_map::{heat_map, linspace, MapStyle};
use crate::plot::FigureFiles;
use crate::vehicles::{class_b, references, table_5_1_comfort, with_rates, Shared};
use crate::Artifact;
use ridehold_vehicle::thesis::table_5_2_printed as T;

/// Grid points per axis of every map.
const POINTS: usize = 41;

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

fn pitch_map(m: PitchMap) -> Result<(Vec<Artifact>, Note)> {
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
        Index::ComfortIso2631 => ("ISO 2631-1 total", "m/s^2"),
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
        (Index::ComfortIso2631, _) => "the QCM comfort optimum",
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
        "optimum of {j_name} over ({sym}_f, {sym}_r) at ({:.3}, {:.3}) times {reference} ({:.1}, {:.1}); {j_name} = {:.5} {unit} there, {:.4} % below its value at (1, 1); {} of L-BFGS. Grid {POINTS} x {POINTS} over {}-{}.",
        opt.0,
        opt.1,
        m.reference[0],
        m.reference[1],
        best.j,
        // the optimum is never above the reference but for rounding: no "-0.0000 %"
        (100.0 * (1.0 - best.j / j_ref)).max(0.0),
        match best.evaluations {
            1 => "1 evaluation".to_string(),
            n => format!("{n} evaluations"),
        },
        m.range.0,
        m.range.1,
    );
    Ok((
        svg.artifacts(m.file),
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
    crate::plot::register_fonts()?;
    let mut artifacts = Vec::new();
    let mut notes = Vec::new();
    let mut push = |(files, n): (Vec<Artifact>, Note)| {
        for a in files {
            println!("  figure {}", a.name);
            artifacts.push(a);
        }
        notes.push(n);
    };

    // Chapter 3: the section 3.5 QCM over (k_s, c_s).
    let qcm_road = RoadExcitation::new(
        Road::from_class(Iso8608Class::C),
        25.0,
        Correlation::Uncorrelated,
    )?;
    let qcm = thesis::section_3_5(16e3, 1200.0)?;
    let (ms, mu, kt) = crate::vehicles::qcm_corner()?;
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
                    qc::road_holding_optimal_stiffness(ms, mu, kt),
                    qc::road_holding_optimal_damping(ms, mu, kt),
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
                        .map(|&k| (k / 1e3, qc::comfort_optimal_damping(ms, mu, kt, k)))
                        .filter(|p| p.1 <= cs[POINTS - 1])
                        .collect(),
                )),
                ..MapStyle::default()
            },
            _ => MapStyle {
                levels: vec![1.01, 1.02, 1.05, 1.1, 1.25, 1.5, 2.0],
                grey_top: 2.0,
                overlay: None,
                ..MapStyle::default()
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
            svg.artifacts(file),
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
    let r1 = references(&sym)?;
    // Fig. 5.2: J1 over the springs, each axle at its QCM comfort damper for that spring (Eq. 3.30)
    {
        let rx = linspace(0.05, 2.0, POINTS);
        let corners = ridehold_optim::qcm::equivalent_quarter_cars(&sym)?;
        let names = [
            "front.spring_stiffness",
            "front.damping",
            "rear.spring_stiffness",
            "rear.damping",
        ];
        let mut eval = Evaluator::new(&sym, &in_phase, &names)?;
        let damper = |i: usize, k: f64| {
            let c = &corners[i];
            qc::comfort_optimal_damping(c.sprung_mass, c.unsprung_mass, c.tyre_stiffness, k)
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
                ..MapStyle::default()
            },
        )?;
        push((
            svg.artifacts("fig-5-2.svg"),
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
            [Some(ridehold_vehicle::thesis::FIG_5_7_COMFORT_MINIMUM), None, None],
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
                Some((T::HCM_ROAD_SPRING[0] / T::QCM_ROAD_SPRING[0], T::HCM_ROAD_SPRING[1] / T::QCM_ROAD_SPRING[1])),
                Some((T::HCM_ROAD_DAMPER[0] / T::QCM_ROAD_DAMPER[0], T::HCM_ROAD_DAMPER[1] / T::QCM_ROAD_DAMPER[1])),
            ],
        ),
    ];
    for (case, car, excitation, figures, thesis, marks) in cases {
        let r = references(&car)?;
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
    let (a, n) = crate::figures::chapter3::frequency_responses()?;
    for x in a {
        println!("  figure {}", x.name);
        artifacts.push(x);
    }
    notes.extend(n);
    let (a, n) = crate::figures::chapter5::speed_studies(shared)?;
    for x in a {
        println!("  figure {}", x.name);
        artifacts.push(x);
    }
    notes.extend(n);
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
