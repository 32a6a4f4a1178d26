//! # ridehold-plot: the figures of ridehold
//!
//! Line charts with labelled, optionally logarithmic axes, the legend in the corner with the
//! least data and marker labels moved apart; the drawing primitives the reproduction's heat
//! maps build on; the embedded font. Text uses the embedded DejaVu Sans (through ab_glyph), so
//! a figure is the same file on every machine. Used by `cargo xtask reproduce` and by the
//! command line (`ridehold spectrum --plot`).
//!
//! ```
//! use ridehold_plot::{chart, register_fonts, Line};
//!
//! register_fonts()?;
//! let line = Line { label: "y = x^2".into(), points: (1..10).map(|i| (i as f64, (i * i) as f64)).collect(), dashed: false };
//! let figure = chart("title", "x", "y", &[line], &[], false, true)?;
//! assert!(figure.svg.starts_with("<svg") && figure.csv.starts_with("series,x,y"));
//! # Ok::<(), ridehold_plot::PlotError>(())
//! ```

use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

/// A figure that could not be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("plotting: {0}")]
pub struct PlotError(pub String);

/// The result of a drawing.
pub type Result<T> = std::result::Result<T, PlotError>;

const FONT: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");
/// A figure's nominal size \[px\].
pub const SIZE: (u32, u32) = (800, 520);
/// The lines' colours, in order (matplotlib's tab10).
pub const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(80, 80, 80),
];

/// A drawing backend's error as a [`PlotError`].
pub fn err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError(format!("{e:?}"))
}

/// A point in data coordinates.
pub type Point = (f64, f64);

/// One line of a figure: label, points, dashed.
pub struct Line {
    /// The legend's entry (none when empty).
    pub label: String,
    /// The points, in data coordinates.
    pub points: Vec<(f64, f64)>,
    /// Dashed instead of solid.
    pub dashed: bool,
}

/// Drawing resolution: every figure is drawn at `S` times its nominal size and declared at the
/// nominal size (`viewBox`), so that lines and markers sit on quarter pixels, not on the integer
/// pixels of plotters' SVG backend (smooth curves instead of jagged ones).
pub const S: i32 = 4;

/// `v` nominal pixels at the drawing resolution.
pub fn px(v: i32) -> i32 {
    v * S
}

/// The drawing area of a figure at the drawing resolution.
pub fn canvas(svg: &mut String) -> DrawingArea<SVGBackend<'_>, plotters::coord::Shift> {
    SVGBackend::with_string(svg, (SIZE.0 * S as u32, SIZE.1 * S as u32)).into_drawing_area()
}

/// Declares the drawing at its nominal size: `width`/`height` of [`SIZE`], the `viewBox` of the
/// drawing resolution.
pub fn nominal(svg: String) -> String {
    let (w, h) = (SIZE.0 * S as u32, SIZE.1 * S as u32);
    svg.replacen(
        &format!("width=\"{w}\" height=\"{h}\""),
        &format!("width=\"{}\" height=\"{}\"", SIZE.0, SIZE.1),
        1,
    )
}

/// A figure: its SVG and the data it draws as CSV, written beside it.
pub struct Figure {
    /// The SVG document.
    pub svg: String,
    /// The data drawn, one row per point.
    pub csv: String,
}

/// A CSV cell: commas and quotes would break the columns.
pub fn cell(text: &str) -> String {
    text.replace([',', '"'], ";")
}

/// Which corner of the plot holds the fewest points of `points` (in data coordinates, mapped to
/// the unit square): where the legend covers the least data.
fn emptiest_corner(
    points: &[(f64, f64)],
    x: (f64, f64),
    y: (f64, f64),
    log: (bool, bool),
) -> SeriesLabelPosition {
    let unit = |v: f64, (a, b): (f64, f64), log: bool| {
        if log {
            (v.max(1e-300).ln() - a.max(1e-300).ln()) / (b.max(1e-300).ln() - a.max(1e-300).ln())
        } else {
            (v - a) / (b - a)
        }
    };
    let corners = [
        (SeriesLabelPosition::UpperRight, (0.55, 1.0), (0.6, 1.0)),
        (SeriesLabelPosition::UpperLeft, (0.0, 0.45), (0.6, 1.0)),
        (SeriesLabelPosition::LowerRight, (0.55, 1.0), (0.0, 0.4)),
        (SeriesLabelPosition::LowerLeft, (0.0, 0.45), (0.0, 0.4)),
    ];
    let mut best = (SeriesLabelPosition::UpperRight, usize::MAX);
    for (pos, (x0, x1), (y0, y1)) in corners {
        let count = points
            .iter()
            .filter(|p| {
                let (u, v) = (unit(p.0, x, log.0), unit(p.1, y, log.1));
                u >= x0 && u <= x1 && v >= y0 && v <= y1
            })
            .count();
        if count < best.1 {
            best = (pos, count);
        }
    }
    best.0
}

/// A line chart with labelled axes, optional log axes and a legend in the corner with the
/// least data; dashed lines have dashed legend entries; marker labels that would overprint are
/// moved apart. Returns the SVG and the data as CSV (`series,x,y`).
pub fn chart(
    title: &str,
    x_label: &str,
    y_label: &str,
    lines: &[Line],
    markers: &[(String, (f64, f64))],
    log_x: bool,
    log_y: bool,
) -> Result<Figure> {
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
    let legend_at = emptiest_corner(&all, (x0, x1), (y0, y1), (log_x, log_y));
    // marker labels in nominal pixels of the plot (about 700 x 420): markers closer than 4 px
    // share one label; each label takes the first of eight places around its marker that
    // overlaps no label placed before it
    let to_px = |p: (f64, f64)| {
        let u = if log_x {
            (p.0 / x0).ln() / (x1 / x0).ln()
        } else {
            (p.0 - x0) / (x1 - x0)
        };
        let v = if log_y {
            (p.1 / y0).ln() / (y1 / y0).ln()
        } else {
            (p.1 - y0) / (y1 - y0)
        };
        (700.0 * u, 420.0 * (1.0 - v))
    };
    // (label, data point, nominal pixel position)
    let mut groups: Vec<(String, Point, Point)> = Vec::new();
    for (label, p) in markers {
        let q = to_px(*p);
        match groups
            .iter_mut()
            .find(|g| (g.2 .0 - q.0).hypot(g.2 .1 - q.1) < 4.0)
        {
            Some(g) if !g.0.split(" / ").any(|l| l == label) => g.0 = format!("{} / {label}", g.0),
            Some(_) => {}
            None => groups.push((label.clone(), *p, q)),
        }
    }
    let mut placed: Vec<(f64, f64, f64, f64)> = Vec::new();
    let mut label_offsets = Vec::with_capacity(groups.len());
    for (label, _, q) in &groups {
        let w = 7.0 * label.chars().count() as f64 + 4.0;
        let h = 14.0;
        let candidates = [
            (9.0, -16.0),
            (9.0, 6.0),
            (-9.0 - w, -16.0),
            (-9.0 - w, 6.0),
            (9.0, -32.0),
            (9.0, 22.0),
            (-9.0 - w, -32.0),
            (-9.0 - w, 22.0),
        ];
        let free = |(ox, oy): (f64, f64)| {
            let (l, t) = (q.0 + ox, q.1 + oy);
            placed
                .iter()
                .all(|&(pl, pt, pw, ph)| l + w <= pl || pl + pw <= l || t + h <= pt || pt + ph <= t)
        };
        let off = candidates
            .iter()
            .copied()
            .find(|&c| free(c))
            .unwrap_or(candidates[0]);
        placed.push((q.0 + off.0, q.1 + off.1, w, h));
        label_offsets.push((off.0.round() as i32, off.1.round() as i32));
    }
    let mut svg = String::new();
    {
        let root = canvas(&mut svg);
        root.fill(&WHITE).map_err(err)?;
        macro_rules! draw {
            ($xr:expr, $yr:expr) => {{
                let mut c = ChartBuilder::on(&root)
                    .caption(title, ("sans-serif", px(20)))
                    .margin(px(12))
                    .x_label_area_size(px(45))
                    .y_label_area_size(px(70))
                    .build_cartesian_2d($xr, $yr)
                    .map_err(err)?;
                let y_fmt = |v: &f64| tick_label(*v, log_y);
                let x_fmt = |v: &f64| tick_label(*v, log_x);
                c.configure_mesh()
                    .y_label_formatter(&y_fmt)
                    .x_label_formatter(&x_fmt)
                    .x_desc(x_label)
                    .y_desc(y_label)
                    .label_style(("sans-serif", px(13)))
                    .axis_desc_style(("sans-serif", px(15)))
                    .bold_line_style(BLACK.mix(0.12).stroke_width(S as u32))
                    .light_line_style(BLACK.mix(0.05).stroke_width(S as u32))
                    .axis_style(BLACK.stroke_width(S as u32))
                    .draw()
                    .map_err(err)?;
                for (i, l) in lines.iter().enumerate() {
                    let colour = COLOURS[i % COLOURS.len()];
                    let style = ShapeStyle::from(&colour).stroke_width(2 * S as u32);
                    let thin = ShapeStyle::from(&colour).stroke_width(2 * S as u32);
                    let anno = if l.dashed {
                        c.draw_series(DashedLineSeries::new(
                            l.points.iter().copied(),
                            px(8),
                            px(5),
                            style,
                        ))
                        .map_err(err)?
                    } else {
                        c.draw_series(LineSeries::new(l.points.iter().copied(), style))
                            .map_err(err)?
                    };
                    let dashed = l.dashed;
                    // the legend swatch: two dashes for a dashed line, one stroke otherwise
                    let gap = if dashed { px(13) } else { px(8) };
                    anno.label(l.label.as_str()).legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + PathElement::new(vec![(0, 0), (px(8), 0)], thin)
                            + PathElement::new(vec![(gap, 0), (px(21), 0)], thin)
                    });
                }
                for (_, p) in markers {
                    let dot = EmptyElement::at(*p) + Circle::new((0, 0), px(5), BLACK.filled());
                    c.draw_series(std::iter::once(dot)).map_err(err)?;
                }
                for ((label, p, _), (ox, oy)) in groups.iter().zip(&label_offsets) {
                    let text = EmptyElement::at(*p)
                        + Text::new(label.clone(), (px(*ox), px(*oy)), ("sans-serif", px(12)));
                    c.draw_series(std::iter::once(text)).map_err(err)?;
                }
                if lines.iter().any(|l| !l.label.is_empty()) {
                    c.configure_series_labels()
                        .position(legend_at)
                        .margin(px(8))
                        .legend_area_size(px(26))
                        .background_style(WHITE.mix(0.85))
                        .border_style(BLACK.stroke_width(S as u32))
                        .label_font(("sans-serif", px(13)))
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
    let mut csv = format!("series,{},{}\n", cell(x_label), cell(y_label));
    for l in lines {
        for (x, y) in &l.points {
            csv += &format!(
                "{},{x:e},{y:e}\n",
                cell(if l.label.is_empty() { "line" } else { &l.label })
            );
        }
    }
    for (label, (x, y)) in markers {
        csv += &format!("marker: {},{x:e},{y:e}\n", cell(label));
    }
    Ok(Figure {
        svg: nominal(svg),
        csv,
    })
}

/// Tick labels: powers of ten as `1e-5` on log axes, up to four significant digits otherwise.
pub fn tick_label(v: f64, log: bool) -> String {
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

/// `n` points from `a` to `b`, evenly spaced on a log scale.
pub fn log_grid(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a * (b / a).powf(i as f64 / (n - 1) as f64))
        .collect()
}

/// Registers the embedded font as plotters' "sans-serif" (idempotent).
pub fn register_fonts() -> Result<()> {
    register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| PlotError("the embedded font is invalid".into()))
}

/// Pixels per SVG unit of [`png`]: a figure of nominal width 800 becomes 1600 pixels wide, about
/// 300 dpi over a 13.5 cm column.
pub const PNG_SCALE: f32 = 2.0;

/// `svg` (a figure of this crate) rendered to PNG at [`PNG_SCALE`] by resvg, its text in the
/// embedded font as the SVG's metrics were measured in (no system font is consulted, so the
/// pixels are the same on every machine).
///
/// # Errors
/// [`PlotError`] for an SVG that does not parse or an empty or oversized canvas.
pub fn png(svg: &str) -> Result<Vec<u8>> {
    use resvg::{tiny_skia, usvg};
    let mut fonts = usvg::fontdb::Database::new();
    fonts.load_font_data(FONT.to_vec());
    fonts.set_sans_serif_family("DejaVu Sans");
    let options = usvg::Options {
        fontdb: std::sync::Arc::new(fonts),
        font_family: "DejaVu Sans".into(),
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_str(svg, &options)
        .map_err(|e| PlotError(format!("the figure's SVG does not parse: {e}")))?;
    let size = tree.size();
    let (width, height) = (
        (size.width() * PNG_SCALE).ceil() as u32,
        (size.height() * PNG_SCALE).ceil() as u32,
    );
    let mut pixmap = tiny_skia::Pixmap::new(width, height)
        .ok_or_else(|| PlotError(format!("a canvas of {width} x {height} pixels")))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(PNG_SCALE, PNG_SCALE),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| PlotError(format!("the PNG encoder failed: {e}")))
}
