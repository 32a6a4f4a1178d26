//! Chapter 2: the ISO 8608 road (Figs. 2.1-2.3) and the Welch estimate of a synthesised profile.

use anyhow::Result;
use ridehold_road::{synthesize, welch_psd, Iso8608Class, Road};

use crate::plot::{chart, log_grid, svg, Files, Line};
use crate::Artifact;

/// The figures of this chapter, in the order they are written.
pub(crate) fn figures() -> Result<Vec<Artifact>> {
    let mut out = Vec::new();
    out.extend(fig_2_1()?);
    out.extend(figs_2_2_and_2_3()?);
    out.extend(road_psd()?);
    Ok(out)
}

/// Fig. 2.1: a class B profile, 100 m.
fn fig_2_1() -> Result<Vec<Artifact>> {
    let mut out = Files::default();

    let road_b = Road::from_class(Iso8608Class::B);
    let p = synthesize(&road_b, 100.0, 0.05, (0.011, 2.83), 1)?;
    let pts: Vec<(f64, f64)> = p
        .heights
        .iter()
        .enumerate()
        .take(2001)
        .map(|(j, h)| (j as f64 * p.dx, 1e3 * h))
        .collect();
    out.push(svg(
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

    Ok(out.0)
}

/// Fig. 2.2 and 2.3: class PSDs of displacement and of its slope.
fn figs_2_2_and_2_3() -> Result<Vec<Artifact>> {
    let mut out = Files::default();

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
    out.push(svg(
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
    out.push(svg(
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

    Ok(out.0)
}

/// Issue 4: the estimated PSD of a long synthesised class B profile on the class lines.
fn road_psd() -> Result<Vec<Artifact>> {
    let mut out = Files::default();

    let road_b = Road::from_class(Iso8608Class::B);
    let ns = log_grid(0.01, 10.0, 60);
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
    out.push(svg(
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

    Ok(out.0)
}
