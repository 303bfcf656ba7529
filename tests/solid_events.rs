//! An obstruction removed during the run (FDS HIDE_OBST) stops blocking rays from that time on:
//! before, the axis ray stops at the block (τ = α·5 m); after, it reaches the far wall
//! (τ = α·10 m). Also the FDS reader's mapping of HIDE_OBST lines to solid events.
mod common;
use sightline::render_case;
use sightline_field::{MultiMesh, RectGrid, SmokeFrame, SmokeQuantity, Surface, SurfaceClass};
use sightline_input::SolidEvent;

#[test]
fn a_hidden_obstruction_stops_blocking_from_its_time_on() {
    let mut grid = RectGrid::uniform("room", [0.0; 3], [10.0, 4.0, 3.0], [20, 8, 6]).unwrap();
    grid.block_box([5.0, 0.0, 0.0], [6.0, 4.0, 3.0], 0);
    let cells = grid.cell_count();
    let mm = MultiMesh::new(
        vec![grid],
        vec![Surface::new("partition", SurfaceClass::Obstruction)],
        vec![],
    )
    .unwrap();
    let case = common::synthetic_case(
        mm,
        SmokeQuantity::Extinction,
        vec![0.0, 1.0, 2.0, 3.0],
        vec![SolidEvent {
            time_s: 2.0,
            surface: 0,
            present: false,
        }],
        move |_| SmokeFrame::Extinction(vec![0.1; cells]),
    );
    assert_eq!(case.removed_solids_at(1.9), Vec::<u32>::new());
    assert_eq!(case.removed_solids_at(2.0), vec![0]);
    let dir = tempfile::tempdir().unwrap();
    let scene = format!(
        "[data]\npath = \"{d}/input/none.smv\"\n[camera]\neye = [0.0, 2.0, 1.5]\ndirection = [1.0, 0.0, 0.0]\nvertical_fov_deg = 10.0\nresolution = [1, 1]\n[output]\ndir = \"{d}/out\"\nanimation = \"none\"\n",
        d = dir.path().display()
    );
    let plan = sightline::scene::plan_from_str(&scene, &dir.path().join("scene.toml")).unwrap();
    let summary = render_case(&plan, case, true).unwrap();
    assert!(
        summary.warnings.iter().any(|w| w.contains("2 geometry states")),
        "{:?}",
        summary.warnings
    );
    for (frame, want) in [(0, 0.5), (1, 0.5), (2, 1.0), (3, 1.0)] {
        let tau = common::npy_f32(&dir.path().join(format!("out/optical_depth_{frame:04}.npy")))[0] as f64;
        assert!((tau - want).abs() < 1e-6, "frame {frame}: τ = {tau}, want {want}");
    }
}
