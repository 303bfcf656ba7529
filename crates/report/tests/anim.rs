//! Animations: APNG chunk structure (acTL frame count, fcTL delays), frames decoded back,
//! determinism; MP4 via ffmpeg only when it is installed.

mod common;

use common::{names, png_chunks, scratch};
use sightline_report::{write_apng, write_mp4_if_ffmpeg, write_mp4_with, write_png_raw, PixelFormat, ReportError};

fn grey_frames(n: usize, w: u32, h: u32) -> Vec<Vec<u8>> {
    (0..n).map(|k| vec![(k * 40) as u8; (w * h) as usize]).collect()
}

fn be32(b: &[u8]) -> u32 {
    u32::from_be_bytes(b[..4].try_into().unwrap())
}

#[test]
fn apng_has_the_announced_frames() {
    let dir = scratch();
    let path = dir.path().join("anim.png");
    let frames = grey_frames(5, 6, 4);
    write_apng(&path, 6, 4, PixelFormat::Gray8, &frames, 10.0).unwrap();
    let chunks = png_chunks(&std::fs::read(&path).unwrap());
    let actl = chunks.iter().find(|c| c.0 == "acTL").expect("acTL chunk");
    assert_eq!(be32(&actl.1[0..]), 5, "num_frames");
    assert_eq!(be32(&actl.1[4..]), 0, "num_plays: loop forever");
    let fctl: Vec<&Vec<u8>> = chunks.iter().filter(|c| c.0 == "fcTL").map(|c| &c.1).collect();
    assert_eq!(fctl.len(), 5, "one fcTL per frame");
    for f in &fctl {
        assert_eq!((be32(&f[4..]), be32(&f[8..])), (6, 4), "full-size frames");
        let (num, den) = (u16::from_be_bytes([f[20], f[21]]), u16::from_be_bytes([f[22], f[23]]));
        assert_eq!((num, den), (1, 10), "delay 1/10 s at 10 fps");
    }
    // acTL before the first IDAT, as the APNG spec requires; first frame is the IDAT image.
    let pos = |t: &str| chunks.iter().position(|c| c.0 == t).unwrap();
    assert!(pos("acTL") < pos("IDAT") && pos("fcTL") < pos("IDAT"));
    assert_eq!(chunks.iter().filter(|c| c.0 == "fdAT").count(), 4);

    // Decode every frame with the png crate.
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
    let mut reader = dec.read_info().unwrap();
    assert_eq!(reader.info().animation_control.map(|a| a.num_frames), Some(5));
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    for (k, expected) in frames.iter().enumerate() {
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!(&buf[..info.buffer_size()], &expected[..], "frame {k}");
    }
}

#[test]
fn apng_fractional_fps_uses_milliseconds_and_is_deterministic() {
    let dir = scratch();
    let frames: Vec<Vec<u8>> = (0..3).map(|k| vec![k as u8 * 60; 3 * 2 * 4]).collect();
    let (a, b) = (dir.path().join("a.png"), dir.path().join("b.png"));
    write_apng(&a, 3, 2, PixelFormat::Rgba8, frames.iter(), 2.5).unwrap();
    write_apng(&b, 3, 2, PixelFormat::Rgba8, frames.iter(), 2.5).unwrap();
    let bytes = std::fs::read(&a).unwrap();
    assert_eq!(bytes, std::fs::read(&b).unwrap());
    let chunks = png_chunks(&bytes);
    let f = &chunks.iter().find(|c| c.0 == "fcTL").unwrap().1;
    assert_eq!(
        (u16::from_be_bytes([f[20], f[21]]), u16::from_be_bytes([f[22], f[23]])),
        (400, 1000)
    );
}

#[test]
fn apng_bad_frames_leave_nothing() {
    let dir = scratch();
    let path = dir.path().join("bad.png");
    let mut frames = grey_frames(3, 4, 4);
    frames[2].pop();
    let e = write_apng(&path, 4, 4, PixelFormat::Gray8, &frames, 10.0).unwrap_err();
    assert!(e.to_string().contains("frame 2 has 15 bytes, expected 16"), "{e}");
    let none: Vec<Vec<u8>> = Vec::new();
    assert!(matches!(
        write_apng(&path, 4, 4, PixelFormat::Gray8, &none, 10.0),
        Err(ReportError::Input { .. })
    ));
    assert!(write_apng(&path, 4, 4, PixelFormat::Gray8, grey_frames(1, 4, 4), 0.0).is_err());
    assert!(write_apng(&path, 4, 4, PixelFormat::Gray8, grey_frames(1, 4, 4), f64::NAN).is_err());
    assert!(names(dir.path()).is_empty(), "left: {:?}", names(dir.path()));
}

#[test]
fn mp4_without_ffmpeg_is_ok_false_and_writes_nothing() {
    let dir = scratch();
    let out = dir.path().join("movie.mp4");
    let missing = std::ffi::OsStr::new("sightline-no-such-ffmpeg-program");
    let wrote = write_mp4_with(missing, &out, dir.path().join("f_%03d.png"), 10.0).unwrap();
    assert!(!wrote);
    assert!(names(dir.path()).is_empty(), "left: {:?}", names(dir.path()));
}

#[test]
fn mp4_with_ffmpeg_when_installed() {
    let dir = scratch();
    for k in 0..4u8 {
        let px: Vec<u8> = (0..(33 * 21 * 3)).map(|i| (i as u8).wrapping_mul(k + 1)).collect();
        write_png_raw(dir.path().join(format!("f_{k:03}.png")), 33, 21, PixelFormat::Rgb8, &px).unwrap();
    }
    let out = dir.path().join("movie.mp4");
    let wrote = write_mp4_if_ffmpeg(&out, dir.path().join("f_%03d.png"), 4.0).unwrap();
    if !wrote {
        eprintln!("SKIP mp4_with_ffmpeg_when_installed: ffmpeg is not on PATH");
        assert!(!out.exists());
        return;
    }
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(&bytes[4..8], b"ftyp", "MP4 starts with an ftyp box");
    let again = dir.path().join("again.mp4");
    assert!(write_mp4_if_ffmpeg(&again, dir.path().join("f_%03d.png"), 4.0).unwrap());
    assert_eq!(
        bytes,
        std::fs::read(&again).unwrap(),
        "ffmpeg asked for bit-exact output"
    );
    let temps: Vec<String> = names(dir.path()).into_iter().filter(|n| n.ends_with(".tmp")).collect();
    assert!(temps.is_empty(), "{temps:?}");
    // A bad pattern is an ffmpeg error naming the output, and leaves no file.
    let bad = dir.path().join("bad.mp4");
    let e = write_mp4_if_ffmpeg(&bad, dir.path().join("none_%03d.png"), 4.0).unwrap_err();
    assert!(matches!(e, ReportError::External { .. }), "{e}");
    assert!(!bad.exists());
}
