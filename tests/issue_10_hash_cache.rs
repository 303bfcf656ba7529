//! Issue 10: the input hashes of `run.json` are saved with each file's size and modification
//! time (`input_hashes.json`) and taken from there on a rerun while both are unchanged; a file
//! touched since is hashed again, and a file modified less than two seconds before its hashing
//! is not saved (its stamp could hide a change made within the clock's resolution).
mod common;
use common::*;
use std::path::Path;
use std::time::{Duration, SystemTime};

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), &target).unwrap();
        }
    }
}

fn set_modified(path: &Path, when: SystemTime) {
    std::fs::File::options()
        .write(true)
        .open(path)
        .unwrap()
        .set_modified(when)
        .unwrap();
}

fn age_all(dir: &Path, when: SystemTime) {
    for e in std::fs::read_dir(dir).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_dir() {
            age_all(&e.path(), when);
        } else {
            set_modified(&e.path(), when);
        }
    }
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A list of file entries as (path, bytes, sha256).
fn entries(list: &serde_json::Value) -> Vec<(String, u64, String)> {
    list.as_array()
        .unwrap()
        .iter()
        .map(|e| {
            (
                e["path"].as_str().unwrap().to_string(),
                e["bytes"].as_u64().unwrap(),
                e["sha256"].as_str().unwrap().to_string(),
            )
        })
        .collect()
}

/// The run's inputs, as `run.json` lists them.
fn inputs(out: &Path) -> Vec<(String, u64, String)> {
    entries(&json(&out.join("run.json"))["inputs"])
}

/// The hashes saved for the next run.
fn cached(out: &Path) -> Vec<(String, u64, String)> {
    entries(&json(&out.join("input_hashes.json"))["entries"])
}

fn render(scene: &Path) {
    let out = sightline(&["render", scene.to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn issue_10_unchanged_inputs_are_not_hashed_again() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    copy_dir(&room_fire_data(), &data);
    let an_hour_ago = SystemTime::now() - Duration::from_secs(3600);
    age_all(&data, an_hour_ago);
    let scene = room_fire_scene(dir.path(), "out", "times_s = [60.0, 120.0]", "animation = \"none\"");
    let text = std::fs::read_to_string(&scene)
        .unwrap()
        .replace(&room_fire_data().display().to_string(), "data");
    std::fs::write(&scene, text).unwrap();
    let out = dir.path().join("out");

    // First run: every input hashed, and every one saved (all settled an hour ago).
    render(&scene);
    let truth = inputs(&out);
    assert!(truth.iter().any(|(p, ..)| p == "data/60/rho.gz"), "{truth:?}");
    assert_eq!(cached(&out), truth);

    // The saved hashes are what a rerun uses: one planted there shows up in run.json.
    let planted = "0".repeat(64);
    let path = out.join("input_hashes.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let real = &truth.iter().find(|(p, ..)| p == "data/60/rho.gz").unwrap().2;
    std::fs::write(&path, text.replace(real.as_str(), &planted)).unwrap();
    render(&scene);
    let rerun = inputs(&out);
    let rho = |v: &[(String, u64, String)]| v.iter().find(|(p, ..)| p == "data/60/rho.gz").unwrap().2.clone();
    assert_eq!(rho(&rerun), planted);

    // Touched (even to another old time): hashed again, and the true hash is saved.
    set_modified(&data.join("60/rho.gz"), an_hour_ago + Duration::from_secs(60));
    render(&scene);
    assert_eq!(inputs(&out), truth);
    assert_eq!(cached(&out), truth);

    // Modified just now: hashed, listed with its true hash, but not saved.
    set_modified(&data.join("60/rho.gz"), SystemTime::now());
    render(&scene);
    assert_eq!(inputs(&out), truth);
    let saved = cached(&out);
    assert_eq!(saved.len(), truth.len() - 1);
    assert!(saved.iter().all(|(p, ..)| p != "data/60/rho.gz"));

    // A damaged cache is only a missed shortcut.
    std::fs::write(&path, b"{ not json").unwrap();
    render(&scene);
    assert_eq!(inputs(&out), truth);
}
