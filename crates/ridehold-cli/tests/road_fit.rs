//! `ridehold road-fit`: a measured profile classified by ISO 8608 (issue 32.3), end to end.

mod common;

use common::*;

/// A profile written by `ridehold road` (10 km at 5 cm), as a measured one would be.
fn synthesised(name: &str, args: &[&str]) -> String {
    let mut all = vec!["road", "--length", "10000", "--dx", "0.05"];
    all.extend_from_slice(args);
    let out = run(&all);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    temp_file(name, &String::from_utf8(out.stdout).unwrap())
        .display()
        .to_string()
}

/// Class C is found with its G_d(n0) = 256e-6 m^3 inside the 95 % interval, and w = 2 inside
/// the free fit's; both tracks of a two-track w = 2.5 road get w = 2.5 within their intervals.
#[test]
fn synthesised_profiles_are_classified_with_their_intervals() {
    let c = synthesised("class-c.csv", &["--class", "C", "--seed", "11"]);
    let v = json(&run(&["road-fit", &c, "--json"]));
    let track = &v["tracks"][0];
    assert_eq!(track["class"], "C", "{v}");
    let interval = |e: &serde_json::Value| {
        (
            e["interval"][0].as_f64().unwrap(),
            e["interval"][1].as_f64().unwrap(),
        )
    };
    let (a, b) = interval(&track["gd_n0"]);
    assert!(a < 256e-6 && 256e-6 < b, "{}", track["gd_n0"]);
    let (wa, wb) = interval(&track["fitted"]["waviness"]);
    assert!(wa < 2.0 && 2.0 < wb, "{}", track["fitted"]);
    assert!(track["third_octaves"].as_array().unwrap().len() >= 20);
    let two = synthesised(
        "two-tracks.csv",
        &[
            "--class",
            "B",
            "--tracks",
            "2",
            "--waviness",
            "2.5",
            "--seed",
            "5",
        ],
    );
    let v = json(&run(&["road-fit", &two, "--json"]));
    for t in v["tracks"].as_array().unwrap() {
        let (wa, wb) = interval(&t["fitted"]["waviness"]);
        assert!(wa < 2.5 && 2.5 < wb, "{}", t["fitted"]);
    }
    // `ridehold road` writes independent tracks: no coherence beyond the estimate's spread
    for band in v["coherence"].as_array().unwrap() {
        assert!(band["coherence"].as_f64().unwrap().abs() < 0.5, "{band}");
    }
    assert!(v["coherence"].as_array().unwrap().len() >= 20);
    let one = json(&run(&["road-fit", &c, "--json"]));
    assert!(one["coherence"].is_null());
}

/// The `[road]` table of `--toml` completes a vehicle file that `eval` reads, and the figure is
/// an SVG.
#[test]
fn the_fitted_road_goes_into_a_vehicle_file() {
    let c = synthesised("class-c-toml.csv", &["--class", "C", "--seed", "12"]);
    let plot = temp_file("fit.svg", "");
    let out = run(&["road-fit", &c, "--toml", "--plot", plot.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(table.contains("[road]\ngd_n0 = "), "{table}");
    let car = "model = \"quarter-car\"\nsprung_mass = 250.0\nunsprung_mass = 35.0\ntyre_stiffness = 150000.0\nspring_stiffness = 16000.0\ndamping = 1200.0\n";
    let file = temp_file("fitted-road.toml", &format!("{car}{table}\n"));
    let v = json(&run(&["eval", file.to_str().unwrap(), "--json"]));
    assert!(v["j1"].as_f64().unwrap() > 0.0, "{v}");
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(
        svg.starts_with("<svg") || svg.starts_with("<?xml"),
        "{}",
        &svg[..40]
    );
}

/// Every bad profile is one line naming the row, the column or the length needed.
#[test]
fn bad_profiles_are_one_line_naming_what_is_wrong() {
    let cases: [(&str, &str, &[&str]); 5] = [
        (
            "malformed.csv",
            "x,z\n0,1\n0.05,oops\n",
            &["row 3, column 2 (z)", "not a number"],
        ),
        (
            "falling.csv",
            "x,z\n0,1\n0.05,2\n0.04,3\n",
            &["row 4, column 1 (x)", "must rise"],
        ),
        (
            "nan.csv",
            "x,z\n0,1\n0.05,nan\n",
            &["row 3, column 2 (z)", "not a finite number"],
        ),
        ("header.csv", "distance,height\n0,1\n", &["row 1", "header"]),
        (
            "short.csv",
            "x,z\n0,0.001\n0.05,0.002\n0.1,0.0\n0.15,-0.001\n",
            &["too short", "needs at least 1638.4 m"],
        ),
    ];
    for (name, text, needles) in cases {
        let path = temp_file(name, text);
        fails_with(run(&["road-fit", path.to_str().unwrap()]), needles);
    }
    let c = synthesised("class-c-band.csv", &["--class", "C", "--seed", "13"]);
    fails(run(&["road-fit", &c, "--n-min", "-1"]), "--n-min/--n-max");
    fails(
        run(&["road-fit", "/nonexistent/profile.csv"]),
        "cannot read",
    );
}

/// `--cutoff` fits n_c with Gd(n0) and w: a road written with a cut-off of 0.05 cycle/m gets it
/// back within 10 %, and `--toml` writes the three keys. (`ridehold road` writes random-phase
/// records, whose band averages have no chi-square scatter: the interval, which measures the
/// scatter, is then narrower than the Welch estimate's leakage near the cut-off, a few per
/// cent; the road crate's test holds the interval on a Gaussian stream.)
#[test]
fn the_cutoff_is_fitted_on_request() {
    let p = synthesised(
        "cut.csv",
        &["--class", "C", "--cutoff", "0.05", "--seed", "5"],
    );
    let v = json(&run(&["road-fit", &p, "--cutoff", "--json"]));
    let c = &v["tracks"][0]["fitted_cutoff"]["cutoff"];
    let (a, b) = (
        c["interval"][0].as_f64().unwrap(),
        c["interval"][1].as_f64().unwrap(),
    );
    let value = c["value"].as_f64().unwrap();
    assert!(
        a <= value && value <= b && (value / 0.05 - 1.0).abs() < 0.1,
        "{c}"
    );
    // without the flag no cut-off is reported
    let plain = json(&run(&["road-fit", &p, "--json"]));
    assert!(plain["tracks"][0].get("fitted_cutoff").is_none());
    let toml = String::from_utf8(run(&["road-fit", &p, "--cutoff", "--toml"]).stdout).unwrap();
    assert!(
        toml.contains("cutoff = ") && toml.contains("waviness = "),
        "{toml}"
    );
    let text = String::from_utf8(run(&["road-fit", &p, "--cutoff"]).stdout).unwrap();
    assert!(text.contains("with a cut-off: n_c = "), "{text}");
}
