//! The CIE 1931 chromaticity diagram (plotters, SVG and PNG): the spectral
//! locus with wavelength labels, the line of purples, the sRGB gamut, the
//! D65 white point and any number of named points (a fit's ρd and ρs under
//! D65, say).
//!
//! The horseshoe is filled with pale, fully saturated approximations of its
//! colours (each cell's chromaticity in linear sRGB, negative channels cut
//! to 0, scaled to a maximum of 1 and mixed with white — outside the sRGB
//! triangle no display shows them truly). The point names are listed in the
//! legend when a font is available ([`font::ensure_font`]) and, always, in
//! the SVG's `<desc>` element.

use crate::colour::{
    monochromatic_xyz, spectral_locus, xy_to_xyz, xyz_to_linear_srgb, xyz_to_xy, D65_WHITE_XY,
    SRGB_PRIMARIES_XY,
};
use crate::render::font;
use crate::render::image::{encode_png_rgb8, srgb8};
use crate::render::plot::{draw_err, palette, plot_paths, DrawResult, XyChart};
use crate::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};

/// Width and height in pixels of the diagram (SVG and PNG).
pub const CHROMATICITY_SIZE: (u32, u32) = (720, 780);

/// The wavelengths (nm) labelled along the locus.
pub const LOCUS_LABELS_NM: [f64; 13] = [
    450.0, 470.0, 480.0, 490.0, 500.0, 510.0, 520.0, 540.0, 560.0, 580.0, 600.0, 620.0, 700.0,
];

/// The x range of the axes.
const X_RANGE: (f64, f64) = (-0.02, 0.85);
/// The y range of the axes.
const Y_RANGE: (f64, f64) = (-0.02, 0.90);
/// Fill cell size in xy in the PNG: fine.
const CELL_PNG: f64 = 0.005;
/// Fill cell size in xy in the SVG: coarser than [`CELL_PNG`], as the SVG
/// keeps one element per cell.
const CELL_SVG: f64 = 0.015;

/// True when `p` lies inside the closed polygon `poly` (even–odd rule).
fn inside(poly: &[(f64, f64)], p: (f64, f64)) -> bool {
    let mut c = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + n - 1) % n]);
        if (a.1 > p.1) != (b.1 > p.1) && p.0 < (b.0 - a.0) * (p.1 - a.1) / (b.1 - a.1) + a.0 {
            c = !c;
        }
    }
    c
}

/// The pale display colour of chromaticity `xy` for the fill.
fn fill_colour(xy: [f64; 2]) -> RGBColor {
    let rgb = xyz_to_linear_srgb(xy_to_xyz(xy, 1.0)).map(|c| c.max(0.0));
    let m = rgb.iter().copied().fold(0.0f64, f64::max);
    let rgb = if m > 0.0 {
        rgb.map(|c| c / m)
    } else {
        [1.0; 3]
    };
    // Mixed with white in linear light, then encoded.
    let pale = rgb.map(|c| srgb8(0.45 * c + 0.55));
    RGBColor(pale[0], pale[1], pale[2])
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// What the diagram shows: the named points and the spectral locus.
struct Diagram<'a> {
    /// The named points (x, y), drawn in palette order.
    points: &'a [(String, [f64; 2])],
    /// The spectral locus as (x, y), closed by the line of purples.
    locus: Vec<(f64, f64)>,
}

/// The anchor of a wavelength label whose outward direction (away from the
/// white point, y up) is (`ux`, `uy`): the label sits on the far side.
fn label_pos(ux: f64, uy: f64) -> Pos {
    let h = if ux > 0.35 {
        HPos::Left
    } else if ux < -0.35 {
        HPos::Right
    } else {
        HPos::Center
    };
    let v = if uy > 0.35 {
        VPos::Bottom
    } else if uy < -0.35 {
        VPos::Top
    } else {
        VPos::Center
    };
    Pos::new(h, v)
}

impl Diagram<'_> {
    /// Draws the diagram on `root`, with text (caption, axes, labels and
    /// legend) when `text`, the fill in cells of `cell` in xy.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        text: bool,
        cell: f64,
    ) -> DrawResult {
        let mut chart = Self::chart(root, text)?;
        Self::mesh(&mut chart, text)?;
        // The fill, over the grid and under everything else.
        self.fill(&mut chart, cell)?;
        // The locus and the line of purples.
        self.locus_lines(&mut chart, text)?;
        // Wavelength ticks and labels, pointing away from the white point.
        for &l in &LOCUS_LABELS_NM {
            Self::wavelength_label(&mut chart, text, l)?;
        }
        // The sRGB gamut and the white point.
        Self::gamut_and_white(&mut chart, text)?;
        // The given points, each in its own colour, outlined.
        self.named_points(&mut chart, text)?;
        if text {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.9))
                .border_style(BLACK)
                .label_font((font::FAMILY, 13))
                .draw()
                .map_err(draw_err)?;
        }
        Ok(())
    }

    /// The chart on `root`: margin, and caption and label areas when `text`.
    fn chart<'a, DB: DrawingBackend>(
        root: &'a DrawingArea<DB, Shift>,
        text: bool,
    ) -> std::result::Result<XyChart<'a, DB>, String> {
        let mut b = ChartBuilder::on(root);
        b.margin(16);
        if text {
            b.caption("CIE 1931 chromaticity diagram", (font::FAMILY, 22))
                .x_label_area_size(40)
                .y_label_area_size(50);
        }
        b.build_cartesian_2d(X_RANGE.0..X_RANGE.1, Y_RANGE.0..Y_RANGE.1)
            .map_err(draw_err)
    }

    /// The grid, with axis descriptions and labels when `text`.
    fn mesh<DB: DrawingBackend>(chart: &mut XyChart<'_, DB>, text: bool) -> DrawResult {
        let mut mesh = chart.configure_mesh();
        mesh.light_line_style(RGBColor(240, 240, 240))
            .bold_line_style(RGBColor(215, 215, 215));
        if text {
            mesh.x_desc("x")
                .y_desc("y")
                .label_style((font::FAMILY, 13))
                .x_label_formatter(&|v| format!("{v:.1}"))
                .y_label_formatter(&|v| format!("{v:.1}"));
        } else {
            mesh.disable_x_axis().disable_y_axis();
        }
        mesh.draw().map_err(draw_err)
    }

    /// The horseshoe's pale fill, in square cells of `cell` in xy.
    fn fill<DB: DrawingBackend>(&self, chart: &mut XyChart<'_, DB>, cell: f64) -> DrawResult {
        let mut cells = Vec::new();
        let (nx, ny) = (
            ((X_RANGE.1 - X_RANGE.0) / cell).ceil() as usize,
            ((Y_RANGE.1 - Y_RANGE.0) / cell).ceil() as usize,
        );
        for j in 0..ny {
            for i in 0..nx {
                let (x, y) = (X_RANGE.0 + cell * i as f64, Y_RANGE.0 + cell * j as f64);
                let c = (x + 0.5 * cell, y + 0.5 * cell);
                if inside(&self.locus, c) {
                    // Slightly oversized, so no seams show between cells.
                    let o = 0.1 * cell;
                    cells.push(Rectangle::new(
                        [(x - o, y - o), (x + cell + o, y + cell + o)],
                        fill_colour([c.0, c.1]).filled(),
                    ));
                }
            }
        }
        chart.draw_series(cells).map_err(draw_err)?;
        Ok(())
    }

    /// The spectral locus and the dashed line of purples, in the legend
    /// when `text`.
    fn locus_lines<DB: DrawingBackend>(
        &self,
        chart: &mut XyChart<'_, DB>,
        text: bool,
    ) -> DrawResult {
        let ann = chart
            .draw_series(LineSeries::new(
                self.locus.iter().copied(),
                BLACK.stroke_width(2),
            ))
            .map_err(draw_err)?;
        if text {
            ann.label("spectral locus (nm)").legend(|(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2))
            });
        }
        let purple = RGBColor(150, 40, 160);
        let ends = [
            *self.locus.last().unwrap_or(&(0.0, 0.0)),
            *self.locus.first().unwrap_or(&(0.0, 0.0)),
        ];
        let ann = chart
            .draw_series(DashedLineSeries::new(ends, 8, 5, purple.stroke_width(2)))
            .map_err(draw_err)?;
        if text {
            ann.label("line of purples").legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], purple.stroke_width(2))
            });
        }
        Ok(())
    }

    /// The tick at wavelength `l` (nm) on the locus and, when `text`, its
    /// label, both pointing away from the white point.
    fn wavelength_label<DB: DrawingBackend>(
        chart: &mut XyChart<'_, DB>,
        text: bool,
        l: f64,
    ) -> DrawResult {
        let Some(xyz) = monochromatic_xyz(l) else {
            return Ok(());
        };
        let [x, y] = xyz_to_xy(xyz);
        let (dx, dy) = (x - D65_WHITE_XY[0], y - D65_WHITE_XY[1]);
        let n = dx.hypot(dy).max(1e-9);
        let (ux, uy) = (dx / n, dy / n);
        // Pixel offsets: y grows downwards on the canvas.
        let tick = ((7.0 * ux).round() as i32, (-7.0 * uy).round() as i32);
        let at = ((16.0 * ux).round() as i32, (-16.0 * uy).round() as i32);
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), tick], BLACK.stroke_width(1)),
            ))
            .map_err(draw_err)?;
        if text {
            let label_style = TextStyle::from((font::FAMILY, 12).into_font()).color(&BLACK);
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((x, y))
                        + Text::new(format!("{l:.0}"), at, label_style.pos(label_pos(ux, uy))),
                ))
                .map_err(draw_err)?;
        }
        Ok(())
    }

    /// The sRGB gamut triangle and the D65 white point, in the legend when
    /// `text`.
    fn gamut_and_white<DB: DrawingBackend>(chart: &mut XyChart<'_, DB>, text: bool) -> DrawResult {
        let tri = RGBColor(60, 60, 60);
        let [r, g, bl] = SRGB_PRIMARIES_XY;
        let ann = chart
            .draw_series(LineSeries::new(
                [r, g, bl, r].map(|p| (p[0], p[1])),
                tri.stroke_width(1),
            ))
            .map_err(draw_err)?;
        if text {
            ann.label("sRGB gamut").legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], tri.stroke_width(1))
            });
        }
        let w = (D65_WHITE_XY[0], D65_WHITE_XY[1]);
        let ann = chart
            .draw_series(std::iter::once(Cross::new(w, 6, BLACK.stroke_width(2))))
            .map_err(draw_err)?;
        if text {
            ann.label("D65 white point")
                .legend(|(x, y)| Cross::new((x + 10, y), 5, BLACK.stroke_width(2)));
        }
        Ok(())
    }

    /// The named points, each in its palette colour and outlined, in the
    /// legend when `text`.
    fn named_points<DB: DrawingBackend>(
        &self,
        chart: &mut XyChart<'_, DB>,
        text: bool,
    ) -> DrawResult {
        for (i, (name, xy)) in self.points.iter().enumerate() {
            let col = palette(i);
            let p = (xy[0], xy[1]);
            let ann = chart
                .draw_series(std::iter::once(Circle::new(p, 6, col.filled())))
                .map_err(draw_err)?;
            if text {
                ann.label(name.as_str())
                    .legend(move |(x, y)| Circle::new((x + 10, y), 5, col.filled()));
            }
            chart
                .draw_series(std::iter::once(Circle::new(p, 6, BLACK.stroke_width(1))))
                .map_err(draw_err)?;
        }
        Ok(())
    }

    /// The SVG's `<title>` and `<desc>`: what is drawn, and every point.
    fn description(&self) -> String {
        let mut d = String::from("Spectral locus 360–830 nm, line of purples, sRGB gamut, D65 white point (0.3127, 0.3290). Points:");
        if self.points.is_empty() {
            d.push_str(" none.");
        }
        for (name, xy) in self.points {
            d.push_str(&format!(" {} (x {:.4}, y {:.4});", name, xy[0], xy[1]));
        }
        format!(
            "<title>CIE 1931 chromaticity diagram</title>\n<desc>{}</desc>\n",
            escape(&d)
        )
    }
}

fn plot_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::io(path, std::io::Error::other(format!("plot: {e}")))
}

/// The SVG and PNG paths of the diagram with file stem `stem`.
#[must_use]
pub fn chromaticity_paths(stem: &Path) -> [PathBuf; 2] {
    plot_paths(stem)
}

/// Draws the chromaticity diagram with the named `points` (x, y) to
/// `STEM.svg` and `STEM.png` ([`CHROMATICITY_SIZE`] pixels); returns the
/// files written.
///
/// # Errors
/// [`Error::Exists`] when, without `force`, either file exists (nothing is
/// written then); [`Error::Data`] for a point whose x or y is not finite;
/// [`Error::Io`].
pub fn chromaticity_diagram(
    points: &[(String, [f64; 2])],
    stem: &Path,
    force: bool,
) -> Result<Vec<PathBuf>> {
    if let Some((name, xy)) = points
        .iter()
        .find(|(_, xy)| !(xy[0].is_finite() && xy[1].is_finite()))
    {
        return Err(Error::Data(format!(
            "chromaticity point `{name}`: ({}, {}) is not a finite chromaticity",
            xy[0], xy[1]
        )));
    }
    let [svg, png] = chromaticity_paths(stem);
    if !force {
        for p in [&svg, &png] {
            if p.exists() {
                return Err(Error::Exists(p.clone()));
            }
        }
    }
    let fig = Diagram {
        points,
        locus: spectral_locus()
            .into_iter()
            .map(|(_, x, y)| (x, y))
            .collect(),
    };
    let text = font::ensure_font();
    let (w, h) = CHROMATICITY_SIZE;
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(&svg, e))?;
        fig.draw(&root, text, CELL_SVG)
            .map_err(|e| plot_err(&svg, e))?;
        root.present().map_err(|e| plot_err(&svg, e))?;
    }
    // The description goes right after the opening <svg …> tag.
    if let Some(end) = s
        .find("<svg")
        .and_then(|i| s[i..].find('>').map(|j| i + j + 1))
    {
        s.insert_str(end, &format!("\n{}", fig.description()));
    }
    crate::io::write_new_bytes(&svg, force, s.as_bytes())?;
    let mut buf = vec![255u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(&png, e))?;
        fig.draw(&root, text, CELL_PNG)
            .map_err(|e| plot_err(&png, e))?;
        root.present().map_err(|e| plot_err(&png, e))?;
    }
    crate::io::write_new_file(&png, force, |wr| {
        encode_png_rgb8(wr, &png, w as usize, h as usize, &buf)
    })?;
    Ok(vec![svg, png])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inside_the_horseshoe() {
        let locus: Vec<(f64, f64)> = spectral_locus()
            .into_iter()
            .map(|(_, x, y)| (x, y))
            .collect();
        assert!(inside(&locus, (0.3127, 0.329)));
        assert!(inside(&locus, (0.2, 0.6)));
        assert!(!inside(&locus, (0.7, 0.7)));
        assert!(!inside(&locus, (0.05, 0.05)));
        // The white point's fill is pale grey.
        let c = fill_colour(D65_WHITE_XY);
        assert!(c.0 > 240 && c.1 > 240 && c.2 > 240, "{c:?}");
    }
}
