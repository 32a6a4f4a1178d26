//! Chapter 5: the pitch half car against speed (Figs. 5.8, 5.10, 5.11-5.15).

use anyhow::Result;
use ridehold_response::{evaluate, Correlation, Index};
use ridehold_vehicle::{thesis, PitchHalfCar};

use crate::maps::Note;
use crate::plot::FigureFiles;
use crate::plot::{chart, svg, Figure, Files, Line};
use crate::vehicles::{class_b, table_5_1_qcm_comfort_damping, table_5_1_road_holding, Shared};
use crate::Artifact;

/// The figures of this chapter, in the order they are written.
pub(crate) fn figures(shared: &Shared) -> Result<Vec<Artifact>> {
    let mut out = Files::default();
    // Figs. 5.8 and 5.10: optima of the symmetric car against speed, delayed input.
    let sweep = &shared.comfort_sweep;
    let c_ref = table_5_1_qcm_comfort_damping()?;
    let series = |k: usize| -> Vec<(f64, f64)> {
        sweep
            .iter()
            .map(|p| (p.speed, p.optimum.parameters[k].1 / c_ref))
            .collect()
    };
    out.push(svg(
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
    out.push(svg(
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

    Ok(out.0)
}

/// Figs. 5.11-5.15: the Table 5.2 car over speed with the HCM optima of 25 m/s against the QCM
/// values, and the sensitivity to a 40 kg lighter body and 15 % softer tyres.
pub(crate) fn speed_studies(shared: &Shared) -> Result<(Vec<Artifact>, Vec<Note>)> {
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
    let mut add = |file: &str, svg: Figure, figure: &str, thesis: &str, computed: String| {
        artifacts.extend(svg.artifacts(file));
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
    let light = thesis::section_5_3_lighter_body;
    let soft = thesis::section_5_3_softer_tyres;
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
