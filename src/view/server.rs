//! The explorer's HTTP server: HTTP/1.1 over `std::net`, bound to
//! 127.0.0.1 only, one request per connection (`Connection: close`).
//!
//! One thread per connection, at most [`MAX_CONNECTIONS`] at once (more get
//! 503). Each request is answered by [`super::api::handle`] inside
//! `catch_unwind`, so a panic in any handler becomes a 500 answer and the
//! server goes on. The request head may have at most [`MAX_HEAD_BYTES`], the
//! body at most [`MAX_BODY_BYTES`] (more gets 413); a connection silent for
//! [`IO_TIMEOUT`] is dropped. A `Host` header other than `127.0.0.1` or
//! `localhost` gets 403 (a page on another site cannot reach the server
//! through DNS rebinding).
//!
//! Why not keep-alive: a browser holds idle keep-alive connections open, and
//! a server with a fixed pool of connection threads (`tiny_http` 0.12's task
//! pool) then leaves a request queued behind them; closing after each answer
//! keeps every connection short.

use super::api::{handle, Response};
use super::Session;
use crate::{Error, Result};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

/// The largest request body read (bytes).
pub const MAX_BODY_BYTES: usize = 1 << 20;

/// The largest request head (request line and headers), bytes.
pub const MAX_HEAD_BYTES: usize = 256 * 1024;

/// The most connections served at once.
pub const MAX_CONNECTIONS: usize = 32;

/// How long a connection may stay silent.
pub const IO_TIMEOUT: Duration = Duration::from_secs(10);

/// A running server.
pub struct Running {
    stop: Arc<AtomicBool>,
    acceptor: JoinHandle<()>,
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

    /// Blocks until the server stops (after [`Running::stop`] from another
    /// thread, or never: the CLI ends on SIGINT/SIGTERM).
    pub fn wait(self) {
        let _ = self.acceptor.join();
    }

    /// Stops taking connections (the ones in progress finish) and joins
    /// the listener.
    pub fn stop(self) {
        self.stop.store(true, Ordering::SeqCst);
        // Wake the blocking accept.
        let _ = TcpStream::connect_timeout(&self.addr, Duration::from_secs(1));
        self.wait();
    }
}

/// Starts serving `session` on 127.0.0.1:`port` (0: a free port).
///
/// # Errors
/// [`Error::Io`] when the port cannot be bound (in use, not permitted).
pub fn start(session: Session, port: u16) -> Result<Running> {
    let name = format!("127.0.0.1:{port}");
    let listener = TcpListener::bind(("127.0.0.1", port))
        .map_err(|e| Error::io(std::path::Path::new(&name), e))?;
    let addr = listener
        .local_addr()
        .map_err(|e| Error::io(std::path::Path::new(&name), e))?;
    let session = Arc::new(session);
    let stop = Arc::new(AtomicBool::new(false));
    let active = Arc::new(AtomicUsize::new(0));
    let flag = Arc::clone(&stop);
    let acceptor = std::thread::spawn(move || {
        for conn in listener.incoming() {
            if flag.load(Ordering::SeqCst) {
                break;
            }
            let Ok(stream) = conn else { continue };
            if active.fetch_add(1, Ordering::SeqCst) >= MAX_CONNECTIONS {
                active.fetch_sub(1, Ordering::SeqCst);
                let mut s = stream;
                let _ = s.set_write_timeout(Some(IO_TIMEOUT));
                let _ = write_response(
                    &mut s,
                    &Response::error(503, "connection", "too many connections at once"),
                );
                continue;
            }
            let session = Arc::clone(&session);
            let active = Arc::clone(&active);
            std::thread::spawn(move || {
                serve_connection(&session, stream);
                active.fetch_sub(1, Ordering::SeqCst);
            });
        }
    });
    Ok(Running {
        stop,
        acceptor,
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

/// A parsed request head.
struct Head {
    method: String,
    target: String,
    host: Option<String>,
    content_length: Option<String>,
    chunked: bool,
}

/// Reads the request head; `Err` is the answer to give instead.
fn read_head(r: &mut impl BufRead) -> std::result::Result<Head, Response> {
    let bad = |why: &str| Response::error(400, "request", why);
    let mut total = 0usize;
    let mut line = Vec::new();
    let mut next_line = |r: &mut dyn BufRead| -> std::result::Result<String, Response> {
        line.clear();
        let n = r
            .take((MAX_HEAD_BYTES - total.min(MAX_HEAD_BYTES)) as u64 + 1)
            .read_until(b'\n', &mut line)
            .map_err(|_| bad("could not be read"))?;
        total += n;
        if total > MAX_HEAD_BYTES {
            return Err(Response::error(
                431,
                "request",
                &format!("head larger than {MAX_HEAD_BYTES} bytes"),
            ));
        }
        if n == 0 || line.last() != Some(&b'\n') {
            return Err(bad("ended before the head did"));
        }
        let text = std::str::from_utf8(&line).map_err(|_| bad("head is not UTF-8"))?;
        Ok(text.trim_end_matches(['\r', '\n']).to_string())
    };
    let first = next_line(r)?;
    let mut parts = first.split(' ');
    let (Some(method), Some(target), Some(version), None) =
        (parts.next(), parts.next(), parts.next(), parts.next())
    else {
        return Err(bad("malformed request line"));
    };
    if !version.starts_with("HTTP/1.") || method.is_empty() || !target.starts_with('/') {
        return Err(bad("malformed request line (HTTP/1.x, origin-form target)"));
    }
    let mut head = Head {
        method: method.to_string(),
        target: target.to_string(),
        host: None,
        content_length: None,
        chunked: false,
    };
    loop {
        let l = next_line(r)?;
        if l.is_empty() {
            return Ok(head);
        }
        let Some((k, v)) = l.split_once(':') else {
            return Err(bad("malformed header line"));
        };
        let v = v.trim().to_string();
        if k.eq_ignore_ascii_case("host") {
            head.host = Some(v);
        } else if k.eq_ignore_ascii_case("content-length") {
            if head.content_length.is_some() {
                return Err(bad("more than one Content-Length"));
            }
            head.content_length = Some(v);
        } else if k.eq_ignore_ascii_case("transfer-encoding") {
            head.chunked = true;
        }
    }
}

fn answer(session: &Session, r: &mut impl BufRead) -> Response {
    let head = match read_head(r) {
        Ok(h) => h,
        Err(resp) => return resp,
    };
    if head.host.as_deref().is_some_and(|h| !local_host(h)) {
        return Response::error(
            403,
            "Host",
            "this server answers requests to 127.0.0.1 only",
        );
    }
    if head.chunked {
        return Response::error(411, "body", "send a Content-Length, not a chunked body");
    }
    let len = match head.content_length.as_deref().map(str::parse::<u64>) {
        None => 0,
        Some(Ok(n)) => n,
        Some(Err(_)) => return Response::error(400, "body", "Content-Length is not a number"),
    };
    if len > MAX_BODY_BYTES as u64 {
        // Read (a bounded amount of) what the client sends, so it sees the
        // answer rather than a reset connection.
        let _ = std::io::copy(
            &mut r.take(len.min(8 * MAX_BODY_BYTES as u64)),
            &mut std::io::sink(),
        );
        return Response::error(413, "body", &format!("larger than {MAX_BODY_BYTES} bytes"));
    }
    let mut body = Vec::new();
    // len ≤ MAX_BODY_BYTES, so it fits in usize.
    if r.take(len).read_to_end(&mut body).is_err() || body.len() as u64 != len {
        return Response::error(400, "body", "shorter than its Content-Length");
    }
    catch_unwind(AssertUnwindSafe(|| {
        handle(session, &head.method, &head.target, &body)
    }))
    .unwrap_or_else(|_| {
        Response::error(
            500,
            "request",
            "internal error (a bug: please report the request)",
        )
    })
}

fn serve_connection(session: &Session, stream: TcpStream) {
    let _ = stream.set_read_timeout(Some(IO_TIMEOUT));
    let _ = stream.set_write_timeout(Some(IO_TIMEOUT));
    let Ok(read_half) = stream.try_clone() else {
        return;
    };
    let mut reader = BufReader::new(read_half);
    let resp = answer(session, &mut reader);
    let mut w = stream;
    // A client that went away is not the server's error.
    let _ = write_response(&mut w, &resp);
    let _ = w.shutdown(std::net::Shutdown::Write);
}

fn reason(status: u16) -> &'static str {
    match status {
        200 => "OK",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        405 => "Method Not Allowed",
        411 => "Length Required",
        413 => "Content Too Large",
        431 => "Request Header Fields Too Large",
        500 => "Internal Server Error",
        503 => "Service Unavailable",
        _ => "",
    }
}

fn write_response(w: &mut impl Write, r: &Response) -> std::io::Result<()> {
    let head = format!(
        "HTTP/1.1 {} {}\r\nContent-Type: {}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n",
        r.status,
        reason(r.status),
        r.content_type,
        r.body.len()
    );
    w.write_all(head.as_bytes())?;
    w.write_all(&r.body)?;
    w.flush()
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
