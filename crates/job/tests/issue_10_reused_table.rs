//! Issue 10: a rerun whose camera table comes from the cache does not set up the traversal
//! (the polyhedral walker's structures) unless something else traces, and its frames are those
//! of a job that built everything. Truth: the same job without the cache.
use sightline_analysis::BeamSpec;
use sightline_job::cache::TableCache;
use sightline_job::{open_for, FrameSpec, Job, MemorySink, Plan, TargetSpec};
use sightline_render::camera::{Aim, Camera, Viewport};
use std::path::Path;

fn plan() -> Plan {
    let camera = Camera::new(
        [0.5, 15.0, 2.0],
        Aim::LookAt([30.0, 15.0, 2.0]),
        [0.0, 0.0, 1.0],
        Viewport::Plane {
            distance_m: 1.0,
            width_m: 2.4,
            height_m: 1.6,
        },
        [60, 40],
    )
    .unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/room_fire/data");
    let mut plan = Plan::new(data, camera);
    plan.optics.mass_extinction_m2_per_kg = 10.0 * 1000.0;
    plan.data.field_names.density = "rho".into();
    plan.data.field_names.soot_mass_fraction = "Ysoot".into();
    plan.frames = FrameSpec::Times {
        times_s: vec![120.0, 240.0],
        interpolate: false,
    };
    plan.targets
        .push(TargetSpec::upright("window centre", [30.0, 15.0, 6.0], 2.0, 2.0, [0.0, 1.0, 0.0], false).unwrap());
    plan
}

/// A saved table in memory.
struct Saved(Vec<u8>);

impl TableCache for Saved {
    fn open(&self, _camera: usize) -> Option<(Box<dyn std::io::Read>, u64)> {
        Some((Box::new(std::io::Cursor::new(self.0.clone())), self.0.len() as u64))
    }
}

fn frames(job: &Job) -> String {
    let mut sink = MemorySink::default();
    job.run(&mut sink, &|_| {}).unwrap();
    format!("{:?}", sink.frames)
}

#[test]
fn issue_10_a_reused_table_sets_up_no_traversal_unless_something_traces() {
    let plan = plan();
    let built = Job::new(plan.clone(), open_for(&plan).unwrap(), None).unwrap();
    assert!(built.traversal_ready(0), "the table was built");
    let mut bytes = Vec::new();
    built.saved_table(0).unwrap().write_to(&mut bytes).unwrap();
    let saved = Saved(bytes);
    let expected = frames(&built);

    let reused = Job::new(plan.clone(), open_for(&plan).unwrap(), Some(&saved)).unwrap();
    assert!(reused.table_reused());
    assert!(!reused.traversal_ready(0), "nothing traces");
    assert_eq!(frames(&reused), expected, "the same frames, to the bit");
    assert!(!reused.traversal_ready(0), "nor did the frames");
    // Set up on first use.
    reused.state_tracer(0).unwrap();
    assert!(reused.traversal_ready(0));

    // A beam traces at setup, reused table or not; the frames stay the same.
    let mut with_beam = plan.clone();
    with_beam.beams.push(BeamSpec {
        name: "across".into(),
        from: [1.0, 15.0, 2.0],
        to: [29.0, 15.0, 2.0],
    });
    let job = Job::new(with_beam.clone(), open_for(&with_beam).unwrap(), Some(&saved)).unwrap();
    assert!(job.table_reused() && job.traversal_ready(0));
    let built = Job::new(with_beam.clone(), open_for(&with_beam).unwrap(), None).unwrap();
    assert_eq!(frames(&job), frames(&built));
}
