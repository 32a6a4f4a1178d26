//! `ridehold eval --sensitivity`: the elasticities of J1, J2 and the ISO total to every design
//! parameter (their accuracy is the library's test, against central differences).

mod common;

use common::*;

#[test]
fn eval_reports_every_design_parameter_s_elasticities_ranked() {
    let full = example("full-car");
    let v = json(&run(&["eval", &full, "--sensitivity", "--json"]));
    let s = v["sensitivity"].as_object().unwrap();
    assert_eq!(s.len(), 6, "{v}");
    for (name, e) in s {
        for key in ["j1", "j2", "iso2631"] {
            let x = e[key].as_f64().unwrap();
            assert!(x.is_finite() && x.abs() < 2.0, "{name}.{key} = {x}");
        }
    }
    // the example's rear damper is below its road-holding optimum: J2 falls as it grows
    assert!(s["rear.damping"]["j2"].as_f64().unwrap() < 0.0);
    let out = run(&["eval", &full, "--sensitivity"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let table: Vec<&str> = text
        .lines()
        .skip_while(|l| !l.starts_with("sensitivity"))
        .skip(2)
        .collect();
    assert_eq!(table.len(), 6, "{text}");
    let largest = |l: &str| {
        l.split_whitespace()
            .skip(1)
            .map(|x| x.parse::<f64>().unwrap().abs())
            .fold(0.0, f64::max)
    };
    assert!(
        table.windows(2).all(|w| largest(w[0]) >= largest(w[1])),
        "{text}"
    );
    fails(
        run(&["eval", &full, "--sensitivity", "--speeds", "5:10:5"]),
        "--sensitivity",
    );
}
