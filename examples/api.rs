//! The job as a library: open the shipped room fire, build a plan in code (the paper's camera
//! at the centre door, 2 m up, looking into the room; α_m = 10 m²/g on ρ·Ysoot, Eq. 7), render
//! t = 120 s and t = 240 s in memory and print their statistics. Writes no file.
//!
//! ```sh
//! cargo run --release --example api
//! ```
use sightline_job::{open, FrameSpec, Job, MemorySink, Plan};
use sightline_render::camera::{Aim, Camera, Viewport};
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/room_fire/data");
    let camera = Camera::new(
        [0.5, 15.0, 2.0],
        Aim::Direction([1.0, 0.0, 0.0]),
        [0.0, 0.0, 1.0],
        Viewport::Plane {
            distance_m: 1.0,
            width_m: 2.4,
            height_m: 1.6,
        },
        [240, 160],
    )?;
    let mut plan = Plan::new(data, camera);
    plan.optics.mass_extinction_m2_per_kg = 10.0 * 1000.0; // 10 m²/g
    plan.data.field_names.density = "rho".into();
    plan.data.field_names.soot_mass_fraction = "Ysoot".into();
    plan.frames = FrameSpec::Times {
        times_s: vec![120.0, 240.0],
        interpolate: false,
    };
    plan.output.images = false; // no composited images needed in memory

    let case = open(&plan.data, None)?;
    let job = Job::new(plan, case, None)?; // builds the ray table once
    let mut sink = MemorySink::default();
    job.run(&mut sink, &|_| {})?;
    for frame in &sink.frames {
        println!(
            "t={} mean_opacity={:.6} lambda={:.6}",
            frame.time_s, frame.stats.mean, frame.stats.std_dev
        );
    }
    Ok(())
}
