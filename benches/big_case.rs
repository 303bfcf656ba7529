//! Benchmark (prints figures, asserts nothing): a 4 M-cell FDS case, 2 × 2 meshes of 100³ cells
//! at 0.1 m (20 × 20 × 10 m), written here as FDS writes it (`.smv` plus one 3-D slice file of
//! SOOT DENSITY per mesh, three frames), rendered by the release binary as a user would.
//!
//! Run: `cargo bench --bench big_case` (about 8 minutes on 2 cores; 6 GB of temporary files and
//! up to 8 GB of memory). Prints, for cell-centred data at 960×540 and 1920×1080: the ray table
//! size, the field size, the cold run's peak resident memory against 1.3 × (field + table), and
//! the per-frame time of the rerun (table cached) against the memory-bandwidth bound of the
//! table product (table bytes over the copy bandwidth measured here). Then node-centred data at
//! 1920×1080, whose table would need over 16 GB, under an 8 GB limit (`--memory-limit` and
//! `ulimit -v`), one frame: the run falls back to tracing the frame without a table and says so.
use sightline_testkit::fds_writer::{slice_file, MeshSpec, SmvWriter};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

const CELLS: usize = 100;
const SPACING_M: f64 = 0.1;
const TIMES_S: [f32; 3] = [0.0, 60.0, 120.0];
const ALL_TIMES: &str = "[0.0, 60.0, 120.0]";

/// Soot density (kg/m³) at `p` and time `t`: a hot layer under the ceiling deepening in time
/// and a plume above the fire at the centre; about 2·10⁻⁴ kg/m³ in the layer at 120 s.
fn soot(p: [f64; 3], t: f64) -> f32 {
    let layer_bottom = 10.0 - 4.0 * t / 120.0;
    let layer = 2e-4 * (t / 120.0) / (1.0 + (-(p[2] - layer_bottom) / 0.4).exp());
    let r2 = (p[0] - 10.0).powi(2) + (p[1] - 10.0).powi(2);
    let plume = 5e-4 * (t / 120.0) * (-r2 / 2.0).exp();
    (layer + plume) as f32
}

/// Writes the case into `dir`: cell-centred (`SLCC`) or node-centred (`SLCF`) slices.
fn write_case(dir: &Path, cell: bool) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let mut w = SmvWriter::new("big");
    let n = CELLS as i32;
    for (m, (i0, j0)) in [(0, 0), (1, 0), (0, 1), (1, 1)].into_iter().enumerate() {
        let lo = [i0 as f64 * 10.0, j0 as f64 * 10.0, 0.0];
        let hi = [lo[0] + CELLS as f64 * SPACING_M, lo[1] + CELLS as f64 * SPACING_M, 10.0];
        let mesh = MeshSpec::uniform(&format!("M{m}"), lo, hi, [CELLS; 3]);
        let file = format!("big_{m}.sf");
        let frames: Vec<(f32, Vec<f32>)> = TIMES_S
            .iter()
            .map(|&t| {
                let mut v = Vec::with_capacity((CELLS + 1).pow(3));
                for k in 0..=CELLS {
                    for j in 0..=CELLS {
                        for i in 0..=CELLS {
                            // Cell data: file index 0 is the ghost layer below the region.
                            let at = |a: usize, i: usize| {
                                let x = mesh.nodes[a][i];
                                if cell {
                                    x - 0.5 * SPACING_M
                                } else {
                                    x
                                }
                            };
                            v.push(soot([at(0, i), at(1, j), at(2, k)], f64::from(t)));
                        }
                    }
                }
                (t, v)
            })
            .collect();
        let bytes = slice_file("SOOT DENSITY", "rho_C", "kg/m3", [0, n, 0, n, 0, n], &frames);
        std::fs::write(dir.join(&file), bytes).unwrap();
        w.meshes.push(mesh);
        w.slice_entry(
            cell,
            m + 1,
            [0, n, 0, n, 0, n],
            1,
            &file,
            "SOOT DENSITY",
            "rho_C",
            "kg/m3",
        );
    }
    let smv = dir.join("big.smv");
    std::fs::write(&smv, w.text()).unwrap();
    smv
}

fn scene(dir: &Path, smv: &Path, resolution: [usize; 2], name: &str, times_s: &str) -> PathBuf {
    let text = format!(
        r#"[data]
path = "{smv}"
quantity = "SOOT DENSITY"
[optics]
mass_extinction_m2_per_g = 8.7
[camera]
eye = [0.5, 0.5, 1.8]
look_at = [19.5, 19.5, 3.0]
up = [0.0, 0.0, 1.0]
vertical_fov_deg = 50.0
resolution = [{w}, {h}]
[frames]
times_s = {times_s}
[output]
dir = "out_{name}"
images = false
animation = "none"
"#,
        smv = smv.display(),
        w = resolution[0],
        h = resolution[1],
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

/// What one run printed: its stage times (s), peak memory (MB) and warnings.
struct Run {
    stages: Vec<(String, f64)>,
    peak_mb: f64,
    warnings: Vec<String>,
    wall_s: f64,
}

impl Run {
    fn stage(&self, name: &str) -> f64 {
        self.stages
            .iter()
            .find(|(n, _)| n == name)
            .map_or(f64::NAN, |(_, t)| *t)
    }
}

/// Runs the release binary on `scene`, under `ulimit -v` of `limit_bytes` when given.
fn render(scene: &Path, limit_bytes: Option<u64>) -> Run {
    let bin = env!("CARGO_BIN_EXE_sightline");
    let mut args = format!("'{bin}' render '{}' --timings", scene.display());
    if let Some(l) = limit_bytes {
        args = format!("ulimit -v {} && {args} --memory-limit {l}", l / 1024);
    }
    let start = Instant::now();
    let out = Command::new("sh").arg("-c").arg(&args).output().unwrap();
    let wall_s = start.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    if !out.status.success() {
        panic!("{args} failed ({}):\n{err}", out.status);
    }
    let mut run = Run {
        stages: Vec::new(),
        peak_mb: f64::NAN,
        warnings: Vec::new(),
        wall_s,
    };
    for line in err.lines() {
        if let Some(w) = line.strip_prefix("warning: ") {
            run.warnings.push(w.to_string());
        } else if let Some(mb) = line.strip_prefix("peak memory: ").and_then(|r| r.strip_suffix(" MB")) {
            run.peak_mb = mb.parse().unwrap_or(f64::NAN);
        } else if let Some((name, secs)) = line.split_once(": ") {
            if let Some(Ok(t)) = secs.strip_suffix(" s").map(str::parse) {
                run.stages.push((name.to_string(), t));
            }
        }
    }
    run
}

fn main() {
    // `BIG_CASE_WRITE=<folder>`: only write the cell-centred case and its scenes there, to
    // profile by hand.
    if let Some(dir) = std::env::var_os("BIG_CASE_WRITE") {
        let dir = PathBuf::from(dir);
        let smv = write_case(&dir, true);
        for (res, name) in [([960, 540], "qhd"), ([1920, 1080], "fhd")] {
            println!("{}", scene(&dir, &smv, res, name, ALL_TIMES).display());
        }
        return;
    }
    let root = tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap();
    let bandwidth = sightline_testkit::copy_bandwidth();
    println!(
        "threads: {}; copy bandwidth {:.1} GB/s",
        rayon::current_num_threads(),
        bandwidth / 1e9
    );

    let cells_dir = root.path().join("cells");
    let t = Instant::now();
    let smv = write_case(&cells_dir, true);
    let field_mb = (4 * CELLS.pow(3) * 4) as f64 / 1e6;
    println!(
        "4 M cells (2 × 2 meshes of 100³ at 0.1 m), cell-centred, 3 frames written in {:.1} s; one frame's field {field_mb:.0} MB (f32)",
        t.elapsed().as_secs_f64()
    );
    for (res, name) in [([960, 540], "qhd"), ([1920, 1080], "fhd")] {
        let scene = scene(&cells_dir, &smv, res, name, ALL_TIMES);
        let cold = render(&scene, None);
        let table_mb = std::fs::metadata(cells_dir.join(format!("out_{name}/ray_table.bin")))
            .map_or(f64::NAN, |m| m.len() as f64 / 1e6);
        let warm = render(&scene, None);
        let frames = TIMES_S.len() as f64;
        let per_frame = warm.stage("frames") / frames;
        let bound = table_mb * 1e6 / bandwidth;
        println!(
            "{}×{}: table {table_mb:.0} MB; cold run {:.1} s (table {:.1} s), peak {:.0} MB = {:.2} × (field + table), target ≤ 1.3",
            res[0],
            res[1],
            cold.wall_s,
            cold.stage("ray table"),
            cold.peak_mb,
            cold.peak_mb / (field_mb + table_mb),
        );
        println!(
            "{}×{}: cached rerun {:.1} s, {:.3} s per frame (read + product + outputs) against the table's bandwidth bound {:.3} s = {:.1}×, target ≤ 2; peak {:.0} MB",
            res[0],
            res[1],
            warm.wall_s,
            per_frame,
            bound,
            per_frame / bound,
            warm.peak_mb
        );
        std::fs::remove_dir_all(cells_dir.join(format!("out_{name}"))).ok();
    }
    std::fs::remove_dir_all(&cells_dir).ok();

    let nodes_dir = root.path().join("nodes");
    let smv = write_case(&nodes_dir, false);
    // One frame: traced without a table it takes minutes.
    let scene = scene(&nodes_dir, &smv, [1920, 1080], "nodes", "[120.0]");
    let limit = 8_000_000_000u64;
    let run = render(&scene, Some(limit));
    println!(
        "1920×1080 on node data under an 8 GB limit: completed in {:.1} s, peak {:.0} MB; it said:",
        run.wall_s, run.peak_mb
    );
    for w in run.warnings.iter().filter(|w| w.contains("ray table")) {
        println!("  {w}");
    }
}
