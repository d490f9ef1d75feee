//! Headless chromium driven over its DevTools protocol through
//! `--remote-debugging-pipe` (the transport Puppeteer and Playwright use):
//! JSON messages, each ended by a NUL byte, written to the browser's fd 3
//! and read from its fd 4. No port, no WebSocket, no HTTP: a shell hands
//! our two pipes to chromium as fds 3 and 4 and execs it.
//!
//! Only what tests/trace_page.rs needs: one page target in a flat session,
//! commands with their replies, and the events seen on the way.

use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::Duration;

pub const INSTALL: &str = "sudo apt-get install -y chromium";

/// How long one command may take before the test fails (a page load on a
/// loaded 2-core machine takes a second or two).
const REPLY_TIMEOUT: Duration = Duration::from_secs(60);

/// Debian's chromium, or `$CHROMIUM`.
pub fn chromium_path() -> PathBuf {
    std::env::var_os("CHROMIUM")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/usr/bin/chromium"))
}

/// A running headless chromium with one page attached.
pub struct Browser {
    child: Child,
    to_browser: ChildStdin,
    from_browser: Receiver<Value>,
    profile: PathBuf,
    session: String,
    next_id: u64,
    /// Every event received so far (method, params).
    pub events: Vec<(String, Value)>,
}

impl Browser {
    /// Starts chromium at `path` headless: no sandbox (root in CI), no
    /// GPU, no network of its own (no QUIC, background fetches, component
    /// updates or sync), device scale factor 1, sRGB, a fresh profile.
    pub fn launch(path: &Path) -> Result<Browser, String> {
        if !path.is_file() {
            return Err(format!(
                "{}: no chromium there; the page tests drive Debian's `chromium` package: \
                 {INSTALL} (or set CHROMIUM to a chromium binary)",
                path.display()
            ));
        }
        let profile = std::env::temp_dir().join(format!(
            "curvipeel-chromium-{}-{:?}",
            std::process::id(),
            std::thread::current().id()
        ));
        std::fs::remove_dir_all(&profile).ok();
        let mut child = Command::new("sh")
            .arg("-c")
            .arg(r#"exec "$0" "$@" 3<&0 4>&1 </dev/null >/dev/null"#)
            .arg(path)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--disable-extensions",
                "--force-device-scale-factor=1",
                "--force-color-profile=srgb",
                "--hide-scrollbars",
                "--window-size=1400,1000",
                "--remote-debugging-pipe",
            ])
            .arg(format!("--user-data-dir={}", profile.display()))
            .arg("about:blank")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| format!("{}: cannot start chromium ({e}); {INSTALL}", path.display()))?;
        let to_browser = child.stdin.take().expect("piped");
        let stdout = child.stdout.take().expect("piped");
        let (send, from_browser) = channel();
        std::thread::spawn(move || {
            let mut reader = BufReader::new(stdout);
            let mut message = Vec::new();
            while reader.read_until(0, &mut message).unwrap_or(0) > 0 {
                if message.last() == Some(&0) {
                    message.pop();
                }
                if let Ok(v) = serde_json::from_slice::<Value>(&message) {
                    if send.send(v).is_err() {
                        break;
                    }
                }
                message.clear();
            }
        });
        let mut browser = Browser {
            child,
            to_browser,
            from_browser,
            profile,
            session: String::new(),
            next_id: 0,
            events: Vec::new(),
        };
        let target = browser
            .browser_call("Target.createTarget", json!({ "url": "about:blank" }))
            .map_err(|e| {
                format!(
                    "{}: chromium does not answer ({e}); {INSTALL}",
                    path.display()
                )
            })?;
        let attached = browser.browser_call(
            "Target.attachToTarget",
            json!({ "targetId": target["targetId"], "flatten": true }),
        )?;
        browser.session = attached["sessionId"]
            .as_str()
            .ok_or("no session id")?
            .to_string();
        for domain in ["Page.enable", "Runtime.enable"] {
            browser.call(domain, json!({}));
        }
        browser.call(
            "Emulation.setDeviceMetricsOverride",
            json!({ "width": 1400, "height": 1000, "deviceScaleFactor": 1, "mobile": false }),
        );
        Ok(browser)
    }

    fn send(&mut self, method: &str, params: Value, session: bool) -> Result<Value, String> {
        self.next_id += 1;
        let id = self.next_id;
        let mut message = json!({ "id": id, "method": method, "params": params });
        if session {
            message["sessionId"] = json!(self.session);
        }
        let mut bytes = serde_json::to_vec(&message).unwrap();
        bytes.push(0);
        self.to_browser
            .write_all(&bytes)
            .map_err(|e| format!("{method}: {e}"))?;
        loop {
            let reply = self
                .from_browser
                .recv_timeout(REPLY_TIMEOUT)
                .map_err(|e| format!("{method}: no reply ({e})"))?;
            if reply["id"] == id {
                if let Some(error) = reply.get("error") {
                    return Err(format!("{method}: {error}"));
                }
                return Ok(reply["result"].clone());
            }
            if let Some(event) = reply["method"].as_str() {
                self.events
                    .push((event.to_string(), reply["params"].clone()));
            }
        }
    }

    fn browser_call(&mut self, method: &str, params: Value) -> Result<Value, String> {
        self.send(method, params, false)
    }

    /// A command to the page; its result (a failure panics).
    pub fn call(&mut self, method: &str, params: Value) -> Value {
        self.send(method, params, true)
            .unwrap_or_else(|e| panic!("{e}"))
    }

    /// Waits for the page event `method` (already received or to come).
    pub fn wait_for(&mut self, method: &str) -> Value {
        loop {
            if let Some(k) = self.events.iter().position(|(m, _)| m == method) {
                return self.events.remove(k).1;
            }
            let next = self
                .from_browser
                .recv_timeout(REPLY_TIMEOUT)
                .unwrap_or_else(|e| panic!("waiting for {method}: {e}"));
            if let Some(event) = next["method"].as_str() {
                self.events
                    .push((event.to_string(), next["params"].clone()));
            }
        }
    }

    /// Loads `url` and waits for its load event.
    pub fn navigate(&mut self, url: &str) {
        self.events.retain(|(m, _)| m != "Page.loadEventFired");
        self.call("Page.navigate", json!({ "url": url }));
        self.wait_for("Page.loadEventFired");
    }

    /// Evaluates `js` in the page (a promise awaited); its value.
    pub fn eval(&mut self, js: &str) -> Value {
        let r = self.call(
            "Runtime.evaluate",
            json!({ "expression": js, "awaitPromise": true, "returnByValue": true }),
        );
        if let Some(e) = r.get("exceptionDetails") {
            panic!("{js}: {e}");
        }
        r["result"]["value"].clone()
    }

    /// A key pressed and released (`key` as KeyboardEvent.key names it).
    pub fn press_key(&mut self, key: &str, key_code: u32) {
        for kind in ["keyDown", "keyUp"] {
            self.call(
                "Input.dispatchKeyEvent",
                json!({ "type": kind, "key": key, "code": key, "windowsVirtualKeyCode": key_code }),
            );
        }
    }

    /// A left click at (x, y) CSS pixels of the viewport.
    pub fn click(&mut self, x: f64, y: f64) {
        for kind in ["mousePressed", "mouseReleased"] {
            self.call(
                "Input.dispatchMouseEvent",
                json!({ "type": kind, "x": x, "y": y, "button": "left", "clickCount": 1 }),
            );
        }
    }

    /// The viewport as a PNG.
    pub fn screenshot(&mut self) -> Vec<u8> {
        let r = self.call("Page.captureScreenshot", json!({ "format": "png" }));
        base64::decode(r["data"].as_str().expect("screenshot data")).expect("base64")
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        // Asked to close (no reply awaited: it may exit first), then killed
        // if it has not within five seconds.
        let close = b"{\"id\":0,\"method\":\"Browser.close\"}\0";
        let _ = self.to_browser.write_all(close);
        for _ in 0..50 {
            if let Ok(Some(_)) = self.child.try_wait() {
                break;
            }
            std::thread::sleep(Duration::from_millis(100));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
        std::fs::remove_dir_all(&self.profile).ok();
    }
}
