//! A figure rendered to PNG: the nominal size times the scale, white paper, ink where the
//! curve is, and the title's text drawn in the embedded font (a font that failed to load would
//! leave the title band blank without any error from the renderer).

use resvg::tiny_skia::Pixmap;
use ridehold_plot::{chart, png, register_fonts, Line, PNG_SCALE};

#[test]
fn a_chart_renders_to_a_png_with_its_text() {
    register_fonts().unwrap();
    let line = Line {
        label: "a sine".into(),
        points: (0..200)
            .map(|i| {
                let x = i as f64 / 20.0;
                (x, x.sin())
            })
            .collect(),
        dashed: false,
    };
    let figure = chart(
        "A title in the embedded font",
        "x [m]",
        "y [m]",
        &[line],
        &[],
        false,
        false,
    )
    .unwrap();
    let bytes = png(&figure.svg).unwrap();
    let pixmap = Pixmap::decode_png(&bytes).unwrap();
    // the SVG's nominal size (its width and height attributes) times the scale
    let attribute = |name: &str| -> f32 {
        let start = figure.svg.find(&format!("{name}=\"")).unwrap() + name.len() + 2;
        let len = figure.svg[start..].find('"').unwrap();
        figure.svg[start..start + len].parse().unwrap()
    };
    assert_eq!(
        pixmap.width(),
        (attribute("width") * PNG_SCALE).ceil() as u32
    );
    assert_eq!(
        pixmap.height(),
        (attribute("height") * PNG_SCALE).ceil() as u32
    );
    let (w, h) = (pixmap.width() as usize, pixmap.height() as usize);
    let dark = |x0: usize, x1: usize, y0: usize, y1: usize| -> usize {
        (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let p = pixmap.pixel(x as u32, y as u32).unwrap();
                u16::from(p.red()) + u16::from(p.green()) + u16::from(p.blue()) < 300
            })
            .count()
    };
    // paper: the whole is mostly white, yet not blank
    let all = dark(0, w, 0, h);
    assert!(
        all > w * h / 1000 && all < w * h / 3,
        "{all} dark of {}",
        w * h
    );
    // the title's band (top 8 %, middle third) holds the glyphs' ink
    let title = dark(w / 3, 2 * w / 3, 0, h * 8 / 100);
    assert!(title > 200, "{title} dark pixels in the title band");
}
