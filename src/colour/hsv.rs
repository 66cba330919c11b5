//! RGB ↔ HSV: hue, saturation, value on the hexcone (A. R. Smith, "Color
//! gamut transform pairs", SIGGRAPH 1978), hue in degrees.
//!
//! With M = max(r, g, b), m = min(r, g, b) and Δ = M − m:
//! - v = M;
//! - s = Δ / M (0 when M = 0);
//! - h = 60° × ((g − b)/Δ mod 6) when M = r, 60° × ((b − r)/Δ + 2) when
//!   M = g, 60° × ((r − g)/Δ + 4) when M = b, and **0 for an achromatic
//!   colour** (Δ = 0, grey, black and white), in [0°, 360°).
//!
//! So red is 0°, yellow 60°, green 120°, cyan 180°, blue 240°, magenta 300°,
//! and the lecture's orange (1, 0.65, 0) is 60° × 0.65 = 39°. The functions
//! work on whatever RGB they are given (the CLI uses encoded sRGB, as
//! colour pickers do).

/// HSV of RGB in [0, 1]³: [hue in degrees in [0, 360), saturation, value]
/// (see the module docs for the formula). Achromatic colours have hue 0, and
/// black has saturation 0.
#[must_use]
pub fn rgb_to_hsv(rgb: [f64; 3]) -> [f64; 3] {
    let [r, g, b] = rgb;
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    let delta = max - min;
    let s = if max > 0.0 { delta / max } else { 0.0 };
    if delta.is_nan() || delta <= 0.0 {
        return [0.0, s, max];
    }
    let sector = if max == r {
        ((g - b) / delta).rem_euclid(6.0)
    } else if max == g {
        (b - r) / delta + 2.0
    } else {
        (r - g) / delta + 4.0
    };
    let mut h = 60.0 * sector;
    // rem_euclid of a tiny negative number can round to 6.0 (h = 360).
    if h >= 360.0 {
        h -= 360.0;
    }
    [h, s, max]
}

/// RGB of HSV [hue in degrees, saturation, value] on the hexcone, the inverse
/// of [`rgb_to_hsv`]. The hue is taken modulo 360° (so −30° is 330°); s and v
/// are used as given (in [0, 1] for a colour in [0, 1]³).
///
/// With h′ = (h mod 360)/60, i = ⌊h′⌋, f = h′ − i, p = v(1 − s),
/// q = v(1 − s f), t = v(1 − s(1 − f)): sectors i = 0…5 give
/// (v, t, p), (q, v, p), (p, v, t), (p, q, v), (t, p, v), (v, p, q).
#[must_use]
pub fn hsv_to_rgb(hsv: [f64; 3]) -> [f64; 3] {
    let [h, s, v] = hsv;
    let hp = h.rem_euclid(360.0) / 60.0;
    let i = hp.floor();
    let f = hp - i;
    let p = v * (1.0 - s);
    let q = v * (1.0 - s * f);
    let t = v * (1.0 - s * (1.0 - f));
    // rem_euclid gives [0, 360] (360 only by rounding), so i is 0..=6; 6 is
    // sector 0 again.
    match i as i64 {
        1 => [q, v, p],
        2 => [p, v, t],
        3 => [p, q, v],
        4 => [t, p, v],
        5 => [v, p, q],
        6 => [v, p, p],
        _ => [v, t, p],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primaries() {
        assert_eq!(rgb_to_hsv([1.0, 0.0, 0.0]), [0.0, 1.0, 1.0]);
        assert_eq!(rgb_to_hsv([0.0, 1.0, 0.0]), [120.0, 1.0, 1.0]);
        assert_eq!(rgb_to_hsv([0.0, 0.0, 1.0]), [240.0, 1.0, 1.0]);
        assert_eq!(rgb_to_hsv([1.0, 0.0, 1.0]), [300.0, 1.0, 1.0]);
        assert_eq!(rgb_to_hsv([0.0, 0.0, 0.0]), [0.0, 0.0, 0.0]);
        assert_eq!(rgb_to_hsv([0.5, 0.5, 0.5]), [0.0, 0.0, 0.5]);
        assert_eq!(hsv_to_rgb([360.0, 1.0, 1.0]), [1.0, 0.0, 0.0]);
        assert_eq!(hsv_to_rgb([-120.0, 1.0, 1.0]), [0.0, 0.0, 1.0]);
        let h = rgb_to_hsv([1.0, 0.0, 1e-17])[0];
        assert!((0.0..360.0).contains(&h), "{h}");
    }
}
