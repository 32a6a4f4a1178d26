//! End-to-end tests of the `ridehold` binary: every bundled vehicle evaluates, every bad input
//! gets a non-zero exit and one line on stderr naming the field.

mod common;

use common::*;

use common::temp_file as file;

const QCM: &str = r#"model = "quarter-car"
sprung_mass = 250.0
unsprung_mass = 35.0
tyre_stiffness = 150000.0
spring_stiffness = 16000.0
damping = 1200.0

[road]
class = "C"
speed = 25.0
"#;

const ROLL: &str = r#"model = "half-car-roll"
sprung_mass = 600.0
roll_inertia = 1050.0
unsprung_mass = 40.0
tyre_stiffness = 110000.0
half_track = 1.25
head_height = 0.6
spring_stiffness = 10000.0
damping = 770.0
anti_roll_bar_stiffness = 7500.0

[road]
class = "C"
speed = 25.0
"#;

const PITCH: &str = r#"model = "half-car-pitch"
sprung_mass = 600.0
pitch_inertia = 1100.0
cg_to_front_axle = 1.25
cg_to_rear_axle = 1.25
head_height = 0.6

[front]
unsprung_mass = 40.0
tyre_stiffness = 110000.0
spring_stiffness = 11418.7
damping = 1738.6

[rear]
unsprung_mass = 40.0
tyre_stiffness = 110000.0
spring_stiffness = 11418.7
damping = 1738.6

[road]
class = "B"
speed = 25.0
correlation = "delayed"
"#;

#[test]
fn every_bundled_vehicle_evaluates() {
    let mut n = 0;
    for entry in std::fs::read_dir(examples_dir()).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            let v = json(&run(&["eval", p.to_str().unwrap(), "--json"]));
            let (j1, j2) = (v["j1"].as_f64().unwrap(), v["j2"].as_f64().unwrap());
            assert!(
                j1 > 0.0 && j1.is_finite() && j2 > 0.0 && j2.is_finite(),
                "{p:?}"
            );
            let text = run(&["eval", p.to_str().unwrap()]);
            assert!(text.status.success());
            assert!(String::from_utf8(text.stdout)
                .unwrap()
                .contains("J1 comfort index"));
            n += 1;
        }
    }
    assert_eq!(n, 6, "six bundled vehicles");
}

/// The bundled files hold the thesis's vehicles exactly as `ridehold_vehicle::thesis` defines
/// them (same masses, tyres, geometry and head height; the files' own rates and roads): the
/// indices the binary prints equal the library's for the `thesis` vehicle to 1e-12.
#[test]
fn bundled_files_are_the_thesis_vehicles() {
    use ridehold_response::{evaluate, Correlation, RoadExcitation};
    use ridehold_road::Iso8608Class;
    use ridehold_vehicle::{thesis, Vehicle};
    let road = |class: Iso8608Class, c: Correlation| {
        ridehold_response::RoadExcitation::from_class(class, 25.0, c).unwrap()
    };
    let (b, c) = (Iso8608Class::B, Iso8608Class::C);
    let cases: [(&str, Vehicle, RoadExcitation); 6] = [
        (
            "qcm-section-3-5.toml",
            Vehicle::QuarterCar(thesis::section_3_5(16e3, 1200.0).unwrap()),
            road(c, Correlation::Uncorrelated),
        ),
        (
            "table-4-1-roll.toml",
            Vehicle::RollHalfCar(thesis::table_4_1(10e3, 770.0, 7500.0).unwrap()),
            road(c, Correlation::Uncorrelated),
        ),
        (
            "table-5-1-pitch.toml",
            Vehicle::PitchHalfCar(thesis::table_5_1(11418.7, 1738.6).unwrap()),
            road(b, Correlation::Delayed),
        ),
        (
            "section-5-2-2-60-40.toml",
            Vehicle::PitchHalfCar(thesis::section_5_2_2(13702.4, 2086.3, 9134.9, 1390.8).unwrap()),
            road(b, Correlation::InPhase),
        ),
        (
            "table-5-2-pitch.toml",
            Vehicle::PitchHalfCar(thesis::table_5_2_road_holding().unwrap()),
            road(b, Correlation::Delayed),
        ),
        (
            "full-car.toml",
            Vehicle::FullCar(ridehold_vehicle::FullCar::example()),
            road(b, Correlation::Delayed),
        ),
    ];
    for (file, vehicle, ex) in cases {
        let p = examples_dir().join(file);
        let v = json(&run(&["eval", p.to_str().unwrap(), "--json"]));
        let r = evaluate(&vehicle, &ex).unwrap();
        for (key, want) in [("j1", r.j1), ("j2", r.j2)] {
            let got = v[key].as_f64().unwrap();
            assert!(
                (got - want).abs() <= 1e-12 * want,
                "{file}: {key} {got} vs {want}"
            );
        }
    }
}

#[test]
fn json_matches_the_closed_form_and_flags_override() {
    let p = file("qcm.toml", QCM);
    let v = json(&run(&["eval", p.to_str().unwrap(), "--json"]));
    // Eq. (3.16) with q = 2 pi^2 n0^2 Gd(n0) V for class C at 25 m/s.
    let q = 2.0 * std::f64::consts::PI.powi(2) * 0.01 * 256e-6 * 25.0;
    let j1 = (q * (16e3f64.powi(2) * 285.0 + 1200f64.powi(2) * 150e3)
        / (2.0 * 1200.0 * 250f64.powi(2)))
    .sqrt();
    approx::assert_relative_eq!(v["j1"].as_f64().unwrap(), j1, max_relative = 1e-12);
    // RMS scales with sqrt(Gd V): class D (x4) at 100 m/s (x4) gives x4.
    let w = json(&run(&[
        "eval",
        p.to_str().unwrap(),
        "--json",
        "--road",
        "D",
        "--speed",
        "100",
    ]));
    approx::assert_relative_eq!(w["j1"].as_f64().unwrap(), 4.0 * j1, max_relative = 1e-12);
    let g = json(&run(&[
        "eval",
        p.to_str().unwrap(),
        "--json",
        "--gd-n0",
        "1024e-6",
        "--speed",
        "100",
    ]));
    approx::assert_relative_eq!(
        g["j2"].as_f64().unwrap(),
        w["j2"].as_f64().unwrap(),
        max_relative = 1e-12
    );
    assert_eq!(w["road"]["class"], "D");
}

#[test]
fn zero_anti_roll_bar_is_allowed() {
    let p = file(
        "roll0.toml",
        &ROLL.replace(
            "anti_roll_bar_stiffness = 7500.0",
            "anti_roll_bar_stiffness = 0.0",
        ),
    );
    let v = json(&run(&["eval", p.to_str().unwrap(), "--json"]));
    assert!(v["j1"].as_f64().unwrap() > 0.0);
}

#[test]
fn in_phase_is_accepted_for_the_pitch_car() {
    let p = file(
        "pitch-ip.toml",
        &PITCH.replace("\"delayed\"", "\"in-phase\""),
    );
    let v = json(&run(&["eval", p.to_str().unwrap(), "--json"]));
    assert_eq!(v["road"]["correlation"], "in-phase");
    // default is delayed
    let p = file(
        "pitch-default.toml",
        &PITCH.replace("correlation = \"delayed\"\n", ""),
    );
    let v = json(&run(&["eval", p.to_str().unwrap(), "--json"]));
    assert_eq!(v["road"]["correlation"], "delayed");
}

#[test]
fn bad_vehicle_files() {
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        ("missing key", QCM.replace("damping = 1200.0\n", ""), vec!["damping", "missing"]),
        ("unknown key", QCM.replace("damping = 1200.0", "damping = 1200.0\ndamper = 3.0"), vec!["damper", "unknown"]),
        ("wrong type", QCM.replace("damping = 1200.0", "damping = \"soft\""), vec!["damping", "number"]),
        ("unknown model", QCM.replace("quarter-car", "bicycle"), vec!["model", "bicycle"]),
        ("missing model", QCM.replace("model = \"quarter-car\"\n", ""), vec!["model", "missing"]),
        ("unknown class", QCM.replace("class = \"C\"", "class = \"Q\""), vec!["road.class", "Q"]),
        ("class and gd", QCM.replace("class = \"C\"", "class = \"C\"\ngd_n0 = 1e-4"), vec!["road", "either"]),
        ("no road", QCM.split("[road]").next().unwrap().to_string(), vec!["road", "missing"]),
        ("zero speed", QCM.replace("speed = 25.0", "speed = 0.0"), vec!["road.speed", "positive"]),
        ("negative speed", QCM.replace("speed = 25.0", "speed = -3.0"), vec!["road.speed", "positive"]),
        ("missing speed", QCM.replace("speed = 25.0\n", ""), vec!["road.speed", "missing"]),
        ("zero mass", QCM.replace("sprung_mass = 250.0", "sprung_mass = 0.0"), vec!["sprung_mass", "positive"]),
        ("negative stiffness", QCM.replace("tyre_stiffness = 150000.0", "tyre_stiffness = -1.0"), vec!["tyre_stiffness", "positive"]),
        ("nan damping", QCM.replace("damping = 1200.0", "damping = nan"), vec!["damping", "NaN"]),
        ("infinite spring", QCM.replace("spring_stiffness = 16000.0", "spring_stiffness = inf"), vec!["spring_stiffness", "inf"]),
        ("zero damping", QCM.replace("damping = 1200.0", "damping = 0.0"), vec!["damping", "positive"]),
        ("gd_n0 negative", QCM.replace("class = \"C\"", "gd_n0 = -1e-4"), vec!["road.gd_n0", "positive"]),
        ("correlation on qcm", QCM.replace("speed = 25.0", "speed = 25.0\ncorrelation = \"delayed\""), vec!["road.correlation"]),
        ("malformed toml", QCM.replace("damping = 1200.0", "damping = = 1"), vec!["malformed TOML", "line 6"]),
        ("negative bar", ROLL.replace("anti_roll_bar_stiffness = 7500.0", "anti_roll_bar_stiffness = -1.0"), vec!["anti_roll_bar_stiffness", ">= 0"]),
        ("zero inertia", ROLL.replace("roll_inertia = 1050.0", "roll_inertia = 0.0"), vec!["roll_inertia", "positive"]),
        ("zero track", ROLL.replace("half_track = 1.25", "half_track = 0.0"), vec!["half_track", "positive"]),
        ("negative head", ROLL.replace("head_height = 0.6", "head_height = -0.6"), vec!["head_height", ">= 0"]),
        ("axle distance", PITCH.replace("cg_to_rear_axle = 1.25", "cg_to_rear_axle = 0.0"), vec!["cg_to_rear_axle", "positive"]),
        ("axle damping", PITCH.replace("damping = 1738.6\n\n[road]", "damping = -5.0\n\n[road]"), vec!["rear.damping", "positive"]),
        ("axle missing", PITCH.replace("unsprung_mass = 40.0\ntyre_stiffness = 110000.0\nspring_stiffness = 11418.7\ndamping = 1738.6\n\n[road]", "unsprung_mass = 40.0\n\n[road]"), vec!["rear", "tyre_stiffness", "missing"]),
        ("axle unknown key", PITCH.replace("[front]\n", "[front]\nbump_stop = 1.0\n"), vec!["front", "bump_stop", "unknown"]),
        ("missing axle", PITCH.replace("[rear]", "[back]"), vec!["rear", "missing table"]),
        ("unknown correlation", PITCH.replace("\"delayed\"", "\"sideways\""), vec!["road.correlation", "sideways"]),
        ("waviness too large", QCM.replace("speed = 25.0", "speed = 25.0\nwaviness = 6.0"), vec!["road.waviness", "(1, 5)"]),
        ("waviness nan", QCM.replace("speed = 25.0", "speed = 25.0\nwaviness = nan"), vec!["road.waviness", "NaN"]),
        ("waviness string", QCM.replace("speed = 25.0", "speed = 25.0\nwaviness = \"high\""), vec!["road.waviness", "number"]),
        ("negative cutoff", QCM.replace("speed = 25.0", "speed = 25.0\ncutoff = -0.01"), vec!["road.cutoff", ">= 0"]),
        ("infinite cutoff", QCM.replace("speed = 25.0", "speed = 25.0\ncutoff = inf"), vec!["road.cutoff", "inf"]),
    ];
    for (name, text, needles) in cases {
        let p = file(&format!("{}.toml", name.replace(' ', "-")), &text);
        let out = run(&["eval", p.to_str().unwrap()]);
        assert!(!out.status.success(), "{name}: should fail");
        eprintln!(
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr).trim_end()
        );
        fails_with(out, &needles);
    }
}

#[test]
fn bad_arguments() {
    let p = file("ok.toml", QCM);
    let ps = p.to_str().unwrap();
    fails_with(
        run(&["eval", "/nonexistent/vehicle.toml"]),
        &["cannot read"],
    );
    fails_with(
        run(&["eval", ps, "--speed", "-1"]),
        &["--speed", "positive"],
    );
    fails_with(run(&["eval", ps, "--speed", "0"]), &["--speed", "positive"]);
    fails_with(run(&["eval", ps, "--road", "Z"]), &["--road", "Z"]);
    fails_with(
        run(&["eval", ps, "--gd-n0", "-2"]),
        &["--gd-n0", "positive"],
    );
    // clap's own errors are several lines but still a clean non-zero exit without a panic.
    let out = run(&["eval", ps, "--road", "C", "--gd-n0", "1e-4"]);
    assert!(!out.status.success());
    assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
}

/// `modes`: every bundled file, text and JSON; the JSON's modes rise in frequency, their shares
/// of the kinetic energy sum to 1, and the full car lists its roll stiffness and axle tramp.
#[test]
fn modes_lists_every_mode_and_the_static_checks() {
    for f in examples() {
        let f = f.to_str().unwrap();
        let v = json(&run(&["modes", f, "--json"]));
        let modes = v["modes"].as_array().unwrap();
        assert!(!modes.is_empty(), "{f}");
        let frequencies: Vec<f64> = modes
            .iter()
            .map(|m| m["frequency"].as_f64().unwrap())
            .collect();
        assert!(frequencies.windows(2).all(|w| w[0] <= w[1]), "{f}");
        for m in modes {
            let shares: f64 = m["shape"]
                .as_object()
                .unwrap()
                .values()
                .map(|e| e["energy"].as_f64().unwrap())
                .sum();
            assert!((shares - 1.0).abs() < 1e-9, "{f}: {m}");
            let zeta = m["damping_ratio"].as_f64().unwrap();
            assert!(zeta > 0.0 && zeta < 1.0, "{f}: {m}");
        }
        let text = String::from_utf8(run(&["modes", f]).stdout).unwrap();
        assert!(text.contains("static checks"), "{text}");
    }
    let full = json(&run(&["modes", &example("full-car"), "--json"]));
    let roll = &full["static"]["roll"];
    assert!(roll["stiffness"].as_f64().unwrap() > 0.0, "{full}");
    let share = roll["front_share"].as_f64().unwrap();
    assert!(share > 0.0 && share < 1.0, "{full}");
    let names: Vec<&str> = full["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    assert!(names.contains(&"front axle tramp"), "{names:?}");
    // a model without a roll coordinate: no roll stiffness, rather than a NaN
    let quarter = json(&run(&["modes", &example("qcm"), "--json"]));
    assert!(quarter["static"]["roll"].is_null(), "{quarter}");
}

/// `spectrum`: every output's PSD on the grid asked, whose band RMS is the covariance's RMS less
/// what lies outside 0.1-100 Hz; a figure written whole or not at all; bad grids refused by flag.
#[test]
fn spectrum_gives_every_output_psd_and_refuses_bad_grids() {
    let pitch = example("table-5-2-pitch");
    let v = json(&run(&["spectrum", &pitch, "--points", "2001", "--json"]));
    let eval = json(&run(&["eval", &pitch, "--json"]));
    assert_eq!(v["frequency"].as_array().unwrap().len(), 2001);
    let outputs = v["outputs"].as_object().unwrap();
    for (name, rms) in [
        ("vertical_acceleration", &eval["vertical_acceleration_rms"]),
        (
            "vertical_acceleration_weighted",
            &eval["iso2631"]["vertical"],
        ),
        ("tyre_load.front", &eval["wheels"][0]["tyre_load_rms"]),
        (
            "suspension_deflection.rear",
            &eval["wheels"][1]["suspension_deflection_rms"],
        ),
    ] {
        let band = outputs[name]["cumulative_rms"]
            .as_array()
            .unwrap()
            .last()
            .unwrap()
            .as_f64()
            .unwrap();
        let rms = rms.as_f64().unwrap();
        // the band holds nearly all of the variance, never more than all of it (trapezoids on
        // 2001 log points over-estimate by about 1e-6)
        assert!(
            band < rms * (1.0 + 1e-5) && band > 0.98 * rms,
            "{name}: {band} vs {rms}"
        );
    }
    assert!(outputs["tyre_load.front"]["transmissibility"].is_array());
    assert!(outputs["vertical_acceleration_weighted"]["transmissibility"].is_null());
    let csv =
        String::from_utf8(run(&["spectrum", &pitch, "--points", "5", "--csv"]).stdout).unwrap();
    assert_eq!(csv.lines().count(), 6, "{csv}");
    let plot = std::env::temp_dir().join("ridehold-spectrum-test.svg");
    let _ = std::fs::remove_file(&plot);
    let out = run(&["spectrum", &pitch, "--plot", plot.to_str().unwrap()]);
    assert!(out.status.success());
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    // a name ending in .png gets the figure rendered: the PNG signature, twice the SVG's
    // nominal 800 x 520 (the pixels themselves are ridehold-plot's test)
    let png = std::env::temp_dir().join("ridehold-spectrum-test.PNG");
    let _ = std::fs::remove_file(&png);
    assert!(run(&["spectrum", &pitch, "--plot", png.to_str().unwrap()])
        .status
        .success());
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let size = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap());
    assert_eq!((size(16), size(20)), (1600, 1040));
    let missing = std::env::temp_dir().join("ridehold-no-such-dir/x.svg");
    fails(
        run(&["spectrum", &pitch, "--plot", missing.to_str().unwrap()]),
        "--plot",
    );
    assert!(!missing.with_extension("svg.partial").exists());
    fails(
        run(&["spectrum", &pitch, "--f-min", "2", "--f-max", "1"]),
        "--f-max",
    );
    fails(run(&["spectrum", &pitch, "--f-min", "0"]), "--f-min");
    fails(
        run(&["spectrum", &pitch, "--points", "1000001"]),
        "--points",
    );
}
