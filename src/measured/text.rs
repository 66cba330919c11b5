//! Helpers shared by the text readers ([`csv`](super::csv), [`astm`](super::astm)):
//! UTF-8 checking with a line number, number cells with range checks, and
//! lossless number formatting for the writers.

use crate::error::Position;
use crate::{Error, Result};
use std::f64::consts::FRAC_PI_2;
use std::path::Path;

/// What a numeric cell holds, and so which range it must lie in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    /// A polar angle θ: [0, π/2] in radians, or [0, 90] when `deg`.
    Theta {
        /// The cell is in degrees (a `*_deg` column).
        deg: bool,
    },
    /// An azimuth φ: any finite value, radians or degrees.
    Phi {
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
    match kind {
        Kind::Theta { deg: false } => {
            if !(0.0..=FRAC_PI_2).contains(&v) {
                return Err(format!(
                    "polar angle {v} rad is outside [0, π/2] (measured tables hold only \
                     directions above the surface)"
                ));
            }
            Ok(v)
        }
        Kind::Theta { deg: true } => {
            if !(0.0..=90.0).contains(&v) {
                return Err(format!("polar angle {v}° is outside [0°, 90°]"));
            }
            Ok(v.to_radians().min(FRAC_PI_2))
        }
        Kind::Phi { deg: false } => Ok(v),
        Kind::Phi { deg: true } => Ok(v.to_radians()),
        Kind::Value => {
            if v < 0.0 {
                return Err(format!("negative BRDF value {v} (values must be ≥ 0)"));
            }
            Ok(v)
        }
        Kind::Lambda => {
            if v <= 0.0 {
                return Err(format!("wavelength {v} nm is not positive"));
            }
            Ok(v)
        }
        Kind::Weight => {
            if v < 0.0 {
                return Err(format!("negative weight {v} (weights must be ≥ 0)"));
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
