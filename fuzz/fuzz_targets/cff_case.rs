//! Fuzzes the Fluent CFF readers: the bytes as a case file (`.cas.h5`: mesh read and built),
//! then as a data file (`.dat.h5`: every cell field of a 4-cell case), through the HDF5 wrapper.
#![no_main]
use libfuzzer_sys::fuzz_target;
use sightline_input::Limits;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let limits = Limits::default()
        .with_max_values(1 << 20)
        .with_max_mesh_items(1 << 20)
        .with_memory_limit(256 << 20);
    let _ = sightline_input::cff::parse_case_bytes(Path::new("fuzz.cas.h5"), data.to_vec(), &limits);
    let _ = sightline_input::cff::parse_data_bytes(Path::new("fuzz.dat.h5"), data.to_vec(), 4, &limits);
});
