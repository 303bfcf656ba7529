//! Issue 10: the frames cache (`frames_cache.bin`, crates/job/src/frames_cache.rs). A rerun on
//! unchanged inputs takes each frame's α from it and writes outputs byte-identical to a run
//! without it, at any thread count; each of a catalogue of damaged caches is reported, rebuilt
//! and rewritten with outputs equal to a clean run; a cache saved for other inputs is not used;
//! inputs modified too recently to trust their stamps, raw binary sources and
//! `cache_frames = false` write none.
mod common;
use common::cache::{
    assert_listed_by_size, assert_reruns_reuse, check_catalogue, reseal_at, run_outputs, run_warnings, CleanRun,
};
use common::*;
use std::path::{Path, PathBuf};

const FRAMES: &str = "times_s = [60.0, 120.0, 150.0, 240.0]";

/// The frames cache of the run in `dir/out`.
fn cache_of(dir: &Path) -> PathBuf {
    dir.join("out/frames_cache.bin")
}

/// Header 8 + 32 + 8 + 8 + 32 bytes, then per frame: negatives u64, α f32 × samples, BLAKE3.
const HEADER: usize = 88;

fn layout(b: &[u8]) -> (usize, usize, usize) {
    let frames = u64::from_le_bytes(b[40..48].try_into().unwrap()) as usize;
    let samples = u64::from_le_bytes(b[48..56].try_into().unwrap()) as usize;
    let record = 8 + 4 * samples + 32;
    assert_eq!(HEADER + frames * record, b.len(), "layout as documented");
    (frames, samples, record)
}

/// Frame `k`'s record checksum recomputed over key, frame number and record.
fn reseal_record(mut b: Vec<u8>, k: usize) -> Vec<u8> {
    let (_, _, record) = layout(&b);
    let at = HEADER + k * record;
    let mut h = blake3::Hasher::new();
    h.update(&b[8..40]);
    h.update(&(k as u64).to_le_bytes());
    h.update(&b[at..at + record - 32]);
    b[at + record - 32..at + record].copy_from_slice(h.finalize().as_bytes());
    b
}

fn set_f32(b: &mut [u8], at: usize, v: f32) {
    b[at..at + 4].copy_from_slice(&v.to_le_bytes());
}

#[test]
fn issue_10_frames_cache_rerun_is_byte_identical_at_any_thread_count() {
    // The reference: the same scene without the cache.
    let off = tempfile::tempdir().unwrap();
    let scene_off = room_fire_scene(off.path(), "out", FRAMES, "cache_frames = false");
    let (_, reference) = run_outputs(&scene_off);
    assert!(!cache_of(off.path()).exists(), "cache_frames = false writes none");

    let dir = tempfile::tempdir().unwrap();
    let scene = room_fire_scene(dir.path(), "out", FRAMES, "");
    let (err, first) = run_outputs(&scene);
    assert_eq!(first, reference, "{err}");
    let cache = cache_of(dir.path());
    let saved = std::fs::read(&cache).unwrap();
    let (frames, _, _) = layout(&saved);
    assert_eq!(frames, 4);
    assert_listed_by_size(dir.path(), "frames_cache.bin", saved.len());
    assert_reruns_reuse(
        dir.path(),
        &scene,
        &cache,
        &saved,
        &reference,
        &run_warnings(off.path()),
    );

    // Proof that a rerun takes α from the cache: a cache whose α is doubled and whose checksums
    // were recomputed (values still valid, so nothing can tell) changes the results.
    let mut doubled = saved.clone();
    let (frames, samples, record) = layout(&doubled);
    for k in 0..frames {
        let at = HEADER + k * record + 8;
        for i in 0..samples {
            let v = f32::from_le_bytes(doubled[at + 4 * i..at + 4 * i + 4].try_into().unwrap());
            set_f32(&mut doubled, at + 4 * i, 2.0 * v);
        }
        doubled = reseal_record(doubled, k);
    }
    std::fs::write(&cache, &doubled).unwrap();
    let (_, forged) = run_outputs(&scene);
    assert_ne!(forged, reference, "the rerun read its α from the cache");
}

#[test]
fn issue_10_a_damaged_frames_cache_is_rebuilt_rewritten_and_said() {
    let dir = tempfile::tempdir().unwrap();
    let scene = room_fire_scene(dir.path(), "out", FRAMES, "animation = \"none\"");
    let (clean_err, clean) = run_outputs(&scene);
    let cache = cache_of(dir.path());
    let original = std::fs::read(&cache).unwrap();
    let clean_warnings = run_warnings(dir.path());

    // Another run's cache of as many frames: other times (another key), and other optics
    // (its records grafted under this header).
    let other_dir = tempfile::tempdir().unwrap();
    let other_scene = room_fire_scene(
        other_dir.path(),
        "out",
        "times_s = [60.0, 120.0, 180.0, 240.0]",
        "animation = \"none\"",
    );
    run_outputs(&other_scene);
    let other_times = std::fs::read(cache_of(other_dir.path())).unwrap();
    assert_eq!(other_times.len(), original.len());
    let text = std::fs::read_to_string(&scene)
        .unwrap()
        .replace("preset = \"polystyrene\"", "preset = \"fds-default\"");
    std::fs::write(other_dir.path().join("scene.toml"), text).unwrap();
    run_outputs(&other_scene);
    let other_optics = std::fs::read(cache_of(other_dir.path())).unwrap();
    assert_ne!(other_optics[8..40], original[8..40], "other optics, another key");
    let grafted = [&original[..HEADER], &other_optics[HEADER..]].concat();

    let (stale, damaged) = catalogue(&original, &other_times, &grafted);
    assert!(damaged.len() >= 15, "{} corruptions", damaged.len());
    let clean_run = CleanRun {
        dir: dir.path(),
        scene: &scene,
        cache: &cache,
        original: &original,
        err: &clean_err,
        outputs: &clean,
        warnings: &clean_warnings,
    };
    check_catalogue(
        &clean_run,
        stale,
        damaged,
        "saved frames cache is damaged",
        "frames cache",
    );
}

/// Caches saved for other inputs (not used, silently) and damaged ones (not used, said).
#[allow(clippy::type_complexity)]
fn catalogue(
    o: &[u8],
    other_times: &[u8],
    grafted: &[u8],
) -> (Vec<(&'static str, Vec<u8>)>, Vec<(&'static str, Vec<u8>)>) {
    let (_, samples, record) = layout(o);
    let with = |f: &dyn Fn(&mut Vec<u8>)| {
        let mut b = o.to_vec();
        f(&mut b);
        b
    };
    let alpha = |k: usize, i: usize| HEADER + k * record + 8 + 4 * i;
    let end = o.len();
    let header_resealed = |f: &dyn Fn(&mut Vec<u8>)| reseal_at(with(f), 0, 56);
    let stale = vec![("saved for other times (another key)", other_times.to_vec())];
    let damaged = vec![
        ("a flipped bit", with(&|b| b[end / 2] ^= 0x10)),
        ("a flipped bit in the header", with(&|b| b[44] ^= 1)),
        ("cut short", o[..end - 100].to_vec()),
        ("the last record cut off", o[..end - record].to_vec()),
        ("empty", Vec::new()),
        ("only the magic", o[..8].to_vec()),
        ("another magic", with(&|b| b[0] = b'X')),
        ("a zeroed header checksum", with(&|b| b[56..88].fill(0))),
        ("a zeroed record checksum", with(&|b| b[end - 32..].fill(0))),
        ("junk appended", [o, &[7u8; 64][..]].concat()),
        (
            "α × 10",
            with(&|b| {
                let at = alpha(1, samples / 2);
                let v = f32::from_le_bytes(b[at..at + 4].try_into().unwrap());
                set_f32(b, at, 10.0 * v + 1.0)
            }),
        ),
        ("a negative count changed", with(&|b| b[HEADER + record] ^= 1)),
        ("two records swapped", {
            let r = |k: usize| &o[HEADER + k * record..HEADER + (k + 1) * record];
            [&o[..HEADER], r(1), r(0), r(2), r(3)].concat()
        }),
        ("another run's records under this header", grafted.to_vec()),
        (
            "resealed: one frame more",
            header_resealed(&|b| {
                let f = u64::from_le_bytes(b[40..48].try_into().unwrap());
                b[40..48].copy_from_slice(&(f + 1).to_le_bytes())
            }),
        ),
        (
            "resealed: another sample count",
            header_resealed(&|b| b[48..56].copy_from_slice(&(samples as u64 - 1).to_le_bytes())),
        ),
        (
            "resealed: a huge frame count",
            header_resealed(&|b| b[40..48].copy_from_slice(&(u64::MAX / 2).to_le_bytes())),
        ),
        (
            "resealed: a NaN α",
            reseal_record(with(&|b| set_f32(b, alpha(2, 3), f32::NAN)), 2),
        ),
        (
            "resealed: a negative α",
            reseal_record(with(&|b| set_f32(b, alpha(0, 0), -1e-3)), 0),
        ),
        (
            "resealed: an infinite α",
            reseal_record(with(&|b| set_f32(b, alpha(3, samples - 1), f32::INFINITY)), 3),
        ),
        (
            "resealed: more negative values than values",
            reseal_record(
                with(&|b| b[HEADER..HEADER + 8].copy_from_slice(&u64::MAX.to_le_bytes())),
                0,
            ),
        ),
    ];
    (stale, damaged)
}

/// Sets the modification time of the file `path`.
fn set_modified(path: &Path, when: std::time::SystemTime) {
    std::fs::File::options()
        .write(true)
        .open(path)
        .unwrap()
        .set_modified(when)
        .unwrap();
}

/// The shipped 1 m data copied (so its files can be changed) with every modification time set
/// `age` in the past.
fn copy_data(to: &Path, age: std::time::Duration) {
    fn walk(from: &Path, to: &Path, when: std::time::SystemTime) {
        std::fs::create_dir_all(to).unwrap();
        for e in std::fs::read_dir(from).unwrap() {
            let e = e.unwrap();
            let dest = to.join(e.file_name());
            if e.file_type().unwrap().is_dir() {
                walk(&e.path(), &dest, when);
            } else {
                std::fs::copy(e.path(), &dest).unwrap();
                set_modified(&dest, when);
            }
        }
    }
    walk(&room_fire_data(), to, std::time::SystemTime::now() - age);
}

fn scene_on(dir: &Path, data: &Path, extra: &str) -> PathBuf {
    let scene = room_fire_scene(dir, "out", FRAMES, extra);
    let text = std::fs::read_to_string(&scene)
        .unwrap()
        .replace(&room_fire_data().display().to_string(), &data.display().to_string());
    std::fs::write(&scene, text).unwrap();
    scene
}

#[test]
fn issue_10_frames_cache_follows_its_inputs() {
    let data_dir = tempfile::tempdir().unwrap();
    let data = data_dir.path().join("case");
    // Just written: stamps within the clock's resolution of a change are not trusted.
    copy_data(&data, std::time::Duration::ZERO);
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_on(dir.path(), &data, "");
    run_outputs(&scene);
    assert!(!cache_of(dir.path()).exists(), "inputs modified just now: no cache");

    copy_data(&data, std::time::Duration::from_secs(3600));
    run_outputs(&scene);
    let saved = std::fs::read(cache_of(dir.path())).unwrap();

    // A field of a rendered frame replaced (another frame's, an hour old too): the cache is not
    // used, the results are those of a run without it on the changed data, and it is rewritten.
    let day = std::time::Duration::from_secs(86_400);
    for f in ["Ysoot.gz", "rho.gz"] {
        let dest = data.join("120").join(f);
        std::fs::copy(data.join("240").join(f), &dest).unwrap();
        set_modified(&dest, std::time::SystemTime::now() - day);
    }
    let (err, changed) = run_outputs(&scene);
    assert!(!err.contains("damaged"), "saved for other inputs: not damage: {err}");
    let off = tempfile::tempdir().unwrap();
    let (_, reference) = run_outputs(&scene_on(off.path(), &data, "cache_frames = false"));
    assert_eq!(changed, reference);
    assert!(
        std::fs::read(cache_of(dir.path())).unwrap() != saved,
        "rewritten for the new inputs"
    );
}

#[test]
fn issue_10_raw_binary_sources_keep_no_frames_cache() {
    let dir = tempfile::tempdir().unwrap();
    let scene = fds_fixture_scene(dir.path(), [32, 18]);
    let (err, _) = run_outputs(&scene);
    assert!(!err.contains("frames cache"), "{err}");
    assert!(dir.path().join("out/frames.csv").is_file());
    assert!(!cache_of(dir.path()).exists(), "SMOKE3D bytes are read as they are");
}
