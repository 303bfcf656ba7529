//! Fuzzes the OpenFOAM polyMesh file parsers (points, faces, owner, boundary).
#![no_main]
use libfuzzer_sys::fuzz_target;
use sightline_input::Limits;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let limits = Limits::default()
        .with_max_values(1 << 20)
        .with_max_mesh_items(1 << 20)
        .with_memory_limit(256 << 20);
    for kind in ["points", "faces", "owner", "boundary"] {
        let _ = sightline_input::openfoam::parse_mesh_bytes(Path::new("fuzz"), kind, data.to_vec(), &limits);
    }
});
