//! Fuzzes the OpenFOAM field parser: any bytes must give a value or an error, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;
use sightline_input::Limits;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let limits = Limits::default()
        .with_max_values(1 << 20)
        .with_max_mesh_items(1 << 20)
        .with_memory_limit(256 << 20);
    for want in [0, 1, 3] {
        let _ = sightline_input::openfoam::parse_field_bytes(Path::new("fuzz"), data.to_vec(), 2, want, &limits);
    }
});
