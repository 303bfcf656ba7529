//! Issue 9: the in-memory job API. `cargo run --release --example api` prints one line per
//! frame, writes nothing, and its numbers equal the CLI's `frames.csv` for the same scene; a
//! camera change rebuilds the camera only; `MemorySink` sees what the folder sink writes.
mod common;
use common::*;
use sightline_job::{open, FrameSpec, Job, MemorySink};
use sightline_render::camera::{Aim, Camera, Viewport};
use std::path::PathBuf;

/// The example binary beside this test (`target/<profile>/examples/api`): `cargo test` builds
/// examples; a run of this test alone builds it with the same cargo and profile.
fn example_binary() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().unwrap().parent().unwrap();
    let bin = dir
        .join("examples")
        .join(format!("api{}", std::env::consts::EXE_SUFFIX));
    if !bin.is_file() {
        let mut cargo = std::process::Command::new(env!("CARGO"));
        cargo.args([
            "build",
            "--example",
            "api",
            "--manifest-path",
            concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml"),
        ]);
        if dir.file_name().is_some_and(|n| n == "release") {
            cargo.arg("--release");
        }
        let status = cargo.status().unwrap();
        assert!(status.success(), "building the api example failed");
    }
    bin
}

fn all_files(dir: &std::path::Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(all_files(&p));
        } else {
            out.push(p);
        }
    }
    out
}

#[test]
fn issue_9_api_example_matches_the_cli_and_writes_nothing() {
    let bin = example_binary();
    assert!(bin.is_file(), "{} not built", bin.display());
    let data = room_fire_data();
    let before: Vec<_> = all_files(&data);
    let dir = tempfile::tempdir().unwrap();
    let (cwd, tmp) = (dir.path().join("cwd"), dir.path().join("tmp"));
    std::fs::create_dir_all(&cwd).unwrap();
    std::fs::create_dir_all(&tmp).unwrap();
    let o = std::process::Command::new(&bin)
        .current_dir(&cwd)
        .env("TMPDIR", &tmp)
        .env("HOME", &tmp)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let lines: Vec<String> = String::from_utf8(o.stdout).unwrap().lines().map(String::from).collect();
    assert_eq!(lines.len(), 2, "{lines:?}");
    assert!(
        all_files(&cwd).is_empty() && all_files(&tmp).is_empty(),
        "the example wrote files"
    );
    assert_eq!(all_files(&data), before, "nothing written beside the data");

    // The CLI on the same scene.
    let scene = dir.path().join("scene.toml");
    std::fs::write(
        &scene,
        format!(
            "[data]\npath = {:?}\n[optics]\nmass_extinction_m2_per_g = 10.0\ndensity = \"rho\"\nsoot_mass_fraction = \"Ysoot\"\n\
             [camera]\neye = [0.5, 15.0, 2.0]\ndirection = [1.0, 0.0, 0.0]\nviewport_distance_m = 1.0\n\
             viewport_width_m = 2.4\nviewport_height_m = 1.6\nresolution = [240, 160]\n\
             [frames]\ntimes_s = [120.0, 240.0]\n[output]\ndir = \"out\"\nanimation = \"none\"\nimages = false\n",
            data
        ),
    )
    .unwrap();
    let o = sightline(&["render", "--quiet", scene.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.path().join("out/frames.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2);
    for (line, row) in lines.iter().zip(&rows) {
        let t: f64 = row[1].parse().unwrap();
        assert_eq!(line, &format!("t={t} mean_opacity={} lambda={}", row[2], row[3]));
    }
    // The smoke at 240 s is real smoke, not a blank view.
    let mean: f64 = rows[1][2].parse().unwrap();
    assert!(mean > 0.01, "{csv}");
}

fn camera(eye: [f64; 3], dir: [f64; 3]) -> Camera {
    Camera::new(
        eye,
        Aim::Direction(dir),
        [0.0, 0.0, 1.0],
        Viewport::VerticalFov { degrees: 60.0 },
        [48, 32],
    )
    .unwrap()
}

#[test]
fn issue_9_camera_change_rebuilds_the_camera_table_only_and_results_follow() {
    let mut plan = sightline_job::Plan::new(room_fire_data(), camera([0.5, 15.0, 2.0], [1.0, 0.0, 0.0]));
    plan.frames = FrameSpec::Times {
        times_s: vec![240.0],
        interpolate: false,
    };
    let case = open(&plan.data, None).unwrap();
    let mut job = Job::new(plan.clone(), case, None).unwrap();
    let a = job.frame(0).unwrap();
    let maps_before = job.map_views().len();
    job.set_camera(camera([15.0, 0.5, 2.0], [0.0, 1.0, 0.0])).unwrap();
    let b = job.frame(0).unwrap();
    assert_eq!(job.map_views().len(), maps_before);
    assert_ne!(a.optical_depth, b.optical_depth, "the new camera sees another view");
    // The same as a job built with that camera from the start.
    let mut moved = plan.clone();
    moved.cameras[0].camera = camera([15.0, 0.5, 2.0], [0.0, 1.0, 0.0]);
    let fresh = Job::new(moved, open(&plan.data, None).unwrap(), None).unwrap();
    assert_eq!(fresh.frame(0).unwrap().optical_depth, b.optical_depth);
    // An impossible camera is refused and the job keeps the old one.
    let e = job.set_camera(camera([-5.0, 15.0, 2.0], [1.0, 0.0, 0.0])).unwrap_err();
    assert!(e.to_string().contains("camera.eye"), "{e}");
    assert_eq!(job.frame(0).unwrap().optical_depth, b.optical_depth);
}

#[test]
fn issue_9_memory_sink_holds_what_the_folder_sink_writes() {
    let dir = tempfile::tempdir().unwrap();
    let scene = room_fire_scene(dir.path(), "out", "times_s = [60.0, 240.0]", "animation = \"none\"");
    let plan = sightline::scene::plan_from_file(&scene).unwrap();
    let summary = sightline::render(&plan, true).unwrap();
    let job = Job::new(plan.clone(), open(&plan.data, None).unwrap(), None).unwrap();
    let mut sink = MemorySink::default();
    let reports = job.run(&mut sink, &|_| {}).unwrap();
    assert_eq!(sink.frames.len(), 2);
    assert_eq!(Some(&reports), sink.reports.as_ref());
    let report = &reports[0];
    assert_eq!(report.lambda_max_a, summary.reports[0].lambda_max_a);
    // The stacked array: T×H×W float32 after numpy.save's 128-byte header, frames in run order.
    let npy = std::fs::read(dir.path().join("out/optical_depth.npy")).unwrap();
    let header = String::from_utf8_lossy(&npy[10..128]).to_string();
    assert!(header.contains("'shape': (2, 40, 60)"), "{header}");
    let values: Vec<f32> = npy[128..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect();
    let per_frame = 40 * 60;
    assert_eq!(values.len(), 2 * per_frame);
    for (k, f) in sink.frames.iter().enumerate() {
        assert_eq!(values[k * per_frame..(k + 1) * per_frame], f.optical_depth[..]);
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("out/summary.json")).unwrap()).unwrap();
    assert_eq!(json["frames"], 2);
    assert_eq!(json["lambda_max_A"]["time_s"], report.lambda_max_a.unwrap().time_s);
}

/// A run computes its frames a batch at a time, each table's products for all frames of a
/// batch in one pass; each result must equal the frame computed alone (`Job::frame`), to the
/// bit: the shipped example (camera, targets, signs, the floor map) over 31 frames (three
/// batches and a partial one), at one thread and at the default.
#[test]
fn batched_run_equals_frames_one_at_a_time() {
    let dir = tempfile::tempdir().unwrap();
    let example = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/room_fire");
    let text = std::fs::read_to_string(example.join("scene.toml"))
        .unwrap()
        .replace(
            "path = \"data\"",
            &format!("path = {:?}", example.join("data").display().to_string()),
        )
        .replace("end_s = 300.0", "end_s = 150.0");
    assert!(
        text.contains("[[map]]") && text.contains("end_s = 150.0"),
        "the example changed: {text}"
    );
    let scene = dir.path().join("scene.toml");
    std::fs::write(&scene, text).unwrap();
    let plan = sightline::scene::plan_from_file(&scene).unwrap();
    let job = Job::new(plan.clone(), open(&plan.data, None).unwrap(), None).unwrap();
    assert_eq!(job.frames().len(), 31);
    let alone: Vec<String> = (0..31)
        .map(|k| serde_json::to_string(&job.frame(k).unwrap()).unwrap())
        .collect();
    assert!(
        alone.iter().all(|f| f.contains("\"maps\":[{")),
        "every frame carries the map"
    );
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut sink = MemorySink::default();
        pool.install(|| job.run(&mut sink, &|_| {})).unwrap();
        assert_eq!(sink.frames.len(), 31);
        for (k, f) in sink.frames.iter().enumerate() {
            assert!(
                serde_json::to_string(f).unwrap() == alone[k],
                "frame {k} at {threads} threads differs"
            );
        }
    }
}
