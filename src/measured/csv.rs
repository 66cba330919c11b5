//! CSV sample tables (DESIGN §6): reader and writer.
//!
//! # Layout
//! A header row, then one row per sample, fields separated by commas (no
//! quoting: every cell is a number). Header names are trimmed and
//! case-sensitive:
//!
//! | column | meaning |
//! | --- | --- |
//! | `theta_i`, `phi_i`, `theta_v`, `phi_v` | the direction pair in radians (θ ∈ [0, π/2]) |
//! | `theta_i_deg`, … `phi_v_deg` | the same in degrees (θ ∈ [0°, 90°]); each angle once, in one unit |
//! | `value` | the BRDF in 1/sr (≥ 0): a mono table … |
//! | `value` + `lambda_nm` | … or a spectral table in *long* layout (below) |
//! | `r`, `g`, `b` | an RGB table (all three) |
//! | `weight` | optional weight ≥ 0 per row (default 1) |
//!
//! Columns may come in any order. The dialect is the one every brdfkit CSV
//! reader shares: lines that are empty, only whitespace or `#` comments are
//! skipped (before the header too; a trailing newline is fine); `\r\n` line
//! ends are accepted; a UTF-8 byte-order mark is ignored.
//!
//! ## Spectral tables (`lambda_nm`)
//! One row per (direction pair, wavelength), **grouped by direction pair**:
//! the rows of one pair are consecutive and list the wavelengths in strictly
//! increasing order. The wavelength list L is read from the first group (it ends
//! where the direction changes or λ stops increasing); every further group must
//! be |L| rows of one direction pair with exactly the wavelengths L (and, with a
//! `weight` column, one weight). The same pair may occur in several groups
//! (duplicated measurements). This is what [`write()`] writes for spectral tables.
//!
//! # Errors
//! Every problem is an [`Error::Parse`] naming the file, the 1-based line and
//! the column (its header name) and the reason: empty file, header-only file,
//! unknown / missing / duplicate columns, a row with the wrong number of fields,
//! text in a number cell, NaN or ±Inf, negative values or weights, θ outside
//! [0, π/2], a broken wavelength grouping, invalid UTF-8.
//!
//! # Performance
//! The whole file is read into memory once and cells are parsed with std's
//! `str::parse::<f64>` (Eisel–Lemire). With the `parallel` feature, the rows
//! are split into chunks at line boundaries and parsed on rayon's pool.

use super::text::{
    as_utf8, cells, is_skipped, line_error, parse_cell, quote, strictly_increasing, write_f64,
    Kind, COMMENT,
};
use crate::spectrum::Channels;
use crate::{Error, Result, SampleSet};
use std::io::Write;
use std::path::Path;

/// The role of a CSV column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    ThetaI,
    PhiI,
    ThetaV,
    PhiV,
    Value,
    R,
    G,
    B,
    Lambda,
    Weight,
}

/// Column names and their roles (and units).
const NAMES: &[(&str, Role, bool)] = &[
    ("theta_i", Role::ThetaI, false),
    ("phi_i", Role::PhiI, false),
    ("theta_v", Role::ThetaV, false),
    ("phi_v", Role::PhiV, false),
    ("theta_i_deg", Role::ThetaI, true),
    ("phi_i_deg", Role::PhiI, true),
    ("theta_v_deg", Role::ThetaV, true),
    ("phi_v_deg", Role::PhiV, true),
    ("value", Role::Value, false),
    ("r", Role::R, false),
    ("g", Role::G, false),
    ("b", Role::B, false),
    ("lambda_nm", Role::Lambda, false),
    ("weight", Role::Weight, false),
];

/// The parsed header: per column its name, role and cell kind.
struct Header {
    names: Vec<String>,
    roles: Vec<Role>,
    kinds: Vec<Kind>,
}

impl Header {
    fn col(&self, role: Role) -> Option<usize> {
        self.roles.iter().position(|&r| r == role)
    }
}

/// Parses the header row `line` (line `hline` of the file): the columns and
/// their roles, with all four angles and exactly one value layout.
fn parse_header(line: &str, hline: usize, path: &Path) -> Result<Header> {
    let h = header_columns(line, hline, path)?;
    check_angle_columns(&h, hline, path)?;
    check_value_columns(&h, hline, path)?;
    Ok(h)
}

/// The columns of the header row `line`, in order; an error for the first
/// name that is empty, unknown, or a role already named.
fn header_columns(line: &str, hline: usize, path: &Path) -> Result<Header> {
    let mut h = Header {
        names: Vec::new(),
        roles: Vec::new(),
        kinds: Vec::new(),
    };
    for (idx, name) in cells(line).enumerate() {
        if name.is_empty() {
            return Err(line_error(
                path,
                hline,
                Some(&(idx + 1).to_string()),
                "empty column name in the header",
            ));
        }
        let Some(&(_, role, deg)) = NAMES.iter().find(|(n, _, _)| *n == name) else {
            return Err(line_error(
                path,
                hline,
                Some(name),
                format!(
                    "unknown column `{}` (expected theta_i, phi_i, theta_v, phi_v or their \
                     *_deg forms, then value [+ lambda_nm] or r, g, b, and optional weight)",
                    quote(name)
                ),
            ));
        };
        if let Some(prev) = h.roles.iter().position(|&r| r == role) {
            let reason = if h.names[prev] == name {
                format!("duplicate column `{name}`")
            } else {
                format!("`{}` and `{name}` name the same angle", h.names[prev])
            };
            return Err(line_error(path, hline, Some(name), reason));
        }
        h.names.push(name.to_string());
        h.roles.push(role);
        h.kinds.push(cell_kind(role, deg));
    }
    Ok(h)
}

/// The cell kind of a column of role `role` (in degrees when `deg`).
fn cell_kind(role: Role, deg: bool) -> Kind {
    match role {
        Role::ThetaI | Role::ThetaV => Kind::Theta { deg },
        Role::PhiI | Role::PhiV => Kind::Phi { deg },
        Role::Value | Role::R | Role::G | Role::B => Kind::Value,
        Role::Lambda => Kind::Lambda,
        Role::Weight => Kind::Weight,
    }
}

/// An error naming the first of θi, φi, θv, φv that the header lacks.
fn check_angle_columns(h: &Header, hline: usize, path: &Path) -> Result<()> {
    for (role, name) in [
        (Role::ThetaI, "theta_i"),
        (Role::PhiI, "phi_i"),
        (Role::ThetaV, "theta_v"),
        (Role::PhiV, "phi_v"),
    ] {
        if h.col(role).is_none() {
            return Err(line_error(
                path,
                hline,
                Some(name),
                format!("missing column `{name}` (or `{name}_deg`)"),
            ));
        }
    }
    Ok(())
}

/// An error unless the header has exactly one value layout: `value` (with
/// an optional `lambda_nm`) or all of r, g, b (without `lambda_nm`).
fn check_value_columns(h: &Header, hline: usize, path: &Path) -> Result<()> {
    let value = h.col(Role::Value).is_some();
    let rgb = [Role::R, Role::G, Role::B].map(|r| h.col(r).is_some());
    if value && rgb.iter().any(|&x| x) {
        return Err(line_error(
            path,
            hline,
            Some("value"),
            "both `value` and r/g/b columns: use one of the two layouts",
        ));
    }
    if !value {
        if rgb == [false; 3] {
            return Err(line_error(
                path,
                hline,
                Some("value"),
                "missing column `value` (or `r, g, b`)",
            ));
        }
        for (present, name) in rgb.iter().zip(["r", "g", "b"]) {
            if !present {
                return Err(line_error(
                    path,
                    hline,
                    Some(name),
                    format!("missing column `{name}`: an RGB table needs r, g and b"),
                ));
            }
        }
        if h.col(Role::Lambda).is_some() {
            return Err(line_error(
                path,
                hline,
                Some("lambda_nm"),
                "`lambda_nm` goes with a `value` column, not with r, g, b",
            ));
        }
    }
    Ok(())
}

/// A row error before its absolute line is known.
struct RowError {
    /// 0-based line index relative to the chunk start.
    rel_line: usize,
    column: Option<String>,
    reason: String,
}

/// The parsed cells of a run of lines: one column per header column, the
/// 0-based relative line index of each row when `with_lines`, and the number
/// of `\n` in the run.
struct Chunk {
    cols: Vec<Vec<f64>>,
    lines: Vec<usize>,
    newlines: usize,
}

/// Parses the data lines of `body` (lines after the header) in one pass over
/// its bytes: each field ends at the next `,` or `\n`.
fn parse_rows(body: &str, h: &Header, with_lines: bool) -> std::result::Result<Chunk, RowError> {
    let b = body.as_bytes();
    let len = b.len();
    let n = h.kinds.len();
    // A capacity guess from the text length (≥ 2 bytes per cell), never from a header.
    let guess = len / (2 * n).max(1) / 4;
    let mut cols: Vec<Vec<f64>> = (0..n).map(|_| Vec::with_capacity(guess)).collect();
    let mut lines = Vec::new();
    let mut rel_line = 0;
    let mut pos = 0;
    while pos < len {
        // A comment line (first non-blank byte `#`) is skipped like a blank one.
        let first = b[pos..]
            .iter()
            .position(|&c| c != b' ' && c != b'\t')
            .map(|o| pos + o);
        if let Some(f) = first.filter(|&f| b[f] == COMMENT) {
            let end = b[f..]
                .iter()
                .position(|&c| c == b'\n')
                .map_or(len, |o| f + o);
            if end < len {
                rel_line += 1;
            }
            pos = end + 1;
            continue;
        }
        let mut k = 0;
        let mut start = pos;
        let line_end = loop {
            let mut e = start;
            while e < len && b[e] != b',' && b[e] != b'\n' {
                e += 1;
            }
            let end_of_line = e == len || b[e] == b'\n';
            // Delimiters are ASCII, so `start` and `e` are char boundaries.
            let field = &body[start..e];
            if k == 0 && end_of_line && field.trim_ascii().is_empty() {
                break e; // a blank line
            }
            if k == n {
                let rest = b[e..]
                    .iter()
                    .take_while(|&&c| c != b'\n')
                    .filter(|&&c| c == b',')
                    .count();
                return Err(RowError {
                    rel_line,
                    column: None,
                    reason: format!("{} fields, the header has {n}", n + 1 + rest),
                });
            }
            match parse_cell(field, h.kinds[k]) {
                Ok(v) => cols[k].push(v),
                Err(reason) => {
                    return Err(RowError {
                        rel_line,
                        column: Some(h.names[k].clone()),
                        reason,
                    })
                }
            }
            k += 1;
            if end_of_line {
                if k < n {
                    return Err(RowError {
                        rel_line,
                        column: Some(h.names[k].clone()),
                        reason: format!("{k} fields, the header has {n}"),
                    });
                }
                if with_lines {
                    lines.push(rel_line);
                }
                break e;
            }
            start = e + 1;
        };
        if line_end < len {
            rel_line += 1;
        }
        pos = line_end + 1;
    }
    Ok(Chunk {
        cols,
        lines,
        newlines: rel_line,
    })
}

/// Parses all data lines, on rayon's pool with the `parallel` feature;
/// `first_line` is the 1-based line number of the first body line.
fn parse_body(
    body: &str,
    first_line: usize,
    h: &Header,
    with_lines: bool,
    path: &Path,
) -> Result<Chunk> {
    let to_error = |offset: usize, e: RowError| {
        line_error(path, offset + e.rel_line, e.column.as_deref(), e.reason)
    };
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        const MIN_CHUNK: usize = 1 << 20;
        let threads = rayon::current_num_threads();
        if threads > 1 && body.len() >= 2 * MIN_CHUNK {
            let pieces = split_at_lines(body, (body.len() / (4 * threads)).max(MIN_CHUNK));
            let parsed: Vec<_> = pieces
                .par_iter()
                .map(|p| parse_rows(p, h, with_lines))
                .collect();
            let mut out = Chunk {
                cols: (0..h.kinds.len()).map(|_| Vec::new()).collect(),
                lines: Vec::new(),
                newlines: 0,
            };
            let total: usize = parsed
                .iter()
                .map(|r| r.as_ref().map_or(0, |c| c.cols[0].len()))
                .sum();
            for c in &mut out.cols {
                c.reserve_exact(total);
            }
            let mut offset = first_line;
            for r in parsed {
                let chunk = r.map_err(|e| to_error(offset, e))?;
                let newlines = chunk.newlines;
                for (dst, src) in out.cols.iter_mut().zip(chunk.cols) {
                    dst.extend_from_slice(&src);
                }
                out.lines
                    .extend(chunk.lines.iter().map(|l| l + offset - first_line));
                offset += newlines;
                out.newlines += newlines;
            }
            return Ok(out);
        }
    }
    parse_rows(body, h, with_lines).map_err(|e| to_error(first_line, e))
}

/// Splits `s` into pieces of about `target` bytes, each ending with a `\n`
/// (but the last).
#[cfg(feature = "parallel")]
fn split_at_lines(s: &str, target: usize) -> Vec<&str> {
    let mut out = Vec::new();
    let mut rest = s;
    while rest.len() > target {
        match rest.as_bytes()[target..].iter().position(|&b| b == b'\n') {
            Some(p) => {
                let (a, b) = rest.split_at(target + p + 1);
                out.push(a);
                rest = b;
            }
            None => break,
        }
    }
    out.push(rest);
    out
}

/// Parses a CSV sample table from `bytes`; `path` names the input in errors
/// (the fuzz targets pass a dummy path).
///
/// ```
/// # use std::path::Path;
/// let csv = "theta_i,phi_i,theta_v,phi_v,value\n0.1,0,0.2,3.14,0.5\n";
/// let s = brdfkit::measured::csv::parse(csv.as_bytes(), Path::new("x.csv")).unwrap();
/// assert_eq!(s.len(), 1);
/// assert_eq!(s.values(0), &[0.5]);
/// let bad = "theta_i,phi_i,theta_v,phi_v,value\n0.1,0,0.2,3.14,-1\n";
/// let e = brdfkit::measured::csv::parse(bad.as_bytes(), Path::new("x.csv")).unwrap_err();
/// assert!(e.to_string().contains("x.csv, line 2, column value"));
/// ```
///
/// # Errors
/// [`Error::Parse`] with line and column, as listed in the module docs.
pub fn parse(bytes: &[u8], path: &Path) -> Result<SampleSet> {
    let text = as_utf8(bytes, path)?;
    // The header is the first line that is not blank or a comment; line
    // numbers count every line of the file.
    let mut hline = 1;
    let mut rest = text;
    let (header_line, body) = loop {
        let (line, after) = match rest.find('\n') {
            Some(p) => (&rest[..p], &rest[p + 1..]),
            None => (rest, ""),
        };
        let line = line.strip_suffix('\r').unwrap_or(line);
        if !is_skipped(line) {
            break (line, after);
        }
        if after.is_empty() {
            return Err(line_error(
                path,
                1,
                None,
                "empty file (only blank or comment lines): expected a header row \
                 (theta_i,phi_i,theta_v,phi_v,…)",
            ));
        }
        hline += 1;
        rest = after;
    };
    let h = parse_header(header_line, hline, path)?;
    let lambda = h.col(Role::Lambda);
    let mut chunk = parse_body(body, hline + 1, &h, lambda.is_some(), path)?;
    let rows = chunk.cols[0].len();
    if rows == 0 {
        let end = hline + 1 + chunk.newlines;
        return Err(line_error(path, end, None, "no data rows after the header"));
    }
    let mut take = |role: Role| h.col(role).map(|c| std::mem::take(&mut chunk.cols[c]));
    // parse_header checked that all four angles are present.
    let (Some(ti), Some(pi), Some(tv), Some(pv)) = (
        take(Role::ThetaI),
        take(Role::PhiI),
        take(Role::ThetaV),
        take(Role::PhiV),
    ) else {
        return Err(Error::Data("internal: angle columns missing".into()));
    };
    let weight = take(Role::Weight);
    if let Some(value) = take(Role::Value) {
        if let Some(lam) = take(Role::Lambda) {
            let lines: Vec<usize> = chunk.lines.iter().map(|l| l + hline + 1).collect();
            return group_spectral(ti, pi, tv, pv, value, lam, weight, &lines, path);
        }
        return SampleSet::new(ti, pi, tv, pv, Channels::Mono, vec![value], weight);
    }
    let (Some(r), Some(g), Some(b)) = (take(Role::R), take(Role::G), take(Role::B)) else {
        return Err(Error::Data("internal: r, g, b columns missing".into()));
    };
    SampleSet::new(ti, pi, tv, pv, Channels::Rgb, vec![r, g, b], weight)
}

/// Builds a spectral table from long-layout rows (module docs).
#[allow(clippy::too_many_arguments)]
fn group_spectral(
    ti: Vec<f64>,
    pi: Vec<f64>,
    tv: Vec<f64>,
    pv: Vec<f64>,
    value: Vec<f64>,
    lam: Vec<f64>,
    weight: Option<Vec<f64>>,
    lines: &[usize],
    path: &Path,
) -> Result<SampleSet> {
    let n = ti.len();
    let same_dir =
        |a: usize, b: usize| ti[a] == ti[b] && pi[a] == pi[b] && tv[a] == tv[b] && pv[a] == pv[b];
    let mut m = 1;
    while m < n && same_dir(0, m) && lam[m] > lam[m - 1] {
        m += 1;
    }
    let wavelengths = lam[..m].to_vec();
    if n % m != 0 {
        return Err(line_error(
            path,
            lines[n - 1],
            Some("lambda_nm"),
            format!(
                "{n} rows do not form whole groups of {m} wavelengths (each direction pair \
                 must list the wavelengths {} nm)",
                list(&wavelengths)
            ),
        ));
    }
    let pairs = n / m;
    let mut values = vec![Vec::with_capacity(pairs); m];
    let pick = |col: &[f64]| (0..pairs).map(|p| col[p * m]).collect::<Vec<_>>();
    for p in 0..pairs {
        let first = p * m;
        for c in 0..m {
            let r = first + c;
            if lam[r] != wavelengths[c] {
                return Err(line_error(
                    path,
                    lines[r],
                    Some("lambda_nm"),
                    format!(
                        "λ = {} nm where the group of this direction pair expects {} nm \
                         (rows must be grouped by direction pair, wavelengths {} nm in order)",
                        lam[r],
                        wavelengths[c],
                        list(&wavelengths)
                    ),
                ));
            }
            if c > 0 && !same_dir(first, r) {
                return Err(line_error(
                    path,
                    lines[r],
                    None,
                    format!(
                        "the direction pair changes inside a group of {m} wavelengths (rows \
                         must be grouped by direction pair)"
                    ),
                ));
            }
            if let Some(w) = &weight {
                if w[r] != w[first] {
                    return Err(line_error(
                        path,
                        lines[r],
                        Some("weight"),
                        "the rows of one direction pair have different weights",
                    ));
                }
            }
            values[c].push(value[r]);
        }
    }
    SampleSet::new(
        pick(&ti),
        pick(&pi),
        pick(&tv),
        pick(&pv),
        Channels::Spectral(wavelengths),
        values,
        weight.as_deref().map(pick),
    )
}

fn list(l: &[f64]) -> String {
    let s: Vec<String> = l.iter().take(8).map(|x| x.to_string()).collect();
    let mut s = s.join(", ");
    if l.len() > 8 {
        s.push_str(", …");
    }
    s
}

/// Reads a CSV sample table from a file (read into memory once, then [`parse`]).
///
/// # Errors
/// [`Error::Io`] when the file cannot be read, else as [`parse`].
pub fn read(path: &Path) -> Result<SampleSet> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    parse(&bytes, path)
}

/// Writes `samples` as CSV to `w` in the layout [`parse`] reads:
/// `theta_i,phi_i,theta_v,phi_v` (radians) then `value` (mono), `r,g,b` (RGB)
/// or `lambda_nm,value` (spectral, long layout: one row per pair and
/// wavelength, grouped by pair), then `weight` when any weight differs from 1.
/// Numbers are written in shortest round-trip form, so reading gives back
/// exactly the same `f64`s.
///
/// # Errors
/// [`Error::Data`] when a spectral table's wavelengths are not strictly
/// increasing (it could not be read back); [`Error::Io`] on a write failure.
pub fn write_to<W: Write>(w: &mut W, samples: &SampleSet) -> Result<()> {
    write_impl(w, samples, Path::new("<output>"))
}

fn write_impl<W: Write>(w: &mut W, s: &SampleSet, path: &Path) -> Result<()> {
    let io = |e| Error::io(path, e);
    let weighted = s.weight().iter().any(|&x| x != 1.0);
    let mut line = String::with_capacity(256);
    line.push_str("theta_i,phi_i,theta_v,phi_v");
    match s.channels() {
        Channels::Mono => line.push_str(",value"),
        Channels::Rgb => line.push_str(",r,g,b"),
        Channels::Spectral(l) => {
            if !strictly_increasing(l) {
                return Err(Error::Data(
                    "CSV: spectral wavelengths must be finite and strictly increasing".into(),
                ));
            }
            line.push_str(",lambda_nm,value");
        }
    }
    if weighted {
        line.push_str(",weight");
    }
    line.push('\n');
    w.write_all(line.as_bytes()).map_err(io)?;
    for k in 0..s.len() {
        line.clear();
        let mut prefix = String::with_capacity(96);
        for v in [s.theta_i()[k], s.phi_i()[k], s.theta_v()[k], s.phi_v()[k]] {
            write_f64(&mut prefix, v);
            prefix.push(',');
        }
        let mut suffix = String::new();
        if weighted {
            suffix.push(',');
            write_f64(&mut suffix, s.weight()[k]);
        }
        match s.channels() {
            Channels::Mono | Channels::Rgb => {
                line.push_str(&prefix);
                for c in 0..s.channels().len() {
                    if c > 0 {
                        line.push(',');
                    }
                    write_f64(&mut line, s.values(c)[k]);
                }
                line.push_str(&suffix);
                line.push('\n');
            }
            Channels::Spectral(l) => {
                for (c, &lambda) in l.iter().enumerate() {
                    line.push_str(&prefix);
                    write_f64(&mut line, lambda);
                    line.push(',');
                    write_f64(&mut line, s.values(c)[k]);
                    line.push_str(&suffix);
                    line.push('\n');
                }
            }
        }
        w.write_all(line.as_bytes()).map_err(io)?;
    }
    Ok(())
}

/// Writes `samples` to the CSV file `path` (layout of [`write_to`]) through
/// [`crate::io::write_new_file`]: an existing file is kept unless `force`, and
/// the file appears only complete (temporary file + rename).
///
/// # Errors
/// [`Error::Exists`], [`Error::Io`], or as [`write_to`].
pub fn write(path: &Path, samples: &SampleSet, force: bool) -> Result<()> {
    crate::io::write_new_file(path, force, |w| write_impl(w, samples, path))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> &'static Path {
        Path::new("t.csv")
    }

    #[test]
    fn degrees_and_order() {
        let s = parse(
            b"value, phi_v_deg,theta_v_deg,phi_i,theta_i\n0.5,180,90,0,0.25\n",
            p(),
        )
        .unwrap();
        assert_eq!(s.theta_v()[0], std::f64::consts::FRAC_PI_2);
        assert!((s.phi_v()[0] - std::f64::consts::PI).abs() < 1e-15);
        assert_eq!(s.theta_i()[0], 0.25);
    }

    #[test]
    fn shared_dialect_comments_and_bom() {
        let t = "\u{feff}# made by hand\n\ntheta_i,phi_i,theta_v,phi_v,value\r\n\
                 # a comment row\n0.1,0,0.2,3,0.5\n  # indented\n\n0.2,0,0.2,3,0.25\n";
        let s = parse(t.as_bytes(), p()).unwrap();
        assert_eq!(s.values(0), &[0.5, 0.25]);
        // Line numbers count the skipped lines.
        let bad = t.replace("0.25", "x");
        let e = parse(bad.as_bytes(), p()).unwrap_err().to_string();
        assert!(e.contains("line 8, column value"), "{e}");
        let e = parse(b"# only a comment\n", p()).unwrap_err().to_string();
        assert!(e.contains("empty file"), "{e}");
        let e = parse(b"# c\ntheta_i,phi_i,theta_v,bogus\n", p())
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2, column bogus"), "{e}");
    }

    #[test]
    fn spectral_groups() {
        let t = "theta_i,phi_i,theta_v,phi_v,lambda_nm,value\n\
                 0.1,0,0.1,3,400,1\n0.1,0,0.1,3,500,2\n\
                 0.2,0,0.1,3,400,3\n0.2,0,0.1,3,500,4\n\
                 0.2,0,0.1,3,400,5\n0.2,0,0.1,3,500,6\n";
        let s = parse(t.as_bytes(), p()).unwrap();
        assert_eq!(s.channels(), &Channels::Spectral(vec![400.0, 500.0]));
        assert_eq!(s.values(0), &[1.0, 3.0, 5.0]);
        assert_eq!(s.values(1), &[2.0, 4.0, 6.0]);
        let bad = t.replace("0.2,0,0.1,3,500,4", "0.2,0,0.1,3,600,4");
        let e = parse(bad.as_bytes(), p()).unwrap_err().to_string();
        assert!(e.contains("line 5, column lambda_nm"), "{e}");
        let bad = t.replace("0.2,0,0.1,3,500,4", "0.3,0,0.1,3,500,4");
        let e = parse(bad.as_bytes(), p()).unwrap_err().to_string();
        assert!(e.contains("line 5") && e.contains("grouped"), "{e}");
    }

    #[test]
    fn write_read_all_layouts() {
        let ti = vec![0.1, 0.2, 1e-7];
        let pi = vec![0.0, 1.0, -2.5];
        let tv = vec![0.3, std::f64::consts::FRAC_PI_2, 0.0];
        let pv = vec![3.0, 0.1, 6.0];
        for (ch, nc) in [
            (Channels::Mono, 1),
            (Channels::Rgb, 3),
            (Channels::Spectral(vec![400.0, 550.5, 700.0]), 3),
        ] {
            for w in [None, Some(vec![0.5, 1.0, 2.0])] {
                let vals: Vec<Vec<f64>> = (0..nc)
                    .map(|c| vec![0.1 * c as f64, 1.0 / 3.0, 1e-300])
                    .collect();
                let s = SampleSet::new(
                    ti.clone(),
                    pi.clone(),
                    tv.clone(),
                    pv.clone(),
                    ch.clone(),
                    vals,
                    w,
                )
                .unwrap();
                let mut out = Vec::new();
                write_to(&mut out, &s).unwrap();
                let back = parse(&out, p()).unwrap();
                assert_eq!(back, s, "{}", String::from_utf8_lossy(&out));
            }
        }
    }
}
