//! Benchmark (prints figures, asserts nothing): the paper's room fire on the 0.5 m reference
//! data (61 frames, 240×160 rays), read from `../shared/data/room_fire/openfoam_0.5m` beside the
//! repository; skipped with a reason when that folder is absent.
//!
//! Run: `cargo bench --bench room_fire`. Prints the whole render's wall time by stage, with the
//! ray table built and reused, with and without per-frame images, and the per-frame table
//! product against the memory-bandwidth bound of the bytes it streams (measured with a copy).
use sightline_job::{open, select_source, Plan};

use sightline_render::table::RayTable;
use sightline_render::traverse::Tracer;
use std::path::Path;
use std::time::Instant;

fn scene(data: &Path, out: &Path, per_frame_outputs: bool) -> Plan {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut text = std::fs::read_to_string(root.join("examples/room_fire/scene.toml")).unwrap();
    text = text.replace("path = \"data\"", &format!("path = \"{}\"", data.display()));
    text = text.replace("dir = \"../../out/room_fire\"", &format!("dir = \"{}\"", out.display()));
    text = text.replace("gallery_dir = \"../../docs/gallery\"", "");
    if !per_frame_outputs {
        text = text.replace(
            "obscured_threshold = 0.5",
            "obscured_threshold = 0.5\narrays = false\nimages = false\nanimation = \"none\"",
        );
        text = text
            .replace("grid_times_s", "# grid_times_s")
            .replace("contour_times_s", "# contour_times_s");
    }
    sightline::scene::plan_from_str(&text, &root.join("examples/room_fire/scene.toml")).unwrap()
}

fn report(label: &str, plan: &Plan) {
    let start = Instant::now();
    let s = sightline::render(plan, true).unwrap();
    let total = start.elapsed().as_secs_f64();
    let mut last = 0.0;
    let stages: Vec<String> = s
        .stages
        .iter()
        .map(|(n, t)| {
            let d = t - last;
            last = *t;
            format!("{n} {d:.3}")
        })
        .collect();
    println!(
        "{label}: {total:.3} s wall for {} frames ({})",
        s.frames,
        stages.join(", ")
    );
}

fn main() {
    // The 0.5 m reference data lives beside the repository; skipped (fails under CI=true) when absent.
    let Some(data) = sightline_testkit::shared_data("room_fire/openfoam_0.5m") else {
        return;
    };
    let out = tempfile::tempdir().unwrap();
    println!("threads: {}", rayon::current_num_threads());
    let full = scene(&data, &out.path().join("full"), true);
    report("full outputs, table built ", &full);
    report("full outputs, table reused", &full);
    let lean = scene(&data, &out.path().join("lean"), false);
    report("numbers only, table built ", &lean);
    report("numbers only, table reused", &lean);

    // Per-frame table product against the bandwidth bound.
    let case = open(&lean.data, None).unwrap();
    let reader = select_source(&lean.data, None, &case).unwrap();
    let tracer = Tracer::new(&case.domain, lean.method).unwrap();
    let (table, _) = RayTable::build(&tracer, &lean.cameras[0].camera, reader.info().location).unwrap();
    let alpha = lean.optics.alpha(&reader.read(48).unwrap()).unwrap();
    let reps = 200;
    let t = Instant::now();
    for _ in 0..reps {
        std::hint::black_box(table.optical_depth(&alpha).unwrap());
    }
    let per_frame = t.elapsed().as_secs_f64() / reps as f64;
    // Streamed: ids and weights (8 B per entry), row offsets (8 B per ray), τ out (8 B per ray);
    // α (4 B per cell) is gathered from cache.
    let bytes = table.entry_count() as f64 * 8.0 + table.ray_count() as f64 * 16.0;
    let bw = sightline_testkit::copy_bandwidth();
    let bound = bytes / bw;
    println!(
        "table product: {:.3} ms/frame, {} entries ({:.1} MB streamed); copy bandwidth {:.1} GB/s gives a bound of {:.3} ms: {:.2}x the bound",
        per_frame * 1e3,
        table.entry_count(),
        bytes / 1e6,
        bw / 1e9,
        bound * 1e3,
        per_frame / bound
    );

    // Compute only over every frame, fields already in memory: α from each frame's fields and
    // the table product (the figure tools/bench_paper_numpy.py compares with NumPy).
    let fields: Vec<_> = (0..reader.info().times.len())
        .map(|f| reader.read(f).unwrap())
        .collect();
    let t = Instant::now();
    for f in &fields {
        std::hint::black_box(table.optical_depth(&lean.optics.alpha(f).unwrap()).unwrap());
    }
    println!(
        "compute only: {:.4} s for {} frames (alpha and table product, fields in memory)",
        t.elapsed().as_secs_f64(),
        fields.len()
    );
    // The same as a run computes them: α of the frames in parallel, then the products of
    // FRAME_BATCH frames in each pass over the table. The median of REPEATS runs (the NumPy
    // side, tools/bench_paper_numpy.py, takes the median of as many).
    const REPEATS: usize = 3;
    let mut runs: Vec<(f64, f64)> = (0..REPEATS)
        .map(|_| {
            let t = Instant::now();
            // α of the frames in parallel, as a run makes them (`Job::compute_batch`).
            let alphas: Vec<Vec<f32>> = {
                use rayon::prelude::*;
                fields.par_iter().map(|f| lean.optics.alpha(f).unwrap()).collect()
            };
            let alpha_s = t.elapsed().as_secs_f64();
            let views: Vec<&[f32]> = alphas.iter().map(Vec::as_slice).collect();
            std::hint::black_box(table.optical_depth_frames(&views).unwrap());
            (t.elapsed().as_secs_f64(), alpha_s)
        })
        .collect();
    runs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (total_s, alpha_s) = runs[REPEATS / 2];
    println!(
        "compute only, {} frames a pass over the table: {:.4} s for {} frames (alpha {:.4} s, products {:.4} s; median of {REPEATS} runs, fastest {:.4} s)",
        sightline_render::table::FRAME_BATCH,
        total_s,
        fields.len(),
        alpha_s,
        total_s - alpha_s,
        runs[0].0
    );
}
