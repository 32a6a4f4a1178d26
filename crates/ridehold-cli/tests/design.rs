//! `ridehold optimise | sweep | grid` end to end.

mod common;

use common::*;

#[test]
fn optimise_every_bundled_vehicle_every_objective() {
    for p in examples() {
        let f = p.to_str().unwrap();
        for objective in ["comfort", "road-holding", "comfort-iso2631"] {
            let v = json(&run(&["optimise", f, "--objective", objective, "--json"]));
            for key in [
                "objective",
                "j",
                "parameters",
                "evaluations",
                "iterations",
                "converged",
                "qcm",
            ] {
                assert!(v.get(key).is_some(), "{f} {objective}: missing {key}");
            }
            assert_eq!(v["objective"], objective);
            assert_eq!(v["converged"], true, "{f} {objective}");
            assert!(v["j"].as_f64().unwrap() <= v["qcm"]["j"].as_f64().unwrap() * (1.0 + 1e-9));
            let params = v["parameters"].as_object().unwrap();
            assert!(!params.is_empty());
            if objective != "road-holding" {
                assert!(params.keys().all(|k| k.ends_with("damping")));
            }
        }
    }
}

#[test]
fn optimise_vary_and_bounds() {
    let f = example("table-5-2");
    let f = f.as_str();
    let v = json(&run(&[
        "optimise",
        f,
        "--objective",
        "road-holding",
        "--vary",
        "front.damping,rear.damping",
        "--json",
    ]));
    assert_eq!(v["parameters"].as_object().unwrap().len(), 2);
    let v = json(&run(&[
        "optimise",
        f,
        "--objective",
        "road-holding",
        "--vary",
        "front.damping",
        "--max",
        "front.damping=1000",
        "--json",
    ]));
    let c = v["parameters"]["front.damping"].as_f64().unwrap();
    assert!(c <= 1000.0 && c > 990.0, "{c}");
    assert!(v["on_bound"]
        .as_array()
        .unwrap()
        .iter()
        .any(|n| n == "front.damping"));
    let text = run(&["optimise", f, "--objective", "comfort"]);
    assert!(text.status.success());
    assert!(String::from_utf8_lossy(&text.stdout).contains("QCM"));
}

#[test]
fn sweep_and_grid() {
    let f = example("qcm");
    let f = f.as_str();
    let out = run(&[
        "sweep",
        f,
        "--objective",
        "road-holding",
        "--speeds",
        "10:30:10",
        "--csv",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4);
    assert!(lines[0].starts_with("speed,j,spring_stiffness,damping"));
    // the QCM optimum does not depend on speed (Eqs. 3.34, 3.35): same parameters at every speed
    let k: Vec<f64> = lines[1..]
        .iter()
        .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
        .collect();
    assert!(k.iter().all(|x| (x / k[0] - 1.0).abs() < 1e-3), "{k:?}");
    let out = run(&[
        "grid",
        f,
        "--objective",
        "comfort",
        "--x",
        "spring_stiffness=10000:20000:3",
        "--y",
        "damping=500:1500:4",
        "--csv",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().count(), 1 + 12);
    // the header names the two parameters and the index
    assert_eq!(text.lines().next().unwrap(), "spring_stiffness,damping,j1");
    let v = json(&run(&[
        "grid",
        f,
        "--objective",
        "road-holding",
        "--x",
        "spring_stiffness=10000:20000:3",
        "--y",
        "damping=500:1500:4",
        "--json",
    ]));
    assert_eq!(v["j"].as_array().unwrap().len(), 12);
}

#[test]
fn pareto_front_of_every_bundled_vehicle() {
    for p in examples() {
        let f = p.to_str().unwrap();
        let v = json(&run(&["pareto", f, "--points", "4", "--json"]));
        let pts = v["points"].as_array().unwrap();
        assert!(v["initial"]["j1"].as_f64().unwrap() > 0.0, "{f}");
        assert_eq!(pts.len(), 4, "{f}");
        for w in pts.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            assert!(
                b["j1"].as_f64().unwrap() <= a["j1"].as_f64().unwrap() * (1.0 + 1e-9),
                "{f}"
            );
            assert!(
                b["j2"].as_f64().unwrap() >= a["j2"].as_f64().unwrap() * (1.0 - 1e-9),
                "{f}"
            );
        }
    }
    let f = example("qcm");
    let out = run(&["pareto", &f, "--points", "3", "--csv"]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.starts_with("weight,j1,j2,spring_stiffness,damping,converged"));
    assert_eq!(text.lines().count(), 4);
    fails(run(&["pareto", &f, "--points", "1"]), "--points");
}

#[test]
fn bad_design_arguments() {
    let f = example("qcm");
    let f = f.as_str();
    fails(run(&["optimise", f, "--objective", "speed"]), "--objective");
    fails(
        run(&[
            "optimise",
            f,
            "--objective",
            "comfort",
            "--vary",
            "sprung_mass",
        ]),
        "sprung_mass",
    );
    fails(
        run(&["optimise", f, "--objective", "comfort", "--min", "damping"]),
        "NAME=VALUE",
    );
    fails(
        run(&[
            "optimise",
            f,
            "--objective",
            "comfort",
            "--min",
            "damping=x",
        ]),
        "not a number",
    );
    fails(
        run(&[
            "optimise",
            f,
            "--objective",
            "comfort",
            "--min",
            "damping=3000",
            "--max",
            "damping=2000",
        ]),
        "not below",
    );
    fails(
        run(&[
            "optimise",
            f,
            "--objective",
            "comfort",
            "--min",
            "spring_stiffness=1",
        ]),
        "not varied",
    );
    fails(
        run(&["sweep", f, "--objective", "comfort", "--speeds", "10:5:1"]),
        "--speeds",
    );
    fails(
        run(&["sweep", f, "--objective", "comfort", "--speeds", "1:5"]),
        "--speeds",
    );
    fails(
        run(&["sweep", f, "--objective", "comfort", "--speeds", "0:5:1"]),
        "positive",
    );
    fails(
        run(&[
            "grid",
            f,
            "--objective",
            "comfort",
            "--x",
            "spring=1:2:3",
            "--y",
            "damping=1:2:3",
        ]),
        "unknown parameter",
    );
    fails(
        run(&[
            "grid",
            f,
            "--objective",
            "comfort",
            "--x",
            "spring_stiffness=1:2",
            "--y",
            "damping=1:2:3",
        ]),
        "--x",
    );
    fails(
        run(&[
            "grid",
            f,
            "--objective",
            "comfort",
            "--x",
            "spring_stiffness=-5:2:3",
            "--y",
            "damping=1:2:3",
        ]),
        "spring_stiffness",
    );
}
