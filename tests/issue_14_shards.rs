//! Issue 14: several cameras per scene, deterministic shards and their merge.
//!
//! The truth for a split run is the unsplit run of the same scene, written by the path every
//! other test checks: the merged folder must equal it byte for byte (every file, in every
//! subfolder), but for `run.json`'s `merged_from`. The splits are chosen so that a frame's
//! cameras fall into different shards and λ's peak lies outside shard 0, so marks computed per
//! shard, a frame read for the wrong camera, or a result lost or repeated would show; the
//! scene's floor map, route and beams make times of loss (computed at the merge) part of it. The truth
//! for a named camera is the same camera alone in a single-`[camera]` scene.
mod common;
use common::{room_fire_data, sightline};
use std::path::{Path, PathBuf};

/// Every file under `dir`, by relative path, with its bytes.
fn tree(dir: &Path) -> Vec<(String, Vec<u8>)> {
    fn walk(dir: &Path, prefix: &str, out: &mut Vec<(String, Vec<u8>)>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let e = e.unwrap();
            let name = format!("{prefix}{}", e.file_name().to_string_lossy());
            if e.file_type().unwrap().is_dir() {
                walk(&e.path(), &format!("{name}/"), out);
            } else {
                out.push((name, std::fs::read(e.path()).unwrap()));
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, "", &mut out);
    out.sort();
    out
}

const CAMERAS: &str = r#"
[[camera]]
name = "door"
eye = [0.5, 15.0, 2.0]
look_at = [30.0, 15.0, 2.0]
resolution = [36, 24]

[[camera]]
name = "side"
eye = [15.0, 0.5, 2.0]
look_at = [15.0, 30.0, 2.0]
vertical_fov_deg = 60.0
resolution = [30, 20]
"#;

const ONE_CAMERA: &str = r#"
[camera]
eye = [0.5, 15.0, 2.0]
look_at = [30.0, 15.0, 2.0]
resolution = [36, 24]
"#;

/// A room-fire scene with `cameras`, a sign, a target, a floor map, contours and a grid figure.
fn scene(dir: &Path, name: &str, cameras: &str, alpha_m2_per_g: f64) -> PathBuf {
    let text = format!(
        r#"[data]
path = "{data}"

[optics]
mass_extinction_m2_per_g = {alpha_m2_per_g}
{cameras}
[frames]
times_s = [100.0, 150.0, 200.0, 250.0, 300.0]

[output]
dir = "{name}"
per_frame_arrays = true

[figures]
grid_times_s = [150.0, 300.0]
contour_times_s = [200.0]

[[sign]]
name = "exit"
centre = [15.0, 0.0, 2.5]
width_m = 1.2
height_m = 0.4
width_direction = [1.0, 0.0, 0.0]

[[target]]
name = "window"
centre = [30.0, 15.0, 6.0]
width_m = 2.0
height_m = 1.0
width_direction = [0.0, 1.0, 0.0]

[[map]]
name = "exit at 1.8 m"
target = "exit"
z_m = 1.8
spacing_m = 3.0

[[route]]
name = "along the room"
waypoints = [[2.0, 15.0], [28.0, 15.0]]
targets = ["window"]
z_m = 1.8
spacing_m = 1.0

[[beam]]
name = "across"
from = [1.0, 15.0, 2.0]
to = [29.0, 15.0, 2.0]

[[beam]]
name = "high"
from = [1.0, 5.0, 6.0]
to = [29.0, 25.0, 6.0]
"#,
        data = room_fire_data().display()
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn ok(args: &[&str]) -> String {
    let o = sightline(args);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "sightline {args:?} failed: {err}");
    err
}

/// The code and message of a command that must fail.
fn fails(args: &[&str]) -> String {
    let o = sightline(args);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(2), "sightline {args:?}: {err}");
    err
}

/// Renders shards `0..n` of `scene`, returning their folders.
fn shards(scene: &Path, n: usize) -> Vec<PathBuf> {
    let s = scene.to_str().unwrap();
    (0..n)
        .map(|i| {
            let err = ok(&["render", s, "--quiet", "--threads", "1", "--shard", &format!("{i}/{n}")]);
            assert!(err.is_empty() || err.contains("warning"), "{err}");
            let stem = scene.file_stem().unwrap().to_string_lossy().to_string();
            scene.with_file_name(format!("{stem}.shard-{i}-of-{n}"))
        })
        .collect()
}

fn merge(out: &Path, dirs: &[PathBuf]) -> std::process::Output {
    let mut args: Vec<String> = vec!["merge".into(), out.display().to_string()];
    args.extend(dirs.iter().map(|d| d.display().to_string()));
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    sightline(&refs)
}

/// `merged` equals `whole` file for file; `run.json` but for `merged_from`, which names `n`
/// shards.
/// The unsplit run's frames and lines caches (`frames_cache.bin`, `lines_cache.bin`) are no
/// results and have no counterpart: shards keep neither decoded frames nor the maps' lines, so
/// a merged folder holds neither (its first rerun writes them).
fn assert_same_run(whole: &Path, merged: &Path, n: usize) {
    let caches = [
        sightline_job::frames_cache::FRAMES_CACHE,
        sightline_job::lines_cache::LINES_CACHE,
    ];
    let (mut a, b) = (tree(whole), tree(merged));
    assert!(
        !b.iter().any(|f| caches.contains(&f.0.as_str())),
        "a merged run holds no frames or lines cache"
    );
    a.retain(|f| !caches.contains(&f.0.as_str()));
    let names = |t: &[(String, Vec<u8>)]| t.iter().map(|f| f.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(&a), names(&b), "the same files");
    for ((name, x), (_, y)) in a.iter().zip(&b) {
        if name == "run.json" {
            let mut x: serde_json::Value = serde_json::from_slice(x).unwrap();
            x["files"]
                .as_array_mut()
                .unwrap()
                .retain(|f| !caches.iter().any(|c| f["path"] == *c));
            let mut y: serde_json::Value = serde_json::from_slice(y).unwrap();
            let from = y.as_object_mut().unwrap().remove("merged_from").expect("merged_from");
            assert_eq!(from.as_array().unwrap().len(), n);
            assert_eq!(x, y, "run.json but merged_from");
        } else {
            assert!(x == y, "{name} differs between the unsplit and the merged run");
        }
    }
}

#[test]
fn issue_14_merged_shards_equal_the_unsplit_run_with_cameras_maps_and_targets() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene(dir.path(), "run", CAMERAS, 10.0);
    let s = scene.to_str().unwrap();
    ok(&["render", s, "--quiet", "--threads", "2"]);
    let whole = dir.path().join("run");
    // The layout: each named camera in cameras/<name>/, the maps and contours at the top.
    for f in [
        "run.json",
        "maps.csv",
        "map_exit_at_1_8_m.npy",
        "map_exit_at_1_8_m_time_of_loss.npy",
        "routes.csv",
        "beams.csv",
        "contour_t0200.png",
        "cameras/door/frames.csv",
        "cameras/door/targets.csv",
        "cameras/door/optical_depth.npy",
        "cameras/door/view_0004.png",
        "cameras/door/grid.png",
        "cameras/door/summary.json",
        "cameras/door/ray_table.bin",
        "cameras/side/animation.png",
        "cameras/side/lambda.png",
        "cameras/side/report.html",
    ] {
        assert!(whole.join(f).is_file(), "{f}");
    }
    assert!(!whole.join("frames.csv").exists());
    // 5 frames × 2 cameras = 10 units: 3/3/4 puts frame 1's cameras into shards 0 and 1 and
    // frame 2 into shard 1 only; 4 shards give 2/3/2/3; 12 shards leave some empty.
    for n in [3, 4, 1, 12] {
        let dirs = shards(&scene, n);
        for d in &dirs {
            assert!(d.join("shard.json").is_file(), "{}", d.display());
            assert!(!d.join("frames.csv").exists(), "a shard writes no outputs of its own");
        }
        let merged = dir.path().join(format!("merged{n}"));
        // Any order of the folders.
        let mut given = dirs.clone();
        given.reverse();
        let o = merge(&merged, &given);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_same_run(&whole, &merged, n);
        for d in dirs {
            std::fs::remove_dir_all(d).unwrap();
        }
    }
    // The marks span all frames: the door camera's λ peak is where frames.csv says.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(whole.join("cameras/door/summary.json")).unwrap()).unwrap();
    let csv = std::fs::read_to_string(whole.join("cameras/door/frames.csv")).unwrap();
    let lambda: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().parse().unwrap())
        .collect();
    let peak = (0..lambda.len())
        .max_by(|&a, &b| lambda[a].total_cmp(&lambda[b]))
        .unwrap();
    assert_eq!(summary["lambda_max_A"]["frame"], peak);
    assert!(peak >= 2, "the peak lies outside shard 0 of 3 (frames 0-1): {lambda:?}");
}

#[test]
fn issue_14_single_camera_shards_keep_the_top_level_layout() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene(dir.path(), "one", ONE_CAMERA, 10.0);
    ok(&["render", scene.to_str().unwrap(), "--quiet"]);
    let whole = dir.path().join("one");
    assert!(whole.join("frames.csv").is_file() && whole.join("summary.json").is_file());
    assert!(!whole.join("cameras").exists());
    let dirs = shards(&scene, 2);
    let merged = dir.path().join("merged");
    assert!(merge(&merged, &dirs).status.success());
    assert_same_run(&whole, &merged, 2);
}

#[test]
fn issue_14_a_named_camera_sees_what_it_sees_alone() {
    let dir = tempfile::tempdir().unwrap();
    let both = scene(dir.path(), "both", CAMERAS, 10.0);
    ok(&["render", both.to_str().unwrap(), "--quiet"]);
    let alone = scene(dir.path(), "alone", ONE_CAMERA, 10.0);
    ok(&["render", alone.to_str().unwrap(), "--quiet"]);
    let (b, a) = (dir.path().join("both/cameras/door"), dir.path().join("alone"));
    for f in [
        "optical_depth.npy",
        "opacity.npy",
        "frames.csv",
        "targets.csv",
        "visibility.csv",
        "clear.png",
        "view_0003.png",
        "lambda.svg",
    ] {
        assert!(
            std::fs::read(b.join(f)).unwrap() == std::fs::read(a.join(f)).unwrap(),
            "{f}"
        );
    }
    // The summaries but for the scene file's name.
    let summary = |p: &Path| {
        let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
        v.as_object_mut().unwrap().remove("scene");
        v
    };
    assert_eq!(summary(&b.join("summary.json")), summary(&a.join("summary.json")));
    // The maps do not depend on the cameras.
    for f in ["maps.csv", "map_exit_at_1_8_m.npy"] {
        assert!(std::fs::read(dir.path().join("both").join(f)).unwrap() == std::fs::read(a.join(f)).unwrap());
    }
}

#[test]
fn issue_14_merge_refuses_missing_repeated_mixed_and_damaged_shards() {
    let dir = tempfile::tempdir().unwrap();
    let scene_a = scene(dir.path(), "a", CAMERAS, 10.0);
    let a3 = shards(&scene_a, 3);
    // A shard rendered again replaces its folder; a folder with foreign files is refused.
    let again = shards(&scene_a, 3);
    assert_eq!(again, a3);
    std::fs::write(a3[2].join("notes.txt"), "mine").unwrap();
    let e = fails(&["render", scene_a.to_str().unwrap(), "--shard", "2/3"]);
    assert!(e.contains("notes.txt") && e.contains("--force"), "{e}");
    std::fs::remove_file(a3[2].join("notes.txt")).unwrap();
    let out = dir.path().join("out");
    let args = |dirs: &[&PathBuf]| {
        let mut v = vec!["merge".to_string(), out.display().to_string()];
        v.extend(dirs.iter().map(|d| d.display().to_string()));
        v
    };
    let run = |dirs: &[&PathBuf]| {
        let v = args(dirs);
        let refs: Vec<&str> = v.iter().map(String::as_str).collect();
        let e = fails(&refs);
        assert!(!out.exists(), "nothing is written on error");
        e
    };
    let e = run(&[&a3[0], &a3[2]]);
    assert!(e.contains("shard(s) 1/3 missing"), "{e}");
    let e = run(&[&a3[0], &a3[1], &a3[1], &a3[2]]);
    assert!(e.contains("shard 1/3 is given twice"), "{e}");
    // Another scene (other optics): the scene's hash differs.
    let scene_b = scene(dir.path(), "b", CAMERAS, 8.7);
    let b3 = shards(&scene_b, 3);
    let e = run(&[&a3[0], &b3[1], &a3[2]]);
    assert!(e.contains("not shards of one run") && e.contains("scene files"), "{e}");
    // Another split of the same scene.
    let a2 = shards(&scene_a, 2);
    let e = run(&[&a3[0], &a2[1]]);
    assert!(e.contains("numbers of shards"), "{e}");
    // Not a shard folder at all.
    let e = run(&[&dir.path().to_path_buf()]);
    assert!(e.contains("shard.json"), "{e}");
    // A damaged record.
    let frames = a3[1].join("frames.bin");
    let mut bytes = std::fs::read(&frames).unwrap();
    let k = bytes.len() / 2;
    bytes[k] ^= 0x40;
    std::fs::write(&frames, bytes).unwrap();
    let e = run(&[&a3[0], &a3[1], &a3[2]]);
    assert!(e.contains("frames.bin") && e.contains("render the shard again"), "{e}");
    // The scene changed since the shards were rendered.
    let b2 = shards(&scene_b, 2);
    let text = std::fs::read_to_string(&scene_b).unwrap().replace("8.7", "9.0");
    std::fs::write(&scene_b, text).unwrap();
    let e = run(&[&b2[0], &b2[1]]);
    assert!(e.contains("changed since the shards were rendered"), "{e}");
    // A bad --shard.
    let e = fails(&["render", scene_a.to_str().unwrap(), "--shard", "3/3"]);
    assert!(e.contains("numbered 0 to 2"), "{e}");
}

#[test]
fn issue_14_scene_cameras_need_distinct_names() {
    let dir = tempfile::tempdir().unwrap();
    let unnamed = CAMERAS.replacen("name = \"door\"\n", "", 1);
    let e = fails(&["render", scene(dir.path(), "x", &unnamed, 10.0).to_str().unwrap()]);
    assert!(e.contains("camera[0]") && e.contains("name"), "{e}");
    let twice = CAMERAS.replace("\"side\"", "\"door\"");
    let e = fails(&["render", scene(dir.path(), "y", &twice, 10.0).to_str().unwrap()]);
    assert!(e.contains("two cameras with the same name"), "{e}");
    let bad = CAMERAS.replace("\"side\"", "\"../up\"");
    let e = fails(&["render", scene(dir.path(), "z", &bad, 10.0).to_str().unwrap()]);
    assert!(e.contains("camera[1] (../up).name"), "{e}");
    let wrong = CAMERAS.replace("eye = [15.0, 0.5, 2.0]", "eye = [15.0, -5.0, 2.0]");
    let e = fails(&["render", scene(dir.path(), "w", &wrong, 10.0).to_str().unwrap()]);
    assert!(e.contains("camera[1] (side).eye"), "{e}");
}

#[test]
fn issue_14_a_frame_is_read_once_for_all_cameras_and_parts_hold_each_unit_once() {
    use sightline_field::{SmokeFrame, SmokeQuantity};
    use sightline_job::{Job, MemorySink, NamedCamera, Plan};
    use sightline_render::camera::{Aim, Camera, Viewport};
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Arc;
    let domain = common::box_domain(common::MeshKind::Rect, [0.0; 3], [10.0, 4.0, 3.0], [10, 4, 3], &[]);
    let cells = domain.cell_count();
    let reads = Arc::new(AtomicUsize::new(0));
    let counter = reads.clone();
    let case = || {
        let counter = counter.clone();
        common::synthetic_case_in(
            domain.clone(),
            sightline_field::Location::Cell,
            SmokeQuantity::Extinction,
            vec![0.0, 1.0, 2.0, 3.0],
            vec![],
            move |i| {
                counter.fetch_add(1, Ordering::SeqCst);
                SmokeFrame::Extinction(vec![0.1 * (i + 1) as f32; cells])
            },
        )
    };
    let cam = |eye: [f64; 3], dir: [f64; 3]| {
        let vp = Viewport::VerticalFov { degrees: 50.0 };
        Camera::new(eye, Aim::Direction(dir), [0.0, 0.0, 1.0], vp, [8, 6]).unwrap()
    };
    let mut plan = Plan::new("in memory", cam([0.5, 2.0, 1.5], [1.0, 0.0, 0.0]));
    plan.cameras = ["a", "b", "c"]
        .iter()
        .zip([[1.0, 0.0, 0.0], [1.0, 0.2, 0.0], [1.0, -0.2, 0.1]])
        .map(|(n, d)| NamedCamera {
            name: Some(n.to_string()),
            camera: cam([0.5, 2.0, 1.5], d),
        })
        .collect();
    let job = Job::new(plan.clone(), case(), None).unwrap();
    assert_eq!(job.unit_count(), 12);
    let mut whole = MemorySink::default();
    job.run(&mut whole, &|_| {}).unwrap();
    assert_eq!(reads.load(Ordering::SeqCst), 4, "one read per frame for three cameras");
    let order: Vec<(usize, usize)> = whole.frames.iter().map(|f| (f.ordinal, f.camera)).collect();
    let expected: Vec<(usize, usize)> = (0..4).flat_map(|k| (0..3).map(move |c| (k, c))).collect();
    assert_eq!(order, expected, "frame-major, then camera");
    // τ per camera: uniform α over the whole line of sight, α × hit distance.
    for f in &whole.frames {
        let view = job.camera_view_of(f.camera).unwrap();
        let alpha = 0.1 * (f.ordinal + 1) as f64;
        for (tau, hit) in f.optical_depth.iter().zip(&view.hits) {
            assert!((f64::from(*tau) - alpha * hit.t).abs() < 1e-5 * (1.0 + alpha * hit.t));
        }
    }
    // Parts 0..5 and 5..12: frame 1 is split (cameras 0-1 | 2), read by both parts.
    reads.store(0, Ordering::SeqCst);
    let mut parts = Vec::new();
    for range in [0..5, 5..12] {
        let mut sink = MemorySink::default();
        job.run_part(&mut sink, &|_| {}, range).unwrap();
        parts.extend(sink.frames);
    }
    assert_eq!(reads.load(Ordering::SeqCst), 5);
    assert_eq!(parts.len(), 12);
    for (a, b) in parts.iter().zip(&whole.frames) {
        assert_eq!((a.ordinal, a.camera), (b.ordinal, b.camera));
        assert_eq!(a.optical_depth, b.optical_depth);
        assert_eq!(a.maps.len(), b.maps.len());
    }
    assert!(job.run_part(&mut MemorySink::default(), &|_| {}, 5..13).is_err());
}
