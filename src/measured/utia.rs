//! The UTIA isotropic BRDF database binary format (Filip & Vávra, "Template-Based
//! Sampling of Anisotropic BRDFs", Pacific Graphics 2014; btf.utia.cas.cz):
//! reader, writer, a tabulated [`Brdf`] and conversion to a [`SampleSet`].
//!
//! # File layout
//! A UTIA `.bin` file has no header: it is exactly [`FILE_LEN`] = 1 990 656
//! bytes, [`VALUES`] = 3 · 6 · 48 · 6 · 48 = 248 832 little-endian `f64`, C
//! order `[channel][θi][φi][θv][φv]` (the last axis contiguous): value
//! (c, i, k, j, l) is at index [`utia_index`] = `l + 48·(j + 6·(k + 48·(i + 6·c)))`.
//! Channels are red, green, blue. The nodes are θ = 0°, 15°, …, 75° (index
//! × [`THETA_STEP_DEG`]) and φ = 0°, 7.5°, …, 352.5° (index ×
//! [`PHI_STEP_DEG`]), for ωi (θi, φi: towards the light) and ωv (θv, φv:
//! towards the viewer), in DESIGN §2's frame.
//!
//! # Values
//! The BRDF (1/sr) at a node is max(0, stored) · [`SCALE`] (1/140): negative
//! stored values (some materials have them) count as 0, and the factor 1/140
//! is the one the reference reader applies when it loads a file. The table
//! keeps the stored values as they are in the file, so writing it back gives
//! identical bytes. NaN and ±Inf are errors.
//!
//! # Lookup between nodes ([`UtiaTable::lookup`])
//! Linear in each of the four angles (16 nodes), as the reference reader:
//! - φi, φv are wrapped into [0°, 360°); node 47 (352.5°) neighbours node 0;
//! - θ in index units x = θ/15°: the lower node i₀ = ⌊x⌋, **clamped to 4**,
//!   the weight of node i₀ + 1 is t = x − i₀. Beyond 75° (x > 5) t exceeds 1:
//!   the last interval [60°, 75°] is **extended linearly** up to the horizon,
//!   as the reference reader's index clamp does;
//! - θi or θv ≥ 90° (on or below the horizon) gives 0;
//! - the result is clamped at 0 (the extension can go negative).
//!
//! # Checked against
//! The published format description (DESIGN §6) and the conventions of the
//! public readers derived from Jiří Filip's code: Dupuy's `dj_brdf.h`
//! (`djb::utia`: the same index formula, the clamp of negative values, the
//! 1/140 factor, the interpolation and θ clamp above) and Sztrajman's
//! `UTIA-brdf` Python reader (the same index formula and interpolation; it
//! applies no 1/140). `dj_brdf` also maps the interpolated value through the
//! sRGB decoding curve and multiplies by 100; brdfkit does not: the values
//! are taken as linear BRDF values, stored · 1/140. No real UTIA file was
//! available here: the tests use tables written by [`UtiaTable::tabulate`].

use crate::brdf::Brdf;
use crate::error::Position;
use crate::geometry::{dir_to_spherical, spherical_to_dir_horizon};
use crate::spectrum::{rgb_band, Channels, RGB_WAVELENGTHS_NM};
use crate::{Error, Result, SampleSet};
use glam::DVec3;
use std::f64::consts::{FRAC_PI_2, TAU};
use std::path::Path;

/// Number of θ nodes (θi and θv).
pub const N_THETA: usize = 6;
/// Number of φ nodes (φi and φv).
pub const N_PHI: usize = 48;
/// Number of channels (red, green, blue).
pub const N_CHANNELS: usize = 3;
/// The θ step in degrees.
pub const THETA_STEP_DEG: f64 = 15.0;
/// The φ step in degrees.
pub const PHI_STEP_DEG: f64 = 7.5;
/// Values per channel: 6 · 48 · 6 · 48 = 82 944.
pub const NODES: usize = N_THETA * N_PHI * N_THETA * N_PHI;
/// Values in a file: 3 · [`NODES`] = 248 832.
pub const VALUES: usize = N_CHANNELS * NODES;
/// Length of a UTIA file: 8 · [`VALUES`] = 1 990 656 bytes.
pub const FILE_LEN: usize = 8 * VALUES;
/// BRDF (1/sr) = max(0, stored value) · SCALE.
pub const SCALE: f64 = 1.0 / 140.0;
/// The channel names, in file order.
pub const CHANNEL_NAMES: [&str; 3] = ["red", "green", "blue"];

/// The θ step in radians.
fn theta_step() -> f64 {
    THETA_STEP_DEG.to_radians()
}

/// The φ step in radians.
fn phi_step() -> f64 {
    PHI_STEP_DEG.to_radians()
}

/// θ of node `i` in radians (i · 15°).
#[must_use]
pub fn theta_node(i: usize) -> f64 {
    i as f64 * theta_step()
}

/// φ of node `k` in radians (k · 7.5°).
#[must_use]
pub fn phi_node(k: usize) -> f64 {
    k as f64 * phi_step()
}

/// Flat index of channel `c`, θi node `i`, φi node `k`, θv node `j`, φv node
/// `l`: `l + 48·(j + 6·(k + 48·(i + 6·c)))`.
#[inline]
#[must_use]
pub const fn utia_index(c: usize, i: usize, k: usize, j: usize, l: usize) -> usize {
    l + N_PHI * (j + N_THETA * (k + N_PHI * (i + N_THETA * c)))
}

/// The solid angle of the θ band of node `i`, per radian of φ: cos a − cos b
/// over [a, b], the midpoints to the neighbouring nodes, with a = 0 for the
/// first node and b = π/2 for the last (the band the lookup extends to the
/// horizon).
#[must_use]
pub fn theta_band(i: usize) -> f64 {
    let half = 0.5 * theta_step();
    let t = theta_node(i);
    let a = if i == 0 { 0.0 } else { t - half };
    let b = if i + 1 == N_THETA {
        FRAC_PI_2
    } else {
        t + half
    };
    // cos a − cos b = 2 sin((a+b)/2) sin((b−a)/2), accurate for small bands.
    2.0 * (0.5 * (a + b)).sin() * (0.5 * (b - a)).sin()
}

/// The measure dωi dωv of node (θi node `i`, θv node `j`), any φ nodes:
/// [`theta_band`]`(i)` · Δφ · [`theta_band`]`(j)` · Δφ, Δφ = 7.5° in radians.
/// Over all nodes these sum to (2π)² = 4π².
#[must_use]
pub fn node_weight(i: usize, j: usize) -> f64 {
    let dphi = phi_step();
    theta_band(i) * dphi * theta_band(j) * dphi
}

/// A UTIA table: the stored values of the three channels exactly as in the
/// file (module docs).
#[derive(Clone, PartialEq)]
pub struct UtiaTable {
    stored: Vec<f64>,
}

impl std::fmt::Debug for UtiaTable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("UtiaTable")
            .field("values", &VALUES)
            .finish_non_exhaustive()
    }
}

fn byte_error(path: &Path, offset: u64, reason: impl Into<String>) -> Error {
    Error::parse(path, Position::Byte(offset), reason)
}

/// Checks a file length: exactly [`FILE_LEN`].
fn check_len(len: u64, path: &Path) -> Result<()> {
    let want = FILE_LEN as u64;
    if len < want {
        return Err(byte_error(
            path,
            len,
            format!(
                "truncated UTIA file: it ends at byte {len}, a UTIA table (3×6×48×6×48 f64, \
                 no header) has {want} bytes"
            ),
        ));
    }
    if len > want {
        return Err(byte_error(
            path,
            want,
            format!(
                "{} bytes after the end of the UTIA table ({want} bytes: 3×6×48×6×48 f64)",
                len - want
            ),
        ));
    }
    Ok(())
}

/// What the flat value index `n` is, for error messages.
fn describe(n: usize) -> String {
    let l = n % N_PHI;
    let j = n / N_PHI % N_THETA;
    let k = n / (N_PHI * N_THETA) % N_PHI;
    let i = n / (N_PHI * N_THETA * N_PHI) % N_THETA;
    let c = n / NODES;
    format!(
        "{} value at θi {}°, φi {}°, θv {}°, φv {}°",
        CHANNEL_NAMES[c.min(2)],
        i as f64 * THETA_STEP_DEG,
        k as f64 * PHI_STEP_DEG,
        j as f64 * THETA_STEP_DEG,
        l as f64 * PHI_STEP_DEG
    )
}

impl UtiaTable {
    /// A table from stored values ([`VALUES`] of them, in file order).
    ///
    /// # Errors
    /// [`Error::Data`] when the length is wrong or a value is NaN or ±Inf.
    pub fn from_stored(stored: Vec<f64>) -> Result<Self> {
        if stored.len() != VALUES {
            return Err(Error::Data(format!(
                "a UTIA table has {VALUES} values, got {}",
                stored.len()
            )));
        }
        if let Some(n) = stored.iter().position(|v| !v.is_finite()) {
            return Err(Error::Data(format!(
                "UTIA {} is {}",
                describe(n),
                stored[n]
            )));
        }
        Ok(UtiaTable { stored })
    }

    /// Parses a whole UTIA file held in memory; `path` names it in errors.
    ///
    /// # Errors
    /// [`Error::Parse`] with the byte offset: a length other than
    /// [`FILE_LEN`] (truncated, or trailing bytes), a NaN or ±Inf value.
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Self> {
        check_len(bytes.len() as u64, path)?;
        let stored = super::le_f64s(bytes);
        if let Some(n) = stored.iter().position(|v| !v.is_finite()) {
            return Err(byte_error(
                path,
                8 * n as u64,
                format!(
                    "{} is {}: UTIA values must be finite",
                    describe(n),
                    stored[n]
                ),
            ));
        }
        Ok(UtiaTable { stored })
    }

    /// Reads a UTIA file. Its length is checked (file metadata) before
    /// anything is allocated.
    ///
    /// # Errors
    /// [`Error::Io`] when it cannot be read, else as [`Self::from_bytes`].
    pub fn read(path: &Path) -> Result<Self> {
        let io = |e| Error::io(path, e);
        let len = std::fs::metadata(path).map_err(io)?.len();
        check_len(len, path)?;
        let bytes = std::fs::read(path).map_err(io)?;
        Self::from_bytes(&bytes, path)
    }

    /// The file bytes: the stored values, little-endian, no header.
    #[must_use]
    pub fn to_bytes(&self) -> Vec<u8> {
        self.stored.iter().flat_map(|v| v.to_le_bytes()).collect()
    }

    /// Writes the table to `path` via [`crate::io::write_new_bytes`] (an
    /// existing file is kept unless `force`).
    ///
    /// # Errors
    /// [`Error::Exists`] or [`Error::Io`].
    pub fn write(&self, path: &Path, force: bool) -> Result<()> {
        crate::io::write_new_bytes(path, force, &self.to_bytes())
    }

    /// Tabulates `brdf` at the nodes: channel c at the representative
    /// wavelength [`RGB_WAVELENGTHS_NM`]`[c]` (610, 550, 465 nm), stored as
    /// value / [`SCALE`] (value · 140), so the table evaluates to `brdf` at
    /// its nodes.
    ///
    /// # Errors
    /// [`Error::Data`] when the BRDF is negative or not finite at a node.
    pub fn tabulate(brdf: &dyn Brdf) -> Result<Self> {
        let mut stored = vec![0.0; VALUES];
        for (n, s) in stored.iter_mut().enumerate() {
            let (c, [ti, pi, tv, pv]) = node_angles(n);
            let v = brdf.eval(RGB_WAVELENGTHS_NM[c], pi, ti, pv, tv);
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::Data(format!(
                    "cannot tabulate: the BRDF is {v} at the {}",
                    describe(n)
                )));
            }
            *s = v / SCALE;
        }
        Ok(UtiaTable { stored })
    }

    /// All stored values, in file order.
    #[must_use]
    pub fn stored(&self) -> &[f64] {
        &self.stored
    }

    /// The BRDF (1/sr) at a node: max(0, stored) · [`SCALE`].
    ///
    /// # Panics
    /// When an index is out of range.
    #[inline]
    #[must_use]
    pub fn value(&self, c: usize, i: usize, k: usize, j: usize, l: usize) -> f64 {
        self.stored[utia_index(c, i, k, j, l)].max(0.0) * SCALE
    }

    /// The BRDF of channel `c` (0 red, 1 green, 2 blue) at (θi, φi, θv, φv)
    /// in radians, by the lookup of the module docs (0 at or beyond the
    /// horizon, or for a non-finite angle).
    ///
    /// # Panics
    /// When `c > 2`.
    #[must_use]
    pub fn lookup(&self, c: usize, theta_i: f64, phi_i: f64, theta_v: f64, phi_v: f64) -> f64 {
        let above = |t: f64| (0.0..FRAC_PI_2).contains(&t);
        if !(above(theta_i) && above(theta_v) && phi_i.is_finite() && phi_v.is_finite()) {
            return 0.0;
        }
        let ti = theta_axis(theta_i);
        let tv = theta_axis(theta_v);
        let pi = phi_axis(phi_i);
        let pv = phi_axis(phi_v);
        let mut acc = 0.0;
        for (i, wi) in ti {
            for (k, wk) in pi {
                for (j, wj) in tv {
                    for (l, wl) in pv {
                        let v = self.stored[utia_index(c, i, k, j, l)].max(0.0) * SCALE;
                        acc += wi * wk * wj * wl * v;
                    }
                }
            }
        }
        // Scaled before the sum: with |weights| summing to ≤ 9 (the θ
        // extension), any finite stored value keeps the sum finite.
        acc.max(0.0)
    }

    /// The table at its own nodes as an RGB sample set: every node (θi, φi,
    /// θv, φv) — 82 944 rows, in file order — valued max(0, stored) · 1/140
    /// per channel and weighted by its measure [`node_weight`] (the weights
    /// sum to 4π²). At θ = 0 the 48 φ nodes are one direction; each keeps its
    /// own stored value and 1/48 of the polar cap's measure.
    ///
    /// # Errors
    /// [`SampleSet::new`]'s validation (none for a table of this module).
    pub fn to_samples(&self) -> Result<SampleSet> {
        let mut cols: [Vec<f64>; 8] = std::array::from_fn(|_| Vec::with_capacity(NODES));
        for n in 0..NODES {
            let (_, [ti, pi, tv, pv]) = node_angles(n);
            let (i, j) = (n / (N_PHI * N_THETA * N_PHI), n / N_PHI % N_THETA);
            let row = [
                ti,
                pi,
                tv,
                pv,
                self.stored[n].max(0.0) * SCALE,
                self.stored[NODES + n].max(0.0) * SCALE,
                self.stored[2 * NODES + n].max(0.0) * SCALE,
                node_weight(i, j),
            ];
            for (col, v) in cols.iter_mut().zip(row) {
                col.push(v);
            }
        }
        let [ti, pi, tv, pv, r, g, b, w] = cols;
        SampleSet::new(ti, pi, tv, pv, Channels::Rgb, vec![r, g, b], Some(w))
    }
}

/// Channel and (θi, φi, θv, φv) in radians of flat value index `n`.
fn node_angles(n: usize) -> (usize, [f64; 4]) {
    let l = n % N_PHI;
    let j = n / N_PHI % N_THETA;
    let k = n / (N_PHI * N_THETA) % N_PHI;
    let i = n / (N_PHI * N_THETA * N_PHI) % N_THETA;
    (
        n / NODES,
        [theta_node(i), phi_node(k), theta_node(j), phi_node(l)],
    )
}

/// The two θ nodes and their weights for θ ∈ [0, π/2) (module docs: the lower
/// node clamped to 4, so beyond 75° the weights extrapolate).
fn theta_axis(theta: f64) -> [(usize, f64); 2] {
    let x = theta / theta_step();
    // x ∈ [0, 6): the cast truncates towards 0, i.e. floors.
    let i0 = (x as usize).min(N_THETA - 2);
    let t = x - i0 as f64;
    [(i0, 1.0 - t), (i0 + 1, t)]
}

/// The two φ nodes (periodic) and their weights for a finite φ.
fn phi_axis(phi: f64) -> [(usize, f64); 2] {
    let p = phi.rem_euclid(TAU);
    let y = p / phi_step();
    // y ∈ [0, 48]; 48 (p rounded up to 2π) is node 0.
    let k0 = (y as usize).min(N_PHI);
    let f = (y - k0 as f64).clamp(0.0, 1.0);
    let k0 = k0 % N_PHI;
    [(k0, 1.0 - f), ((k0 + 1) % N_PHI, f)]
}

impl Brdf for UtiaTable {
    /// The lookup on the angles themselves (so φ counts at θ = 0, where a
    /// direction has none); angles outside [0, π/2) go through
    /// [`Brdf::eval_dir`] (0 on or below the horizon).
    fn eval(&self, lambda_nm: f64, phi_i: f64, theta_i: f64, phi_v: f64, theta_v: f64) -> f64 {
        let above = |t: f64| (0.0..FRAC_PI_2).contains(&t);
        if above(theta_i) && above(theta_v) {
            return self.lookup(rgb_band(lambda_nm), theta_i, phi_i, theta_v, phi_v);
        }
        self.eval_dir(
            lambda_nm,
            spherical_to_dir_horizon(theta_i, phi_i),
            spherical_to_dir_horizon(theta_v, phi_v),
        )
    }

    fn eval_dir(&self, lambda_nm: f64, wi: DVec3, wv: DVec3) -> f64 {
        if !(wi.z > 0.0 && wv.z > 0.0) {
            return 0.0;
        }
        let (ti, pi) = dir_to_spherical(wi);
        let (tv, pv) = dir_to_spherical(wv);
        self.lookup(rgb_band(lambda_nm), ti, pi, tv, pv)
    }

    /// Measured tables are not reciprocal in general (ωi is the light).
    fn is_reciprocal(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lengths_and_index() {
        assert_eq!(VALUES, 248_832);
        assert_eq!(FILE_LEN, 1_990_656);
        assert_eq!(utia_index(2, 5, 47, 5, 47), VALUES - 1);
        assert_eq!(utia_index(0, 0, 0, 0, 1), 1);
        assert_eq!(utia_index(0, 0, 0, 1, 0), 48);
        assert_eq!(utia_index(0, 0, 1, 0, 0), 288);
        assert_eq!(utia_index(0, 1, 0, 0, 0), 13_824);
        assert_eq!(utia_index(1, 0, 0, 0, 0), NODES);
    }

    #[test]
    fn phi_axis_wraps() {
        let [(a, wa), (b, wb)] = phi_axis(TAU - 1e-18);
        assert!(a < N_PHI && b < N_PHI && (wa + wb - 1.0).abs() < 1e-15);
        let [(a, _), (b, wb)] = phi_axis(-phi_step() / 2.0);
        assert_eq!((a, b), (47, 0));
        assert!((wb - 0.5).abs() < 1e-12);
    }
}
