//! Colour science (issue 6): the lecture's named colours, CIE data checks,
//! round trips and gamut edge cases.

use brdfkit::colour::{
    self, cie, cmy_to_cmyk, cmyk_to_cmy, cmyk_to_rgb, decode_srgb, emission_summary,
    emission_to_xyz, encode_srgb, hsv_to_rgb, illuminant_xyz, linear_srgb_to_xyz, parse_hex,
    reflectance_summary, reflectance_to_xyz, rgb_to_cmy, rgb_to_cmyk, rgb_to_hsv, spectral_locus,
    spectrum_summary, srgb_decode, srgb_encode, to_srgb8, xy_in_srgb_gamut, xyz_to_linear_srgb,
    xyz_to_xy, ColourSummary, Illuminant, CMF_1931_2DEG, D65_SPD, D65_WHITE_XY,
};
use brdfkit::Spectrum;
use proptest::prelude::*;

fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
}

macro_rules! assert_close {
    ($a:expr, $b:expr, $tol:expr) => {{
        let (a, b): (&[f64], &[f64]) = (&$a, &$b);
        assert!(close(a, b, $tol), "{a:?} != {b:?} (tol {})", $tol);
    }};
}

/// One row of the lecture's table: name, (r, g, b), then HSV, CMYK and hex
/// worked out by hand.
struct Named {
    name: &'static str,
    rgb: [f64; 3],
    hsv: [f64; 3],
    cmyk: [f64; 4],
    hex: &'static str,
}

/// The lecture's "some rgb values for colors" table, with the hexcone HSV
/// and the lecture's CMYK worked by hand:
/// v = max; s = (max − min)/max; hue from the sector of the maximum;
/// (c, m, y) = 1 − (r, g, b), k = min(c, m, y), CMYK = (c − k, m − k, y − k, k).
fn lecture_table() -> Vec<Named> {
    vec![
        Named {
            name: "black",
            rgb: [0.0, 0.0, 0.0],
            hsv: [0.0, 0.0, 0.0],
            cmyk: [0.0, 0.0, 0.0, 1.0],
            hex: "#000000",
        },
        Named {
            name: "white",
            rgb: [1.0, 1.0, 1.0],
            hsv: [0.0, 0.0, 1.0],
            cmyk: [0.0, 0.0, 0.0, 0.0],
            hex: "#ffffff",
        },
        // grey: achromatic, hue 0 by convention; CMY (0.5, 0.5, 0.5) is all black ink.
        Named {
            name: "gray",
            rgb: [0.5, 0.5, 0.5],
            hsv: [0.0, 0.0, 0.5],
            cmyk: [0.0, 0.0, 0.0, 0.5],
            hex: "#808080",
        },
        Named {
            name: "red",
            rgb: [1.0, 0.0, 0.0],
            hsv: [0.0, 1.0, 1.0],
            cmyk: [0.0, 1.0, 1.0, 0.0],
            hex: "#ff0000",
        },
        Named {
            name: "green",
            rgb: [0.0, 1.0, 0.0],
            hsv: [120.0, 1.0, 1.0],
            cmyk: [1.0, 0.0, 1.0, 0.0],
            hex: "#00ff00",
        },
        Named {
            name: "blue",
            rgb: [0.0, 0.0, 1.0],
            hsv: [240.0, 1.0, 1.0],
            cmyk: [1.0, 1.0, 0.0, 0.0],
            hex: "#0000ff",
        },
        Named {
            name: "yellow",
            rgb: [1.0, 1.0, 0.0],
            hsv: [60.0, 1.0, 1.0],
            cmyk: [0.0, 0.0, 1.0, 0.0],
            hex: "#ffff00",
        },
        Named {
            name: "cyan",
            rgb: [0.0, 1.0, 1.0],
            hsv: [180.0, 1.0, 1.0],
            cmyk: [1.0, 0.0, 0.0, 0.0],
            hex: "#00ffff",
        },
        Named {
            name: "magenta",
            rgb: [1.0, 0.0, 1.0],
            hsv: [300.0, 1.0, 1.0],
            cmyk: [0.0, 1.0, 0.0, 0.0],
            hex: "#ff00ff",
        },
        // orange: max = r = 1, min = b = 0, Δ = 1: h = 60·(g − b)/Δ = 60·0.65 = 39°.
        // CMY (0, 0.35, 1), k = 0. Bytes 255, 165.75 → 166, 0.
        Named {
            name: "orange",
            rgb: [1.0, 0.65, 0.0],
            hsv: [39.0, 1.0, 1.0],
            cmyk: [0.0, 0.35, 1.0, 0.0],
            hex: "#ffa600",
        },
        // navy: max = b = 0.5, Δ = 0.5: h = 60·((r − g)/Δ + 4) = 240°, s = 1, v = 0.5.
        // CMY (1, 1, 0.5), k = 0.5 → (0.5, 0.5, 0, 0.5). 127.5 → 128.
        Named {
            name: "navy",
            rgb: [0.0, 0.0, 0.5],
            hsv: [240.0, 1.0, 0.5],
            cmyk: [0.5, 0.5, 0.0, 0.5],
            hex: "#000080",
        },
        // sky blue: max = b = 0.98, min = r = 0.53, Δ = 0.45:
        // h = 60·((0.53 − 0.81)/0.45 + 4) = 240 − 60·0.28/0.45 = 202.666…°,
        // s = 0.45/0.98. CMY (0.47, 0.19, 0.02), k = 0.02 → (0.45, 0.17, 0, 0.02).
        // Bytes 135.15, 206.55, 249.9 → 135, 207, 250.
        Named {
            name: "sky blue",
            rgb: [0.53, 0.81, 0.98],
            hsv: [240.0 - 60.0 * 0.28 / 0.45, 0.45 / 0.98, 0.98],
            cmyk: [0.45, 0.17, 0.0, 0.02],
            hex: "#87cffa",
        },
        // khaki: max = r = 0.94, min = b = 0.55, Δ = 0.39: h = 60·0.35/0.39 = 53.846…°,
        // s = 0.39/0.94. CMY (0.06, 0.10, 0.45), k = 0.06 → (0, 0.04, 0.39, 0.06).
        // Bytes 239.7, 229.5, 140.25 → 240, 230, 140.
        Named {
            name: "khaki",
            rgb: [0.94, 0.90, 0.55],
            hsv: [60.0 * 0.35 / 0.39, 0.39 / 0.94, 0.94],
            cmyk: [0.0, 0.04, 0.39, 0.06],
            hex: "#f0e68c",
        },
        // maroon: max = r = 0.69, min = g = 0.19, Δ = 0.5:
        // h = 60·((0.19 − 0.38)/0.5 mod 6) = 60·(6 − 0.38) = 337.2°, s = 0.5/0.69.
        // CMY (0.31, 0.81, 0.62), k = 0.31 → (0, 0.5, 0.31, 0.31).
        // Bytes 175.95, 48.45, 96.9 → 176, 48, 97.
        Named {
            name: "maroon",
            rgb: [0.69, 0.19, 0.38],
            hsv: [337.2, 0.5 / 0.69, 0.69],
            cmyk: [0.0, 0.5, 0.31, 0.31],
            hex: "#b03061",
        },
    ]
}

#[test]
fn lecture_named_colours_hsv_cmy_cmyk_hex() {
    for c in lecture_table() {
        let hsv = rgb_to_hsv(c.rgb);
        assert!(
            close(&hsv, &c.hsv, 1e-12),
            "{}: hsv {hsv:?} != {:?}",
            c.name,
            c.hsv
        );
        let cmy = rgb_to_cmy(c.rgb);
        assert_close!(cmy, [1.0 - c.rgb[0], 1.0 - c.rgb[1], 1.0 - c.rgb[2]], 0.0);
        let cmyk = rgb_to_cmyk(c.rgb);
        assert!(
            close(&cmyk, &c.cmyk, 1e-12),
            "{}: cmyk {cmyk:?} != {:?}",
            c.name,
            c.cmyk
        );
        // Round trips: HSV → RGB, CMYK → CMY → RGB.
        assert!(
            close(&hsv_to_rgb(hsv), &c.rgb, 1e-12),
            "{}: hsv back",
            c.name
        );
        assert!(
            close(&cmyk_to_cmy(cmyk), &cmy, 1e-12),
            "{}: cmy back",
            c.name
        );
        assert!(
            close(&cmyk_to_rgb(cmyk), &c.rgb, 1e-12),
            "{}: rgb back",
            c.name
        );
        assert_eq!(colour::srgb_to_hex(c.rgb), c.hex, "{}", c.name);
        assert_eq!(parse_hex(c.hex), Some(to_srgb8(c.rgb)), "{}", c.name);

        let s = ColourSummary::from_srgb(c.rgb);
        assert_eq!(s.rgb, c.rgb, "{}", c.name);
        assert!(s.in_gamut, "{}", c.name);
        assert_eq!(s.hex, c.hex, "{}", c.name);
        assert!(close(&s.hsv, &c.hsv, 1e-12), "{}", c.name);
        assert!(close(&s.cmyk, &c.cmyk, 1e-12), "{}", c.name);
        assert!(
            close(&s.linear_srgb, &decode_srgb(c.rgb), 0.0),
            "{}",
            c.name
        );
    }
}

#[test]
fn hsv_hue_stays_below_360() {
    // A hue that is 360 − ε must be reported as < 360.
    let h = rgb_to_hsv([1.0, 0.0, 1e-17])[0];
    assert!((0.0..360.0).contains(&h), "{h}");
    assert_close!(hsv_to_rgb([360.0, 1.0, 1.0]), [1.0, 0.0, 0.0], 0.0);
    assert_close!(hsv_to_rgb([-60.0, 1.0, 1.0]), [1.0, 0.0, 1.0], 1e-15);
}

#[test]
fn named_colours_xyz_match_the_srgb_standard() {
    // The IEC 61966-2-1 forward matrix (4 decimals): the columns are the XYZ of
    // the primaries, the row sums white. Ours is the exact inverse of the
    // 4-decimal XYZ → RGB matrix, so they agree to the 4th decimal.
    let cols = [
        [0.4124, 0.2126, 0.0193],
        [0.3576, 0.7152, 0.1192],
        [0.1805, 0.0722, 0.9505],
    ];
    for (i, col) in cols.iter().enumerate() {
        let mut rgb = [0.0; 3];
        rgb[i] = 1.0;
        assert_close!(ColourSummary::from_srgb(rgb).xyz, *col, 5e-5);
    }
    let white = ColourSummary::from_srgb([1.0; 3]);
    assert_close!(white.xyz, [0.9505, 1.0, 1.089], 1e-4);
    assert_close!(white.xy, D65_WHITE_XY, 1e-4);
    // Black has no chromaticity: the white point.
    assert_eq!(ColourSummary::from_srgb([0.0; 3]).xy, D65_WHITE_XY);
    // Grey 0.5 decodes to 0.214041…
    assert_close!(
        ColourSummary::from_srgb([0.5; 3]).linear_srgb,
        [0.214_041_140_482_232_55; 3],
        1e-15
    );
}

#[test]
fn cie_table_sums_and_shape() {
    assert_eq!(CMF_1931_2DEG.len(), 95);
    let sum = |c: usize| CMF_1931_2DEG.iter().map(|r| r[c]).sum::<f64>();
    // Σȳ at 5 nm, 360–830 nm.
    assert!((sum(1) - 21.371).abs() < 1e-3, "Σȳ = {}", sum(1));
    // The observer is normalised so that E is white: the three sums agree.
    assert!((sum(0) - sum(1)).abs() < 3e-3 && (sum(2) - sum(1)).abs() < 1e-2);
    // ȳ peaks at 1 at 555 nm.
    let peak = CMF_1931_2DEG
        .iter()
        .enumerate()
        .max_by(|a, b| a.1[1].total_cmp(&b.1[1]))
        .map(|(i, _)| 360 + 5 * i);
    assert_eq!(peak, Some(555));
    assert_eq!(cie::cmf(555.0)[1], 1.0);
    // Each function is single-peaked except x̄'s two lobes: count the local
    // maxima of each (a typo in a table shows up as an extra one).
    for (c, want) in [(0, 2), (1, 1), (2, 1)] {
        let col: Vec<f64> = CMF_1931_2DEG.iter().map(|r| r[c]).collect();
        let maxima = col
            .windows(3)
            .filter(|w| w[1] > w[0] && w[1] > w[2])
            .count();
        assert_eq!(maxima, want, "column {c}");
    }
    // D65: 100 at 560 nm; Σ D65·ȳ·5 nm over 360–830 nm.
    assert_eq!(D65_SPD.len(), 107);
    assert_eq!(cie::d65(560.0), 100.0);
    let sy: f64 = CMF_1931_2DEG
        .iter()
        .enumerate()
        .map(|(i, r)| r[1] * cie::d65(360.0 + 5.0 * i as f64) * 5.0)
        .sum();
    assert!((sy - 10567.3).abs() < 0.5, "Σ D65 ȳ Δλ = {sy}");
}

#[test]
fn white_points_of_d65_a_e() {
    let d65 = xyz_to_xy(illuminant_xyz(Illuminant::D65));
    let a = xyz_to_xy(illuminant_xyz(Illuminant::A));
    let e = xyz_to_xy(illuminant_xyz(Illuminant::E));
    eprintln!("xy D65 = {d65:?}, A = {a:?}, E = {e:?}");
    assert_close!(d65, [0.31272, 0.32903], 1e-4);
    assert_close!(a, [0.44757, 0.40745], 1e-4);
    assert_close!(e, [1.0 / 3.0, 1.0 / 3.0], 1e-4);
    for i in Illuminant::ALL {
        assert!((illuminant_xyz(i)[1] - 1.0).abs() < 1e-14);
    }
    // The same through the sampled-spectrum path (D65 as a light from its table).
    let samples: Vec<(f64, f64)> = D65_SPD
        .iter()
        .enumerate()
        .map(|(i, v)| (300.0 + 5.0 * i as f64, *v))
        .collect();
    assert_close!(xyz_to_xy(emission_to_xyz(&samples).unwrap()), d65, 1e-12);
    // A from its formula sampled at 1 nm (as the CIE tabulates it).
    let a1: Vec<(f64, f64)> = (300..=830)
        .map(|l| (f64::from(l), cie::illuminant_a(f64::from(l))))
        .collect();
    assert_close!(xyz_to_xy(emission_to_xyz(&a1).unwrap()), a, 2e-6);
}

#[test]
fn spectral_locus_at_550() {
    let locus = spectral_locus();
    assert_eq!(locus.len(), 95);
    let (l, x, y) = locus[(550 - 360) / 5];
    eprintln!("locus 550 nm: ({x}, {y})");
    assert_eq!(l, 550.0);
    assert!(
        (x - 0.3016).abs() < 1e-4 && (y - 0.6923).abs() < 1e-4,
        "({x}, {y})"
    );
    // The ends of the horseshoe.
    let (_, x0, y0) = locus[0];
    assert!(
        (x0 - 0.1756).abs() < 1e-3 && (y0 - 0.0053).abs() < 1e-3,
        "({x0}, {y0})"
    );
    let (_, x1, y1) = locus[locus.len() - 1];
    assert!(
        (x1 - 0.7347).abs() < 1e-3 && (y1 - 0.2653).abs() < 1e-3,
        "({x1}, {y1})"
    );
    // The sRGB triangle lies inside the locus; the white point inside sRGB.
    assert!(xy_in_srgb_gamut(D65_WHITE_XY));
    for p in colour::SRGB_PRIMARIES_XY {
        assert!(xy_in_srgb_gamut(p));
    }
}

#[test]
fn spectral_520_nm_light_is_out_of_gamut() {
    // A 1 nm-wide line at 520 nm.
    let line = [(519.0, 0.0), (520.0, 1.0), (521.0, 0.0)];
    let s = emission_summary(&line).unwrap();
    assert!(!s.in_gamut);
    assert!(s.linear_srgb[0] < -0.5, "{:?}", s.linear_srgb);
    assert!(s.rgb.iter().all(|c| (0.0..=1.0).contains(c)));
    assert_eq!(s.rgb[0], 0.0);
    assert!((s.xyz[1] - 1.0).abs() < 1e-12);
    let m = colour::monochromatic_xyz(520.0).unwrap();
    assert_close!(s.xy, xyz_to_xy(m), 2e-3);
    assert!(!xy_in_srgb_gamut(s.xy));
}

#[test]
fn gamut_edges() {
    // The perfect white reflector under D65 is (to the tolerance) sRGB white.
    let white = reflectance_summary(&[(360.0, 1.0), (830.0, 1.0)], Illuminant::D65).unwrap();
    assert!(white.in_gamut, "{:?}", white.linear_srgb);
    assert_eq!(white.hex, "#ffffff");
    assert_close!(white.xyz[1..2], [1.0], 1e-12);
    assert_close!(white.linear_srgb, [1.0; 3], 2e-4);
    // Whiter than white: out of gamut, clipped to white.
    let over = reflectance_summary(&[(360.0, 1.2), (830.0, 1.2)], Illuminant::D65).unwrap();
    assert!(!over.in_gamut);
    assert_eq!(over.rgb, [1.0; 3]);
    assert!(over.linear_srgb.iter().all(|c| *c > 1.1));
    // Black reflectance: in gamut, black.
    let black = reflectance_summary(&[(400.0, 0.0), (700.0, 0.0)], Illuminant::D65).unwrap();
    assert!(black.in_gamut);
    assert_eq!(black.hex, "#000000");
    // XYZ outside sRGB: a saturated cyan-green.
    let g = ColourSummary::from_xyz([0.1, 0.5, 0.3]);
    assert!(!g.in_gamut);
    assert!(g.linear_srgb[0] < 0.0 && g.rgb[0] == 0.0);
    // Linear values out of range: clipped only in the displayable fields.
    let s = ColourSummary::from_linear_srgb([1.5, 0.5, -0.25]);
    assert!(!s.in_gamut);
    assert_eq!(s.linear_srgb, [1.5, 0.5, -0.25]);
    assert_eq!(s.rgb[0], 1.0);
    assert_eq!(s.rgb[2], 0.0);
    assert!((s.rgb[1] - srgb_encode(0.5)).abs() < 1e-15);
    assert_close!(s.xyz, linear_srgb_to_xyz([1.5, 0.5, -0.25]), 0.0);
    // Under A without adaptation a white surface looks yellow-orange
    // (hue ≈ 50°, saturation ≈ 0.48).
    let wa = reflectance_summary(&[(360.0, 1.0), (830.0, 1.0)], Illuminant::A).unwrap();
    assert!(
        wa.hsv[0] > 30.0 && wa.hsv[0] < 60.0 && wa.hsv[1] > 0.3,
        "{:?}",
        wa.hsv
    );
}

#[test]
fn reflectance_under_d65() {
    // A smooth red-ish reflectance: a ramp from 0.1 at 400 nm to 0.8 at 700 nm.
    let r = [(400.0, 0.1), (700.0, 0.8)];
    let xyz = reflectance_to_xyz(&r, Illuminant::D65).unwrap();
    // Linearity: half the reflectance, half the XYZ.
    let half = reflectance_to_xyz(&[(400.0, 0.05), (700.0, 0.4)], Illuminant::D65).unwrap();
    assert_close!(half, xyz.map(|v| 0.5 * v), 1e-15);
    // The same as a Spectrum coefficient, and via 10 nm samples of the ramp.
    let sp = Spectrum::sampled(vec![400.0, 700.0], vec![0.1, 0.8]).unwrap();
    assert_close!(spectrum_summary(&sp, Illuminant::D65).xyz, xyz, 1e-14);
    let fine: Vec<(f64, f64)> = (40..=70)
        .map(|i| (10.0 * f64::from(i), 0.1 + 0.7 * f64::from(i - 40) / 30.0))
        .collect();
    assert_close!(
        reflectance_to_xyz(&fine, Illuminant::D65).unwrap(),
        xyz,
        1e-12
    );
    let s = reflectance_summary(&r, Illuminant::D65).unwrap();
    assert!(s.in_gamut);
    assert!(s.linear_srgb[0] > s.linear_srgb[1] && s.linear_srgb[1] > s.linear_srgb[2]);
    assert_close!(s.linear_srgb, xyz_to_linear_srgb(xyz), 0.0);
    // Constant and RGB coefficients.
    let c = spectrum_summary(&Spectrum::Constant(0.5), Illuminant::D65);
    assert!((c.xyz[1] - 0.5).abs() < 1e-12);
    assert_close!(c.xy, xyz_to_xy(illuminant_xyz(Illuminant::D65)), 1e-12);
    let rgb = spectrum_summary(&Spectrum::Rgb([1.0, 0.0, 0.0]), Illuminant::D65);
    // Only λ ≥ 580 nm reflects: a red-orange.
    assert!(rgb.hsv[0] < 30.0 || rgb.hsv[0] > 350.0, "{:?}", rgb.hsv);
    let sum: Vec<f64> = (0..3)
        .map(|i| {
            let mut v = [0.0; 3];
            v[i] = 1.0;
            spectrum_summary(&Spectrum::Rgb(v), Illuminant::D65).xyz[1]
        })
        .collect();
    assert!(
        (sum.iter().sum::<f64>() - 1.0).abs() < 1e-12,
        "bands add up to white: {sum:?}"
    );
}

#[test]
fn bad_samples_are_errors() {
    assert!(reflectance_to_xyz(&[], Illuminant::D65).is_err());
    assert!(reflectance_to_xyz(&[(500.0, 1.0), (400.0, 1.0)], Illuminant::D65).is_err());
    assert!(emission_to_xyz(&[(500.0, f64::NAN), (600.0, 1.0)]).is_err());
    assert!(emission_to_xyz(&[(400.0, 0.0), (700.0, 0.0)]).is_err());
}

proptest! {
    #[test]
    fn rgb_hsv_rgb(r in 0.0..=1.0f64, g in 0.0..=1.0f64, b in 0.0..=1.0f64) {
        let hsv = rgb_to_hsv([r, g, b]);
        prop_assert!((0.0..360.0).contains(&hsv[0]));
        prop_assert!((0.0..=1.0).contains(&hsv[1]) && (0.0..=1.0).contains(&hsv[2]));
        let back = hsv_to_rgb(hsv);
        prop_assert!(close(&back, &[r, g, b], 1e-12), "{:?} -> {:?} -> {:?}", [r, g, b], hsv, back);
    }

    #[test]
    fn hsv_rgb_hsv(h in 0.0..360.0f64, s in 0.01..=1.0f64, v in 0.01..=1.0f64) {
        let back = rgb_to_hsv(hsv_to_rgb([h, s, v]));
        let dh = (back[0] - h).abs();
        prop_assert!(dh.min(360.0 - dh) < 1e-9 && (back[1] - s).abs() < 1e-12 && (back[2] - v).abs() < 1e-12,
            "{:?} -> {:?}", [h, s, v], back);
    }

    #[test]
    fn rgb_cmyk_rgb(r in 0.0..=1.0f64, g in 0.0..=1.0f64, b in 0.0..=1.0f64) {
        let cmyk = rgb_to_cmyk([r, g, b]);
        // The lecture's form: one of c′, m′, y′ is zero, all in [0, 1].
        prop_assert!(cmyk[..3].contains(&0.0));
        prop_assert!(cmyk.iter().all(|v| (0.0..=1.0).contains(v)));
        prop_assert!(close(&cmyk_to_rgb(cmyk), &[r, g, b], 1e-12));
        let cmy = rgb_to_cmy([r, g, b]);
        prop_assert!(close(&cmyk_to_cmy(cmy_to_cmyk(cmy)), &cmy, 1e-12));
    }

    #[test]
    fn srgb_encode_decode(x in -1.0..=2.0f64, v in 0.0..=1.0f64) {
        prop_assert!((srgb_decode(srgb_encode(x)) - x).abs() < 1e-12);
        prop_assert!((srgb_encode(srgb_decode(v)) - v).abs() < 1e-12);
        prop_assert!(close(&decode_srgb(encode_srgb([x, v, 0.5])), &[x, v, 0.5], 1e-12));
    }

    #[test]
    fn xyz_linear_round_trip(x in -1.0..=2.0f64, y in -1.0..=2.0f64, z in -1.0..=2.0f64) {
        let back = linear_srgb_to_xyz(xyz_to_linear_srgb([x, y, z]));
        prop_assert!(close(&back, &[x, y, z], 1e-12));
    }

    #[test]
    fn bytes_hex_round_trip(r in 0u8..=255, g in 0u8..=255, b in 0u8..=255) {
        let rgb = colour::srgb::from_srgb8([r, g, b]);
        prop_assert_eq!(to_srgb8(rgb), [r, g, b]);
        prop_assert_eq!(parse_hex(&colour::srgb8_to_hex([r, g, b])), Some([r, g, b]));
    }
}
