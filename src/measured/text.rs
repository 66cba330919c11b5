//! Helpers shared by the text readers ([`csv`](super::csv), [`astm`](super::astm),
//! [`queries`](super::queries), [`crate::colour::spd_csv`]): the one CSV
//! dialect, UTF-8 checking with a line number, number cells with range checks,
//! and lossless number formatting for the writers.
//!
//! # The CSV dialect (every CSV brdfkit reads)
//! - UTF-8; a leading byte-order mark is ignored;
//! - lines end with `\n` or `\r\n`;
//! - a line that is empty, only whitespace, or whose first non-blank
//!   character is `#` (a comment) is skipped, before the header as after it;
//!   line numbers in messages count every line of the file;
//! - cells are separated by `,` (no quoting) and trimmed of ASCII whitespace.

use crate::error::Position;
use crate::{Error, Result};
use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::path::Path;

/// The character that starts a comment line.
pub(crate) const COMMENT: u8 = b'#';

/// `text` without a leading UTF-8 byte-order mark.
#[must_use]
pub(crate) fn strip_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

/// True for a line the dialect skips: blank, or a `#` comment.
#[inline]
#[must_use]
pub(crate) fn is_skipped(line: &str) -> bool {
    let t = line.trim_ascii_start();
    t.is_empty() || t.as_bytes()[0] == COMMENT
}

/// The records of `text` (BOM stripped): `(1-based line number, line)` for
/// every line that is not skipped, without its line end.
pub(crate) fn records(text: &str) -> impl Iterator<Item = (usize, &str)> {
    strip_bom(text)
        .split('\n')
        .enumerate()
        .map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)))
        .filter(|(_, l)| !is_skipped(l))
}

/// The cells of a record, trimmed of ASCII whitespace.
pub(crate) fn cells(line: &str) -> impl Iterator<Item = &str> {
    line.split(',').map(str::trim_ascii)
}

/// What a numeric cell holds, and so which range it must lie in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    /// A polar angle θ: [0, π/2] in radians, or [0, 90] when `deg`.
    Theta {
        /// The cell is in degrees (a `*_deg` column).
        deg: bool,
    },
    /// An azimuth φ: [−2π, 2π] in radians ([−360, 360] when `deg`), so
    /// both [0, 2π) and (−π, π] conventions are accepted.
    Phi {
        /// The cell is in degrees (a `*_deg` column).
        deg: bool,
    },
    /// A polar angle of a query: [0, π] in radians, or [0, 180] when `deg`
    /// (directions below the horizon evaluate to 0).
    QueryTheta {
        /// The cell is in degrees (a `*_deg` column).
        deg: bool,
    },
    /// A BRDF value: finite and ≥ 0.
    Value,
    /// A wavelength in nm: finite and > 0.
    Lambda,
    /// A weight: finite and ≥ 0.
    Weight,
}

/// The text of `bytes` (a leading UTF-8 byte-order mark removed), or a parse
/// error naming the line and byte column of the first invalid UTF-8 sequence.
pub(crate) fn as_utf8<'a>(bytes: &'a [u8], path: &Path) -> Result<&'a str> {
    // Stripped here as bytes (so error offsets stay right) and by `records`.
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    std::str::from_utf8(bytes).map_err(|e| {
        let at = e.valid_up_to();
        let before = &bytes[..at];
        let line = 1 + before.iter().filter(|&&b| b == b'\n').count();
        let line_start = before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |p| p + 1);
        Error::parse(
            path,
            Position::Line { line, column: None },
            format!(
                "invalid UTF-8 at byte {} of the line (byte offset {at} of the file): \
                 a text table must be UTF-8",
                at - line_start + 1
            ),
        )
    })
}

/// A parse error at `line` (1-based), in the column `column` when known.
pub(crate) fn line_error(
    path: &Path,
    line: usize,
    column: Option<&str>,
    reason: impl Into<String>,
) -> Error {
    Error::parse(
        path,
        Position::Line {
            line,
            column: column.map(str::to_string),
        },
        reason,
    )
}

/// A cell quoted as [`quote`] does, formatted lazily (no allocation on the
/// path where the cell is fine).
struct Quoted<'a>(&'a str);

impl std::fmt::Display for Quoted<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&quote(self.0))
    }
}

/// At most 40 characters of `s`, for messages that quote a cell.
pub(crate) fn quote(s: &str) -> String {
    let mut out: String = s.chars().take(40).collect();
    if out.len() < s.len() {
        out.push('…');
    }
    out
}

/// Parses one numeric cell of kind `kind`: ASCII whitespace around it is
/// ignored; it must be a finite number in the kind's range. Degrees are
/// converted to radians (90° gives exactly π/2). The error is the reason only;
/// the caller adds path, line and column.
#[inline]
pub(crate) fn parse_cell(field: &str, kind: Kind) -> std::result::Result<f64, String> {
    let t = field.trim_ascii();
    if t.is_empty() {
        return Err("empty cell (expected a number)".into());
    }
    let v: f64 = match t.parse() {
        Ok(v) => v,
        Err(_) => return Err(format!("`{}` is not a number", quote(t))),
    };
    if !v.is_finite() {
        return Err(format!("`{}` is not a finite number", quote(t)));
    }
    // Messages quote the cell as written (never 300 digits of a huge
    // number); formatted only when a message is made.
    let q = Quoted(t);
    match kind {
        Kind::Theta { deg: false } => {
            if !(0.0..=FRAC_PI_2).contains(&v) {
                return Err(format!(
                    "polar angle {q} rad is outside [0, π/2] (measured tables hold only \
                     directions above the surface)"
                ));
            }
            Ok(v)
        }
        Kind::Theta { deg: true } => {
            if !(0.0..=90.0).contains(&v) {
                return Err(format!("polar angle {q}° is outside [0°, 90°]"));
            }
            Ok(v.to_radians().min(FRAC_PI_2))
        }
        Kind::QueryTheta { deg: false } => {
            if !(0.0..=PI).contains(&v) {
                return Err(format!("polar angle {q} rad is outside [0, π]"));
            }
            Ok(v)
        }
        Kind::QueryTheta { deg: true } => {
            if !(0.0..=180.0).contains(&v) {
                return Err(format!("polar angle {q}° is outside [0°, 180°]"));
            }
            Ok(v.to_radians().min(PI))
        }
        Kind::Phi { deg: false } => {
            if v.abs() > TAU {
                return Err(format!("azimuth {q} rad is outside [−2π, 2π]"));
            }
            Ok(v)
        }
        Kind::Phi { deg: true } => {
            if v.abs() > 360.0 {
                return Err(format!("azimuth {q}° is outside [−360°, 360°]"));
            }
            Ok(v.to_radians())
        }
        Kind::Value => {
            if v < 0.0 {
                return Err(format!("negative BRDF value {q} (values must be ≥ 0)"));
            }
            Ok(v)
        }
        Kind::Lambda => {
            if v <= 0.0 {
                return Err(format!("wavelength {q} nm is not positive"));
            }
            Ok(v)
        }
        Kind::Weight => {
            if v < 0.0 {
                return Err(format!("negative weight {q} (weights must be ≥ 0)"));
            }
            Ok(v)
        }
    }
}

/// Writes `v` so that parsing it gives back exactly the same `f64`: Rust's
/// shortest round-trip formatting, plain (`0.125`) for 1e-5 ≤ |v| < 1e16 and
/// zero, scientific (`1.5e-7`) otherwise, so tiny and huge values stay short.
pub(crate) fn write_f64(out: &mut String, v: f64) {
    use std::fmt::Write;
    let a = v.abs();
    // Writing to a String cannot fail.
    let _ = if a == 0.0 || (1e-5..1e16).contains(&a) {
        write!(out, "{v}")
    } else {
        write!(out, "{v:e}")
    };
}

/// True when `l` is finite and strictly increasing (the wavelength lists of
/// spectral tables must be, as [`crate::Spectrum::sampled`] requires).
pub(crate) fn strictly_increasing(l: &[f64]) -> bool {
    l.iter().all(|x| x.is_finite()) && l.windows(2).all(|w| w[1] > w[0])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells() {
        assert_eq!(parse_cell(" 0.5 ", Kind::Value), Ok(0.5));
        assert_eq!(parse_cell("90", Kind::Theta { deg: true }), Ok(FRAC_PI_2));
        assert!(parse_cell("1.6", Kind::Theta { deg: false }).is_err());
        assert!(parse_cell("-0.1", Kind::Theta { deg: false }).is_err());
        assert!(parse_cell("NaN", Kind::Value)
            .unwrap_err()
            .contains("finite"));
        assert!(parse_cell("inf", Kind::Phi { deg: false }).is_err());
        assert!(parse_cell("-1", Kind::Value)
            .unwrap_err()
            .contains("negative"));
        assert!(parse_cell("abc", Kind::Value)
            .unwrap_err()
            .contains("not a number"));
        assert!(parse_cell("", Kind::Value).unwrap_err().contains("empty"));
        assert!(parse_cell("0", Kind::Lambda).is_err());
    }

    #[test]
    fn angle_ranges_and_short_messages() {
        let e = parse_cell("1e300", Kind::Phi { deg: false }).unwrap_err();
        assert!(e.contains("1e300") && e.len() < 80, "{e}");
        assert!(parse_cell("-6.283", Kind::Phi { deg: false }).is_ok());
        assert!(parse_cell("7", Kind::Phi { deg: false }).is_err());
        assert!(parse_cell("-180", Kind::Phi { deg: true }).is_ok());
        assert!(parse_cell("361", Kind::Phi { deg: true }).is_err());
        let e = parse_cell("1e300", Kind::Theta { deg: false }).unwrap_err();
        assert!(e.len() < 120, "{e}");
        let e = parse_cell("200", Kind::QueryTheta { deg: true }).unwrap_err();
        assert!(e.contains("200°") && e.contains("180°"), "{e}");
        assert!(parse_cell("3.1", Kind::QueryTheta { deg: false }).is_ok());
    }

    #[test]
    fn dialect() {
        let t = "\u{feff}# comment\n\n  # indented comment\r\na, b ,c\r\n \t\n1,2,3";
        let r: Vec<_> = records(t).collect();
        assert_eq!(r, vec![(4, "a, b ,c"), (6, "1,2,3")]);
        assert_eq!(super::cells(r[0].1).collect::<Vec<_>>(), ["a", "b", "c"]);
        assert!(is_skipped("   "));
        assert!(is_skipped(" #x"));
        assert!(!is_skipped("x#"));
    }

    #[test]
    fn formatting_round_trips() {
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        for _ in 0..20_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let v = f64::from_bits(state);
            if !v.is_finite() {
                continue;
            }
            let mut s = String::new();
            write_f64(&mut s, v);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
        }
        let mut s = String::new();
        write_f64(&mut s, 0.1);
        assert_eq!(s, "0.1");
    }

    #[test]
    fn utf8_error_names_line() {
        let e = as_utf8(b"a,b\n1,2\n3,\xff\n", Path::new("x.csv")).unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("x.csv") && m.contains("line 3") && m.contains("UTF-8"),
            "{m}"
        );
    }
}
