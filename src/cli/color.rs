//! `brdfkit color`: one colour in every representation (DESIGN §8, issue 6).

use std::path::{Path, PathBuf};

use anyhow::Context;
use brdfkit::colour::{self, cmyk_to_rgb, hsv_to_rgb, ColourSummary, Illuminant};

use super::UsageError;

const AFTER_HELP: &str = "\
Interpretation:
  --rgb          encoded (display) sRGB, each in [0, 1], like the lecture's table
                 of named colours; linear_srgb = decode(rgb), xyz from linear_srgb
                 (IEC 61966-2-1, D65 white).
  --hsv          hue in degrees (any value, taken modulo 360), s and v in [0, 1];
                 the hexcone HSV of encoded sRGB.
  --cmyk         the lecture's CMYK, each in [0, 1] with c+k, m+k, y+k <= 1:
                 (c, m, y) = (c'+k, m'+k, y'+k), rgb = 1 - (c, m, y).
  --spectrum     emitted light: XYZ normalised so that Y = 1 (the luminance of
                 the display's white); rgb is the encoded sRGB of that XYZ.
  --reflectance  a surface under --illuminant (D65, A or E; default D65): XYZ
                 with the perfect white at Y = 1. No chromatic adaptation: under
                 A or E the sRGB values are those seen by a D65-adapted viewer.

A spectrum CSV has the header `lambda_nm,value` and one row per sample, with
lambda_nm (nm) strictly increasing; it is piecewise linear between the rows and
constant beyond them. The CIE 1931 2-degree observer (360-830 nm) is used.

Output: rgb (encoded sRGB), hsv [hue in degrees, s, v], cmy, cmyk (the
lecture's: k = min(c, m, y), (c-k, m-k, y-k, k)), xyz, xy, linear_srgb, srgb8,
hex, in_gamut. A colour outside the sRGB gamut is clipped to [0, 1] (as
glColor3f clamps) in rgb, hsv, cmy, cmyk, srgb8 and hex, and reported with
in_gamut = false; xyz, xy and linear_srgb are never clipped.

Exit status: 0 on success; 1 for an unreadable or malformed CSV (the message
names the file and line); 2 for a usage error, including a malformed or
out-of-range --rgb, --hsv or --cmyk value.

Examples:
  brdfkit color --rgb 1,0.65,0                 # the lecture's orange (hue 39 deg)
  brdfkit color --hsv 202.67,0.459,0.98 --json
  brdfkit color --cmyk 0,0.5,0.31,0.31
  brdfkit color --spectrum lamp.csv
  brdfkit color --reflectance paint.csv --illuminant A --json";

/// Arguments of `brdfkit color`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = AFTER_HELP,
    group(
        clap::ArgGroup::new("input")
            .required(true)
            .multiple(false)
            .args(["rgb", "hsv", "cmyk", "spectrum", "reflectance"])
    )
)]
pub struct Args {
    /// Encoded (display) sRGB, each in [0, 1], e.g. `1,0.65,0`.
    #[arg(long, value_name = "R,G,B", allow_hyphen_values = true)]
    rgb: Option<String>,
    /// Hue in degrees, saturation and value in [0, 1], e.g. `39,1,1`.
    #[arg(long, value_name = "H,S,V", allow_hyphen_values = true)]
    hsv: Option<String>,
    /// The lecture's CMYK, each in [0, 1], e.g. `0,0.35,1,0`.
    #[arg(long, value_name = "C,M,Y,K", allow_hyphen_values = true)]
    cmyk: Option<String>,
    /// CSV (`lambda_nm,value`) of an emitted light's spectral power.
    #[arg(long, value_name = "SPD.csv")]
    spectrum: Option<PathBuf>,
    /// CSV (`lambda_nm,value`) of a surface's spectral reflectance.
    #[arg(long, value_name = "R.csv")]
    reflectance: Option<PathBuf>,
    /// The light a --reflectance is seen under: D65 (default), A or E.
    #[arg(long, value_name = "D65|A|E")]
    illuminant: Option<String>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

/// A usage error (exit status 2).
fn usage(msg: String) -> anyhow::Error {
    anyhow::Error::new(UsageError(msg))
}

/// Parses `n` comma-separated finite numbers of option `--name`.
fn numbers<const N: usize>(name: &str, value: &str, what: &str) -> anyhow::Result<[f64; N]> {
    let cells: Vec<&str> = value.split(',').map(str::trim).collect();
    if cells.len() != N {
        return Err(usage(format!(
            "--{name} `{value}`: expected {N} comma-separated numbers ({what}), found {}",
            cells.len()
        )));
    }
    let mut out = [0.0; N];
    for (o, c) in out.iter_mut().zip(&cells) {
        *o = match c.parse::<f64>() {
            Ok(v) if v.is_finite() => v,
            _ => {
                return Err(usage(format!(
                    "--{name} `{value}`: `{c}` is not a finite number"
                )))
            }
        };
    }
    Ok(out)
}

/// Checks that components (named by `labels`) lie in [0, 1].
fn unit_range(name: &str, value: &str, labels: &[&str], vals: &[f64]) -> anyhow::Result<()> {
    for (l, v) in labels.iter().zip(vals) {
        if !(0.0..=1.0).contains(v) {
            return Err(usage(format!(
                "--{name} `{value}`: {l} = {v} is outside [0, 1]"
            )));
        }
    }
    Ok(())
}

/// What the colour was given as, for the report.
enum Source {
    Rgb,
    Hsv,
    Cmyk,
    Spectrum(PathBuf),
    Reflectance(PathBuf, Illuminant),
}

fn read_csv(path: &Path) -> anyhow::Result<Vec<(f64, f64)>> {
    // The library error names the file and line; no extra context needed.
    Ok(colour::read_spectrum_csv(path)?)
}

/// The colour the arguments describe.
fn summarize(args: &Args) -> anyhow::Result<(ColourSummary, Source)> {
    if args.illuminant.is_some() && args.reflectance.is_none() {
        return Err(usage(
            "--illuminant applies only to --reflectance (a light's own spectrum has no illuminant)"
                .into(),
        ));
    }
    if let Some(v) = &args.rgb {
        let rgb = numbers::<3>("rgb", v, "r,g,b")?;
        unit_range("rgb", v, &["r", "g", "b"], &rgb)?;
        return Ok((ColourSummary::from_srgb(rgb), Source::Rgb));
    }
    if let Some(v) = &args.hsv {
        let hsv = numbers::<3>("hsv", v, "hue in degrees, s, v")?;
        unit_range("hsv", v, &["s", "v"], &hsv[1..])?;
        return Ok((ColourSummary::from_srgb(hsv_to_rgb(hsv)), Source::Hsv));
    }
    if let Some(v) = &args.cmyk {
        let cmyk = numbers::<4>("cmyk", v, "c,m,y,k")?;
        unit_range("cmyk", v, &["c", "m", "y", "k"], &cmyk)?;
        for (l, c) in ["c", "m", "y"].iter().zip(&cmyk[..3]) {
            if c + cmyk[3] > 1.0 + 1e-12 {
                return Err(usage(format!(
                    "--cmyk `{v}`: {l} + k = {} exceeds 1 (the lecture's CMYK has c + k = 1 - r ≤ 1)",
                    c + cmyk[3]
                )));
            }
        }
        // Rounding can leave a component a hair below 0; the check above
        // bounds it by 1e-12.
        let rgb = cmyk_to_rgb(cmyk).map(colour::clamp01);
        return Ok((ColourSummary::from_srgb(rgb), Source::Cmyk));
    }
    if let Some(p) = &args.spectrum {
        let samples = read_csv(p)?;
        let s = colour::emission_summary(&samples)
            .with_context(|| format!("{}: cannot compute the colour", p.display()))?;
        return Ok((s, Source::Spectrum(p.clone())));
    }
    if let Some(p) = &args.reflectance {
        let illuminant = match &args.illuminant {
            None => Illuminant::D65,
            Some(name) => name.parse::<Illuminant>().map_err(|_| {
                usage(format!(
                    "--illuminant `{name}`: unknown illuminant (expected D65, A or E)"
                ))
            })?,
        };
        let samples = read_csv(p)?;
        let s = colour::reflectance_summary(&samples, illuminant)
            .with_context(|| format!("{}: cannot compute the colour", p.display()))?;
        return Ok((s, Source::Reflectance(p.clone(), illuminant)));
    }
    // clap's required group makes this unreachable; report it as usage anyway.
    Err(usage(
        "give one of --rgb, --hsv, --cmyk, --spectrum, --reflectance".into(),
    ))
}

fn fmt3(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:>10.6}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The human-readable table.
fn table(s: &ColourSummary, source: &Source) -> String {
    let mut out = String::new();
    let mut line = |k: &str, v: String| {
        out.push_str(&format!("{k:<12} {v}\n"));
    };
    match source {
        Source::Rgb => line("input", "--rgb (encoded sRGB)".into()),
        Source::Hsv => line("input", "--hsv (hue°, s, v of encoded sRGB)".into()),
        Source::Cmyk => line("input", "--cmyk (the lecture's CMYK)".into()),
        Source::Spectrum(p) => line(
            "input",
            format!(
                "--spectrum {} (emitted light, XYZ normalised to Y = 1)",
                p.display()
            ),
        ),
        Source::Reflectance(p, i) => line(
            "input",
            format!(
                "--reflectance {} under {i} (white Y = 1, no chromatic adaptation)",
                p.display()
            ),
        ),
    }
    line("rgb", fmt3(&s.rgb));
    line(
        "hsv",
        format!("{:>9.4}° {:>10.6} {:>10.6}", s.hsv[0], s.hsv[1], s.hsv[2]),
    );
    line("cmy", fmt3(&s.cmy));
    line("cmyk", fmt3(&s.cmyk));
    line("xyz", fmt3(&s.xyz));
    line("xy", fmt3(&s.xy));
    line("linear_srgb", fmt3(&s.linear_srgb));
    line(
        "srgb8",
        format!("{:>10} {:>10} {:>10}", s.srgb8[0], s.srgb8[1], s.srgb8[2]),
    );
    line("hex", format!("{:>10}", s.hex));
    line(
        "in_gamut",
        if s.in_gamut {
            format!("{:>10}", "yes")
        } else {
            format!(
                "{:>10}  (outside sRGB: rgb, hsv, cmy, cmyk, srgb8, hex are clipped)",
                "no"
            )
        },
    );
    out
}

/// The `--json` object: the summary's keys, plus `illuminant` for
/// `--reflectance`.
#[derive(serde::Serialize)]
struct JsonOut<'a> {
    #[serde(flatten)]
    summary: &'a ColourSummary,
    #[serde(skip_serializing_if = "Option::is_none")]
    illuminant: Option<&'static str>,
}

/// Runs `brdfkit color`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (summary, source) = summarize(&args)?;
    let text = if args.json {
        let illuminant = match &source {
            Source::Reflectance(_, i) => Some(i.name()),
            _ => None,
        };
        let out = JsonOut {
            summary: &summary,
            illuminant,
        };
        format!("{}\n", serde_json::to_string(&out)?)
    } else {
        table(&summary, &source)
    };
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())?;
    out.flush()?;
    Ok(())
}
