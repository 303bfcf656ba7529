//! Peak memory stays flat over a long synthetic series: frames stream through the ray table
//! and only the frames in flight are held. Measured with the process's peak resident set
//! (VmHWM, Linux); the test prints a reason and returns elsewhere.
mod common;
use sightline::render_case;
use sightline_field::{MultiMesh, RectGrid, SmokeFrame, SmokeQuantity};
use std::path::Path;

/// A rising smoke layer: soot density 1e-4 kg/m³ in the upper part of the box, thicker with time.
fn layer(cells: [usize; 3], t: f64) -> SmokeFrame {
    let [nx, ny, nz] = cells;
    let mut v = Vec::with_capacity(nx * ny * nz);
    for k in 0..nz {
        let value = if (k as f64) > nz as f64 * (1.0 - t / 2000.0) {
            1e-4
        } else {
            0.0
        };
        v.extend(std::iter::repeat_n(value as f32, nx * ny));
    }
    SmokeFrame::SootDensity(v)
}

fn peak_rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn run(dir: &Path, frames: usize) {
    // 100 × 100 × 50 cells: a frame is 2 MB of f32, so keeping 1000 of them would need 2 GB.
    let cells = [100, 100, 50];
    let grid = RectGrid::uniform("box", [0.0; 3], [20.0, 20.0, 10.0], cells).unwrap();
    let case = common::synthetic_case(
        MultiMesh::new(vec![grid], vec![], vec![]).unwrap(),
        SmokeQuantity::SootDensity,
        (0..frames).map(|i| i as f64).collect(),
        vec![],
        move |i| layer(cells, i as f64),
    );
    let scene = format!(
        "[data]\npath = \"{}/input/none.smv\"\n[camera]\neye = [1.0, 10.0, 2.0]\nlook_at = [20.0, 10.0, 5.0]\nvertical_fov_deg = 60.0\nresolution = [64, 48]\n[output]\ndir = \"{}/out{frames}\"\narrays = false\nimages = false\nanimation = \"none\"\n",
        dir.display(),
        dir.display()
    );
    let plan = sightline::scene::plan_from_str(&scene, &dir.join("scene.toml")).unwrap();
    let summary = render_case(&plan, case, true).unwrap();
    assert_eq!(summary.frames, frames);
    let csv = std::fs::read_to_string(dir.join(format!("out{frames}/frames.csv"))).unwrap();
    assert_eq!(csv.lines().count(), frames + 1);
}

#[test]
fn peak_memory_is_flat_over_a_thousand_frames() {
    let Some(_) = peak_rss_kib() else {
        println!("skipped: no /proc/self/status (peak RSS unavailable on this system)");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    run(dir.path(), 50);
    let after_short = peak_rss_kib().unwrap();
    run(dir.path(), 1000);
    let after_long = peak_rss_kib().unwrap();
    let growth_mib = (after_long.saturating_sub(after_short)) as f64 / 1024.0;
    println!(
        "peak RSS after 50 frames: {} MiB, after 1000 more: {} MiB (+{growth_mib:.1} MiB)",
        after_short / 1024,
        after_long / 1024
    );
    // 950 more frames of 2 MB each would add 1.9 GB if they were kept.
    assert!(
        growth_mib < 64.0,
        "peak memory grew by {growth_mib:.1} MiB over 950 more frames"
    );
}
