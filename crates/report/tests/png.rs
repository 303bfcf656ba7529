//! PNG writers decoded back with the png crate; pixel values checked against hand-computed ones.

mod common;

use common::{decode_png, png_chunks, scratch};
use sightline_report::{
    write_opacity_png, write_png_gray8, write_png_raw, write_png_rgb8, write_png_rgba8, PixelFormat, ReportError,
};

#[test]
fn gray8_values_and_orientation() {
    let dir = scratch();
    let path = dir.path().join("g.png");
    // 3 wide, 2 high; row 0 (top) = 0, 0.5, 1; row 1 = clamped out-of-range values.
    write_png_gray8(&path, 3, 2, &[0.0, 0.5, 1.0, -0.2, 1.0 / 255.0, 7.0]).unwrap();
    let (w, h, color, px) = decode_png(&path);
    assert_eq!((w, h, color), (3, 2, png::ColorType::Grayscale));
    assert_eq!(px, vec![0, 128, 255, 0, 1, 255]);
    // Grey data carries no sRGB chunk.
    let chunks = png_chunks(&std::fs::read(&path).unwrap());
    assert!(!chunks.iter().any(|c| c.0 == "sRGB"));
}

#[test]
fn opacity_png_is_black_where_opaque() {
    let dir = scratch();
    let path = dir.path().join("o.png");
    write_opacity_png(&path, 2, 2, &[0.0, 1.0, 0.25, 0.75]).unwrap();
    let (_, _, _, px) = decode_png(&path);
    // 255·(1 − o): 255, 0, 191.25 → 191, 63.75 → 64.
    assert_eq!(px, vec![255, 0, 191, 64]);
}

#[test]
fn rgb_and_rgba_are_srgb_encoded_with_linear_alpha() {
    let dir = scratch();
    let p3 = dir.path().join("c.png");
    write_png_rgb8(&p3, 2, 1, &[[0.5, 0.18, 0.0], [1.0, 0.002, 0.0031308]]).unwrap();
    let (w, h, color, px) = decode_png(&p3);
    assert_eq!((w, h, color), (2, 1, png::ColorType::Rgb));
    // sRGB(0.5) = 0.73536 → 188; sRGB(0.18) = 0.46137 → 118; 12.92·0.002 = 0.02584 → 7;
    // 12.92·0.0031308 = 0.04045 → 10.
    assert_eq!(px, vec![188, 118, 0, 255, 7, 10]);
    let chunks = png_chunks(&std::fs::read(&p3).unwrap());
    assert!(chunks.iter().any(|c| c.0 == "sRGB"), "colour PNG marked sRGB");

    let p4 = dir.path().join("a.png");
    write_png_rgba8(&p4, 1, 2, &[[0.5, 0.5, 0.5, 0.5], [0.0, 1.0, 0.0, 0.2]]).unwrap();
    let (w, h, color, px) = decode_png(&p4);
    assert_eq!((w, h, color), (1, 2, png::ColorType::Rgba));
    // alpha is linear: 0.5 → 128, 0.2 → 51.
    assert_eq!(px, vec![188, 188, 188, 128, 0, 255, 0, 51]);
}

#[test]
fn raw_bytes_round_trip() {
    let dir = scratch();
    let path = dir.path().join("r.png");
    let data: Vec<u8> = (0..(5 * 4 * 4)).map(|k| (k * 7 % 256) as u8).collect();
    write_png_raw(&path, 5, 4, PixelFormat::Rgba8, &data).unwrap();
    let (w, h, _, px) = decode_png(&path);
    assert_eq!((w, h), (5, 4));
    assert_eq!(px, data);
}

#[test]
fn bad_input_is_refused_and_writes_nothing() {
    let dir = scratch();
    let path = dir.path().join("bad.png");
    let e = write_png_gray8(&path, 2, 2, &[0.0; 3]).unwrap_err();
    assert!(
        matches!(e, ReportError::Input { .. }) && e.to_string().contains("needs 4 values"),
        "{e}"
    );
    let e = write_png_gray8(&path, 0, 0, &[]).unwrap_err();
    assert!(e.to_string().contains("at least 1"), "{e}");
    let e = write_png_rgb8(&path, 2, 1, &[[0.0; 3], [0.0, f32::NAN, 0.0]]).unwrap_err();
    assert!(e.to_string().contains("row 0, column 1"), "{e}");
    let e = write_opacity_png(&path, 1, 2, &[0.0, f32::INFINITY]).unwrap_err();
    assert!(e.to_string().contains("row 1, column 0"), "{e}");
    assert_eq!(e.path(), path.as_path());
    assert!(
        common::names(dir.path()).is_empty(),
        "nothing written: {:?}",
        common::names(dir.path())
    );
}

#[test]
fn same_pixels_same_bytes() {
    let dir = scratch();
    let data: Vec<[f32; 4]> = (0..64 * 48)
        .map(|k| [(k % 64) as f32 / 63.0, 0.3, (k / 64) as f32 / 47.0, 0.9])
        .collect();
    let (a, b) = (dir.path().join("a.png"), dir.path().join("b.png"));
    write_png_rgba8(&a, 64, 48, &data).unwrap();
    write_png_rgba8(&b, 64, 48, &data).unwrap();
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}
