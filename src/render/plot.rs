//! Plots of fits (plotters), each written as SVG and PNG:
//!
//! - [`error_vs_time`]: the fit traces, metric RMSE (log scale) against run
//!   time in seconds (log scale, since fits range from milliseconds to
//!   seconds), one line per model and solver, its final value marked;
//! - [`final_error_vs_time`]: one point per fit, final metric RMSE against
//!   total run time (both log scale);
//! - [`polar_slices`]: incidence-plane slices of a BRDF table at several θi —
//!   the data's points and each model's curve R(θv) in the plane
//!   φv ∈ {φi, φi + π}, drawn in polar form with the signed view angle
//!   θs ∈ [−90°, 90°] (θs > 0 on the forward side φv = φi + π, where the
//!   mirror direction θs = θi lies; the light is drawn at θs = −θi).
//!
//! Multi-channel values (RGB, spectral) are averaged over channels in the
//! slices (for the models, the average of R at each channel's wavelength).
//!
//! The two error plots need feature `fit` (they read [`crate::fit::FitReport`]s).
//!
//! Text (captions, axis labels, legends) needs a font ([`font::ensure_font`]);
//! without one the plots are drawn without text.

use crate::brdf::Brdf;
#[cfg(feature = "fit")]
use crate::fit::FitReport;
use crate::render::font;
use crate::render::image::encode_png_rgb8;
use crate::{Error, Result, SampleSet};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::f64::consts::FRAC_PI_2;
use std::path::{Path, PathBuf};

/// A categorical colour (Tableau 10), cycling.
#[must_use]
pub fn palette(i: usize) -> RGBColor {
    const P: [(u8, u8, u8); 10] = [
        (31, 119, 180),
        (255, 127, 14),
        (44, 160, 44),
        (214, 39, 40),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (127, 127, 127),
        (188, 189, 34),
        (23, 190, 207),
    ];
    let (r, g, b) = P[i % P.len()];
    RGBColor(r, g, b)
}

/// A drawing that can go to any plotters backend.
trait Figure {
    /// Pixel size of the figure.
    fn size(&self) -> (u32, u32);
    /// Draws onto `root`; `text` says whether a font is available.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        text: bool,
    ) -> Result<(), String>;
}

fn plot_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::io(path, std::io::Error::other(format!("plot: {e}")))
}

/// The SVG and PNG paths of a plot stem.
#[must_use]
pub fn plot_paths(stem: &Path) -> [PathBuf; 2] {
    [stem.with_extension("svg"), stem.with_extension("png")]
}

/// Writes `fig` as `STEM.svg` and `STEM.png` (white background).
fn write_figure(fig: &impl Figure, stem: &Path, force: bool) -> Result<Vec<PathBuf>> {
    let [svg, png] = plot_paths(stem);
    if !force {
        for p in [&svg, &png] {
            if p.exists() {
                return Err(Error::Exists(p.clone()));
            }
        }
    }
    let text = font::ensure_font();
    let (w, h) = fig.size();
    let s = figure_svg(fig, text).map_err(|e| plot_err(&svg, e))?;
    crate::io::write_new_bytes(&svg, force, s.as_bytes())?;
    let mut buf = vec![255u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(&png, e))?;
        fig.draw(&root, text).map_err(|e| plot_err(&png, e))?;
        root.present().map_err(|e| plot_err(&png, e))?;
    }
    crate::io::write_new_file(&png, force, |wr| {
        encode_png_rgb8(wr, &png, w as usize, h as usize, &buf)
    })?;
    Ok(vec![svg, png])
}

/// `fig` as SVG text (white background).
fn figure_svg(fig: &impl Figure, text: bool) -> Result<String, String> {
    let (w, h) = fig.size();
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        fig.draw(&root, text)?;
        root.present().map_err(draw_err)?;
    }
    Ok(s)
}

#[cfg(feature = "fit")]
/// `model / solver`, the label of a fit in plots and tables.
#[must_use]
pub fn fit_label(r: &FitReport) -> String {
    format!("{} / {}", r.model.name(), r.solver)
}

#[cfg(feature = "fit")]
/// A log-scale range covering the positive values of `it`, padded by a
/// factor `pad`; `fallback` when there are none.
fn log_range(it: impl Iterator<Item = f64>, pad: f64, fallback: (f64, f64)) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for v in it.filter(|v| v.is_finite() && *v > 0.0) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if hi <= 0.0 || !lo.is_finite() {
        return fallback;
    }
    if hi / lo < 10.0 {
        let mid = (hi * lo).sqrt();
        return (mid / 10f64.sqrt() / pad, mid * 10f64.sqrt() * pad);
    }
    (lo / pad, hi * pad)
}

/// `1e-3` at powers of ten, nothing between (log axes).
#[cfg(feature = "fit")]
fn decade_label(v: &f64) -> String {
    let l = v.log10();
    if (l - l.round()).abs() < 1e-6 {
        format!("1e{}", l.round() as i32)
    } else {
        String::new()
    }
}

#[cfg(feature = "fit")]
struct ErrorTimeFigure<'a> {
    reports: &'a [FitReport],
    traces: bool,
}

#[cfg(feature = "fit")]
impl ErrorTimeFigure<'_> {
    /// The (seconds, error) points of report `r`: its trace (when drawing
    /// traces) and its final value, with non-positive values left out.
    fn points(&self, r: &FitReport) -> Vec<(f64, f64)> {
        let mut pts: Vec<(f64, f64)> = if self.traces {
            r.trace.iter().map(|p| (p[0], p[1])).collect()
        } else {
            Vec::new()
        };
        pts.push((r.seconds, r.error.metric_rmse));
        pts.retain(|(t, e)| t.is_finite() && e.is_finite() && *e > 0.0);
        pts
    }
}

#[cfg(feature = "fit")]
impl Figure for ErrorTimeFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (900, 560)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        text: bool,
    ) -> Result<(), String> {
        let all: Vec<(f64, f64)> = self.reports.iter().flat_map(|r| self.points(r)).collect();
        let (x0, x1) = log_range(all.iter().map(|p| p.0), 1.5, (1e-4, 1.0));
        let (y0, y1) = log_range(all.iter().map(|p| p.1), 1.5, (1e-6, 1.0));
        let metric = self.reports.first().map_or("metric", |r| r.metric.name());
        let mut b = ChartBuilder::on(root);
        b.margin(16);
        if text {
            b.caption(
                if self.traces {
                    "Error against run time (fit traces)"
                } else {
                    "Final error against run time"
                },
                (font::FAMILY, 22),
            )
            .x_label_area_size(44)
            .y_label_area_size(78);
        }
        let mut chart = b
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
            .map_err(draw_err)?;
        {
            let mut mesh = chart.configure_mesh();
            if text {
                mesh.x_desc("run time (s)")
                    .y_desc(format!("RMSE ({metric} metric)"))
                    .x_label_formatter(&decade_label)
                    .y_label_formatter(&decade_label);
            } else {
                mesh.disable_x_axis().disable_y_axis();
            }
            mesh.draw().map_err(draw_err)?;
        }
        let clamp = |(t, e): (f64, f64)| (t.max(x0), e.clamp(y0, y1));
        for (i, r) in self.reports.iter().enumerate() {
            let col = palette(i);
            let pts: Vec<(f64, f64)> = self.points(r).into_iter().map(clamp).collect();
            let Some(&last) = pts.last() else {
                continue;
            };
            let ann = if self.traces && pts.len() > 1 {
                chart
                    .draw_series(LineSeries::new(pts.clone(), col.stroke_width(2)))
                    .map_err(draw_err)?
            } else {
                chart
                    .draw_series(std::iter::once(Circle::new(last, 6, col.filled())))
                    .map_err(draw_err)?
            };
            if text {
                ann.label(fit_label(r)).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(3))
                });
            }
            chart
                .draw_series(std::iter::once(Circle::new(last, 5, col.filled())))
                .map_err(draw_err)?;
        }
        if text && !self.reports.is_empty() {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerLeft)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font((font::FAMILY, 14))
                .draw()
                .map_err(draw_err)?;
        }
        Ok(())
    }
}

#[cfg(feature = "fit")]
/// Plots the fit traces of `reports` (metric RMSE against seconds, both log
/// scale, one line per model and solver, legend) to `STEM.svg` and
/// `STEM.png`; returns the files written.
///
/// # Errors
/// [`Error::Exists`] (either file, unless `force`), [`Error::Io`].
pub fn error_vs_time(reports: &[FitReport], stem: &Path, force: bool) -> Result<Vec<PathBuf>> {
    write_figure(
        &ErrorTimeFigure {
            reports,
            traces: true,
        },
        stem,
        force,
    )
}

#[cfg(feature = "fit")]
/// Plots each fit's final metric RMSE against its run time (a labelled
/// scatter, both log scale) to `STEM.svg` and `STEM.png`.
///
/// # Errors
/// As [`error_vs_time`].
pub fn final_error_vs_time(
    reports: &[FitReport],
    stem: &Path,
    force: bool,
) -> Result<Vec<PathBuf>> {
    write_figure(
        &ErrorTimeFigure {
            reports,
            traces: false,
        },
        stem,
        force,
    )
}

#[cfg(feature = "fit")]
/// The plot of [`error_vs_time`] as SVG text, in memory (for `brdfkit view`).
///
/// # Errors
/// [`Error::Data`] when plotters fails (no finite point to draw, say).
pub fn error_vs_time_svg(reports: &[FitReport]) -> Result<String> {
    figure_svg(
        &ErrorTimeFigure {
            reports,
            traces: true,
        },
        font::ensure_font(),
    )
    .map_err(|e| Error::Data(format!("error-against-time plot: {e}")))
}

/// One incidence-plane slice at a fixed θi.
#[derive(Debug, Clone, PartialEq)]
pub struct PolarSlice {
    /// The incidence angle θi (radians).
    pub theta_i: f64,
    /// Data points (signed θv in radians, R averaged over channels).
    pub data: Vec<(f64, f64)>,
    /// Curves (label, points (signed θv, R)); the tabulated data's curve, when
    /// given, comes first and is labelled `data`.
    pub curves: Vec<(String, Vec<(f64, f64)>)>,
}

/// How the radius of a polar slice shows R.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PolarScale {
    /// Radius ∝ R.
    Linear,
    /// Radius ∝ log10(R / floor), floor three decades below the largest R.
    Log,
}

/// The signed view angle of a sample in the incidence plane of its light:
/// +θv on the forward side (cos(φv − φi) < 0), −θv on the light's side.
#[must_use]
pub fn signed_view_angle(phi_i: f64, theta_v: f64, phi_v: f64) -> f64 {
    if (phi_v - phi_i).cos() < 0.0 {
        theta_v
    } else {
        -theta_v
    }
}

/// The incidence angles to slice a table at: when it has at most 24 distinct
/// θi (a goniometric table), up to `n` of them spread evenly (θi = 0 left out
/// when others exist); otherwise `n` angles evenly spread over (0°, 75°].
#[must_use]
pub fn slice_angles(data: &SampleSet, n: usize) -> Vec<f64> {
    let n = n.max(1);
    let mut distinct: Vec<f64> = Vec::new();
    for &t in data.theta_i() {
        if !distinct.iter().any(|d| (d - t).abs() < 1e-3) {
            distinct.push(t);
            if distinct.len() > 24 {
                break;
            }
        }
    }
    distinct.sort_by(f64::total_cmp);
    if distinct.len() > 1 {
        distinct.retain(|t| *t > 1e-3);
    }
    if !distinct.is_empty() && distinct.len() <= 24 {
        if distinct.len() <= n {
            return distinct;
        }
        return (0..n)
            .map(|k| distinct[(k * (distinct.len() - 1) + (n - 1) / 2) / (n - 1).max(1)])
            .collect();
    }
    (1..=n)
        .map(|k| (75.0 * k as f64 / n as f64).to_radians())
        .collect()
}

/// The mean over `data`'s channels of R at each channel's wavelength.
fn mean_eval(brdf: &dyn Brdf, data: &SampleSet, phi_i: f64, ti: f64, phi_v: f64, tv: f64) -> f64 {
    let ch = data.channels();
    let n = ch.len().max(1);
    (0..ch.len())
        .map(|c| brdf.eval(ch.wavelength(c), phi_i, ti, phi_v, tv))
        .sum::<f64>()
        / n as f64
}

/// At most this many data points are drawn per slice (evenly spread in
/// signed θv), so dense tables (MERL) do not hide the curves.
pub const MAX_SLICE_POINTS: usize = 240;

/// Incidence-plane slices of `data` at each angle of `theta_i` (radians).
///
/// Data points are the samples with |sin(φv − φi)| ≤ sin 3° and
/// |θi − θi,k| ≤ 1°; when fewer than 12 qualify, both tolerances double (up
/// to 24° and 8°) until enough do; at most [`MAX_SLICE_POINTS`] are kept,
/// evenly spread over the sorted angles. Curves: `tabulated` (labelled `data`)
/// and each of `fits`, evaluated at φi = 0, signed θv ∈ [−89.5°, 89.5°] in
/// 0.25° steps (isotropic models and tables do not depend on φi).
#[must_use]
pub fn incidence_plane_slices(
    data: &SampleSet,
    tabulated: Option<&dyn Brdf>,
    fits: &[(String, &dyn Brdf)],
    theta_i: &[f64],
) -> Vec<PolarSlice> {
    let nch = data.channels().len().max(1);
    theta_i
        .iter()
        .map(|&ti| {
            let mut tol_phi = 3f64.to_radians();
            let mut tol_theta = 1f64.to_radians();
            let mut pts = Vec::new();
            loop {
                pts.clear();
                for k in 0..data.len() {
                    let (pi, t, tv, pv) = (
                        data.phi_i()[k],
                        data.theta_i()[k],
                        data.theta_v()[k],
                        data.phi_v()[k],
                    );
                    if (t - ti).abs() <= tol_theta && (pv - pi).sin().abs() <= tol_phi.sin() {
                        let v = (0..data.channels().len())
                            .map(|c| data.values(c)[k])
                            .sum::<f64>()
                            / nch as f64;
                        pts.push((signed_view_angle(pi, tv, pv), v));
                    }
                }
                if pts.len() >= 12 || tol_phi >= 24f64.to_radians() {
                    break;
                }
                tol_phi *= 2.0;
                tol_theta *= 2.0;
            }
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            if pts.len() > MAX_SLICE_POINTS {
                let n = pts.len();
                pts = (0..MAX_SLICE_POINTS)
                    .map(|k| pts[k * (n - 1) / (MAX_SLICE_POINTS - 1)])
                    .collect();
            }
            let curve = |b: &dyn Brdf| -> Vec<(f64, f64)> {
                (-358..=358)
                    .map(|k| {
                        let s = (f64::from(k) * 0.25).to_radians();
                        let (tv, pv) = if s >= 0.0 {
                            (s, std::f64::consts::PI)
                        } else {
                            (-s, 0.0)
                        };
                        (s, mean_eval(b, data, 0.0, ti, pv, tv))
                    })
                    .collect()
            };
            let mut curves = Vec::new();
            if let Some(t) = tabulated {
                curves.push(("data".to_string(), curve(t)));
            }
            for (label, b) in fits {
                curves.push((label.clone(), curve(*b)));
            }
            PolarSlice {
                theta_i: ti,
                data: pts,
                curves,
            }
        })
        .collect()
}

struct PolarFigure<'a> {
    slices: &'a [PolarSlice],
    scale: PolarScale,
}

const PANEL_W: u32 = 480;
const PANEL_H: u32 = 300;

const LEGEND_ROW: u32 = 22;
const LEGEND_PER_ROW: usize = 3;

impl PolarFigure<'_> {
    fn cols(&self) -> usize {
        self.slices.len().clamp(1, 2)
    }
    fn rows(&self) -> usize {
        self.slices.len().max(1).div_ceil(self.cols())
    }
    /// Legend entries: (label, colour, is a line); the same in every slice.
    fn legend(&self) -> Vec<(String, RGBColor, bool)> {
        let mut out = Vec::new();
        let Some(first) = self.slices.first() else {
            return out;
        };
        let mut ci = 0;
        for (label, _) in &first.curves {
            out.push((label.clone(), curve_colour(label, &mut ci), true));
        }
        if self.slices.iter().any(|s| !s.data.is_empty()) {
            out.push(("samples".into(), BLACK, false));
        }
        out
    }
    fn legend_height(&self) -> u32 {
        let n = self.legend().len();
        if n == 0 {
            0
        } else {
            LEGEND_ROW * n.div_ceil(LEGEND_PER_ROW) as u32 + 8
        }
    }
}

/// The colour of a slice curve: dark grey for the data, the palette in order
/// for the fits (`ci` counts the fits seen).
fn curve_colour(label: &str, ci: &mut usize) -> RGBColor {
    if label == "data" {
        RGBColor(80, 80, 80)
    } else {
        let c = palette(*ci);
        *ci += 1;
        c
    }
}

impl Figure for PolarFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (
            PANEL_W * self.cols() as u32,
            PANEL_H * self.rows() as u32 + 36 + self.legend_height(),
        )
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        text: bool,
    ) -> Result<(), String> {
        let (head, body) = root.split_vertically(36);
        if text {
            let title = match self.scale {
                PolarScale::Linear => "Incidence-plane slices: R (1/sr), linear radius",
                PolarScale::Log => "Incidence-plane slices: R (1/sr), log radius (3 decades)",
            };
            head.draw_text(
                title,
                &TextStyle::from((font::FAMILY, 18).into_font())
                    .color(&BLACK)
                    .pos(Pos::new(HPos::Center, VPos::Center)),
                (
                    i32::try_from(PANEL_W as usize * self.cols() / 2).unwrap_or(0),
                    18,
                ),
            )
            .map_err(draw_err)?;
        }
        let (body, foot) = body.split_vertically(PANEL_H * self.rows() as u32);
        let panels = body.split_evenly((self.rows(), self.cols()));
        for (slice, area) in self.slices.iter().zip(panels.iter()) {
            self.draw_panel(slice, area, text)?;
        }
        if text {
            let colw =
                i32::try_from(foot.dim_in_pixel().0 as usize / LEGEND_PER_ROW).unwrap_or(300);
            let row = LEGEND_ROW as i32;
            for (i, (label, col, line)) in self.legend().into_iter().enumerate() {
                let i = i32::try_from(i).unwrap_or(0);
                let per = LEGEND_PER_ROW as i32;
                let (x, y) = (16 + (i % per) * colw, 4 + row / 2 + (i / per) * row);
                if line {
                    foot.draw(&PathElement::new(
                        vec![(x, y), (x + 24, y)],
                        col.stroke_width(3),
                    ))
                    .map_err(draw_err)?;
                } else {
                    foot.draw(&Circle::new((x + 12, y), 3, col.filled()))
                        .map_err(draw_err)?;
                }
                foot.draw_text(
                    &label,
                    &TextStyle::from((font::FAMILY, 14).into_font())
                        .color(&BLACK)
                        .pos(Pos::new(HPos::Left, VPos::Center)),
                    (x + 32, y),
                )
                .map_err(draw_err)?;
            }
        }
        Ok(())
    }
}

/// A chart with linear x and y axes.
pub(crate) type XyChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The result of one drawing step: plotters' errors as text.
pub(crate) type DrawResult = Result<(), String>;

/// A plotters drawing error as text.
pub(crate) fn draw_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    e.to_string()
}

/// The point at signed view angle `th` and normalised radius `rho` of a
/// polar panel (the normal pointing up).
fn polar_pos(th: f64, rho: f64) -> (f64, f64) {
    (rho * th.sin(), rho * th.cos())
}

/// How a polar panel maps R to a radius in [0, 1] (the outer ring).
#[derive(Debug, Clone, Copy)]
struct PolarRadius {
    /// Linear or log radius.
    scale: PolarScale,
    /// The R at the outer ring.
    rmax: f64,
    /// The R at the centre of a log panel (3 decades under `rmax`).
    floor: f64,
}

impl PolarRadius {
    /// The radius scale of slice `s`.
    fn of_slice(s: &PolarSlice, scale: PolarScale) -> Self {
        // Framed by the data (its points and its own curve) where there is
        // any, so one runaway fit does not flatten the plot; fits beyond it
        // are clipped at the outer ring.
        let max_of =
            |it: &mut dyn Iterator<Item = f64>| it.filter(|v| v.is_finite()).fold(0.0f64, f64::max);
        let mut rmax = max_of(
            &mut s.data.iter().map(|p| p.1).chain(
                s.curves
                    .iter()
                    .filter(|c| c.0 == "data")
                    .flat_map(|c| c.1.iter().map(|p| p.1)),
            ),
        );
        if rmax <= 0.0 {
            rmax = max_of(&mut s.curves.iter().flat_map(|c| c.1.iter().map(|p| p.1)));
        }
        let rmax = if rmax > 0.0 { rmax * 1.05 } else { 1.0 };
        PolarRadius {
            scale,
            rmax,
            floor: rmax * 1e-3,
        }
    }

    /// The radius of value `r` (non-finite and negative values at the
    /// centre, values beyond `rmax` on the outer ring).
    fn radius(&self, r: f64) -> f64 {
        let (rmax, floor) = (self.rmax, self.floor);
        let r = if r.is_finite() { r.max(0.0) } else { 0.0 };
        match self.scale {
            PolarScale::Linear => (r / rmax).min(1.0),
            PolarScale::Log => ((r / floor).max(1.0).log10() / (rmax / floor).log10()).min(1.0),
        }
    }

    /// The point of value `r` at signed view angle `th`.
    fn pos(&self, th: f64, r: f64) -> (f64, f64) {
        polar_pos(th, self.radius(r))
    }
}

impl PolarFigure<'_> {
    /// Draws slice `s` into `area`: its title (when `text`), the polar grid,
    /// the light, the curves and points, and the outer ring's value.
    fn draw_panel<DB: DrawingBackend>(
        &self,
        s: &PolarSlice,
        area: &DrawingArea<DB, Shift>,
        text: bool,
    ) -> DrawResult {
        let (title, plot) = area.split_vertically(if text { 26 } else { 4 });
        if text {
            title
                .draw_text(
                    &format!("θi = {:.1}°", s.theta_i.to_degrees()),
                    &TextStyle::from((font::FAMILY, 16).into_font())
                        .color(&BLACK)
                        .pos(Pos::new(HPos::Center, VPos::Center)),
                    (i32::try_from(title.dim_in_pixel().0 / 2).unwrap_or(0), 13),
                )
                .map_err(draw_err)?;
        }
        let inner = plot.margin(4, 10, 10, 10);
        let (w, h) = inner.dim_in_pixel();
        let (w, h) = (f64::from(w.max(1)), f64::from(h.max(1)));
        let px = (w / 2.2).min(h / 1.16);
        let xr = w / px / 2.0;
        let y0 = -0.08;
        let mut chart = ChartBuilder::on(&inner)
            .build_cartesian_2d(-xr..xr, y0..y0 + h / px)
            .map_err(draw_err)?;
        let radius = PolarRadius::of_slice(s, self.scale);
        draw_polar_grid(&mut chart)?;
        draw_light(&mut chart, s.theta_i)?;
        draw_slice_curves(&mut chart, s, &radius)?;
        if text {
            chart
                .draw_series(std::iter::once(Text::new(
                    format!(
                        "outer ring: R = {:.3e} (larger values clipped)",
                        radius.rmax
                    ),
                    (-xr + 0.02, y0 + 0.02),
                    TextStyle::from((font::FAMILY, 12).into_font())
                        .color(&RGBColor(90, 90, 90))
                        .pos(Pos::new(HPos::Left, VPos::Bottom)),
                )))
                .map_err(draw_err)?;
        }
        Ok(())
    }
}

/// The polar grid: rings at a quarter of the radius apart, spokes every 30°.
fn draw_polar_grid<DB: DrawingBackend>(chart: &mut XyChart<'_, DB>) -> DrawResult {
    let grid = RGBColor(200, 200, 200);
    for k in 1..=4 {
        let rho = f64::from(k) / 4.0;
        let arc: Vec<(f64, f64)> = (-90..=90)
            .map(|d| polar_pos(f64::from(d).to_radians(), rho))
            .collect();
        chart
            .draw_series(LineSeries::new(arc, grid.stroke_width(1)))
            .map_err(draw_err)?;
    }
    for d in (-90..=90).step_by(30) {
        let th = f64::from(d).to_radians();
        chart
            .draw_series(LineSeries::new(
                vec![(0.0, 0.0), polar_pos(th, 1.0)],
                grid.stroke_width(1),
            ))
            .map_err(draw_err)?;
    }
    Ok(())
}

/// The light at incidence `theta_i` and its mirror direction.
fn draw_light<DB: DrawingBackend>(chart: &mut XyChart<'_, DB>, theta_i: f64) -> DrawResult {
    // The light (−θi) and its mirror direction (+θi).
    let light = RGBColor(245, 200, 20);
    chart
        .draw_series(LineSeries::new(
            vec![(0.0, 0.0), polar_pos(-theta_i, 1.05)],
            light.stroke_width(2),
        ))
        .map_err(draw_err)?;
    chart
        .draw_series(LineSeries::new(
            vec![(0.0, 0.0), polar_pos(theta_i.min(FRAC_PI_2), 1.0)],
            light.mix(0.35).stroke_width(1),
        ))
        .map_err(draw_err)?;
    Ok(())
}

/// The curves of slice `s` and its data points, radii by `radius`.
fn draw_slice_curves<DB: DrawingBackend>(
    chart: &mut XyChart<'_, DB>,
    s: &PolarSlice,
    radius: &PolarRadius,
) -> DrawResult {
    // Fits first, the best on top; then the data's curve and points.
    let mut ci = 0;
    type Line = (RGBColor, Vec<(f64, f64)>, bool);
    let lines: Vec<Line> = s
        .curves
        .iter()
        .map(|(label, pts)| {
            let col = curve_colour(label, &mut ci);
            let line = pts.iter().map(|&(th, r)| radius.pos(th, r)).collect();
            (col, line, label == "data")
        })
        .collect();
    let (data_lines, mut fit_lines): (Vec<_>, Vec<_>) = lines.into_iter().partition(|l| l.2);
    fit_lines.reverse();
    for (col, line, is_data) in fit_lines.into_iter().chain(data_lines) {
        // The data's thin line on top of broad fits keeps both visible
        // where a fit matches.
        let width = if is_data { 1 } else { 3 };
        chart
            .draw_series(LineSeries::new(line, col.stroke_width(width)))
            .map_err(draw_err)?;
    }
    chart
        .draw_series(
            s.data
                .iter()
                .map(|&(th, r)| Circle::new(radius.pos(th, r), 2, BLACK.filled())),
        )
        .map_err(draw_err)?;
    Ok(())
}

/// Draws `slices` as polar plots (two per row, a legend under them) to `STEM.svg` and `STEM.png`.
///
/// # Errors
/// As [`error_vs_time`].
pub fn polar_slices(
    slices: &[PolarSlice],
    scale: PolarScale,
    stem: &Path,
    force: bool,
) -> Result<Vec<PathBuf>> {
    write_figure(&PolarFigure { slices, scale }, stem, force)
}

/// The plot of [`polar_slices`] as SVG text, in memory (for `brdfkit view`).
///
/// # Errors
/// [`Error::Data`] when plotters fails.
pub fn polar_slices_svg(slices: &[PolarSlice], scale: PolarScale) -> Result<String> {
    figure_svg(&PolarFigure { slices, scale }, font::ensure_font())
        .map_err(|e| Error::Data(format!("polar slice plot: {e}")))
}
