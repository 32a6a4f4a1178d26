//! `ridehold report`: one self-contained HTML document, written whole or not at all, and
//! rendered by headless Chromium (Debian's `chromium`) without console errors into a page that
//! is not blank.

mod common;

use std::path::Path;
use std::process::Command;

use common::browser::chromium;
use common::*;

/// Chromium headless on `page` with `flags`; its stderr.
fn headless(browser: &Path, page: &Path, flags: &[String]) -> String {
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .args(flags)
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("chromium runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn the_report_is_self_contained_and_renders_in_a_browser() {
    let dir = std::env::temp_dir().join(format!("ridehold-report-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let page = dir.join("full-car.html");
    let out = run(&["report", &example("full-car"), "-o", page.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    // nothing loaded from outside: no scripts, links or sources, and no address but the SVG
    // namespace
    for forbidden in ["<script", "<link", "src=", "<img", "@import", "url("] {
        assert!(!html.contains(forbidden), "{forbidden}");
    }
    let addresses = html.matches("http").count();
    let namespaces = html.matches("http://www.w3.org/").count();
    assert_eq!(
        addresses, namespaces,
        "an address other than an SVG namespace"
    );
    for part in [
        "Vibration modes",
        "front axle tramp",
        "lift-off",
        "Output spectra",
        "<svg",
        "road holding (J2)",
        "comfort weight w",
        "Road-holding optimum over speed",
        "front.anti_roll_bar_stiffness",
    ] {
        assert!(html.contains(part), "{part}");
    }
    // a report that cannot be written: one line, nothing half-written
    let missing = dir.join("no-such-dir").join("r.html");
    fails(
        run(&[
            "report",
            &example("full-car"),
            "-o",
            missing.to_str().unwrap(),
        ]),
        "--output",
    );
    assert!(!dir.join("no-such-dir").exists());

    let Some(browser) = chromium() else {
        eprintln!("no chromium on PATH: the browser checks did not run");
        return;
    };
    let blank = dir.join("blank.html");
    std::fs::write(&blank, "<!DOCTYPE html><html><body></body></html>").unwrap();
    let shot = |page: &Path, png: &Path| -> f64 {
        let size = format!("--screenshot={}", png.display());
        let log = headless(&browser, page, &["--window-size=1000,3000".into(), size]);
        let errors: Vec<&str> = log
            .lines()
            .filter(|l| l.contains("CONSOLE") && l.to_lowercase().contains("error"))
            .collect();
        assert!(
            errors.is_empty(),
            "console errors on {}: {errors:?}",
            page.display()
        );
        std::fs::metadata(png).unwrap().len() as f64
    };
    let report_png = shot(&page, &dir.join("report.png"));
    let blank_png = shot(&blank, &dir.join("blank.png"));
    // a PNG compresses a blank page to almost nothing; tables, text and figures do not
    assert!(
        report_png > 20.0 * blank_png,
        "the screenshot looks blank: {report_png} bytes against {blank_png} for an empty page"
    );
    // and it prints: Chromium's print to PDF of the page
    let pdf = dir.join("report.pdf");
    headless(
        &browser,
        &page,
        &[format!("--print-to-pdf={}", pdf.display())],
    );
    let bytes = std::fs::read(&pdf).unwrap();
    assert!(
        bytes.starts_with(b"%PDF") && bytes.len() > 20_000,
        "{} bytes",
        bytes.len()
    );
    let _ = std::fs::remove_dir_all(&dir);
}
