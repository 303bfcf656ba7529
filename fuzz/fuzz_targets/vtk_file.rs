//! Fuzzes the VTK parsers (legacy and XML, chosen by the first byte as in the reader).
#![no_main]
use libfuzzer_sys::fuzz_target;
use sightline_input::Limits;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let limits = Limits::default()
        .with_max_values(1 << 20)
        .with_max_mesh_items(1 << 20)
        .with_memory_limit(256 << 20);
    let _ = sightline_input::vtk::parse_bytes(Path::new("fuzz"), data, &limits);
});
