//! Peak memory stays flat over a long synthetic series: frames stream through the ray table
//! and only the frames in flight are held. Measured with the process's peak resident set
//! (VmHWM, Linux); the test prints a reason and returns elsewhere.
use sightline::{render_case, Plan};
use sightline_field::{Domain, Location, MultiMesh, RectGrid, SmokeFrame, SmokeQuantity};
use sightline_input::{Case, FrameReader, InputError, SourceInfo, SourceKind};
use std::path::Path;

/// A rising smoke layer: soot density grows with time in the upper part of the box.
struct Synthetic {
    info: SourceInfo,
    cells: [usize; 3],
}

impl FrameReader for Synthetic {
    fn info(&self) -> &SourceInfo {
        &self.info
    }
    fn read(&self, index: usize) -> Result<SmokeFrame, InputError> {
        let [nx, ny, nz] = self.cells;
        let t = self.info.times[index];
        let mut v = Vec::with_capacity(nx * ny * nz);
        for k in 0..nz {
            let layer = if (k as f64) > nz as f64 * (1.0 - t / 2000.0) {
                1e-4
            } else {
                0.0
            };
            for _ in 0..nx * ny {
                v.push(layer as f32);
            }
        }
        Ok(SmokeFrame::SootDensity(v))
    }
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
    let domain = Domain::Rectilinear(MultiMesh::new(vec![grid], vec![], vec![]).unwrap());
    let info = SourceInfo {
        label: "SOOT DENSITY".into(),
        units: "kg/m3".into(),
        quantity: SmokeQuantity::SootDensity,
        location: Location::Cell,
        kind: SourceKind::FdsSlice3d,
        times: (0..frames).map(|i| i as f64).collect(),
        files: vec![],
    };
    let case = Case {
        domain,
        sources: vec![Box::new(Synthetic { info, cells })],
        warnings: vec![],
        format: "synthetic".into(),
        solid_events: Vec::new(),
    };
    let scene = format!(
        "[data]\npath = \"{}/input/none.smv\"\n[camera]\neye = [1.0, 10.0, 2.0]\nlook_at = [20.0, 10.0, 5.0]\nvertical_fov_deg = 60.0\nresolution = [64, 48]\n[output]\ndir = \"{}/out{frames}\"\narrays = false\nimages = false\nanimation = \"none\"\n",
        dir.display(),
        dir.display()
    );
    let plan = Plan::from_str(&scene, &dir.join("scene.toml")).unwrap();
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
