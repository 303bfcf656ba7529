//! Fuzz target: the SMOKE3D decoder (marker scan, RLE decode of every frame) on arbitrary
//! bytes, and the RLE decoder alone.
#![no_main]
use libfuzzer_sys::fuzz_target;
use sightline_input::fds::{decode_rle, Smoke3dFile};
use sightline_input::Limits;

fuzz_target!(|data: &[u8]| {
    if let Some((&n, rest)) = data.split_first() {
        let _ = decode_rle(rest, n as usize * 4);
    }
    let p = std::env::temp_dir().join(format!("sightline-fuzz-{}.s3d", std::process::id()));
    if std::fs::write(&p, data).is_err() {
        return;
    }
    let limits = Limits::default()
        .with_max_values(1 << 20)
        .with_max_mesh_items(1 << 20)
        .with_memory_limit(256 << 20);
    if let Ok(f) = Smoke3dFile::open(&p, None, &limits) {
        for i in 0..f.frames.len().min(64) {
            let _ = f.frame_bytes(i);
        }
    }
});
