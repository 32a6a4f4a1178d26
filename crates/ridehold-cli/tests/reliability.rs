//! Reliability at the edges (issue 14), one test per category: output errors, hangs, unbounded
//! memory, silently wrong numbers, wrong refusals and the small things. Every hostile input
//! ends in bounded time with either a finite, certified result or one line naming the field.

mod common;

use std::io::Read;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::*;

/// [`temp_file`] as a string argument.
fn vehicle_file(name: &str, text: &str) -> String {
    temp_file(name, text).to_string_lossy().into_owned()
}

fn quarter_car(ms: &str, mu: &str, kt: &str, ks: &str, c: &str, road: &str) -> String {
    format!(
        "model = \"quarter-car\"\nsprung_mass = {ms}\nunsprung_mass = {mu}\ntyre_stiffness = {kt}\n\
         spring_stiffness = {ks}\ndamping = {c}\n[road]\n{road}\nspeed = 25.0\n"
    )
}

/// The pitch car of Table 5.2 with `from` replaced by `to` in its file.
fn pitch_with(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(example("table-5-2-pitch")).unwrap();
    assert!(text.contains(from), "{from}");
    text.replacen(from, to, 1)
}

/// Runs with a deadline: a hang is a failure, not a stuck test.
fn run_within(args: &[&str], limit: Duration) -> std::process::Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ridehold"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return child.wait_with_output().unwrap();
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("{args:?} did not finish within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

// ---- output errors -------------------------------------------------------------------------

/// A reader that closes the pipe after the first bytes, like `| head -c 10`.
fn closed_pipe(args: &[&str]) -> (std::process::ExitStatus, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ridehold"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let mut first = [0u8; 10];
    let _ = stdout.read(&mut first);
    drop(stdout);
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    (child.wait().unwrap(), err)
}

#[test]
fn a_closed_pipe_ends_quietly() {
    let pitch = example("table-5-2-pitch");
    for args in [
        vec!["road", "--class", "B", "--length", "20000", "--dx", "0.05"],
        vec!["eval", pitch.as_str()],
        vec![
            "grid",
            pitch.as_str(),
            "--objective",
            "comfort",
            "--x",
            "front.damping=500:3000:200",
            "--y",
            "rear.damping=500:3000:50",
        ],
    ] {
        let (status, err) = closed_pipe(&args);
        assert!(err.is_empty(), "{args:?}: {err}");
        assert!(status.success(), "{args:?}: {status:?}");
    }
}

#[cfg(target_os = "linux")]
#[test]
fn a_full_disk_is_one_line_and_a_failure() {
    let full = || std::fs::File::create("/dev/full").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_ridehold"))
        .args(["eval", &example("table-5-2-pitch")])
        .stdout(full())
        .output()
        .unwrap();
    fails(out, "cannot write the output");
    // an error message into a full stderr: still no panic, still a failure
    let out = Command::new(env!("CARGO_BIN_EXE_ridehold"))
        .args(["eval", "no-such-file.toml"])
        .stderr(full())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    // help into a full stdout
    let out = Command::new(env!("CARGO_BIN_EXE_ridehold"))
        .arg("--help")
        .stdout(full())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
}

// ---- hangs ---------------------------------------------------------------------------------

#[test]
fn extreme_finite_values_end_in_bounded_time() {
    let limit = Duration::from_secs(20);
    let files = [
        vehicle_file(
            "subnormal-mass.toml",
            &pitch_with("sprung_mass = 600.0", "sprung_mass = 1e-310"),
        ),
        vehicle_file(
            "stiff-tyre-tiny-wheel.toml",
            &pitch_with(
                "unsprung_mass = 26.0\ntyre_stiffness = 105000.0",
                "unsprung_mass = 1e-6\ntyre_stiffness = 1e300",
            ),
        ),
        vehicle_file(
            "quarter-subnormal.toml",
            &quarter_car("1e-310", "35", "150000", "16000", "1200", "class = \"C\""),
        ),
    ];
    for f in &files {
        for cmd in ["eval", "simulate"] {
            let out = run_within(&[cmd, f], limit);
            fails_with(
                out,
                &[
                    f.as_str(),
                    "not finite",
                    "furthest from the bundled car of this model",
                ],
            );
        }
    }
}

#[test]
fn a_grid_is_capped_in_total_not_only_per_axis() {
    let out = run(&[
        "grid",
        &example("table-5-2-pitch"),
        "--objective",
        "comfort",
        "--x",
        "front.damping=1000:2000:100000",
        "--y",
        "rear.damping=1000:2000:100000",
    ]);
    fails_with(out, &["--x/--y", "1.000e10 points", "1000000"]);
}

// ---- unbounded memory ----------------------------------------------------------------------

#[test]
fn sizes_beyond_the_limits_are_refused_naming_the_number() {
    fails_with(
        run(&["road", "--class", "B", "--length", "1e8"]),
        &["--length", "8388608"],
    );
    let pitch = example("table-5-2-pitch");
    // the road is streamed, so memory does not bound a simulation: its time does (MAX_STEPS,
    // 2^31 steps; 1e7 s of the pitch car at 0.6 ms is 1.6e10)
    fails_with(
        run(&["simulate", &pitch, "--duration", "1e7"]),
        &["--duration", "2.147e9 steps", "at most"],
    );
    // a very stiff tyre makes the time step tiny: the same budget, named
    let stiff = vehicle_file(
        "stiff-tyre.toml",
        &pitch_with("tyre_stiffness = 105000.0", "tyre_stiffness = 1e13"),
    );
    fails_with(
        run(&["simulate", &stiff, "--duration", "1200"]),
        &["--duration", "2.147e9 steps"],
    );
}

#[cfg(target_os = "linux")]
#[test]
fn vehicle_files_are_read_with_a_size_limit() {
    fails_with(run(&["eval", "/dev/zero"]), &["/dev/zero", "1048576 bytes"]);
    let big = vehicle_file("big.toml", &format!("# {}\n", "x".repeat(2 << 20)));
    fails_with(run(&["eval", &big]), &["1048576 bytes"]);
}

// ---- silently wrong numbers ----------------------------------------------------------------

#[test]
fn a_huge_duration_is_refused_not_wrapped() {
    for d in ["1e300", "1.8e19", "1e17"] {
        fails_with(
            run(&["simulate", &example("table-5-2-pitch"), "--duration", d]),
            &["--duration", "beyond the budget"],
        );
    }
}

/// $J \propto \sqrt{G_d(n_0)}$ exactly (linearity), so the answer on a road of $10^{300}$ m$^3$
/// is finite, about $10^{150}$: it must be printed finite, and equal the class C answer scaled.
#[test]
fn an_extreme_road_level_gives_the_finite_scaled_answer() {
    let normal = vehicle_file(
        "qcm-c.toml",
        &quarter_car("250", "35", "150000", "16000", "1200", "gd_n0 = 256e-6"),
    );
    let rough = vehicle_file(
        "qcm-rough.toml",
        &quarter_car("250", "35", "150000", "16000", "1200", "gd_n0 = 1e300"),
    );
    let a = json(&run(&["eval", &normal, "--json"]));
    let b = json(&run(&["eval", &rough, "--json"]));
    let scale = (1e300f64 / 256e-6).sqrt();
    for key in ["j1", "j2", "vertical_acceleration_rms"] {
        let (x, y) = (a[key].as_f64().unwrap(), b[key].as_f64().unwrap());
        assert!(y.is_finite(), "{key}: {y}");
        // the same solve scaled by sqrt(q): equal to rounding of the scale factor
        assert!(
            (y / (x * scale) - 1.0).abs() < 1e-12,
            "{key}: {y} vs {x} * {scale}"
        );
    }
    for w in b["wheels"].as_array().unwrap() {
        assert!(w["tyre_load_rms"].as_f64().unwrap().is_finite());
    }
    // the table prints it in scientific notation, not as 150 digits
    let out = run(&["eval", &rough]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("e151 m/s^2"), "{text}");
    assert!(text.lines().all(|l| l.len() < 120), "{text}");
}

/// A 35 mg body on a road-car suspension: the closed form (Eq. 3.16) gives J1 = 9.83e6 m/s^2,
/// double precision cannot resolve the wheel mode's damping (its real part is ~1e-10 of the
/// body's time scale) and the fast solve is 144 % off. It must be refused, not printed.
#[test]
fn an_uncertifiable_result_is_refused() {
    let f = vehicle_file(
        "milligram-body.toml",
        &quarter_car("35e-6", "35", "150000", "16000", "1200", "class = \"C\""),
    );
    fails_with(
        run(&["eval", &f]),
        &["cannot be certified", "sprung_mass = 3.500e-5"],
    );
    // the simulation's covariance reference is the same certified analysis
    fails(
        run(&["simulate", &f, "--duration", "10"]),
        "cannot be certified",
    );
}

// ---- wrong refusals ------------------------------------------------------------------------

/// In-phase inputs on the symmetric Table 5.1 car leave pitch unexcited (P semi-definite), so
/// stability is decided without the covariance. With dampers of 1e-9 N s/m the pitch mode's
/// eigenvalue has Re = -1.2e-12 1/s, inside the rounding of the eigenvalues of A (1e-10); the
/// mode-wise damping certificate proves it stable. J1 ~ 1/sqrt(c) (Eq. 3.16's c-term
/// dominates): the answer is finite and large.
#[test]
fn a_stable_car_with_a_nearly_undamped_mode_is_not_refused() {
    let text = std::fs::read_to_string(example("table-5-1")).unwrap();
    let text = text.replace("correlation = \"delayed\"", "correlation = \"in-phase\"");
    let mut lines: Vec<String> = Vec::new();
    for l in text.lines() {
        if l.trim_start().starts_with("damping") {
            lines.push("damping = 1e-9".into());
        } else {
            lines.push(l.into());
        }
    }
    let f = vehicle_file("nearly-undamped.toml", &(lines.join("\n") + "\n"));
    let r = json(&run(&["eval", &f, "--json"]));
    let j1 = r["j1"].as_f64().unwrap();
    assert!(j1.is_finite() && j1 > 1e4, "{j1}");
}

/// A body of almost no pitch inertia, every damper positive: every mode is damped by its own
/// dampers, so the car is stable, and what double precision cannot do is certify its
/// covariance. It was once called "not asymptotically stable" with an eigenvalue printed as
/// 0 + 5.9i and no parameter named: against the 1e9 times larger damping of the pitch
/// direction, the heave mode's damping looked like rounding.
#[test]
fn a_tiny_inertia_is_a_refusal_naming_it_never_instability() {
    for inertia in ["1e-3", "1e-6", "1e-9", "1e-12"] {
        let f = vehicle_file(
            &format!("tiny-inertia-{inertia}.toml"),
            &pitch_with(
                "pitch_inertia = 1100.0",
                &format!("pitch_inertia = {inertia}"),
            ),
        );
        let out = run(&["eval", &f]);
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        assert!(!out.status.success(), "{inertia}: {err}");
        assert!(
            !err.contains("not asymptotically stable"),
            "{inertia}: {err}"
        );
        assert!(
            err.contains("cannot be certified") && err.contains("pitch_inertia = 1.000e"),
            "{inertia}: {err}"
        );
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    }
}

/// A very loose bound must not move the start or the optimum (the Table 5.2 road-holding
/// optimum, README: J = 564.546660 N).
#[test]
fn a_loose_bound_leaves_the_optimum_unchanged() {
    let pitch = example("table-5-2-pitch");
    let free = json(&run(&[
        "optimise",
        &pitch,
        "--objective",
        "road-holding",
        "--json",
    ]));
    for bound in ["front.damping=1e12", "front.damping=1e100"] {
        let loose = json(&run(&[
            "optimise",
            &pitch,
            "--objective",
            "road-holding",
            "--max",
            bound,
            "--json",
        ]));
        assert_eq!(loose["converged"], true, "{bound}");
        let (a, b) = (free["j"].as_f64().unwrap(), loose["j"].as_f64().unwrap());
        // both at the optimum to the optimiser's cost tolerance (1e-13 of J/J0): 1e-9 is loose
        assert!((a - b).abs() < 1e-9 * a, "{bound}: {a} vs {b}");
    }
}

#[test]
fn refusals_name_a_field_and_print_short_numbers() {
    let f = vehicle_file(
        "huge-tyre.toml",
        &quarter_car("250", "1e-6", "1e300", "16000", "1200", "class = \"C\""),
    );
    let out = run(&["eval", &f]);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    fails_with(out, &["tyre_stiffness = 1.000e300", "unsprung_mass"]);
    assert!(
        !err.contains("Schur") && !err.contains("000000000000"),
        "{err}"
    );
}

// ---- small things --------------------------------------------------------------------------

#[test]
fn a_grid_with_one_parameter_on_both_axes_is_refused() {
    fails_with(
        run(&[
            "grid",
            &example("table-5-2-pitch"),
            "--objective",
            "comfort",
            "--x",
            "front.damping=1000:2000:5",
            "--y",
            "front.damping=1000:2000:5",
        ]),
        &["--x/--y", "front.damping"],
    );
}

#[test]
fn a_long_value_is_not_echoed_whole() {
    let long = "x".repeat(100_000);
    let out = run(&["eval", &example("table-5-2-pitch"), "--road", &long]);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(err.len() < 400, "{} characters", err.len());
    fails_with(out, &["--road", "100000 characters"]);
    let f = vehicle_file(
        "long-model.toml",
        &format!("model = \"{long}\"\n[road]\nclass = \"B\"\nspeed = 20.0\n"),
    );
    let out = run(&["eval", &f]);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(err.len() < 400, "{} characters", err.len());
    fails(out, "model:");
}

#[test]
fn negative_numbers_after_flags_reach_the_range_check() {
    let pitch = example("table-5-2-pitch");
    fails(
        run(&[
            "sweep",
            &pitch,
            "--objective",
            "comfort",
            "--speeds",
            "-5:5:1",
        ]),
        "--speeds: speeds must be positive",
    );
    fails(
        run(&[
            "grid",
            &pitch,
            "--objective",
            "comfort",
            "--x",
            "-front.damping=1:2:3",
            "--y",
            "rear.damping=1:2:3",
        ]),
        "--x",
    );
}

#[test]
fn usage_errors_are_one_line_naming_the_argument() {
    fails(run(&["eval"]), "<FILE>");
    fails(
        run(&["eval", &example("table-5-2-pitch"), "--speed", "fast"]),
        "--speed",
    );
}
