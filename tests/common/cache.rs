//! Helpers shared by the tests of the run folder's caches (`ray_table.bin`,
//! `frames_cache.bin`, `lines_cache.bin`): a run's outputs without the caches and the pages that say whether they
//! were reused, and a BLAKE3 checksum recomputed over changed bytes, as someone editing a cache
//! file would.
use super::{files, sightline};
use std::path::Path;

/// Files a run writes that say whether a cache was reused (or are the caches themselves).
pub const CACHES_AND_PAGES: [&str; 6] = [
    "ray_table.bin",
    "frames_cache.bin",
    "lines_cache.bin",
    "summary.json",
    "run.json",
    "report.html",
];

/// FNV-1a of `b`: enough to compare outputs without keeping them.
pub fn fnv(b: &[u8]) -> u64 {
    b.iter().fold(0xcbf29ce484222325u64, |h, &x| {
        (h ^ u64::from(x)).wrapping_mul(0x100000001b3)
    })
}

/// Runs a scene (which writes into `out` beside it); stderr and the outputs (name, size,
/// FNV-1a hash) but [`CACHES_AND_PAGES`].
pub fn run_outputs(scene: &Path) -> (String, Vec<(String, usize, u64)>) {
    run_outputs_with(scene, &[])
}

/// [`run_outputs`] with environment variables set.
pub fn run_outputs_with(scene: &Path, env: &[(&str, &str)]) -> (String, Vec<(String, usize, u64)>) {
    let o = if env.is_empty() {
        sightline(&["render", scene.to_str().unwrap()])
    } else {
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_sightline"));
        c.args(["render", scene.to_str().unwrap()]);
        for (k, v) in env {
            c.env(k, v);
        }
        c.output().unwrap()
    };
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "{err}");
    let out = scene.parent().unwrap().join("out");
    let outputs = files(&out)
        .into_iter()
        .filter(|(n, _)| !CACHES_AND_PAGES.contains(&n.as_str()))
        .map(|(n, b)| (n, b.len(), fnv(&b)))
        .collect();
    (err, outputs)
}

/// `b` with the BLAKE3 hash of `b[from..at]` written at `at` (32 bytes): a checksum
/// recomputed over changed contents, which the validation of the contents must then catch.
pub fn reseal_at(mut b: Vec<u8>, from: usize, at: usize) -> Vec<u8> {
    let sum = blake3::hash(&b[from..at]);
    b[at..at + 32].copy_from_slice(sum.as_bytes());
    b
}
