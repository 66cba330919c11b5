//! Query tables for `brdfkit eval`: direction pairs without values.
//!
//! A CSV (the dialect of every brdfkit CSV: BOM, blank and `#` comment lines
//! skipped) with a header naming `theta_i, phi_i, theta_v, phi_v` (radians)
//! or the same names with `_deg` (degrees), and optionally `lambda_nm`; other
//! columns are carried through untouched. Unlike a measured table, θ may be
//! anywhere in [0, π] (or [0°, 180°]): directions on or below the horizon
//! evaluate to 0. φ lies in [−2π, 2π] (or [−360°, 360°]).

use super::text::{as_utf8, cells, line_error, parse_cell, quote, records, Kind};
use crate::error::Position;
use crate::{Error, Result};
use std::path::Path;

/// Parsed queries; the original lines are kept for echoing.
#[derive(Debug, Clone, PartialEq)]
pub struct Queries {
    /// The header line, as read (trimmed of the line end).
    pub header: String,
    /// Each data line, as read.
    pub lines: Vec<String>,
    /// θi per query (radians).
    pub theta_i: Vec<f64>,
    /// φi per query.
    pub phi_i: Vec<f64>,
    /// θv per query.
    pub theta_v: Vec<f64>,
    /// φv per query.
    pub phi_v: Vec<f64>,
    /// λ per query, when the table has a `lambda_nm` column.
    pub lambda_nm: Option<Vec<f64>>,
}

impl Queries {
    /// Removes the columns named in `names` from the echoed header and lines
    /// (e.g. the `value` or `r, g, b` of an earlier evaluation, which `eval`
    /// replaces); returns the names that were removed, in header order.
    pub fn drop_columns(&mut self, names: &[&str]) -> Vec<String> {
        let head: Vec<&str> = cells(&self.header).collect();
        let drop: Vec<bool> = head.iter().map(|h| names.contains(h)).collect();
        if !drop.contains(&true) {
            return Vec::new();
        }
        let removed = head
            .iter()
            .zip(&drop)
            .filter(|(_, &d)| d)
            .map(|(h, _)| (*h).to_string())
            .collect();
        let keep = |line: &str| {
            line.split(',')
                .zip(&drop)
                .filter(|(_, &d)| !d)
                .map(|(c, _)| c)
                .collect::<Vec<_>>()
                .join(",")
        };
        self.header = keep(&self.header);
        for l in &mut self.lines {
            *l = keep(l);
        }
        removed
    }
}

/// Reads a query CSV from `path`; `-` reads standard input.
///
/// # Errors
/// [`Error::Io`] when it cannot be read, else as [`parse`].
pub fn read(path: &Path) -> Result<Queries> {
    let bytes = super::read_input(path)?;
    parse(&bytes, &super::display_path(path))
}

/// Parses a query CSV; `path` names the source in errors.
///
/// # Errors
/// [`Error::Parse`] naming the line and column: no header, a missing or
/// duplicate column, a row with the wrong number of fields, a cell that is not
/// a finite number, an angle outside its range, λ ≤ 0, invalid UTF-8.
pub fn parse(bytes: &[u8], path: &Path) -> Result<Queries> {
    let text = as_utf8(bytes, path)?;
    let mut lines = records(text);
    let (hline, header) = lines
        .next()
        .ok_or_else(|| Error::parse(path, Position::None, "empty file: expected a header row"))?;
    let names: Vec<String> = cells(header).map(str::to_string).collect();
    let find = |name: &str| -> Result<(usize, bool)> {
        let deg = format!("{name}_deg");
        match (
            names.iter().position(|n| n == name),
            names.iter().position(|n| *n == deg),
        ) {
            (Some(_), Some(_)) => Err(line_error(
                path,
                hline,
                Some(name),
                format!("both `{name}` and `{deg}` given"),
            )),
            (Some(i), None) => Ok((i, false)),
            (None, Some(i)) => Ok((i, true)),
            (None, None) => Err(line_error(
                path,
                hline,
                Some(name),
                format!("missing column `{name}` (or `{deg}`)"),
            )),
        }
    };
    let cols = [
        find("theta_i")?,
        find("phi_i")?,
        find("theta_v")?,
        find("phi_v")?,
    ];
    let kinds = [
        Kind::QueryTheta { deg: cols[0].1 },
        Kind::Phi { deg: cols[1].1 },
        Kind::QueryTheta { deg: cols[2].1 },
        Kind::Phi { deg: cols[3].1 },
    ];
    let lam = names.iter().position(|n| n == "lambda_nm");
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            return Err(line_error(
                path,
                hline,
                Some(n),
                format!("duplicate column `{}`", quote(n)),
            ));
        }
    }
    let mut q = Queries {
        header: header.trim_end().to_string(),
        lines: Vec::new(),
        theta_i: Vec::new(),
        phi_i: Vec::new(),
        theta_v: Vec::new(),
        phi_v: Vec::new(),
        lambda_nm: lam.map(|_| Vec::new()),
    };
    for (ln, line) in lines {
        let row: Vec<&str> = cells(line).collect();
        if row.len() != names.len() {
            return Err(line_error(
                path,
                ln,
                None,
                format!("{} fields, the header has {}", row.len(), names.len()),
            ));
        }
        let num = |col: usize, kind: Kind| -> Result<f64> {
            parse_cell(row[col], kind).map_err(|r| line_error(path, ln, Some(&names[col]), r))
        };
        let mut v = [0.0; 4];
        for (j, ((col, _), kind)) in cols.iter().zip(kinds).enumerate() {
            v[j] = num(*col, kind)?;
        }
        q.theta_i.push(v[0]);
        q.phi_i.push(v[1]);
        q.theta_v.push(v[2]);
        q.phi_v.push(v[3]);
        if let (Some(l), Some(c)) = (q.lambda_nm.as_mut(), lam) {
            l.push(num(c, Kind::Lambda)?);
        }
        q.lines.push(line.trim_end().to_string());
    }
    Ok(q)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_radians_and_degrees() {
        let q = parse(
            b"theta_i,phi_i,theta_v_deg,phi_v,id\n0.1,0,90,3.14,a\n",
            Path::new("q.csv"),
        )
        .unwrap();
        assert_eq!(q.theta_i, vec![0.1]);
        assert!((q.theta_v[0] - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert_eq!(q.lines, vec!["0.1,0,90,3.14,a"]);
    }

    #[test]
    fn dialect_and_ranges() {
        let q = parse(
            b"\xEF\xBB\xBF# queries\ntheta_i,phi_i,theta_v,phi_v\n# row\n0.1,0,0.2,3\n",
            Path::new("q.csv"),
        )
        .unwrap();
        assert_eq!(q.theta_i, vec![0.1]);
        assert_eq!(q.header, "theta_i,phi_i,theta_v,phi_v");
        let e = parse(
            b"theta_i,phi_i,theta_v,phi_v\n0.1,1e300,0.2,3\n",
            Path::new("q.csv"),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("line 2, column phi_i") && e.contains("1e300"),
            "{e}"
        );
        assert!(e.len() < 120, "{e}");
        // A degree column is reported in degrees.
        let e = parse(
            b"theta_i_deg,phi_i,theta_v,phi_v\n200,0,0.2,3\n",
            Path::new("q.csv"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("200°") && e.contains("theta_i_deg"), "{e}");
    }

    #[test]
    fn drops_result_columns() {
        let mut q = parse(
            b"theta_i,value,phi_i,theta_v,phi_v,id\n0.1,9,0,0.2,3,a\n",
            Path::new("q.csv"),
        )
        .unwrap();
        assert_eq!(q.drop_columns(&["value", "r", "g", "b"]), vec!["value"]);
        assert_eq!(q.header, "theta_i,phi_i,theta_v,phi_v,id");
        assert_eq!(q.lines, vec!["0.1,0,0.2,3,a"]);
    }

    #[test]
    fn errors_name_line_and_column() {
        let e = parse(
            b"theta_i,phi_i,theta_v,phi_v\n0.1,0,0.2,x\n",
            Path::new("q.csv"),
        )
        .unwrap_err();
        let s = e.to_string();
        assert!(
            s.contains("q.csv") && s.contains("line 2") && s.contains("phi_v"),
            "{s}"
        );
        let e = parse(b"theta_i,phi_i,theta_v\n", Path::new("q.csv")).unwrap_err();
        assert!(e.to_string().contains("phi_v"));
        let e = parse(
            b"theta_i,phi_i,theta_v,phi_v\n0.1,0,4,0\n",
            Path::new("q.csv"),
        )
        .unwrap_err();
        assert!(e.to_string().contains("theta_v"));
        assert!(parse(b"", Path::new("q.csv")).is_err());
        let e = parse(
            b"theta_i,phi_i,theta_v,phi_v\n0.1,0,0.2\n",
            Path::new("q.csv"),
        )
        .unwrap_err();
        assert!(e.to_string().contains("line 2"));
    }
}
