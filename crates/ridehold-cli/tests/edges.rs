//! Reliability at the edges of the stage-two features (issue 35): a name given twice, messages
//! that name the real cause, durations and ranges that cannot be honoured. Every refusal is one
//! line naming the field and the reason.

mod common;

use common::*;

/// `--vary damping,damping` moved damping twice per step and printed an optimum whose J1 was
/// not that of the design printed (948.71 N s/m, J1 1.454149 against the design's 1.488439).
/// Every design command refuses the repeat, as `grid` refuses one parameter on both axes.
#[test]
fn a_parameter_varied_twice_is_refused_by_every_design_command() {
    let qcm = example("qcm-section-3-5");
    let pitch = example("table-5-2-pitch");
    for args in [
        vec![
            "optimise",
            &qcm,
            "--objective",
            "comfort",
            "--vary",
            "damping,damping",
        ],
        vec![
            "sweep",
            &qcm,
            "--objective",
            "comfort",
            "--speeds",
            "20:22:1",
            "--vary",
            "damping,spring_stiffness,damping",
        ],
        vec![
            "pareto",
            &pitch,
            "--points",
            "3",
            "--vary",
            "front.damping,front.damping",
        ],
    ] {
        let name = if args[0] == "pareto" {
            "\"front.damping\""
        } else {
            "\"damping\""
        };
        fails_with(run(&args), &["--vary", name, "more than once"]);
    }
}

#[test]
fn a_bound_or_a_constraint_given_twice_is_refused() {
    let qcm = example("qcm-section-3-5");
    fails_with(
        run(&[
            "optimise",
            &qcm,
            "--objective",
            "comfort",
            "--min",
            "damping=100",
            "--min",
            "damping=200",
        ]),
        &["--min", "\"damping\"", "more than once"],
    );
    fails_with(
        run(&[
            "optimise",
            &qcm,
            "--objective",
            "comfort",
            "--constraint",
            "j2<=900",
            "--constraint",
            "j2<=800",
        ]),
        &["--constraint", "\"j2\"", "more than once"],
    );
    // a lower and an upper bound on one name are one bound each, not a repeat
    let v = json(&run(&[
        "optimise",
        &qcm,
        "--objective",
        "comfort",
        "--min",
        "damping=100",
        "--max",
        "damping=5000",
        "--json",
    ]));
    assert_eq!(v["converged"], true, "{v}");
}

/// A record shorter than one time step was simulated as one step and printed "-66 %" with
/// exit 0. A record shorter than ten periods of the slowest mode measures the start of one
/// realisation, not an RMS value: refused, naming the shortest duration accepted.
#[test]
fn a_simulation_too_short_to_estimate_an_rms_is_refused() {
    let pitch = example("table-5-2-pitch");
    for d in ["1e-4", "2"] {
        fails_with(
            run(&["simulate", &pitch, "--duration", d]),
            &["--duration", "periods of the slowest mode", "give at least"],
        );
    }
    // the shortest duration named is accepted
    let err = String::from_utf8(run(&["simulate", &pitch, "--duration", "2"]).stderr).unwrap();
    let minimum: f64 = err
        .split("give at least ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("{err}"));
    let shortest = format!("{}", minimum + 0.1);
    let v = json(&run(&[
        "simulate",
        &pitch,
        "--duration",
        &shortest,
        "--json",
    ]));
    assert!(v["j1"]["relative_error"].is_number(), "{v}");
}

/// A binding travel limit makes the unconstrained QCM values better than the constrained
/// optimum (they break the limit): their penalty is negative and printed with one sign.
#[test]
fn a_negative_qcm_penalty_is_printed_with_one_sign() {
    let out = run(&[
        "optimise",
        &example("qcm-section-3-5"),
        "--objective",
        "comfort",
        "--constraint",
        "suspension_deflection<=0.012",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let line = text
        .lines()
        .find(|l| l.contains("J with the QCM values"))
        .unwrap_or_else(|| panic!("{text}"));
    assert!(line.contains("(-") && !line.contains("+-"), "{line}");
}

/// A cut-off far outside ISO 8608's band sets a time scale far from the car's; a refusal it
/// causes names `road.cutoff` with the corner frequency, not only the model's stiffness.
#[test]
fn a_refusal_caused_by_an_extreme_cutoff_names_road_cutoff() {
    let pitch = std::fs::read_to_string(example("table-5-2-pitch")).unwrap();
    let text = pitch.replacen("[road]", "[road]\ncutoff = 1e6", 1);
    let f = temp_file("extreme-cutoff.toml", &text);
    fails_with(
        run(&["eval", f.to_str().unwrap()]),
        &["cannot be certified", "road.cutoff = 1e6 cycle/m", "rad/s"],
    );
    // a cut-off inside the band is not blamed
    let text = pitch.replacen("[road]", "[road]\ncutoff = 0.01", 1);
    let f = temp_file("band-cutoff.toml", &text);
    let v = json(&run(&["eval", f.to_str().unwrap(), "--json"]));
    assert!(v["j1"].as_f64().unwrap() > 0.0, "{v}");
}

/// A spring given in kN/m (16 N/m) or a damper in kN s/m (1.2 N s/m) is evaluated, with a
/// one-line warning on stderr naming the likely unit typo; the bundled files warn of nothing.
#[test]
fn an_implausible_spring_or_damper_is_a_warning_not_an_error() {
    let text = std::fs::read_to_string(example("qcm")).unwrap();
    for (name, from, to, needle) in [
        (
            "soft-spring.toml",
            "spring_stiffness = 16000.0",
            "spring_stiffness = 16.0",
            "spring stiffness in N/m",
        ),
        (
            "weak-damper.toml",
            "damping = 1200.0",
            "damping = 1.2",
            "damping in N s/m",
        ),
    ] {
        assert!(text.contains(from), "{from}");
        let f = temp_file(name, &text.replacen(from, to, 1));
        let out = run(&["eval", f.to_str().unwrap()]);
        assert!(out.status.success());
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.starts_with("warning: ") && err.contains(needle),
            "{err}"
        );
        assert!(String::from_utf8(out.stdout)
            .unwrap()
            .contains("J1 comfort index"));
    }
    for f in examples() {
        let out = run(&["params", f.to_str().unwrap()]);
        assert!(
            out.stderr.is_empty(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

/// A full car with unequal half tracks has no stationary warp on a white-velocity road: the
/// refusal says so and names the isotropic road and road.cutoff, with either of which the same
/// file evaluates.
#[test]
fn the_unequal_track_refusal_names_the_cut_off() {
    let text = std::fs::read_to_string(example("full-car")).unwrap();
    let at = text.rfind("half_track = 0.765").unwrap();
    let unequal = format!("{}half_track = 0.74{}", &text[..at], &text[at + 18..]);
    let f = temp_file("unequal-tracks.toml", &unequal);
    for command in ["eval", "optimise"] {
        let mut args = vec![command, f.to_str().unwrap()];
        if command == "optimise" {
            args.extend(["--objective", "comfort"]);
        }
        fails_with(
            run(&args),
            &[
                "no stationary variance",
                "road.coherence to isotropic",
                "road.cutoff",
            ],
        );
    }
    let iso = temp_file(
        "unequal-iso.toml",
        &unequal.replacen("[road]", "[road]\ncoherence = \"isotropic\"", 1),
    );
    assert!(run(&["eval", iso.to_str().unwrap()]).status.success());
    let cut = temp_file(
        "unequal-cut.toml",
        &unequal.replacen("[road]", "[road]\ncutoff = 0.011", 1),
    );
    assert!(run(&["eval", cut.to_str().unwrap()]).status.success());
}

/// A vehicle file piped through /dev/stdin is read once, by the command (the check for
/// implausible values reads only regular files).
#[test]
fn a_piped_vehicle_file_is_read_once() {
    use std::io::Write;
    use std::process::{Command, Stdio};
    let text = std::fs::read(example("qcm")).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_ridehold"))
        .args(["eval", "/dev/stdin", "--json"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(&text).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let piped: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        piped["j1"],
        json(&run(&["eval", &example("qcm"), "--json"]))["j1"]
    );
}
