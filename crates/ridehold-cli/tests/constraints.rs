//! `--constraint`, the reports at every optimum, `eval --speeds` and `params` (issue 13).

mod common;

use common::*;

fn vary_all() -> [&'static str; 2] {
    [
        "--vary",
        "front.spring_stiffness,front.damping,rear.spring_stiffness,rear.damping",
    ]
}

/// The constrained pitch-car optimum re-evaluated with `eval` meets every limit (the numbers
/// of the library test against SciPy's SLSQP: J1 = 0.309027254 m/s^2).
#[test]
fn a_constrained_optimum_meets_every_limit_when_re_evaluated() {
    let pitch = example("table-5-2-pitch");
    let [v, list] = vary_all();
    let o = json(&run(&[
        "optimise",
        &pitch,
        "--objective",
        "comfort",
        v,
        list,
        "--constraint",
        "suspension_deflection.front<=0.012",
        "--constraint",
        "suspension_deflection.rear<=0.012",
        "--constraint",
        "j2<=700",
        "--json",
    ]));
    assert_eq!(o["converged"], true);
    let cs = o["constraints"].as_array().unwrap();
    assert_eq!(cs.len(), 3);
    for c in cs {
        for key in ["name", "limit", "value", "active"] {
            assert!(c.get(key).is_some(), "{c}");
        }
    }
    assert_eq!(cs[2]["active"], true);
    // write the optimum into the file and evaluate it
    let text = std::fs::read_to_string(&pitch).unwrap();
    let p = &o["parameters"];
    let mut out = String::new();
    let mut section = "";
    for line in text.lines() {
        if line.starts_with('[') {
            section = line.trim_matches(|c| c == '[' || c == ']');
        }
        let key = line.split('=').next().unwrap_or("").trim();
        let name = format!("{section}.{key}");
        match p.get(&name) {
            Some(value) if !section.is_empty() => out += &format!("{key} = {value}\n"),
            _ => out += &format!("{line}\n"),
        }
    }
    let file = temp_file("optimum.toml", &out);
    let e = json(&run(&["eval", file.to_str().unwrap(), "--json"]));
    assert!(e["j2"].as_f64().unwrap() <= 700.0 * (1.0 + 1e-6));
    for w in e["wheels"].as_array().unwrap() {
        assert!(w["suspension_deflection_rms"].as_f64().unwrap() <= 0.012 * (1.0 + 1e-6));
    }
    assert!((e["j1"].as_f64().unwrap() / 0.309027254 - 1.0).abs() < 1e-5);
    // both indices at the optimum and for the file's own design
    assert!((o["design"]["j1"].as_f64().unwrap() - e["j1"].as_f64().unwrap()).abs() < 1e-9);
    assert!(
        o["initial"]["wheels"][0]["tyre_load_ratio"]
            .as_f64()
            .unwrap()
            > 0.0
    );
}

#[test]
fn free_springs_for_comfort_are_reported_degenerate() {
    let [v, list] = vary_all();
    let o = json(&run(&[
        "optimise",
        &example("table-5-2-pitch"),
        "--objective",
        "comfort",
        v,
        list,
        "--json",
    ]));
    let on_bound: Vec<&str> = o["on_bound"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_str().unwrap())
        .collect();
    assert!(on_bound.contains(&"front.spring_stiffness"), "{on_bound:?}");
    assert!(o["degenerate"]
        .as_str()
        .unwrap()
        .contains("--constraint 'suspension_deflection"));
}

#[test]
fn constraint_errors_are_one_line_naming_the_constraint() {
    let pitch = example("table-5-2-pitch");
    fails_with(
        run(&[
            "optimise",
            &pitch,
            "--objective",
            "comfort",
            "--constraint",
            "travel<=0.01",
        ]),
        &["--constraint", "travel", "suspension_deflection.front"],
    );
    fails(
        run(&[
            "optimise",
            &pitch,
            "--objective",
            "comfort",
            "--constraint",
            "j2=700",
        ]),
        "--constraint: expected NAME<=LIMIT",
    );
    fails_with(
        run(&[
            "optimise",
            &example("qcm-section-3-5"),
            "--objective",
            "comfort",
            "--constraint",
            "tyre_load.wheel<=1",
        ]),
        &["--constraint", "tyre_load.wheel <= 1 cannot be met"],
    );
}

#[test]
fn sweep_and_pareto_take_constraints_and_report_both_indices() {
    let pitch = example("table-5-2-pitch");
    let out = run(&[
        "sweep",
        &pitch,
        "--objective",
        "comfort",
        "--speeds",
        "20:22:1",
        "--constraint",
        "suspension_deflection.front<=0.007",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = header
        .iter()
        .position(|h| *h == "suspension_deflection.front")
        .unwrap();
    assert!(header.contains(&"j1") && header.contains(&"tyre_load_ratio.rear"));
    for line in text.lines().skip(1) {
        let travel: f64 = line.split(',').nth(col).unwrap().parse().unwrap();
        assert!(travel <= 0.007 * (1.0 + 1e-6), "{line}");
    }
    let front = json(&run(&[
        "pareto",
        &pitch,
        "--points",
        "3",
        "--constraint",
        "suspension_deflection.rear<=0.007",
        "--json",
    ]));
    for p in front["points"].as_array().unwrap() {
        let travel = p["design"]["wheels"][1]["suspension_deflection_rms"]
            .as_f64()
            .unwrap();
        assert!(travel <= 0.007 * (1.0 + 1e-6), "{p}");
    }
}

/// `eval --speeds` equals one `eval --speed` per speed.
#[test]
fn eval_over_speeds_equals_single_evaluations() {
    let pitch = example("table-5-2-pitch");
    let all = json(&run(&["eval", &pitch, "--speeds", "10:30:10", "--json"]));
    let all = all.as_array().unwrap();
    assert_eq!(all.len(), 3);
    for (i, v) in ["10", "20", "30"].iter().enumerate() {
        let one = json(&run(&["eval", &pitch, "--speed", v, "--json"]));
        assert_eq!(all[i]["j1"], one["j1"]);
        assert_eq!(all[i]["j2"], one["j2"]);
        assert_eq!(all[i]["road"]["speed"], one["road"]["speed"]);
        assert_eq!(all[i]["iso2631"]["total"], one["iso2631"]["total"]);
    }
    let csv = run(&["eval", &pitch, "--speeds", "10:30:10", "--csv"]);
    let text = String::from_utf8(csv.stdout).unwrap();
    assert_eq!(text.lines().count(), 4);
    assert!(text.starts_with("speed,j1,j2,iso2631_total,tyre_load.front"));
    // the CSV's ISO column is the JSON's value, to the digit
    for (line, one) in text.lines().skip(1).zip(all) {
        let total: f64 = line.split(',').nth(3).unwrap().parse().unwrap();
        assert_eq!(
            total.to_bits(),
            one["iso2631"]["total"].as_f64().unwrap().to_bits()
        );
    }
    fails(run(&["eval", &pitch, "--speeds", "0:10:1"]), "--speeds");
}

#[test]
fn params_lists_every_parameter_with_unit_and_marks_the_design_ones() {
    let v = json(&run(&["params", &example("table-5-2-pitch"), "--json"]));
    let list = v["parameters"].as_array().unwrap();
    // 13 of the thesis and head_ahead, 0 when the file does not give it
    assert_eq!(list.len(), 14);
    let find = |n: &str| list.iter().find(|p| p["name"] == n).unwrap().clone();
    assert_eq!(find("head_ahead")["value"], 0.0);
    assert_eq!(find("front.damping")["unit"], "N s/m");
    assert_eq!(find("front.damping")["design"], true);
    assert_eq!(find("pitch_inertia")["unit"], "kg m^2");
    assert_eq!(find("sprung_mass")["design"], false);
    assert_eq!(find("cg_to_rear_axle")["value"], 1.062);
    // an unknown name points to it
    fails(
        run(&[
            "optimise",
            &example("table-5-2-pitch"),
            "--objective",
            "comfort",
            "--vary",
            "front.dampr",
        ]),
        "ridehold params FILE",
    );
}

/// A Pareto point whose spring collapses under the comfort weight is flagged (CSV column and
/// JSON advice), and a floor on that spring cures it.
#[test]
fn pareto_points_with_collapsed_springs_are_flagged() {
    let car = example("full-car");
    let front = json(&run(&["pareto", &car, "--points", "4", "--json"]));
    let points = front["points"].as_array().unwrap();
    // the road-holding end is proper; further on the front spring goes to 0
    assert!(points[0]["degenerate"].is_null(), "{}", points[0]);
    let flagged: Vec<&serde_json::Value> = points
        .iter()
        .filter(|p| !p["degenerate"].is_null())
        .collect();
    assert!(!flagged.is_empty(), "{front}");
    for p in &flagged {
        assert!(p["weight"].as_f64().unwrap() > 0.0);
        assert!(p["degenerate"].as_str().unwrap().contains("--min"), "{p}");
        assert!(p["on_bound"]
            .as_array()
            .unwrap()
            .iter()
            .any(|n| n.as_str().unwrap().ends_with("spring_stiffness")));
    }
    let csv = String::from_utf8(run(&["pareto", &car, "--points", "4"]).stdout).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "degenerate").unwrap();
    let marked = csv
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(col) == Some("true"))
        .count();
    assert_eq!(marked, flagged.len());
    // a floor on both springs: no point is degenerate, not even the comfort end (w = 1), and
    // every one converges (a floor on the front spring alone leaves the rear one to collapse
    // at the comfort end)
    let floored = json(&run(&[
        "pareto",
        &car,
        "--points",
        "4",
        "--min",
        "front.spring_stiffness=10000",
        "--min",
        "rear.spring_stiffness=10000",
        "--json",
    ]));
    let weights: Vec<f64> = floored["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["weight"].as_f64().unwrap())
        .collect();
    assert_eq!(weights.first(), Some(&0.0));
    assert_eq!(weights.last(), Some(&1.0), "both ends of the front");
    for p in floored["points"].as_array().unwrap() {
        assert!(p["degenerate"].is_null(), "{p}");
        assert_eq!(p["converged"], true, "{p}");
    }
}

/// The sweep's CSV flags the speeds whose optimum is degenerate: every speed of a free comfort
/// sweep, no speed of a road-holding one.
#[test]
fn sweep_csv_flags_degenerate_optima() {
    let pitch = example("table-5-2-pitch");
    let [v, list] = vary_all();
    let column = |objective: &str| -> Vec<String> {
        let out = run(&[
            "sweep",
            &pitch,
            "--objective",
            objective,
            v,
            list,
            "--speeds",
            "20:22:1",
        ]);
        let text = String::from_utf8(out.stdout).unwrap();
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        let col = header.iter().position(|h| *h == "degenerate").unwrap();
        text.lines()
            .skip(1)
            .map(|l| l.split(',').nth(col).unwrap().to_string())
            .collect()
    };
    assert_eq!(column("comfort"), ["true", "true", "true"]);
    assert_eq!(column("road-holding"), ["false", "false", "false"]);
}

/// A degenerate constrained problem (comfort over all four rates with only the front travel
/// limited: the rear rates run towards 0) is one line naming the stall and the rates, not
/// "cannot be met"; when it ends outside the limit after meeting it, the text report says why
/// the reported design did not converge. The same cases as the library's
/// `a_stalled_degenerate_problem_is_not_called_infeasible`.
#[test]
fn a_stall_and_an_unconverged_optimum_are_said_so() {
    let pitch = example("table-5-2-pitch");
    let [v, list] = vary_all();
    let limited = |limit: &str| {
        run(&[
            "optimise",
            &pitch,
            "--objective",
            "comfort",
            v,
            list,
            "--speed",
            "10",
            "--constraint",
            &format!("suspension_deflection.front<={limit}"),
        ])
    };
    fails_with(
        limited("0.006"),
        &["--constraint", "stalled", "rear.", "lower bound"],
    );
    let out = limited("0.008");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("not converged: Constraints: the iteration ended outside the limits"),
        "{text}"
    );
}

/// `eval --road B,C,D` equals one `eval --road X` per class, and every wheel carries its static
/// load, its tyre-load ratio and its lift-off probability (rising with the road's roughness).
#[test]
fn eval_over_classes_equals_single_evaluations_with_the_wheel_loads() {
    let pitch = example("table-5-2-pitch");
    let all = json(&run(&["eval", &pitch, "--road", "B,C,D", "--json"]));
    let all = all.as_array().unwrap();
    assert_eq!(all.len(), 3);
    let mut lift = 0.0;
    for (i, class) in ["B", "C", "D"].iter().enumerate() {
        let one = json(&run(&["eval", &pitch, "--road", class, "--json"]));
        assert_eq!(all[i]["road"]["class"], *class);
        assert_eq!(all[i]["j1"], one["j1"]);
        assert_eq!(all[i]["wheels"], one["wheels"]);
        let front = &one["wheels"][0];
        let ratio =
            front["tyre_load_rms"].as_f64().unwrap() / front["static_load"].as_f64().unwrap();
        assert!((front["tyre_load_ratio"].as_f64().unwrap() / ratio - 1.0).abs() < 1e-15);
        let p = front["lift_off_probability"].as_f64().unwrap();
        assert!(p > lift && p < 0.5, "{class}: {p}");
        lift = p;
    }
    // the Table 5.2 car's front static load: its share of the body by the lever rule plus its wheel
    let s = json(&run(&["modes", &pitch, "--json"]));
    assert_eq!(
        all[0]["wheels"][0]["static_load"],
        s["static"]["corners"][0]["tyre_load"]
    );
    let csv = run(&[
        "eval", &pitch, "--road", "B,C", "--speeds", "10:20:10", "--csv",
    ]);
    let text = String::from_utf8(csv.stdout).unwrap();
    assert_eq!(text.lines().count(), 5, "{text}");
    assert!(
        text.starts_with("class,speed,j1,j2,iso2631_total"),
        "{text}"
    );
    fails(run(&["eval", &pitch, "--csv"]), "--csv");
    fails(run(&["eval", &pitch, "--road", "B,Q"]), "--road");
}

/// A QCM baseline that beats a constrained optimum (a negative penalty) does so by breaking a
/// limit: the report names it with its value, and the JSON lists it under "qcm.violated".
#[test]
fn a_qcm_baseline_that_breaks_a_limit_is_flagged() {
    let qcm = example("qcm");
    let args = [
        "optimise",
        &qcm,
        "--objective",
        "comfort",
        "--constraint",
        "suspension_deflection<=0.01",
    ];
    let text = String::from_utf8(run(&args).stdout).unwrap();
    assert!(
        text.contains("the QCM values break the limits: suspension_deflection = 0.016066"),
        "{text}"
    );
    let mut with_json = args.to_vec();
    with_json.push("--json");
    let v = json(&run(&with_json));
    let travel = v["qcm"]["violated"]["suspension_deflection"]
        .as_f64()
        .unwrap();
    assert!(
        travel > 0.01 && v["qcm"]["penalty"].as_f64().unwrap() < 0.0,
        "{v}"
    );
    // without limits nothing is flagged
    let free = json(&run(&[
        "optimise",
        &qcm,
        "--objective",
        "comfort",
        "--json",
    ]));
    assert!(free["qcm"]["violated"].as_object().unwrap().is_empty());
}

/// A sweep keeps what it found: the speeds where the limits cannot be met get their row with a
/// status and a reason (empty fields otherwise), stderr names them, and the exit status is 0;
/// only a sweep without any optimum fails. The speeds that succeed equal `optimise` there.
#[test]
fn a_sweep_keeps_the_speeds_it_solved() {
    let pitch = example("table-5-2-pitch");
    let limits = [
        "--constraint",
        "j1<=0.3",
        "--constraint",
        "suspension_deflection.front<=0.005",
        "--constraint",
        "suspension_deflection.rear<=0.005",
    ];
    let mut args = vec![
        "sweep",
        &pitch,
        "--objective",
        "road-holding",
        "--speeds",
        "10:30:10",
    ];
    args.extend(limits);
    let out = run(&args);
    assert!(out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.starts_with("warning: --speeds: no optimum at 2 of 3 speeds (20, 30 m/s)"),
        "{err}"
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    assert_eq!(header[header.len() - 2..], ["status", "reason"]);
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 3);
    for row in &rows {
        assert_eq!(row.len(), header.len(), "{row:?}");
    }
    assert_eq!(rows[0][header.len() - 2], "converged");
    for row in &rows[1..] {
        assert_eq!(row[header.len() - 2], "failed");
        assert!(
            row[1].is_empty() && row[header.len() - 1].contains("j1 <= 0.3"),
            "{row:?}"
        );
    }
    let mut one = vec![
        "optimise",
        &pitch,
        "--objective",
        "road-holding",
        "--speed",
        "10",
        "--json",
    ];
    one.extend(limits);
    let j: f64 = rows[0][1].parse().unwrap();
    let alone = json(&run(&one))["j"].as_f64().unwrap();
    assert!((j / alone - 1.0).abs() < 1e-6, "{j} vs {alone}");
    // no speed solved: one line, the first reason
    let mut none = vec![
        "sweep",
        &pitch,
        "--objective",
        "road-holding",
        "--speeds",
        "20:30:10",
    ];
    none.extend(limits);
    fails(run(&none), "no optimum at any speed; at 20 m/s");
}

/// A front keeps the points it found: a weight whose optimisation fails gets its row with its
/// status and reason, stderr names it, and the command succeeds. On the full car's ISO 2631-1
/// front of three points the middle weight walks to a design whose weighted covariance cannot
/// be certified (estimated error 5.5e-7 against 1e-9); both ends are found.
#[test]
fn a_front_keeps_its_points_past_a_failed_weight() {
    let car = example("full-car");
    let args = [
        "pareto",
        &car,
        "--points",
        "3",
        "--comfort",
        "comfort-iso2631",
    ];
    let out = run(&[&args[..], &["--json"]].concat());
    assert!(out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    let points = json(&out)["points"].as_array().unwrap().clone();
    assert_eq!(points.len(), 3);
    let failed: Vec<&serde_json::Value> =
        points.iter().filter(|p| p["status"] == "failed").collect();
    assert!(!failed.is_empty(), "{points:?}");
    for p in &failed {
        let w = p["weight"].as_f64().unwrap();
        assert!(w > 0.0, "the road-holding end always has its point");
        assert!(
            p["reason"]
                .as_str()
                .unwrap()
                .contains("cannot be certified"),
            "{p}"
        );
        assert!(stderr.contains(&format!("w = {w}")), "{stderr}");
    }
    assert_eq!(points[0]["status"], "converged");
    // the CSV: one row per weight, the failed one with empty fields, its status and reason
    let csv = String::from_utf8(run(&args).stdout).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 4, "{csv}");
    let columns = lines[0].split(',').count();
    assert!(lines[0].ends_with(",status,reason"));
    for l in &lines[1..] {
        assert_eq!(l.split(',').count(), columns, "{l}");
    }
    assert!(lines
        .iter()
        .any(|l| l.contains(",failed,the result cannot be certified")));
}
