//! RGB ↔ CMY ↔ CMYK, exactly as the lecture defines them.
//!
//! - CMY is subtractive: (c, m, y) = (1, 1, 1) − (r, g, b); cyan filters out
//!   red, magenta green, yellow blue.
//! - CMYK replaces the grey part of CMY by black ink: k = min(c, m, y), and
//!   CMYK = (c − k, m − k, y − k, k). Back: (c, m, y) = (c′ + k, m′ + k, y′ + k).
//!
//! This is the lecture's (un-normalised) CMYK: the coloured inks are *not*
//! divided by 1 − k, as some software does. So pure red is (0, 1, 1, 0) and
//! grey 0.5 is (0, 0, 0, 0.5).

/// CMY of RGB: (1 − r, 1 − g, 1 − b).
#[must_use]
pub fn rgb_to_cmy(rgb: [f64; 3]) -> [f64; 3] {
    rgb.map(|v| 1.0 - v)
}

/// RGB of CMY: (1 − c, 1 − m, 1 − y).
#[must_use]
pub fn cmy_to_rgb(cmy: [f64; 3]) -> [f64; 3] {
    cmy.map(|v| 1.0 - v)
}

/// CMYK of CMY: k = min(c, m, y), (c − k, m − k, y − k, k).
#[must_use]
pub fn cmy_to_cmyk(cmy: [f64; 3]) -> [f64; 4] {
    let k = cmy[0].min(cmy[1]).min(cmy[2]);
    [cmy[0] - k, cmy[1] - k, cmy[2] - k, k]
}

/// CMY of CMYK: (c + k, m + k, y + k).
#[must_use]
pub fn cmyk_to_cmy(cmyk: [f64; 4]) -> [f64; 3] {
    [cmyk[0] + cmyk[3], cmyk[1] + cmyk[3], cmyk[2] + cmyk[3]]
}

/// CMYK of RGB: [`cmy_to_cmyk`] ∘ [`rgb_to_cmy`].
#[must_use]
pub fn rgb_to_cmyk(rgb: [f64; 3]) -> [f64; 4] {
    cmy_to_cmyk(rgb_to_cmy(rgb))
}

/// RGB of CMYK: [`cmy_to_rgb`] ∘ [`cmyk_to_cmy`], i.e. r = 1 − c − k, etc.
#[must_use]
pub fn cmyk_to_rgb(cmyk: [f64; 4]) -> [f64; 3] {
    cmy_to_rgb(cmyk_to_cmy(cmyk))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lecture_examples() {
        assert_eq!(rgb_to_cmy([1.0, 0.0, 0.0]), [0.0, 1.0, 1.0]);
        assert_eq!(rgb_to_cmyk([1.0, 0.0, 0.0]), [0.0, 1.0, 1.0, 0.0]);
        assert_eq!(rgb_to_cmyk([0.5, 0.5, 0.5]), [0.0, 0.0, 0.0, 0.5]);
        assert_eq!(rgb_to_cmyk([0.0, 0.0, 0.0]), [0.0, 0.0, 0.0, 1.0]);
        assert_eq!(cmyk_to_rgb([0.0, 0.0, 0.0, 0.5]), [0.5, 0.5, 0.5]);
    }
}
