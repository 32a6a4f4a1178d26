//! Chapter 4: the roll half car with an anti-roll bar (Figs. 4.3-4.7).

use anyhow::Result;
use ridehold_response::{evaluate, Correlation, RoadExcitation};
use ridehold_road::{Iso8608Class, Road};
use ridehold_vehicle::closed_form::{quarter_car as qc, roll_half_car as rc};
use ridehold_vehicle::{thesis, RollHalfCar, RollHalfCarParameters};

use crate::plot::{chart, svg, Files, Line};
use crate::Artifact;

/// The figures of this chapter, in the order they are written.
pub(crate) fn figures() -> Result<Vec<Artifact>> {
    let mut out = Files::default();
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
    let c_qcm1 = {
        let (ms, mu, kt) = crate::vehicles::table_4_1_corner()?;
        qc::comfort_optimal_damping(ms, mu, kt, 10e3)
    };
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
    out.push(svg(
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
        {
            let (ms, mu, kt) = crate::vehicles::table_4_1_corner()?;
            qc::road_holding_optimal_stiffness(ms, mu, kt)
        },
        {
            let (ms, mu, kt) = crate::vehicles::table_4_1_corner()?;
            qc::road_holding_optimal_damping(ms, mu, kt)
        },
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
    out.push(svg(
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
        out.push(svg(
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
        out.push(svg(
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
        out.push(svg(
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

    Ok(out.0)
}
