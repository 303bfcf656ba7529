//! Fuzzes the EnSight Gold case-file parser and the resolution of every file it names into the
//! files of each time step (time sets, wildcards, file sets).
#![no_main]
use libfuzzer_sys::fuzz_target;
use sightline_input::Limits;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let limits = Limits::default()
        .with_max_values(1 << 16)
        .with_max_mesh_items(1 << 20)
        .with_memory_limit(256 << 20);
    if let Ok(case) = sightline_input::ensight::parse_case_bytes(Path::new("fuzz.case"), data, &limits) {
        let _ = case.steps(&case.geometry);
        for v in &case.variables {
            if let Some(f) = &v.file {
                let _ = case.steps(f);
            }
        }
    }
});
