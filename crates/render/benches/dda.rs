//! Benchmark (prints figures, asserts nothing): exact voxel stepping through a 200×200×100 grid.
//!
//! Run: `cargo bench -p sightline-render --bench dda`. Reports segments per second on one core
//! at 1920×1080 and the time per frame at 240×160 (the paper's viewport), traversal plus table
//! build, and the per-frame table product: one frame at a time, and `FRAME_BATCH` frames in
//! one pass over the table (`RayTable::optical_depth_frames`), at 240×160 and 960×540.
use sightline_field::{Domain, Location, MultiMesh, RectGrid};
use sightline_render::camera::{Aim, Camera, Viewport};
use sightline_render::table::RayTable;
use sightline_render::traverse::{Method, Tracer};
use std::time::Instant;

fn main() {
    let grid = RectGrid::uniform("bench", [0.0; 3], [20.0, 20.0, 10.0], [200, 200, 100]).unwrap();
    let domain = Domain::Rectilinear(MultiMesh::new(vec![grid], vec![], vec![]).unwrap());
    let tracer = Tracer::new(&domain, Method::Exact).unwrap();
    let vp = Viewport::Plane {
        distance_m: 1.0,
        width_m: 2.4,
        height_m: 1.6,
    };
    let up = [0.0, 0.0, 1.0];
    let eye = [0.05, 10.0, 2.0];
    for (w, h, reps) in [(1920usize, 1080usize, 1usize), (240, 160, 20)] {
        let cam = Camera::new(eye, Aim::LookAt([20.0, 10.0, 5.0]), up, vp, [w, h]).unwrap();
        let mut segs = Vec::new();
        let mut total = 0usize;
        let start = Instant::now();
        for _ in 0..reps {
            for p in 0..cam.pixel_count() {
                tracer.trace(&cam.ray_of_pixel(p), &mut segs).unwrap();
                total += segs.len();
            }
        }
        let secs = start.elapsed().as_secs_f64();
        println!(
            "dda {w}x{h}: {:.1} M segments/s on one core ({} segments/frame, {:.2} ms/frame traversal)",
            total as f64 / secs / 1e6,
            total / reps,
            1e3 * secs / reps as f64
        );
    }
    for (w, h, reps) in [(240usize, 160usize, 48usize), (960, 540, 8)] {
        let cam = Camera::new(eye, Aim::LookAt([20.0, 10.0, 5.0]), up, vp, [w, h]).unwrap();
        let start = Instant::now();
        let (table, _) = RayTable::build(&tracer, &cam, Location::Cell).unwrap();
        let build = start.elapsed().as_secs_f64();
        // Frames that differ (so no frame's product can be reused for another).
        let frames: Vec<Vec<f32>> = (0..reps)
            .map(|f| {
                (0..domain.cell_count())
                    .map(|i| 0.01 * ((i * 7 + f * 13) % 17) as f32)
                    .collect()
            })
            .collect();
        let start = Instant::now();
        for a in &frames {
            std::hint::black_box(table.optical_depth(a).unwrap());
        }
        let single = start.elapsed().as_secs_f64() / reps as f64;
        let views: Vec<&[f32]> = frames.iter().map(Vec::as_slice).collect();
        let start = Instant::now();
        std::hint::black_box(table.optical_depth_frames(&views).unwrap());
        let batched = start.elapsed().as_secs_f64() / reps as f64;
        println!(
            "table {w}x{h}: build {:.2} ms ({} threads), {} entries, {:.1} MB; product {:.3} ms/frame one frame at a time, \
             {:.3} ms/frame {} frames a pass ({:.1}x)",
            build * 1e3,
            rayon::current_num_threads(),
            table.entry_count(),
            table.size_bytes() as f64 / 1e6,
            single * 1e3,
            batched * 1e3,
            sightline_render::table::FRAME_BATCH,
            single / batched
        );
    }
}
