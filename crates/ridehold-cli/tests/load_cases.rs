//! Issue 34.1-34.2 end to end: `[[case]]` load cases in `eval` (text, JSON, `--speeds`) and
//! `optimise --cases mean|worst`, held to files written by hand with the laden car's mass
//! properties computed directly from the point masses, and every bad case refused in one line.

mod common;

use common::*;
use serde_json::Value;

/// The bundled full car with `cases` appended.
fn full_car_with(name: &str, cases: &str) -> String {
    let text = std::fs::read_to_string(example("full-car")).unwrap();
    temp_file(name, &format!("{text}\n{cases}"))
        .to_str()
        .unwrap()
        .to_string()
}

/// Two passengers in the rear (150 kg, 0.55 m behind and 0.15 m above the centre of gravity)
/// and 60 kg of luggage (1.9 m behind, level), on class C at 20 m/s.
const CASES: &str = r#"
[[case]]
name = "driver"
weight = 0.6

[[case]]
name = "laden"
weight = 0.4
class = "C"
speed = 20.0
masses = [{ mass = 150.0, x = -0.55, z = 0.15 }, { mass = 60.0, x = -1.9, z = 0.0 }]
parameters = { "rear.tyre_stiffness" = 2.4e5 }
"#;

/// The laden car written out by hand: the mass properties from the point masses directly
/// (the body's inertias moved by parallel axes to the new centre of gravity).
fn laden_by_hand() -> String {
    let (m, iy, ix) = (1150.0, 1895.0, 414.0);
    let pts = [(150.0, -0.55, 0.15), (60.0, -1.9, 0.0)];
    let total = m + pts.iter().map(|p| p.0).sum::<f64>();
    let x = pts.iter().map(|p| p.0 * p.1).sum::<f64>() / total;
    let z = pts.iter().map(|p| p.0 * p.2).sum::<f64>() / total;
    let iy2 = iy
        + m * (x * x + z * z)
        + pts
            .iter()
            .map(|p| p.0 * ((p.1 - x).powi(2) + (p.2 - z).powi(2)))
            .sum::<f64>();
    let ix2 = ix + m * z * z + pts.iter().map(|p| p.0 * (p.2 - z).powi(2)).sum::<f64>();
    let text = std::fs::read_to_string(example("full-car")).unwrap();
    let replace = |t: String, key: &str, value: f64| -> String {
        let start = t.find(&format!("\n{key} ")).unwrap() + 1;
        let end = start + t[start..].find('\n').unwrap();
        format!("{}{key} = {value:e}{}", &t[..start], &t[end..])
    };
    let t = replace(text, "sprung_mass", total);
    let t = replace(t, "pitch_inertia", iy2);
    let t = replace(t, "roll_inertia", ix2);
    let t = replace(t, "cg_to_front_axle", 1.03 - x);
    let t = replace(t, "cg_to_rear_axle", 1.60 + x);
    let t = replace(t, "head_height", 0.6 - z);
    let t = replace(t, "head_ahead", -0.3 - x);
    // the rear axle's tyre: the second occurrence
    let rear = t.rfind("tyre_stiffness = 230000.0").unwrap();
    let t = format!("{}tyre_stiffness = 240000.0{}", &t[..rear], &t[rear + 25..]);
    let t = t
        .replace("class = \"B\"", "class = \"C\"")
        .replace("speed = 25.0", "speed = 20.0");
    temp_file("laden-by-hand.toml", &t)
        .to_str()
        .unwrap()
        .to_string()
}

fn close(a: &Value, b: &Value, tol: f64) {
    let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
    assert!((a / b - 1.0).abs() < tol, "{a} vs {b}");
}

#[test]
fn eval_reports_every_case_as_the_hand_written_laden_car() {
    let file = full_car_with("cases.toml", CASES);
    let v = json(&run(&["eval", &file, "--json"]));
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 2);
    assert_eq!(cases[0]["name"], "driver");
    assert_eq!(cases[1]["weight"], 0.4);
    assert_eq!(cases[1]["share"], 0.4);
    // a case with nothing but a name is the file's own design
    assert_eq!(cases[0]["j1"], v["j1"]);
    assert_eq!(cases[0]["j2"], v["j2"]);
    // the laden case is the hand-written laden car, to the rounding of the printed inputs
    let hand = json(&run(&["eval", &laden_by_hand(), "--json"]));
    for key in [
        "j1",
        "j2",
        "vertical_acceleration_rms",
        "lateral_acceleration_rms",
    ] {
        close(&cases[1][key], &hand[key], 1e-12);
    }
    close(
        &cases[1]["iso2631"]["total"],
        &hand["iso2631"]["total"],
        1e-12,
    );
    for (a, b) in cases[1]["wheels"]
        .as_array()
        .unwrap()
        .iter()
        .zip(hand["wheels"].as_array().unwrap())
    {
        close(&a["static_load"], &b["static_load"], 1e-13);
        close(&a["tyre_load_rms"], &b["tyre_load_rms"], 1e-12);
    }
    assert_eq!(cases[1]["road"]["class"], "C");
    assert_eq!(cases[1]["road"]["speed"], 20.0);
    // the duty cycle
    let mean = 0.6 * cases[0]["j1"].as_f64().unwrap() + 0.4 * cases[1]["j1"].as_f64().unwrap();
    close(&v["duty_cycle"]["mean"]["j1"], &Value::from(mean), 1e-14);
    assert_eq!(v["duty_cycle"]["worst"]["j2"], cases[1]["j2"]);
    // the text names each case and the duty cycle
    let text = String::from_utf8(run(&["eval", &file]).stdout).unwrap();
    assert!(
        text.contains("case laden (weight 0.4, 40.0 % of the duty cycle)"),
        "{text}"
    );
    assert!(text.contains("duty cycle over 2 cases"), "{text}");
    // over speeds, every case has its rows
    let csv =
        String::from_utf8(run(&["eval", &file, "--speeds", "10:20:10", "--csv"]).stdout).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 7);
    assert!(lines[0].starts_with("case,speed,j1"));
    assert!(lines[5].starts_with("laden,10,"));
}

#[test]
fn optimise_over_cases_agrees_with_eval_at_its_optimum() {
    let file = full_car_with("opt-cases.toml", CASES);
    for how in ["mean", "worst"] {
        let o = json(&run(&[
            "optimise",
            &file,
            "--objective",
            "comfort",
            "--cases",
            how,
            "--json",
        ]));
        assert_eq!(o["cases_aggregate"], how);
        assert_eq!(o["converged"], true, "{o}");
        let js: Vec<f64> = o["cases"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["j"].as_f64().unwrap())
            .collect();
        let j = o["j"].as_f64().unwrap();
        match how {
            "mean" => assert!((j - (0.6 * js[0] + 0.4 * js[1])).abs() < 1e-12 * j),
            _ => assert_eq!(j.to_bits(), js[0].max(js[1]).to_bits()),
        }
        assert!(j <= o["j_initial"].as_f64().unwrap());
        // the optimum written into the file and evaluated: the same cases' values
        let text = std::fs::read_to_string(&file).unwrap();
        let front = o["parameters"]["front.damping"].as_f64().unwrap();
        let rear = o["parameters"]["rear.damping"].as_f64().unwrap();
        let text = text
            .replacen("damping = 1730.0", &format!("damping = {front:e}"), 1)
            .replacen("damping = 1280.0", &format!("damping = {rear:e}"), 1);
        let at = temp_file(&format!("at-{how}.toml"), &text);
        let v = json(&run(&["eval", at.to_str().unwrap(), "--json"]));
        for (c, e) in o["cases"]
            .as_array()
            .unwrap()
            .iter()
            .zip(v["cases"].as_array().unwrap())
        {
            close(&c["j"], &e["j1"], 1e-12);
            close(&c["design"]["j2"], &e["j2"], 1e-12);
        }
    }
    // a travel limit holds in every case
    let o = json(&run(&[
        "optimise",
        &file,
        "--objective",
        "comfort",
        "--cases",
        "mean",
        "--constraint",
        "suspension_deflection.rear_left<=0.0095",
        "--json",
    ]));
    for c in o["cases"].as_array().unwrap() {
        assert!(
            c["constraints"][0]["value"].as_f64().unwrap() <= 0.0095 * (1.0 + 1e-6),
            "{c}"
        );
    }
}

#[test]
fn bad_cases_and_flags_are_one_line() {
    fails(
        run(&[
            "optimise",
            &example("full-car"),
            "--objective",
            "comfort",
            "--cases",
            "mean",
        ]),
        "--cases: the file has no load cases",
    );
    let file = full_car_with("flag.toml", CASES);
    fails(
        run(&[
            "optimise",
            &file,
            "--objective",
            "comfort",
            "--cases",
            "max",
        ]),
        "--cases: expected mean or worst",
    );
    for (case, needle) in [
        (
            "[[case]]\nname = \"a\"\nweight = 0",
            "case a: weight: must be a positive",
        ),
        (
            "[[case]]\nname = \"a\"\nmasses = [{ mass = 75.0 }]",
            "case a: masses[0].x: missing key",
        ),
        (
            "[[case]]\nname = \"a\"\n[[case]]\nname = \"a\"",
            "case a: the name is given twice",
        ),
        (
            "[[case]]\nname = \"a\"\nparameters = { \"front.dampr\" = 1.0 }",
            "case a: parameters.front.dampr: unknown parameter",
        ),
    ] {
        fails(run(&["eval", &full_car_with("bad.toml", case)]), needle);
    }
    // a case that sets a varied parameter cannot share the design
    let over = full_car_with("over.toml", "[[case]]\nname = \"a\"\nparameters = { \"front.damping\" = 900.0 }\n[[case]]\nname = \"b\"");
    fails(
        run(&[
            "optimise",
            &over,
            "--objective",
            "comfort",
            "--cases",
            "mean",
        ]),
        "a varied parameter is one design for every case",
    );
}

/// `sweep --cases`: every case at each speed, the optimum there the optimiser's with that
/// speed given on the command line (which overrides every case's).
#[test]
fn a_cases_sweep_is_the_optimum_at_each_speed() {
    let file = full_car_with("sweep-cases.toml", CASES);
    let rows = json(&run(&[
        "sweep",
        &file,
        "--objective",
        "comfort",
        "--speeds",
        "10:20:10",
        "--cases",
        "worst",
        "--json",
    ]));
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for row in rows {
        assert_eq!(row["status"], "converged");
        let speed = row["speed"].as_f64().unwrap().to_string();
        let one = json(&run(&[
            "optimise",
            &file,
            "--objective",
            "comfort",
            "--cases",
            "worst",
            "--speed",
            &speed,
            "--json",
        ]));
        close(&row["j"], &one["j"], 1e-9);
    }
    let csv = String::from_utf8(
        run(&[
            "sweep",
            &file,
            "--objective",
            "comfort",
            "--speeds",
            "10:20:10",
            "--cases",
            "mean",
        ])
        .stdout,
    )
    .unwrap();
    assert!(
        csv.starts_with(
            "speed,j,front.damping,rear.damping,converged,j.driver,j.laden,status,reason\n"
        ),
        "{csv}"
    );
    assert_eq!(csv.lines().count(), 3);
}

/// A multi-case front runs from the multi-case road-holding optimum (w = 0) to the multi-case
/// comfort optimum (w = 1), mean and worst alike, and its points are ordered as a front's:
/// comfort never rises and J2 never falls with the comfort weight (the weighted-sum optima of
/// a continuation, each non-dominated).
#[test]
fn a_cases_front_runs_between_the_two_multi_case_optima() {
    let file = examples_dir()
        .join("../studies/full-car-duty-cycle.toml")
        .to_string_lossy()
        .into_owned();
    let vary = ["--vary", "front.damping,rear.damping"];
    for how in ["mean", "worst"] {
        let mut args = vec!["pareto", &file, "--cases", how, "--points", "4", "--json"];
        args.extend(vary);
        let front = json(&run(&args));
        assert_eq!(front["aggregate"], how);
        let points = front["points"].as_array().unwrap();
        assert_eq!(points.len(), 4);
        let optimum = |objective: &str| {
            let mut args = vec!["optimise", &file, "--cases", how, "--objective", objective];
            args.extend(vary);
            args.push("--json");
            json(&run(&args))["j"].as_f64().unwrap()
        };
        let (road_holding, comfort) = (optimum("road-holding"), optimum("comfort"));
        let first = points[0]["j2"].as_f64().unwrap();
        let last = points[3]["comfort"].as_f64().unwrap();
        // the same optimisation from the same start, to the optimiser's tolerance
        assert!(
            (first / road_holding - 1.0).abs() < 1e-8,
            "{how}: {first} against {road_holding}"
        );
        assert!(
            (last / comfort - 1.0).abs() < 1e-6,
            "{how}: {last} against {comfort}"
        );
        for pair in points.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            assert_eq!(b["status"], "converged", "{b}");
            assert!(
                b["comfort"].as_f64().unwrap() <= a["comfort"].as_f64().unwrap() * (1.0 + 1e-9)
            );
            assert!(b["j2"].as_f64().unwrap() >= a["j2"].as_f64().unwrap() * (1.0 - 1e-9));
            assert_eq!(b["cases"].as_array().unwrap().len(), 2);
        }
    }
    // the CSV: each case's J1 and J2 beside the aggregates
    let csv = String::from_utf8(
        run(&[
            "pareto", &file, "--cases", "mean", "--points", "2", "--vary", vary[1],
        ])
        .stdout,
    )
    .unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("weight,j1,j2,front.damping,rear.damping,converged,j1.driver,j2.driver,j1.laden,j2.laden,status,reason"), "{header}");
    // a file without cases
    fails(
        run(&["pareto", &example("table-5-2-pitch"), "--cases", "mean"]),
        "--cases",
    );
}
