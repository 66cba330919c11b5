//! `brdfkit view` through the binary: start it on a free port, drive the
//! JSON API over a plain TCP client, bad requests, path traversal, garbage
//! on the socket, and SIGINT/SIGTERM stops.
//!
//! References are independent of the server's code: the sphere's centre
//! pixel from the sRGB formula and E·R·cos θi, the error of a black material
//! from the CSV's values read here, the dataset id from FNV-1a written here.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

const FIXTURE: &str = "fixtures/default.csv";

/// A running `brdfkit view`, killed on drop.
struct Server {
    child: Child,
    addr: SocketAddr,
    stderr: mpsc::Receiver<String>,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn start(args: &[&str]) -> Server {
    let mut child = Command::new(env!("CARGO_BIN_EXE_brdfkit"))
        .arg("view")
        .args(args)
        .args(["--port", "0"])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("brdfkit runs");
    let stdout = child.stdout.take().expect("piped stdout");
    let stderr = child.stderr.take().expect("piped stderr");
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    let (etx, erx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            let _ = etx.send(line);
        }
    });
    let line = rx
        .recv_timeout(Duration::from_secs(120))
        .expect("view prints its URL within 120 s");
    let rest = line
        .strip_prefix("http://127.0.0.1:")
        .and_then(|r| r.strip_suffix('/'))
        .unwrap_or_else(|| panic!("not a loopback URL: {line}"));
    let port: u16 = rest.parse().expect("a port number");
    assert_ne!(port, 0);
    Server {
        child,
        addr: SocketAddr::from(([127, 0, 0, 1], port)),
        stderr: erx,
    }
}

struct Reply {
    status: u16,
    headers: String,
    body: Vec<u8>,
}

impl Reply {
    fn text(&self) -> String {
        String::from_utf8_lossy(&self.body).into_owned()
    }
    fn json(&self) -> serde_json::Value {
        serde_json::from_slice(&self.body)
            .unwrap_or_else(|e| panic!("not JSON ({e}): {}", self.text()))
    }
}

/// Sends `raw` as it is and reads the whole answer (the request asks the
/// server to close the connection).
fn raw_request(addr: SocketAddr, raw: &[u8]) -> Reply {
    let mut s = TcpStream::connect(addr).expect("connects");
    s.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
    s.write_all(raw).expect("sends");
    let mut buf = Vec::new();
    s.read_to_end(&mut buf).expect("reads the answer");
    let split = buf
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .unwrap_or_else(|| panic!("no header end in {:?}", String::from_utf8_lossy(&buf)));
    let headers = String::from_utf8_lossy(&buf[..split]).into_owned();
    let status = headers
        .split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .expect("a status code");
    let body = buf[split + 4..].to_vec();
    assert!(
        !headers
            .to_ascii_lowercase()
            .contains("transfer-encoding: chunked"),
        "answers carry a Content-Length"
    );
    Reply {
        status,
        headers,
        body,
    }
}

fn request(addr: SocketAddr, method: &str, target: &str, body: &[u8]) -> Reply {
    let mut raw = format!(
        "{method} {target} HTTP/1.1\r\nHost: 127.0.0.1:{}\r\nConnection: close\r\nContent-Length: {}\r\n\r\n",
        addr.port(),
        body.len()
    )
    .into_bytes();
    raw.extend_from_slice(body);
    raw_request(addr, &raw)
}

fn get(addr: SocketAddr, target: &str) -> Reply {
    request(addr, "GET", target, b"")
}

/// Percent-encodes everything but unreserved characters.
fn enc(s: &str) -> String {
    s.bytes()
        .map(|b| {
            if b.is_ascii_alphanumeric() || b"-_.~".contains(&b) {
                (b as char).to_string()
            } else {
                format!("%{b:02X}")
            }
        })
        .collect()
}

fn fnv1a64(bytes: &[u8]) -> String {
    let mut h: u64 = 14_695_981_039_346_656_037;
    for &b in bytes {
        h = (h ^ u64::from(b)).wrapping_mul(1_099_511_628_211);
    }
    format!("{h:016x}")
}

/// Decodes an 8-bit RGB PNG: (width, height, pixels).
fn decode_png(bytes: &[u8]) -> (usize, usize, Vec<[u8; 3]>) {
    let dec = png::Decoder::new(bytes);
    let mut r = dec.read_info().expect("a PNG");
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).expect("a frame");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    let px = buf[..info.buffer_size()]
        .chunks(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    (info.width as usize, info.height as usize, px)
}

/// The sRGB transfer function (IEC 61966-2-1) to 8 bits.
fn srgb8(x: f64) -> u8 {
    let x = x.clamp(0.0, 1.0);
    let e = if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    };
    (e * 255.0).round() as u8
}

fn field_of(r: &Reply) -> String {
    r.json()["field"].as_str().unwrap_or_default().to_string()
}

#[test]
fn every_endpoint_answers() {
    let s = start(&[FIXTURE]);
    let a = s.addr;
    let bytes = std::fs::read(FIXTURE).unwrap();

    let page = get(a, "/");
    assert_eq!(page.status, 200);
    assert!(page.headers.contains("text/html"));
    assert!(page.text().contains(r#"<script src="/view.js">"#));
    for p in ["/view.js", "/view.css"] {
        let r = get(a, p);
        assert_eq!(r.status, 200, "{p}");
        assert!(!r.body.is_empty(), "{p}");
    }

    let ds = get(a, "/api/datasets").json();
    let ds = ds.as_array().expect("a list");
    assert_eq!(ds.len(), 1);
    let id = ds[0]["id"].as_str().unwrap().to_string();
    assert_eq!(id, fnv1a64(&bytes), "the id is the file's hash");
    // 2178 direction pairs: the fixture's README; one header line.
    assert_eq!(ds[0]["samples"], 2178);
    assert_eq!(bytes.iter().filter(|&&b| b == b'\n').count(), 2179);
    assert_eq!(ds[0]["tabulated"], false);
    assert_eq!(ds[0]["format"], "csv");

    let models = get(a, "/api/models").json();
    let names: Vec<&str> = models
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "lambert",
            "phong",
            "cook-torrance",
            "blinn-phong",
            "ward",
            "ward-duer",
            "ashikhmin-shirley",
            "lafortune",
            "low-abc",
            "gltf",
            "oren-nayar"
        ]
    );
    let phong_f = models[1]["params"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == "f")
        .expect("phong has f");
    assert_eq!(phong_f["log"], true);
    assert_eq!(phong_f["role"], "shape");

    // The fits, each with its material as `fit --json` writes it. The
    // fixture is Cook–Torrance m = 0.18, F0 = 0.04 with 2 % noise.
    let fits = get(a, &format!("/api/fits?dataset={id}")).json();
    let fits = fits.as_array().unwrap();
    assert_eq!(fits.len(), 11, "one fit per family");
    for f in fits {
        assert_eq!(f["material"]["model"], f["model"]);
        assert!(f["error"]["metric_rmse"].as_f64().unwrap().is_finite());
    }
    let ct = fits.iter().find(|f| f["model"] == "cook-torrance").unwrap();
    let m = ct["material"]["params"]["m"].as_f64().unwrap();
    assert!((m - 0.18).abs() < 0.01, "fitted m = {m}");
    // `dataset` may be left out with one dataset.
    assert_eq!(
        get(a, "/api/fits").json(),
        serde_json::Value::Array(fits.clone())
    );

    // A white-ish Lambertian sphere lit head-on: the centre pixel's radiance
    // is E·R·cos θi = π · (0.5/π) · 1 = 0.5 (exposure 0), 1.0 at +1 EV.
    let lambert = r#"{"model":"lambert","params":{"rho_d":0.5}}"#;
    for (ev, radiance) in [(0.0, 0.5), (1.0, 1.0), (-1.0, 0.25)] {
        let r = get(
            a,
            &format!(
                "/api/sphere.png?material={}&light=0,0,1&size=65&exposure={ev}",
                enc(lambert)
            ),
        );
        assert_eq!(r.status, 200, "{}", r.text());
        assert!(r.headers.contains("image/png"));
        let (w, h, px) = decode_png(&r.body);
        assert_eq!((w, h), (65, 65));
        let centre = px[32 * 65 + 32];
        let want = srgb8(radiance);
        for c in centre {
            assert!(c.abs_diff(want) <= 1, "ev {ev}: {centre:?} vs {want}");
        }
        assert_eq!(px[0], [0, 0, 0], "off the sphere");
    }
    // The CSV has no grid: no data sphere, and the answer says why.
    let r = get(a, &format!("/api/sphere.png?dataset={id}&light=0,0,1"));
    assert_eq!((r.status, field_of(&r).as_str()), (400, "dataset"));

    let slice = get(a, "/api/slice.svg?theta_i=40&scale=log");
    assert_eq!(slice.status, 200);
    assert!(slice.headers.contains("image/svg+xml"));
    assert!(slice.text().starts_with("<svg"));
    assert!(slice.text().contains("cook-torrance"));
    assert!(!slice.text().contains("current"));
    let with_current = get(
        a,
        &format!("/api/slice.svg?theta_i=40&material={}", enc(lambert)),
    );
    assert!(with_current.text().contains("current"));
    let et = get(a, &format!("/api/error_time.svg?dataset={id}"));
    assert_eq!(et.status, 200);
    assert!(et.text().starts_with("<svg"));

    // The error of the fitted material is the fit's error; the error of a
    // black material is the RMS of the data (l2, every row weight 1).
    let ct_mat = serde_json::to_vec(&ct["material"]).unwrap();
    let e = request(a, "POST", &format!("/api/error?dataset={id}"), &ct_mat).json();
    assert_eq!(e["metric"], "l2");
    let got = e["error"]["metric_rmse"].as_f64().unwrap();
    let fit = ct["error"]["metric_rmse"].as_f64().unwrap();
    assert!((got - fit).abs() <= 1e-12 * fit, "{got} vs {fit}");
    let text = String::from_utf8(bytes).unwrap();
    let (mut s2, mut n) = (0.0, 0usize);
    for line in text.lines().skip(1) {
        for v in line.split(',').skip(4) {
            let y: f64 = v.parse().unwrap();
            s2 += y * y;
            n += 1;
        }
    }
    let rms = (s2 / n as f64).sqrt();
    let black = br#"{"model":"lambert","params":{"rho_d":0.0}}"#;
    let e = request(a, "POST", "/api/error", black).json();
    let got = e["error"]["metric_rmse"].as_f64().unwrap();
    assert!((got - rms).abs() <= 1e-9 * rms, "{got} vs {rms}");
}

#[test]
fn bad_requests_get_400_naming_the_field() {
    let s = start(&[FIXTURE]);
    let a = s.addr;
    let lambert = enc(r#"{"model":"lambert","params":{"rho_d":0.5}}"#);
    let cases: Vec<(&str, String, Vec<u8>, u16, &str)> = vec![
        (
            "GET",
            format!("/api/sphere.png?material={lambert}&light=1,2"),
            vec![],
            400,
            "light",
        ),
        (
            "GET",
            format!("/api/sphere.png?material={lambert}&light=nan,0,1"),
            vec![],
            400,
            "light",
        ),
        (
            "GET",
            format!("/api/sphere.png?material={lambert}&light=0,0,0"),
            vec![],
            400,
            "light",
        ),
        (
            "GET",
            format!("/api/sphere.png?material={lambert}&light=1e300,1e300,1"),
            vec![],
            400,
            "light",
        ),
        (
            "GET",
            "/api/sphere.png?material=notjson&light=0,0,1".into(),
            vec![],
            400,
            "material",
        ),
        (
            "GET",
            format!(
                "/api/sphere.png?material={}",
                enc(r#"{"model":"phong","params":{"rho_d":0.3,"rho_s":0.5,"f":0.1}}"#)
            ),
            vec![],
            400,
            "material",
        ),
        (
            "GET",
            "/api/sphere.png?light=0,0,1".into(),
            vec![],
            400,
            "material",
        ),
        (
            "GET",
            format!("/api/sphere.png?material={lambert}&size=5"),
            vec![],
            400,
            "size",
        ),
        (
            "GET",
            format!("/api/sphere.png?material={lambert}&size=99999999"),
            vec![],
            400,
            "size",
        ),
        (
            "GET",
            format!("/api/sphere.png?material={lambert}&exposure=1e9"),
            vec![],
            400,
            "exposure",
        ),
        (
            "GET",
            format!("/api/sphere.png?material={lambert}&exposure=inf"),
            vec![],
            400,
            "exposure",
        ),
        (
            "GET",
            format!("/api/sphere.png?material={lambert}&foo=1"),
            vec![],
            400,
            "foo",
        ),
        (
            "GET",
            "/api/sphere.png?material=%zz".into(),
            vec![],
            400,
            "material",
        ),
        (
            "GET",
            "/api/fits?dataset=nope".into(),
            vec![],
            400,
            "dataset",
        ),
        (
            "GET",
            "/api/fits?dataset=..%2F..%2Fetc%2Fpasswd".into(),
            vec![],
            400,
            "dataset",
        ),
        (
            "GET",
            "/api/slice.svg?theta_i=95".into(),
            vec![],
            400,
            "theta_i",
        ),
        (
            "GET",
            "/api/slice.svg?theta_i=abc".into(),
            vec![],
            400,
            "theta_i",
        ),
        (
            "GET",
            "/api/slice.svg?scale=cubic".into(),
            vec![],
            400,
            "scale",
        ),
        ("GET", "/api/datasets?x=1".into(), vec![], 400, "x"),
        ("POST", "/api/error".into(), vec![], 400, "body"),
        (
            "POST",
            "/api/error".into(),
            b"{\"model\":".to_vec(),
            400,
            "body",
        ),
        ("POST", "/api/error".into(), vec![0xff, 0xfe], 400, "body"),
        (
            "POST",
            "/api/error".into(),
            vec![b' '; 2 << 20],
            413,
            "body",
        ),
        ("GET", "/api/error".into(), vec![], 405, "method"),
        ("POST", "/api/datasets".into(), vec![], 405, "method"),
        ("DELETE", "/".into(), vec![], 405, "method"),
    ];
    for (method, target, body, status, field) in &cases {
        let r = request(a, method, target, body);
        assert_eq!(r.status, *status, "{method} {target}: {}", r.text());
        assert_eq!(field_of(&r), *field, "{method} {target}: {}", r.text());
        assert!(!r.json()["error"].as_str().unwrap().is_empty());
    }
    // A page elsewhere cannot reach the server by DNS rebinding.
    let r = raw_request(
        a,
        b"GET /api/datasets HTTP/1.1\r\nHost: evil.example:80\r\nConnection: close\r\n\r\n",
    );
    assert_eq!((r.status, field_of(&r).as_str()), (403, "Host"));
    // Still serving.
    assert_eq!(get(a, "/api/datasets").status, 200);
}

#[test]
fn path_traversal_is_refused() {
    let s = start(&[FIXTURE]);
    let a = s.addr;
    for target in [
        "/../../../../etc/passwd",
        "/%2e%2e/%2e%2e/%2e%2e/etc/passwd",
        "/..%2f..%2f..%2fetc%2fpasswd",
        "//etc/passwd",
        "/api/../../Cargo.toml",
        "/fixtures/default.csv",
        "/src/view/mod.rs",
        "/assets/view/view.js",
        "/api/datasets/../../../etc/passwd",
        "/view.js/../../Cargo.toml",
    ] {
        let r = get(a, target);
        assert_eq!(r.status, 404, "{target}");
        assert_eq!(field_of(&r), "path", "{target}");
        let t = r.text();
        assert!(
            !t.contains("root:") && !t.contains("theta_i") && !t.contains("[package]"),
            "{target}: {t}"
        );
    }
}

#[test]
fn garbage_on_the_socket_does_not_stop_the_server() {
    let s = start(&[FIXTURE]);
    let a = s.addr;
    let garbage: [&[u8]; 7] = [
        b"\x00\x01\x02\xff\xfe\r\n\r\n",
        b"GET\r\n\r\n",
        b"GET / HTTP/9.9\r\n\r\n",
        b"POST /api/error HTTP/1.1\r\nContent-Length: 99999999999999999999\r\n\r\n",
        b"POST /api/error HTTP/1.1\r\nContent-Length: 10\r\n\r\nabc",
        b"GET /api/sphere.png?material=%7B%22model%22%3A%22sum%22 HTTP/1.1\r\nConnection: close\r\n\r\n",
        b"GET /api/sphere.png?material=%5B%5B%5B%5B%5B%5B%5B%5B%5B%5B%5B%5B%5B%5B%5B%5B%5B%5B%5B%5B HTTP/1.1\r\nConnection: close\r\n\r\n",
    ];
    for g in garbage {
        if let Ok(mut c) = TcpStream::connect(a) {
            c.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
            let _ = c.write_all(g);
            let _ = c.shutdown(std::net::Shutdown::Write);
            let mut sink = Vec::new();
            let _ = c.read_to_end(&mut sink);
        }
    }
    // A deeply nested JSON material: an error, not a stack overflow.
    let deep = format!("{}{}", "[".repeat(5000), "]".repeat(5000));
    let r = request(a, "POST", "/api/error", deep.as_bytes());
    assert_eq!(r.status, 400);
    // Many connections at once, each answered.
    let t0 = Instant::now();
    let handles: Vec<_> = (0..16)
        .map(|_| std::thread::spawn(move || get(a, "/api/models").status))
        .collect();
    for h in handles {
        assert_eq!(h.join().unwrap(), 200);
    }
    assert!(t0.elapsed() < Duration::from_secs(60));
    assert_eq!(get(a, "/api/datasets").status, 200);
}

#[test]
fn a_file_given_twice_is_fitted_once_and_ids_select_datasets() {
    let other = "fixtures/measured/cook_torrance_rgb.csv";
    let s = start(&[FIXTURE, FIXTURE, other]);
    let a = s.addr;
    let ds = get(a, "/api/datasets").json();
    let ds = ds.as_array().unwrap();
    assert_eq!(ds.len(), 2, "same bytes, one dataset");
    let notes: Vec<String> = s.stderr.try_iter().collect();
    assert!(
        notes.iter().any(|l| l.contains("reused")),
        "progress says the fits were reused: {notes:?}"
    );
    assert!(
        notes.iter().any(|l| l.contains("fitting cook-torrance")),
        "a progress line per fit: {notes:?}"
    );
    let r = get(a, "/api/fits");
    assert_eq!((r.status, field_of(&r).as_str()), (400, "dataset"));
    let id = ds[1]["id"].as_str().unwrap();
    let fits = get(a, &format!("/api/fits?dataset={id}")).json();
    // cook_torrance_rgb.csv: m = 0.2, noise-free (fixtures/README.md).
    let ct = fits
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["model"] == "cook-torrance")
        .unwrap();
    let m = ct["material"]["params"]["m"].as_f64().unwrap();
    assert!((m - 0.2).abs() < 1e-3, "m = {m}");
}

fn stops_on(signal: &str, code: i32) {
    let mut s = start(&[FIXTURE]);
    let a = s.addr;
    assert_eq!(get(a, "/api/datasets").status, 200);
    let pid = s.child.id().to_string();
    let ok = Command::new("kill")
        .args([&format!("-{signal}"), &pid])
        .status()
        .unwrap();
    assert!(ok.success());
    let t0 = Instant::now();
    let status = loop {
        if let Some(st) = s.child.try_wait().unwrap() {
            break st;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "still running 10 s after SIG{signal}"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    assert_eq!(status.code(), Some(code), "exit code after SIG{signal}");
    assert!(
        TcpStream::connect_timeout(&a, Duration::from_secs(1)).is_err(),
        "the port is closed"
    );
}

#[test]
fn sigterm_stops_the_server() {
    stops_on("TERM", 143);
}

#[test]
fn sigint_stops_the_server() {
    stops_on("INT", 130);
}

#[test]
fn bad_command_lines_and_files() {
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_brdfkit"))
            .arg("view")
            .args(args)
            .stdin(Stdio::null())
            .output()
            .unwrap()
    };
    let o = run(&[FIXTURE, "--metric", "bogus", "--port", "0"]);
    assert_eq!(o.status.code(), Some(2), "a bad value on the command line");
    assert!(String::from_utf8_lossy(&o.stderr).contains("metric"));
    let o = run(&[FIXTURE, "--port", "70000"]);
    assert_eq!(o.status.code(), Some(2));
    let o = run(&["fixtures/measured/broken/does-not-exist.csv", "--port", "0"]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "a missing file is a runtime error"
    );
    assert!(o.stdout.is_empty(), "no URL printed");
}

#[test]
fn a_spectral_table_is_fitted_and_its_materials_render() {
    // phong_spectral.astm: 11 bands, Phong f = 40 (fixtures/README.md).
    let s = start(&["fixtures/measured/phong_spectral.astm"]);
    let a = s.addr;
    let ds = get(a, "/api/datasets").json();
    assert_eq!(ds[0]["format"], "astm");
    assert_eq!(ds[0]["channels"]["lambda_nm"].as_array().unwrap().len(), 11);
    let fits = get(a, "/api/fits").json();
    let phong = fits
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["model"] == "phong")
        .expect("a phong fit");
    let f = phong["material"]["params"]["f"].as_f64().unwrap();
    assert!((f - 40.0).abs() < 0.5, "f = {f}");
    let m = serde_json::to_string(&phong["material"]).unwrap();
    let r = get(
        a,
        &format!("/api/sphere.png?material={}&light=0,0,1&size=32", enc(&m)),
    );
    assert_eq!(r.status, 200, "{}", r.text());
    let (_, _, px) = decode_png(&r.body);
    assert!(px[16 * 32 + 16].iter().any(|&c| c > 0), "lit at the centre");
}

#[test]
fn a_port_in_use_is_a_runtime_error() {
    let s = start(&[FIXTURE]);
    let o = Command::new(env!("CARGO_BIN_EXE_brdfkit"))
        .args(["view", FIXTURE, "--port", &s.addr.port().to_string()])
        .stdin(Stdio::null())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains(&format!("127.0.0.1:{}", s.addr.port())),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}
