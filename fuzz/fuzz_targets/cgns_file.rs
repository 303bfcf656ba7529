//! Fuzzes the CGNS/HDF5 reader: container check (HDF5 or ADF), zones, element sections
//! (fixed, MIXED, NGON_n/NFACE_n), BCs, the mesh build and every cell-centred field.
#![no_main]
use libfuzzer_sys::fuzz_target;
use sightline_input::Limits;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let limits = Limits::default()
        .with_max_values(1 << 20)
        .with_max_mesh_items(1 << 20)
        .with_memory_limit(256 << 20);
    let _ = sightline_input::cgns::parse_bytes(Path::new("fuzz.cgns"), data.to_vec(), &limits);
});
