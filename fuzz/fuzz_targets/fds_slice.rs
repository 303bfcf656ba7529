//! Fuzz target: the slice reader (header, frame index, every frame) on arbitrary bytes.
#![no_main]
use libfuzzer_sys::fuzz_target;
use sightline_input::fds::SliceFile;
use sightline_input::Limits;

fuzz_target!(|data: &[u8]| {
    let p = std::env::temp_dir().join(format!("sightline-fuzz-{}.sf", std::process::id()));
    if std::fs::write(&p, data).is_err() {
        return;
    }
    let limits = Limits::default()
        .with_max_values(1 << 20)
        .with_max_mesh_items(1 << 20)
        .with_memory_limit(256 << 20);
    if let Ok(f) = SliceFile::open(&p, None, &limits) {
        for i in 0..f.times.len().min(64) {
            let _ = f.read_frame(i);
        }
    }
});
