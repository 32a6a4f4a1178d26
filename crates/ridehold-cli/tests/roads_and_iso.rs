//! Issue 12 end to end: the `[road]` keys `waviness` and `cutoff` in every subcommand, the
//! `comfort-iso2631` objective, `pareto --comfort`, and `road --waviness --cutoff`.

mod common;

use common::*;

/// The bundled Table 5.2 file with extra `[road]` lines.
fn shaped(name: &str, extra: &str) -> String {
    let text = std::fs::read_to_string(example("table-5-2")).unwrap();
    let text = text.replacen("[road]", &format!("[road]\n{extra}"), 1);
    temp_file(name, &text).to_str().unwrap().to_string()
}

/// `grid` of `objective` over 3 x 3 dampers within `spread` (relative) of `(cf, cr)`.
fn grid_around(f: &str, objective: &str, cf: f64, cr: f64, spread: f64) -> Vec<f64> {
    let (lo, hi) = (1.0 - spread, 1.0 + spread);
    let g = json(&run(&[
        "grid",
        f,
        "--objective",
        objective,
        "--x",
        &format!("front.damping={}:{}:3", lo * cf, hi * cf),
        "--y",
        &format!("rear.damping={}:{}:3", lo * cr, hi * cr),
        "--json",
    ]));
    g["j"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

/// A cut-off lowers J1 and J2 against the white road of the same class, `eval --json` reports
/// the shape, and the defaults reproduce the white road exactly.
#[test]
fn road_keys_in_eval() {
    let white = json(&run(&["eval", &example("table-5-2"), "--json"]));
    let defaults = json(&run(&[
        "eval",
        &shaped("defaults.toml", "waviness = 2.0\ncutoff = 0.0"),
        "--json",
    ]));
    assert_eq!(white, defaults);
    let cut = json(&run(&[
        "eval",
        &shaped("cut.toml", "cutoff = 0.011"),
        "--json",
    ]));
    assert_eq!(cut["road"]["cutoff"], 0.011);
    assert_eq!(cut["road"]["waviness"], 2.0);
    for key in ["j1", "j2"] {
        assert!(
            cut[key].as_f64().unwrap() < white[key].as_f64().unwrap(),
            "{key}"
        );
    }
    assert!(cut["iso2631"]["total"].as_f64().unwrap() > 0.0);
    // the text names the shape
    let out = run(&["eval", &shaped("cut-text.toml", "cutoff = 0.011")]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("cut-off 0.011 cycle/m"));
    // any waviness through the spectral route: w = 3 moves energy to long waves, lowering J2
    let wavy = json(&run(&[
        "eval",
        &shaped("wavy.toml", "waviness = 3.0\ncutoff = 0.005"),
        "--json",
    ]));
    assert!(wavy["j2"].as_f64().unwrap() < white["j2"].as_f64().unwrap());
    assert!(wavy["iso2631"]["total"].as_f64().unwrap() > 0.0);
}

/// `comfort-iso2631` in optimise, sweep, grid and pareto, on a white road and with a cut-off:
/// the optimum equals the grid's value at it and is below every grid point around it.
#[test]
fn comfort_iso2631_in_every_design_subcommand() {
    for f in [
        example("table-5-2"),
        shaped("iso-cut.toml", "cutoff = 0.011"),
    ] {
        let o = json(&run(&[
            "optimise",
            &f,
            "--objective",
            "comfort-iso2631",
            "--json",
        ]));
        assert_eq!(o["objective"], "comfort-iso2631");
        assert_eq!(o["unit"], "m/s^2");
        assert_eq!(o["converged"], true);
        let j = o["j"].as_f64().unwrap();
        let cf = o["parameters"]["front.damping"].as_f64().unwrap();
        let cr = o["parameters"]["rear.damping"].as_f64().unwrap();
        // a 3 x 3 grid of +-5 % around the optimum: none lower
        let values = grid_around(&f, "comfort-iso2631", cf, cr, 0.05);
        assert!((values[4] / j - 1.0).abs() < 1e-9, "{} vs {j}", values[4]);
        assert!(values.iter().all(|&v| v >= j * (1.0 - 1e-12)), "{values:?}");
        let sweep = json(&run(&[
            "sweep",
            &f,
            "--objective",
            "comfort-iso2631",
            "--speeds",
            "20:30:10",
            "--json",
        ]));
        assert_eq!(sweep.as_array().unwrap().len(), 2);
        let front = json(&run(&[
            "pareto",
            &f,
            "--points",
            "3",
            "--comfort",
            "comfort-iso2631",
            "--json",
        ]));
        let points = front["points"].as_array().unwrap();
        // from the road-holding end, the ISO total falls as its weight grows
        let totals: Vec<f64> = points
            .iter()
            .map(|p| p["iso2631_total"].as_f64().unwrap())
            .collect();
        assert!(totals.windows(2).all(|w| w[1] < w[0]), "{totals:?}");
    }
    let out = run(&["pareto", &example("table-5-2"), "--comfort", "road-holding"]);
    fails_with(out, &["--comfort"]);
    let out = run(&["optimise", &example("table-5-2"), "--objective", "iso"]);
    fails_with(out, &["--objective", "comfort-iso2631"]);
}

/// A waviness other than 2 through the spectral engine: `optimise` converges with its
/// polarisation gradients and no point of a grid around the optimum is lower; the full car's
/// warp on w >= 3 without a cut-off is refused naming the output and the cure.
#[test]
fn other_waviness_optimises_through_the_spectral_route() {
    let f = shaped("w25.toml", "waviness = 2.5");
    let o = json(&run(&[
        "optimise",
        &f,
        "--objective",
        "road-holding",
        "--vary",
        "front.damping,rear.damping",
        "--json",
    ]));
    assert_eq!(o["converged"], true);
    let j = o["j"].as_f64().unwrap();
    let cf = o["parameters"]["front.damping"].as_f64().unwrap();
    let cr = o["parameters"]["rear.damping"].as_f64().unwrap();
    let values = grid_around(&f, "road-holding", cf, cr, 0.03);
    assert!((values[4] / j - 1.0).abs() < 1e-9, "{} vs {j}", values[4]);
    assert!(values.iter().all(|&v| v >= j * (1.0 - 1e-9)), "{values:?}");
    let text = std::fs::read_to_string(example("full-car")).unwrap();
    let full = temp_file(
        "full-w35.toml",
        &text.replacen("[road]", "[road]\nwaviness = 3.5", 1),
    );
    fails_with(
        run(&["eval", full.to_str().unwrap()]),
        &["waviness 3.5", "cut-off"],
    );
}

/// `road --waviness --cutoff`: a larger waviness puts more of the profile's variance in long
/// waves; bad values are one line naming the flag.
#[test]
fn road_synthesis_of_shaped_spectra() {
    let rms = |extra: &[&str]| -> f64 {
        let mut args = vec!["road", "--class", "C", "--length", "2000", "--dx", "0.1"];
        args.extend_from_slice(extra);
        let out = run(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8_lossy(&out.stdout).to_string();
        let h: Vec<f64> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
            .collect();
        (h.iter().map(|v| v * v).sum::<f64>() / h.len() as f64).sqrt()
    };
    let white = rms(&[]);
    let cut = rms(&["--cutoff", "0.05"]);
    let wavy = rms(&["--waviness", "3"]);
    assert!(cut < white, "{cut} {white}");
    assert!(wavy > white, "{wavy} {white}");
    fails_with(
        run(&[
            "road",
            "--class",
            "C",
            "--length",
            "100",
            "--waviness",
            "0.5",
        ]),
        &["--waviness"],
    );
    fails_with(
        run(&["road", "--class", "C", "--length", "100", "--cutoff", "-1"]),
        &["--cutoff"],
    );
}

/// The full car with unequal front and rear half tracks: refused on a white road (its warp
/// has no stationary variance), computed with a cut-off, where its tyre loads are finite and
/// the ISO objective optimises.
#[test]
fn unequal_half_tracks_need_a_cut_off() {
    let text = std::fs::read_to_string(example("full-car")).unwrap();
    // the second half_track line is the rear axle's
    let at = text.rfind("half_track = 0.765").unwrap();
    let unequal = format!(
        "{}half_track = 0.70{}",
        &text[..at],
        &text[at + "half_track = 0.765".len()..]
    );
    let white = temp_file("unequal-white.toml", &unequal);
    fails_with(
        run(&["eval", white.to_str().unwrap()]),
        &["no stationary variance", "tyre_load"],
    );
    let cut = temp_file(
        "unequal-cut.toml",
        &unequal.replacen("[road]", "[road]\ncutoff = 0.011", 1),
    );
    let r = json(&run(&["eval", cut.to_str().unwrap(), "--json"]));
    assert!(r["j2"].as_f64().unwrap() > 0.0 && r["j2"].as_f64().unwrap().is_finite());
    assert_eq!(r["wheels"].as_array().unwrap().len(), 4);
    let o = json(&run(&[
        "optimise",
        cut.to_str().unwrap(),
        "--objective",
        "comfort-iso2631",
        "--json",
    ]));
    assert_eq!(o["converged"], true);
}

/// `eval` computes its ISO 2631-1 values by the optimiser's route (the composed engine on a
/// road of waviness 2); `--verify` checks every value against the spectral integral, and
/// passes on every bundled file and on shaped roads, where the quadrature itself is checked.
#[test]
fn eval_verify_checks_every_value_against_the_spectral_integral() {
    let mut files: Vec<String> = examples()
        .iter()
        .map(|p| p.to_str().unwrap().to_string())
        .collect();
    files.push(shaped("verify-cutoff.toml", "cutoff = 0.011"));
    files.push(shaped("verify-w25.toml", "waviness = 2.5"));
    for f in &files {
        let v = json(&run(&["eval", f, "--verify", "--json"]));
        let check = &v["verify"];
        assert_eq!(check["passed"], true, "{f}: {check}");
        let worst = check["largest_relative_difference"].as_f64().unwrap();
        assert!(worst < 1e-9, "{f}: {check}");
        // every quantity by both routes, the ISO total among them
        let total = &check["checks"]["iso2631.total"];
        assert_eq!(total["value"], v["iso2631"]["total"], "{f}");
        let text = String::from_utf8(run(&["eval", f, "--verify"]).stdout).unwrap();
        assert!(
            text.lines().last().unwrap().contains("verified: "),
            "{text}"
        );
    }
}
