//! Fuzz target: the `.smv` parser on arbitrary text (must return Ok or Err, never panic).
#![no_main]
use libfuzzer_sys::fuzz_target;
use sightline_input::fds::parse_smv;
use sightline_input::Limits;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let limits = Limits::default()
        .with_max_values(1 << 20)
        .with_max_mesh_items(1 << 20)
        .with_memory_limit(256 << 20);
    if let Ok(smv) = parse_smv(std::path::Path::new("/nonexistent/fuzz.smv"), &text, &limits) {
        let mut w = Vec::new();
        let _ = sightline_input::fds::build_domain(&smv, &limits, &mut w);
    }
});
