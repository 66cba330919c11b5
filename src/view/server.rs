//! The explorer's HTTP server (`tiny_http`), bound to 127.0.0.1 only.
//!
//! A few worker threads take requests from one listener. Each request is
//! answered by [`super::api::handle`] inside `catch_unwind`, so a panic in
//! any handler becomes a 500 answer and the server goes on. Request bodies
//! are read up to [`MAX_BODY_BYTES`] (a larger one gets 413 unread); a
//! `Host` header other than `127.0.0.1` or `localhost` gets 403 (a page on
//! another site cannot reach the server through DNS rebinding).

use super::api::{handle, Response};
use super::Session;
use crate::{Error, Result};
use std::io::Read;
use std::net::SocketAddr;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Arc;
use std::thread::JoinHandle;

/// The largest request body read (bytes).
pub const MAX_BODY_BYTES: usize = 1 << 20;

/// How many requests are served at once.
pub const WORKERS: usize = 4;

/// A running server.
pub struct Running {
    server: Arc<tiny_http::Server>,
    workers: Vec<JoinHandle<()>>,
    addr: SocketAddr,
}

impl std::fmt::Debug for Running {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Running")
            .field("addr", &self.addr)
            .finish_non_exhaustive()
    }
}

impl Running {
    /// The address it listens on (127.0.0.1 and the port chosen).
    #[must_use]
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The page's URL, `http://127.0.0.1:PORT/`.
    #[must_use]
    pub fn url(&self) -> String {
        format!("http://{}/", self.addr)
    }

    /// Blocks until the workers stop (after [`Running::stop`] from another
    /// thread, or never: the CLI ends on SIGINT/SIGTERM).
    pub fn wait(self) {
        for w in self.workers {
            let _ = w.join();
        }
    }

    /// Stops taking requests, lets the workers finish the ones in progress
    /// and joins them.
    pub fn stop(self) {
        for _ in 0..self.workers.len() {
            self.server.unblock();
        }
        self.wait();
    }
}

/// Starts serving `session` on 127.0.0.1:`port` (0: a free port).
///
/// # Errors
/// [`Error::Io`] when the port cannot be bound (in use, not permitted).
pub fn start(session: Session, port: u16) -> Result<Running> {
    let server = tiny_http::Server::http(("127.0.0.1", port)).map_err(|e| {
        Error::io(
            std::path::Path::new(&format!("127.0.0.1:{port}")),
            std::io::Error::other(e.to_string()),
        )
    })?;
    let addr = server
        .server_addr()
        .to_ip()
        .ok_or_else(|| Error::Data("the server is not listening on an IP address".into()))?;
    let server = Arc::new(server);
    let session = Arc::new(session);
    let workers = (0..WORKERS)
        .map(|_| {
            let server = Arc::clone(&server);
            let session = Arc::clone(&session);
            std::thread::spawn(move || {
                while let Ok(rq) = server.recv() {
                    serve_one(&session, rq);
                }
            })
        })
        .collect();
    Ok(Running {
        server,
        workers,
        addr,
    })
}

/// Whether a `Host` header names this machine's loopback.
fn local_host(host: &str) -> bool {
    let name = match host.rsplit_once(':') {
        Some((h, port)) if port.bytes().all(|b| b.is_ascii_digit()) => h,
        _ => host,
    };
    name.eq_ignore_ascii_case("localhost") || name == "127.0.0.1"
}

fn serve_one(session: &Session, mut rq: tiny_http::Request) {
    let host = rq
        .headers()
        .iter()
        .find(|h| h.field.equiv("Host"))
        .map(|h| h.value.as_str().to_string());
    let answer = if host.as_deref().is_some_and(|h| !local_host(h)) {
        Response::error(
            403,
            "Host",
            "this server answers requests to 127.0.0.1 only",
        )
    } else if rq.body_length().is_some_and(|n| n > MAX_BODY_BYTES) {
        Response::error(413, "body", &format!("larger than {MAX_BODY_BYTES} bytes"))
    } else {
        let mut body = Vec::new();
        let read = rq
            .as_reader()
            .take(MAX_BODY_BYTES as u64 + 1)
            .read_to_end(&mut body);
        if read.is_err() {
            Response::error(400, "body", "could not be read")
        } else if body.len() > MAX_BODY_BYTES {
            Response::error(413, "body", &format!("larger than {MAX_BODY_BYTES} bytes"))
        } else {
            let method = rq.method().as_str().to_string();
            let url = rq.url().to_string();
            catch_unwind(AssertUnwindSafe(|| handle(session, &method, &url, &body))).unwrap_or_else(
                |_| {
                    Response::error(
                        500,
                        "request",
                        "internal error (a bug: please report the request)",
                    )
                },
            )
        }
    };
    // Every body is in memory: send its length rather than chunks.
    let mut resp = tiny_http::Response::from_data(answer.body)
        .with_status_code(answer.status)
        .with_chunked_threshold(usize::MAX);
    for (k, v) in [
        ("Content-Type", answer.content_type),
        ("Cache-Control", "no-store"),
        ("X-Content-Type-Options", "nosniff"),
    ] {
        if let Ok(h) = tiny_http::Header::from_bytes(k.as_bytes(), v.as_bytes()) {
            resp.add_header(h);
        }
    }
    // A client that went away is not the server's error.
    let _ = rq.respond(resp);
}

#[cfg(test)]
mod tests {
    use super::local_host;

    #[test]
    fn only_loopback_hosts() {
        for h in ["127.0.0.1:8080", "localhost", "LOCALHOST:1", "127.0.0.1"] {
            assert!(local_host(h), "{h}");
        }
        for h in [
            "evil.example:8080",
            "127.0.0.2:80",
            "localhost.evil:1",
            "[::1]:80",
            "",
        ] {
            assert!(!local_host(h), "{h}");
        }
    }
}
