//! Benchmark (prints figures, asserts nothing): a split run against an unsplit one, with the
//! `sightline` command on the shipped room fire (1 m OpenFOAM case, 61 frames, the example's
//! 240×160 camera plus a second camera, a floor map, contours). Prints the wall time of one
//! process with 2 threads, of 2 shards run at once with 1 thread each (what 2 tasks of a job
//! array on 2 cores do), the speed-up, and the cost of merging the shards.
//!
//! Run: `cargo bench --bench shards`. On a machine shared with other work the figures move; the
//! best of `REPEATS` runs is printed.
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

const REPEATS: usize = 2;

fn sightline(args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_sightline"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "sightline {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn scene(dir: &Path) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut text = std::fs::read_to_string(root.join("examples/room_fire/scene.toml")).unwrap();
    let data = root.join("examples/room_fire/data");
    text = text.replace("path = \"data\"", &format!("path = \"{}\"", data.display()));
    text = text.replace("dir = \"../../out/room_fire\"", "dir = \"run\"");
    text = text.replace("gallery_dir = \"../../docs/gallery\"", "");
    text = text.replace("[camera]\n", "[[camera]]\nname = \"door\"\n");
    text.push_str(
        "\n[[camera]]\nname = \"side\"\neye = [15.0, 0.5, 2.0]\nlook_at = [15.0, 30.0, 2.0]\nresolution = [240, 160]\n\
         \n[[map]]\nname = \"exit\"\ntarget = \"exit sign\"\nz_m = 1.8\nspacing_m = 1.0\n",
    );
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn best(mut f: impl FnMut()) -> f64 {
    (0..REPEATS)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene(dir.path());
    let s = scene.to_str().unwrap();
    let run = dir.path().join("run");
    let whole = dir.path().join("whole");
    let one = best(|| {
        let _ = std::fs::remove_dir_all(&run);
        sightline(&["render", s, "--quiet", "--force", "--threads", "2"]);
    });
    std::fs::rename(&run, &whole).unwrap();
    let shards: Vec<String> = (0..2)
        .map(|i| dir.path().join(format!("run.shard-{i}-of-2")).display().to_string())
        .collect();
    let two = best(|| {
        let children: Vec<_> = (0..2)
            .map(|i| {
                Command::new(env!("CARGO_BIN_EXE_sightline"))
                    .args([
                        "render",
                        s,
                        "--quiet",
                        "--force",
                        "--threads",
                        "1",
                        "--shard",
                        &format!("{i}/2"),
                    ])
                    .spawn()
                    .unwrap()
            })
            .collect();
        for mut c in children {
            assert!(c.wait().unwrap().success());
        }
    });
    let merge = best(|| {
        let _ = std::fs::remove_dir_all(&run);
        sightline(&["merge", run.to_str().unwrap(), &shards[0], &shards[1], "--threads", "2"]);
    });
    let bytes: u64 = shards
        .iter()
        .flat_map(|d| std::fs::read_dir(d).unwrap())
        .map(|e| e.unwrap().metadata().unwrap().len())
        .sum();
    let equal = Command::new("diff")
        .args(["-r", "-q", "-x", "run.json"])
        .arg(&whole)
        .arg(&run)
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    println!("room fire, 61 frames, 2 cameras 240x160, 1 map (best of {REPEATS}):");
    println!("  one process, 2 threads:        {one:7.2} s");
    println!(
        "  2 shards at once, 1 thread:    {two:7.2} s   speed-up {:.2}x",
        one / two
    );
    println!(
        "  merge (2 threads):             {merge:7.2} s   {:.0}% of the unsplit run; shards hold {:.1} MB",
        100.0 * merge / one,
        bytes as f64 / 1e6
    );
    println!(
        "  merged == unsplit (diff -r, run.json aside): {}",
        if equal { "yes" } else { "NO" }
    );
}
