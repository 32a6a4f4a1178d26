//! Issue 36: `ridehold serve`. The JSON API against the commands it stands for, bad requests
//! answered with one-line JSON errors, concurrent requests, a clean stop on Ctrl-C, and the page
//! in headless Chromium (Debian's `chromium`): the design of the link evaluated and shown, no
//! console errors, a screenshot that is not blank.

mod common;

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};

use common::browser::{chromium, DevTools};
use common::*;
use serde_json::Value;

/// A server on a free port, stopped when dropped.
struct Server {
    child: Child,
    port: u16,
}

impl Server {
    fn start(file: &str) -> Server {
        let mut child = Command::new(env!("CARGO_BIN_EXE_ridehold"))
            .args(["serve", file, "--port", "0"])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("runs");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        let port = line
            .trim()
            .strip_prefix("listening on http://127.0.0.1:")
            .unwrap_or_else(|| panic!("first line {line:?}"))
            .parse()
            .unwrap();
        Server { child, port }
    }

    /// `method path` with `body`: the status and the body.
    fn request(&self, method: &str, path: &str, body: &[u8]) -> (u16, String) {
        http(self.port, method, path, body)
    }

    fn post(&self, path: &str, body: &str) -> (u16, Value) {
        let (status, text) = self.request("POST", path, body.as_bytes());
        (
            status,
            serde_json::from_str(&text).unwrap_or_else(|e| panic!("{e}: {text:?}")),
        )
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The bundled file `part` with `damping = 1730.0` of the front axle set to `value`.
fn with_front_damping(part: &str, from: &str, value: f64) -> String {
    let text = std::fs::read_to_string(example(part)).unwrap();
    assert!(text.contains(from));
    let text = text.replacen(from, &format!("damping = {value:e}"), 1);
    temp_file(&format!("{part}-front.toml"), &text)
        .to_str()
        .unwrap()
        .to_string()
}

fn close(a: &Value, b: &Value) {
    let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
    assert!((a / b - 1.0).abs() < 1e-12, "{a} vs {b}");
}

#[test]
fn the_api_answers_what_the_commands_print() {
    let file = example("full-car");
    let server = Server::start(&file);
    let (status, page) = server.request("GET", "/", b"");
    assert_eq!(status, 200);
    assert!(page.contains("id=\"j1\"") && page.contains("id=\"iso2631\""));
    let (status, design) = server.request("GET", "/api/design", b"");
    assert_eq!(status, 200);
    let design: Value = serde_json::from_str(&design).unwrap();
    assert_eq!(design["model"], "full-car");
    assert_eq!(design["tracks"], 2);
    // evaluate: eval --json of the file with that design and road
    let (status, v) = server.post(
        "/api/evaluate",
        r#"{"parameters": {"front.damping": 1500}, "road": {"class": "C", "speed": 20}}"#,
    );
    assert_eq!(status, 200, "{v}");
    let edited = with_front_damping("full-car", "damping = 1730.0", 1500.0);
    let cli = json(&run(&[
        "eval", &edited, "--road", "C", "--speed", "20", "--json",
    ]));
    for key in ["j1", "j2", "lateral_acceleration_rms"] {
        close(&v[key], &cli[key]);
    }
    close(&v["iso2631"]["total"], &cli["iso2631"]["total"]);
    assert_eq!(v["road"]["class"], "C");
    // spectrum
    let (status, s) = server.post(
        "/api/spectrum",
        r#"{"f_min": 0.5, "f_max": 20, "points": 50}"#,
    );
    assert_eq!(status, 200, "{s}");
    let cli = json(&run(&[
        "spectrum", &file, "--f-min", "0.5", "--f-max", "20", "--points", "50", "--json",
    ]));
    assert_eq!(s["frequency"], cli["frequency"]);
    for (a, b) in s["outputs"]["vertical_acceleration"]["psd"]
        .as_array()
        .unwrap()
        .iter()
        .zip(
            cli["outputs"]["vertical_acceleration"]["psd"]
                .as_array()
                .unwrap(),
        )
    {
        close(a, b);
    }
    // optimise and pareto
    let (status, o) = server.post("/api/optimise", r#"{"objective": "comfort"}"#);
    assert_eq!(status, 200, "{o}");
    let cli = json(&run(&[
        "optimise",
        &file,
        "--objective",
        "comfort",
        "--json",
    ]));
    close(&o["j"], &cli["j"]);
    let (status, p) = server.post("/api/pareto", r#"{"points": 3}"#);
    assert_eq!(status, 200, "{p}");
    let cli = json(&run(&["pareto", &file, "--points", "3", "--json"]));
    for (a, b) in p["points"]
        .as_array()
        .unwrap()
        .iter()
        .zip(cli["points"].as_array().unwrap())
    {
        close(&a["j2"], &b["j2"]);
    }
    // the map's centre is the design itself
    let (status, m) = server.post(
        "/api/map",
        r#"{"x": "front.damping", "y": "rear.damping", "points": 3}"#,
    );
    assert_eq!(status, 200, "{m}");
    let own = json(&run(&["eval", &file, "--json"]));
    let centre = m["j"][4].as_f64().unwrap();
    assert!((centre / own["j1"].as_f64().unwrap() - 1.0).abs() < 1e-9);
}

#[test]
fn bad_requests_get_one_line_json_errors() {
    let server = Server::start(&example("table-5-2-pitch"));
    let cases: [(&str, &str, u16, &str); 9] = [
        (
            "/api/evaluate",
            r#"{"parameters": "#,
            400,
            "malformed JSON at line 1",
        ),
        (
            "/api/evaluate",
            "[1, 2]",
            400,
            "the body must be a JSON object",
        ),
        (
            "/api/evaluate",
            r#"{"speed": 20}"#,
            400,
            "speed: unknown key",
        ),
        (
            "/api/evaluate",
            r#"{"parameters": {"front.dampr": 1}}"#,
            400,
            "parameters.front.dampr: unknown parameter",
        ),
        (
            "/api/evaluate",
            r#"{"parameters": {"front.damping": -1}}"#,
            400,
            "parameters.front.damping: must be a positive",
        ),
        (
            "/api/evaluate",
            r#"{"road": {"class": "Q"}}"#,
            400,
            "road.class: unknown ISO 8608 class",
        ),
        (
            "/api/optimise",
            r#"{"objective": "speed"}"#,
            400,
            "objective",
        ),
        ("/api/optimise", "{}", 400, "objective: missing key"),
        (
            "/api/spectrum",
            r#"{"f_min": 10, "f_max": 1}"#,
            400,
            "f_max: must be above f_min",
        ),
    ];
    for (path, body, status, start) in cases {
        let (got, v) = server.post(path, body);
        assert_eq!(got, status, "{path} {body}: {v}");
        let e = v["error"].as_str().unwrap();
        assert!(e.starts_with(start), "{body}: {e}");
        assert!(!e.contains('\n'));
    }
    let big = vec![b' '; (1 << 20) + 10];
    let (status, text) = server.request("POST", "/api/evaluate", &big);
    assert_eq!(status, 413, "{text}");
    assert!(text.contains("larger than 1048576 bytes"), "{text}");
    let (status, text) = server.request("GET", "/api/nothing", b"");
    assert_eq!(status, 404);
    assert!(text.contains("\"error\""));
    let (status, text) = server.request("GET", "/api/evaluate", b"");
    assert_eq!(status, 405);
    assert!(text.contains("\"error\""));
    // and it goes on serving
    let (status, _) = server.post("/api/evaluate", "{}");
    assert_eq!(status, 200);
}

/// The bounded load test: 200 concurrent requests through the pool, every answer the same and
/// correct; the latencies' 99th percentile is reported on stderr (`--nocapture`), never
/// asserted.
#[test]
fn two_hundred_concurrent_requests_are_all_answered_alike() {
    let server = Server::start(&example("table-5-2-pitch"));
    let port = server.port;
    let body = r#"{"parameters": {"rear.damping": 1800}}"#;
    let answers: Vec<((u16, String), f64)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..200)
            .map(|_| {
                scope.spawn(move || {
                    let t = std::time::Instant::now();
                    let answer = http(port, "POST", "/api/evaluate", body.as_bytes());
                    (answer, t.elapsed().as_secs_f64())
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let (status, first) = server.request("POST", "/api/evaluate", body.as_bytes());
    assert_eq!(status, 200);
    let expected: Value = serde_json::from_str(&first).unwrap();
    for ((status, text), _) in &answers {
        assert_eq!(*status, 200, "{text}");
        assert_eq!(serde_json::from_str::<Value>(text).unwrap(), expected);
    }
    let mut latencies: Vec<f64> = answers.iter().map(|a| a.1).collect();
    latencies.sort_by(f64::total_cmp);
    eprintln!(
        "200 concurrent evaluate requests: p50 {:.1} ms, p99 {:.1} ms",
        1e3 * latencies[99],
        1e3 * latencies[197]
    );
}

#[test]
fn ctrl_c_stops_the_server_cleanly_and_bad_arguments_are_one_line() {
    let mut server = Server::start(&example("table-5-2-pitch"));
    let pid = server.child.id().to_string();
    assert!(Command::new("kill")
        .args(["-INT", &pid])
        .status()
        .unwrap()
        .success());
    // a guard against a hang, not a timing: the server stops when its open requests are done
    let mut status = None;
    for _ in 0..300 {
        if let Some(s) = server.child.try_wait().unwrap() {
            status = Some(s);
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    assert!(status.is_some_and(|s| s.success()), "{status:?}");
    fails(
        run(&[
            "serve",
            &example("table-5-2-pitch"),
            "--host",
            "not-an-address",
        ]),
        "--host",
    );
    let taken = Server::start(&example("table-5-2-pitch"));
    let port = taken.port.to_string();
    fails(
        run(&["serve", &example("table-5-2-pitch"), "--port", &port]),
        "--port: cannot listen",
    );
}

/// Chromium headless on `url` with `flags`, its virtual clock run far enough for the page's
/// requests: (stdout, stderr).
fn headless(browser: &PathBuf, url: &str, flags: &[String]) -> (String, String) {
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--enable-logging=stderr",
            "--v=0",
            "--virtual-time-budget=20000",
        ])
        .args(flags)
        .arg(url)
        .output()
        .expect("chromium runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn the_page_shows_the_linked_design_in_a_browser() {
    let Some(browser) = chromium() else {
        eprintln!("no chromium on PATH: the browser checks did not run");
        return;
    };
    let server = Server::start(&example("full-car"));
    let url = format!(
        "http://127.0.0.1:{}/?front.damping=1500&road.class=C",
        server.port
    );
    let (dom, log) = headless(&browser, &url, &["--dump-dom".into()]);
    let errors: Vec<&str> = log
        .lines()
        .filter(|l| l.contains("CONSOLE") && l.to_lowercase().contains("error"))
        .collect();
    assert!(errors.is_empty(), "console errors: {errors:?}");
    // the value the page shows is the API's for the design of the link, to its 6 decimals
    let (_, v) = server.post(
        "/api/evaluate",
        r#"{"parameters": {"front.damping": 1500}, "road": {"class": "C"}}"#,
    );
    let shown = |id: &str| -> String {
        let start = dom
            .find(&format!("id=\"{id}\">"))
            .unwrap_or_else(|| panic!("no #{id}"))
            + id.len()
            + 6;
        dom[start..start + dom[start..].find('<').unwrap()].to_string()
    };
    assert_eq!(shown("j1"), format!("{:.6}", v["j1"].as_f64().unwrap()));
    assert_eq!(
        shown("iso2631"),
        format!("{:.6}", v["iso2631"]["total"].as_f64().unwrap())
    );
    assert_eq!(shown("j2"), format!("{:.2}", v["j2"].as_f64().unwrap()));
    // the figures are drawn: spectra, the map and the front
    assert!(dom.matches("<polyline").count() >= 3, "spectra and front");
    assert!(dom.matches("<rect").count() > 400, "a 21 x 21 map");
    // a screenshot that is not blank
    let dir = std::env::temp_dir().join(format!("ridehold-serve-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("explorer.png");
    headless(
        &browser,
        &url,
        &[
            "--window-size=1300,1400".into(),
            format!("--screenshot={}", png.display()),
        ],
    );
    let blank = dir.join("blank.html");
    std::fs::write(&blank, "<!DOCTYPE html><html><body></body></html>").unwrap();
    let blank_png = dir.join("blank.png");
    headless(
        &browser,
        &format!("file://{}", blank.display()),
        &[
            "--window-size=1300,1400".into(),
            format!("--screenshot={}", blank_png.display()),
        ],
    );
    let (page, empty) = (
        std::fs::metadata(&png).unwrap().len(),
        std::fs::metadata(&blank_png).unwrap().len(),
    );
    assert!(
        page > 20 * empty,
        "{page} bytes against {empty} for an empty page"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The text of `#id` once it differs from `old` and reads as a number (the page's answer to a
/// change), polled in the page.
fn awaited(id: &str, old: &str) -> String {
    format!(
        "new Promise((done) => {{ const poll = () => {{ const e = document.getElementById('{id}'); const t = e ? e.textContent : ''; \
         if (t !== '{old}' && /^[0-9.]+$/.test(t)) done(t); else setTimeout(poll, 20); }}; poll(); }})"
    )
}

#[test]
fn a_slider_moved_in_the_browser_updates_the_indices() {
    let Some(browser) = chromium() else {
        eprintln!("no chromium on PATH: the browser checks did not run");
        return;
    };
    let server = Server::start(&example("table-5-2-pitch"));
    let mut page = DevTools::open(
        &browser,
        &format!("http://127.0.0.1:{}/?rear.damping=1800", server.port),
    );
    // the page may still be loading (its context replaced) when the first question arrives:
    // ask again until it answers
    let mut shown = Value::Null;
    for _ in 0..600 {
        shown = page.evaluate(&awaited("j1", "…"));
        if shown.is_string() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let (_, v) = server.post("/api/evaluate", r#"{"parameters": {"rear.damping": 1800}}"#);
    assert_eq!(
        shown.as_str().unwrap(),
        format!("{:.6}", v["j1"].as_f64().unwrap())
    );
    // the page's first map and front drawn: the pool is idle again
    page.evaluate(
        "new Promise((done) => { const poll = () => document.querySelector('#pareto polyline') ? done(true) : setTimeout(poll, 20); poll(); })",
    );
    // move the front damper's slider as a hand would: its value, then an input event; the
    // time from the change to the redraw of J1 is reported (`--nocapture`), never asserted
    let redraw = page.evaluate(
        "new Promise((done) => { const e = document.getElementById('j1'); const old = e.textContent; \
         const s = document.getElementById('slider-front.damping'); let t0 = 0; \
         const seen = new MutationObserver(() => { if (e.textContent !== old) { seen.disconnect(); done(performance.now() - t0); } }); \
         seen.observe(e, { childList: true, characterData: true, subtree: true }); \
         s.value = 300; t0 = performance.now(); s.dispatchEvent(new Event('input')); })",
    );
    eprintln!(
        "slider change to the redraw of J1: {:.1} ms",
        redraw.as_f64().unwrap_or(f64::NAN)
    );
    let value = page.evaluate("document.getElementById('value-front.damping').value");
    let damping: f64 = value.as_str().unwrap().parse().unwrap();
    let j1 = page.evaluate("document.getElementById('j1').textContent");
    let j2 = page.evaluate("document.getElementById('j2').textContent");
    let body = format!(r#"{{"parameters": {{"rear.damping": 1800, "front.damping": {damping}}}}}"#);
    let (_, v) = server.post("/api/evaluate", &body);
    assert_eq!(
        j1.as_str().unwrap(),
        format!("{:.6}", v["j1"].as_f64().unwrap())
    );
    assert_eq!(
        j2.as_str().unwrap(),
        format!("{:.2}", v["j2"].as_f64().unwrap())
    );
    // and the link carries the design
    let link = page.evaluate("location.search");
    assert!(
        link.as_str()
            .unwrap()
            .contains(&format!("front.damping={damping}")),
        "{link}"
    );
}
