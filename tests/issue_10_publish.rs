//! Issue 10: one run, one folder. A rerun with fewer frames leaves no stale file; a planted
//! staging folder is never published; SIGINT, SIGTERM and SIGKILL at any point leave either the
//! old run or the new one, whole (every file listed in `run.json` with its SHA-256, nothing else).
mod common;
use common::*;
use sha2::{Digest, Sha256};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The run folder is one whole run: exactly the files its `run.json` lists, each with its hash.
/// Returns the frames it holds.
fn whole_run(out: &Path) -> usize {
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).expect("run.json")).unwrap();
    let listed: Vec<&serde_json::Value> = manifest["files"].as_array().unwrap().iter().collect();
    let mut names: Vec<String> = std::fs::read_dir(out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|n| n != "run.json")
        .collect();
    names.sort();
    let listed_names: Vec<&str> = listed.iter().map(|f| f["path"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        listed_names,
        "{}: files other than those run.json lists",
        out.display()
    );
    for f in listed {
        let name = f["path"].as_str().unwrap();
        let bytes = std::fs::read(out.join(name)).unwrap();
        assert_eq!(bytes.len() as u64, f["bytes"].as_u64().unwrap(), "{name}");
        if let Some(sha) = f["sha256"].as_str() {
            let got: String = Sha256::digest(&bytes).iter().map(|b| format!("{b:02x}")).collect();
            assert_eq!(got, sha, "{name}: contents differ from run.json");
        }
    }
    manifest["settings"]["frames"].as_u64().unwrap() as usize
}

fn no_staging_left(dir: &Path) {
    for e in std::fs::read_dir(dir).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().to_string();
        if name.contains("sightline-staging") {
            let inside: Vec<String> = std::fs::read_dir(dir.join(&name))
                .map(|r| {
                    r.map(|e| e.unwrap().file_name().to_string_lossy().to_string())
                        .take(5)
                        .collect()
                })
                .unwrap_or_default();
            panic!("staging folder left: {name}, holding {inside:?}");
        }
    }
}

#[test]
fn issue_10_a_rerun_with_fewer_frames_leaves_no_stale_file() {
    let dir = tempfile::tempdir().unwrap();
    let scene = room_fire_scene(
        dir.path(),
        "out",
        "times_s = [60.0, 120.0, 180.0]",
        "animation = \"none\"\nper_frame_arrays = true",
    );
    assert!(sightline(&["render", "-q", scene.to_str().unwrap()]).status.success());
    let out = dir.path().join("out");
    assert!(out.join("view_0002.png").is_file() && out.join("optical_depth_0002.npy").is_file());
    let fewer = std::fs::read_to_string(&scene)
        .unwrap()
        .replace("times_s = [60.0, 120.0, 180.0]", "times_s = [60.0]");
    std::fs::write(&scene, fewer).unwrap();
    assert!(sightline(&["render", "-q", scene.to_str().unwrap()]).status.success());
    assert_eq!(whole_run(&out), 1);
    for stale in [
        "view_0001.png",
        "view_0002.png",
        "optical_depth_0001.npy",
        "opacity_0002.png",
    ] {
        assert!(!out.join(stale).exists(), "{stale} of the earlier run is still there");
    }
    no_staging_left(dir.path());
}

#[test]
fn issue_10_a_planted_staging_folder_is_not_published_and_only_marked_dead_ones_go() {
    let dir = tempfile::tempdir().unwrap();
    let scene = room_fire_scene(dir.path(), "out", "times_s = [60.0]", "animation = \"none\"");
    // A marked staging folder of a process that is gone; one of a live run (this test, which
    // holds its marker locked as a run does); one whose process id now names another live
    // process (init) but whose marker nobody holds, as after a SIGKILL and the id's reuse; and
    // an unmarked folder that only looks like one; and unmarked folders of gone processes that
    // hold a whole run by its run.json, as a run killed while publishing leaves (its marker is
    // removed before the sync and the swap), or nothing.
    let dead = dir.path().join(".out.sightline-staging-999999999-abc");
    let live = dir
        .path()
        .join(format!(".out.sightline-staging-{}-xyz", std::process::id()));
    let reused = dir.path().join(".out.sightline-staging-1-ghi");
    let unmarked = dir.path().join(".out.sightline-staging-999999998-def");
    for d in [&dead, &live, &reused, &unmarked] {
        std::fs::create_dir_all(d).unwrap();
        std::fs::write(d.join("junk.txt"), "not a run").unwrap();
        std::fs::write(d.join("frames.csv"), "frame,time_s\n9,9\n").unwrap();
    }
    for d in [&dead, &live, &reused] {
        std::fs::write(d.join(".sightline-staging"), "sightline staging\n").unwrap();
    }
    let first = dir.path().join("first");
    std::fs::create_dir_all(&first).unwrap();
    let o = sightline(&[
        "render",
        "-q",
        room_fire_scene(&first, "out", "times_s = [60.0]", "animation = \"none\"")
            .to_str()
            .unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let killed_publishing = dir.path().join(".out.sightline-staging-999999997-jkl");
    let killed_at_start = dir.path().join(".out.sightline-staging-999999996-mno");
    let run_alive = dir.path().join(".out.sightline-staging-1-pqr");
    for d in [&killed_publishing, &run_alive] {
        std::fs::create_dir_all(d).unwrap();
        for e in std::fs::read_dir(first.join("out")).unwrap() {
            let e = e.unwrap();
            std::fs::copy(e.path(), d.join(e.file_name())).unwrap();
        }
        assert_eq!(whole_run(d), 1);
    }
    std::fs::create_dir_all(&killed_at_start).unwrap();
    let held = std::fs::File::open(live.join(".sightline-staging")).unwrap();
    held.lock().unwrap();
    let o = sightline(&["render", "-q", scene.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.path().join("out");
    assert_eq!(whole_run(&out), 1);
    assert!(!out.join("junk.txt").exists());
    assert!(!dead.exists(), "a dead run's marked staging folder is removed");
    assert!(
        !reused.exists(),
        "a marked staging folder nobody holds is removed, though its process id is in use"
    );
    assert!(
        live.exists() && unmarked.exists(),
        "a live run's and an unmarked folder are left alone"
    );
    assert!(
        !killed_publishing.exists() && !killed_at_start.exists(),
        "unmarked staging folders of gone processes holding a whole run, or nothing, are removed"
    );
    assert!(run_alive.exists(), "one whose process id names a live process is left");
    drop(held);
}

#[test]
fn issue_10_a_folder_with_foreign_files_is_refused_unless_forced() {
    let dir = tempfile::tempdir().unwrap();
    let scene = room_fire_scene(dir.path(), "out", "times_s = [60.0]", "animation = \"none\"");
    let out = dir.path().join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("my_notes.txt"), "keep me").unwrap();
    let o = sightline(&["render", "-q", scene.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("did not write (my_notes.txt)") && err.contains("--force"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(out.join("my_notes.txt")).unwrap(), "keep me");
    no_staging_left(dir.path());
    let o = sightline(&["render", "-q", "--force", scene.to_str().unwrap()]);
    assert!(o.status.success());
    assert_eq!(whole_run(&out), 1);
}

/// Starts a render of `frames` frames into `out` and kills it with `signal` after `delay`.
fn render_killed(scene: &Path, signal: &str, delay: Duration) -> (Option<i32>, String, bool, u32) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_sightline"))
        .args(["render", "-q", scene.to_str().unwrap()])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let mut finished = false;
    while start.elapsed() < delay {
        if child.try_wait().unwrap().is_some() {
            finished = true;
            break;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    if !finished {
        let _ = Command::new("kill").args([signal, &child.id().to_string()]).status();
    }
    let pid = child.id();
    let o = child.wait_with_output().unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).to_string(),
        finished,
        pid,
    )
}

#[test]
fn issue_10_signals_at_any_point_leave_the_old_run_or_the_new_one_whole() {
    let dir = tempfile::tempdir().unwrap();
    let scene = room_fire_scene(
        dir.path(),
        "out",
        "start_s = 0.0\nend_s = 300.0",
        "animation = \"apng\"",
    );
    let out = dir.path().join("out");
    // How long a whole run takes here, to spread the kills over it.
    let t0 = Instant::now();
    assert!(sightline(&["render", "-q", scene.to_str().unwrap()]).status.success());
    let full = t0.elapsed();
    assert_eq!(whole_run(&out), 61);
    let (mut old, mut new, mut interrupted) = (0, 0, 0);
    for (k, signal) in ["-KILL", "-INT", "-TERM"].iter().cycle().take(18).enumerate() {
        // Alternate between 61 and 31 frames so the two runs can be told apart.
        let frames = if k % 2 == 0 {
            "start_s = 0.0\nend_s = 150.0"
        } else {
            "start_s = 0.0\nend_s = 300.0"
        };
        let text = std::fs::read_to_string(&scene).unwrap();
        let text = text
            .replace("start_s = 0.0\nend_s = 150.0", frames)
            .replace("start_s = 0.0\nend_s = 300.0", frames);
        std::fs::write(&scene, text).unwrap();
        let before = whole_run(&out);
        let delay = full.mul_f64((k as f64 + 0.5) / 14.0);
        let (code, err, finished, pid) = render_killed(&scene, signal, delay);
        let after = whole_run(&out);
        let wanted = if k % 2 == 0 { 31 } else { 61 };
        assert!(
            after == before || after == wanted,
            "{signal} after {delay:?}: {after} frames"
        );
        if after == wanted && after != before {
            new += 1;
        } else {
            old += 1;
        }
        if !finished && *signal != "-KILL" && code != Some(0) {
            interrupted += 1;
            let expect = if *signal == "-INT" { 130 } else { 143 };
            assert_eq!(code, Some(expect), "{signal}: {err}");
            assert!(err.contains("keeps its previous run"), "{signal}: {err}");
            // Its own staging folder is gone (one a SIGKILL left goes with the next run that
            // gets as far as staging).
            let own = format!(".out.sightline-staging-{pid}-");
            for e in std::fs::read_dir(dir.path()).unwrap() {
                let name = e.unwrap().file_name().to_string_lossy().to_string();
                assert!(!name.starts_with(&own), "{signal}: its staging folder {name} is left");
            }
        }
    }
    assert!(
        old > 0 && new > 0,
        "kills landed before and after publishing: {old} old, {new} new"
    );
    assert!(interrupted > 0, "some SIGINT/SIGTERM interrupted a run");
    // A last whole run clears what the SIGKILLs left.
    assert!(sightline(&["render", "-q", scene.to_str().unwrap()]).status.success());
    no_staging_left(dir.path());
}
