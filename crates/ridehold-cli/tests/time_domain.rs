//! `ridehold road` and `ridehold simulate` end to end.

mod common;

use common::*;

#[test]
fn road_profile_csv_is_deterministic_and_has_the_class_variance() {
    // 32768 samples of 0.1 m: exactly one period of the synthesised profile, over which its mean
    // square is the band sum of G_d (over a shorter record the lowest harmonics make it fluctuate).
    let a = run(&[
        "road", "--class", "C", "--length", "3276.8", "--dx", "0.1", "--seed", "5", "--csv",
    ]);
    let b = run(&[
        "road", "--class", "C", "--length", "3276.8", "--dx", "0.1", "--seed", "5",
    ]);
    assert!(a.status.success());
    assert_eq!(a.stdout, b.stdout, "same seed, same profile");
    let text = String::from_utf8(a.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("x,r"));
    let r: Vec<f64> = lines
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert_eq!(r.len(), 32_768);
    let ms = r.iter().map(|v| v * v).sum::<f64>() / r.len() as f64;
    // A random-phase harmonic superposition over its whole period has the mean square
    // sum_k Gd(n_k) dn exactly (the amplitudes are deterministic): n_k = k dn, dn = 1/3276.8
    // cycle/m, over the ISO band [0.011, 2.83]; only the CSV's 10 digits round it (1e-9).
    let dn = 1.0 / 3276.8;
    let riemann: f64 = (1..)
        .map(|k| k as f64 * dn)
        .skip_while(|&n| n < 0.011)
        .take_while(|&n| n <= 2.83)
        .map(|n| 256e-6 * (0.1 / n).powi(2) * dn)
        .sum();
    assert!((ms / riemann - 1.0).abs() < 1e-8, "{ms} vs {riemann}");
    // and the sum is the band integral Gd(n0) n0^2 (1/0.011 - 1/2.83) to about dn/(2 n_min) = 1.4 %
    let integral = 256e-6 * 0.01 * (1.0 / 0.011 - 1.0 / 2.83);
    assert!(
        (riemann / integral - 1.0).abs() < 0.016,
        "{riemann} vs {integral}"
    );
    let two = String::from_utf8(
        run(&["road", "--class", "B", "--length", "100", "--tracks", "2"]).stdout,
    )
    .unwrap();
    assert!(two.starts_with("x,r1,r2\n"));
}

#[test]
fn simulate_every_bundled_vehicle_agrees_with_the_covariance() {
    let dir = std::env::temp_dir().join(format!("ridehold-sim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for p in examples() {
        let hist = dir.join("h.csv");
        let out = run(&[
            "simulate",
            p.to_str().unwrap(),
            "--duration",
            "300",
            "--seed",
            "2",
            "--json",
            "--histories",
            hist.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        for key in ["j1", "j2"] {
            for sub in ["simulated", "covariance", "relative_error"] {
                assert!(v[key][sub].is_number(), "{p:?} {key}.{sub}");
            }
            // 300 s: statistical error about 2 %; 5 % allowed here (the library tests use 1200 s and 2 %).
            assert!(
                v[key]["relative_error"].as_f64().unwrap().abs() < 0.05,
                "{p:?} {key}: {}",
                v[key]
            );
        }
        assert!(v["wheels"][0]["tyre_load"]["simulated"].is_number());
        let h = std::fs::read_to_string(&hist).unwrap();
        assert!(h.starts_with("t,"));
        assert!(h.lines().count() > 1000);
    }
}

#[test]
fn bad_time_domain_arguments() {
    let f = example("qcm");
    let f = f.as_str();
    fails(run(&["simulate", f, "--duration", "-5"]), "--duration");
    fails(
        run(&[
            "simulate",
            f,
            "--duration",
            "10",
            "--n-min",
            "0.5",
            "--n-max",
            "1",
        ]),
        "does not contain the dynamics",
    );
    fails(run(&["road", "--class", "Q", "--length", "10"]), "--class");
    fails(
        run(&["road", "--class", "C", "--length", "-10"]),
        "--length",
    );
    fails(
        run(&["road", "--class", "C", "--length", "10", "--dx", "0"]),
        "--dx",
    );
    fails(run(&["road", "--gd-n0", "-1", "--length", "10"]), "--gd-n0");
    fails(
        run(&["road", "--class", "C", "--length", "10", "--tracks", "3"]),
        "--tracks",
    );
}

/// An hour of the quarter car (6.2 million steps; refused while the road was synthesised in
/// one piece) runs with the standard error of every value, and `--seeds` repeats the drive on
/// independent roads: the covariance agrees within three standard errors plus the band's 0.5 %.
#[test]
fn an_hour_of_driving_and_repeated_drives_carry_standard_errors() {
    let qcm = example("qcm");
    let out = run(&["simulate", &qcm, "--duration", "3600", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["steps"].as_u64().unwrap() > 6_000_000, "{}", v["steps"]);
    assert_eq!(v["runs"], 1);
    assert_eq!(v["standard_errors"], "batch means");
    assert_eq!(v["agrees"], true, "{v}");
    for key in ["j1", "j2"] {
        let (m, e, c) = (
            v[key]["simulated"].as_f64().unwrap(),
            v[key]["standard_error"].as_f64().unwrap(),
            v[key]["covariance"].as_f64().unwrap(),
        );
        // an hour of a quarter car: about 0.2 % of the value
        assert!(e > 0.0 && e < 5e-3 * c, "{key}: standard error {e} of {c}");
        let z = v[key]["standard_score"].as_f64().unwrap();
        assert!(((m - c) / e - z).abs() < 1e-9 * z.abs().max(1.0));
    }
    let out = run(&["simulate", &qcm, "--duration", "120", "--seeds", "4"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("4 drives, seeds from 1"), "{text}");
    assert!(
        text.contains("standard errors (the spread of the drives)"),
        "{text}"
    );
    fails(run(&["simulate", &qcm, "--seeds", "0"]), "--seeds");
    fails(
        run(&["simulate", &qcm, "--seeds", "2", "--histories", "h.csv"]),
        "--histories",
    );
}

/// `simulate --profile`: the pitch car over a profile written by `ridehold road` (30 km of
/// class B, ISO band) agrees in J1 with the file's class B covariance within four standard
/// errors plus 1 % (the profile's band, 0.011-2.83 cycle/m, holds the body's dynamics; it
/// leaves out the wheel hop's top, so the tyre loads are not compared); the full car drives on
/// a two-track profile; a one-track profile for it and a --duration beside --profile are one
/// line each.
#[test]
fn a_measured_profile_is_driven() {
    let write = |name: &str, args: &[&str]| {
        let mut all = vec!["road", "--class", "B", "--length", "30000", "--dx", "0.05"];
        all.extend_from_slice(args);
        let out = run(&all);
        assert!(out.status.success());
        temp_file(name, &String::from_utf8(out.stdout).unwrap())
    };
    let one = write("profile-one.csv", &["--seed", "8"]);
    let two = write("profile-two.csv", &["--seed", "9", "--tracks", "2"]);
    let pitch = example("table-5-2-pitch");
    let v = json(&run(&[
        "simulate",
        &pitch,
        "--profile",
        one.to_str().unwrap(),
        "--json",
    ]));
    let (m, e, c) = (
        v["j1"]["simulated"].as_f64().unwrap(),
        v["j1"]["standard_error"].as_f64().unwrap(),
        v["j1"]["covariance"].as_f64().unwrap(),
    );
    assert!(
        (m - c).abs() < 4.0 * e + 0.01 * c,
        "J1 {m} +- {e} against {c}"
    );
    assert!(
        v["duration"].as_f64().unwrap() > 1100.0,
        "{}",
        v["duration"]
    );
    assert!(v["profile"].as_str().unwrap().ends_with("profile-one.csv"));
    let full = example("full-car");
    let out = run(&["simulate", &full, "--profile", two.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8(out.stdout)
        .unwrap()
        .contains("over the profile"));
    fails_with(
        run(&["simulate", &full, "--profile", one.to_str().unwrap()]),
        &["--profile", "2 track(s)", "has 1"],
    );
    fails(
        run(&[
            "simulate",
            &pitch,
            "--profile",
            one.to_str().unwrap(),
            "--duration",
            "10",
        ]),
        "--duration",
    );
}
