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

/// `run.json`'s warnings of the run in `dir/out`.
pub fn run_warnings(dir: &Path) -> serde_json::Value {
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("out/run.json")).unwrap()).unwrap();
    v["warnings"].clone()
}

/// The inode of `p` (a cache taken over by the next run is hard-linked, not copied).
pub fn inode(p: &Path) -> u64 {
    std::os::unix::fs::MetadataExt::ino(&std::fs::metadata(p).unwrap())
}

/// A clean run of `scene` (in `dir`) whose cache file `cache` holds `original`: what each run
/// on a corrupted cache is held to.
pub struct CleanRun<'a> {
    pub dir: &'a Path,
    pub scene: &'a Path,
    pub cache: &'a Path,
    pub original: &'a [u8],
    /// The clean run's stderr and outputs ([`run_outputs`]).
    pub err: &'a str,
    pub outputs: &'a [(String, usize, u64)],
    /// The clean run's `run.json` warnings.
    pub warnings: &'a serde_json::Value,
}

/// Writes each cache of `stale` (saved for other inputs: not used, silently) and of `damaged`
/// (not used, said) over the clean one and reruns: a damaged one gives exactly one line more
/// on stderr, holding `said` and "rewritten", and one warning more in `run.json` holding
/// `warned`; a stale one gives none; the outputs equal the clean run's and the cache is
/// rewritten to the clean bytes every time.
pub fn check_catalogue(
    clean: &CleanRun,
    stale: Vec<(&str, Vec<u8>)>,
    damaged: Vec<(&str, Vec<u8>)>,
    said: &str,
    warned: &str,
) {
    for (what, bytes, is_damaged) in stale
        .into_iter()
        .map(|(w, b)| (w, b, false))
        .chain(damaged.into_iter().map(|(w, b)| (w, b, true)))
    {
        std::fs::write(clean.cache, &bytes).unwrap();
        let (err, outputs) = run_outputs(clean.scene);
        assert_eq!(
            err.contains(said) && err.contains("rewritten"),
            is_damaged,
            "{what}: {err}"
        );
        assert_eq!(
            err.lines().count(),
            clean.err.lines().count() + usize::from(is_damaged),
            "{what}: one line more: {err}"
        );
        assert_eq!(outputs, clean.outputs, "{what}: results as from a clean run");
        assert!(
            std::fs::read(clean.cache).unwrap() == clean.original,
            "{what}: the cache is rewritten"
        );
        let mut warnings = run_warnings(clean.dir);
        if is_damaged {
            warnings
                .as_array_mut()
                .unwrap()
                .retain(|w| !w.as_str().unwrap().contains(warned));
        }
        assert_eq!(&warnings, clean.warnings, "{what}: the same warnings otherwise");
    }
}

/// `run.json` of the run in `dir/out` lists the cache `name` by its size `bytes` only (no
/// SHA-256: the cache carries its own checksums).
pub fn assert_listed_by_size(dir: &Path, name: &str, bytes: usize) {
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("out/run.json")).unwrap()).unwrap();
    let entry = v["files"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["path"] == name)
        .unwrap_or_else(|| panic!("run.json lists {name}"));
    assert_eq!(entry["bytes"].as_u64(), Some(bytes as u64));
    assert!(entry["sha256"].is_null(), "listed by size only, like the table");
}

/// The run of `scene` (in `dir`) has the `warnings`; reruns at 1 and 2 threads: each reuses the cache file `cache` (no
/// warning: `run.json`'s warnings stay `warnings`), gives the `reference` outputs, and takes the
/// verified file over into the new run by a link, its bytes still `saved`.
pub fn assert_reruns_reuse(
    dir: &Path,
    scene: &Path,
    cache: &Path,
    saved: &[u8],
    reference: &[(String, usize, u64)],
    warnings: &serde_json::Value,
) {
    assert_eq!(&run_warnings(dir), warnings, "the first run's warnings");
    for threads in ["1", "2"] {
        let before = inode(cache);
        let (err, again) = run_outputs_with(scene, &[("RAYON_NUM_THREADS", threads)]);
        assert!(!err.contains("damaged"), "{err}");
        assert_eq!(again, reference, "{threads} thread(s)");
        assert_eq!(
            inode(cache),
            before,
            "the verified cache goes on into the new run (linked)"
        );
        assert!(
            std::fs::read(cache).unwrap() == saved,
            "{threads} thread(s): the cache is unchanged"
        );
        assert_eq!(&run_warnings(dir), warnings, "{threads} thread(s): the same warnings");
    }
}
