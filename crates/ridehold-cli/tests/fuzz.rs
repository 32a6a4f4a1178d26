//! A fuzz-style property test of the binary (issue 14): random vehicle files (every model, every
//! key ordinary, extreme, zero, negative, NaN, infinite, missing or of the wrong type) and random
//! arguments of every subcommand. Each run must end within a time limit with either a finite
//! result (exit 0, no NaN, inf or null in the output) or one line on stderr, nothing on stdout
//! and a non-zero exit; never a panic.
//!
//! The budget is bounded for CI: `RIDEHOLD_FUZZ_CASES` cases (default 96), each a few
//! milliseconds to a second.

mod common;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// A value for a numeric key: mostly plausible, often hostile.
fn value(typical: f64) -> impl Strategy<Value = String> {
    prop_oneof![
        40 => (0.2f64..5.0).prop_map(move |f| format!("{:e}", typical * f)),
        1 => Just("0.0".to_string()),
        1 => (0.1f64..10.0).prop_map(move |f| format!("{:e}", -typical * f)),
        1 => Just("nan".to_string()),
        1 => Just("inf".to_string()),
        1 => prop::sample::select(vec!["1e-310", "1e-30", "1e-6", "1e12", "1e30", "1e300", "5e-324", "1.7e308"])
            .prop_map(str::to_string),
        1 => (-12i32..13).prop_map(move |e| format!("{:e}", typical * 10f64.powi(e))),
        1 => Just("\"abc\"".to_string()),
    ]
}

/// Key, typical value: the parameters of each model.
const QUARTER: &[(&str, f64)] = &[
    ("sprung_mass", 250.0),
    ("unsprung_mass", 35.0),
    ("tyre_stiffness", 150e3),
    ("spring_stiffness", 16e3),
    ("damping", 1200.0),
];
const ROLL: &[(&str, f64)] = &[
    ("sprung_mass", 600.0),
    ("roll_inertia", 1050.0),
    ("unsprung_mass", 40.0),
    ("tyre_stiffness", 110e3),
    ("half_track", 1.25),
    ("head_height", 0.6),
    ("spring_stiffness", 10e3),
    ("damping", 770.0),
    ("anti_roll_bar_stiffness", 7500.0),
];
const PITCH: &[(&str, f64)] = &[
    ("sprung_mass", 600.0),
    ("pitch_inertia", 1100.0),
    ("cg_to_front_axle", 1.5),
    ("cg_to_rear_axle", 1.1),
    ("head_height", 0.6),
];
const AXLE: &[(&str, f64)] = &[
    ("unsprung_mass", 40.0),
    ("tyre_stiffness", 110e3),
    ("spring_stiffness", 12e3),
    ("damping", 1500.0),
];

fn section(keys: &'static [(&'static str, f64)]) -> impl Strategy<Value = String> {
    let values: Vec<_> = keys
        .iter()
        .map(|&(k, t)| {
            prop_oneof![40 => value(t).prop_map(move |v| format!("{k} = {v}\n")), 1 => Just(String::new())]
        })
        .collect();
    values.prop_map(|lines| lines.concat())
}

fn road() -> impl Strategy<Value = String> {
    (
        prop_oneof![
            4 => prop::sample::select(vec!["A", "B", "C", "D", "H", "Z"]).prop_map(|c| format!("class = \"{c}\"\n")),
            2 => value(64e-6).prop_map(|v| format!("gd_n0 = {v}\n")),
        ],
        value(25.0).prop_map(|v| format!("speed = {v}\n")),
        prop::sample::select(vec!["", "correlation = \"in-phase\"\n", "correlation = \"delayed\"\n"]),
    )
        .prop_map(|(a, b, c)| format!("[road]\n{a}{b}{c}"))
}

fn vehicle_file() -> impl Strategy<Value = String> {
    prop_oneof![
        (section(QUARTER), road()).prop_map(|(s, r)| format!("model = \"quarter-car\"\n{s}{r}")),
        (section(ROLL), road()).prop_map(|(s, r)| format!("model = \"half-car-roll\"\n{s}{r}")),
        (section(PITCH), section(AXLE), section(AXLE), road()).prop_map(|(s, f, b, r)| format!(
            "model = \"half-car-pitch\"\n{s}[front]\n{f}[rear]\n{b}{r}"
        )),
        Just("model = [1, 2\n".to_string()),
    ]
}

/// Arguments after the file.
fn arguments() -> impl Strategy<Value = Vec<String>> {
    let objective = prop::sample::select(vec!["comfort", "road-holding", "fun"]);
    prop_oneof![
        3 => prop::sample::select(vec![vec!["eval"], vec!["eval", "--json"], vec!["eval", "--speed", "-3"], vec!["eval", "--gd-n0", "1e300", "--json"]])
            .prop_map(|v| v.into_iter().map(String::from).collect()),
        2 => (objective.clone(), prop::sample::select(vec!["", "1e12", "-1", "nan"])).prop_map(|(o, m)| {
            let mut v = vec!["optimise".to_string(), "--objective".into(), o.into(), "--json".into()];
            if !m.is_empty() {
                v.extend(["--max".to_string(), format!("damping={m}")]);
            }
            v
        }),
        1 => objective.clone().prop_map(|o| vec!["sweep".into(), "--objective".into(), o.into(), "--speeds".into(), "10:12:1".into()]),
        1 => prop::sample::select(vec!["damping", "spring_stiffness", "front.damping", "nothing"]).prop_map(|p| vec![
            "grid".into(), "--objective".into(), "road-holding".into(),
            "--x".into(), format!("{p}=100:3000:3"), "--y".into(), "tyre_stiffness=1e4:1e6:3".into(),
        ]),
        1 => prop::sample::select(vec!["2", "1e9", "-1"]).prop_map(|d| vec!["simulate".into(), "--duration".into(), d.into(), "--json".into()]),
        1 => (objective.clone(), prop::sample::select(vec!["suspension_deflection.front<=0.01", "suspension_deflection<=0.01", "tyre_load_ratio.left<=0.2", "j2<=1", "j1<=-1", "j2<=nan"]))
            .prop_map(|(o, c)| vec!["optimise".into(), "--objective".into(), o.into(), "--constraint".into(), c.into(), "--json".into()]),
        1 => prop::sample::select(vec![vec!["params"], vec!["params", "--json"], vec!["eval", "--speeds", "5:15:5"], vec!["eval", "--speeds", "1:1e9:1", "--csv"]])
            .prop_map(|v| v.into_iter().map(String::from).collect()),
    ]
}

/// The paths of the null values in `v`.
fn null_keys(v: &serde_json::Value, path: &str, out: &mut Vec<String>) {
    match v {
        serde_json::Value::Null => out.push(path.to_string()),
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                null_keys(x, &format!("{path}[{i}]"), out);
            }
        }
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                null_keys(x, &format!("{path}.{k}"), out);
            }
        }
        _ => {}
    }
}

/// The checks of one run.
fn check(args: &[String], file_text: &str) -> Result<(), TestCaseError> {
    let path = common::temp_file("fuzz-vehicle.toml", file_text);
    let mut full: Vec<String> = vec![args[0].clone(), path.to_string_lossy().into_owned()];
    full.extend(args[1..].iter().cloned());
    let mut child = Command::new(env!("CARGO_BIN_EXE_ridehold"))
        .args(&full)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let limit = Duration::from_secs(60);
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            return Err(TestCaseError::fail(format!(
                "{full:?} did not finish in {limit:?}\n{file_text}"
            )));
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let out = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let context =
        || format!("{full:?}\n--- file\n{file_text}--- stdout\n{stdout}--- stderr\n{stderr}");
    prop_assert!(!stderr.contains("panicked"), "panic: {}", context());
    prop_assert_ne!(out.status.code(), Some(101), "{}", context());
    if out.status.success() {
        prop_assert!(stderr.is_empty(), "{}", context());
        for bad in ["NaN", "inf"] {
            prop_assert!(!stdout.contains(bad), "{bad} in the output: {}", context());
        }
        if let Ok(v) = serde_json::from_str::<serde_json::Value>(&stdout) {
            // serde_json writes a non-finite number as null: only the keys that are
            // documented as optional may be null
            let mut nulls = Vec::new();
            null_keys(&v, "", &mut nulls);
            prop_assert!(
                nulls.iter().all(|k| [
                    ".delay",
                    ".class",
                    ".relative_error",
                    ".standard_score",
                    ".degenerate"
                ]
                .iter()
                .any(|end| k.ends_with(end))),
                "null at {nulls:?}: {}",
                context()
            );
        }
    } else {
        prop_assert!(stdout.is_empty(), "{}", context());
        prop_assert_eq!(stderr.trim_end().lines().count(), 1, "{}", context());
        prop_assert!(stderr.starts_with("error: "), "{}", context());
        prop_assert!(stderr.len() < 1000, "{}", context());
    }
    Ok(())
}

#[test]
fn random_files_and_arguments_never_panic_hang_or_print_a_non_finite_number() {
    let cases = std::env::var("RIDEHOLD_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(96);
    // seeded: the same cases on every run and machine
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::deterministic_rng(RngAlgorithm::ChaCha),
    );
    runner
        .run(&(arguments(), vehicle_file()), |(args, file)| {
            check(&args, &file)
        })
        .unwrap();
}
