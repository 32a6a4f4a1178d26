//! Chapter 3: the quarter car (Figs. 3.2, 3.4, 3.6).

use anyhow::Result;
use ridehold_optim::{pareto_front, Options};
use ridehold_response::{frequency_response, Correlation, Index, RoadExcitation, StateSpace};
use ridehold_road::{Iso8608Class, Road};
use ridehold_vehicle::closed_form::quarter_car as qc;
use ridehold_vehicle::{thesis, QuarterCarParameters, VehicleModel};

use crate::maps::Note;
use crate::plot::FigureFiles;
use crate::plot::{chart, log_grid, svg, Files, Line};
use crate::Artifact;

/// Points on the Fig. 3.6 front.
const FRONT_POINTS: usize = 40;

/// $(J_1, J_2)$ along the Pareto front of the section 3.5 QCM on `road`, from the library's
/// weighted-sum front over the spring and the damper.
fn qcm_front(road: &RoadExcitation) -> Result<Vec<(f64, f64)>> {
    let (ms, mu, kt) = crate::vehicles::qcm_corner()?;
    let car = thesis::section_3_5(
        qc::road_holding_optimal_stiffness(ms, mu, kt),
        qc::road_holding_optimal_damping(ms, mu, kt),
    )?;
    Ok(
        pareto_front(&car, road, &Options::new(Index::RoadHolding), FRONT_POINTS)?
            .iter()
            // the comfort end (w = 1) takes the spring to 0 (J1 -> 0 as J2 grows without
            // bound): off the thesis's figure
            .filter(|p| p.weight < 1.0)
            .map(|p| (p.j1, p.j2))
            .collect(),
    )
}

/// The figures of this chapter, in the order they are written.
pub(crate) fn figures() -> Result<Vec<Artifact>> {
    let mut out = Vec::new();
    out.extend(figs_3_4_and_3_6()?);
    Ok(out)
}

/// Figs. 3.4 and 3.6: the QCM of section 3.5.
fn figs_3_4_and_3_6() -> Result<Vec<Artifact>> {
    let mut out = Files::default();
    let ex_c = RoadExcitation::new(
        Road::from_class(Iso8608Class::C),
        25.0,
        Correlation::Uncorrelated,
    )?;
    {
        let (ms, mu, kt) = crate::vehicles::qcm_corner()?;
        let ks: Vec<f64> = (1..=60).map(|i| 1000.0 * i as f64).collect();
        let opt: Vec<(f64, f64)> = ks
            .iter()
            .map(|&k| (k / 1e3, qc::comfort_optimal_damping(ms, mu, kt, k)))
            .collect();
        out.push(svg(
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
        // the front from the library (`ridehold pareto`): it runs from the road-holding optimum
        // towards softer designs, lower J1 and higher J2
        let envelope: Vec<(f64, f64)> = qcm_front(&ex_c)?
            .iter()
            .map(|(j1, j2)| (j1 / j1ref, j2 / j2min))
            .collect();
        lines.insert(
            0,
            Line {
                label: "Pareto front (non-dominated designs)".into(),
                points: envelope,
                dashed: false,
            },
        );
        out.push(svg(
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

    Ok(out.0)
}

/// Fig. 3.2: the QCM's frequency responses to the road velocity (Eqs. 3.22, 3.23), normalised
/// by their peaks, for the section 3.5 QCM.
pub(crate) fn frequency_responses() -> Result<(Vec<Artifact>, Vec<Note>)> {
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
        artifacts.extend(svg.artifacts(file));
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The Fig. 3.6 front is non-dominated: no design of a (k, c) grid around it, evaluated by
    /// the closed forms (Eqs. 3.16, 3.17), is better in both indices than a front point (to the
    /// optimiser's tolerance, 1e-6 relative), and it runs left of the road-holding optimum.
    #[test]
    fn fig_3_6_front_is_not_dominated_and_runs_towards_lower_j1() {
        let road = RoadExcitation::new(
            Road::from_class(Iso8608Class::C),
            25.0,
            Correlation::Uncorrelated,
        )
        .unwrap();
        let front = qcm_front(&road).unwrap();
        let q = road.intensity();
        let (ms, mu, kt) = crate::vehicles::qcm_corner().unwrap();
        let p = |k: f64, c: f64| QuarterCarParameters {
            sprung_mass: ms,
            unsprung_mass: mu,
            tyre_stiffness: kt,
            spring_stiffness: k,
            damping: c,
        };
        for pair in front.windows(2) {
            assert!(
                pair[1].0 < pair[0].0 && pair[1].1 >= pair[0].1 * (1.0 - 1e-9),
                "{pair:?}"
            );
        }
        for k in log_grid(500.0, 60e3, 60) {
            for c in log_grid(50.0, 8000.0, 60) {
                let (j1, j2) = (
                    qc::comfort_index(&p(k, c), q),
                    qc::road_holding_index(&p(k, c), q),
                );
                for &(f1, f2) in &front {
                    assert!(
                        !(j1 < f1 * (1.0 - 1e-6) && j2 < f2 * (1.0 - 1e-6)),
                        "({k}, {c}) dominates ({f1}, {f2})"
                    );
                }
            }
        }
    }
}
