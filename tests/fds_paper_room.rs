//! Issue 11: the shipped scene of the FDS run of the paper's case (`examples/fds_paper_room`,
//! reading `../shared/data/fds_real/paper_room`; skipped with a reason when the data are absent,
//! required under CI). Its beams are checked against the paper's fixed-step method with a 2 cm
//! step (an independent traversal: nearest cell centre every step) on the real two-mesh field,
//! and its windows and door map against what the field says.
use sightline_job::{open_for, FrameSpec, Job};
use sightline_render::traverse::Method;
use std::path::Path;

#[test]
fn the_fds_paper_room_scene_renders_its_beams_windows_and_door_map() {
    if sightline_testkit::shared_data("fds_real/paper_room/paper_room.smv").is_none() {
        return;
    }
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/fds_paper_room/scene.toml");
    let mut plan = sightline::scene::plan_from_file(&scene).unwrap();
    plan.frames = FrameSpec::Times {
        times_s: vec![60.0, 120.0, 180.0],
        interpolate: false,
    };
    let exact = Job::new(plan.clone(), open_for(&plan).unwrap(), None).unwrap();
    let mut stepped = plan.clone();
    stepped.method = Method::FixedStep { step_m: Some(0.02) };
    let reference = Job::new(stepped.clone(), open_for(&stepped).unwrap(), None).unwrap();
    assert_eq!(exact.frames().len(), 3);
    for k in 0..3 {
        let (a, b) = (exact.frame(k).unwrap(), reference.frame(k).unwrap());
        for (x, y) in a.beams.iter().zip(&b.beams) {
            assert!(!x.blocked, "the eye sees every window: {x:?}");
            let tol = 0.02 * y.optical_depth.max(0.05);
            assert!(
                (x.optical_depth - y.optical_depth).abs() < tol,
                "t = {} s: exact τ {} against fixed-step τ {}",
                a.time_s,
                x.optical_depth,
                y.optical_depth
            );
        }
        // The window behind the plume is the darkest line of sight.
        assert!(a.beams[1].optical_depth > a.beams[0].optical_depth.max(a.beams[2].optical_depth));
    }
    let at_120 = exact.frame(1).unwrap();
    let window = |i: usize| at_120.targets[i].visible;
    assert_eq!(
        (window(0), window(1), window(2)),
        (Some(true), Some(false), Some(true)),
        "at 120 s only the centre window is lost"
    );
    // The door map: 60 × 60 points, everyone can stand (no obstruction below 1.8 m), fewer see
    // the door at 180 s than at 60 s.
    let (m60, m180) = (&exact.frame(0).unwrap().maps[0], &exact.frame(2).unwrap().maps[0]);
    assert_eq!(m60.points, 3600);
    assert!(
        m180.visible_fraction < m60.visible_fraction,
        "{} vs {}",
        m180.visible_fraction,
        m60.visible_fraction
    );
}
