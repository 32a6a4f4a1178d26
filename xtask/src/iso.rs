//! ISO 2631-1 weighted comfort and roads beyond the white velocity (issue 12): the weighting
//! curves against the standard's printed values, the Table 5.2 car's comfort dampers for $J_1$
//! against those for the weighted total (`comfort-iso2631`, L-BFGS with exact gradients,
//! checked by a refined grid), and $J_1$, $J_2$ of the bundled cars against the road's
//! waviness.

use anyhow::{Context, Result};
use ridehold_optim::{optimise, Options};
use ridehold_response::{evaluate, iso2631, Correlation, Index, RoadShape, Weighting};
use ridehold_vehicle::{thesis, FullCar, Vehicle, VehicleModel};

use crate::heat_map::{heat_map, linspace, MapStyle};
use crate::plot::FigureFiles;
use crate::plot::{chart, Line};
use crate::vehicles::class_b;
use crate::Artifact;

/// ISO 2631-1:1997 Table 3 values quoted in issue 12: (weighting, f \[Hz\], |W|).
const TABLE: [(Weighting, f64, f64); 5] = [
    (Weighting::Wk, 1.0, 0.482),
    (Weighting::Wk, 4.0, 0.967),
    (Weighting::Wk, 8.0, 1.036),
    (Weighting::Wd, 1.0, 1.011),
    (Weighting::Wd, 4.0, 0.512),
];
/// Points per axis of the coarse damper grid, and of the refinement around its minimum.
const COARSE: usize = 21;
const FINE: usize = 11;

/// The figures, their CSVs and the section of `beyond-thesis.md`.
pub fn all() -> Result<(Vec<Artifact>, String)> {
    let mut artifacts = Vec::new();

    // 1. the weighting curves
    let freqs: Vec<f64> = (0..=300)
        .map(|i| 10f64.powf(-1.0 + 3.0 * i as f64 / 300.0))
        .collect();
    let curve =
        |w: Weighting| -> Vec<(f64, f64)> { freqs.iter().map(|&f| (f, w.magnitude(f))).collect() };
    let markers: Vec<(String, (f64, f64))> = TABLE
        .iter()
        .map(|(w, f, v)| (format!("{w:?} {v} (ISO 2631-1 Table 3)"), (*f, *v)))
        .collect();
    let fig = chart(
        "ISO 2631-1 frequency weightings, as realised in the state",
        "frequency f [Hz]",
        "|W(i 2 pi f)|",
        &[
            Line {
                label: "Wk (vertical)".into(),
                points: curve(Weighting::Wk),
                dashed: false,
            },
            Line {
                label: "Wd (horizontal)".into(),
                points: curve(Weighting::Wd),
                dashed: true,
            },
        ],
        &markers,
        true,
        true,
    )?;
    artifacts.extend(fig.artifacts("fig-iso2631-weightings.svg"));
    let worst_table = TABLE
        .iter()
        .map(|(w, f, v)| (w.magnitude(*f) - v).abs())
        .fold(0.0f64, f64::max);

    // 2. comfort dampers of the Table 5.2 car: J1 against the ISO total
    let car = thesis::table_5_2_road_holding()?;
    let road = class_b(25.0, Correlation::Delayed)?;
    let names = ["front.damping", "rear.damping"];
    let mut opts = Options::new(Index::Comfort);
    opts.vary = Some(names.iter().map(|s| s.to_string()).collect());
    let j1_best = optimise(&car, &road, &opts).context("while optimising the dampers for J1")?;
    let (cf, cr) = (j1_best.parameters[0].1, j1_best.parameters[1].1);
    let total = |f: f64, r: f64| -> Result<f64> {
        let v = car
            .with_parameter(names[0], f)?
            .with_parameter(names[1], r)?;
        Ok(iso2631(&v, &road)?.total)
    };
    // a uniform grid of 0.3 to 3 times the J1 optimum, then a finer one around its minimum
    let ratios = linspace(0.3, 3.0, COARSE);
    let mut values = Vec::with_capacity(COARSE * COARSE);
    for &ry in &ratios {
        for &rx in &ratios {
            values.push(total(rx * cf, ry * cr)?);
        }
    }
    let (k, _) =
        values.iter().enumerate().fold(
            (0, f64::INFINITY),
            |b, (i, &v)| if v < b.1 { (i, v) } else { b },
        );
    let step = (3.0 - 0.3) / (COARSE - 1) as f64;
    let (cx, cy) = (ratios[k % COARSE], ratios[k / COARSE]);
    let fine = |c: f64| -> Vec<f64> { linspace((c - step).max(0.05), c + step, FINE) };
    let (fx, fy) = (fine(cx), fine(cy));
    let mut best = (f64::INFINITY, 1.0, 1.0);
    for &ry in &fy {
        for &rx in &fx {
            let v = total(rx * cf, ry * cr)?;
            if v < best.0 {
                best = (v, rx, ry);
            }
        }
    }
    // the refined grid's spacing, as a fraction of the J1-optimal dampers
    let resolution = 100.0 * 2.0 * step / (FINE - 1) as f64;
    // the objective itself: L-BFGS on the ISO total with the composed engine's exact gradients
    let mut iso_opts = Options::new(Index::ComfortIso2631);
    iso_opts.vary = opts.vary.clone();
    let iso_best = optimise(&car, &road, &iso_opts)
        .context("while optimising the dampers for the ISO total")?;
    let (of, or) = (iso_best.parameters[0].1, iso_best.parameters[1].1);
    if !(iso_best.converged && iso_best.j <= best.0 * (1.0 + 1e-9)) {
        anyhow::bail!(
            "the comfort-iso2631 optimum ({of}, {or}: {}) is not below the grid's minimum {}",
            iso_best.j,
            best.0
        );
    }
    let at_j1 = total(cf, cr)?;
    let fig = heat_map(
        "Table 5.2 car, class B at 25 m/s: ISO 2631-1 total / minimum over the two dampers",
        "c_f / c_f,J1-optimal",
        "c_r / c_r,J1-optimal",
        &ratios,
        &ratios,
        &values,
        Some((best.1, best.2)),
        Some((1.0, 1.0)),
        &MapStyle {
            levels: vec![1.005, 1.01, 1.02, 1.05, 1.1, 1.25],
            grey_top: 1.5,
            overlay: None,
            reference_label: "J1 optimum",
        },
    )?;
    artifacts.extend(fig.artifacts("fig-iso2631-dampers.svg"));

    let md = format!(
        "## ISO 2631-1 weighted comfort\n\n\
         ![weightings](fig-iso2631-weightings.svg) ([csv](fig-iso2631-weightings.csv))\n\n\
         $W_k$ and $W_d$ as the engine realises them (ISO 2631-1 Annex A sections in the \
         state): the standard's printed values (Table 3, as quoted in issue 12) are met to \
         {worst_table:.1e}, within their three digits.\n\n\
         ![dampers](fig-iso2631-dampers.svg) ([csv](fig-iso2631-dampers.csv))\n\n\
         The Table 5.2 car's comfort dampers at 25 m/s on class B, delayed. The $J_1$ optimum \
         (L-BFGS, exact gradients) is $c_f$ = {cf:.1} N s/m, $c_r$ = {cr:.1} N s/m, where the \
         ISO 2631-1 total is {at_j1:.5} m/s$^2$. The total's own minimum, from a \
         {COARSE} x {COARSE} grid over 0.3-3 times those values refined by an \
         {FINE} x {FINE} one (spacing {resolution:.1} % of them), is at $c_f$ = {bf:.1} N s/m \
         ({rf:+.1} %), $c_r$ = {br:.1} N s/m ({rr:+.1} %), where the total is {bt:.5} m/s$^2$, \
         {gain:.2} % lower. {why} What a designer tunes for $J_1$ is not what ISO 2631-1 rates \
         best.\n\n\
         The objective `comfort-iso2631` (L-BFGS, exact adjoint gradients of the composed state, \
         {iters} iterations, {evals} evaluations) finds $c_f$ = {of:.1} N s/m ({orf:+.1} % from \
         the $J_1$ optimum), $c_r$ = {or:.1} N s/m ({orr:+.1} %), total {oj:.6} m/s$^2$: within \
         the refined grid's spacing of its minimum, and {below:.2e} below it.\n",
        iters = iso_best.iterations,
        evals = iso_best.evaluations,
        orf = 100.0 * (of / cf - 1.0),
        orr = 100.0 * (or / cr - 1.0),
        oj = iso_best.j,
        below = 1.0 - iso_best.j / best.0,
        why = if best.1 < 1.0 && best.2 < 1.0 {
            "Softer: $W_k$ weighs the body mode near 1 Hz by about half and the 4-8 Hz band \
             fully, so less damping of the body mode buys less transmission where the weighting \
             counts."
        } else {
            "The weighting moves the balance between the body mode (weighed by about half) and \
             the 4-8 Hz band (weighed fully)."
        },
        bf = best.1 * cf,
        br = best.2 * cr,
        rf = 100.0 * (best.1 - 1.0),
        rr = 100.0 * (best.2 - 1.0),
        bt = best.0,
        gain = 100.0 * (1.0 - best.0 / at_j1),
    );
    let (wav_artifacts, wav_md) = waviness()?;
    artifacts.extend(wav_artifacts);
    Ok((artifacts, md + "\n" + &wav_md))
}

/// Waviness from 1.5 to 3.5 (ISO 8608's $w$; 2 is the classes' white velocity).
const WAVINESS: (f64, f64, usize) = (1.5, 3.5, 21);

/// The cut-off of the waviness study \[cycle/m\]: ISO 8608's fitted band starts at 0.011. Without
/// one the full car's warp (a road-height difference on one track) has no stationary variance
/// for $w \ge 3$.
const CUTOFF: f64 = 0.011;

/// $J_1$ and $J_2$ of the bundled cars against the waviness, relative to $w = 2$, all with the
/// cut-off [`CUTOFF`]: the spectral route (error control $10^{-7}$) at every $w \ne 2$, the
/// composed covariance (road heights as Ornstein-Uhlenbeck states) at $w = 2$.
fn waviness() -> Result<(Vec<Artifact>, String)> {
    let cars: Vec<(&str, Vehicle)> = vec![
        (
            "quarter car (Sec. 3.5)",
            thesis::section_3_5(16e3, 1200.0)?.into(),
        ),
        (
            "roll car (Table 4.1)",
            thesis::table_4_1(20e3, 1500.0, 8e3)?.into(),
        ),
        (
            "pitch car (Table 5.2)",
            thesis::table_5_2_road_holding()?.into(),
        ),
        ("full car (example)", FullCar::example().into()),
    ];
    let (lo, hi, count) = WAVINESS;
    let ws: Vec<f64> = (0..count)
        .map(|i| lo + (hi - lo) * i as f64 / (count - 1) as f64)
        .collect();
    let mut j1_lines = Vec::new();
    let mut j2_lines = Vec::new();
    let mut rows = Vec::new();
    for (k, (name, car)) in cars.iter().enumerate() {
        let base = class_b(25.0, Correlation::Delayed)?;
        let white = evaluate(car, &base.with_shape(RoadShape::new(2.0, CUTOFF)?))?;
        let mut p1 = Vec::new();
        let mut p2 = Vec::new();
        for &w in &ws {
            let ex = base.with_shape(RoadShape::new(w, CUTOFF)?);
            let r = evaluate(car, &ex).with_context(|| format!("{name} at waviness {w}"))?;
            p1.push((w, r.j1 / white.j1));
            p2.push((w, r.j2 / white.j2));
        }
        let at = |p: &[(f64, f64)], w: f64| {
            p.iter()
                .find(|q| (q.0 - w).abs() < 1e-9)
                .map_or(f64::NAN, |q| q.1)
        };
        rows.push(format!(
            "| {name} | {:.4} | {:.4} | {:.4} | {:.4} |",
            at(&p1, 1.5),
            at(&p1, 3.5),
            at(&p2, 1.5),
            at(&p2, 3.5)
        ));
        j1_lines.push(Line {
            label: (*name).into(),
            points: p1,
            dashed: k % 2 == 1,
        });
        j2_lines.push(Line {
            label: (*name).into(),
            points: p2,
            dashed: k % 2 == 1,
        });
    }
    let mut artifacts = Vec::new();
    for (file, what, lines) in [
        ("fig-waviness-j1.svg", "J1", &j1_lines),
        ("fig-waviness-j2.svg", "J2", &j2_lines),
    ] {
        let fig = chart(
            &format!("{what} against the road's waviness, class B at 25 m/s (relative to w = 2)"),
            "waviness w",
            &format!("{what}(w) / {what}(2)"),
            lines,
            &[],
            false,
            false,
        )?;
        artifacts.extend(fig.artifacts(file));
    }
    let md = format!(
        "## Roads beyond the white velocity: the waviness\n\n\
         ![J1](fig-waviness-j1.svg) ([csv](fig-waviness-j1.csv)) \
         ![J2](fig-waviness-j2.svg) ([csv](fig-waviness-j2.csv))\n\n\
         $G_d(n) = G_d(n_0)\\,(n_0^2/(n^2 + n_c^2))^{{w/2}}$ with the class's $G_d(n_0)$ and \
         the cut-off $n_c$ = {CUTOFF} cycle/m where ISO 8608's fitted band starts (class B, \
         25 m/s, delayed inputs): at every $w \\ne 2$ the spectral route with its error control \
         to $10^{{-7}}$, at $w = 2$ the composed covariance, the reference of each curve. \
         Without a cut-off the full car's warp has no stationary variance from $w = 3$ on. All spectra cross at $n_0$ = 0.1 cycle/m (2.5 Hz at 25 m/s): \
         a larger $w$ moves road energy below $n_0$, where the body mode (about 1-1.5 Hz) lies, \
         and takes it from above, where the wheel hop (about 10 Hz) and the tyre loads lie.\n\n\
         | car | J1(1.5)/J1(2) | J1(3.5)/J1(2) | J2(1.5)/J2(2) | J2(3.5)/J2(2) |\n\
         |---|---|---|---|---|\n{}\n",
        rows.join("\n")
    );
    Ok((artifacts, md))
}
