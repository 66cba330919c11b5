//! [`Image`]: linear RGB pixels, PNG and EXR output, and panel composition.
//!
//! Pixels are linear (scene-referred) RGB in f32, row-major from the top-left
//! corner. [`Image::write_png`] encodes them as 8-bit sRGB (clamped to [0, 1]
//! first); [`Image::write_exr`] keeps them linear in f32. Both refuse to
//! overwrite an existing file unless `force` (through
//! [`crate::io::write_new_file`]).

use crate::render::font;
use crate::{Error, Result};
use std::io::Write;
use std::path::Path;

/// The sRGB transfer function (IEC 61966-2-1) of a linear value in [0, 1]:
/// 12.92·x for x ≤ 0.0031308, 1.055·x^(1/2.4) − 0.055 above. The input is
/// clamped to [0, 1] (NaN gives 0).
#[must_use]
pub fn srgb_encode(x: f64) -> f64 {
    let x = if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// The inverse of [`srgb_encode`]: the linear value of an sRGB-encoded value
/// in [0, 1] (clamped to [0, 1] first).
#[must_use]
pub fn srgb_decode(e: f64) -> f64 {
    let e = if e.is_nan() { 0.0 } else { e.clamp(0.0, 1.0) };
    if e <= 0.04045 {
        e / 12.92
    } else {
        ((e + 0.055) / 1.055).powf(2.4)
    }
}

/// The 8-bit sRGB code of a linear value (clamped to [0, 1], rounded).
#[must_use]
pub fn srgb8(x: f64) -> u8 {
    // In [0, 255.5) after clamping, so the cast cannot truncate out of range.
    (srgb_encode(x) * 255.0 + 0.5).floor().min(255.0) as u8
}

/// A linear RGB image with f32 pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    width: usize,
    height: usize,
    pixels: Vec<[f32; 3]>,
}

impl Image {
    /// A `width` × `height` image filled with `fill`.
    #[must_use]
    pub fn new(width: usize, height: usize, fill: [f32; 3]) -> Self {
        Image {
            width,
            height,
            pixels: vec![fill; width * height],
        }
    }

    /// An image from row-major pixels; errors when the count is not
    /// `width · height`.
    pub fn from_pixels(width: usize, height: usize, pixels: Vec<[f32; 3]>) -> Result<Self> {
        if pixels.len() != width * height {
            return Err(Error::Data(format!(
                "{} pixels for a {width}×{height} image",
                pixels.len()
            )));
        }
        Ok(Image {
            width,
            height,
            pixels,
        })
    }

    /// An image whose pixel (x, y) is `f(x, y)`.
    #[must_use]
    pub fn from_fn(
        width: usize,
        height: usize,
        mut f: impl FnMut(usize, usize) -> [f32; 3],
    ) -> Self {
        let mut pixels = Vec::with_capacity(width * height);
        for y in 0..height {
            for x in 0..width {
                pixels.push(f(x, y));
            }
        }
        Image {
            width,
            height,
            pixels,
        }
    }

    /// Width in pixels.
    #[must_use]
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    #[must_use]
    pub fn height(&self) -> usize {
        self.height
    }

    /// Row-major pixels, top row first.
    #[must_use]
    pub fn pixels(&self) -> &[[f32; 3]] {
        &self.pixels
    }

    /// Mutable row-major pixels.
    pub fn pixels_mut(&mut self) -> &mut [[f32; 3]] {
        &mut self.pixels
    }

    /// Pixel (x, y), `None` outside the image.
    #[must_use]
    pub fn get(&self, x: usize, y: usize) -> Option<[f32; 3]> {
        (x < self.width && y < self.height).then(|| self.pixels[y * self.width + x])
    }

    /// Sets pixel (x, y); ignored outside the image.
    pub fn set(&mut self, x: usize, y: usize, p: [f32; 3]) {
        if x < self.width && y < self.height {
            self.pixels[y * self.width + x] = p;
        }
    }

    /// The image with every channel multiplied by `k` (an exposure).
    #[must_use]
    pub fn scaled(&self, k: f64) -> Image {
        let k = k as f32;
        Image {
            width: self.width,
            height: self.height,
            pixels: self
                .pixels
                .iter()
                .map(|p| [p[0] * k, p[1] * k, p[2] * k])
                .collect(),
        }
    }

    /// True when every channel of every pixel is finite.
    #[must_use]
    pub fn all_finite(&self) -> bool {
        self.pixels.iter().all(|p| p.iter().all(|c| c.is_finite()))
    }

    /// The 8-bit sRGB bytes (R, G, B per pixel, row-major) of the image.
    #[must_use]
    pub fn to_srgb8(&self) -> Vec<u8> {
        self.pixels
            .iter()
            .flat_map(|p| p.map(|c| srgb8(f64::from(c))))
            .collect()
    }

    /// An image from 8-bit sRGB bytes (3 per pixel), decoded to linear.
    pub fn from_srgb8(width: usize, height: usize, bytes: &[u8]) -> Result<Self> {
        if bytes.len() != 3 * width * height {
            return Err(Error::Data(format!(
                "{} bytes for a {width}×{height} RGB image",
                bytes.len()
            )));
        }
        let lut: Vec<f32> = (0..=255u8)
            .map(|b| srgb_decode(f64::from(b) / 255.0) as f32)
            .collect();
        let pixels = bytes
            .chunks_exact(3)
            .map(|c| [lut[c[0] as usize], lut[c[1] as usize], lut[c[2] as usize]])
            .collect();
        Image::from_pixels(width, height, pixels)
    }

    /// Encodes the image as an 8-bit sRGB PNG (with an sRGB chunk) to `w`.
    /// `path` names the output in errors.
    pub fn encode_png(&self, w: &mut impl Write, path: &Path) -> Result<()> {
        encode_png_rgb8(w, path, self.width, self.height, &self.to_srgb8())
    }

    /// Writes the image as an 8-bit sRGB PNG: each linear channel is clamped
    /// to [0, 1] and sRGB-encoded. Refuses an existing file unless `force`.
    ///
    /// # Errors
    /// [`Error::Exists`], [`Error::Io`], or [`Error::Data`] for an empty image.
    pub fn write_png(&self, path: &Path, force: bool) -> Result<()> {
        self.check_not_empty()?;
        crate::io::write_new_file(path, force, |w| self.encode_png(w, path))
    }

    /// Writes the image as an OpenEXR file with linear f32 R, G, B channels
    /// (lossless RLE compression, 64 × 64 tiles in increasing order: the
    /// same image gives the same bytes — in the writer's default, unspecified
    /// order its threads wrote the tiles as they finished them). Refuses an
    /// existing file unless `force`.
    ///
    /// # Errors
    /// [`Error::Exists`], [`Error::Io`], or [`Error::Data`] for an empty image.
    #[cfg(feature = "exr")]
    pub fn write_exr(&self, path: &Path, force: bool) -> Result<()> {
        use exr::prelude::{
            Encoding, Image as ExrImage, LineOrder, SpecificChannels, Vec2, WritableImage,
        };
        self.check_not_empty()?;
        let width = self.width;
        let pixels = &self.pixels;
        let channels = SpecificChannels::rgb(|Vec2(x, y): Vec2<usize>| {
            let p = pixels[y * width + x];
            (p[0], p[1], p[2])
        });
        let encoding = Encoding {
            line_order: LineOrder::Increasing,
            ..Encoding::FAST_LOSSLESS
        };
        let image = ExrImage::from_encoded_channels((self.width, self.height), encoding, channels);
        crate::io::write_new_file(path, force, |w| {
            image
                .write()
                .to_buffered(w)
                .map_err(|e| Error::io(path, std::io::Error::other(e.to_string())))
        })
    }

    /// Reads the first RGB layer of an OpenEXR file as linear f32.
    ///
    /// # Errors
    /// [`Error::Parse`] when the file is not an RGB EXR image.
    #[cfg(feature = "exr")]
    pub fn read_exr(path: &Path) -> Result<Image> {
        use exr::prelude::{read, ReadChannels, ReadLayers};
        let img = read()
            .no_deep_data()
            .largest_resolution_level()
            .rgb_channels(
                |size, _| Image::new(size.width(), size.height(), [0.0; 3]),
                |img: &mut Image, pos, (r, g, b): (f32, f32, f32)| {
                    img.set(pos.x(), pos.y(), [r, g, b])
                },
            )
            .first_valid_layer()
            .all_attributes()
            .from_file(path)
            .map_err(|e| Error::parse(path, crate::error::Position::None, format!("EXR: {e}")))?;
        Ok(img.layer_data.channel_data.pixels)
    }

    fn check_not_empty(&self) -> Result<()> {
        if self.width == 0 || self.height == 0 {
            return Err(Error::Data(format!(
                "cannot write an empty {}×{} image",
                self.width, self.height
            )));
        }
        Ok(())
    }

    /// Copies `src` into this image with its top-left corner at (x0, y0),
    /// cropping whatever falls outside.
    pub fn blit(&mut self, src: &Image, x0: usize, y0: usize) {
        for y in 0..src.height {
            if y0 + y >= self.height {
                break;
            }
            for x in 0..src.width {
                if x0 + x >= self.width {
                    break;
                }
                self.pixels[(y0 + y) * self.width + x0 + x] = src.pixels[y * src.width + x];
            }
        }
    }
}

/// Encodes 8-bit RGB bytes as a PNG with an sRGB chunk.
pub(crate) fn encode_png_rgb8(
    w: &mut impl Write,
    path: &Path,
    width: usize,
    height: usize,
    rgb: &[u8],
) -> Result<()> {
    let err = |e: png::EncodingError| Error::io(path, std::io::Error::other(e.to_string()));
    let (Ok(wu), Ok(hu)) = (u32::try_from(width), u32::try_from(height)) else {
        return Err(Error::Data(format!(
            "image {width}×{height} is too large for PNG"
        )));
    };
    let mut enc = png::Encoder::new(w, wu, hu);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    let mut writer = enc.write_header().map_err(err)?;
    writer.write_image_data(rgb).map_err(err)?;
    writer.finish().map_err(err)
}

/// How [`grid`] lays out panels.
#[derive(Debug, Clone, PartialEq)]
pub struct GridOptions {
    /// Panels per row (at least 1).
    pub columns: usize,
    /// Pixels between panels and around the edge.
    pub gap: usize,
    /// Linear RGB of the gaps and label strips.
    pub background: [f32; 3],
    /// Linear RGB of label text.
    pub text: [f32; 3],
    /// Height in pixels of the label strip under each panel (when labels are
    /// given and a font is available).
    pub label_height: usize,
}

impl Default for GridOptions {
    fn default() -> Self {
        GridOptions {
            columns: usize::MAX,
            gap: 4,
            background: [0.0; 3],
            text: [0.8; 3],
            label_height: 22,
        }
    }
}

/// Panels side by side in one row, each with an optional label under it
/// (see [`grid`]).
pub fn hstack(panels: &[&Image], labels: Option<&[String]>) -> Result<Image> {
    grid(panels, labels, &GridOptions::default())
}

/// Panels in rows of `opts.columns`, each centred in a cell as large as the
/// largest panel, with an optional label strip under it.
///
/// Labels are drawn only when a font is available ([`font::ensure_font`]);
/// without one the strips are left out.
///
/// # Errors
/// [`Error::Data`] when there are no panels or the label count differs from
/// the panel count.
pub fn grid(panels: &[&Image], labels: Option<&[String]>, opts: &GridOptions) -> Result<Image> {
    if panels.is_empty() {
        return Err(Error::Data("a grid needs at least one panel".into()));
    }
    if let Some(l) = labels {
        if l.len() != panels.len() {
            return Err(Error::Data(format!(
                "{} labels for {} panels",
                l.len(),
                panels.len()
            )));
        }
    }
    let labels = labels.filter(|_| opts.label_height > 0 && font::ensure_font());
    let cols = opts.columns.clamp(1, panels.len());
    let rows = panels.len().div_ceil(cols);
    let cw = panels.iter().map(|p| p.width).max().unwrap_or(0);
    let ph = panels.iter().map(|p| p.height).max().unwrap_or(0);
    let lh = if labels.is_some() {
        opts.label_height
    } else {
        0
    };
    let ch = ph + lh;
    let g = opts.gap;
    let mut out = Image::new(
        cols * cw + (cols + 1) * g,
        rows * ch + (rows + 1) * g,
        opts.background,
    );
    for (i, p) in panels.iter().enumerate() {
        let (r, c) = (i / cols, i % cols);
        let x0 = g + c * (cw + g);
        let y0 = g + r * (ch + g);
        out.blit(p, x0 + (cw - p.width) / 2, y0 + (ph - p.height) / 2);
        if let Some(l) = labels {
            if let Ok(strip) = label_strip(&l[i], cw, lh, opts) {
                out.blit(&strip, x0, y0 + ph);
            }
        }
    }
    Ok(out)
}

/// A `width` × `height` strip with `text` centred in it.
fn label_strip(text: &str, width: usize, height: usize, opts: &GridOptions) -> Result<Image> {
    use plotters::prelude::*;
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    let bg = opts.background.map(|c| srgb8(f64::from(c)));
    let fg = opts.text.map(|c| srgb8(f64::from(c)));
    let mut buf: Vec<u8> = std::iter::repeat_n(bg, width * height).flatten().collect();
    let (Ok(wu), Ok(hu)) = (u32::try_from(width), u32::try_from(height)) else {
        return Err(Error::Data("label strip too large".into()));
    };
    {
        let root = BitMapBackend::with_buffer(&mut buf, (wu, hu)).into_drawing_area();
        let px = (height as f64 * 0.7).max(6.0);
        let colour = RGBColor(fg[0], fg[1], fg[2]);
        let style = TextStyle::from((font::FAMILY, px).into_font())
            .color(&colour)
            .pos(Pos::new(HPos::Center, VPos::Center));
        let xy = (
            i32::try_from(width / 2).unwrap_or(0),
            i32::try_from(height / 2).unwrap_or(0),
        );
        root.draw(&Text::new(text.to_string(), xy, style))
            .map_err(|e| Error::Data(format!("label: {e}")))?;
        root.present()
            .map_err(|e| Error::Data(format!("label: {e}")))?;
    }
    Image::from_srgb8(width, height, &buf)
}
