//! ASTM E1392 BRDF text files (the Cornell/Kodak gonioreflectometer data):
//! reader and writer.
//!
//! # Layout
//! ```text
//! LAB_NAME Cornell University, Program of Computer Graphics
//! SAMPLE_NAME Krylon Blue
//!                                             (blank lines are allowed)
//! NUM_POINTS 1439
//! VARS theta_i,phi_i,theta_s,phi_s,400nm,410nm,…,700nm
//!
//! 0.872665,0.000000,0.573513,0.000000,0.017415,…
//! ```
//! - **Header**: lines `KEY value` (the key is the first whitespace-separated
//!   token and starts with a letter or `_`; the value is the rest of the line,
//!   trimmed, possibly empty). All keys are kept, in file order, in
//!   [`AstmFile::header`]. Two are interpreted: `VARS` (required) and
//!   `NUM_POINTS` (optional; when present the file must hold exactly that
//!   many rows). Keys are matched case-insensitively.
//! - **Data** starts at the first non-blank line that begins with a digit,
//!   `+`, `-` or `.`; one row per direction pair, fields separated by commas
//!   (or, in a row without commas, by whitespace). Blank lines are skipped.
//! - **VARS** names the columns, in any order, case-insensitively:
//!   - angles `theta_i`, `phi_i` and the scattered direction `theta_s`, `phi_s`
//!     (also accepted: `_v`, `_r`, `_o` for `_s`), in radians, or in degrees when
//!     the name ends in `_deg`; θ must lie in [0, π/2]. φ is kept as written:
//!     the Cornell files have φi = 0 and φs ∈ (−π, π] with the mirror
//!     direction at φs = π, which is brdfkit's convention directly (the mirror of
//!     φ = 0 is φ = π).
//!   - values: one column per wavelength named `<λ>nm` (`400nm`, `412.5 nm`,
//!     `400_nm`), strictly increasing → [`Channels::Spectral`]; or a single
//!     `brdf` / `bsdf` / `value` column → [`Channels::Mono`]; or `r`, `g`, `b`
//!     (also `red`, `green`, `blue`) → [`Channels::Rgb`]. Values are BRDFs in 1/sr.
//!
//! # Errors
//! [`Error::Parse`] with the file, the 1-based line, the column (its VARS name)
//! and the reason: fewer or more rows than `NUM_POINTS`, a row with the wrong
//! number of fields, text in a number, NaN/±Inf, a negative BRDF, θ outside
//! [0, π/2], a missing or unknown VARS name, a malformed header line, no data,
//! invalid UTF-8.
//!
//! # Writer
//! [`write()`] / [`write_to`] write the given header keys, then `NUM_POINTS` and
//! `VARS theta_i,phi_i,theta_s,phi_s,…` (radians; `<λ>nm` / `BRDF` / `r,g,b`),
//! a blank line and the rows in shortest round-trip number form, so reading the
//! file back gives the same angles and values bit for bit. ASTM has no weight
//! column: weights are not written (they read back as 1).

use super::text::{as_utf8, line_error, parse_cell, quote, strictly_increasing, write_f64, Kind};
use crate::spectrum::Channels;
use crate::{Error, Result, SampleSet};
use std::io::Write;
use std::path::Path;

/// A parsed ASTM E1392 file: its header and its samples.
#[derive(Debug, Clone, PartialEq)]
pub struct AstmFile {
    /// Every `KEY value` header line, in file order (including `NUM_POINTS`
    /// and `VARS`).
    pub header: Vec<(String, String)>,
    /// The column names of `VARS`, as written.
    pub vars: Vec<String>,
    /// The samples: one direction pair per row, one channel per value column.
    pub samples: SampleSet,
}

impl AstmFile {
    /// The value of header key `key` (case-insensitive; the first occurrence).
    #[must_use]
    pub fn get(&self, key: &str) -> Option<&str> {
        self.header
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case(key))
            .map(|(_, v)| v.as_str())
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Var {
    ThetaI,
    PhiI,
    ThetaS,
    PhiS,
    /// A spectral value column at λ nm.
    Lambda(f64),
    Mono,
    Rgb(usize),
}

fn parse_wavelength_name(lower: &str) -> Option<f64> {
    let s = lower.strip_suffix("nm")?.trim_end().trim_end_matches('_');
    let v: f64 = s.parse().ok()?;
    (v.is_finite() && v > 0.0).then_some(v)
}

fn classify(name: &str) -> Option<(Var, bool)> {
    let lower = name.to_ascii_lowercase();
    let (base, deg) = match lower.strip_suffix("_deg") {
        Some(b) => (b, true),
        None => (lower.strip_suffix("_rad").unwrap_or(&lower), false),
    };
    let angle = match base {
        "theta_i" => Some(Var::ThetaI),
        "phi_i" => Some(Var::PhiI),
        "theta_s" | "theta_v" | "theta_r" | "theta_o" => Some(Var::ThetaS),
        "phi_s" | "phi_v" | "phi_r" | "phi_o" => Some(Var::PhiS),
        _ => None,
    };
    if let Some(a) = angle {
        return Some((a, deg));
    }
    let v = match lower.as_str() {
        "brdf" | "bsdf" | "value" => Var::Mono,
        "r" | "red" => Var::Rgb(0),
        "g" | "green" => Var::Rgb(1),
        "b" | "blue" => Var::Rgb(2),
        _ => Var::Lambda(parse_wavelength_name(&lower)?),
    };
    Some((v, false))
}

/// The interpreted VARS line.
struct Columns {
    names: Vec<String>,
    kinds: Vec<Kind>,
    /// Column index of θi, φi, θs, φs.
    angles: [usize; 4],
    /// Column index of each channel, in channel order.
    values: Vec<usize>,
    channels: Channels,
}

/// Interprets the value of the VARS header line `line`: the column names,
/// their cell kinds, the angle columns and the value layout.
fn parse_vars(value: &str, line: usize, path: &Path) -> Result<Columns> {
    let names = split_vars(value);
    let (vars, kinds) = classify_vars(&names, line, path)?;
    let angles = angle_columns(&vars, line, path)?;
    let (values, channels) = value_columns(&vars, line, path)?;
    Ok(Columns {
        names,
        kinds,
        angles,
        values,
        channels,
    })
}

/// The column names of a VARS value: split at commas (each name trimmed) when
/// it holds one, else at whitespace.
fn split_vars(value: &str) -> Vec<String> {
    if value.contains(',') {
        value.split(',').map(|s| s.trim().to_string()).collect()
    } else {
        value.split_whitespace().map(str::to_string).collect()
    }
}

/// The role and cell kind of each VARS name, in column order; an error for
/// the first name that is empty, unknown or a repeat of an earlier role.
fn classify_vars(names: &[String], line: usize, path: &Path) -> Result<(Vec<Var>, Vec<Kind>)> {
    let mut vars = Vec::with_capacity(names.len());
    let mut kinds = Vec::with_capacity(names.len());
    for (idx, name) in names.iter().enumerate() {
        if name.is_empty() {
            return Err(line_error(
                path,
                line,
                Some(&format!("VARS #{}", idx + 1)),
                "empty name in VARS",
            ));
        }
        let Some((var, deg)) = classify(name) else {
            return Err(line_error(
                path,
                line,
                Some(name),
                format!(
                    "unknown VARS name `{}` (expected theta_i, phi_i, theta_s, phi_s [or *_deg] \
                     and value columns `<λ>nm`, `brdf` or r, g, b)",
                    quote(name)
                ),
            ));
        };
        if vars.contains(&var) {
            return Err(line_error(
                path,
                line,
                Some(name),
                format!("VARS names `{name}` twice"),
            ));
        }
        kinds.push(match var {
            Var::ThetaI | Var::ThetaS => Kind::Theta { deg },
            Var::PhiI | Var::PhiS => Kind::Phi { deg },
            _ => Kind::Value,
        });
        vars.push(var);
    }
    Ok((vars, kinds))
}

/// The column indices of θi, φi, θs, φs; an error naming the first of them
/// that VARS lacks.
fn angle_columns(vars: &[Var], line: usize, path: &Path) -> Result<[usize; 4]> {
    let mut angles = [0; 4];
    for (slot, (want, label)) in [
        (Var::ThetaI, "theta_i"),
        (Var::PhiI, "phi_i"),
        (Var::ThetaS, "theta_s"),
        (Var::PhiS, "phi_s"),
    ]
    .into_iter()
    .enumerate()
    {
        angles[slot] = vars
            .iter()
            .position(|&v| v == want)
            .ok_or_else(|| line_error(path, line, Some(label), format!("VARS lacks `{label}`")))?;
    }
    Ok(angles)
}

/// The value columns (in channel order) and their channels: VARS must use
/// exactly one layout, wavelength columns, a single brdf column or r/g/b.
fn value_columns(vars: &[Var], line: usize, path: &Path) -> Result<(Vec<usize>, Channels)> {
    let spectral: Vec<(usize, f64)> = vars
        .iter()
        .enumerate()
        .filter_map(|(i, v)| match v {
            Var::Lambda(l) => Some((i, *l)),
            _ => None,
        })
        .collect();
    let mono: Vec<usize> = (0..vars.len()).filter(|&i| vars[i] == Var::Mono).collect();
    let rgb: Vec<Option<usize>> = (0..3)
        .map(|c| vars.iter().position(|&v| v == Var::Rgb(c)))
        .collect();
    let kinds_present = usize::from(!spectral.is_empty())
        + usize::from(!mono.is_empty())
        + usize::from(rgb.iter().any(Option::is_some));
    if kinds_present == 0 {
        return Err(line_error(
            path,
            line,
            None,
            "VARS names no value column (`<λ>nm`, `brdf` or r, g, b)",
        ));
    }
    if kinds_present > 1 {
        return Err(line_error(
            path,
            line,
            None,
            "VARS mixes value layouts (wavelength columns, a single brdf column, r/g/b): use one",
        ));
    }
    if !spectral.is_empty() {
        spectral_columns(&spectral, line, path)
    } else if !mono.is_empty() {
        Ok((mono, Channels::Mono))
    } else {
        rgb_columns(&rgb, line, path)
    }
}

/// The wavelength columns `(column index, λ)` as value columns and
/// [`Channels::Spectral`]; an error unless λ is strictly increasing.
fn spectral_columns(
    spectral: &[(usize, f64)],
    line: usize,
    path: &Path,
) -> Result<(Vec<usize>, Channels)> {
    let l: Vec<f64> = spectral.iter().map(|&(_, l)| l).collect();
    if !strictly_increasing(&l) {
        return Err(line_error(
            path,
            line,
            None,
            "the wavelength columns of VARS must be strictly increasing",
        ));
    }
    Ok((
        spectral.iter().map(|&(i, _)| i).collect(),
        Channels::Spectral(l),
    ))
}

/// The r, g, b columns (each `None` when VARS lacks it) as value columns and
/// [`Channels::Rgb`]; an error naming the first one missing.
fn rgb_columns(rgb: &[Option<usize>], line: usize, path: &Path) -> Result<(Vec<usize>, Channels)> {
    let mut idx = Vec::with_capacity(3);
    for (c, name) in rgb.iter().zip(["r", "g", "b"]) {
        idx.push(c.ok_or_else(|| {
            line_error(
                path,
                line,
                Some(name),
                format!("VARS lacks `{name}` (RGB needs r, g, b)"),
            )
        })?);
    }
    Ok((idx, Channels::Rgb))
}

/// True when a (trimmed, non-empty) line starts a data row.
fn is_data(t: &str) -> bool {
    t.as_bytes()
        .first()
        .is_some_and(|&b| b.is_ascii_digit() || b == b'+' || b == b'-' || b == b'.')
}

/// Parses an ASTM E1392 file from `bytes`; `path` names the input in errors
/// (the fuzz targets pass a dummy path).
///
/// ```
/// # use std::path::Path;
/// let text = "SAMPLE_NAME test\nNUM_POINTS 1\nVARS theta_i,phi_i,theta_s,phi_s,550nm\n\n\
///             0.5,0,0.5,3.14159,0.25\n";
/// let f = brdfkit::measured::astm::parse(text.as_bytes(), Path::new("t.astm")).unwrap();
/// assert_eq!(f.get("sample_name"), Some("test"));
/// assert_eq!(f.samples.values(0), &[0.25]);
/// let short = text.replace("NUM_POINTS 1", "NUM_POINTS 2");
/// let e = brdfkit::measured::astm::parse(short.as_bytes(), Path::new("t.astm")).unwrap_err();
/// assert!(e.to_string().contains("NUM_POINTS"));
/// ```
///
/// # Errors
/// [`Error::Parse`] as listed in the module docs.
pub fn parse(bytes: &[u8], path: &Path) -> Result<AstmFile> {
    let text = as_utf8(bytes, path)?;
    let mut p = Parser::new(path);
    let mut last_line = 0;
    for (idx, raw) in text.split('\n').enumerate() {
        let line_no = idx + 1;
        last_line = line_no;
        let t = raw.trim();
        if t.is_empty() {
            continue;
        }
        if !p.in_data && !is_data(t) {
            p.header_line(t, line_no)?;
        } else {
            p.data_row(t, line_no)?;
        }
    }
    p.finish(text, last_line)
}

/// The state of [`parse`] while it walks the lines of a file.
struct Parser<'a> {
    /// The input's name, for errors.
    path: &'a Path,
    /// Every header line so far, in file order.
    header: Vec<(String, String)>,
    /// The interpreted VARS line, once seen.
    cols: Option<Columns>,
    /// `NUM_POINTS`, once seen.
    num_points: Option<(usize, usize)>, // (value, line)
    /// The cells so far, one vector per VARS column (set up at the first row).
    data: Vec<Vec<f64>>,
    /// The number of data rows so far.
    rows: usize,
    /// True from the first data row on: every later non-blank line is a row.
    in_data: bool,
}

impl<'a> Parser<'a> {
    /// The state before the first line of `path`.
    fn new(path: &'a Path) -> Self {
        Parser {
            path,
            header: Vec::new(),
            cols: None,
            num_points: None,
            data: Vec::new(),
            rows: 0,
            in_data: false,
        }
    }

    /// Reads the (trimmed, non-empty) header line `t` at line `line_no`:
    /// `KEY value`, with VARS and NUM_POINTS interpreted and every key kept.
    fn header_line(&mut self, t: &str, line_no: usize) -> Result<()> {
        let (key, value) = match t.find(|c: char| c.is_whitespace()) {
            Some(p) => (&t[..p], t[p..].trim()),
            None => (t, ""),
        };
        let ok_key = key.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_');
        if !ok_key {
            return Err(line_error(
                self.path,
                line_no,
                None,
                format!(
                    "expected a `KEY value` header line or a data row, found `{}`",
                    quote(t)
                ),
            ));
        }
        if key.eq_ignore_ascii_case("VARS") {
            self.vars_line(value, line_no)?;
        } else if key.eq_ignore_ascii_case("NUM_POINTS") {
            self.num_points_line(value, line_no)?;
        }
        self.header.push((key.to_string(), value.to_string()));
        Ok(())
    }

    /// Interprets the value of the VARS line `line_no`; an error if there was
    /// one before.
    fn vars_line(&mut self, value: &str, line_no: usize) -> Result<()> {
        if self.cols.is_some() {
            return Err(line_error(
                self.path,
                line_no,
                Some("VARS"),
                "a second VARS line",
            ));
        }
        self.cols = Some(parse_vars(value, line_no, self.path)?);
        Ok(())
    }

    /// Interprets the value of the NUM_POINTS line `line_no`: a whole number
    /// ≥ 0; an error if there was one before.
    fn num_points_line(&mut self, value: &str, line_no: usize) -> Result<()> {
        if self.num_points.is_some() {
            return Err(line_error(
                self.path,
                line_no,
                Some("NUM_POINTS"),
                "a second NUM_POINTS line",
            ));
        }
        let n = value.parse::<usize>().map_err(|_| {
            line_error(
                self.path,
                line_no,
                Some("NUM_POINTS"),
                format!("NUM_POINTS `{}` is not a whole number ≥ 0", quote(value)),
            )
        })?;
        self.num_points = Some((n, line_no));
        Ok(())
    }

    /// Reads the (trimmed, non-empty) data row `t` at line `line_no`; an error
    /// before the VARS line or past NUM_POINTS rows.
    fn data_row(&mut self, t: &str, line_no: usize) -> Result<()> {
        let Some(c) = self.cols.as_ref() else {
            return Err(line_error(
                self.path,
                line_no,
                None,
                "a data row before the VARS line",
            ));
        };
        if !self.in_data {
            self.in_data = true;
            self.data = vec![Vec::new(); c.names.len()];
        }
        if let Some((n, _)) = self.num_points {
            if self.rows == n {
                return Err(line_error(
                    self.path,
                    line_no,
                    None,
                    format!("more data rows than NUM_POINTS {n}"),
                ));
            }
        }
        parse_row(t, c, &mut self.data, line_no, self.path)?;
        self.rows += 1;
        Ok(())
    }

    /// The file once all lines (the last one `last_line`) of `text` are read:
    /// an error without a VARS line, with fewer rows than NUM_POINTS or none.
    fn finish(self, text: &str, last_line: usize) -> Result<AstmFile> {
        let Parser {
            path,
            header,
            cols,
            num_points,
            mut data,
            rows,
            ..
        } = self;
        let Some(c) = cols else {
            return Err(line_error(
                path,
                last_line.max(1),
                None,
                if text.trim().is_empty() {
                    "empty file: expected an ASTM E1392 header with a VARS line"
                } else {
                    "no VARS line: an ASTM E1392 file names its columns with `VARS …`"
                },
            ));
        };
        if let Some((n, nl)) = num_points {
            if rows < n {
                return Err(line_error(
                    path,
                    last_line,
                    None,
                    format!(
                        "the file ends after {rows} data row{} but NUM_POINTS (line {nl}) says {n}",
                        if rows == 1 { "" } else { "s" }
                    ),
                ));
            }
        }
        if rows == 0 {
            return Err(line_error(path, last_line, None, "no data rows"));
        }
        let mut take = |i: usize| std::mem::take(&mut data[i]);
        let [a, b, cc, d] = c.angles;
        let (ti, pi, ts, ps) = (take(a), take(b), take(cc), take(d));
        let values: Vec<Vec<f64>> = c.values.iter().map(|&i| take(i)).collect();
        let samples = SampleSet::new(ti, pi, ts, ps, c.channels, values, None)?;
        Ok(AstmFile {
            header,
            vars: c.names,
            samples,
        })
    }
}

fn parse_row(t: &str, c: &Columns, data: &mut [Vec<f64>], line: usize, path: &Path) -> Result<()> {
    let n = c.names.len();
    let mut k = 0;
    let mut push = |field: &str, k: usize| -> Result<()> {
        if k >= n {
            return Err(line_error(
                path,
                line,
                None,
                format!("more than the {n} fields that VARS names"),
            ));
        }
        let v = parse_cell(field, c.kinds[k])
            .map_err(|r| line_error(path, line, Some(&c.names[k]), r))?;
        data[k].push(v);
        Ok(())
    };
    if t.contains(',') {
        for field in t.split(',') {
            push(field, k)?;
            k += 1;
        }
    } else {
        for field in t.split_whitespace() {
            push(field, k)?;
            k += 1;
        }
    }
    if k < n {
        return Err(line_error(
            path,
            line,
            Some(&c.names[k]),
            format!("{k} fields, VARS names {n}"),
        ));
    }
    Ok(())
}

/// Reads an ASTM E1392 file (read into memory once, then [`parse`]).
///
/// # Errors
/// [`Error::Io`] when the file cannot be read, else as [`parse`].
pub fn read(path: &Path) -> Result<AstmFile> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    parse(&bytes, path)
}

/// Writes `samples` as ASTM E1392 text to `w`: the `header` entries (except
/// `NUM_POINTS` and `VARS`, which are generated), `NUM_POINTS`, `VARS`, a blank
/// line and one row per pair (layout in the module docs).
///
/// # Errors
/// [`Error::Data`] when a header key is empty, contains whitespace or does not
/// start with a letter or `_`, a value contains a line break, or a spectral
/// table's wavelengths are not strictly increasing; [`Error::Io`] on a write
/// failure.
pub fn write_to<W: Write>(
    w: &mut W,
    samples: &SampleSet,
    header: &[(String, String)],
) -> Result<()> {
    write_impl(w, samples, header, Path::new("<output>"))
}

fn write_impl<W: Write>(
    w: &mut W,
    s: &SampleSet,
    header: &[(String, String)],
    path: &Path,
) -> Result<()> {
    let mut out = String::with_capacity(4096);
    for (k, v) in header {
        if k.eq_ignore_ascii_case("NUM_POINTS") || k.eq_ignore_ascii_case("VARS") {
            continue;
        }
        let key_ok = k.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
            && !k.contains(char::is_whitespace);
        if !key_ok {
            return Err(Error::Data(format!(
                "ASTM header key `{}` must start with a letter or `_` and contain no whitespace",
                quote(k)
            )));
        }
        if v.contains(['\n', '\r']) {
            return Err(Error::Data(format!(
                "ASTM header value of `{k}` contains a line break"
            )));
        }
        out.push_str(k);
        if !v.is_empty() {
            out.push(' ');
            out.push_str(v.trim());
        }
        out.push('\n');
    }
    out.push_str(&format!(
        "NUM_POINTS {}\nVARS theta_i,phi_i,theta_s,phi_s",
        s.len()
    ));
    match s.channels() {
        Channels::Mono => out.push_str(",BRDF"),
        Channels::Rgb => out.push_str(",r,g,b"),
        Channels::Spectral(l) => {
            if !strictly_increasing(l) {
                return Err(Error::Data(
                    "ASTM: spectral wavelengths must be finite and strictly increasing".into(),
                ));
            }
            for &lambda in l {
                out.push(',');
                write_f64(&mut out, lambda);
                out.push_str("nm");
            }
        }
    }
    out.push_str("\n\n");
    let io = |e| Error::io(path, e);
    for k in 0..s.len() {
        for (i, v) in [s.theta_i()[k], s.phi_i()[k], s.theta_v()[k], s.phi_v()[k]]
            .into_iter()
            .enumerate()
        {
            if i > 0 {
                out.push(',');
            }
            write_f64(&mut out, v);
        }
        for c in 0..s.channels().len() {
            out.push(',');
            write_f64(&mut out, s.values(c)[k]);
        }
        out.push('\n');
        if out.len() > 1 << 16 {
            w.write_all(out.as_bytes()).map_err(io)?;
            out.clear();
        }
    }
    w.write_all(out.as_bytes()).map_err(io)
}

/// Writes `samples` to the ASTM file `path` (layout of [`write_to`]) through
/// [`crate::io::write_new_file`]: an existing file is kept unless `force`, and
/// the file appears only complete.
///
/// # Errors
/// [`Error::Exists`], [`Error::Io`], or as [`write_to`].
pub fn write(
    path: &Path,
    samples: &SampleSet,
    header: &[(String, String)],
    force: bool,
) -> Result<()> {
    crate::io::write_new_file(path, force, |w| write_impl(w, samples, header, path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn general_header() {
        let t = "lab_name Some Lab\n\nCOMMENT\nVARS phi_s_deg theta_s_deg phi_i theta_i BRDF\n\
                 180 45 0 0.5 0.2\n-90 10 0 0.5 0.1\n";
        let f = parse(t.as_bytes(), Path::new("x.astm")).unwrap();
        assert_eq!(f.get("LAB_NAME"), Some("Some Lab"));
        assert_eq!(f.get("comment"), Some(""));
        assert_eq!(f.samples.channels(), &Channels::Mono);
        assert!((f.samples.phi_v()[0] - std::f64::consts::PI).abs() < 1e-15);
        assert_eq!(f.samples.values(0), &[0.2, 0.1]);
    }

    #[test]
    fn write_then_read_is_exact() {
        let s = SampleSet::new(
            vec![0.1, 0.7],
            vec![0.0, 0.0],
            vec![0.2, std::f64::consts::FRAC_PI_2],
            vec![-3.0, std::f64::consts::PI],
            Channels::Spectral(vec![400.0, 412.5]),
            vec![vec![1.0 / 3.0, 0.0], vec![2e-9, 35.25]],
            None,
        )
        .unwrap();
        let hdr = vec![("SAMPLE_NAME".to_string(), "x y".to_string())];
        let mut out = Vec::new();
        write_to(&mut out, &s, &hdr).unwrap();
        let f = parse(&out, Path::new("x.astm")).unwrap();
        assert_eq!(f.samples, s);
        assert_eq!(f.get("SAMPLE_NAME"), Some("x y"));
        assert_eq!(f.get("NUM_POINTS"), Some("2"));
    }
}
