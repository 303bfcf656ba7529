//! An obstruction removed during the run (FDS HIDE_OBST) stops blocking rays from that time on:
//! before, the axis ray stops at the block (τ = α·5 m); after, it reaches the far wall
//! (τ = α·10 m). (The FDS reader's mapping of HIDE_OBST lines to solid events is tested in
//! `crates/input/tests/fds_events.rs`.)
//!
//! Issue 9: the tester runs over every traversal method (exact, the paper's fixed step at its
//! default and at an odd step), all with the same 1e-6 tolerance: α is uniform, so τ = α × chord
//! for any attribution of the chord to cells, and both methods stop at the same exact hit (the
//! fixed step takes the exact traversal's hit and cuts its last step there).
//!
//! Mesh kinds: solid events are rectilinear only, by design. They come from FDS `HIDE_OBST` /
//! `SHOW_OBST` lines, FDS meshes are rectilinear, and the job builds the changed geometry with
//! `MultiMesh::without_solids`, which turns blocked cells into gas; a polyhedral mesh has no
//! cells where an obstacle is (it is a hole bounded by a patch), so there is nothing to turn
//! into gas and no reader produces events for one. The polyhedral meshes are covered here by
//! the part of the expectation that does apply: an obstruction patch of a polyhedral mesh (the
//! block cut out of hexahedra or tetrahedra) blocks exactly like the rectilinear block.
mod common;
use common::MeshKind;
use sightline::render_case;
use sightline_field::{SmokeFrame, SmokeQuantity};
use sightline_input::SolidEvent;
use sightline_render::traverse::Method;

const BLOCK: common::Solid = common::Solid {
    name: "partition",
    min: [5.0, 0.0, 0.0],
    max: [6.0, 4.0, 3.0],
};

/// Renders four frames (t = 0…3 s) of α = 0.1 in the 10 m room with the block, with `events`,
/// and returns the axis-ray τ of each frame and the run's warnings.
fn run(kind: MeshKind, method: Method, events: Vec<SolidEvent>, check_case: bool) -> (Vec<f64>, Vec<String>) {
    let domain = common::box_domain(kind, [0.0; 3], [10.0, 4.0, 3.0], [20, 8, 6], &[BLOCK]);
    let cells = domain.cell_count();
    let case = common::synthetic_case_in(
        domain,
        sightline_field::Location::Cell,
        SmokeQuantity::Extinction,
        vec![0.0, 1.0, 2.0, 3.0],
        events,
        move |_| SmokeFrame::Extinction(vec![0.1; cells]),
    );
    if check_case {
        assert_eq!(case.removed_solids_at(1.9), Vec::<u32>::new());
        assert_eq!(case.removed_solids_at(2.0), vec![0]);
    }
    let dir = tempfile::tempdir().unwrap();
    let scene = format!(
        "[data]\npath = \"{d}/input/none.smv\"\n[camera]\neye = [0.0, 2.0, 1.5]\ndirection = [1.0, 0.0, 0.0]\nvertical_fov_deg = 10.0\nresolution = [1, 1]\n{trace}[output]\ndir = \"{d}/out\"\nanimation = \"none\"\n",
        d = dir.path().display(),
        trace = common::trace_section(method)
    );
    let plan = sightline::scene::plan_from_str(&scene, &dir.path().join("scene.toml")).unwrap();
    assert_eq!(plan.method, method);
    let summary = render_case(&plan, case, true).unwrap();
    let tau = (0..4)
        .map(|frame| common::frame_f32(&dir.path().join("out"), "optical_depth", frame)[0] as f64)
        .collect();
    (tau, summary.warnings)
}

fn hidden_obstruction(method: Method) {
    let case_name = format!("Rect × {method:?}");
    let event = SolidEvent {
        time_s: 2.0,
        surface: 0,
        present: false,
    };
    let (tau, warnings) = run(MeshKind::Rect, method, vec![event], true);
    assert!(
        warnings.iter().any(|w| w.contains("2 geometry states")),
        "{case_name}: {warnings:?}"
    );
    for (frame, want) in [(0, 0.5), (1, 0.5), (2, 1.0), (3, 1.0)] {
        assert!(
            (tau[frame] - want).abs() < 1e-6,
            "{case_name}: frame {frame}: τ = {}, want {want}",
            tau[frame]
        );
    }
}

#[test]
fn a_hidden_obstruction_stops_blocking_from_its_time_on() {
    hidden_obstruction(Method::Exact);
}

/// Issue 9: the same expectations with the fixed step (rectilinear only, see the module doc).
#[test]
fn issue_9_a_hidden_obstruction_over_methods() {
    for method in common::METHODS.into_iter().filter(|&m| m != Method::Exact) {
        hidden_obstruction(method);
    }
}

/// Issue 9: without events, the block stops the axis ray at 5 m in every frame, on every mesh
/// kind (the polyhedral block is an obstruction patch around a hole) and with every method;
/// one geometry state.
#[test]
fn issue_9_a_present_obstruction_blocks_over_methods_and_meshes() {
    for kind in common::MESH_KINDS {
        for method in common::METHODS {
            let case_name = format!("{kind:?} × {method:?}");
            let (tau, warnings) = run(kind, method, vec![], false);
            assert!(
                !warnings.iter().any(|w| w.contains("geometry states")),
                "{case_name}: {warnings:?}"
            );
            for (frame, t) in tau.iter().enumerate() {
                assert!((t - 0.5).abs() < 1e-6, "{case_name}: frame {frame}: τ = {t}, want 0.5");
            }
        }
    }
}
