//! The RGL material database `.bsdf` format (Dupuy & Jakob 2018, "An Adaptive
//! Parameterization for Efficient Material Acquisition and Rendering"):
//! Mitsuba 3's tensor file, reader, writer, a tabulated [`Brdf`] that
//! evaluates as Mitsuba 3's `measured` plugin (`src/bsdfs/measured.cpp`) and a
//! [`SampleSet`] at the table's own nodes.
//!
//! # Tensor file layout (Mitsuba 3 `TensorFile`, `mitsuba.tensor_io`)
//! | bytes | content |
//! | --- | --- |
//! | 0..12 | magic `tensor_file\0` |
//! | 12, 13 | version: major 1, minor 0 (`u8` each) |
//! | 14..18 | field count (`u32` LE) |
//! | then per field | name length (`u16`), UTF-8 name, rank (`u16`), dtype (`u8`: 1 u8, 2 i8, 3 u16, 4 i16, 5 u32, 6 i32, 7 u64, 8 i64, 9 f16, 10 f32, 11 f64), data offset (`u64`), shape (rank × `u64`) |
//! | at each offset | the field's data, little-endian, C order (last axis contiguous) |
//!
//! # An RGL table
//! Isotropic RGB files carry `theta_i` `[nθ]`, `phi_i` `[nφ]` (f32, radians:
//! the incident directions measured), `ndf` `[a, b]` and `sigma` `[a, b]`
//! (f32), `vndf` and `luminance` `[nφ, nθ, h, w]` (f32), `rgb`
//! `[nφ, nθ, 3, h, w]` (f32), `jacobian` `[1]` (u8), `valid` and
//! `description` (u8); spectral files carry `spectra` `[nφ, nθ, nλ, h, w]` and
//! `wavelengths` `[nλ]` instead of `rgb`. Only isotropic tables (nφ ≤ 2) are
//! read: Mitsuba's anisotropic symmetry reductions are not implemented.
//!
//! # Evaluation (Mitsuba 3's `measured` plugin)
//! For ωi (the table's incident direction, Mitsuba's `si.wi`) and ωv (its `wo`),
//! both above the horizon: m = normalize(ωi + ωv); θ = elevation, φ = atan2;
//! u(θ) = √(2θ/π), u(φ) = (φ + π)/(2π); u_m = (u(θm), u(φm − φi) mod 1),
//! u_i = (u(θi), u(φi)). The sample s = the inverse of the VNDF warp (a
//! continuous `Marginal2D` over [0, 1]², conditioned on (φi, θi) by
//! multilinear interpolation) at u_m; the value v = the bilinear interpolant
//! of `rgb` (or `spectra`, interpolated in λ too) at s, conditioned the same
//! way; with `jacobian` ≠ 0, v ·= ndf(u_m) / (4 σ(u_i)) (bilinear). Mitsuba's
//! `eval` returns v, which includes cos θo; **the [`Brdf`] here returns
//! R = v / cos θv** (brdfkit's BRDFs have no hidden cosine). These tables
//! are not reciprocal: R(ωi, ωv) ≠ R(ωv, ωi) in general, and ωi is the
//! table's incident direction. Everything is computed in f64 (Mitsuba: f32).

use crate::brdf::Brdf;
use crate::error::Position;
use crate::spectrum::{rgb_band, Channels};
use crate::{Error, Result, SampleSet};
use glam::DVec3;
use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::path::Path;

/// The magic bytes a tensor file starts with.
pub const MAGIC: &[u8; 12] = b"tensor_file\0";

/// A tensor field's element type (Mitsuba's `Struct::Type` codes 1–11).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Dtype {
    /// `u8` (code 1).
    U8,
    /// `i8` (code 2).
    I8,
    /// `u16` (code 3).
    U16,
    /// `i16` (code 4).
    I16,
    /// `u32` (code 5).
    U32,
    /// `i32` (code 6).
    I32,
    /// `u64` (code 7).
    U64,
    /// `i64` (code 8).
    I64,
    /// IEEE half (code 9).
    F16,
    /// `f32` (code 10).
    F32,
    /// `f64` (code 11).
    F64,
}

impl Dtype {
    /// The type with file code `c`, if any.
    #[must_use]
    pub fn from_code(c: u8) -> Option<Self> {
        use Dtype::*;
        [U8, I8, U16, I16, U32, I32, U64, I64, F16, F32, F64]
            .get(usize::from(c).wrapping_sub(1))
            .copied()
    }

    /// The file code (1–11).
    #[must_use]
    pub fn code(self) -> u8 {
        self as u8 + 1
    }

    /// Bytes per element.
    #[must_use]
    pub fn size(self) -> usize {
        use Dtype::*;
        match self {
            U8 | I8 => 1,
            U16 | I16 | F16 => 2,
            U32 | I32 | F32 => 4,
            U64 | I64 | F64 => 8,
        }
    }
}

/// One named field of a tensor file.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// The field's name.
    pub name: String,
    /// Element type.
    pub dtype: Dtype,
    /// Shape, C order.
    pub shape: Vec<usize>,
    /// The raw little-endian data (`shape` product × dtype size bytes).
    pub data: Vec<u8>,
    /// The data's byte offset in the file it was read from (0 for a new field).
    pub offset: u64,
}

impl Field {
    /// A field of `f32` values.
    #[must_use]
    pub fn f32(name: &str, shape: Vec<usize>, values: &[f64]) -> Self {
        Field {
            name: name.into(),
            dtype: Dtype::F32,
            shape,
            data: values
                .iter()
                .flat_map(|&v| (v as f32).to_le_bytes())
                .collect(),
            offset: 0,
        }
    }

    /// A field of bytes.
    #[must_use]
    pub fn u8(name: &str, bytes: &[u8]) -> Self {
        Field {
            name: name.into(),
            dtype: Dtype::U8,
            shape: vec![bytes.len()],
            data: bytes.to_vec(),
            offset: 0,
        }
    }
}

/// A Mitsuba 3 tensor file: named typed fields.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TensorFile {
    /// The fields, in file order.
    pub fields: Vec<Field>,
}

fn err(path: &Path, offset: u64, reason: impl Into<String>) -> Error {
    Error::parse(path, Position::Byte(offset), reason)
}

/// A little-endian cursor over the header that names what it reads.
struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
    path: &'a Path,
}

impl Cursor<'_> {
    fn take(&mut self, n: usize, what: &str) -> Result<&[u8]> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let Some(end) = end else {
            return Err(err(
                self.path,
                self.bytes.len() as u64,
                format!(
                    "truncated tensor file: {what} needs {n} bytes at byte {}, the file has {}",
                    self.at,
                    self.bytes.len()
                ),
            ));
        };
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u16(&mut self, what: &str) -> Result<u16> {
        let b = self.take(2, what)?;
        Ok(u16::from_le_bytes([b[0], b[1]]))
    }
    fn u64(&mut self, what: &str) -> Result<u64> {
        let b = self.take(8, what)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }
}

impl<'a> Cursor<'a> {
    /// A cursor just after the magic bytes of `bytes`; an error unless the
    /// file starts with [`MAGIC`].
    fn after_magic(bytes: &'a [u8], path: &'a Path) -> Result<Self> {
        if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
            return Err(err(
                path,
                0,
                "not a tensor file: it does not start with `tensor_file\\0`",
            ));
        }
        Ok(Cursor {
            bytes,
            at: MAGIC.len(),
            path,
        })
    }

    /// Reads the version (only 1.0 is known) and the field count, checked
    /// against the bytes that remain for the field headers.
    fn field_count(&mut self) -> Result<usize> {
        let (bytes, path) = (self.bytes, self.path);
        let v = self.take(2, "the version")?;
        if v != [1, 0] {
            return Err(err(
                path,
                12,
                format!(
                    "tensor file version {}.{}: only version 1.0 is known",
                    v[0], v[1]
                ),
            ));
        }
        let b = self.take(4, "the field count")?;
        let count = u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize;
        // Each field header has at least 13 bytes.
        if count > (bytes.len() - self.at) / 13 {
            return Err(err(
                path,
                14,
                format!(
                    "field count {count} does not fit in the file's {} bytes",
                    bytes.len()
                ),
            ));
        }
        Ok(count)
    }

    /// Reads the header of field `n` and copies its data out of the file;
    /// `fields` are the fields before it (whose names it must not repeat).
    fn read_field(&mut self, n: usize, fields: &[Field]) -> Result<Field> {
        let path = self.path;
        let start = self.at as u64;
        let len = usize::from(self.u16(&format!("field {n}'s name length"))?);
        let name = std::str::from_utf8(self.take(len, &format!("field {n}'s name"))?)
            .map_err(|_| err(path, start + 2, format!("field {n}'s name is not UTF-8")))?
            .to_string();
        if fields.iter().any(|f| f.name == name) {
            return Err(err(path, start, format!("field `{name}` appears twice")));
        }
        let rank = usize::from(self.u16(&format!("field `{name}`'s rank"))?);
        let dtype = self.dtype(&name)?;
        let offset = self.u64(&format!("field `{name}`'s offset"))?;
        let shape_at = self.at as u64;
        let shape = self.shape(&name, rank)?;
        let end = self.data_end(&name, dtype, &shape, offset, shape_at)?;
        let (o, e) = (offset as usize, end as usize);
        Ok(Field {
            name,
            dtype,
            shape: shape.iter().map(|&d| d as usize).collect(),
            data: self.bytes[o..e].to_vec(),
            offset,
        })
    }

    /// Reads the dtype code of field `name`; an error for an unknown code.
    fn dtype(&mut self, name: &str) -> Result<Dtype> {
        let dt_at = self.at as u64;
        let code = self.take(1, &format!("field `{name}`'s dtype"))?[0];
        Dtype::from_code(code).ok_or_else(|| {
            err(
                self.path,
                dt_at,
                format!("field `{name}`: unknown dtype code {code} (known: 1–11)"),
            )
        })
    }

    /// Reads the `rank` shape entries of field `name`.
    fn shape(&mut self, name: &str, rank: usize) -> Result<Vec<u64>> {
        // The rank is checked against the remaining bytes by `take`.
        self.take(8 * rank, &format!("field `{name}`'s shape"))?;
        self.at -= 8 * rank;
        let mut shape = Vec::with_capacity(rank);
        for _ in 0..rank {
            shape.push(self.u64("a shape entry")?);
        }
        Ok(shape)
    }

    /// The end offset of the data of field `name` (`dtype`, `shape`, from
    /// byte `offset`; the shape was read at `shape_at`): an error when its
    /// size overflows or it ends beyond the file.
    fn data_end(
        &self,
        name: &str,
        dtype: Dtype,
        shape: &[u64],
        offset: u64,
        shape_at: u64,
    ) -> Result<u64> {
        let total = shape
            .iter()
            .try_fold(dtype.size() as u64, |a, &d| a.checked_mul(d));
        let end = total.and_then(|t| offset.checked_add(t));
        match end {
            Some(e) if e <= self.bytes.len() as u64 => Ok(e),
            Some(e) => Err(err(
                self.path,
                offset,
                format!(
                    "field `{name}` (shape {shape:?}, {dtype:?}) ends at byte {e}, \
                     the file has {} bytes",
                    self.bytes.len()
                ),
            )),
            None => Err(err(
                self.path,
                shape_at,
                format!("field `{name}`: shape {shape:?} overflows"),
            )),
        }
    }
}

impl TensorFile {
    /// Parses a tensor file held in memory; `path` names it in errors.
    ///
    /// # Errors
    /// [`Error::Parse`] with the byte offset: a wrong magic or version, a
    /// truncated header, a field name that is not UTF-8 or is repeated, an
    /// unknown dtype code, a shape whose size overflows or whose data lies
    /// beyond the end of the file. Nothing is allocated from a header value
    /// before it is checked against the file's length.
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Self> {
        let mut c = Cursor::after_magic(bytes, path)?;
        let count = c.field_count()?;
        let mut fields: Vec<Field> = Vec::with_capacity(count);
        for n in 0..count {
            let field = c.read_field(n, &fields)?;
            fields.push(field);
        }
        Ok(TensorFile { fields })
    }

    /// The file bytes: header, then each field's data aligned to 8 bytes (as
    /// `mitsuba.tensor_io.write` lays it out).
    #[must_use]
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut head = Vec::new();
        head.extend_from_slice(MAGIC);
        head.extend_from_slice(&[1, 0]);
        head.extend_from_slice(&(self.fields.len() as u32).to_le_bytes());
        let mut offset_at = Vec::new();
        for f in &self.fields {
            head.extend_from_slice(&(f.name.len() as u16).to_le_bytes());
            head.extend_from_slice(f.name.as_bytes());
            head.extend_from_slice(&(f.shape.len() as u16).to_le_bytes());
            head.push(f.dtype.code());
            offset_at.push(head.len());
            head.extend_from_slice(&0u64.to_le_bytes());
            for &d in &f.shape {
                head.extend_from_slice(&(d as u64).to_le_bytes());
            }
        }
        let mut out = head;
        for (f, at) in self.fields.iter().zip(offset_at) {
            let pos = out.len().div_ceil(8) * 8;
            out.resize(pos, 0);
            out[at..at + 8].copy_from_slice(&(pos as u64).to_le_bytes());
            out.extend_from_slice(&f.data);
        }
        out
    }

    /// The field called `name`.
    #[must_use]
    pub fn field(&self, name: &str) -> Option<&Field> {
        self.fields.iter().find(|f| f.name == name)
    }
}

/// A field's values as f64: f32 data (as Mitsuba requires), checked finite.
fn floats(f: &Field, path: &Path) -> Result<Vec<f64>> {
    let vals: Vec<f64> = match f.dtype {
        Dtype::F32 => f
            .data
            .chunks_exact(4)
            .map(|b| f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])))
            .collect(),
        d => {
            return Err(err(
                path,
                f.offset,
                format!("field `{}` is {d:?}: an RGL table stores it as f32", f.name),
            ))
        }
    };
    if let Some(k) = vals.iter().position(|v| !v.is_finite()) {
        return Err(err(
            path,
            f.offset + (k * f.dtype.size()) as u64,
            format!("field `{}` value {k} is {}", f.name, vals[k]),
        ));
    }
    Ok(vals)
}

/// Multilinear weights over conditioning parameters, as Mitsuba's
/// `Distribution2D::interpolate_weights`: per dimension the interval index
/// and the weight of its upper node (clamped to [0, 1]).
fn param_weights(values: &[Vec<f64>], param: &[f64]) -> Vec<(usize, f64)> {
    values
        .iter()
        .zip(param)
        .map(|(v, &p)| {
            if v.len() == 1 {
                return (0, 0.0);
            }
            // find_interval: the largest i ≤ n − 2 with i = 0 or v[i] < p.
            let mut i = 0;
            while i + 1 < v.len() - 1 && v[i + 1] < p {
                i += 1;
            }
            let t = ((p - v[i]) / (v[i + 1] - v[i])).clamp(0.0, 1.0);
            (i, if t.is_nan() { 0.0 } else { t })
        })
        .collect()
}

/// Mitsuba's `Marginal2D<Float, D, true>`: a w × h grid over [0, 1]² per slice
/// of D conditioning parameters, bilinear evaluation and (with `sampling`)
/// the inverse of its continuous sample warp, in f64.
#[derive(Debug, Clone)]
struct Marginal2D {
    w: usize,
    h: usize,
    params: Vec<Vec<f64>>,
    /// Slice stride per parameter (0 for a parameter with one value).
    strides: Vec<usize>,
    data: Vec<f64>,
    /// Per slice: conditional CDF `cond[y·w + x]` (0 at x = 0), row totals
    /// `row[y]`, marginal CDF `marg[y]` (0 at y = 0); all normalised.
    cond: Vec<f64>,
    row: Vec<f64>,
    marg: Vec<f64>,
}

impl Marginal2D {
    fn new(
        data: Vec<f64>,
        w: usize,
        h: usize,
        params: Vec<Vec<f64>>,
        sampling: bool,
    ) -> std::result::Result<Self, String> {
        if w < 2 || h < 2 {
            return Err(format!("a {w}×{h} grid: both sides must be ≥ 2"));
        }
        let mut strides = vec![0; params.len()];
        let mut slices = 1;
        for d in (0..params.len()).rev() {
            strides[d] = if params[d].len() > 1 { slices } else { 0 };
            slices *= params[d].len();
        }
        let mut m = Marginal2D {
            w,
            h,
            params,
            strides,
            data,
            cond: vec![],
            row: vec![],
            marg: vec![],
        };
        if sampling {
            let n = w * h;
            m.cond = vec![0.0; slices * n];
            m.row = vec![0.0; slices * h];
            m.marg = vec![0.0; slices * h];
            for s in 0..slices {
                let d = &mut m.data[s * n..(s + 1) * n];
                for y in 0..h {
                    let mut acc = 0.0;
                    for x in 0..w - 1 {
                        acc += 0.5 * (d[y * w + x] + d[y * w + x + 1]);
                        m.cond[s * n + y * w + x + 1] = acc;
                    }
                    m.row[s * h + y] = acc;
                }
                let mut acc = 0.0;
                for y in 0..h - 1 {
                    acc += 0.5 * (m.row[s * h + y] + m.row[s * h + y + 1]);
                    m.marg[s * h + y + 1] = acc;
                }
                if !(acc > 0.0 && acc.is_finite()) {
                    return Err(format!(
                        "slice {s} integrates to {acc}, not a positive number"
                    ));
                }
                let norm = 1.0 / acc;
                d.iter_mut().for_each(|v| *v *= norm);
                m.cond[s * n..(s + 1) * n]
                    .iter_mut()
                    .for_each(|v| *v *= norm);
                m.row[s * h..(s + 1) * h]
                    .iter_mut()
                    .for_each(|v| *v *= norm);
                m.marg[s * h..(s + 1) * h]
                    .iter_mut()
                    .for_each(|v| *v *= norm);
            }
        }
        Ok(m)
    }

    /// Σ over the 2^D corner slices of weight · table[slice·size + i].
    fn lookup(&self, table: &[f64], size: usize, pw: &[(usize, f64)], i: usize) -> f64 {
        let mut base = 0;
        for (d, &(k, _)) in pw.iter().enumerate() {
            base += self.strides[d] * k;
        }
        let mut acc = 0.0;
        for corner in 0..(1usize << pw.len()) {
            let mut weight = 1.0;
            let mut slice = base;
            for (d, &(_, t)) in pw.iter().enumerate() {
                if corner >> d & 1 == 1 {
                    weight *= t;
                    slice += self.strides[d];
                } else {
                    weight *= 1.0 - t;
                }
            }
            if weight != 0.0 {
                acc += weight * table[slice * size + i];
            }
        }
        acc
    }

    /// Patch index and fraction along an axis of `n` nodes for `u` ∈ [0, 1].
    fn patch(u: f64, n: usize) -> (usize, f64) {
        let x = if u > 0.0 { u.min(1.0) } else { 0.0 } * (n - 1) as f64;
        let i = (x as usize).min(n - 2);
        (i, x - i as f64)
    }

    fn eval(&self, pos: [f64; 2], param: &[f64]) -> f64 {
        let pw = param_weights(&self.params, param);
        let (ix, fx) = Self::patch(pos[0], self.w);
        let (iy, fy) = Self::patch(pos[1], self.h);
        let n = self.w * self.h;
        let i = iy * self.w + ix;
        let v = |o: usize| self.lookup(&self.data, n, &pw, i + o);
        let (v00, v10, v01, v11) = (v(0), v(1), v(self.w), v(self.w + 1));
        lerp(lerp(v00, v10, fx), lerp(v01, v11, fx), fy)
    }

    /// The inverse of the continuous sample warp (Mitsuba's `invert_continuous`).
    fn invert(&self, u: [f64; 2], param: &[f64]) -> [f64; 2] {
        let pw = param_weights(&self.params, param);
        let (ix, fx) = Self::patch(u[0], self.w);
        let (iy, fy) = Self::patch(u[1], self.h);
        let (w, h, n) = (self.w, self.h, self.w * self.h);
        let i = iy * w + ix;
        let v = |o: usize| self.lookup(&self.data, n, &pw, i + o);
        let (v00, v10, v01, v11) = (v(0), v(1), v(w), v(w + 1));
        let c0 = lerp(v00, v01, fy);
        let c1 = lerp(v10, v11, fy);
        let mut x = fx * lerp(c0, c1, 0.5 * fx);
        x += lerp(
            self.lookup(&self.cond, n, &pw, i),
            self.lookup(&self.cond, n, &pw, i + w),
            fy,
        );
        let r0 = self.lookup(&self.row, h, &pw, iy);
        let r1 = self.lookup(&self.row, h, &pw, iy + 1);
        x /= lerp(r0, r1, fy);
        let y = fy * lerp(r0, r1, 0.5 * fy) + self.lookup(&self.marg, h, &pw, iy);
        [x, y]
    }
}

#[inline]
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + (b - a) * t
}

fn theta2u(theta: f64) -> f64 {
    (theta * (2.0 / PI)).sqrt()
}

fn u2theta(u: f64) -> f64 {
    u * u * FRAC_PI_2
}

fn phi2u(phi: f64) -> f64 {
    (phi + PI) / TAU
}

fn u2phi(u: f64) -> f64 {
    (2.0 * u - 1.0) * PI
}

/// Elevation of a unit vector, stably (Mitsuba's `elevation`).
fn elevation(d: DVec3) -> f64 {
    let dist = (d.x * d.x + d.y * d.y + (d.z - 1.0) * (d.z - 1.0)).sqrt();
    2.0 * (0.5 * dist).min(1.0).asin()
}

/// The colour data of a table: RGB or sampled spectra.
#[derive(Debug, Clone, PartialEq)]
pub enum RglColour {
    /// The `rgb` field: channels red, green, blue.
    Rgb,
    /// The `spectra` field at these wavelengths (nm).
    Spectral(Vec<f64>),
}

/// An isotropic RGL table as the fields of its file, with the interpolants
/// Mitsuba builds from them. Implements [`Brdf`] (module docs).
#[derive(Debug, Clone)]
pub struct RglTable {
    theta_i: Vec<f64>,
    phi_i: Vec<f64>,
    /// `ndf` and `sigma` shapes [rows, cols]; `vndf`, `luminance` and the colour
    /// data [nφ, nθ, (channels,) h, w].
    ndf_shape: [usize; 2],
    sigma_shape: [usize; 2],
    grid: [usize; 2],
    ndf_raw: Vec<f64>,
    sigma_raw: Vec<f64>,
    vndf_raw: Vec<f64>,
    luminance: Vec<f64>,
    colour_raw: Vec<f64>,
    colour: RglColour,
    jacobian: bool,
    description: String,
    valid: Option<Vec<u8>>,
    ndf: Marginal2D,
    sigma: Marginal2D,
    vndf: Marginal2D,
    values: Marginal2D,
}

fn need<'a>(t: &'a TensorFile, name: &str, path: &Path) -> Result<&'a Field> {
    t.field(name)
        .ok_or_else(|| err(path, 0, format!("RGL table has no `{name}` field")))
}

fn shape_err(path: &Path, f: &Field, want: &str) -> Error {
    err(
        path,
        f.offset,
        format!(
            "field `{}` has shape {:?}, expected {want}",
            f.name, f.shape
        ),
    )
}

/// The incident directions measured: `theta_i` `[nθ ≥ 1]` and `phi_i`
/// `[nφ ≥ 1]`; an error for an anisotropic table (nφ > 2).
fn incident_nodes(t: &TensorFile, path: &Path) -> Result<(Vec<f64>, Vec<f64>)> {
    let (fti, fpi) = (need(t, "theta_i", path)?, need(t, "phi_i", path)?);
    if fti.shape.len() != 1 || fti.shape[0] < 1 {
        return Err(shape_err(path, fti, "[nθ ≥ 1]"));
    }
    if fpi.shape.len() != 1 || fpi.shape[0] < 1 {
        return Err(shape_err(path, fpi, "[nφ ≥ 1]"));
    }
    let theta_i = floats(fti, path)?;
    let phi_i = floats(fpi, path)?;
    if phi_i.len() > 2 {
        return Err(err(
            path,
            fpi.offset,
            format!(
                "anisotropic RGL table ({} φi values): only isotropic tables are read",
                phi_i.len()
            ),
        ));
    }
    Ok((theta_i, phi_i))
}

/// The 2-D field `name` (`ndf`, `sigma`): its shape `[rows ≥ 2, cols ≥ 2]`
/// and its values.
fn grid_field(t: &TensorFile, name: &str, path: &Path) -> Result<([usize; 2], Vec<f64>)> {
    let fl = need(t, name, path)?;
    if fl.shape.len() != 2 || fl.shape[0] < 2 || fl.shape[1] < 2 {
        return Err(shape_err(path, fl, "[rows ≥ 2, cols ≥ 2]"));
    }
    Ok(([fl.shape[0], fl.shape[1]], floats(fl, path)?))
}

/// The `vndf` field `[nφ, nθ, h ≥ 2, w ≥ 2]` and the `luminance` field of
/// the same shape: the grid `[h, w]` and the values of both.
fn vndf_fields(
    t: &TensorFile,
    nphi: usize,
    ntheta: usize,
    path: &Path,
) -> Result<([usize; 2], Vec<f64>, Vec<f64>)> {
    let fv = need(t, "vndf", path)?;
    if fv.shape.len() != 4
        || fv.shape[0] != nphi
        || fv.shape[1] != ntheta
        || fv.shape[2] < 2
        || fv.shape[3] < 2
    {
        return Err(shape_err(
            path,
            fv,
            &format!("[{nphi}, {ntheta}, h ≥ 2, w ≥ 2]"),
        ));
    }
    let grid = [fv.shape[2], fv.shape[3]];
    let vndf_raw = floats(fv, path)?;
    let fl = need(t, "luminance", path)?;
    if fl.shape != fv.shape {
        return Err(shape_err(path, fl, &format!("{:?} (as vndf)", fv.shape)));
    }
    let luminance = floats(fl, path)?;
    Ok((grid, vndf_raw, luminance))
}

/// The colour data: the `rgb` field, or else `spectra` with its
/// `wavelengths` `[nλ ≥ 1]`, of shape `[nφ, nθ, channels, h, w]` (`grid` =
/// `[h, w]`), and its values.
fn colour_field(
    t: &TensorFile,
    nphi: usize,
    ntheta: usize,
    grid: [usize; 2],
    path: &Path,
) -> Result<(RglColour, Vec<f64>)> {
    let (fc, colour) = match (t.field("rgb"), t.field("spectra")) {
        (Some(c), _) => (c, RglColour::Rgb),
        (None, Some(s)) => {
            let fw = need(t, "wavelengths", path)?;
            if fw.shape.len() != 1 || fw.shape[0] < 1 {
                return Err(shape_err(path, fw, "[nλ ≥ 1]"));
            }
            (s, RglColour::Spectral(floats(fw, path)?))
        }
        (None, None) => {
            return Err(err(
                path,
                0,
                "RGL table has neither an `rgb` nor a `spectra` field",
            ))
        }
    };
    let nc = match &colour {
        RglColour::Rgb => 3,
        RglColour::Spectral(w) => w.len(),
    };
    if fc.shape != [nphi, ntheta, nc, grid[0], grid[1]] {
        return Err(shape_err(
            path,
            fc,
            &format!("[{nphi}, {ntheta}, {nc}, {}, {}]", grid[0], grid[1]),
        ));
    }
    Ok((colour, floats(fc, path)?))
}

/// The `jacobian` field, `[1]` of u8: true unless it is 0.
fn jacobian_flag(t: &TensorFile, path: &Path) -> Result<bool> {
    let fj = need(t, "jacobian", path)?;
    if fj.dtype != Dtype::U8 || fj.shape != [1] {
        return Err(shape_err(path, fj, "[1] of u8"));
    }
    Ok(fj.data[0] != 0)
}

/// The `description` field (u8, read as lossy UTF-8); empty when absent.
fn description_text(t: &TensorFile, path: &Path) -> Result<String> {
    match t.field("description") {
        Some(d) if d.dtype == Dtype::U8 => Ok(String::from_utf8_lossy(&d.data).into_owned()),
        Some(d) => Err(shape_err(path, d, "[n] of u8")),
        None => Ok(String::new()),
    }
}

/// An error at the first negative value of the f32 field `f` (`vals`, its
/// values).
fn check_non_negative(f: &Field, vals: &[f64], path: &Path) -> Result<()> {
    if let Some(k) = vals.iter().position(|&v| v < 0.0) {
        return Err(err(
            path,
            f.offset + 4 * k as u64,
            format!("field `{}` value {k} is negative ({})", f.name, vals[k]),
        ));
    }
    Ok(())
}

impl RglTable {
    /// Reads the table from a parsed tensor file; `path` names it in errors.
    ///
    /// # Errors
    /// [`Error::Parse`] naming the field and its byte offset: a missing field,
    /// a field that is not f32 (u8 for `jacobian`, `description`), shapes that
    /// disagree (with each other, with `theta_i`/`phi_i`, a grid side < 2), an
    /// anisotropic table, NaN or ±Inf, a VNDF slice that integrates to zero or
    /// a negative density.
    pub fn from_tensor(t: &TensorFile, path: &Path) -> Result<Self> {
        let (theta_i, phi_i) = incident_nodes(t, path)?;
        let (nphi, ntheta) = (phi_i.len(), theta_i.len());
        let (ndf_shape, ndf_raw) = grid_field(t, "ndf", path)?;
        let (sigma_shape, sigma_raw) = grid_field(t, "sigma", path)?;
        let (grid, vndf_raw, luminance) = vndf_fields(t, nphi, ntheta, path)?;
        let (colour, colour_raw) = colour_field(t, nphi, ntheta, grid, path)?;
        let jacobian = jacobian_flag(t, path)?;
        let description = description_text(t, path)?;
        let valid = t.field("valid").map(|v| v.data.clone());
        for (name, vals) in [
            ("ndf", &ndf_raw),
            ("sigma", &sigma_raw),
            ("vndf", &vndf_raw),
        ] {
            check_non_negative(need(t, name, path)?, vals, path)?;
        }
        Self::build(
            theta_i,
            phi_i,
            ndf_shape,
            sigma_shape,
            grid,
            [ndf_raw, sigma_raw, vndf_raw, luminance, colour_raw],
            colour,
            jacobian,
            description,
            valid,
        )
        .map_err(|(name, why)| {
            let off = t.field(name).map_or(0, |f| f.offset);
            err(path, off, format!("field `{name}`: {why}"))
        })
    }

    #[allow(clippy::too_many_arguments)]
    fn build(
        theta_i: Vec<f64>,
        phi_i: Vec<f64>,
        ndf_shape: [usize; 2],
        sigma_shape: [usize; 2],
        grid: [usize; 2],
        [ndf_raw, sigma_raw, vndf_raw, luminance, colour_raw]: [Vec<f64>; 5],
        colour: RglColour,
        jacobian: bool,
        description: String,
        valid: Option<Vec<u8>>,
    ) -> std::result::Result<Self, (&'static str, String)> {
        let [h, w] = grid;
        let ndf = Marginal2D::new(ndf_raw.clone(), ndf_shape[1], ndf_shape[0], vec![], false)
            .map_err(|e| ("ndf", e))?;
        let sigma = Marginal2D::new(
            sigma_raw.clone(),
            sigma_shape[1],
            sigma_shape[0],
            vec![],
            false,
        )
        .map_err(|e| ("sigma", e))?;
        let pv = vec![phi_i.clone(), theta_i.clone()];
        let vndf =
            Marginal2D::new(vndf_raw.clone(), w, h, pv.clone(), true).map_err(|e| ("vndf", e))?;
        let third = match &colour {
            RglColour::Rgb => vec![0.0, 1.0, 2.0],
            RglColour::Spectral(l) => l.clone(),
        };
        let name = match colour {
            RglColour::Rgb => "rgb",
            RglColour::Spectral(_) => "spectra",
        };
        let values = Marginal2D::new(
            colour_raw.clone(),
            w,
            h,
            vec![phi_i.clone(), theta_i.clone(), third],
            false,
        )
        .map_err(|e| (name, e))?;
        Ok(RglTable {
            theta_i,
            phi_i,
            ndf_shape,
            sigma_shape,
            grid,
            ndf_raw,
            sigma_raw,
            vndf_raw,
            luminance,
            colour_raw,
            colour,
            jacobian,
            description,
            valid,
            ndf,
            sigma,
            vndf,
            values,
        })
    }

    /// Parses a `.bsdf` file held in memory.
    ///
    /// # Errors
    /// As [`TensorFile::from_bytes`] and [`Self::from_tensor`].
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Self> {
        Self::from_tensor(&TensorFile::from_bytes(bytes, path)?, path)
    }

    /// Reads a `.bsdf` file.
    ///
    /// # Errors
    /// [`Error::Io`], else as [`Self::from_bytes`].
    pub fn read(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        Self::from_bytes(&bytes, path)
    }

    /// The table as a tensor file (fields in the RGL order).
    #[must_use]
    pub fn to_tensor(&self) -> TensorFile {
        let (np, nt) = (self.phi_i.len(), self.theta_i.len());
        let [h, w] = self.grid;
        let mut fields = vec![
            Field::f32("theta_i", vec![nt], &self.theta_i),
            Field::f32("phi_i", vec![np], &self.phi_i),
            Field::f32("ndf", self.ndf_shape.to_vec(), &self.ndf_raw),
            Field::f32("sigma", self.sigma_shape.to_vec(), &self.sigma_raw),
            Field::f32("vndf", vec![np, nt, h, w], &self.vndf_raw),
            Field::f32("luminance", vec![np, nt, h, w], &self.luminance),
        ];
        match &self.colour {
            RglColour::Rgb => {
                fields.push(Field::f32("rgb", vec![np, nt, 3, h, w], &self.colour_raw))
            }
            RglColour::Spectral(l) => {
                fields.push(Field::f32(
                    "spectra",
                    vec![np, nt, l.len(), h, w],
                    &self.colour_raw,
                ));
                fields.push(Field::f32("wavelengths", vec![l.len()], l));
            }
        }
        fields.push(Field::u8("jacobian", &[u8::from(self.jacobian)]));
        if let Some(v) = &self.valid {
            fields.push(Field::u8("valid", v));
        }
        fields.push(Field::u8("description", self.description.as_bytes()));
        TensorFile { fields }
    }

    /// Writes the table to `path` (kept unless `force`).
    ///
    /// # Errors
    /// [`Error::Exists`] or [`Error::Io`].
    pub fn write(&self, path: &Path, force: bool) -> Result<()> {
        crate::io::write_new_bytes(path, force, &self.to_tensor().to_bytes())
    }

    /// A table of `brdf` (RGB, isotropic, `jacobian` = 1): θi at `n_theta_i`
    /// nodes over [0°, 80°] (φi = 0), an `n × n` grid, a uniform VNDF (so the
    /// colour nodes are the u_m nodes), `ndf` a Beckmann density of RMS slope
    /// 0.3 on the same grid, `sigma` = cos θ on its u grid, and the colour
    /// data chosen so that the table evaluates to `brdf` at its nodes
    /// (stored in f32, like every RGL file). Directions below the horizon
    /// store 0.
    ///
    /// # Errors
    /// [`Error::Data`] when `n < 2`, `n_theta_i < 1`, or the BRDF is negative
    /// or non-finite at a node.
    pub fn from_brdf(brdf: &dyn Brdf, n_theta_i: usize, n: usize) -> Result<Self> {
        if n < 2 || n_theta_i < 1 {
            return Err(Error::Data(format!(
                "an RGL table needs n ≥ 2 and n_theta_i ≥ 1, got {n} and {n_theta_i}"
            )));
        }
        let theta_i: Vec<f64> = (0..n_theta_i)
            .map(|j| {
                let t = if n_theta_i == 1 {
                    0.0
                } else {
                    j as f64 / (n_theta_i - 1) as f64
                };
                f64::from((t * 80f64.to_radians()) as f32)
            })
            .collect();
        let node = |k: usize| k as f64 / (n - 1) as f64;
        let ndf_raw: Vec<f64> = (0..n * n)
            .map(|q| {
                let t = u2theta(node(q % n));
                let m2 = 0.09;
                let c = t.cos();
                (-(t.tan().powi(2)) / m2).exp() / (PI * m2 * c.powi(4)).max(1e-300) + 1e-3
            })
            .map(|v: f64| f64::from(v.min(1e30) as f32))
            .collect();
        let sigma_raw: Vec<f64> = (0..n * n)
            .map(|q| f64::from((u2theta(node(q % n)).cos().max(0.05)) as f32))
            .collect();
        let vndf_raw = vec![1.0; n_theta_i * n * n];
        let mut t = Self::build(
            theta_i.clone(),
            vec![0.0],
            [n, n],
            [n, n],
            [n, n],
            [
                ndf_raw,
                sigma_raw,
                vndf_raw.clone(),
                vndf_raw,
                vec![0.0; n_theta_i * 3 * n * n],
            ],
            RglColour::Rgb,
            true,
            "brdfkit RglTable::from_brdf".into(),
            None,
        )
        .map_err(|(f, e)| Error::Data(format!("{f}: {e}")))?;
        let mut colour = vec![0.0; n_theta_i * 3 * n * n];
        for (j, &ti) in theta_i.iter().enumerate() {
            let wi = DVec3::new(ti.sin(), 0.0, ti.cos());
            for l in 0..n {
                for k in 0..n {
                    let (tm, pm) = (u2theta(node(k)), u2phi(node(l)));
                    let m = DVec3::new(tm.sin() * pm.cos(), tm.sin() * pm.sin(), tm.cos());
                    let wv = 2.0 * wi.dot(m) * m - wi;
                    if wv.z <= 1e-9 || wi.z <= 1e-9 {
                        continue;
                    }
                    let um = [node(k), node(l)];
                    let factor =
                        t.ndf.eval(um, &[]) / (4.0 * t.sigma.eval([theta2u(ti), phi2u(0.0)], &[]));
                    for c in 0..3 {
                        let r = brdf.eval_dir(crate::spectrum::RGB_WAVELENGTHS_NM[c], wi, wv);
                        if !(r.is_finite() && r >= 0.0) {
                            return Err(Error::Data(format!("cannot tabulate: the BRDF is {r}")));
                        }
                        colour[((j * 3 + c) * n + l) * n + k] =
                            f64::from((r * wv.z / factor) as f32);
                    }
                }
            }
        }
        t.colour_raw = colour.clone();
        t.values = Marginal2D::new(
            colour,
            n,
            n,
            vec![vec![0.0], theta_i, vec![0.0, 1.0, 2.0]],
            false,
        )
        .map_err(Error::Data)?;
        Ok(t)
    }

    /// Multiplies the VNDF (and the luminance) by `f(θi index, y, x)` ≥ 0 and
    /// rebuilds the warp: the table then evaluates differently (its colour
    /// nodes move in u_m), which exercises the inverse VNDF warp.
    ///
    /// # Errors
    /// [`Error::Data`] when a slice then integrates to 0 or `f` is negative.
    pub fn scale_vndf(&mut self, f: impl Fn(usize, usize, usize) -> f64) -> Result<()> {
        let [h, w] = self.grid;
        for (q, v) in self.vndf_raw.iter_mut().enumerate() {
            let s = f(q / (h * w) % self.theta_i.len(), q / w % h, q % w);
            if !(s >= 0.0 && s.is_finite()) {
                return Err(Error::Data(format!(
                    "VNDF scale {s} is not a finite number ≥ 0"
                )));
            }
            *v = f64::from((*v * s) as f32);
        }
        self.luminance.clone_from(&self.vndf_raw);
        self.vndf = Marginal2D::new(
            self.vndf_raw.clone(),
            w,
            h,
            vec![self.phi_i.clone(), self.theta_i.clone()],
            true,
        )
        .map_err(Error::Data)?;
        Ok(())
    }

    /// The θi nodes (radians).
    #[must_use]
    pub fn theta_i(&self) -> &[f64] {
        &self.theta_i
    }

    /// The colour data's kind.
    #[must_use]
    pub fn colour(&self) -> &RglColour {
        &self.colour
    }

    /// The `description` field.
    #[must_use]
    pub fn description(&self) -> &str {
        &self.description
    }

    /// The channels of [`Self::to_samples`].
    #[must_use]
    pub fn channels(&self) -> Channels {
        match &self.colour {
            RglColour::Rgb => Channels::Rgb,
            RglColour::Spectral(l) => Channels::Spectral(l.clone()),
        }
    }

    /// Mitsuba's `eval` of channel parameter `c` (the channel index 0, 1, 2
    /// for RGB, the wavelength in nm for spectra) for `wi` = `si.wi`, `wo`:
    /// the value including cos θo; 0 when either is on or below the horizon.
    #[must_use]
    pub fn eval_mitsuba(&self, c: f64, wi: DVec3, wo: DVec3) -> f64 {
        if !(wi.z > 0.0 && wo.z > 0.0) {
            return 0.0;
        }
        let (wi, wo) = (wi.normalize(), wo.normalize());
        let Some(m) = (wi + wo).try_normalize() else {
            return 0.0;
        };
        let theta_i = elevation(wi);
        let phi_i = wi.y.atan2(wi.x);
        let theta_m = elevation(m);
        let phi_m = m.y.atan2(m.x);
        let u_wi = [theta2u(theta_i), phi2u(phi_i)];
        let mut u_m = [theta2u(theta_m), phi2u(phi_m - phi_i)];
        u_m[1] -= u_m[1].floor();
        let params = [phi_i, theta_i];
        let s = self.vndf.invert(u_m, &params);
        let mut v = self.values.eval(s, &[phi_i, theta_i, c]);
        if self.jacobian {
            v *= self.ndf.eval(u_m, &[]) / (4.0 * self.sigma.eval(u_wi, &[]));
        }
        v
    }

    /// The channel parameter Mitsuba uses for wavelength `lambda_nm`.
    fn channel_param(&self, lambda_nm: f64) -> f64 {
        match &self.colour {
            RglColour::Rgb => rgb_band(lambda_nm) as f64,
            RglColour::Spectral(_) => lambda_nm,
        }
    }

    /// The table at its own nodes: each θi node below 90° (φi = its node) ×
    /// each node (x_k, y_l) of the u_m grid of the VNDF (θm = x²·π/2,
    /// φm = φi + (2y − 1)π), ωv the mirror of ωi about m; rows with ωv on or
    /// below the horizon are left out. Values: [`Brdf::eval_dir`] there (≥ 0;
    /// a negative tabulated value is clamped to 0). Weight: the measure of
    /// the node, dωi dωv = [2π (cos θa − cos θb)] · [4 (ωi·m) · 2π² x sin θm
    /// Δx Δy], θa, θb the midpoints to the neighbouring θi nodes (clamped
    /// to [0, π/2]), Δx, Δy the trapezoid widths of the node.
    ///
    /// # Errors
    /// [`SampleSet::new`]'s validation (none for a valid table).
    pub fn to_samples(&self) -> Result<SampleSet> {
        let [h, w] = self.grid;
        let ch = self.channels();
        let nt = self.theta_i.len();
        let (mut ti, mut pi, mut tv, mut pv, mut wt) = (vec![], vec![], vec![], vec![], vec![]);
        let mut vals: Vec<Vec<f64>> = vec![vec![]; ch.len()];
        let trap = |k: usize, n: usize| {
            let d = 1.0 / (n - 1) as f64;
            if k == 0 || k == n - 1 {
                0.5 * d
            } else {
                d
            }
        };
        let phi_node = self.phi_i[0];
        for (j, &t) in self.theta_i.iter().enumerate() {
            if !(0.0..FRAC_PI_2).contains(&t) {
                continue;
            }
            let a = if j == 0 {
                0.0
            } else {
                0.5 * (self.theta_i[j - 1] + t)
            };
            let b = if j + 1 == nt {
                FRAC_PI_2
            } else {
                0.5 * (t + self.theta_i[j + 1])
            };
            let (a, b) = (a.clamp(0.0, FRAC_PI_2), b.clamp(0.0, FRAC_PI_2));
            let d_wi = TAU * (a.cos() - b.cos());
            let wi = DVec3::new(t.sin() * phi_node.cos(), t.sin() * phi_node.sin(), t.cos());
            for l in 0..h {
                for k in 0..w {
                    let x = k as f64 / (w - 1) as f64;
                    let y = l as f64 / (h - 1) as f64;
                    let (tm, pm) = (u2theta(x), phi_node + u2phi(y));
                    let m = DVec3::new(tm.sin() * pm.cos(), tm.sin() * pm.sin(), tm.cos());
                    let wv = 2.0 * wi.dot(m) * m - wi;
                    if wv.z <= 1e-9 {
                        continue;
                    }
                    let wv = wv.normalize();
                    let (t_v, p_v) = crate::geometry::dir_to_spherical(wv);
                    ti.push(t);
                    pi.push(phi_node);
                    tv.push(t_v.min(FRAC_PI_2));
                    pv.push(p_v);
                    let d_wv =
                        4.0 * wi.dot(m) * 2.0 * PI * PI * x * tm.sin() * trap(k, w) * trap(l, h);
                    wt.push(d_wi * d_wv.max(0.0));
                    for (c, col) in vals.iter_mut().enumerate() {
                        col.push(self.eval_dir(ch.wavelength(c), wi, wv).max(0.0));
                    }
                }
            }
        }
        SampleSet::new(ti, pi, tv, pv, ch, vals, Some(wt))
    }
}

impl Brdf for RglTable {
    /// R = Mitsuba's value / cos θv (module docs); 0 on or below the horizon.
    fn eval_dir(&self, lambda_nm: f64, wi: DVec3, wv: DVec3) -> f64 {
        if !(wi.z > 0.0 && wv.z > 0.0) {
            return 0.0;
        }
        let cos_v = wv.z / wv.length();
        let v = self.eval_mitsuba(self.channel_param(lambda_nm), wi, wv) / cos_v;
        if v.is_finite() {
            v
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dtype_codes_round_trip() {
        for c in 1..=11 {
            assert_eq!(Dtype::from_code(c).unwrap().code(), c);
        }
        assert!(Dtype::from_code(0).is_none() && Dtype::from_code(12).is_none());
    }

    #[test]
    fn uniform_warp_is_the_identity() {
        let m = Marginal2D::new(vec![1.0; 12], 4, 3, vec![], true).unwrap();
        for u in [[0.0, 0.0], [0.3, 0.7], [1.0, 0.5], [0.99, 0.01]] {
            let s = m.invert(u, &[]);
            assert!(
                (s[0] - u[0]).abs() < 1e-12 && (s[1] - u[1]).abs() < 1e-12,
                "{s:?}"
            );
        }
    }
}
