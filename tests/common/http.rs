//! A small HTTP/1.1 server on 127.0.0.1 for the downloader's tests: each
//! path answers with a chosen [`Reply`] (the right bytes, wrong bytes, a
//! body cut short, an HTTP status, a stall), and every request is logged.
//! Hand-written on `std::net` because its point is to misbehave in ways an
//! HTTP server crate will not (announcing more bytes than it sends,
//! stalling mid-response). Bounded: each stall ends after [`STALL_LIMIT`],
//! and the server stops when dropped.

use std::collections::HashMap;
use std::io::{Read, Write};
use std::net::{Shutdown, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The longest a stalled reply holds its connection open.
pub const STALL_LIMIT: Duration = Duration::from_secs(10);

/// How one path answers.
#[derive(Clone, Debug)]
pub enum Reply {
    /// 200 with these bytes.
    Body(Vec<u8>),
    /// 200 announcing `announced` bytes, sending `body`, then closing.
    Cut { body: Vec<u8>, announced: usize },
    /// This status with an empty body.
    Status(u16),
    /// 200 announcing `announced` bytes, then nothing until the client
    /// gives up (or [`STALL_LIMIT`]).
    Stall { announced: usize },
}

pub struct TestServer {
    port: u16,
    requests: Arc<Mutex<Vec<String>>>,
    stop: Arc<AtomicBool>,
    accept_loop: Option<JoinHandle<()>>,
}

impl TestServer {
    /// Serves `routes` (path without the leading slash → reply); any other
    /// path answers 404.
    pub fn start(routes: HashMap<String, Reply>) -> TestServer {
        let listener = TcpListener::bind("127.0.0.1:0").expect("bind a loopback port");
        let port = listener.local_addr().unwrap().port();
        let requests = Arc::new(Mutex::new(Vec::new()));
        let stop = Arc::new(AtomicBool::new(false));
        let routes = Arc::new(routes);
        let (log, halt) = (requests.clone(), stop.clone());
        let accept_loop = std::thread::spawn(move || {
            for stream in listener.incoming() {
                if halt.load(Ordering::SeqCst) {
                    break;
                }
                let Ok(stream) = stream else { continue };
                let (routes, log, halt) = (routes.clone(), log.clone(), halt.clone());
                std::thread::spawn(move || serve(stream, &routes, &log, &halt));
            }
        });
        TestServer {
            port,
            requests,
            stop,
            accept_loop: Some(accept_loop),
        }
    }

    /// Serves each (file name, path) with the bytes of the file at path.
    pub fn serving_files<'a>(
        files: impl IntoIterator<Item = (&'a str, std::path::PathBuf)>,
    ) -> TestServer {
        let routes = files
            .into_iter()
            .map(|(name, path)| {
                let bytes =
                    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                (name.to_string(), Reply::Body(bytes))
            })
            .collect();
        TestServer::start(routes)
    }

    /// The base URL (`http://127.0.0.1:PORT`).
    pub fn url(&self) -> String {
        format!("http://127.0.0.1:{}", self.port)
    }

    /// The paths requested so far, in order.
    pub fn requests(&self) -> Vec<String> {
        self.requests.lock().unwrap().clone()
    }
}

impl Drop for TestServer {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        // Wake the accept loop so that it sees the flag.
        let _ = TcpStream::connect(("127.0.0.1", self.port));
        if let Some(h) = self.accept_loop.take() {
            let _ = h.join();
        }
    }
}

fn serve(
    mut stream: TcpStream,
    routes: &HashMap<String, Reply>,
    log: &Mutex<Vec<String>>,
    halt: &AtomicBool,
) {
    let _ = stream.set_read_timeout(Some(Duration::from_secs(5)));
    let mut head = Vec::new();
    let mut byte = [0u8; 1];
    while !head.ends_with(b"\r\n\r\n") && head.len() < 16 * 1024 {
        match stream.read(&mut byte) {
            Ok(1) => head.push(byte[0]),
            _ => return,
        }
    }
    let head = String::from_utf8_lossy(&head);
    let path = head
        .split_whitespace()
        .nth(1)
        .unwrap_or("/")
        .trim_start_matches('/')
        .to_string();
    log.lock().unwrap().push(path.clone());
    let ok =
        |n: usize| format!("HTTP/1.1 200 OK\r\nContent-Length: {n}\r\nConnection: close\r\n\r\n");
    match routes.get(&path).cloned().unwrap_or(Reply::Status(404)) {
        Reply::Body(b) => {
            let _ = stream.write_all(ok(b.len()).as_bytes());
            let _ = stream.write_all(&b);
        }
        Reply::Cut { body, announced } => {
            let _ = stream.write_all(ok(announced).as_bytes());
            let _ = stream.write_all(&body);
        }
        Reply::Status(code) => {
            let _ = stream.write_all(
                format!("HTTP/1.1 {code} Test\r\nContent-Length: 0\r\nConnection: close\r\n\r\n")
                    .as_bytes(),
            );
        }
        Reply::Stall { announced } => {
            let _ = stream.write_all(ok(announced).as_bytes());
            let _ = stream.flush();
            let started = Instant::now();
            while started.elapsed() < STALL_LIMIT && !halt.load(Ordering::SeqCst) {
                std::thread::sleep(Duration::from_millis(50));
                // The client hung up: nothing more to hold.
                let mut probe = [0u8; 1];
                let _ = stream.set_read_timeout(Some(Duration::from_millis(1)));
                if let Ok(0) = stream.read(&mut probe) {
                    break;
                }
            }
        }
    }
    let _ = stream.flush();
    let _ = stream.shutdown(Shutdown::Both);
}

/// The URL of a loopback port nothing listens on (bound, then freed):
/// a source that refuses every connection.
pub fn refusing_url() -> String {
    let port = TcpListener::bind("127.0.0.1:0")
        .expect("bind a loopback port")
        .local_addr()
        .unwrap()
        .port();
    format!("http://127.0.0.1:{port}")
}

/// The names in `dir`, sorted (none when it was never made): what a fetch
/// left in a cache folder.
pub fn listing(dir: &std::path::Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            d.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}
