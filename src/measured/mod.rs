//! Measured data: sample tables, tabulated BRDFs and file formats.
//!
//! | format | module | reads as |
//! | --- | --- | --- |
//! | MERL `.binary` (Matusik et al. 2003) | [`merl`] | [`merl::MerlTable`] → RGB [`SampleSet`], [`merl::MerlBrdf`] |
//! | ASTM E1392 text (Cornell/Kodak gonioreflectometer) | [`astm`] | spectral (or mono/RGB) [`SampleSet`] |
//! | CSV (DESIGN §6) | [`csv`] | mono, RGB or spectral [`SampleSet`] |
//! | OpenEXR, MERL layout (feature `exr`) | `exr` | [`merl::MerlTable`] |
//! | RGL `.bsdf` (Dupuy & Jakob 2018; Mitsuba 3 tensor file) | [`rgl`] | [`rgl::RglTable`] → RGB or spectral [`SampleSet`], [`Brdf`] |
//! | UTIA `.bin` (Filip & Vávra 2014; headerless f64 table) | [`utia`] | [`utia::UtiaTable`] → RGB [`SampleSet`], [`Brdf`] |
//!
//! [`load_samples`] and [`load_brdf`] pick the format by content and
//! extension ([`detect_format`]). They read their input once, into memory,
//! so pipes and `/dev/stdin` work, and `-` names standard input;
//! [`load_samples_from_bytes`] and [`load_brdf_from_bytes`] take the bytes.

pub mod astm;
pub mod csv;
#[cfg(feature = "exr")]
pub mod exr;
pub mod merl;
pub mod nearest;
pub mod queries;
pub mod rgl;
pub mod samples;
pub(crate) mod text;
pub mod utia;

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
    /// UTIA `.bin` (headerless f64 table).
    Utia,
}

impl Format {
    /// The format's name: `merl`, `astm`, `csv`, `exr`, `rgl`, `utia`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Format::Merl => "merl",
            Format::Astm => "astm",
            Format::Csv => "csv",
            Format::Exr => "exr",
            Format::Rgl => "rgl",
            Format::Utia => "utia",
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
/// 1. content: the EXR magic 0x762f3101 → EXR; `tensor_file\0` → RGL; the
///    MERL dims (90, 90, 180) as three little-endian `i32` → MERL; an ASTM
///    E1392 header (a `NUM_POINTS n` and a `VARS …` line among the first
///    lines, before any data) → ASTM, whatever the extension;
/// 2. the extension (case-insensitive): `.binary` → MERL, `.astm` → ASTM,
///    `.csv` → CSV, `.exr` → EXR, `.bsdf` → RGL, `.bin` → UTIA (so a broken
///    `.binary` file gets the MERL reader's error, a `.bin` file of the
///    wrong length the UTIA reader's);
/// 3. text sniffing of the first non-blank line: a header name list with a
///    comma and without spaces inside names (`theta_i,phi_i,…`) → CSV; a
///    `KEY value` line (a key that starts with a letter or `_`, whitespace,
///    a value) → ASTM.
///
/// `None` when nothing matches. [`detect_format_sized`] also knows the
/// input's length, which recognises a UTIA table by its size.
#[must_use]
pub fn detect_format(path: &Path, head: &[u8]) -> Option<Format> {
    detect_format_sized(path, head, None)
}

/// [`detect_format`] for an input of `len` bytes (when known): between the
/// extension and the text sniffing, an input of exactly
/// [`utia::FILE_LEN`] bytes whose head is not text (it holds a NUL byte or
/// invalid UTF-8) is UTIA — a UTIA file has no header to recognise it by.
#[must_use]
pub fn detect_format_sized(path: &Path, head: &[u8], len: Option<u64>) -> Option<Format> {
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
    if looks_like_astm(head) {
        return Some(Format::Astm);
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
        Some("bin") => return Some(Format::Utia),
        _ => {}
    }
    if len == Some(utia::FILE_LEN as u64) && !looks_like_text(head) {
        return Some(Format::Utia);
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

/// True when `head` could be the start of a text file: no NUL byte, and
/// valid UTF-8 up to a character its end may cut.
fn looks_like_text(head: &[u8]) -> bool {
    if head.contains(&0) {
        return false;
    }
    match std::str::from_utf8(head) {
        Ok(_) => true,
        Err(e) => e.error_len().is_none(),
    }
}

/// True when the first lines of `head` are an ASTM E1392 header: `KEY value`
/// lines including `NUM_POINTS` and `VARS`, before the first line that does
/// not start with a letter.
fn looks_like_astm(head: &[u8]) -> bool {
    let head = &head[..head.len().min(1 << 16)];
    let text = String::from_utf8_lossy(head);
    let (mut num_points, mut vars) = (false, false);
    for line in text::records(&text).map(|(_, l)| l.trim()).take(200) {
        if !line.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
            break;
        }
        let key = line.split_ascii_whitespace().next().unwrap_or("");
        num_points |= key.eq_ignore_ascii_case("NUM_POINTS");
        vars |= key.eq_ignore_ascii_case("VARS");
        if num_points && vars {
            return true;
        }
    }
    false
}

/// The name that stands for standard input in paths: `-`.
pub const STDIN_PATH: &str = "-";

/// How errors name an input: `<stdin>` for `-`, else the path itself.
#[must_use]
pub fn display_path(path: &Path) -> std::path::PathBuf {
    if path.as_os_str() == STDIN_PATH {
        std::path::PathBuf::from("<stdin>")
    } else {
        path.to_path_buf()
    }
}

/// The whole content of the input `path`, read once (`-` is standard
/// input; pipes, FIFOs and `/dev/stdin` work, as they are never reopened).
///
/// # Errors
/// [`Error::Io`] naming the input.
pub fn read_input(path: &Path) -> Result<Vec<u8>> {
    if path.as_os_str() == STDIN_PATH {
        let mut bytes = Vec::new();
        std::io::stdin()
            .lock()
            .read_to_end(&mut bytes)
            .map_err(|e| Error::io(display_path(path), e))?;
        return Ok(bytes);
    }
    std::fs::read(path).map_err(|e| Error::io(path, e))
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
    let len = std::fs::metadata(path).ok().map(|m| m.len());
    detect_format_sized(path, &head, len).ok_or_else(|| unrecognised(path))
}

/// The format of an input from its bytes and its name (`bytes.len()` is
/// taken as the input's length, [`detect_format_sized`]).
///
/// # Errors
/// [`Error::Parse`] (byte offset 0) when the format is not recognised.
pub fn format_of_bytes(bytes: &[u8], path: &Path) -> Result<Format> {
    detect_format_sized(path, bytes, Some(bytes.len() as u64)).ok_or_else(|| unrecognised(path))
}

/// The error for an input whose format is not recognised.
fn unrecognised(path: &Path) -> Error {
    Error::parse(
        path,
        Position::Byte(0),
        "unrecognised format: not MERL .binary, ASTM E1392 text, CSV, OpenEXR, RGL .bsdf or \
         UTIA .bin (name the file .binary, .astm, .csv, .exr, .bsdf or .bin to choose)",
    )
}

/// Loads a measured sample table from `path`, whatever its format
/// ([`detect_format`]): MERL and EXR give RGB tables weighted by cell solid
/// angle ([`merl::MerlTable::to_samples`]), RGL and UTIA tables their nodes
/// weighted by their measure ([`rgl::RglTable::to_samples`],
/// [`utia::UtiaTable::to_samples`]), ASTM and CSV give their rows.
/// `opts.max_theta` drops samples with θi or θv beyond it.
///
/// # Errors
/// [`Error::Io`], or the reader's [`Error::Parse`] naming the file and the
/// position; an unrecognised format is a parse error at byte offset 0. An EXR
/// without the `exr` feature is an [`Error::Data`].
pub fn load_samples(path: &Path, opts: &LoadOptions) -> Result<SampleSet> {
    let bytes = read_input(path)?;
    load_samples_from_bytes(&bytes, path, opts)
}

/// [`load_samples`] on the bytes of an input already in memory (a pipe's
/// content, an embedded fixture); `path` names it in errors and its extension
/// helps [`detect_format`]. `-` is shown as `<stdin>`.
///
/// ```
/// let csv = b"theta_i,phi_i,theta_v,phi_v,value\n0.1,0,0.2,3,0.5\n";
/// let opts = brdfkit::measured::LoadOptions::default();
/// let s = brdfkit::measured::load_samples_from_bytes(csv, "-".as_ref(), &opts).unwrap();
/// assert_eq!(s.len(), 1);
/// ```
///
/// # Errors
/// As [`load_samples`]; an EXR that is not a file on disk (a pipe) is an
/// [`Error::Data`] (the EXR reader needs a seekable file).
pub fn load_samples_from_bytes(bytes: &[u8], path: &Path, opts: &LoadOptions) -> Result<SampleSet> {
    let cut = |s: SampleSet| match opts.max_theta {
        Some(t) => s.with_max_theta(t),
        None => s,
    };
    let name = display_path(path);
    match format_of_bytes(bytes, &name)? {
        Format::Merl => merl::MerlTable::from_bytes(bytes, &name)?
            .to_samples_with(opts.max_theta, opts.merl_cell),
        Format::Astm => Ok(cut(astm::parse(bytes, &name)?.samples)),
        Format::Csv => Ok(cut(csv::parse(bytes, &name)?)),
        Format::Exr => exr_from_disk(path)?.to_samples_with(opts.max_theta, opts.merl_cell),
        Format::Rgl => Ok(cut(rgl::RglTable::from_bytes(bytes, &name)?.to_samples()?)),
        Format::Utia => Ok(cut(utia::UtiaTable::from_bytes(bytes, &name)?.to_samples()?)),
    }
}

/// An EXR table read again from `path`, which must be a regular file.
fn exr_from_disk(path: &Path) -> Result<merl::MerlTable> {
    let regular =
        path.as_os_str() != STDIN_PATH && std::fs::metadata(path).is_ok_and(|m| m.is_file());
    if !regular {
        return Err(Error::Data(format!(
            "{}: an OpenEXR table must be read from a regular file, not a pipe",
            display_path(path).display()
        )));
    }
    load_exr_table(path)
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
/// EXR tables as [`merl::MerlBrdf`] with trilinear lookup; RGL and UTIA tables
/// as [`rgl::RglTable`] and [`utia::UtiaTable`] (their own lookups); ASTM and CSV tables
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
    let bytes = read_input(path)?;
    load_brdf_from_bytes(&bytes, path, opts)
}

/// [`load_brdf_with`] on the bytes of an input already in memory (as
/// [`load_samples_from_bytes`]).
///
/// # Errors
/// As [`load_samples_from_bytes`].
pub fn load_brdf_from_bytes(
    bytes: &[u8],
    path: &Path,
    opts: &LoadOptions,
) -> Result<Box<dyn Brdf>> {
    let name = display_path(path);
    let table = match format_of_bytes(bytes, &name)? {
        Format::Merl => merl::MerlTable::from_bytes(bytes, &name)?,
        Format::Exr => exr_from_disk(path)?,
        Format::Rgl => return Ok(Box::new(rgl::RglTable::from_bytes(bytes, &name)?)),
        Format::Utia => return Ok(Box::new(utia::UtiaTable::from_bytes(bytes, &name)?)),
        Format::Astm | Format::Csv => {
            let s = load_samples_from_bytes(bytes, path, &LoadOptions::default())?;
            // Both readers reject tables without rows.
            let b = nearest::NearestSampleBrdf::new(s)
                .ok_or_else(|| Error::Data(format!("{}: no samples", name.display())))?;
            return Ok(Box::new(b));
        }
    };
    Ok(Box::new(merl::MerlBrdf::with_cell(
        table,
        merl::Interpolation::Trilinear,
        opts.merl_cell,
    )))
}

/// Little-endian f64 values of `data` (a trailing partial value is ignored:
/// the binary readers check lengths first), as MERL and UTIA store them.
pub(crate) fn le_f64s(data: &[u8]) -> Vec<f64> {
    data.chunks_exact(8)
        .map(|c| {
            let mut b = [0u8; 8];
            b.copy_from_slice(c);
            f64::from_le_bytes(b)
        })
        .collect()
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn astm_is_detected_by_content_whatever_the_name() {
        let head =
            b"SAMPLE_NAME x\nNUM_POINTS 1\nVARS theta_i,phi_i,theta_s,phi_s,value\n\n0 0 0 0 1\n";
        for name in ["a.csv", "a.txt", "a", "-"] {
            assert_eq!(
                detect_format(Path::new(name), head),
                Some(Format::Astm),
                "{name}"
            );
        }
        let csv = b"theta_i,phi_i,theta_v,phi_v,value\n0,0,0,0,1\n";
        assert_eq!(detect_format(Path::new("a.astm"), csv), Some(Format::Astm));
        assert_eq!(detect_format(Path::new("-"), csv), Some(Format::Csv));
    }
}
