//! Throughput of the exact polyhedral walker (and, for scale, the fixed-step reference) on a mesh
//! shaped like the room-fire case: a 30 × 30 × 10 m box of 0.5 m cells (60 × 60 × 20 hexes, and
//! the same box split into 6 tetrahedra per hex), a camera at (0.5, 15, 2) m looking +x with
//! 240 × 160 rays over a 60° horizontal field of view; and the real 0.5 m room-fire OpenFOAM mesh
//! (71,640 hexes) where the shared data (`../shared/data` beside the repository) are present.
//! One thread, rays from the eye's cell located once (as a camera's); prints segments per
//! second, with and without the box-cell rule where the mesh has box cells.
//!
//! Run: `cargo bench -p sightline-render --bench cell_walk`.
use sightline_field::PolyMesh;
use sightline_input::{openfoam, Limits};
use sightline_render::traverse::cell_walk::CellWalker;
use sightline_render::traverse::poly_march::PolyMarcher;
use sightline_render::Ray;
use sightline_testkit::testmesh::{BoxSpec, CellShape};
use std::time::Instant;

/// CPU time of this thread (s) from /proc (Linux; clock ticks of 1/100 s), so the figure is per
/// core even when other work shares the machine. `None` elsewhere.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/thread-self/stat").ok()?;
    // Fields after the parenthesised command name: state is field 3, utime 14, stime 15.
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn camera_rays(eye: [f64; 3], w: usize, h: usize, hfov_deg: f64) -> Vec<Ray> {
    let tx = (0.5 * hfov_deg).to_radians().tan();
    let ty = tx * h as f64 / w as f64;
    let mut rays = Vec::with_capacity(w * h);
    for j in 0..h {
        for i in 0..w {
            let x = (2.0 * (i as f64 + 0.5) / w as f64 - 1.0) * tx;
            let y = (1.0 - 2.0 * (j as f64 + 0.5) / h as f64) * ty;
            // forward +x, right -y, up +z
            rays.push(Ray::new(eye, [1.0, -x, y]).expect("finite direction"));
        }
    }
    rays
}

fn bench_generated(name: &str, shape: CellShape, jitter: f64, marcher: bool) {
    let t = Instant::now();
    let mut spec = BoxSpec::uniform([0.0; 3], [30.0, 30.0, 10.0], [60, 60, 20], shape);
    spec.jitter = jitter;
    let mesh = spec.build().expect("mesh builds");
    bench(name, &mesh, t.elapsed().as_secs_f64(), marcher);
}

fn bench(name: &str, mesh: &PolyMesh, build_mesh: f64, marcher: bool) {
    let t = Instant::now();
    let walker = CellWalker::new(mesh);
    let build_walker = t.elapsed().as_secs_f64();
    if walker.box_cell_count() > 0 {
        // The slow reference of the box rule, for scale: every cell by general convex clipping.
        let reference = CellWalker::new(mesh).without_box_cells();
        walk(
            &format!("{name} (boxes as general convex cells)"),
            mesh,
            reference,
            build_mesh,
            build_walker,
        );
    }
    walk(name, mesh, walker, build_mesh, build_walker);
    if marcher {
        march(name, mesh);
    }
}

/// Segments per second of `walker` over the camera's rays, each from the eye's cell (located
/// once, as a camera's rays are).
fn walk(name: &str, mesh: &PolyMesh, walker: CellWalker, build_mesh: f64, build_walker: f64) {
    let eye = [0.5, 15.0, 2.0];
    let rays = camera_rays(eye, 240, 160, 60.0);
    let start = walker.locate(eye).expect("the eye is inside the mesh");
    let mut out = Vec::new();
    // Warm-up and count.
    let mut segs = 0usize;
    for r in &rays {
        out.clear();
        walker.trace_located(mesh, start, r, &mut out).expect("ray traces");
        segs += out.len();
    }
    let mut passes = 0usize;
    let cpu0 = cpu_seconds();
    let t = Instant::now();
    while passes < 3 || t.elapsed().as_secs_f64() < 2.0 {
        for r in &rays {
            out.clear();
            std::hint::black_box(walker.trace_located(mesh, start, r, &mut out).expect("ray traces"));
        }
        passes += 1;
    }
    let wall = t.elapsed().as_secs_f64();
    // Per core: CPU seconds of this thread where known (immune to other load), else wall time.
    let secs = match (cpu0, cpu_seconds()) {
        (Some(a), Some(b)) if b - a > 0.5 => b - a,
        _ => wall,
    };
    let rate = (segs * passes) as f64 / secs;
    println!(
        "{name}: {} cells, mesh {:.2} s, walker setup {:.2} s ({} convex-fast cells, {} boxes); {} rays, {} segments/pass ({:.1}/ray); \
         walker {:.1} M segments/s/core ({:.1} ns/segment, {:.2} µs/ray; {:.2} s CPU of {:.2} s wall)",
        mesh.cell_count(),
        build_mesh,
        build_walker,
        walker.convex_cell_count(),
        walker.box_cell_count(),
        rays.len(),
        segs,
        segs as f64 / rays.len() as f64,
        rate / 1e6,
        1e9 / rate,
        secs / (passes * rays.len()) as f64 * 1e6,
        secs,
        wall
    );
}

/// The fixed-step reference over the same rays.
fn march(name: &str, mesh: &PolyMesh) {
    let rays = camera_rays([0.5, 15.0, 2.0], 240, 160, 60.0);
    let mut out = Vec::new();
    {
        let m = PolyMarcher::new(mesh);
        let t = Instant::now();
        let mut msegs = 0usize;
        for r in &rays {
            out.clear();
            m.trace(mesh, r, &mut out).expect("ray traces");
            msegs += out.len();
        }
        let secs = t.elapsed().as_secs_f64();
        println!(
            "{name}: fixed step {:.3} m (k-d tree): {:.2} µs/ray, {} merged segments/pass",
            m.step(),
            secs / rays.len() as f64 * 1e6,
            msegs
        );
    }
}

fn main() {
    bench_generated("generated hex 60x60x20", CellShape::Hex, 0.0, true);
    bench_generated("generated tet6 60x60x20", CellShape::Tet6, 0.0, false);
    // Interior nodes moved by up to 10 % of a cell: warped faces, the face-triangle path.
    bench_generated("generated hex 60x60x20 jittered", CellShape::Hex, 0.1, false);
    // The real 0.5 m room-fire mesh (OpenFOAM), where the shared data are present.
    // Absent: `shared_data` prints the reason (and panics under CI, which always has the data).
    if let Some(real) = sightline_testkit::shared_data("room_fire/openfoam_0.5m") {
        let t = Instant::now();
        match openfoam::read_mesh(&real, &[], &Limits::default()) {
            Ok((mesh, _)) => bench("room_fire openfoam_0.5m", &mesh, t.elapsed().as_secs_f64(), true),
            Err(e) => println!("room_fire openfoam_0.5m: not read: {e}"),
        }
    }
}
