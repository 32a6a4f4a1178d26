//! Results beyond the thesis: the constrained comfort / road-holding front (issue 13) and the
//! full car (issue 11, `full_car.rs`).

use anyhow::{Context, Result};
use ridehold_optim::{pareto_front, Bounds, Constraint, Options, ParetoPoint};
use ridehold_response::{Correlation, Index};
use ridehold_vehicle::thesis;

use crate::plot::{chart, Line};
use crate::vehicles::class_b;
use crate::Artifact;

/// RMS travel limit of the constrained front \[m\]: 3 sigma = 21 mm within a bump-stop clearance
/// of about 25 mm, a compact car's.
const TRAVEL_LIMIT: f64 = 0.007;
/// Points on each front.
const POINTS: usize = 16;
/// The softest spring either front may take [N/m]: 0.1 N/mm, far below any real suspension
/// spring, keeps the free front's comfort end (which runs to soft springs) where the static
/// response $K^{-1}F_r$ is accurate enough to certify the road terms (a spring of 3e-4 N/m
/// against tyres of 1.5e5 N/m is refused, and the front's last points then depend on where the
/// refusals begin).
const SOFTEST_SPRING: f64 = 100.0;

/// `fig-constrained-pareto.svg`, its CSV and `beyond-thesis.md`.
pub fn all() -> Result<Vec<Artifact>> {
    let car = thesis::table_5_2_road_holding()?;
    let road = class_b(25.0, Correlation::Delayed)?;
    let mut options = Options::new(Index::RoadHolding);
    options.bounds = ["front.spring_stiffness", "rear.spring_stiffness"]
        .iter()
        .map(|n| {
            let bound = Bounds {
                min: Some(SOFTEST_SPRING),
                max: None,
            };
            (n.to_string(), bound)
        })
        .collect();
    let free = pareto_front(&car, &road, &options, POINTS)
        .context("while computing the unconstrained front")?;
    let mut limited = options.clone();
    limited.constraints = vec![
        Constraint::new(&car, "suspension_deflection.front", TRAVEL_LIMIT)?,
        Constraint::new(&car, "suspension_deflection.rear", TRAVEL_LIMIT)?,
    ];
    let constrained = pareto_front(&car, &road, &limited, POINTS)
        .context("while computing the constrained front")?;
    let line = |label: &str, front: &[ParetoPoint], dashed: bool| Line {
        label: label.to_string(),
        points: front.iter().map(|p| (p.j1, p.j2)).collect(),
        dashed,
    };
    let svg = chart(
        "Table 5.2 car, class B at 25 m/s: comfort / road-holding fronts",
        "J1 [m/s^2]",
        "J2 [N]",
        &[
            line("no travel limit", &free, true),
            line(
                &format!("RMS travel <= {} mm at both axles", 1e3 * TRAVEL_LIMIT),
                &constrained,
                false,
            ),
        ],
        &[],
        false,
        false,
    )?;
    let mut csv = String::from(
        "front,weight,j1,j2,front.spring_stiffness,front.damping,rear.spring_stiffness,rear.damping,suspension_deflection.front,suspension_deflection.rear\n",
    );
    for (name, front) in [("free", &free), ("travel-limited", &constrained)] {
        for p in front.iter() {
            let values: Vec<String> = p
                .parameters
                .iter()
                .map(|(_, v)| format!("{v:.6e}"))
                .collect();
            csv += &format!(
                "{name},{:.4},{:.9},{:.6},{},{:.9},{:.9}\n",
                p.weight,
                p.j1,
                p.j2,
                values.join(","),
                p.design.wheels[0].suspension_deflection_rms,
                p.design.wheels[1].suspension_deflection_rms
            );
        }
    }
    let best_free = free.iter().map(|p| p.j1).fold(f64::INFINITY, f64::min);
    let best_limited = constrained
        .iter()
        .map(|p| p.j1)
        .fold(f64::INFINITY, f64::min);
    let max_travel = |front: &[ParetoPoint]| {
        front
            .iter()
            .flat_map(|p| p.design.wheels.iter().map(|w| w.suspension_deflection_rms))
            .fold(0.0f64, f64::max)
    };
    let (full_car_artifacts, full_car_md) =
        crate::full_car::all().context("while computing the full-car studies")?;
    let (iso_artifacts, iso_md) =
        crate::iso::all().context("while computing the ISO 2631-1 studies")?;
    let md = format!(
        "{header}# Beyond the thesis\n\n\
         ## The constrained comfort / road-holding front\n\n\
         ![constrained front](fig-constrained-pareto.svg) ([csv](constrained-pareto.csv))\n\n\
         The Table 5.2 car on a class B road at 25 m/s with the wheelbase delay, all four springs \
         and dampers free, {POINTS} weights of the normalised sum $wJ_1/r_1 + (1 - w)J_2/r_2$ \
         (`ridehold pareto`), springs of at least {softest:.0} N/m. Without a travel limit the \
         comfort end of the front runs to soft springs: its best $J_1$ = {best_free:.4} m/s$^2$ needs an RMS travel of up to \
         {free_travel:.1} mm. With the RMS travel at both axles limited to {limit:.0} mm \
         (3 sigma = {three:.0} mm, inside a 25 mm bump-stop clearance), by the augmented \
         Lagrangian of `ridehold-optim` with exact gradients of every output, the best $J_1$ is \
         {best_limited:.4} m/s$^2$ ({penalty:+.1} %) and no point exceeds {limited_travel:.3} mm. \
         At the road-holding end ($w = 0$) the limit is inactive (RMS travel {end_travel:.2} mm) \
         and the two fronts' $J_2$ differ by {end_diff:.1e} relative.\n",
        header = crate::report::MD_HEADER,
        free_travel = 1e3 * max_travel(&free),
        limit = 1e3 * TRAVEL_LIMIT,
        softest = SOFTEST_SPRING,
        three = 3e3 * TRAVEL_LIMIT,
        penalty = 100.0 * (best_limited / best_free - 1.0),
        limited_travel = 1e3 * max_travel(&constrained),
        end_travel = 1e3
            * free[0]
                .design
                .wheels
                .iter()
                .map(|w| w.suspension_deflection_rms)
                .fold(0.0f64, f64::max),
        end_diff = (constrained[0].j2 / free[0].j2 - 1.0).abs(),
    ) + "\n"
        + &full_car_md
        + "\n"
        + &iso_md;
    let mut out = full_car_artifacts;
    out.extend(iso_artifacts);
    out.extend(vec![
        Artifact {
            name: "fig-constrained-pareto.svg".into(),
            contents: svg.svg.into(),
        },
        Artifact {
            name: "constrained-pareto.csv".into(),
            contents: csv.into(),
        },
        Artifact {
            name: "beyond-thesis.md".into(),
            contents: md.into(),
        },
    ]);
    Ok(out)
}
