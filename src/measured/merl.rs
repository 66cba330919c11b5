//! The MERL BRDF database binary format (Matusik et al. 2003): reader, writer,
//! tabulated [`Brdf`] and conversion to a [`SampleSet`].
//!
//! # File layout (DESIGN §6)
//! | bytes | content |
//! | --- | --- |
//! | 0..12 | three little-endian `i32` dims: 90 (θh), 90 (θd), 180 (φd) |
//! | 12.. | 3 · 90 · 90 · 180 = 4 374 000 little-endian `f64`: all red, then all green, then all blue |
//!
//! The whole file is exactly [`FILE_LEN`] = 34 992 012 bytes. The value of
//! cell (i, j, k) of channel c is at index `c·CELLS + merl_index(i, j, k)` with
//! `merl_index(i, j, k) = k + 180·(j + 90·i)`, where for half/difference angles
//! (Rusinkiewicz 1998; [`HalfDiff`])
//! - θh index i = ⌊sqrt(θh / (π/2)) · 90⌋ (finer near the specular peak),
//! - θd index j = ⌊θd / (π/2) · 90⌋,
//! - φd index k = ⌊φd / π · 180⌋, after folding φd into [0, π) by reciprocity
//!   (swapping ωi and ωv adds π to φd),
//!
//! each clamped to its range. The BRDF in 1/sr is the stored value times the
//! channel's scale [`SCALE`] = (1/1500, 1.15/1500, 1.66/1500).
//!
//! **Missing samples**: every *negative* stored value marks a missing sample
//! (the database stores −1 below the horizon); there is no other use of
//! negative numbers, so a negative entry is never an error. −0.0 is a valid 0.
//! NaN and ±Inf are errors.
//!
//! # Cell positions and weights
//! A cell stands at its **lower edge** by default ([`MerlCell::LowerEdge`],
//! DESIGN §6): θh = (i/90)²·π/2, θd = j/90·π/2, φd = k/180·π, φh = 0
//! (isotropy) — the convention of every tool that maps a MERL index back to
//! angles (fastmerl, Dupuy's dj_brdf, bsdfbenchmark/bbm's `merl_linearizer`).
//! [`MerlCell::Centre`] puts it at its centre instead: θh = ((i + ½)/90)²·π/2,
//! θd = (j + ½)/90·π/2, φd = (k + ½)/180·π. Either way ωi = R_z(φh) R_y(θh)
//! d(θd, φd) and ωv is the mirror of ωi about h ([`HalfDiff::to_dirs`]).
//!
//! A cell's weight ([`cell_weight`]) is its exact measure in (ωi, ωv) space,
//! dωi dωv = 4 cos θd sin θd sin θh dθh dθd dφd dφh integrated over the cell
//! with φh over [0, 2π) — the same for either position:
//!
//! w(i, j) = 2π · (cos θh,lo − cos θh,hi) · 2 (sin²θd,hi − sin²θd,lo) · π/180,
//!
//! with the cell edges θh,lo = (i/90)²·π/2, θh,hi = ((i+1)/90)²·π/2 (the
//! non-uniform spacing), θd,lo = j/90·π/2, θd,hi = (j+1)/90·π/2. The weights of
//! all cells of the half domain sum to 4π².
//!
//! # Both halves of the domain
//! A MERL table stores φd ∈ [0, π) only, by reciprocity: each cell stands for
//! the pair (ωi, ωv) *and* the pair (ωv, ωi). [`MerlTable::to_samples`] emits
//! both rows, each with the cell's weight, so every metric integrates over all
//! (ωi, ωv) pairs exactly as over a full gonioreflectometer table (for the
//! `cosine` metric and a reciprocal model a cell contributes
//! w·(R − y)²·(cos²θi + cos²θv)).
//!
//! # Reading cost
//! [`MerlTable::read`] checks the 12-byte header against the file length before
//! allocating anything, reads the file once into memory and converts it with
//! `chunks_exact(8)` / `f64::from_le_bytes`.

use crate::brdf::{Brdf, DirectionPairs};
use crate::error::Position;
use crate::geometry::{dir_to_spherical, HalfDiff};
use crate::spectrum::{rgb_band, Channels, RGB_WAVELENGTHS_NM};
use crate::{Error, Result, SampleSet};
use glam::DVec3;
use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::io::Read;
use std::path::Path;

/// Number of θh cells.
pub const THETA_H_RES: usize = 90;
/// Number of θd cells.
pub const THETA_D_RES: usize = 90;
/// Number of φd cells (over [0, π)).
pub const PHI_D_RES: usize = 180;
/// Cells per channel: 90 · 90 · 180 = 1 458 000.
pub const CELLS: usize = THETA_H_RES * THETA_D_RES * PHI_D_RES;
/// Length of the header (three `i32`).
pub const HEADER_LEN: usize = 12;
/// Length of a MERL file: 12 + 3 · CELLS · 8 = 34 992 012 bytes.
pub const FILE_LEN: usize = HEADER_LEN + 3 * CELLS * 8;
/// Per-channel scale (red, green, blue): BRDF = stored value · scale.
pub const SCALE: [f64; 3] = [1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0];
/// The stored value [`MerlTable::tabulate`] writes for a missing cell.
pub const MISSING: f64 = -1.0;
/// A cell position counts as above the horizon when cos θ of both ωi and ωv
/// exceeds this. Lower edges put many cells exactly on the horizon
/// (θh + θd = 90°, e.g. θh index 30 = 10° with θd index 80), where the
/// computed cosine is rounding noise (≈ 1e-17) of either sign; such cells are
/// on the horizon, so missing (tabulated) or skipped (sample sets).
pub const HORIZON_Z: f64 = 1e-9;
/// The channel names of a MERL table, in file order.
pub const CHANNEL_NAMES: [&str; 3] = ["red", "green", "blue"];

/// Flat index of cell (θh index i, θd index j, φd index k) within a channel:
/// `k + 180·(j + 90·i)`.
#[inline]
#[must_use]
pub const fn merl_index(i: usize, j: usize, k: usize) -> usize {
    k + PHI_D_RES * (j + THETA_D_RES * i)
}

#[inline]
fn clamp_index(x: f64, n: usize) -> usize {
    // `x > 0.0` is false for NaN, so NaN maps to 0.
    if x >= n as f64 {
        n - 1
    } else if x > 0.0 {
        x as usize
    } else {
        0
    }
}

/// φd folded into [0, π) by reciprocity (φd and φd + π are the same cell).
#[inline]
#[must_use]
pub fn fold_phi_d(phi_d: f64) -> f64 {
    let p = phi_d.rem_euclid(PI);
    if p >= PI {
        0.0
    } else {
        p
    }
}

/// θh index ⌊sqrt(θh/(π/2))·90⌋, clamped to 0..90.
#[inline]
#[must_use]
pub fn theta_h_index(theta_h: f64) -> usize {
    if theta_h > 0.0 {
        clamp_index(
            (theta_h / FRAC_PI_2).sqrt() * THETA_H_RES as f64,
            THETA_H_RES,
        )
    } else {
        0
    }
}

/// θd index ⌊θd/(π/2)·90⌋, clamped to 0..90.
#[inline]
#[must_use]
pub fn theta_d_index(theta_d: f64) -> usize {
    clamp_index(theta_d / FRAC_PI_2 * THETA_D_RES as f64, THETA_D_RES)
}

/// φd index ⌊fold(φd)/π·180⌋, clamped to 0..180.
#[inline]
#[must_use]
pub fn phi_d_index(phi_d: f64) -> usize {
    clamp_index(fold_phi_d(phi_d) / PI * PHI_D_RES as f64, PHI_D_RES)
}

/// Where a MERL cell stands in angle space (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum MerlCell {
    /// At its lower edge: θh = (i/90)²·π/2, θd = j/90·π/2, φd = k/180·π (the
    /// default, DESIGN §6).
    #[default]
    LowerEdge,
    /// At its centre: θh = ((i + ½)/90)²·π/2, θd = (j + ½)/90·π/2,
    /// φd = (k + ½)/180·π.
    Centre,
}

impl MerlCell {
    /// The name used on the command line: `lower` or `centre`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            MerlCell::LowerEdge => "lower",
            MerlCell::Centre => "centre",
        }
    }

    /// The position called `s` (`lower` or `centre`; `center` is accepted).
    ///
    /// # Errors
    /// [`Error::Param`] naming `merl-cell` for any other word.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "lower" | "lower-edge" => Ok(MerlCell::LowerEdge),
            "centre" | "center" => Ok(MerlCell::Centre),
            _ => Err(Error::param(
                "merl-cell",
                format!("`{s}` is not one of lower|centre"),
            )),
        }
    }

    /// The offset of the position within a cell, in index units (0 or ½).
    #[inline]
    #[must_use]
    pub fn offset(self) -> f64 {
        match self {
            MerlCell::LowerEdge => 0.0,
            MerlCell::Centre => 0.5,
        }
    }
}

/// The half/difference angles of cell (i, j, k) at position `cell`, with φh = 0.
#[must_use]
pub fn cell_position(i: usize, j: usize, k: usize, cell: MerlCell) -> HalfDiff {
    let o = cell.offset();
    let u = (i as f64 + o) / THETA_H_RES as f64;
    HalfDiff {
        theta_h: u * u * FRAC_PI_2,
        phi_h: 0.0,
        theta_d: (j as f64 + o) / THETA_D_RES as f64 * FRAC_PI_2,
        phi_d: (k as f64 + o) / PHI_D_RES as f64 * PI,
    }
}

/// The half/difference angles of the lower edge of cell (i, j, k) (the
/// default position), with φh = 0.
#[must_use]
pub fn cell_lower_edge(i: usize, j: usize, k: usize) -> HalfDiff {
    cell_position(i, j, k, MerlCell::LowerEdge)
}

/// The half/difference angles of the centre of cell (i, j, k), with φh = 0.
#[must_use]
pub fn cell_centre(i: usize, j: usize, k: usize) -> HalfDiff {
    cell_position(i, j, k, MerlCell::Centre)
}

/// cos a − cos b, accurately: 2 sin((a+b)/2) sin((b−a)/2).
fn cos_diff(a: f64, b: f64) -> f64 {
    2.0 * (0.5 * (a + b)).sin() * (0.5 * (b - a)).sin()
}

fn theta_h_weight(i: usize) -> f64 {
    let edge = |i: usize| {
        let u = i as f64 / THETA_H_RES as f64;
        u * u * FRAC_PI_2
    };
    cos_diff(edge(i), edge(i + 1))
}

/// ∫ 4 cos θd sin θd dθd over θd cell `j`: 2 (sin²b − sin²a) = 2 sin(b − a) sin(b + a).
fn theta_d_weight(j: usize) -> f64 {
    let edge = |j: usize| j as f64 / THETA_D_RES as f64 * FRAC_PI_2;
    let (a, b) = (edge(j), edge(j + 1));
    2.0 * (b - a).sin() * (b + a).sin()
}

/// The weight of a cell with θh index `i` and θd index `j` (the same for every
/// φd index): its exact measure in (ωi, ωv) space, formula in the module docs.
#[must_use]
pub fn cell_weight(i: usize, j: usize) -> f64 {
    TAU * theta_h_weight(i) * theta_d_weight(j) * (PI / PHI_D_RES as f64)
}

/// Trigonometry of the cell positions, per axis.
struct Grid {
    sin_h: Vec<f64>,
    cos_h: Vec<f64>,
    sin_d: Vec<f64>,
    cos_d: Vec<f64>,
    sin_p: Vec<f64>,
    cos_p: Vec<f64>,
    w_h: Vec<f64>,
    w_d: Vec<f64>,
}

impl Grid {
    fn new(cell: MerlCell) -> Self {
        let (sin_h, cos_h) = (0..THETA_H_RES)
            .map(|i| cell_position(i, 0, 0, cell).theta_h.sin_cos())
            .unzip();
        let (sin_d, cos_d) = (0..THETA_D_RES)
            .map(|j| cell_position(0, j, 0, cell).theta_d.sin_cos())
            .unzip();
        let (sin_p, cos_p) = (0..PHI_D_RES)
            .map(|k| cell_position(0, 0, k, cell).phi_d.sin_cos())
            .unzip();
        Grid {
            sin_h,
            cos_h,
            sin_d,
            cos_d,
            sin_p,
            cos_p,
            w_h: (0..THETA_H_RES).map(theta_h_weight).collect(),
            w_d: (0..THETA_D_RES).map(theta_d_weight).collect(),
        }
    }

    /// (ωi, ωv) of cell (i, j, k) at the grid's position: the same arithmetic
    /// as [`HalfDiff::to_dirs`] of [`cell_position`] (R_z(0) is the identity), with
    /// the sines and cosines taken from tables.
    #[inline]
    fn dirs(&self, i: usize, j: usize, k: usize) -> (DVec3, DVec3) {
        let (sh, ch) = (self.sin_h[i], self.cos_h[i]);
        let d = DVec3::new(
            self.sin_d[j] * self.cos_p[k],
            self.sin_d[j] * self.sin_p[k],
            self.cos_d[j],
        );
        let wi = DVec3::new(ch * d.x + sh * d.z, d.y, -sh * d.x + ch * d.z);
        let h = DVec3::new(sh, 0.0, ch);
        let wv = 2.0 * wi.dot(h) * h - wi;
        (wi, wv)
    }

    fn weight(&self, i: usize, j: usize) -> f64 {
        TAU * self.w_h[i] * self.w_d[j] * (PI / PHI_D_RES as f64)
    }
}

/// `f(i)` for every θh row i, in order; on rayon's pool with `parallel`.
fn map_rows<T: Send>(f: impl Fn(usize) -> T + Sync + Send) -> Vec<T> {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        (0..THETA_H_RES).into_par_iter().map(f).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        (0..THETA_H_RES).map(f).collect()
    }
}

/// A MERL table: the stored (unscaled) values of the three channels, exactly
/// as in the file, so writing it back gives identical bytes.
#[derive(Clone, PartialEq)]
pub struct MerlTable {
    stored: Vec<f64>,
}

impl std::fmt::Debug for MerlTable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MerlTable")
            .field("cells", &CELLS)
            .field("valid_cells", &self.valid_cells())
            .finish()
    }
}

fn byte_error(path: &Path, offset: u64, reason: impl Into<String>) -> Error {
    Error::parse(path, Position::Byte(offset), reason)
}

/// Checks the header (the first ≤ 12 bytes) against the total length `len`.
fn check_header(head: &[u8], len: u64, path: &Path) -> Result<()> {
    if head.len() < HEADER_LEN {
        return Err(byte_error(
            path,
            head.len() as u64,
            format!(
                "truncated MERL header: the file has {len} bytes, a MERL file starts with 12 \
                 bytes of dims (90, 90, 180)"
            ),
        ));
    }
    let mut dims = [0i32; 3];
    for (n, d) in dims.iter_mut().enumerate() {
        let mut b = [0u8; 4];
        b.copy_from_slice(&head[4 * n..4 * n + 4]);
        *d = i32::from_le_bytes(b);
        if *d < 0 {
            return Err(byte_error(
                path,
                4 * n as u64,
                format!("MERL dimension {} is negative ({d})", n + 1),
            ));
        }
    }
    let [a, b, c] = dims.map(|d| d as u64);
    let need = a
        .checked_mul(b)
        .and_then(|x| x.checked_mul(c))
        .and_then(|x| x.checked_mul(3 * 8))
        .and_then(|x| x.checked_add(HEADER_LEN as u64));
    let Some(need) = need else {
        return Err(byte_error(
            path,
            0,
            format!("MERL dims {a}×{b}×{c}: the table size overflows"),
        ));
    };
    let standard = (a, b, c) == (THETA_H_RES as u64, THETA_D_RES as u64, PHI_D_RES as u64);
    if need > len {
        return Err(if standard {
            byte_error(
                path,
                len,
                format!("truncated MERL file: it ends at byte {len}, the 90×90×180 table needs {need} bytes"),
            )
        } else {
            byte_error(
                path,
                0,
                format!("MERL dims {a}×{b}×{c} ask for {need} bytes but the file holds {len}"),
            )
        });
    }
    if !standard {
        return Err(byte_error(
            path,
            0,
            format!("MERL dims {a}×{b}×{c}: a MERL table is 90×90×180 (θh, θd, φd)"),
        ));
    }
    if len > need {
        return Err(byte_error(
            path,
            need,
            format!("{} bytes after the end of the MERL table", len - need),
        ));
    }
    Ok(())
}

impl MerlTable {
    /// A table from stored (unscaled) values, channel-major: `3·CELLS`
    /// values, red block then green then blue.
    ///
    /// # Errors
    /// [`Error::Data`] when the length is wrong or a value is NaN or ±Inf.
    pub fn from_stored(stored: Vec<f64>) -> Result<Self> {
        if stored.len() != 3 * CELLS {
            return Err(Error::Data(format!(
                "a MERL table has {} values, got {}",
                3 * CELLS,
                stored.len()
            )));
        }
        if let Some(n) = stored.iter().position(|v| !v.is_finite()) {
            return Err(Error::Data(format!(
                "MERL value {n} ({} channel) is {}",
                CHANNEL_NAMES[n / CELLS],
                stored[n]
            )));
        }
        Ok(MerlTable { stored })
    }

    /// Parses a whole MERL file held in memory; `path` names it in errors.
    ///
    /// # Errors
    /// [`Error::Parse`] with the byte offset: a header shorter than 12 bytes,
    /// a negative dim, dims other than 90×90×180, dims whose table size
    /// overflows or exceeds the data, a truncated table, trailing bytes, a NaN
    /// or ±Inf value.
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Self> {
        check_header(
            &bytes[..bytes.len().min(HEADER_LEN)],
            bytes.len() as u64,
            path,
        )?;
        Self::convert(&bytes[HEADER_LEN..], path)
    }

    /// Converts the data part (exactly `3·CELLS·8` bytes, checked by the caller).
    fn convert(data: &[u8], path: &Path) -> Result<Self> {
        let stored = super::le_f64s(data);
        if let Some(n) = stored.iter().position(|v| !v.is_finite()) {
            let cell = n % CELLS;
            return Err(byte_error(
                path,
                (HEADER_LEN + 8 * n) as u64,
                format!(
                    "{} value of cell (θh {}, θd {}, φd {}) is {}: MERL values must be finite \
                     (a negative value marks a missing sample)",
                    CHANNEL_NAMES[n / CELLS],
                    cell / (THETA_D_RES * PHI_D_RES),
                    cell / PHI_D_RES % THETA_D_RES,
                    cell % PHI_D_RES,
                    stored[n]
                ),
            ));
        }
        Ok(MerlTable { stored })
    }

    /// Reads a MERL `.binary` file. The 12-byte header is checked against the
    /// file's length before the table is allocated; the file is then read
    /// once into memory.
    ///
    /// # Errors
    /// [`Error::Io`] when the file cannot be read, else as [`Self::from_bytes`].
    pub fn read(path: &Path) -> Result<Self> {
        let io = |e| Error::io(path, e);
        let mut file = std::fs::File::open(path).map_err(io)?;
        let len = file.metadata().map_err(io)?.len();
        let mut head = Vec::with_capacity(HEADER_LEN);
        (&mut file)
            .take(HEADER_LEN as u64)
            .read_to_end(&mut head)
            .map_err(io)?;
        check_header(&head, len, path)?;
        // check_header accepted exactly FILE_LEN bytes.
        let mut data = vec![0u8; FILE_LEN - HEADER_LEN];
        file.read_exact(&mut data).map_err(io)?;
        Self::convert(&data, path)
    }

    /// The file bytes: header (90, 90, 180) and the stored values, little-endian.
    #[must_use]
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(FILE_LEN);
        for d in [THETA_H_RES, THETA_D_RES, PHI_D_RES] {
            out.extend_from_slice(&(d as i32).to_le_bytes());
        }
        for v in &self.stored {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out
    }

    /// Writes the table to `path` via [`crate::io::write_new_file`] (an
    /// existing file is kept unless `force`; temporary file + rename).
    ///
    /// # Errors
    /// [`Error::Exists`] or [`Error::Io`].
    pub fn write(&self, path: &Path, force: bool) -> Result<()> {
        crate::io::write_new_bytes(path, force, &self.to_bytes())
    }

    /// All stored (unscaled) values, channel-major.
    #[must_use]
    pub fn stored(&self) -> &[f64] {
        &self.stored
    }

    /// The stored values of channel `c` (0 red, 1 green, 2 blue).
    ///
    /// # Panics
    /// When `c > 2`.
    #[must_use]
    pub fn stored_channel(&self, c: usize) -> &[f64] {
        &self.stored[c * CELLS..(c + 1) * CELLS]
    }

    /// The BRDF (1/sr) of channel `c` in cell (i, j, k), `None` when missing.
    ///
    /// # Panics
    /// When an index is out of range.
    #[inline]
    #[must_use]
    pub fn value(&self, c: usize, i: usize, j: usize, k: usize) -> Option<f64> {
        let s = self.stored[c * CELLS + merl_index(i, j, k)];
        (s >= 0.0).then(|| s * SCALE[c])
    }

    /// True when some channel of flat cell `n` is missing.
    #[inline]
    fn missing(&self, n: usize) -> bool {
        self.stored[n] < 0.0 || self.stored[CELLS + n] < 0.0 || self.stored[2 * CELLS + n] < 0.0
    }

    /// Number of cells with all three channels present.
    #[must_use]
    pub fn valid_cells(&self) -> usize {
        (0..CELLS).filter(|&n| !self.missing(n)).count()
    }

    /// Tabulates `brdf` at the cells' lower edges (the default position,
    /// [`MerlCell::LowerEdge`]): [`Self::tabulate_at`] with that position.
    ///
    /// # Errors
    /// As [`Self::tabulate_at`].
    pub fn tabulate(brdf: &dyn Brdf) -> Result<Self> {
        Self::tabulate_at(brdf, MerlCell::LowerEdge)
    }

    /// Tabulates `brdf` at the cell positions `cell`: channel c is evaluated
    /// at the representative wavelength [`RGB_WAVELENGTHS_NM`]`[c]` (610, 550,
    /// 465 nm, so an RGB material gives its r, g, b) and stored as value /
    /// [`SCALE`]`[c]`. Cells whose position has ωi or ωv on or below the
    /// horizon are stored as [`MISSING`] in all channels, as in the MERL
    /// database. Read the table back with the same position
    /// ([`Self::to_samples_with`], [`MerlBrdf::with_cell`]).
    ///
    /// # Errors
    /// [`Error::Data`] when the BRDF returns a negative or non-finite value.
    pub fn tabulate_at(brdf: &dyn Brdf, cell: MerlCell) -> Result<Self> {
        let grid = Grid::new(cell);
        let rows = map_rows(|i| {
            let mut pairs = DirectionPairs::with_capacity(THETA_D_RES * PHI_D_RES);
            let mut at = Vec::with_capacity(THETA_D_RES * PHI_D_RES);
            for j in 0..THETA_D_RES {
                for k in 0..PHI_D_RES {
                    let (wi, wv) = grid.dirs(i, j, k);
                    if wi.z > HORIZON_Z && wv.z > HORIZON_Z {
                        pairs.push(wi, wv);
                        at.push(j * PHI_D_RES + k);
                    }
                }
            }
            let mut row = vec![MISSING; 3 * THETA_D_RES * PHI_D_RES];
            let mut out = vec![0.0; pairs.len()];
            for c in 0..3 {
                brdf.eval_batch(RGB_WAVELENGTHS_NM[c], pairs.as_ref(), &mut out);
                for (&v, &n) in out.iter().zip(&at) {
                    if !(v.is_finite() && v >= 0.0) {
                        return Err(Error::Data(format!(
                            "cannot tabulate: the BRDF is {v} at a {} cell position",
                            CHANNEL_NAMES[c]
                        )));
                    }
                    row[c * THETA_D_RES * PHI_D_RES + n] = v / SCALE[c];
                }
            }
            Ok(row)
        });
        let mut stored = vec![MISSING; 3 * CELLS];
        let per_row = THETA_D_RES * PHI_D_RES;
        for (i, row) in rows.into_iter().enumerate() {
            let row = row?;
            for c in 0..3 {
                let dst = c * CELLS + i * per_row;
                stored[dst..dst + per_row].copy_from_slice(&row[c * per_row..(c + 1) * per_row]);
            }
        }
        Ok(MerlTable { stored })
    }

    /// The table as an RGB sample set over both halves of the domain, cells
    /// at their lower edges: [`Self::to_samples_with`] with
    /// [`MerlCell::LowerEdge`].
    ///
    /// # Errors
    /// As [`Self::to_samples_with`].
    pub fn to_samples(&self, max_theta: Option<f64>) -> Result<SampleSet> {
        self.to_samples_with(max_theta, MerlCell::LowerEdge)
    }

    /// The table as an RGB sample set covering the whole domain: for every
    /// cell that has all three channels and whose position `cell` has both ωi
    /// and ωv above the horizon (cos θ > [`HORIZON_Z`]), two rows — (ωi, ωv) and then
    /// (ωv, ωi) — each valued stored · scale and weighted by the cell's
    /// exact measure [`cell_weight`] (module docs: a MERL table is half the
    /// domain by reciprocity). With `max_theta` (radians), cells with θi or θv
    /// greater than it (cos θ < cos max_theta) are dropped too (Ngan et al.
    /// 2005 used 80°). Cells are in MERL index order.
    ///
    /// # Errors
    /// None for a table built by this module; the `Result` is
    /// [`SampleSet::new`]'s validation.
    pub fn to_samples_with(&self, max_theta: Option<f64>, cell: MerlCell) -> Result<SampleSet> {
        let grid = Grid::new(cell);
        // The kept cells: present, above the horizon, within the cut-off.
        let min_z = match max_theta {
            None => HORIZON_Z,
            Some(t) if t >= FRAC_PI_2 => HORIZON_Z,
            Some(t) if t >= 0.0 => t.cos().max(HORIZON_Z),
            Some(_) => f64::INFINITY, // negative or NaN: nothing is within it
        };
        let keep = |n: usize, wi: DVec3, wv: DVec3| {
            !self.missing(n)
                && wi.z > HORIZON_Z
                && wv.z > HORIZON_Z
                && wi.z >= min_z
                && wv.z >= min_z
        };
        // Pass 1: how many rows (two per kept cell) each θh row gives.
        let counts = map_rows(|i| {
            let mut c = 0usize;
            for j in 0..THETA_D_RES {
                for k in 0..PHI_D_RES {
                    let (wi, wv) = grid.dirs(i, j, k);
                    c += 2 * usize::from(keep(merl_index(i, j, k), wi, wv));
                }
            }
            c
        });
        let total: usize = counts.iter().sum();
        // Pass 2: fill each row's slice of the eight output columns in place.
        let mut cols: [Vec<f64>; 8] = std::array::from_fn(|_| vec![0.0; total]);
        let mut slices: Vec<[&mut [f64]; 8]> = Vec::with_capacity(THETA_H_RES);
        {
            let mut rest: [&mut [f64]; 8] = {
                let [a, b, c, d, e, f, g, h] = &mut cols;
                [a, b, c, d, e, f, g, h].map(|v| v.as_mut_slice())
            };
            for &n in &counts {
                let (head, tail): (Vec<&mut [f64]>, Vec<&mut [f64]>) =
                    rest.into_iter().map(|s| s.split_at_mut(n)).unzip();
                // Both vectors have 8 elements by construction.
                slices.push(head.try_into().unwrap_or_else(|_| unreachable!()));
                rest = tail.try_into().unwrap_or_else(|_| unreachable!());
            }
        }
        let fill = |i: usize, out: &mut [&mut [f64]; 8]| {
            let mut m = 0;
            for j in 0..THETA_D_RES {
                let w = grid.weight(i, j);
                for k in 0..PHI_D_RES {
                    let n = merl_index(i, j, k);
                    let (wi, wv) = grid.dirs(i, j, k);
                    if !keep(n, wi, wv) {
                        continue;
                    }
                    let (ti, pi) = dir_to_spherical(wi);
                    let (tv, pv) = dir_to_spherical(wv);
                    let rgb = [
                        self.stored[n] * SCALE[0],
                        self.stored[CELLS + n] * SCALE[1],
                        self.stored[2 * CELLS + n] * SCALE[2],
                    ];
                    // The cell's own orientation, then the reciprocal one.
                    for [a, b, c, d] in [[ti, pi, tv, pv], [tv, pv, ti, pi]] {
                        let row = [a, b, c, d, rgb[0], rgb[1], rgb[2], w];
                        for (col, v) in out.iter_mut().zip(row) {
                            col[m] = v;
                        }
                        m += 1;
                    }
                }
            }
        };
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            slices
                .par_iter_mut()
                .enumerate()
                .for_each(|(i, out)| fill(i, out));
        }
        #[cfg(not(feature = "parallel"))]
        for (i, out) in slices.iter_mut().enumerate() {
            fill(i, out);
        }
        drop(slices);
        let [ti, pi, tv, pv, r, g, b, w] = cols;
        SampleSet::new(ti, pi, tv, pv, Channels::Rgb, vec![r, g, b], Some(w))
    }
}

/// How [`MerlBrdf`] reads between cell positions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// The value of the cell that contains (θh, θd, φd), by the MERL index
    /// formula (the database's own lookup).
    Nearest,
    /// Trilinear interpolation between the 8 surrounding cell positions
    /// ([`MerlCell`]: nodes at the lower edges by default, or the centres), in
    /// the index coordinates x_h = sqrt(θh/(π/2))·90 − o (the non-uniform θh
    /// axis), x_d = θd/(π/2)·90 − o, x_φ = fold(φd)/π·180 − o, with o = 0 for
    /// lower edges and ½ for centres. θh and θd are clamped to the first and
    /// last nodes (constant beyond them); φd wraps
    /// around (cell 179 neighbours cell 0, as φd = π is φd = 0 by
    /// reciprocity). Missing neighbours are left out and the remaining weights
    /// renormalised; with none left the value is 0.
    #[default]
    Trilinear,
}

/// A tabulated BRDF from a MERL table, implementing [`Brdf`]: RGB by the band
/// mapping of λ ([`rgb_band`]: red for λ ≥ 580 nm, green 490–580, blue below).
/// A direction on or below the horizon gives 0; so does a missing cell
/// (nearest lookup). The cell position ([`MerlCell`], lower edges by default)
/// places the trilinear nodes; the nearest lookup is the database's own index
/// formula, the same for both positions.
#[derive(Debug, Clone)]
pub struct MerlBrdf {
    table: MerlTable,
    interpolation: Interpolation,
    cell: MerlCell,
}

impl MerlBrdf {
    /// A tabulated BRDF over `table`, cells at their lower edges.
    #[must_use]
    pub fn new(table: MerlTable, interpolation: Interpolation) -> Self {
        Self::with_cell(table, interpolation, MerlCell::LowerEdge)
    }

    /// A tabulated BRDF over `table` with cells at position `cell`.
    #[must_use]
    pub fn with_cell(table: MerlTable, interpolation: Interpolation, cell: MerlCell) -> Self {
        MerlBrdf {
            table,
            interpolation,
            cell,
        }
    }

    /// The cell position of the trilinear nodes.
    #[must_use]
    pub fn cell(&self) -> MerlCell {
        self.cell
    }

    /// The table.
    #[must_use]
    pub fn table(&self) -> &MerlTable {
        &self.table
    }

    /// The lookup mode.
    #[must_use]
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// The BRDF of channel `c` (0 red, 1 green, 2 blue) at half/difference
    /// angles (θh, θd, φd) (φd any real: it is folded).
    ///
    /// # Panics
    /// When `c > 2`.
    #[must_use]
    pub fn lookup(&self, c: usize, theta_h: f64, theta_d: f64, phi_d: f64) -> f64 {
        let t = self.table.stored_channel(c);
        match self.interpolation {
            Interpolation::Nearest => {
                let s = t[merl_index(
                    theta_h_index(theta_h),
                    theta_d_index(theta_d),
                    phi_d_index(phi_d),
                )];
                if s >= 0.0 {
                    s * SCALE[c]
                } else {
                    0.0
                }
            }
            Interpolation::Trilinear => {
                let axis = |x: f64, n: usize| {
                    let x = if x > 0.0 { x.min((n - 1) as f64) } else { 0.0 };
                    let i0 = (x as usize).min(n - 2);
                    (i0, x - i0 as f64)
                };
                let o = self.cell.offset();
                let xh = if theta_h > 0.0 {
                    (theta_h / FRAC_PI_2).sqrt() * THETA_H_RES as f64 - o
                } else {
                    0.0
                };
                let (i0, fh) = axis(xh, THETA_H_RES);
                let (j0, fd) = axis(theta_d / FRAC_PI_2 * THETA_D_RES as f64 - o, THETA_D_RES);
                let xp = fold_phi_d(phi_d) / PI * PHI_D_RES as f64 - o;
                let xp = if xp.is_finite() { xp } else { 0.0 };
                let fl = xp.floor();
                let fp = xp - fl;
                // fl ∈ [−1, 179]: wrap into 0..180.
                let k0 = (fl as i64).rem_euclid(PHI_D_RES as i64) as usize;
                let k1 = (k0 + 1) % PHI_D_RES;
                let (mut acc, mut wsum) = (0.0, 0.0);
                for (i, wi) in [(i0, 1.0 - fh), (i0 + 1, fh)] {
                    for (j, wj) in [(j0, 1.0 - fd), (j0 + 1, fd)] {
                        for (k, wk) in [(k0, 1.0 - fp), (k1, fp)] {
                            let w = wi * wj * wk;
                            let s = t[merl_index(i, j, k)];
                            if w > 0.0 && s >= 0.0 {
                                acc += w * s;
                                wsum += w;
                            }
                        }
                    }
                }
                if wsum > 0.0 {
                    acc / wsum * SCALE[c]
                } else {
                    0.0
                }
            }
        }
    }
}

impl Brdf for MerlBrdf {
    fn eval_dir(&self, lambda_nm: f64, wi: DVec3, wv: DVec3) -> f64 {
        if !(wi.z > 0.0 && wv.z > 0.0) {
            return 0.0;
        }
        match HalfDiff::from_dirs(wi, wv) {
            Some(hd) => self.lookup(rgb_band(lambda_nm), hd.theta_h, hd.theta_d, hd.phi_d),
            None => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centres_map_to_their_cells() {
        for i in 0..THETA_H_RES {
            for j in (0..THETA_D_RES).step_by(7) {
                for k in (0..PHI_D_RES).step_by(11) {
                    let c = cell_centre(i, j, k);
                    assert_eq!(theta_h_index(c.theta_h), i);
                    assert_eq!(theta_d_index(c.theta_d), j);
                    assert_eq!(phi_d_index(c.phi_d), k);
                    assert_eq!(phi_d_index(c.phi_d + PI), k);
                }
            }
        }
    }

    #[test]
    fn grid_dirs_are_to_dirs() {
        // Bit for bit, for every cell.
        for cell in [MerlCell::LowerEdge, MerlCell::Centre] {
            let g = Grid::new(cell);
            for i in 0..THETA_H_RES {
                for j in 0..THETA_D_RES {
                    for k in 0..PHI_D_RES {
                        assert_eq!(
                            g.dirs(i, j, k),
                            cell_position(i, j, k, cell).to_dirs(),
                            "{i} {j} {k}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn weights_sum_to_four_pi_squared() {
        let mut s = 0.0;
        for i in 0..THETA_H_RES {
            for j in 0..THETA_D_RES {
                s += cell_weight(i, j) * PHI_D_RES as f64;
            }
        }
        assert!((s - 4.0 * PI * PI).abs() < 1e-10, "{s}");
    }

    #[test]
    fn header_checks() {
        let p = Path::new("m.binary");
        let mut h = Vec::new();
        for d in [90i32, 90, 180] {
            h.extend_from_slice(&d.to_le_bytes());
        }
        assert!(check_header(&h, FILE_LEN as u64, p).is_ok());
        assert!(check_header(&h, FILE_LEN as u64 - 1, p).is_err());
        assert!(check_header(&h, FILE_LEN as u64 + 1, p).is_err());
        assert!(check_header(&h[..5], 5, p).is_err());
    }
}
