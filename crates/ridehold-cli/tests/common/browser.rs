//! Debian's headless Chromium for the tests that need a browser: where it is, and a page driven
//! through the DevTools protocol.
#![allow(dead_code)] // each test file uses a subset

use std::io::{BufRead, BufReader};
use std::net::TcpStream;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};

use serde_json::Value;

use super::http;

/// Debian's headless browser, if installed (CI installs it and sets RIDEHOLD_REQUIRE_BROWSER).
pub fn chromium() -> Option<PathBuf> {
    let found = ["chromium", "chromium-browser"].iter().find_map(|name| {
        std::env::var_os("PATH").and_then(|paths| {
            std::env::split_paths(&paths)
                .map(|dir| dir.join(name))
                .find(|p| p.is_file())
        })
    });
    if found.is_none() && std::env::var_os("RIDEHOLD_REQUIRE_BROWSER").is_some() {
        panic!("RIDEHOLD_REQUIRE_BROWSER is set but no chromium is on PATH");
    }
    found
}

/// A page in headless Chromium driven through the DevTools protocol (a WebSocket): the browser
/// process, its page's socket, and the next message id.
pub struct DevTools {
    browser: Child,
    socket: tungstenite::WebSocket<std::net::TcpStream>,
    id: u64,
}

impl DevTools {
    pub fn open(browser: &PathBuf, url: &str) -> DevTools {
        let dir = std::env::temp_dir().join(format!("ridehold-cdp-{}", std::process::id()));
        let mut child = Command::new(browser)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--remote-debugging-port=0",
            ])
            .arg(format!("--user-data-dir={}", dir.display()))
            .arg(url)
            .stderr(Stdio::piped())
            .stdout(Stdio::null())
            .spawn()
            .expect("chromium runs");
        // "DevTools listening on ws://127.0.0.1:PORT/devtools/browser/ID"
        let mut port = None;
        let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
        for line in lines.by_ref() {
            let line = line.unwrap();
            if let Some(rest) = line.split("ws://127.0.0.1:").nth(1) {
                port = rest.split('/').next().and_then(|p| p.parse::<u16>().ok());
                break;
            }
        }
        // the rest of its log is read and dropped: a closed pipe would stop the browser
        std::thread::spawn(move || lines.for_each(drop));
        let port = port.expect("chromium announces its DevTools port");
        let (_, list) = http(port, "GET", "/json/list", b"");
        let targets: Value = serde_json::from_str(&list).unwrap();
        let page = targets
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["type"] == "page")
            .expect("a page target");
        let ws = page["webSocketDebuggerUrl"].as_str().unwrap();
        let stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
        let (socket, _) = tungstenite::client(ws, stream).expect("the DevTools socket");
        DevTools {
            browser: child,
            socket,
            id: 0,
        }
    }

    /// The value of the JavaScript `expression` (a promise is awaited).
    pub fn evaluate(&mut self, expression: &str) -> Value {
        self.id += 1;
        let message = serde_json::json!({"id": self.id, "method": "Runtime.evaluate",
            "params": {"expression": expression, "returnByValue": true, "awaitPromise": true}});
        self.socket
            .send(tungstenite::Message::text(message.to_string()))
            .unwrap();
        loop {
            let reply = self.socket.read().unwrap();
            let Ok(text) = reply.to_text() else { continue };
            let v: Value = serde_json::from_str(text).unwrap_or(Value::Null);
            if v["id"] == self.id {
                assert!(v["result"]["exceptionDetails"].is_null(), "{v}");
                return v["result"]["result"]["value"].clone();
            }
        }
    }
}

impl Drop for DevTools {
    fn drop(&mut self) {
        let _ = self.browser.kill();
        let _ = self.browser.wait();
    }
}
