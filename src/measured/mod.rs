//! Measured data: sample tables, tabulated BRDFs and file formats.
//!
//! | format | module | reads as |
//! | --- | --- | --- |
//! | MERL `.binary` (Matusik et al. 2003) | [`merl`] | [`merl::MerlTable`] → RGB [`SampleSet`], [`merl::MerlBrdf`] |
//! | ASTM E1392 text (Cornell/Kodak gonioreflectometer) | [`astm`] | spectral (or mono/RGB) [`SampleSet`] |
//! | CSV (DESIGN §6) | [`csv`] | mono, RGB or spectral [`SampleSet`] |
//! | OpenEXR, MERL layout (feature `exr`) | `exr` | [`merl::MerlTable`] |
//! | RGL `.bsdf` (Dupuy & Jakob 2018; Mitsuba 3 tensor file) | [`rgl`] | [`rgl::RglTable`] → RGB or spectral [`SampleSet`], [`Brdf`] |
//!
//! [`load_samples`] and [`load_brdf`] pick the format by content and
//! extension ([`detect_format`]).

pub mod astm;
pub mod csv;
#[cfg(feature = "exr")]
pub mod exr;
pub mod merl;
pub mod nearest;
pub mod queries;
pub mod rgl;
pub mod samples;
mod text;

use crate::brdf::Brdf;
use crate::error::Position;
use crate::{Error, Result, SampleSet};
use std::io::Read;
use std::path::Path;

/// The file formats brdfkit reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    /// MERL `.binary`.
    Merl,
    /// ASTM E1392 text.
    Astm,
    /// CSV (DESIGN §6).
    Csv,
    /// OpenEXR, MERL layout.
    Exr,
    /// RGL `.bsdf` (Mitsuba 3 tensor file).
    Rgl,
}

impl Format {
    /// The format's name: `merl`, `astm`, `csv`, `exr`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Format::Merl => "merl",
            Format::Astm => "astm",
            Format::Csv => "csv",
            Format::Exr => "exr",
            Format::Rgl => "rgl",
        }
    }
}

/// The OpenEXR magic number 0x762f3101, as its little-endian file bytes.
pub const EXR_MAGIC: [u8; 4] = [0x76, 0x2f, 0x31, 0x01];

/// Options of [`load_samples`] and [`load_brdf_with`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LoadOptions {
    /// Drop samples with θi or θv greater than this (radians); Ngan et al.
    /// (2005) used 80°.
    pub max_theta: Option<f64>,
    /// Where a MERL (or MERL-layout EXR) cell stands: its lower edge (the
    /// default, DESIGN §6) or its centre.
    pub merl_cell: merl::MerlCell,
}

/// The format of a file from its first bytes `head` and its name, in this
/// order:
/// 1. content magic: the EXR magic 0x762f3101 → EXR; `tensor_file\0` →
///    RGL; the MERL dims
///    (90, 90, 180) as three little-endian `i32` → MERL;
/// 2. the extension (case-insensitive): `.binary` → MERL, `.astm` → ASTM,
///    `.csv` → CSV, `.exr` → EXR, `.bsdf` → RGL (so a broken `.binary` file gets the MERL
///    reader's error);
/// 3. text sniffing of the first non-blank line: a header name list with a
///    comma and without spaces inside names (`theta_i,phi_i,…`) → CSV; a
///    `KEY value` line (a key that starts with a letter or `_`, whitespace,
///    a value) → ASTM.
///
/// `None` when nothing matches.
#[must_use]
pub fn detect_format(path: &Path, head: &[u8]) -> Option<Format> {
    if head.starts_with(&EXR_MAGIC) {
        return Some(Format::Exr);
    }
    if head.starts_with(rgl::MAGIC) {
        return Some(Format::Rgl);
    }
    let merl_dims: Vec<u8> = [90i32, 90, 180]
        .iter()
        .flat_map(|d| d.to_le_bytes())
        .collect();
    if head.starts_with(&merl_dims) {
        return Some(Format::Merl);
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("binary") => return Some(Format::Merl),
        Some("astm") => return Some(Format::Astm),
        Some("csv") => return Some(Format::Csv),
        Some("exr") => return Some(Format::Exr),
        Some("bsdf") => return Some(Format::Rgl),
        _ => {}
    }
    let text = String::from_utf8_lossy(head);
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let first = text.lines().map(str::trim).find(|l| !l.is_empty())?;
    let key_start = first.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_');
    if first.contains(',')
        && first
            .split(',')
            .all(|f| !f.trim().contains(char::is_whitespace))
    {
        return Some(Format::Csv);
    }
    if key_start {
        let mut parts = first.splitn(2, char::is_whitespace);
        let key = parts.next().unwrap_or("");
        if !key.contains(',') && parts.next().is_some_and(|v| !v.trim().is_empty()) {
            return Some(Format::Astm);
        }
    }
    None
}

/// The first up-to-4096 bytes of `path`, for [`detect_format`].
fn head_of(path: &Path) -> Result<Vec<u8>> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut head = Vec::with_capacity(4096);
    file.take(4096)
        .read_to_end(&mut head)
        .map_err(|e| Error::io(path, e))?;
    Ok(head)
}

/// The format of the file `path` ([`detect_format`] on its first bytes).
///
/// # Errors
/// [`Error::Io`] when it cannot be read; [`Error::Parse`] (byte offset 0) when
/// the format is not recognised.
pub fn format_of(path: &Path) -> Result<Format> {
    let head = head_of(path)?;
    detect_format(path, &head).ok_or_else(|| {
        Error::parse(
            path,
            Position::Byte(0),
            "unrecognised format: not MERL .binary, ASTM E1392 text, CSV, OpenEXR or RGL \
             .bsdf (name the file .binary, .astm, .csv, .exr or .bsdf to choose)",
        )
    })
}

/// Loads a measured sample table from `path`, whatever its format
/// ([`detect_format`]): MERL and EXR give RGB tables weighted by cell solid
/// angle ([`merl::MerlTable::to_samples`]), ASTM and CSV give their rows.
/// `opts.max_theta` drops samples with θi or θv beyond it.
///
/// # Errors
/// [`Error::Io`], or the reader's [`Error::Parse`] naming the file and the
/// position; an unrecognised format is a parse error at byte offset 0. An EXR
/// without the `exr` feature is an [`Error::Data`].
pub fn load_samples(path: &Path, opts: &LoadOptions) -> Result<SampleSet> {
    let cut = |s: SampleSet| match opts.max_theta {
        Some(t) => s.with_max_theta(t),
        None => s,
    };
    match format_of(path)? {
        Format::Merl => {
            merl::MerlTable::read(path)?.to_samples_with(opts.max_theta, opts.merl_cell)
        }
        Format::Astm => Ok(cut(astm::read(path)?.samples)),
        Format::Csv => Ok(cut(csv::read(path)?)),
        Format::Exr => load_exr_table(path)?.to_samples_with(opts.max_theta, opts.merl_cell),
        Format::Rgl => Ok(cut(rgl::RglTable::read(path)?.to_samples()?)),
    }
}

#[cfg(feature = "exr")]
fn load_exr_table(path: &Path) -> Result<merl::MerlTable> {
    exr::read_merl_exr(path)
}

#[cfg(not(feature = "exr"))]
fn load_exr_table(path: &Path) -> Result<merl::MerlTable> {
    Err(Error::Data(format!(
        "{}: reading OpenEXR needs brdfkit's `exr` feature",
        path.display()
    )))
}

/// Loads a measured BRDF from `path` as a [`Brdf`] for comparison: MERL and
/// EXR tables as [`merl::MerlBrdf`] with trilinear lookup; ASTM and CSV tables
/// as [`nearest::NearestSampleBrdf`] (nearest measured pair, isotropic and
/// reciprocal; a linear scan per evaluation).
///
/// # Errors
/// As [`load_samples`].
pub fn load_brdf(path: &Path) -> Result<Box<dyn Brdf>> {
    load_brdf_with(path, &LoadOptions::default())
}

/// [`load_brdf`] with options: `opts.merl_cell` places a MERL table's
/// trilinear nodes; `opts.max_theta` is not used (a BRDF is evaluated where it
/// is asked).
///
/// # Errors
/// As [`load_samples`].
pub fn load_brdf_with(path: &Path, opts: &LoadOptions) -> Result<Box<dyn Brdf>> {
    let table = match format_of(path)? {
        Format::Merl => merl::MerlTable::read(path)?,
        Format::Exr => load_exr_table(path)?,
        Format::Rgl => return Ok(Box::new(rgl::RglTable::read(path)?)),
        Format::Astm | Format::Csv => {
            let s = load_samples(path, &LoadOptions::default())?;
            // Both readers reject tables without rows.
            let b = nearest::NearestSampleBrdf::new(s)
                .ok_or_else(|| Error::Data(format!("{}: no samples", path.display())))?;
            return Ok(Box::new(b));
        }
    };
    Ok(Box::new(merl::MerlBrdf::with_cell(
        table,
        merl::Interpolation::Trilinear,
        opts.merl_cell,
    )))
}

/// A number as the writers print it: the shortest text that reads back to
/// the same f64, in exponent form outside [10⁻⁵, 10¹⁶).
///
/// ```
/// assert_eq!(brdfkit::measured::format_number(0.25), "0.25");
/// assert_eq!(brdfkit::measured::format_number(1e-300), "1e-300");
/// ```
#[must_use]
pub fn format_number(v: f64) -> String {
    let mut s = String::new();
    text::write_f64(&mut s, v);
    s
}
