//! Reading a spectrum from CSV: a header `lambda_nm,value`, then one
//! `λ,value` row per sample, λ in nm strictly increasing.
//!
//! The dialect is that of every brdfkit CSV (one tokenizer,
//! `measured::text`): blank lines and `#` comment lines are skipped; cells
//! may have surrounding spaces; a UTF-8 byte-order mark and CRLF line ends
//! are accepted. Values are ≥ 0 (a light's power and a reflectance cannot be
//! negative). Every error names the file and the 1-based line (and the column
//! where one cell is at fault).

use std::path::Path;

use crate::error::Position;
use crate::measured::text::{cells, records};
use crate::{Error, Result};

/// The header a spectrum CSV must start with.
pub const SPECTRUM_CSV_HEADER: [&str; 2] = ["lambda_nm", "value"];

/// Parses spectrum CSV text; `path` only names the source in errors.
///
/// Errors (each with `path` and line): no header or a different one, a row
/// without exactly two cells, a cell that is not a number, a NaN or infinite
/// cell, λ ≤ 0, λ not greater than the previous row's, fewer than two rows.
pub fn parse_spectrum_csv(text: &str, path: &Path) -> Result<Vec<(f64, f64)>> {
    let at = |line: usize, column: Option<&str>, reason: String| {
        Error::parse(
            path,
            Position::Line {
                line,
                column: column.map(str::to_owned),
            },
            reason,
        )
    };
    let mut rows = records(text);

    let Some((hline, header)) = rows.next() else {
        return Err(Error::parse(
            path,
            Position::None,
            "empty file (expected the header `lambda_nm,value`)",
        ));
    };
    let head: Vec<&str> = cells(header).collect();
    if head != SPECTRUM_CSV_HEADER {
        return Err(at(
            hline,
            None,
            format!(
                "expected the header `lambda_nm,value`, found `{}`",
                crate::measured::text::quote(header.trim())
            ),
        ));
    }

    let mut out: Vec<(f64, f64)> = Vec::new();
    for (line, row) in rows {
        let row: Vec<&str> = cells(row).collect();
        if row.len() != 2 {
            return Err(at(
                line,
                None,
                format!("expected 2 cells (lambda_nm,value), found {}", row.len()),
            ));
        }
        let mut nums = [0.0; 2];
        for (k, (cell, name)) in row.iter().zip(SPECTRUM_CSV_HEADER).enumerate() {
            let v: f64 = cell
                .parse()
                .map_err(|_| at(line, Some(name), format!("`{cell}` is not a number")))?;
            if !v.is_finite() {
                return Err(at(
                    line,
                    Some(name),
                    format!("`{cell}` is not a finite number"),
                ));
            }
            nums[k] = v;
        }
        let [l, v] = nums;
        let num = crate::measured::format_number;
        if l <= 0.0 {
            return Err(at(
                line,
                Some("lambda_nm"),
                format!("wavelength {} nm is not positive", num(l)),
            ));
        }
        if v < 0.0 {
            return Err(at(
                line,
                Some("value"),
                format!(
                    "negative value {} (a spectrum's power or reflectance is ≥ 0)",
                    num(v)
                ),
            ));
        }
        if let Some(&(prev, _)) = out.last() {
            if l <= prev {
                return Err(at(
                    line,
                    Some("lambda_nm"),
                    format!(
                        "wavelength {} nm is not greater than the previous row's {} nm",
                        num(l),
                        num(prev)
                    ),
                ));
            }
        }
        out.push((l, v));
    }
    if out.len() < 2 {
        return Err(Error::parse(
            path,
            Position::None,
            format!("a spectrum needs at least 2 rows, found {}", out.len()),
        ));
    }
    Ok(out)
}

/// Reads and parses a spectrum CSV file (see [`parse_spectrum_csv`]); a file
/// that cannot be read gives [`Error::Io`] naming it.
pub fn read_spectrum_csv(path: &Path) -> Result<Vec<(f64, f64)>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse_spectrum_csv(&text, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<Vec<(f64, f64)>> {
        parse_spectrum_csv(s, Path::new("t.csv"))
    }

    #[test]
    fn good() {
        let s = "\u{feff}# comment\nlambda_nm, value\r\n400, 0.1\r\n\n500,0.5\n";
        assert_eq!(parse(s).unwrap(), vec![(400.0, 0.1), (500.0, 0.5)]);
    }

    #[test]
    fn bad() {
        let e = |s: &str| parse(s).unwrap_err().to_string();
        assert_eq!(
            e(""),
            "t.csv: empty file (expected the header `lambda_nm,value`)"
        );
        assert!(e("wl,v\n400,1\n").starts_with("t.csv, line 1: expected the header"));
        assert_eq!(
            e("lambda_nm,value\n400,1\n500,abc\n"),
            "t.csv, line 3, column value: `abc` is not a number"
        );
        assert_eq!(
            e("lambda_nm,value\n400,NaN\n"),
            "t.csv, line 2, column value: `NaN` is not a finite number"
        );
        assert!(
            e("lambda_nm,value\n400,1\n400,2\n").starts_with("t.csv, line 3, column lambda_nm:")
        );
        assert!(e("lambda_nm,value\n400,1,2\n").starts_with("t.csv, line 2: expected 2 cells"));
        assert!(e("lambda_nm,value\n400,1\n").contains("at least 2 rows"));
        assert!(e("lambda_nm,value\n-4,1\n0,1\n").contains("not positive"));
        assert_eq!(
            e("lambda_nm,value\n400,0.5\n500,-0.1\n"),
            "t.csv, line 3, column value: negative value -0.1 (a spectrum's power or \
             reflectance is ≥ 0)"
        );
        // The shared dialect: an indented comment is a comment here too.
        assert_eq!(
            parse("lambda_nm,value\n  # note\n400,1\n500,2\n")
                .unwrap()
                .len(),
            2
        );
    }
}
