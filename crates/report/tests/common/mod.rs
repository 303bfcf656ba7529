//! Shared helpers for the integration tests: a scratch directory and a small PNG chunk parser.
#![allow(dead_code)]

use std::path::Path;

/// A fresh scratch directory, removed when dropped.
pub fn scratch() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("sightline-report-test-")
        .tempdir()
        .expect("create scratch dir")
}

/// Names of the files in `dir`, sorted.
pub fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The chunks of a PNG file as (type, data), checking the signature and every CRC
/// (CRC-32 computed here bit by bit, independent of the png crate's).
pub fn png_chunks(bytes: &[u8]) -> Vec<(String, Vec<u8>)> {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    let mut out = Vec::new();
    let mut p = 8;
    while p < bytes.len() {
        let len = u32::from_be_bytes(bytes[p..p + 4].try_into().unwrap()) as usize;
        let kind = String::from_utf8(bytes[p + 4..p + 8].to_vec()).unwrap();
        let data = bytes[p + 8..p + 8 + len].to_vec();
        let crc = u32::from_be_bytes(bytes[p + 8 + len..p + 12 + len].try_into().unwrap());
        assert_eq!(crc, crc32(&bytes[p + 4..p + 8 + len]), "CRC of chunk {kind}");
        out.push((kind, data));
        p += 12 + len;
    }
    assert_eq!(p, bytes.len(), "PNG ends at a chunk boundary");
    assert_eq!(out.last().map(|c| c.0.as_str()), Some("IEND"));
    out
}

fn crc32(data: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &b in data {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
        }
    }
    !c
}

/// Decodes a (non-animated view of a) PNG with the png crate: (width, height, color, bytes).
pub fn decode_png(path: &Path) -> (u32, u32, png::ColorType, Vec<u8>) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info.width, info.height, info.color_type, buf)
}
