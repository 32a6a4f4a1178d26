//! Helpers shared by the end-to-end tests of the `ridehold` binary.
#![allow(dead_code)] // each test file uses a subset

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub mod browser;

/// Writes `text` to `name` in this test process's scratch folder and returns its path: the one
/// way the tests make vehicle files.
pub fn temp_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ridehold-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs the binary with `args`.
pub fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridehold"))
        .args(args)
        .output()
        .expect("runs")
}

/// The folder of the bundled vehicle files.
pub fn examples_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles")
}

/// Every bundled vehicle file, sorted.
pub fn examples() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(examples_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

/// The path of the bundled vehicle file whose name contains `part`.
pub fn example(part: &str) -> String {
    examples()
        .into_iter()
        .find(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().contains(part))
        })
        .unwrap_or_else(|| panic!("no bundled vehicle file matches {part:?}"))
        .to_string_lossy()
        .into_owned()
}

/// The stdout of a successful run, as JSON.
pub fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Asserts a clean failure: non-zero exit, exactly one line on stderr containing every needle,
/// no panic, nothing on stdout.
pub fn fails_with(out: Output, needles: &[&str]) {
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(!out.status.success(), "expected failure, stderr: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "one line expected: {err:?}"
    );
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "{err:?} should contain {n:?}");
    }
    assert!(out.stdout.is_empty());
}

/// [`fails_with`] one needle.
pub fn fails(out: Output, needle: &str) {
    fails_with(out, &[needle]);
}

/// `method path` with `body` to the server on `port`: the status and the body (read to its
/// `Content-Length`, so that a server keeping the connection open does not stall it).
pub fn http(port: u16, method: &str, path: &str, body: &[u8]) -> (u16, String) {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    let head = format!(
        "{method} {path} HTTP/1.1\r\nHost: localhost\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    );
    s.write_all(head.as_bytes()).unwrap();
    // a server may answer (413) before it has read a large body
    let _ = s.write_all(body);
    let mut reader = BufReader::new(s);
    let mut status_line = String::new();
    reader.read_line(&mut status_line).unwrap();
    let status = status_line[9..12].parse().unwrap();
    let mut length = None;
    loop {
        let mut line = String::new();
        if reader.read_line(&mut line).unwrap() == 0 || line == "\r\n" {
            break;
        }
        if let Some((k, v)) = line.split_once(':') {
            if k.eq_ignore_ascii_case("content-length") {
                length = v.trim().parse::<usize>().ok();
            }
        }
    }
    let mut out = Vec::new();
    match length {
        Some(n) => {
            out.resize(n, 0);
            reader.read_exact(&mut out).unwrap();
        }
        None => {
            let _ = reader.read_to_end(&mut out);
        }
    }
    (status, String::from_utf8_lossy(&out).into_owned())
}
