//! Plot primitives of the reproduction: line charts, heat maps with marching-squares contours,
//! the embedded font and the axis helpers. Text uses the embedded DejaVu Sans (via ab_glyph), so
//! the files are identical on every machine.

use anyhow::{anyhow, Result};
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

use crate::Artifact;

const FONT: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");
pub(crate) const SIZE: (u32, u32) = (800, 520);
pub(crate) const COLOURS: [RGBColor; 8] = [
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
pub(crate) fn tick_label(v: f64, log: bool) -> String {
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

pub(crate) fn svg(name: &str, contents: String) -> Artifact {
    Artifact {
        name: name.to_string(),
        contents,
    }
}

pub(crate) fn log_grid(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a * (b / a).powf(i as f64 / (n - 1) as f64))
        .collect()
}

/// Registers the embedded font as plotters' "sans-serif" (idempotent).
pub(crate) fn register_fonts() -> Result<()> {
    register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| anyhow!("the embedded font is invalid"))
}

/// Contour levels of $J/J_\min$.
pub(crate) const LEVELS: [f64; 7] = [1.005, 1.01, 1.02, 1.05, 1.1, 1.25, 1.5];
/// Contour colours, warm near the minimum and cool far from it: an ordered sequence, which the
/// line-chart palette of `figures` is not.
pub(crate) const LEVEL_COLOURS: [RGBColor; 7] = [
    RGBColor(214, 39, 40),
    RGBColor(255, 127, 14),
    RGBColor(188, 189, 34),
    RGBColor(44, 160, 44),
    RGBColor(23, 190, 207),
    RGBColor(31, 119, 180),
    RGBColor(148, 103, 189),
];

/// A map of `values` (row-major in `ys`, then `xs`) as grey levels of $J/J_\min$ with contours.
#[allow(clippy::too_many_arguments)]
pub(crate) fn heat_map(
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
pub(crate) struct MapStyle {
    pub(crate) levels: Vec<f64>,
    pub(crate) grey_top: f64,
    pub(crate) overlay: Option<(String, Vec<(f64, f64)>)>,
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
pub(crate) fn contour(xs: &[f64], ys: &[f64], z: &[f64], level: f64) -> Vec<(Point, Point)> {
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

pub(crate) fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}
