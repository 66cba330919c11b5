//! `brdfkit render`: a material's sphere, or the lecture's figures.

use anyhow::Context;
use brdfkit::render::seed::{seed_figure_paths, seed_figures_sized};
use brdfkit::render::{render_brdf_sphere, render_material_sphere, SphereOptions};
use brdfkit::{Error, Material};
use std::path::{Path, PathBuf};

/// Arguments of `brdfkit render`.
#[derive(Debug, clap::Args)]
#[command(
    group(clap::ArgGroup::new("what").required(true).args(["material", "data", "seed_figures"])),
    after_help = "\
Examples:
  brdfkit render --material phong.json -o phong.png
  brdfkit render --data blue-metallic-paint.binary -o blue.png
  brdfkit render --seed-figures -o figures

MAT.json is a material, e.g.
  {\"model\": \"phong\", \"params\": {\"rho_d\": [0.5, 0.1, 0.1], \"rho_s\": 0.4, \"f\": 60}}
a spectral one, e.g.
  {\"model\": \"lambert\", \"params\": {\"rho_d\":
    {\"lambda_nm\": [400, 500, 600, 700], \"values\": [0.1, 0.2, 0.6, 0.8]}}}
or the output of `brdfkit fit --json` (its \"material\" field is rendered
whenever there is one, spectral fits included).
With --material, OUT names the PNG and its EXR twin: `-o phong.png`,
`-o phong.exr` and `-o phong` all write phong.png (8-bit sRGB) and phong.exr
(linear f32). The sphere (--size pixels, 256 by default) is seen from +z under a
key and a fill light. A spectral material (any coefficient sampled over
wavelength, as spectral fits are) is rendered through the CIE 1931
colour-matching functions under D65 light: R at 380, 390, ..., 780 nm and its
own wavelengths, integrated to XYZ, then linear sRGB (a white Lambertian comes
out as the RGB path's white). Other materials, and spectral ones with
--rgb-approx, are evaluated at 610, 550 and 465 nm for r, g, b.

With --data, TABLE is a tabulated table (MERL .binary, RGL .bsdf, UTIA .bin,
EXR), rendered the same way through its own lookup (as `eval --data`) at 610,
550 and 465 nm; OUT names the PNG and its EXR twin as with --material.

With --seed-figures, OUT is a directory (created if missing) that receives the
lecture's rows of spheres, one PNG and one EXR per row: ambient coefficient
rising, diffuse coefficient rising, specular coefficient rising, specular
exponent falling, the full Phong model in colour, and mirror against halfway
lobes. --size is then the size of each sphere (128 by default); --supersample
(--material, --data) and --rgb-approx (--material) are refused with
--seed-figures.

Existing files are kept unless --force (exit 1, nothing written).")]
pub struct Args {
    /// Render the material in this JSON file.
    #[arg(long, value_name = "MAT.json")]
    material: Option<PathBuf>,
    /// Render a tabulated table (MERL, RGL, UTIA, EXR) instead of a material.
    #[arg(long, value_name = "TABLE")]
    data: Option<PathBuf>,
    /// Where a MERL cell stands (with --data): lower (default) or centre.
    #[arg(long, value_name = "lower|centre", default_value = "lower", value_parser = super::parse_merl_cell)]
    merl_cell: brdfkit::measured::merl::MerlCell,
    /// Draw the lecture's rows of spheres into the directory OUT.
    #[arg(long)]
    seed_figures: bool,
    /// Output: the image (PNG and EXR) for --material or --data, a directory
    /// for --seed-figures.
    #[arg(short = 'o', long = "output", value_name = "OUT")]
    output: PathBuf,
    /// Image size in pixels (each sphere's size with --seed-figures).
    #[arg(long, value_name = "N")]
    size: Option<usize>,
    /// Samples per pixel along each axis, for antialiasing (--material or
    /// --data; 2 by default).
    #[arg(long, value_name = "N")]
    supersample: Option<usize>,
    /// Render a spectral material at 610, 550 and 465 nm for r, g, b instead
    /// of through the CIE 1931 matching functions (--material only).
    #[arg(long)]
    rgb_approx: bool,
    /// Overwrite existing files.
    #[arg(long)]
    force: bool,
}

fn usage(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::Error::new(super::UsageError(e.to_string()))
}

/// The PNG and EXR paths of `-o OUT` for `--material`.
fn image_paths(out: &Path) -> anyhow::Result<(PathBuf, PathBuf)> {
    let ext = out
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        None | Some("png") | Some("exr") => {
            Ok((out.with_extension("png"), out.with_extension("exr")))
        }
        Some(e) => Err(usage(format!(
            "-o {}: the output must end in .png or .exr (or have no extension), not .{e}",
            out.display()
        ))),
    }
}

/// A material from JSON: the `material` field of any object that has one
/// (the output of `brdfkit fit --json`, whose top-level `params` may hold
/// per-wavelength arrays), else the object itself. A malformed sampled
/// spectrum is reported with the parameter's name.
pub(super) fn parse_material(text: &str) -> anyhow::Result<Material> {
    let v: serde_json::Value = serde_json::from_str(text)?;
    let m = match v.get("material") {
        Some(m) if m.is_object() => m.clone(),
        _ => v,
    };
    if let Some(params) = m.get("params").and_then(|p| p.as_object()) {
        for (name, value) in params {
            if value.get("lambda_nm").is_some() || value.get("values").is_some() {
                serde_json::from_value::<brdfkit::Spectrum>(value.clone())
                    .map_err(|e| brdfkit::Error::param(name.clone(), e.to_string()))?;
            }
        }
    }
    Ok(serde_json::from_value(m)?)
}

/// The material in the file `path` ([`parse_material`]; `-` reads standard
/// input); errors name the file.
pub(super) fn read_material(path: &Path) -> anyhow::Result<Material> {
    let bytes = brdfkit::measured::read_input(path)?;
    let text = String::from_utf8(bytes)
        .map_err(|_| anyhow::anyhow!("{}: not UTF-8 text", path.display()))?;
    parse_material(&text).with_context(|| format!("{}: not a material", path.display()))
}

/// Runs `brdfkit render`.
pub fn run(args: Args) -> anyhow::Result<()> {
    const MAX_SIZE: usize = 8192;
    if let Some(n) = args.size {
        if n == 0 || n > MAX_SIZE {
            return Err(usage(format!("--size {n} is not in 1..={MAX_SIZE}")));
        }
    }
    if let Some(n) = args.supersample {
        if n == 0 || n > 8 {
            return Err(usage(format!("--supersample {n} is not in 1..=8")));
        }
    }
    if args.seed_figures {
        for (given, flag) in [
            (args.supersample.is_some(), "--supersample"),
            (args.rgb_approx, "--rgb-approx"),
        ] {
            if given {
                return Err(usage(format!(
                    "{flag} applies to --material only, not to --seed-figures"
                )));
            }
        }
        let dir = &args.output;
        if dir.is_file() {
            return Err(usage(format!(
                "-o {}: --seed-figures needs a directory, not a file",
                dir.display()
            )));
        }
        if !args.force {
            if let Some(p) = seed_figure_paths(dir).into_iter().find(|p| p.exists()) {
                return Err(Error::Exists(p).into());
            }
        }
        let written = seed_figures_sized(dir, args.size.unwrap_or(128), args.force)
            .with_context(|| format!("writing the seed figures to {}", dir.display()))?;
        for p in written {
            println!("{}", p.display());
        }
        return Ok(());
    }
    let (png, exr) = image_paths(&args.output)?;
    if !args.force {
        for p in [&png, &exr] {
            if p.exists() {
                return Err(Error::Exists(p.clone()).into());
            }
        }
    }
    let opts = SphereOptions {
        size: args.size.unwrap_or(256),
        supersample: args.supersample.unwrap_or(2),
        ..SphereOptions::default()
    };
    if let Some(table) = &args.data {
        let img = render_table(table, args.merl_cell, &opts)?;
        return write_images(&img, &png, &exr, args.force);
    }
    let Some(mat_path) = args.material else {
        return Err(usage(
            "give --material MAT.json, --data TABLE or --seed-figures",
        ));
    };
    let text = std::fs::read_to_string(&mat_path)
        .with_context(|| format!("reading {}", mat_path.display()))?;
    let material =
        parse_material(&text).with_context(|| format!("{}: not a material", mat_path.display()))?;
    let img = if args.rgb_approx {
        render_brdf_sphere(material.as_brdf(), &opts)
    } else {
        // Spectral materials through the matching functions under D65,
        // others at the representative wavelengths.
        render_material_sphere(&material, &opts)
    };
    write_images(&img, &png, &exr, args.force)
}

/// The sphere of the tabulated table `path` (refused for sample lists).
fn render_table(
    path: &Path,
    merl_cell: brdfkit::measured::merl::MerlCell,
    opts: &SphereOptions,
) -> anyhow::Result<brdfkit::render::Image> {
    use brdfkit::measured::{format_of, load_brdf_with, Format, LoadOptions};
    if matches!(format_of(path)?, Format::Astm | Format::Csv) {
        anyhow::bail!(
            "{}: --data takes a tabulated table (MERL .binary, RGL .bsdf, UTIA .bin, EXR), \
             not a sample list",
            path.display()
        );
    }
    let load = LoadOptions {
        merl_cell,
        ..LoadOptions::default()
    };
    let brdf =
        load_brdf_with(path, &load).with_context(|| format!("reading {}", path.display()))?;
    Ok(render_brdf_sphere(&brdf, opts))
}

/// Writes the PNG and the EXR and prints their paths.
fn write_images(
    img: &brdfkit::render::Image,
    png: &Path,
    exr: &Path,
    force: bool,
) -> anyhow::Result<()> {
    img.write_png(png, force)?;
    println!("{}", png.display());
    img.write_exr(exr, force)?;
    println!("{}", exr.display());
    Ok(())
}
