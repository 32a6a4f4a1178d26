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
fn simulate_and_spectrum_take_the_coherence() {
    let f = with_road("full-car", "iso-sim.toml", "coherence = \"isotropic\"");
    let sim = json(&run(&["simulate", &f, "--duration", "300", "--json"]));
    assert_eq!(sim["agrees"], true, "{sim}");
    let s = json(&run(&["spectrum", &f, "--json"]));
    assert!(s.to_string().contains("lateral_acceleration"));
}

#[test]
fn two_coherent_tracks_are_written_and_fitted() {
    let out = run(&[
        "road",
        "--class",
        "B",
        "--length",
        "4000",
        "--dx",
        "0.1",
        "--tracks",
        "2",
        "--coherence",
        "isotropic",
        "--track-separation",
        "1.5",
        "--seed",
        "3",
    ]);
    assert!(out.status.success());
    let csv = String::from_utf8(out.stdout).unwrap();
    assert!(csv.starts_with("x,r1,r2\n"));
    let path = temp_file("coherent-pair.csv", &csv);
    let fit = json(&run(&["road-fit", path.to_str().unwrap(), "--json"]));
    // the fitted coherence falls from near 1 at long wavelengths to near 0 at short ones
    let bands = fit["coherence"].as_array().expect("a coherence per band");
    let first = bands.first().unwrap()["coherence"].as_f64().unwrap();
    let last = bands.last().unwrap()["coherence"].as_f64().unwrap();
    assert!(first > 0.7 && last.abs() < 0.2, "{first} {last}");
}

#[test]
fn bad_coherent_road_options_are_one_line_each() {
    let base = ["road", "--class", "B", "--length", "100"];
    let cases: [(&[&str], &[&str]); 6] = [
        (
            &["--tracks", "2", "--coherence", "isotropic"],
            &["--track-separation", "required"],
        ),
        (
            &[
                "--tracks",
                "2",
                "--coherence",
                "isotropic",
                "--track-separation",
                "-1",
            ],
            &["--track-separation", "positive"],
        ),
        (
            &["--coherence", "isotropic", "--track-separation", "1"],
            &["--tracks 2"],
        ),
        (
            &["--tracks", "2", "--coherence", "rational"],
            &["--coherence-corner", "required"],
        ),
        (
            &["--tracks", "2", "--coherence-corner", "0.1"],
            &["--coherence-corner", "rational only"],
        ),
        (
            &["--tracks", "2", "--coherence", "side"],
            &["--coherence", "unknown coherence"],
        ),
    ];
    for (extra, needles) in cases {
        let args: Vec<&str> = base.iter().chain(extra.iter()).copied().collect();
        fails_with(run(&args), needles);
    }
}

/// A sweep keeps the road's coherence at every speed: its optimum at one speed is the
/// optimiser's on the same coherent road (the sweep once rebuilt the road without it, giving the
/// independent tracks' optimum).
#[test]
fn a_sweep_keeps_the_coherence() {
    let file = with_road("full-car", "sweep-iso.toml", "coherence = \"isotropic\"");
    let one = json(&run(&[
        "optimise",
        &file,
        "--objective",
        "comfort",
        "--json",
    ]));
    let swept = json(&run(&[
        "sweep",
        &file,
        "--objective",
        "comfort",
        "--speeds",
        "25:25:1",
        "--json",
    ]));
    let (a, b) = (one["j"].as_f64().unwrap(), swept[0]["j"].as_f64().unwrap());
    assert!((a / b - 1.0).abs() < 1e-9, "optimise {a}, sweep {b}");
}
