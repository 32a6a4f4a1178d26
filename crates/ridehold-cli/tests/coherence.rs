//! Issue 32.1 end to end: `[road] coherence` and `coherence_corner` on the full car and the
//! roll half car, reported by `eval --json`, and every bad input refused in one line.

mod common;

use common::*;

/// The bundled file `part` with extra `[road]` lines.
fn with_road(part: &str, name: &str, extra: &str) -> String {
    let text = std::fs::read_to_string(example(part)).unwrap();
    let text = text.replacen("[road]", &format!("[road]\n{extra}"), 1);
    temp_file(name, &text).to_str().unwrap().to_string()
}

#[test]
fn coherence_lowers_roll_on_the_full_car_and_is_reported() {
    let independent = json(&run(&["eval", &example("full-car"), "--json"]));
    let iso = json(&run(&[
        "eval",
        &with_road("full-car", "iso.toml", "coherence = \"isotropic\""),
        "--json",
    ]));
    let rational = json(&run(&[
        "eval",
        &with_road(
            "full-car",
            "rational.toml",
            "coherence = \"rational\"\ncoherence_corner = 0.05",
        ),
        "--json",
    ]));
    assert_eq!(independent["road"]["coherence"], "independent");
    assert_eq!(iso["road"]["coherence"], "isotropic");
    assert_eq!(rational["road"]["coherence"], "rational");
    assert_eq!(rational["road"]["coherence_corner"], 0.05);
    let lateral = |v: &serde_json::Value| v["lateral_acceleration_rms"].as_f64().unwrap();
    // a coherent road moves the two tracks together at long wavelengths: less roll
    assert!(lateral(&iso) < 0.9 * lateral(&independent));
    assert!(lateral(&rational) < lateral(&independent));
    // and the weighted values come with it
    assert!(
        iso["iso2631"]["total"].as_f64().unwrap()
            < independent["iso2631"]["total"].as_f64().unwrap()
    );
}

#[test]
fn coherence_on_the_roll_half_car() {
    let independent = json(&run(&["eval", &example("table-4-1"), "--json"]));
    let iso = json(&run(&[
        "eval",
        &with_road("table-4-1", "roll-iso.toml", "coherence = \"isotropic\""),
        "--json",
    ]));
    let lateral = |v: &serde_json::Value| v["lateral_acceleration_rms"].as_f64().unwrap();
    assert!(lateral(&iso) < lateral(&independent));
}

#[test]
fn bad_coherence_keys_are_one_line_each() {
    let cases: [(&str, &str, &[&str]); 5] = [
        (
            "table-5-2",
            "coherence = \"isotropic\"",
            &["road.coherence", "two tracks"],
        ),
        (
            "full-car",
            "coherence_corner = 0.05",
            &["road.coherence_corner", "rational"],
        ),
        (
            "full-car",
            "coherence = \"rational\"",
            &["road.coherence_corner", "missing"],
        ),
        (
            "full-car",
            "coherence = \"rational\"\ncoherence_corner = -0.1",
            &["road.coherence_corner", "positive"],
        ),
        (
            "full-car",
            "coherence = \"lateral\"",
            &["road.coherence", "unknown coherence"],
        ),
    ];
    for (k, (part, extra, needles)) in cases.into_iter().enumerate() {
        let f = with_road(part, &format!("bad-coherence-{k}.toml"), extra);
        fails_with(run(&["eval", &f]), needles);
    }
}

#[test]
fn routes_without_cross_spectra_refuse_not_ignore() {
    let f = with_road("full-car", "iso-sim.toml", "coherence = \"isotropic\"");
    fails_with(run(&["simulate", &f]), &["simulation", "coherence"]);
    // the spectrum takes the coherence
    let s = json(&run(&["spectrum", &f, "--json"]));
    assert!(s.to_string().contains("lateral_acceleration"));
}
