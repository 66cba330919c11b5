//! The `compare` report: `DIR/report.md` and `DIR/report.html` with a table
//! of the fits, plots of error against run time, polar incidence-plane slices
//! and rendered spheres.
//!
//! Files written into DIR (nothing is overwritten without `force`; every file
//! is checked before any is written):
//!
//! | file | content |
//! |---|---|
//! | `report.md`, `report.html` | the report |
//! | `error_vs_time.{svg,png}` | fit traces, metric RMSE against seconds |
//! | `final_error_vs_time.{svg,png}` | final metric RMSE against run time |
//! | `polar_slices.{svg,png}`, `polar_slices_log.{svg,png}` | incidence-plane slices, linear and log radius |
//! | `spheres.{png,exr}` | every sphere side by side, labelled |
//! | `sphere_data.{png,exr}` | the data's own sphere (only for a tabulated BRDF) |
//! | `sphere_MODEL_SOLVER.{png,exr}` | each fit's sphere |
//! | `colours.png` | the colours of spectral ρd, ρs under D65 (spectral data only) |
//! | `chromaticity.{svg,png}` | CIE 1931 xy diagram of those colours (spectral data only) |
//! | `fits.json` | the fit reports (feature `json`) |
//!
//! The EXR spheres hold linear radiance (lights of irradiance ≈ π, see
//! [`crate::render::sphere`]); the PNG spheres are the same images scaled by
//! one exposure, a power of two chosen so the reference sphere (the data's,
//! else the best fit's) has its 99th-percentile channel value near 0.8, then
//! sRGB-encoded. The exposure is stated in the report.
//!
//! Spectral data: the fits' spheres (their coefficients are sampled
//! spectra) and the data's own sphere integrate R(λ) against the CIE 1931
//! matching functions under D65 light ([`crate::render::spectral`]), rather
//! than sampling three wavelengths.

use crate::brdf::Brdf;
use crate::colour::{decode_srgb, spectrum_summary, ColourSummary, Illuminant};
use crate::fit::{FitReport, ParamValue};
use crate::render::chromaticity::{chromaticity_diagram, chromaticity_paths};
use crate::render::font;
use crate::render::image::{grid, GridOptions, Image};
use crate::render::plot::{
    error_vs_time, final_error_vs_time, fit_label, incidence_plane_slices, plot_paths,
    polar_slices, slice_angles, PolarScale,
};
use crate::render::spectral::{render_material_sphere, render_spectral_sphere, SpectralRgb};
use crate::render::sphere::{render_brdf_sphere, sphere_normal, SphereOptions};
use crate::spectrum::Channels;
use crate::{Error, Result, SampleSet, Spectrum};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Options of [`write_compare_report_with`].
#[derive(Debug, Clone, PartialEq)]
pub struct ReportOptions {
    /// Sphere size in pixels (256 by default).
    pub sphere_size: usize,
    /// Samples per pixel along each axis for the spheres (2 by default).
    pub supersample: usize,
    /// Number of incidence-plane slices (4 by default).
    pub slices: usize,
    /// Overwrite existing files.
    pub force: bool,
    /// Also write `report.html`.
    pub html: bool,
    /// Samples per pixel along each axis for the data's own sphere (1 by
    /// default: a measured table without a grid is looked up by a linear scan).
    pub data_supersample: usize,
    /// Where the data came from, shown in the report's header.
    pub source: Option<String>,
    /// How the data's own sphere was evaluated (e.g. "trilinear interpolation
    /// in the MERL table"), shown under the spheres.
    pub data_note: Option<String>,
}

impl Default for ReportOptions {
    fn default() -> Self {
        ReportOptions {
            sphere_size: 256,
            supersample: 2,
            slices: 4,
            force: false,
            html: true,
            data_supersample: 1,
            source: None,
            data_note: None,
        }
    }
}

/// Writes the compare report of `reports` (fits of `data`; `tabulated` is the
/// data as a BRDF when it is a measured table) into `dir` with default
/// options; returns the path of `report.md`.
///
/// # Errors
/// As [`write_compare_report_with`].
pub fn write_compare_report(
    dir: &Path,
    data: &SampleSet,
    tabulated: Option<&dyn Brdf>,
    reports: &[FitReport],
    force: bool,
) -> Result<PathBuf> {
    let opts = ReportOptions {
        force,
        ..ReportOptions::default()
    };
    write_compare_report_with(dir, data, tabulated, reports, &opts, &mut |_, _, _| {})
}

/// The rank order of `reports`: indices sorted by metric RMSE, best first
/// (NaN last, ties in input order).
#[must_use]
pub fn rank_order(reports: &[FitReport]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..reports.len()).collect();
    let key = |i: &usize| {
        let e = reports[*i].error.metric_rmse;
        if e.is_nan() {
            f64::INFINITY
        } else {
            e
        }
    };
    idx.sort_by(|a, b| key(a).total_cmp(&key(b)));
    idx
}

fn sanitize(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect()
}

/// The file stems of the fits' spheres, in rank order:
/// `sphere_MODEL_SOLVER`, with `_2`, `_3`, … for repeats, so the names stay
/// the same from run to run whatever the ranking.
fn sphere_stems(ranked: &[&FitReport]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for r in ranked {
        let base = format!(
            "sphere_{}_{}",
            sanitize(r.model.name()),
            sanitize(r.solver.name())
        );
        let mut stem = base.clone();
        let mut k = 1;
        while out.contains(&stem) {
            k += 1;
            stem = format!("{base}_{k}");
        }
        out.push(stem);
    }
    out
}

/// Every file [`write_compare_report_with`] writes for these inputs.
///
/// `colours.png` (the colours of spectral coefficients) and
/// `chromaticity.{svg,png}` (their chromaticity diagram) are listed only when
/// `spectral`.
#[must_use]
pub fn report_files(
    dir: &Path,
    reports: &[FitReport],
    tabulated: bool,
    spectral: bool,
    opts: &ReportOptions,
) -> Vec<PathBuf> {
    let mut out = vec![dir.join("report.md")];
    if spectral {
        out.push(dir.join("colours.png"));
        out.extend(chromaticity_paths(&dir.join("chromaticity")));
    }
    if opts.html {
        out.push(dir.join("report.html"));
    }
    for stem in [
        "error_vs_time",
        "final_error_vs_time",
        "polar_slices",
        "polar_slices_log",
    ] {
        out.extend(plot_paths(&dir.join(stem)));
    }
    let mut stems = vec!["spheres".to_string()];
    if tabulated {
        stems.push("sphere_data".into());
    }
    let ranked: Vec<&FitReport> = rank_order(reports).iter().map(|&i| &reports[i]).collect();
    stems.extend(sphere_stems(&ranked));
    for s in stems {
        out.push(dir.join(format!("{s}.png")));
        #[cfg(feature = "exr")]
        out.push(dir.join(format!("{s}.exr")));
    }
    #[cfg(feature = "json")]
    out.push(dir.join("fits.json"));
    out
}

/// A number with about four significant digits.
#[must_use]
pub fn fmt_num(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if !x.is_finite() {
        format!("{x}")
    } else if (1e-3..1e5).contains(&x.abs()) {
        let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 6) as usize;
        let s = format!("{x:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{x:.3e}")
    }
}

/// `name=value` pairs of a fit's parameters, per-channel values as `a:b:c`
/// (more than three channels as `N bands LO…HI`; `fits.json` has them all).
#[must_use]
pub fn fmt_params(r: &FitReport) -> String {
    r.params
        .iter()
        .map(|(k, v)| {
            let v = match v {
                ParamValue::Number(x) => fmt_num(*x),
                ParamValue::Channels(c) if c.len() > 3 => {
                    let lo = c.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    format!("{} bands {}…{}", c.len(), fmt_num(lo), fmt_num(hi))
                }
                ParamValue::Channels(c) => {
                    c.iter().map(|x| fmt_num(*x)).collect::<Vec<_>>().join(":")
                }
                ParamValue::Word(w) => w.clone(),
            };
            format!("{k}={v}")
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The 99th percentile of the largest channel over the sphere's pixels.
fn p99(img: &Image) -> f64 {
    let mut v: Vec<f32> = Vec::new();
    for y in 0..img.height() {
        for x in 0..img.width() {
            if sphere_normal(img.width(), x, y).is_some() {
                if let Some(p) = img.get(x, y) {
                    v.push(p[0].max(p[1]).max(p[2]));
                }
            }
        }
    }
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f32::total_cmp);
    f64::from(v[((v.len() - 1) * 99) / 100])
}

/// The power-of-two exposure that maps `reference`'s 99th percentile near
/// 0.8, within 2^±6 (1 for a black reference).
#[must_use]
pub fn auto_exposure(reference: &Image) -> f64 {
    let p = p99(reference);
    if !(p.is_finite() && p > 0.0) {
        return 1.0;
    }
    2f64.powi(((0.8 / p).log2().round() as i32).clamp(-6, 6))
}

struct Rendered {
    stem: String,
    label: String,
    img: Image,
}

/// `#rrggbb (x, y; Y)` of a colour, with "out of gamut" when clipped.
fn colour_cell(c: &ColourSummary) -> String {
    format!(
        "{} (x {:.3}, y {:.3}, Y {:.3}){}",
        c.hex,
        c.xy[0],
        c.xy[1],
        c.xyz[1],
        if c.in_gamut { "" } else { ", out of gamut" }
    )
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn md_escape(s: &str) -> String {
    s.replace('|', "\\|")
}

/// Writes the compare report into `dir` (created if missing) and returns the
/// path of `report.md`. `progress(done, total, what)` is called as each
/// picture is finished.
///
/// # Errors
/// [`Error::Exists`] when, without `opts.force`, any output exists (nothing
/// is written then); [`Error::Data`] when `reports` is empty or the sphere
/// size is 0; [`Error::Io`].
pub fn write_compare_report_with(
    dir: &Path,
    data: &SampleSet,
    tabulated: Option<&dyn Brdf>,
    reports: &[FitReport],
    opts: &ReportOptions,
    progress: &mut dyn FnMut(usize, usize, &str),
) -> Result<PathBuf> {
    check_report(dir, data, tabulated, reports, opts)?;
    let order = rank_order(reports);
    let spectral = matches!(data.channels(), Channels::Spectral(_));
    let total = 5 + reports.len() + usize::from(tabulated.is_some()) + usize::from(spectral);
    let mut steps = Steps {
        done: 0,
        total,
        progress,
    };
    let report = Report {
        dir,
        data,
        tabulated,
        opts,
        ranked: order.iter().map(|&i| reports[i].clone()).collect(),
        spectral,
    };
    let angles = report.write_plots(&mut steps)?;
    let spheres = report.render_spheres(&mut steps);
    let exposure = report.write_spheres(&spheres)?;
    #[cfg(feature = "json")]
    report.write_json()?;
    report.write_documents(&spheres, exposure, &angles, &mut steps)
}

/// Checks the inputs of [`write_compare_report_with`] and creates `dir`:
/// [`Error::Data`] without fits or for a 0 sphere size, [`Error::Exists`]
/// when, without `opts.force`, any output exists.
fn check_report(
    dir: &Path,
    data: &SampleSet,
    tabulated: Option<&dyn Brdf>,
    reports: &[FitReport],
    opts: &ReportOptions,
) -> Result<()> {
    if reports.is_empty() {
        return Err(Error::Data(
            "a compare report needs at least one fit".into(),
        ));
    }
    if opts.sphere_size == 0 {
        return Err(Error::Data("sphere size must be at least 1 pixel".into()));
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    if !opts.force {
        let spectral = matches!(data.channels(), Channels::Spectral(_));
        if let Some(p) = report_files(dir, reports, tabulated.is_some(), spectral, opts)
            .into_iter()
            .find(|p| p.exists())
        {
            return Err(Error::Exists(p));
        }
    }
    Ok(())
}

/// The report's progress: pictures finished out of `total`, each passed on
/// to the caller's callback.
struct Steps<'p> {
    /// Steps finished so far.
    done: usize,
    /// Steps in all.
    total: usize,
    /// The caller's `progress(done, total, what)`.
    progress: &'p mut dyn FnMut(usize, usize, &str),
}

impl Steps<'_> {
    /// Marks the step `what` finished.
    fn step(&mut self, what: &str) {
        self.done += 1;
        (self.progress)(self.done, self.total, what);
    }
}

/// What every part of the report is written from.
struct Report<'a> {
    /// The output directory.
    dir: &'a Path,
    /// The fitted samples.
    data: &'a SampleSet,
    /// The data as a BRDF, when it is a measured table.
    tabulated: Option<&'a dyn Brdf>,
    /// The report's options.
    opts: &'a ReportOptions,
    /// The fits in rank order, best first.
    ranked: Vec<FitReport>,
    /// Whether the data is spectral.
    spectral: bool,
}

impl Report<'_> {
    /// Writes the error-against-time plots and the polar slices; returns
    /// the slices' incidence angles (radians).
    fn write_plots(&self, steps: &mut Steps<'_>) -> Result<Vec<f64>> {
        let (dir, force) = (self.dir, self.opts.force);
        let ranked = &self.ranked;
        // Plots.
        error_vs_time(ranked, &dir.join("error_vs_time"), force)?;
        steps.step("error against run time");
        final_error_vs_time(ranked, &dir.join("final_error_vs_time"), force)?;
        steps.step("final error against run time");
        let angles = slice_angles(self.data, self.opts.slices);
        let fits: Vec<(String, &dyn Brdf)> = ranked
            .iter()
            .enumerate()
            .map(|(k, r)| (format!("{}. {}", k + 1, fit_label(r)), r.material.as_brdf()))
            .collect();
        let slices = incidence_plane_slices(self.data, self.tabulated, &fits, &angles);
        polar_slices(
            &slices,
            PolarScale::Linear,
            &dir.join("polar_slices"),
            force,
        )?;
        steps.step("polar slices");
        polar_slices(
            &slices,
            PolarScale::Log,
            &dir.join("polar_slices_log"),
            force,
        )?;
        steps.step("polar slices (log)");
        Ok(angles)
    }

    /// Renders the spheres: the data's own (when tabulated), then each fit
    /// by rank.
    fn render_spheres(&self, steps: &mut Steps<'_>) -> Vec<Rendered> {
        let opts = self.opts;
        // Spheres.
        let sopts = SphereOptions {
            size: opts.sphere_size,
            supersample: opts.supersample.max(1),
            ..SphereOptions::default()
        };
        let mut spheres: Vec<Rendered> = Vec::new();
        if let Some(t) = self.tabulated {
            let dopts = SphereOptions {
                supersample: opts.data_supersample.max(1),
                ..sopts.clone()
            };
            // A spectral table through the matching functions, one evaluation
            // per band (it is linear in λ between them).
            let img = if self.spectral {
                render_spectral_sphere(t, &dopts, &SpectralRgb::for_channels(self.data.channels()))
            } else {
                render_brdf_sphere(t, &dopts)
            };
            spheres.push(Rendered {
                stem: "sphere_data".into(),
                label: "data".into(),
                img,
            });
            steps.step("data sphere");
        }
        let stems = sphere_stems(&self.ranked.iter().collect::<Vec<_>>());
        for (k, (r, stem)) in self.ranked.iter().zip(stems).enumerate() {
            spheres.push(Rendered {
                stem,
                label: format!("{}. {}", k + 1, fit_label(r)),
                img: render_material_sphere(&r.material, &sopts),
            });
            steps.step(&format!("sphere of {}", fit_label(r)));
        }
        spheres
    }

    /// Writes each sphere and the labelled grid of them (PNG exposed, EXR
    /// linear); returns the PNG exposure, chosen from the first sphere.
    fn write_spheres(&self, spheres: &[Rendered]) -> Result<f64> {
        let (dir, force) = (self.dir, self.opts.force);
        let exposure = auto_exposure(&spheres[0].img);
        for s in spheres {
            s.img
                .scaled(exposure)
                .write_png(&dir.join(format!("{}.png", s.stem)), force)?;
            #[cfg(feature = "exr")]
            s.img
                .write_exr(&dir.join(format!("{}.exr", s.stem)), force)?;
        }
        let labels: Vec<String> = spheres.iter().map(|s| s.label.clone()).collect();
        let gopts = GridOptions {
            columns: 4,
            gap: 6,
            label_height: 24,
            ..GridOptions::default()
        };
        let exposed: Vec<Image> = spheres.iter().map(|s| s.img.scaled(exposure)).collect();
        let refs: Vec<&Image> = exposed.iter().collect();
        grid(&refs, Some(&labels), &gopts)?.write_png(&dir.join("spheres.png"), force)?;
        #[cfg(feature = "exr")]
        {
            let refs: Vec<&Image> = spheres.iter().map(|s| &s.img).collect();
            grid(&refs, None, &gopts)?.write_exr(&dir.join("spheres.exr"), force)?;
        }
        Ok(exposure)
    }

    /// Writes `fits.json`, the ranked fit reports.
    #[cfg(feature = "json")]
    fn write_json(&self) -> Result<()> {
        let json = serde_json::to_string_pretty(&self.ranked)
            .map_err(|e| Error::Data(format!("fit reports as JSON: {e}")))?;
        crate::io::write_new_bytes(
            &self.dir.join("fits.json"),
            self.opts.force,
            json.as_bytes(),
        )
    }

    /// Writes the coefficient colours and chromaticity diagram (spectral
    /// data), then `report.md` and `report.html`; returns the path of
    /// `report.md`.
    fn write_documents(
        &self,
        spheres: &[Rendered],
        exposure: f64,
        angles: &[f64],
        steps: &mut Steps<'_>,
    ) -> Result<PathBuf> {
        let (dir, force, opts) = (self.dir, self.opts.force, self.opts);
        // The documents.
        let doc = Doc {
            data: self.data,
            tabulated: self.tabulated.is_some(),
            ranked: &self.ranked,
            spheres,
            exposure,
            angles,
            source: opts.source.as_deref(),
            data_note: opts.data_note.as_deref(),
            colours: coefficient_colours(self.data, &self.ranked),
        };
        if !doc.colours.is_empty() {
            write_colours_image(&doc.colours, &dir.join("colours.png"), force)?;
        }
        if self.spectral {
            chromaticity_diagram(
                &chromaticity_points(&doc.colours),
                &dir.join("chromaticity"),
                force,
            )?;
            steps.step("chromaticity diagram");
        }
        let md_path = dir.join("report.md");
        crate::io::write_new_bytes(&md_path, force, doc.markdown().as_bytes())?;
        if opts.html {
            crate::io::write_new_bytes(&dir.join("report.html"), force, doc.html().as_bytes())?;
        }
        steps.step("report");
        Ok(md_path)
    }
}

struct Doc<'a> {
    data: &'a SampleSet,
    tabulated: bool,
    ranked: &'a [FitReport],
    spheres: &'a [Rendered],
    exposure: f64,
    angles: &'a [f64],
    source: Option<&'a str>,
    data_note: Option<&'a str>,
    colours: Vec<CoefficientColours>,
}

/// The display colours (under D65) of one fit's ρd and ρs.
struct CoefficientColours {
    label: String,
    rho_d: ColourSummary,
    rho_s: Option<ColourSummary>,
}

/// The colours of the fitted coefficients, for spectral data only (RGB
/// coefficients are shown by the spheres directly).
fn coefficient_colours(data: &SampleSet, ranked: &[FitReport]) -> Vec<CoefficientColours> {
    if !matches!(data.channels(), Channels::Spectral(_)) {
        return Vec::new();
    }
    let d65 = |s: &Spectrum| spectrum_summary(s, Illuminant::D65);
    ranked
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let coef = |name: &str| {
                r.material
                    .param_values()
                    .into_iter()
                    .find_map(|(k, v)| match v {
                        crate::bases::ModelValue::Spectrum(s) if k == name => Some(s),
                        _ => None,
                    })
            };
            CoefficientColours {
                label: format!("{}. {}", k + 1, fit_label(r)),
                rho_d: d65(&coef("rho_d").unwrap_or_default()),
                rho_s: coef("rho_s").as_ref().map(d65),
            }
        })
        .collect()
}

/// The points of the chromaticity diagram: each fit's ρd and ρs (as
/// `RANK. MODEL / SOLVER ρd`), leaving out black coefficients, which have no
/// chromaticity.
fn chromaticity_points(colours: &[CoefficientColours]) -> Vec<(String, [f64; 2])> {
    let mut out = Vec::new();
    for c in colours {
        for (name, col) in [("ρd", Some(&c.rho_d)), ("ρs", c.rho_s.as_ref())] {
            if let Some(col) = col.filter(|col| col.xyz.iter().sum::<f64>() > 1e-12) {
                out.push((format!("{} {name}", c.label), col.xy));
            }
        }
    }
    out
}

/// One swatch pair per fit (ρd left, ρs right), labelled.
fn write_colours_image(colours: &[CoefficientColours], path: &Path, force: bool) -> Result<()> {
    let lin = |c: &ColourSummary| decode_srgb(c.rgb).map(|v| v as f32);
    let panels: Vec<Image> = colours
        .iter()
        .map(|c| {
            let d = lin(&c.rho_d);
            // No specular lobe (Lambert): the background shows through.
            let s = c.rho_s.as_ref().map_or([1.0; 3], lin);
            Image::from_fn(240, 40, |x, _| if x < 120 { d } else { s })
        })
        .collect();
    let refs: Vec<&Image> = panels.iter().collect();
    let labels: Vec<String> = colours.iter().map(|c| c.label.clone()).collect();
    let g = grid(
        &refs,
        Some(&labels),
        &GridOptions {
            columns: 3,
            gap: 8,
            background: [1.0; 3],
            text: [0.0; 3],
            label_height: 20,
        },
    )?;
    g.write_png(path, force)
}

const HEADERS: [&str; 11] = [
    "rank",
    "model",
    "solver",
    "parameters",
    "metric RMSE",
    "RMSE (1/sr)",
    "relative RMSE",
    "max abs error",
    "time (s)",
    "iterations",
    "converged",
];

impl Doc<'_> {
    fn rows(&self) -> Vec<[String; 11]> {
        self.ranked
            .iter()
            .enumerate()
            .map(|(k, r)| {
                [
                    (k + 1).to_string(),
                    r.model.name().to_string(),
                    r.solver.to_string(),
                    fmt_params(r),
                    fmt_num(r.error.metric_rmse),
                    fmt_num(r.error.rmse),
                    fmt_num(r.error.relative_rmse),
                    fmt_num(r.error.max_abs),
                    fmt_num(r.seconds),
                    r.iterations.to_string(),
                    if r.converged { "yes" } else { "no" }.to_string(),
                ]
            })
            .collect()
    }

    fn summary(&self) -> Vec<String> {
        let d = self.data;
        let channels = match d.channels() {
            Channels::Mono => "one channel".to_string(),
            Channels::Rgb => "RGB".to_string(),
            Channels::Spectral(l) => format!("{} spectral bands", l.len()),
        };
        let metric = self.ranked.first().map_or("?", |r| r.metric.name());
        let mut out = Vec::new();
        if let Some(s) = self.source {
            out.push(format!("Data: `{s}`"));
        }
        out.push(format!(
            "{} samples ({channels}); metric `{metric}`.",
            d.len()
        ));
        if let Some(best) = self.ranked.first() {
            out.push(format!(
                "Best fit: {} ({}) with metric RMSE {} in {} s.",
                best.model.name(),
                best.solver,
                fmt_num(best.error.metric_rmse),
                fmt_num(best.seconds)
            ));
        }
        out
    }

    fn notes(&self) -> Vec<String> {
        let mut out = Vec::new();
        for r in self.ranked {
            for n in &r.notes {
                out.push(format!("{}: {n}", fit_label(r)));
            }
        }
        if !font::ensure_font() {
            out.push(
                "Text is switched off (BRDFKIT_NO_FONT is set), so the plots have no text.".into(),
            );
        }
        if matches!(self.data.channels(), Channels::Spectral(_)) {
            out.push(
                "Spectral data: the spheres integrate R(λ) against the CIE 1931 colour-matching functions under D65 light (the data's sphere at its own bands, the fits' at 380–780 nm every 10 nm and their own bands), as do the coefficient colours above."
                    .into(),
            );
        }
        out
    }

    fn sphere_text(&self) -> String {
        let ev = self.exposure.log2().round() as i32;
        format!(
            "A unit sphere seen from +z under a key light from the upper left and a dim fill light from the right. {} PNG exposure ×{} ({ev:+} EV) for all spheres; the EXR files hold the unscaled linear radiance.",
            if self.tabulated {
                "The first sphere is the measured data itself, then each fit by rank."
            } else {
                "The data is a scattered sample table, so only the fits are rendered, by rank."
            },
            fmt_num(self.exposure)
        ) + &self
            .data_note
            .filter(|_| self.tabulated)
            .map(|n| format!(" The data sphere uses {n}."))
            .unwrap_or_default()
    }

    /// The energy table: a header row (fit, then one column per incidence
    /// angle) and one row per fit with its directional albedo — the value,
    /// or the range over the channels — marked where it exceeds 1.
    fn energy_rows(&self) -> Option<(Vec<String>, Vec<Vec<String>>)> {
        let first = self.ranked.iter().find_map(|r| r.albedo.as_ref())?;
        let mut head = vec!["fit".to_string()];
        head.extend(first.rows.iter().map(|r| format!("a({}°)", r.theta_deg)));
        head.push("± bound".into());
        let rows = self
            .ranked
            .iter()
            .filter_map(|r| r.albedo.as_ref().map(|a| (r, a)))
            .map(|(r, a)| {
                let mut row = vec![fit_label(r)];
                let mut bound = 0.0f64;
                for ar in &a.rows {
                    let lo = ar.albedo.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = ar.albedo.iter().copied().fold(0.0, f64::max);
                    bound = ar.error.iter().copied().fold(bound, f64::max);
                    let mut cell = if ar.albedo.len() > 1 && hi - lo > 5e-5 {
                        format!("{lo:.4}–{hi:.4}")
                    } else {
                        format!("{hi:.4}")
                    };
                    if ar.albedo.iter().zip(&ar.error).any(|(v, e)| v - e > 1.0) {
                        cell.push_str(" (> 1)");
                    }
                    row.push(cell);
                }
                row.push(format!("{bound:.1e}"));
                row
            })
            .collect();
        Some((head, rows))
    }

    /// The sentence under the energy table.
    fn energy_text(&self) -> String {
        let over: Vec<String> = self
            .ranked
            .iter()
            .filter(|r| r.albedo.as_ref().is_some_and(|a| !a.notes.is_empty()))
            .map(fit_label)
            .collect();
        let mut t = "Directional albedo a(θi) = ∫ R cos θv dωv of each fitted material (the range over the channels where they differ), by quadrature around the lobe's peak; the bound is the difference of two resolutions plus 1e-9 of the value.".to_string();
        if over.is_empty() {
            t.push_str(" No fit reflects more energy than it receives.");
        } else {
            t.push_str(&format!(
                " Above 1 — the fit creates energy — for: {}.",
                over.join(", ")
            ));
        }
        t
    }

    fn angles_text(&self) -> String {
        self.angles
            .iter()
            .map(|a| format!("{:.1}°", a.to_degrees()))
            .collect::<Vec<_>>()
            .join(", ")
    }

    fn markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# brdfkit compare report\n");
        for l in self.summary() {
            let _ = writeln!(s, "{l}  ");
        }
        let _ = writeln!(s, "\n## Fits\n");
        md_table(&mut s, &HEADERS, self.rows());
        let _ = writeln!(
            s,
            "\nRank by metric RMSE. RMSE and max abs error are on R in 1/sr; relative RMSE is RMSE over the RMS of the data.\n"
        );
        if let Some((head, rows)) = self.energy_rows() {
            let _ = writeln!(s, "## Energy\n");
            md_table(&mut s, &head, rows);
            let _ = writeln!(s, "\n{}\n", self.energy_text());
        }
        self.markdown_figures(&mut s);
        self.markdown_colours(&mut s);
        let notes = self.notes();
        if !notes.is_empty() {
            let _ = writeln!(s, "\n## Notes\n");
            for n in notes {
                let _ = writeln!(s, "- {n}");
            }
        }
        s
    }

    /// The markdown report's figures: error against run time, the
    /// incidence-plane slices and the spheres.
    fn markdown_figures(&self, s: &mut String) {
        let _ = writeln!(s, "## Error against run time\n");
        let _ = writeln!(
            s,
            "![error against run time](error_vs_time.png) ([SVG](error_vs_time.svg))\n"
        );
        let _ = writeln!(
            s,
            "![final error against run time](final_error_vs_time.png) ([SVG](final_error_vs_time.svg))\n"
        );
        let _ = writeln!(s, "## Incidence-plane slices\n");
        let _ = writeln!(
            s,
            "θi = {}. Points: samples within a few degrees of the incidence plane; curves: each fit (and the data, when it is a table). The light is the orange ray on the left, its mirror direction the faint ray on the right.\n",
            self.angles_text()
        );
        let _ = writeln!(
            s,
            "![polar slices](polar_slices.png) ([SVG](polar_slices.svg))\n"
        );
        let _ = writeln!(
            s,
            "![polar slices, log radius](polar_slices_log.png) ([SVG](polar_slices_log.svg))\n"
        );
        let _ = writeln!(s, "## Spheres\n");
        let _ = writeln!(s, "{}\n", self.sphere_text());
        let _ = writeln!(s, "![spheres](spheres.png)\n");
        for r in self.spheres {
            let _ = write!(s, "- {}: [PNG]({}.png)", r.label, r.stem);
            #[cfg(feature = "exr")]
            let _ = write!(s, ", [EXR]({}.exr)", r.stem);
            let _ = writeln!(s);
        }
    }

    /// The markdown report's colours of the fitted coefficients (none for
    /// a fit without them).
    fn markdown_colours(&self, s: &mut String) {
        if self.colours.is_empty() {
            return;
        }
        let _ = writeln!(s, "\n## Colours of the fitted coefficients\n");
        let _ = writeln!(
            s,
            "Reflectance spectra ρd(λ), ρs(λ) under D65 as sRGB (white: Y = 1; clipped to the gamut where marked).\n"
        );
        let _ = writeln!(
            s,
            "![coefficient colours](colours.png) (each fit: ρd left, ρs right)\n"
        );
        let _ = writeln!(
            s,
            "![chromaticity diagram](chromaticity.png) ([SVG](chromaticity.svg)): the CIE 1931 xy chromaticities of the coefficients above, with the spectral locus, the sRGB gamut and the D65 white point.\n"
        );
        let _ = writeln!(s, "| fit | ρd | ρs |\n|---|---|---|");
        for c in &self.colours {
            let _ = writeln!(
                s,
                "| {} | {} | {} |",
                md_escape(&c.label),
                colour_cell(&c.rho_d),
                c.rho_s.as_ref().map_or("–".to_string(), colour_cell)
            );
        }
    }

    /// The HTML report.
    fn html(&self) -> String {
        let mut s = String::new();
        self.html_head(&mut s);
        let _ = writeln!(s, "<h2>Fits</h2>\n<table><tr>");
        html_table_rows(&mut s, &HEADERS, self.rows());
        let _ = writeln!(s, "</table>\n<p>Rank by metric RMSE. RMSE and max abs error are on R in 1/sr; relative RMSE is RMSE over the RMS of the data.</p>");
        if let Some((head, rows)) = self.energy_rows() {
            let _ = writeln!(s, "<h2>Energy</h2>\n<table><tr>");
            html_table_rows(&mut s, &head, rows);
            let _ = writeln!(s, "</table>\n<p>{}</p>", html_escape(&self.energy_text()));
        }
        self.html_plots(&mut s);
        self.html_spheres(&mut s);
        self.html_colours(&mut s);
        self.html_notes(&mut s);
        let _ = writeln!(s, "</body></html>");
        s
    }

    /// The HTML report's head, title and summary.
    fn html_head(&self, s: &mut String) {
        let _ = writeln!(
            s,
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>brdfkit compare report</title>\n<style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em}}table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:3px 8px;text-align:left}}th{{background:#f2f2f2}}img{{max-width:100%}}</style></head><body>"
        );
        let _ = writeln!(s, "<h1>brdfkit compare report</h1>");
        for l in self.summary() {
            let _ = writeln!(s, "<p>{}</p>", html_escape(&l.replace('`', "")));
        }
    }

    /// The HTML sections of the error plots and the polar slices.
    fn html_plots(&self, s: &mut String) {
        let _ = writeln!(s, "<h2>Error against run time</h2>");
        let _ = writeln!(
            s,
            "<p><img src=\"error_vs_time.svg\" alt=\"error against run time\"></p>"
        );
        let _ = writeln!(
            s,
            "<p><img src=\"final_error_vs_time.svg\" alt=\"final error against run time\"></p>"
        );
        let _ = writeln!(s, "<h2>Incidence-plane slices</h2>");
        let _ = writeln!(
            s,
            "<p>θi = {}. Points: samples within a few degrees of the incidence plane; curves: each fit (and the data, when it is a table).</p>",
            html_escape(&self.angles_text())
        );
        let _ = writeln!(
            s,
            "<p><img src=\"polar_slices.svg\" alt=\"polar slices\"></p>"
        );
        let _ = writeln!(
            s,
            "<p><img src=\"polar_slices_log.svg\" alt=\"polar slices, log radius\"></p>"
        );
    }

    /// The HTML section of the spheres: the text, the grid and each
    /// sphere's files.
    fn html_spheres(&self, s: &mut String) {
        let _ = writeln!(
            s,
            "<h2>Spheres</h2>\n<p>{}</p>",
            html_escape(&self.sphere_text())
        );
        let _ = writeln!(s, "<p><img src=\"spheres.png\" alt=\"spheres\"></p>\n<ul>");
        for r in self.spheres {
            let _ = write!(
                s,
                "<li>{}: <a href=\"{}.png\">PNG</a>",
                html_escape(&r.label),
                r.stem
            );
            #[cfg(feature = "exr")]
            let _ = write!(s, ", <a href=\"{}.exr\">EXR</a>", r.stem);
            let _ = writeln!(s, "</li>");
        }
        let _ = writeln!(s, "</ul>");
    }

    /// The HTML section of the coefficient colours (spectral data only).
    fn html_colours(&self, s: &mut String) {
        if !self.colours.is_empty() {
            let _ = writeln!(s, "<h2>Colours of the fitted coefficients</h2>\n<p>Reflectance spectra ρd(λ), ρs(λ) under D65 as sRGB.</p>\n<table><tr><th>fit</th><th>ρd</th><th>ρs</th></tr>");
            let swatch = |c: &ColourSummary| {
                format!(
                    "<span style=\"display:inline-block;width:3em;height:1em;background:{}\"></span> {}",
                    c.hex,
                    html_escape(&colour_cell(c))
                )
            };
            for c in &self.colours {
                let _ = writeln!(
                    s,
                    "<tr><td>{}</td><td>{}</td><td>{}</td></tr>",
                    html_escape(&c.label),
                    swatch(&c.rho_d),
                    c.rho_s.as_ref().map_or("–".to_string(), swatch)
                );
            }
            let _ = writeln!(s, "</table>");
            let _ = writeln!(
                s,
                "<p><img src=\"chromaticity.svg\" alt=\"chromaticity diagram\"></p>\n<p>The CIE 1931 xy chromaticities of the coefficients above, with the spectral locus, the sRGB gamut and the D65 white point (<a href=\"chromaticity.png\">PNG</a>).</p>"
            );
        }
    }

    /// The HTML section of the notes, when there are any.
    fn html_notes(&self, s: &mut String) {
        let notes = self.notes();
        if !notes.is_empty() {
            let _ = writeln!(s, "<h2>Notes</h2><ul>");
            for n in notes {
                let _ = writeln!(s, "<li>{}</li>", html_escape(&n));
            }
            let _ = writeln!(s, "</ul>");
        }
    }
}

/// A markdown table into `s`: the header `head`, its rule, and one line
/// per row of `rows` with each cell escaped.
fn md_table<H: AsRef<str>, R: IntoIterator<Item = String>>(
    s: &mut String,
    head: &[H],
    rows: impl IntoIterator<Item = R>,
) {
    let head: Vec<&str> = head.iter().map(AsRef::as_ref).collect();
    let _ = writeln!(s, "| {} |", head.join(" | "));
    let _ = writeln!(s, "|{}", "---|".repeat(head.len()));
    for row in rows {
        let cells: Vec<String> = row.into_iter().map(|c| md_escape(&c)).collect();
        let _ = writeln!(s, "| {} |", cells.join(" | "));
    }
}

/// The header cells of an HTML table (after its opening `<table><tr>`) and
/// its rows, escaped; the caller closes the table.
fn html_table_rows<H: AsRef<str>, R: IntoIterator<Item = String>>(
    s: &mut String,
    head: &[H],
    rows: impl IntoIterator<Item = R>,
) {
    for h in head {
        let _ = write!(s, "<th>{}</th>", html_escape(h.as_ref()));
    }
    let _ = writeln!(s, "</tr>");
    for row in rows {
        let _ = write!(s, "<tr>");
        for c in row {
            let _ = write!(s, "<td>{}</td>", html_escape(&c));
        }
        let _ = writeln!(s, "</tr>");
    }
}
