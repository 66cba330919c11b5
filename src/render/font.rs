//! The font for plot text: DejaVu Sans, compiled into brdfkit.
//!
//! plotters' `ab_glyph` text backend draws only fonts registered with
//! `plotters::style::register_font`. brdfkit bundles DejaVu Sans
//! (`assets/fonts/DejaVuSans.ttf`, under the Bitstream Vera licence in
//! `assets/fonts/LICENSE-DejaVu.txt`) and registers it, as the family
//! [`FAMILY`], on first use: plots have the same text on every machine, with
//! or without system fonts, and no folder is searched.
//!
//! Setting `BRDFKIT_NO_FONT` (to anything non-empty) draws plots and labels
//! without text (axes, grid lines, curves and points stay), as a test of that
//! path; the report then says so.

use plotters::style::FontStyle;
use std::sync::OnceLock;

/// The font family name plot text is drawn with.
pub const FAMILY: &str = "sans-serif";

/// DejaVu Sans (Bitstream Vera licence; see the module docs).
pub static BUNDLED_FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// The bundled font's name, for notes.
pub const BUNDLED_FONT_NAME: &str = "DejaVu Sans (bundled)";

static FONT: OnceLock<bool> = OnceLock::new();

/// Registers the bundled font once per process; true when text can be drawn
/// (always, unless `BRDFKIT_NO_FONT` is set or the font fails to load).
#[must_use]
pub fn ensure_font() -> bool {
    *FONT.get_or_init(register)
}

/// The name of the registered font, if text is drawn.
#[must_use]
pub fn font_name() -> Option<&'static str> {
    ensure_font().then_some(BUNDLED_FONT_NAME)
}

fn register() -> bool {
    if std::env::var_os("BRDFKIT_NO_FONT").is_some_and(|v| !v.is_empty()) {
        return false;
    }
    plotters::style::register_font(FAMILY, FontStyle::Normal, BUNDLED_FONT).is_ok()
}
