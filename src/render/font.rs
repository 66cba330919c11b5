//! A font for plot text, found at run time.
//!
//! plotters' `ab_glyph` text backend draws only fonts registered with
//! `plotters::style::register_font`. brdfkit ships no font; on first use
//! [`ensure_font`] registers, as the family [`FAMILY`], the first font that
//! loads from
//! 1. the file named by the environment variable `BRDFKIT_FONT`,
//! 2. DejaVu Sans at its usual Linux paths,
//! 3. any other `.ttf`/`.otf` under the usual font folders (Linux, macOS,
//!    Windows), preferring regular "Sans" faces.
//!
//! Setting `BRDFKIT_NO_FONT` (to anything non-empty) skips the search, as if
//! no font existed.
//!
//! When none is found, plots and image labels are drawn without text (axes,
//! grid lines, curves and points stay) and the report says so.

use plotters::style::FontStyle;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The font family name plot text is drawn with.
pub const FAMILY: &str = "sans-serif";

static FONT: OnceLock<Option<PathBuf>> = OnceLock::new();

/// Registers a font once per process; true when text can be drawn.
#[must_use]
pub fn ensure_font() -> bool {
    font_path().is_some()
}

/// The font file registered by [`ensure_font`], if any.
#[must_use]
pub fn font_path() -> Option<&'static Path> {
    FONT.get_or_init(find_and_register).as_deref()
}

fn find_and_register() -> Option<PathBuf> {
    if std::env::var_os("BRDFKIT_NO_FONT").is_some_and(|v| !v.is_empty()) {
        return None;
    }
    candidates().into_iter().find(|p| try_register(p))
}

fn try_register(path: &Path) -> bool {
    let Ok(bytes) = std::fs::read(path) else {
        return false;
    };
    // plotters keeps fonts for the life of the process and wants 'static
    // bytes; this runs at most once (guarded by the OnceLock) per font tried.
    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
    plotters::style::register_font(FAMILY, FontStyle::Normal, bytes).is_ok()
}

fn candidates() -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Some(p) = std::env::var_os("BRDFKIT_FONT") {
        out.push(PathBuf::from(p));
    }
    for p in [
        "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
        "/usr/share/fonts/TTF/DejaVuSans.ttf",
        "/usr/share/fonts/dejavu/DejaVuSans.ttf",
        "/usr/share/fonts/dejavu-sans-fonts/DejaVuSans.ttf",
        "/usr/local/share/fonts/DejaVuSans.ttf",
    ] {
        out.push(PathBuf::from(p));
    }
    let mut found = Vec::new();
    let mut roots: Vec<PathBuf> = [
        "/usr/share/fonts",
        "/usr/local/share/fonts",
        "/Library/Fonts",
        "/System/Library/Fonts",
        "C:\\Windows\\Fonts",
    ]
    .iter()
    .map(PathBuf::from)
    .collect();
    if let Some(home) = std::env::var_os("HOME") {
        roots.push(Path::new(&home).join(".fonts"));
        roots.push(Path::new(&home).join(".local/share/fonts"));
    }
    for r in roots {
        walk(&r, 0, &mut found);
    }
    // Regular sans faces first, then anything else, each group by name.
    found.sort_by_key(|p| {
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        let styled = [
            "bold",
            "italic",
            "oblique",
            "light",
            "mono",
            "math",
            "condensed",
        ]
        .iter()
        .any(|s| name.contains(s));
        (!name.contains("sans"), styled, name)
    });
    out.extend(found);
    out
}

fn walk(dir: &Path, depth: usize, out: &mut Vec<PathBuf>) {
    if depth > 4 || out.len() > 2000 {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            walk(&p, depth + 1, out);
        } else if p
            .extension()
            .is_some_and(|x| x.eq_ignore_ascii_case("ttf") || x.eq_ignore_ascii_case("otf"))
        {
            out.push(p);
        }
    }
}
