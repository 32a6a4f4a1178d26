//! Issue 34.4 end to end: `[tolerance]` and `eval --tolerance` (JSON and text), reproducible by
//! seed, and every bad input refused in one line naming the key or the flag.

mod common;

use common::*;

/// The Table 5.2 pitch car with `extra` appended.
fn pitch_with(name: &str, extra: &str) -> String {
    let text = std::fs::read_to_string(example("table-5-2-pitch")).unwrap();
    temp_file(name, &format!("{text}\n{extra}"))
        .to_str()
        .unwrap()
        .to_string()
}

const TOLERANCE: &str = "[tolerance]\n\"front.damping\" = 0.1\n\"rear.damping\" = 0.1\n";

#[test]
fn eval_tolerance_reports_the_bound_the_monte_carlo_and_the_yield() {
    let file = pitch_with("tol.toml", TOLERANCE);
    let args = [
        "eval",
        &file,
        "--tolerance",
        "--samples",
        "2000",
        "--seed",
        "5",
        "--constraint",
        "suspension_deflection.front<=0.0058",
        "--json",
    ];
    let v = json(&run(&args));
    let t = &v["tolerance"];
    assert_eq!(t["samples"], 2000);
    assert_eq!(t["distribution"], "uniform");
    assert_eq!(t["parameters"]["front.damping"]["tolerance"], 0.1);
    assert_eq!(t["j1"]["nominal"], v["j1"]);
    for index in ["j1", "j2", "iso2631"] {
        let s = &t[index];
        let f = |k: &str| s[k].as_f64().unwrap();
        assert!(
            f("min") <= f("mean") && f("mean") <= f("max"),
            "{index}: {s}"
        );
        assert!(f("p95") <= f("max") && f("std") > 0.0, "{index}: {s}");
        assert!(f("linear_best") <= f("nominal") && f("nominal") <= f("linear_worst"));
    }
    let y = t["yield"]["all"].as_f64().unwrap();
    assert!(
        y > 0.0 && y < 1.0,
        "a limit inside the spread of the travel: {y}"
    );
    assert_eq!(t["yield"]["constraints"]["suspension_deflection.front"], y);
    // the same seed, the same study
    assert_eq!(json(&run(&args))["tolerance"], *t);
    let text =
        String::from_utf8(run(&["eval", &file, "--tolerance", "--samples", "500"]).stdout).unwrap();
    assert!(
        text.contains("tolerances, each uniform in its band (500 designs, seed 1)"),
        "{text}"
    );
    assert!(text.contains("front.damping 1440 within 10 %"), "{text}");
}

#[test]
fn bad_tolerances_are_one_line() {
    for (extra, needle) in [
        (
            "[tolerance]\n\"front.damping\" = 1.0",
            "tolerance.front.damping: a relative tolerance must be above 0 and below 1",
        ),
        (
            "[tolerance]\n\"front.damping\" = -0.1",
            "tolerance.front.damping: a relative tolerance",
        ),
        (
            "[tolerance]\n\"front.dampr\" = 0.1",
            "tolerance.front.dampr: unknown parameter",
        ),
        (
            "[tolerance]\n\"front.damping\" = \"ten\"",
            "tolerance.front.damping: expected a number",
        ),
    ] {
        fails(
            run(&["eval", &pitch_with("bad-tol.toml", extra), "--tolerance"]),
            needle,
        );
    }
    fails(
        run(&["eval", &example("table-5-2-pitch"), "--tolerance"]),
        "--tolerance: the file has no [tolerance] table",
    );
    let file = pitch_with("tol-flags.toml", TOLERANCE);
    fails(
        run(&["eval", &file, "--tolerance", "--samples", "0"]),
        "--samples: must be 1 to 1000000",
    );
    fails(
        run(&["eval", &file, "--tolerance", "--speeds", "10:20:10"]),
        "cannot be used with",
    );
    let mass = pitch_with("tol-mass.toml", "[tolerance]\nsprung_mass = 0.1");
    fails(
        run(&["eval", &mass, "--tolerance"]),
        "is not a design parameter",
    );
}
