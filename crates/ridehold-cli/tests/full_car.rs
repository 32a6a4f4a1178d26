//! The full car through every subcommand of the binary.

mod common;

use common::*;

fn car() -> String {
    example("full-car")
}

/// `eval --json`: J1, J2, the three head components (J1 is their root sum of squares) and
/// four named wheels; the values are the library's.
#[test]
fn eval_reports_four_wheels_and_three_head_components() {
    let v = json(&run(&["eval", &car(), "--json"]));
    let r = ridehold_response::evaluate(
        &ridehold_vehicle::FullCar::example(),
        &ridehold_response::RoadExcitation::from_class(
            ridehold_road::Iso8608Class::B,
            25.0,
            ridehold_response::Correlation::Delayed,
        )
        .unwrap(),
    )
    .unwrap();
    let get = |k: &str| v[k].as_f64().unwrap();
    assert!((get("j1") - r.j1).abs() <= 1e-12 * r.j1);
    assert!((get("j2") - r.j2).abs() <= 1e-12 * r.j2);
    let (z, x, y) = (
        get("vertical_acceleration_rms"),
        get("fore_aft_acceleration_rms"),
        get("lateral_acceleration_rms"),
    );
    assert!(x > 0.0 && y > 0.0 && z > 0.0);
    assert!(((z * z + x * x + y * y).sqrt() - get("j1")).abs() <= 1e-12 * get("j1"));
    let wheels = v["wheels"].as_array().unwrap();
    let names: Vec<&str> = wheels
        .iter()
        .map(|w| w["wheel"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        ["front_left", "front_right", "rear_left", "rear_right"]
    );
    let sum: f64 = wheels
        .iter()
        .map(|w| {
            assert!(w["suspension_deflection_rms"].as_f64().unwrap() > 0.0);
            w["tyre_load_rms"].as_f64().unwrap()
        })
        .sum();
    assert!((sum - get("j2")).abs() <= 1e-12 * sum);
}

/// optimise, sweep, grid, pareto and simulate all run on the full car; the design
/// parameters are the axles' springs, dampers and bars.
#[test]
fn every_subcommand_runs() {
    let c = car();
    let o = json(&run(&[
        "optimise",
        &c,
        "--objective",
        "road-holding",
        "--json",
    ]));
    assert_eq!(o["converged"], true, "{o}");
    let mut vary: Vec<&str> = o["parameters"]
        .as_object()
        .unwrap()
        .keys()
        .map(|k| k.as_str())
        .collect();
    vary.sort_unstable();
    assert_eq!(
        vary,
        [
            "front.damping",
            "front.spring_stiffness",
            "rear.damping",
            "rear.spring_stiffness"
        ]
    );
    let comfort = json(&run(&["optimise", &c, "--objective", "comfort", "--json"]));
    let comfort_vary = comfort["parameters"].as_object().unwrap();
    assert!(
        comfort_vary.contains_key("front.damping") && comfort_vary.contains_key("rear.damping")
    );
    assert_eq!(comfort_vary.len(), 2);
    let bars = json(&run(&[
        "optimise",
        &c,
        "--objective",
        "road-holding",
        "--vary",
        "front.anti_roll_bar_stiffness,rear.anti_roll_bar_stiffness",
        "--json",
    ]));
    assert!(
        bars["j"].as_f64().unwrap() <= json(&run(&["eval", &c, "--json"]))["j2"].as_f64().unwrap()
    );
    for args in [
        vec![
            "sweep",
            &c,
            "--objective",
            "road-holding",
            "--speeds",
            "10:30:10",
        ],
        vec![
            "grid",
            &c,
            "--objective",
            "comfort",
            "--x",
            "front.damping=1500:3000:3",
            "--y",
            "rear.anti_roll_bar_stiffness=0:12000:3",
        ],
        vec!["pareto", &c, "--points", "3"],
        vec!["simulate", &c, "--duration", "200"],
    ] {
        let out = run(&args);
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(!out.stdout.is_empty());
    }
}

/// Unequal half tracks: the warp has no stationary variance on a white-velocity road, and
/// the refusal names the output; a missing or unknown key names the key.
#[test]
fn bad_full_car_files_are_one_line_errors() {
    let text = std::fs::read_to_string(car()).unwrap();
    let unequal = text.replacen(
        "half_track = 0.765\nunsprung_mass = 35.0",
        "half_track = 0.755\nunsprung_mass = 35.0",
        1,
    );
    assert_ne!(unequal, text);
    fails_with(
        run(&[
            "eval",
            temp_file("unequal.toml", &unequal).to_str().unwrap(),
        ]),
        &["tyre_load.front_left", "no stationary variance"],
    );
    let missing = text.replace("head_left = 0.37", "");
    assert_ne!(missing, text);
    fails(
        run(&[
            "eval",
            temp_file("missing.toml", &missing).to_str().unwrap(),
        ]),
        "head_left: missing key",
    );
    let unknown = text.replace("[rear]\n", "[rear]\nbump_stop = 1.0\n");
    assert_ne!(unknown, text);
    fails(
        run(&[
            "eval",
            temp_file("unknown.toml", &unknown).to_str().unwrap(),
        ]),
        "rear.bump_stop: unknown key",
    );
    let negative_bar = text.replace(
        "anti_roll_bar_stiffness = 3000.0",
        "anti_roll_bar_stiffness = -1.0",
    );
    assert_ne!(negative_bar, text);
    fails(
        run(&[
            "eval",
            temp_file("bar.toml", &negative_bar).to_str().unwrap(),
        ]),
        "rear.anti_roll_bar_stiffness: must be a finite number >= 0",
    );
}
