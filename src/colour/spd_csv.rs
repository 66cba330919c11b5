//! Reading a spectrum from CSV: a header `lambda_nm,value`, then one
//! `λ,value` row per sample, λ in nm strictly increasing.
//!
//! Blank lines and lines starting with `#` are skipped; cells may have
//! surrounding spaces; a UTF-8 byte-order mark and CRLF line ends are
//! accepted. Every error names the file and the 1-based line (and the column
//! where one cell is at fault).

use std::path::Path;

use crate::error::Position;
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
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut rows = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));

    let Some((hline, header)) = rows.next() else {
        return Err(Error::parse(
            path,
            Position::None,
            "empty file (expected the header `lambda_nm,value`)",
        ));
    };
    let cells: Vec<&str> = header.split(',').map(str::trim).collect();
    if cells != SPECTRUM_CSV_HEADER {
        return Err(at(
            hline,
            None,
            format!("expected the header `lambda_nm,value`, found `{header}`"),
        ));
    }

    let mut out: Vec<(f64, f64)> = Vec::new();
    for (line, row) in rows {
        let cells: Vec<&str> = row.split(',').map(str::trim).collect();
        if cells.len() != 2 {
            return Err(at(
                line,
                None,
                format!("expected 2 cells (lambda_nm,value), found {}", cells.len()),
            ));
        }
        let mut nums = [0.0; 2];
        for (k, (cell, name)) in cells.iter().zip(SPECTRUM_CSV_HEADER).enumerate() {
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
        if l <= 0.0 {
            return Err(at(
                line,
                Some("lambda_nm"),
                format!("wavelength {l} nm is not positive"),
            ));
        }
        if let Some(&(prev, _)) = out.last() {
            if l <= prev {
                return Err(at(
                    line,
                    Some("lambda_nm"),
                    format!("wavelength {l} nm is not greater than the previous row's {prev} nm"),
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
    }
}
