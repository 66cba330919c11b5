//! Query tables for `brdfkit eval`: direction pairs without values.
//!
//! A CSV with a header naming `theta_i, phi_i, theta_v, phi_v` (radians) or
//! the same names with `_deg` (degrees), and optionally `lambda_nm`; other
//! columns are carried through untouched. Unlike a measured table, θ may be
//! anywhere in [0, π]: directions on or below the horizon evaluate to 0.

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

/// Reads a query CSV from `path`.
pub fn read(path: &Path) -> Result<Queries> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    parse(&bytes, path)
}

/// Parses a query CSV; `path` names the source in errors.
pub fn parse(bytes: &[u8], path: &Path) -> Result<Queries> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        Error::parse(
            path,
            Position::Byte(e.valid_up_to() as u64),
            "the file is not UTF-8 text",
        )
    })?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines
        .next()
        .ok_or_else(|| Error::parse(path, Position::None, "empty file: expected a header row"))?;
    let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
    let find = |name: &str| -> Result<(usize, f64)> {
        let deg = format!("{name}_deg");
        match (
            names.iter().position(|n| n == name),
            names.iter().position(|n| *n == deg),
        ) {
            (Some(_), Some(_)) => Err(Error::parse(
                path,
                Position::Line {
                    line: 1,
                    column: Some(name.into()),
                },
                format!("both `{name}` and `{deg}` given"),
            )),
            (Some(i), None) => Ok((i, 1.0)),
            (None, Some(i)) => Ok((i, std::f64::consts::PI / 180.0)),
            (None, None) => Err(Error::parse(
                path,
                Position::Line {
                    line: 1,
                    column: Some(name.into()),
                },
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
    let lam = names.iter().position(|n| n == "lambda_nm");
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            return Err(Error::parse(
                path,
                Position::Line {
                    line: 1,
                    column: Some(n.clone()),
                },
                "duplicate column",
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
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let at = |col: usize| Position::Line {
            line: ln + 1,
            column: Some(names[col].clone()),
        };
        if cells.len() != names.len() {
            return Err(Error::parse(
                path,
                Position::Line {
                    line: ln + 1,
                    column: None,
                },
                format!("{} fields, the header has {}", cells.len(), names.len()),
            ));
        }
        let num = |col: usize| -> Result<f64> {
            let v: f64 = cells[col].parse().map_err(|_| {
                Error::parse(path, at(col), format!("`{}` is not a number", cells[col]))
            })?;
            if !v.is_finite() {
                return Err(Error::parse(path, at(col), "not a finite number"));
            }
            Ok(v)
        };
        let mut v = [0.0; 4];
        for (j, (col, scale)) in cols.iter().enumerate() {
            v[j] = num(*col)? * scale;
        }
        for (j, t) in [(0, v[0]), (2, v[2])] {
            if !(0.0..=std::f64::consts::PI + 1e-12).contains(&t) {
                return Err(Error::parse(
                    path,
                    at(cols[j].0),
                    format!("θ = {t} rad is outside [0, π]"),
                ));
            }
        }
        q.theta_i.push(v[0]);
        q.phi_i.push(v[1]);
        q.theta_v.push(v[2]);
        q.phi_v.push(v[3]);
        if let (Some(l), Some(c)) = (q.lambda_nm.as_mut(), lam) {
            let x = num(c)?;
            if x <= 0.0 {
                return Err(Error::parse(path, at(c), "a wavelength must be > 0 nm"));
            }
            l.push(x);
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
