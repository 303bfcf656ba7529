//! Issue 10: the lines cache (`lines_cache.bin`, crates/job/src/lines_cache.rs). A rerun on the
//! same geometry takes the maps' and routes' lines of sight from it and writes outputs
//! byte-identical to a run that traces them, at any thread count; each of a catalogue of
//! damaged files is reported, traced again and rewritten with outputs equal to a clean run; a
//! file saved for other maps is not used; `reuse_table = false` writes none.
mod common;
use common::cache::{
    assert_listed_by_size, assert_reruns_reuse, check_catalogue, reseal_at, run_outputs, run_warnings, CleanRun,
};
use common::*;
use std::path::{Path, PathBuf};

const FRAMES: &str = "times_s = [60.0, 150.0, 240.0]";

/// A sign, two targets, a map looking at both and a route, added to the room-fire scene.
const OBSERVERS: &str = r#"
[[sign]]
name = "exit sign"
centre = [15.0, 0.0, 2.5]
width_m = 1.2
height_m = 0.4
width_direction = [1.0, 0.0, 0.0]

[[target]]
name = "window centre"
centre = [30.0, 15.0, 6.0]
width_m = 2.0
height_m = 2.0
width_direction = [0.0, 1.0, 0.0]

[[map]]
name = "exit"
targets = ["exit sign", "window centre"]
z_m = 1.8
spacing_m = 2.0

[[route]]
name = "walk"
waypoints = [[25.0, 25.0], [15.0, 5.0]]
targets = ["exit sign"]
z_m = 1.8
spacing_m = 1.0
"#;

fn scene(dir: &Path, output: &str, spacing: &str) -> PathBuf {
    let path = room_fire_scene(dir, "out", FRAMES, &format!("animation = \"none\"\n{output}"));
    let text = std::fs::read_to_string(&path).unwrap() + &OBSERVERS.replace("spacing_m = 2.0", spacing);
    std::fs::write(&path, text).unwrap();
    path
}

fn cache_of(dir: &Path) -> PathBuf {
    dir.join("out/lines_cache.bin")
}

/// Magic 8, key 32, set count 8.
const HEADER: usize = 48;

/// Where each set starts, its point count and where its point states start, read from the
/// layout the module documents: table (location u8, samples, rays, entries u64; offsets;
/// ids; weights), then a state byte per point.
fn sets(b: &[u8]) -> Vec<(usize, usize, usize)> {
    let count = u64::from_le_bytes(b[40..48].try_into().unwrap()) as usize;
    let u64_at = |o: usize| u64::from_le_bytes(b[o..o + 8].try_into().unwrap()) as usize;
    let mut at = HEADER;
    let mut out = Vec::new();
    for _ in 0..count {
        let (rays, entries) = (u64_at(at + 9), u64_at(at + 17));
        let states = at + 25 + 8 * (rays + 1) + 8 * entries;
        out.push((at, rays, states));
        at = states + rays;
    }
    assert_eq!(at + 32, b.len(), "layout as documented");
    out
}

/// `b` with its checksum recomputed over all that comes before it.
fn reseal(b: Vec<u8>) -> Vec<u8> {
    let end = b.len() - 32;
    reseal_at(b, 0, end)
}

#[test]
fn issue_10_lines_cache_rerun_is_byte_identical_at_any_thread_count() {
    // The reference: the same scene without any cache.
    let off = tempfile::tempdir().unwrap();
    let scene_off = scene(off.path(), "reuse_table = false", "spacing_m = 2.0");
    let (_, reference) = run_outputs(&scene_off);
    assert!(!cache_of(off.path()).exists(), "reuse_table = false writes none");

    let dir = tempfile::tempdir().unwrap();
    let scene = scene(dir.path(), "", "spacing_m = 2.0");
    let (err, first) = run_outputs(&scene);
    assert_eq!(first, reference, "{err}");
    let cache = cache_of(dir.path());
    let saved = std::fs::read(&cache).unwrap();
    let layout = sets(&saved);
    // The map's two targets, then the route's one; 15 x 15 map points.
    assert_eq!(layout.iter().map(|s| s.1).collect::<Vec<_>>()[..2], [225, 225]);
    assert_eq!(layout.len(), 3);
    assert_listed_by_size(dir.path(), "lines_cache.bin", saved.len());
    assert_reruns_reuse(
        dir.path(),
        &scene,
        &cache,
        &saved,
        &reference,
        &run_warnings(off.path()),
    );

    // Proof that a rerun takes its lines from the file: every point state of the map's first
    // target forged to "blocked" (still a valid state, checksum recomputed) changes the map.
    let mut forged = saved.clone();
    let (_, rays, states) = layout[0];
    forged[states..states + rays].fill(1);
    std::fs::write(&cache, reseal(forged)).unwrap();
    let (_, changed) = run_outputs(&scene);
    assert_ne!(changed, reference, "the rerun read its lines from the file");
}

#[test]
fn issue_10_a_damaged_lines_cache_is_traced_again_rewritten_and_said() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene(dir.path(), "", "spacing_m = 2.0");
    let (clean_err, clean) = run_outputs(&scene);
    let cache = cache_of(dir.path());
    let original = std::fs::read(&cache).unwrap();
    let clean_warnings = run_warnings(dir.path());

    // Another map spacing: another key, and other point counts under this key.
    let other_dir = tempfile::tempdir().unwrap();
    run_outputs(&scene_in(other_dir.path()));
    let other = std::fs::read(cache_of(other_dir.path())).unwrap();
    assert_ne!(other[8..40], original[8..40]);
    let grafted = reseal([&original[..40], &other[40..other.len() - 32], &[0u8; 32][..]].concat());

    let o = &original;
    let layout = sets(o);
    let (first, rays, states) = layout[0];
    let ids = first + 25 + 8 * (rays + 1);
    let entries = u64::from_le_bytes(o[first + 17..first + 25].try_into().unwrap()) as usize;
    let weights = ids + 4 * entries;
    let with = |f: &dyn Fn(&mut Vec<u8>)| {
        let mut b = o.to_vec();
        f(&mut b);
        b
    };
    let resealed = |f: &dyn Fn(&mut Vec<u8>)| reseal(with(f));
    let end = o.len();
    let stale: Vec<(&str, Vec<u8>)> = vec![("saved for another map spacing (another key)", other.clone())];
    let damaged: Vec<(&str, Vec<u8>)> = vec![
        ("a flipped bit", with(&|b| b[end / 2] ^= 0x10)),
        ("a flipped bit in the checksum", with(&|b| b[end - 1] ^= 1)),
        ("cut short", o[..end - 100].to_vec()),
        ("cut inside the header", o[..30].to_vec()),
        ("empty", Vec::new()),
        ("bytes after the checksum", [o.clone(), vec![0u8; 8]].concat()),
        ("another magic", with(&|b| b[7] = b'9')),
        (
            "another format's file",
            [b"SLCACHE5".to_vec(), o[8..].to_vec()].concat(),
        ),
        ("one set fewer, resealed", resealed(&|b| b[40] = 2)),
        ("one set more, resealed", resealed(&|b| b[40] = 4)),
        ("another key's sets under this key", grafted.clone()),
        ("a point state out of range, resealed", resealed(&|b| b[states + 3] = 7)),
        (
            "a weight negative, resealed",
            resealed(&|b| b[weights..weights + 4].copy_from_slice(&(-1.0f32).to_le_bytes())),
        ),
        (
            "a weight NaN, resealed",
            resealed(&|b| b[weights + 4..weights + 8].copy_from_slice(&f32::NAN.to_le_bytes())),
        ),
        (
            "a sample id out of range, resealed",
            resealed(&|b| b[ids..ids + 4].copy_from_slice(&u32::MAX.to_le_bytes())),
        ),
        ("a point count changed, resealed", resealed(&|b| b[first + 9] ^= 1)),
        ("a sample count changed, resealed", resealed(&|b| b[first + 1] ^= 1)),
        ("node data, resealed", resealed(&|b| b[first] = 1)),
        ("a bad location, resealed", resealed(&|b| b[first] = 9)),
        (
            "row offsets not monotone, resealed",
            resealed(&|b| b[first + 25 + 8..first + 25 + 16].copy_from_slice(&u64::MAX.to_le_bytes())),
        ),
        (
            "an entry count that claims 2^60, resealed",
            resealed(&|b| b[first + 17..first + 25].copy_from_slice(&(1u64 << 60).to_le_bytes())),
        ),
        ("zeros", vec![0u8; end]),
    ];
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
        "lines of sight of the maps and routes",
        "lines of sight",
    );
}

/// The scene with the map's points 2.5 m apart instead of 2 m.
fn scene_in(dir: &Path) -> PathBuf {
    scene(dir, "", "spacing_m = 2.5")
}

/// The scene with a contour figure at 150 s (plane y = 15 m), with or without the observers.
fn contour_scene(dir: &Path, output: &str, observers: bool) -> PathBuf {
    let path = room_fire_scene(dir, "out", FRAMES, &format!("animation = \"none\"\n{output}"));
    let mut text = std::fs::read_to_string(&path).unwrap();
    text += "\n[figures]\ncontour_times_s = [150.0]\ncontour_plane = [\"y\", 15.0]\n";
    if observers {
        text += OBSERVERS;
    }
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn issue_10_the_contour_plane_cells_are_kept_with_the_lines_and_checked() {
    for observers in [true, false] {
        let off = tempfile::tempdir().unwrap();
        let (_, reference) = run_outputs(&contour_scene(off.path(), "reuse_table = false", observers));
        assert!(reference.iter().any(|(n, ..)| n == "contour_t0150.png"));
        assert!(!cache_of(off.path()).exists(), "reuse_table = false writes none");

        let dir = tempfile::tempdir().unwrap();
        let scene = contour_scene(dir.path(), "", observers);
        let (clean_err, clean) = run_outputs(&scene);
        assert_eq!(clean, reference, "{clean_err}");
        let cache = cache_of(dir.path());
        let saved = std::fs::read(&cache).unwrap();
        let layout = sets(&saved);
        // The plane is the last set: one row per pixel of the 480 x 160 picture (30 x 10 m).
        assert_eq!(layout.len(), if observers { 4 } else { 1 });
        let (plane, pixels, states) = *layout.last().unwrap();
        assert_eq!(pixels, 480 * 160);
        assert_reruns_reuse(
            dir.path(),
            &scene,
            &cache,
            &saved,
            &reference,
            &run_warnings(off.path()),
        );

        // Proof that a rerun takes the plane from the file: every pixel's cell moved to the
        // first cell (still valid, resealed) changes the contour figure and nothing else.
        let ids = plane + 25 + 8 * (pixels + 1);
        let entries = u64::from_le_bytes(saved[plane + 17..plane + 25].try_into().unwrap()) as usize;
        assert!(entries > pixels / 2, "most pixels are in the gas");
        let mut forged = saved.clone();
        forged[ids..ids + 4 * entries].fill(0);
        std::fs::write(&cache, reseal(forged)).unwrap();
        let (_, changed) = run_outputs(&scene);
        let differ: Vec<&str> = changed
            .iter()
            .zip(&reference)
            .filter(|(a, b)| a != b)
            .map(|(a, _)| a.0.as_str())
            .collect();
        assert_eq!(differ, ["contour_t0150.png"], "the rerun read the plane from the file");

        // Damage only the plane's set can show: each is said, traced again and rewritten.
        let weights = ids + 4 * entries;
        let with = |f: &dyn Fn(&mut Vec<u8>)| {
            let mut b = saved.clone();
            f(&mut b);
            reseal(b)
        };
        let first_open = states + saved[states..states + pixels].iter().position(|&s| s == 2).unwrap();
        let first_empty = states + saved[states..states + pixels].iter().position(|&s| s == 0).unwrap();
        let damaged: Vec<(&str, Vec<u8>)> = vec![
            (
                "a pixel's weight 2, resealed",
                with(&|b| b[weights..weights + 4].copy_from_slice(&2.0f32.to_le_bytes())),
            ),
            (
                "a pixel with a cell marked no data, resealed",
                with(&|b| b[first_open] = 0),
            ),
            (
                "a pixel with no cell marked open, resealed",
                with(&|b| b[first_empty] = 2),
            ),
            ("a pixel marked blocked, resealed", with(&|b| b[first_open] = 1)),
        ];
        let clean_run = CleanRun {
            dir: dir.path(),
            scene: &scene,
            cache: &cache,
            original: &saved,
            err: &clean_err,
            outputs: &clean,
            warnings: &run_warnings(off.path()),
        };
        check_catalogue(&clean_run, Vec::new(), damaged, "contour plane", "lines of sight");
    }
}
