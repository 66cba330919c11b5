//! Tabulated BRDFs as OpenEXR images (feature `exr`), losslessly.
//!
//! # Layout
//! One layer named `merl-brdf`, 180 × 8100 pixels: the MERL grid
//! ([`super::merl`]) with the pixel (x, y) = (k, j + 90·i) holding cell
//! (θh index i, θd index j, φd index k), so the flat pixel index x + 180·y is
//! the MERL index. Channels:
//!
//! | channel | type | content |
//! | --- | --- | --- |
//! | `R`, `G`, `B` | f32 | the BRDF in 1/sr (stored · scale, rounded to f32); negative = missing — for viewing |
//! | `bits_R_hi`, `bits_R_lo`, … `bits_B_lo` | u32 | the high and low 32 bits of the stored `f64` (`f64::to_bits`) |
//!
//! Compression is ZIP (lossless), so reading the `bits_*` channels gives the
//! stored values bit for bit: writing a [`MerlTable`] to EXR and reading it
//! back gives the identical table (and identical MERL bytes). A file that has
//! only `R`, `G`, `B` (f16 or f32, e.g. written by another tool in this layout)
//! is read from those channels (stored = value / scale, negative = missing):
//! lossless only for f32-representable tables.

use super::merl::{MerlTable, CELLS, PHI_D_RES, SCALE, THETA_D_RES, THETA_H_RES};
use crate::error::Position;
use crate::{Error, Result, SampleSet};
use exr::prelude::*;
use std::path::Path;

/// Width of the layout: the φd cells.
pub const WIDTH: usize = PHI_D_RES;
/// Height of the layout: θd cells × θh cells.
pub const HEIGHT: usize = THETA_D_RES * THETA_H_RES;
/// The layer name.
pub const LAYER_NAME: &str = "merl-brdf";

const RGB: [&str; 3] = ["R", "G", "B"];
const BITS: [[&str; 2]; 3] = [
    ["bits_R_hi", "bits_R_lo"],
    ["bits_G_hi", "bits_G_lo"],
    ["bits_B_hi", "bits_B_lo"],
];

fn exr_error(path: &Path, e: exr::error::Error) -> Error {
    match e {
        exr::error::Error::Io(io) => Error::io(path, io),
        other => Error::parse(path, Position::None, format!("OpenEXR: {other}")),
    }
}

/// Writes `table` as an EXR image in the layout of the module docs, through
/// [`crate::io::write_new_file`] (existing file kept unless `force`).
///
/// # Errors
/// [`Error::Exists`], [`Error::Io`], or an encoder error as [`Error::Parse`].
pub fn write_merl_exr(table: &MerlTable, path: &Path, force: bool) -> Result<()> {
    let mut channels = SmallVec::<[AnyChannel<FlatSamples>; 4]>::new();
    for c in 0..3 {
        let s = table.stored_channel(c);
        let rgb: Vec<f32> = s.iter().map(|&v| (v * SCALE[c]) as f32).collect();
        channels.push(AnyChannel::new(RGB[c], FlatSamples::F32(rgb)));
        let hi: Vec<u32> = s.iter().map(|v| (v.to_bits() >> 32) as u32).collect();
        let lo: Vec<u32> = s.iter().map(|v| v.to_bits() as u32).collect();
        channels.push(AnyChannel::new(BITS[c][0], FlatSamples::U32(hi)));
        channels.push(AnyChannel::new(BITS[c][1], FlatSamples::U32(lo)));
    }
    let layer = Layer::new(
        (WIDTH, HEIGHT),
        LayerAttributes::named(LAYER_NAME),
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(channels),
    );
    let image = Image::from_layer(layer);
    crate::io::write_new_file(path, force, |w| {
        image.write().to_buffered(w).map_err(|e| exr_error(path, e))
    })
}

/// Reads an EXR in the layout of the module docs as a [`MerlTable`]. The
/// layer size is checked from the file's headers before pixels are read.
///
/// # Errors
/// [`Error::Io`]; [`Error::Parse`] when the file is not an EXR, its first
/// layer is not 180 × 8100, or it lacks the channels, or a value is not finite.
pub fn read_merl_exr(path: &Path) -> Result<MerlTable> {
    // Check the layer size from the headers before any pixel is allocated.
    let meta = MetaData::read_from_file(path, false).map_err(|e| exr_error(path, e))?;
    if let Some(h) = meta.headers.iter().find(|h| !h.deep) {
        let (w, hh) = (h.layer_size.width(), h.layer_size.height());
        if (w, hh) != (WIDTH, HEIGHT) {
            return Err(Error::parse(
                path,
                Position::None,
                format!("EXR is {w}×{hh}: a tabulated (MERL-layout) BRDF is {WIDTH}×{HEIGHT}"),
            ));
        }
    }
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .map_err(|e| exr_error(path, e))?;
    let layer = &image.layer_data;
    let (w, h) = (layer.size.width(), layer.size.height());
    if (w, h) != (WIDTH, HEIGHT) {
        return Err(Error::parse(
            path,
            Position::None,
            format!("EXR is {w}×{h}: a tabulated (MERL-layout) BRDF is {WIDTH}×{HEIGHT}"),
        ));
    }
    let list = &layer.channel_data.list;
    let find = |name: &str| {
        list.iter()
            .find(|c| c.name.eq(name))
            .map(|c| &c.sample_data)
    };
    let mut stored = Vec::with_capacity(3 * CELLS);
    let lossless = BITS
        .iter()
        .flatten()
        .all(|n| matches!(find(n), Some(FlatSamples::U32(_))));
    for c in 0..3 {
        if lossless {
            if let (Some(FlatSamples::U32(hi)), Some(FlatSamples::U32(lo))) =
                (find(BITS[c][0]), find(BITS[c][1]))
            {
                stored.extend(
                    hi.iter()
                        .zip(lo)
                        .map(|(&h, &l)| f64::from_bits((u64::from(h) << 32) | u64::from(l))),
                );
            }
        } else {
            let Some(samples) = find(RGB[c]) else {
                return Err(Error::parse(
                    path,
                    Position::None,
                    format!(
                        "EXR has no `{}` channel (a tabulated BRDF has R, G, B)",
                        RGB[c]
                    ),
                ));
            };
            stored.extend(samples.values_as_f32().map(|v| f64::from(v) / SCALE[c]));
        }
    }
    MerlTable::from_stored(stored).map_err(|e| Error::parse(path, Position::None, e.to_string()))
}

/// Reads a tabulated (MERL-layout) EXR BRDF as an RGB sample set
/// ([`MerlTable::to_samples`] without a θ cut-off).
///
/// # Errors
/// As [`read_merl_exr`].
pub fn read_exr_samples(path: &Path) -> Result<SampleSet> {
    read_merl_exr(path)?.to_samples(None)
}
