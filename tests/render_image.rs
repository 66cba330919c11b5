//! `render::image`: sRGB encoding, PNG and EXR output, composition.
#![cfg(feature = "render")]

use brdfkit::render::image::{grid, srgb8, GridOptions};
use brdfkit::render::{srgb_decode, srgb_encode, Image};
use brdfkit::Error;

fn test_image(w: usize, h: usize) -> Image {
    Image::from_fn(w, h, |x, y| {
        [
            x as f32 / w as f32,
            y as f32 / h as f32,
            // Out-of-range values: clamped in PNG, kept in EXR.
            if (x + y) % 3 == 0 { 2.5 } else { -0.25 },
        ]
    })
}

fn decode_png(path: &std::path::Path) -> (u32, u32, Vec<u8>) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn srgb_transfer_function() {
    assert_eq!(srgb_encode(0.0), 0.0);
    assert!((srgb_encode(1.0) - 1.0).abs() < 1e-12);
    // The linear segment and its joint with the power segment.
    assert!((srgb_encode(0.002) - 0.02584).abs() < 1e-12);
    assert!((srgb_encode(0.003_130_8) - 0.040_449_936).abs() < 1e-6);
    assert!((srgb_encode(0.5) - (1.055 * 0.5f64.powf(1.0 / 2.4) - 0.055)).abs() < 1e-15);
    // Clamped.
    assert_eq!(srgb_encode(-1.0), 0.0);
    assert_eq!(srgb_encode(7.0), srgb_encode(1.0));
    assert_eq!(srgb_encode(f64::NAN), 0.0);
    for k in 0..=100 {
        let x = f64::from(k) / 100.0;
        assert!((srgb_decode(srgb_encode(x)) - x).abs() < 1e-12, "{x}");
    }
    assert_eq!(srgb8(0.5), 188);
    assert_eq!(srgb8(1.0), 255);
    assert_eq!(srgb8(0.0), 0);
}

#[test]
fn png_decodes_with_the_right_size_and_values() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("a.png");
    let img = test_image(7, 5);
    img.write_png(&p, false).unwrap();
    let (w, h, bytes) = decode_png(&p);
    assert_eq!((w, h), (7, 5));
    assert_eq!(bytes, img.to_srgb8());
    // Clamping: 2.5 → 255, −0.25 → 0.
    assert_eq!(bytes[2], 255);
    assert_eq!(bytes[5], 0);
    // Pixel (3, 2): r = 3/7 encoded.
    let k = (2 * 7 + 3) * 3;
    assert_eq!(bytes[k], srgb8(f64::from(3f32 / 7.0)));
}

#[test]
fn existing_files_are_kept_unless_forced() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("a.png");
    std::fs::write(&p, b"keep me").unwrap();
    let img = test_image(4, 4);
    assert!(matches!(img.write_png(&p, false), Err(Error::Exists(_))));
    assert_eq!(std::fs::read(&p).unwrap(), b"keep me");
    img.write_png(&p, true).unwrap();
    assert_eq!(decode_png(&p).0, 4);
}

#[test]
fn empty_images_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let img = Image::new(0, 3, [0.0; 3]);
    assert!(matches!(
        img.write_png(&dir.path().join("e.png"), false),
        Err(Error::Data(_))
    ));
    assert!(Image::from_pixels(2, 2, vec![[0.0; 3]; 3]).is_err());
}

#[cfg(feature = "exr")]
#[test]
fn exr_reads_back_with_matching_values() {
    use exr::prelude::{read, ReadChannels, ReadLayers};
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("a.exr");
    let img = test_image(13, 6);
    img.write_exr(&p, false).unwrap();
    // Read with the exr crate directly.
    let back = read()
        .no_deep_data()
        .largest_resolution_level()
        .rgb_channels(
            |size, _| {
                (
                    size.width(),
                    size.height(),
                    vec![[0f32; 3]; size.width() * size.height()],
                )
            },
            |(w, _, px): &mut (usize, usize, Vec<[f32; 3]>), pos, (r, g, b): (f32, f32, f32)| {
                px[pos.y() * *w + pos.x()] = [r, g, b];
            },
        )
        .first_valid_layer()
        .all_attributes()
        .from_file(&p)
        .unwrap();
    let (w, h, px) = &back.layer_data.channel_data.pixels;
    assert_eq!((*w, *h), (13, 6));
    assert_eq!(px.as_slice(), img.pixels(), "lossless f32 round trip");
    // And through the crate's reader.
    assert_eq!(Image::read_exr(&p).unwrap(), img);
    // Not overwritten without force.
    assert!(matches!(img.write_exr(&p, false), Err(Error::Exists(_))));
    img.scaled(2.0).write_exr(&p, true).unwrap();
    assert_eq!(
        Image::read_exr(&p).unwrap().get(1, 0).unwrap()[0],
        2.0 / 13.0
    );
}

/// The same image gives the same EXR bytes: its 64 × 64 tiles (20 here)
/// are written in increasing order, which the header states, not in the
/// order the writer's threads finish them.
#[cfg(feature = "exr")]
#[test]
fn exr_files_are_reproducible() {
    use exr::meta::attribute::LineOrder;
    let dir = tempfile::tempdir().unwrap();
    let img = test_image(300, 200);
    let first = dir.path().join("0.exr");
    img.write_exr(&first, false).unwrap();
    let meta = exr::meta::MetaData::read_from_file(&first, false).unwrap();
    assert_eq!(meta.headers[0].line_order, LineOrder::Increasing);
    let bytes = std::fs::read(&first).unwrap();
    for k in 1..6 {
        let p = dir.path().join(format!("{k}.exr"));
        img.write_exr(&p, false).unwrap();
        assert!(std::fs::read(&p).unwrap() == bytes, "write {k} differs");
    }
    assert_eq!(Image::read_exr(&first).unwrap(), img);
}

#[test]
fn grid_places_panels_in_cells() {
    let a = Image::new(10, 8, [1.0, 0.0, 0.0]);
    let b = Image::new(6, 6, [0.0, 1.0, 0.0]);
    let c = Image::new(10, 8, [0.0, 0.0, 1.0]);
    let opts = GridOptions {
        columns: 2,
        gap: 2,
        background: [0.5; 3],
        ..GridOptions::default()
    };
    let g = grid(&[&a, &b, &c], None, &opts).unwrap();
    assert_eq!((g.width(), g.height()), (2 * 10 + 3 * 2, 2 * 8 + 3 * 2));
    assert_eq!(g.get(0, 0).unwrap(), [0.5; 3]);
    assert_eq!(g.get(2, 2).unwrap(), [1.0, 0.0, 0.0]);
    // b is centred in a 10×8 cell starting at (14, 2): offset (2, 1).
    assert_eq!(g.get(14, 2).unwrap(), [0.5; 3]);
    assert_eq!(g.get(16, 3).unwrap(), [0.0, 1.0, 0.0]);
    assert_eq!(g.get(2, 12).unwrap(), [0.0, 0.0, 1.0]);
    // The empty fourth cell keeps the background.
    assert_eq!(g.get(20, 15).unwrap(), [0.5; 3]);
    assert!(grid(&[], None, &opts).is_err());
    assert!(grid(&[&a], Some(&["x".into(), "y".into()]), &opts).is_err());
}

#[test]
fn hstack_with_labels_draws_text_with_the_bundled_font() {
    let a = Image::new(40, 30, [1.0; 3]);
    let labels = vec!["one".to_string(), "two".to_string()];
    let g = brdfkit::render::image::hstack(&[&a, &a], Some(&labels)).unwrap();
    let o = GridOptions::default();
    assert_eq!(g.width(), 2 * 40 + 3 * o.gap);
    // No system font is needed: the font is compiled in.
    assert!(
        brdfkit::render::font::ensure_font(),
        "the bundled font loads"
    );
    assert_eq!(g.height(), 30 + o.label_height + 2 * o.gap);
    // Text pixels (differing from the strip's background) under the panels.
    let y0 = o.gap + 30;
    let background = g.get(0, y0).unwrap();
    let lit = (0..o.label_height)
        .flat_map(|y| (0..g.width()).map(move |x| (x, y0 + y)))
        .filter(|&(x, y)| g.get(x, y).unwrap() != background)
        .count();
    assert!(lit > 10, "label text drawn ({lit} pixels)");
    assert!(g.all_finite());
}
