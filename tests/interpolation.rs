//! Linear interpolation in time between frames: with α(frame i) = 0.2·i (1/m) uniform in a
//! 10 m box, a frame asked at t = 2.5 s (between frames 2 and 3, one per second) has α = 0.5
//! and the axis ray τ = 0.5 × 10 m.
//!
//! Issue 9: one tester runs this over every traversal method (exact, the paper's fixed step at
//! its default and at an odd step) and mesh kind (rectilinear grid, polyhedral hexahedra and
//! tetrahedra of the same box) with the same tolerance: the field is uniform, so τ = α × chord
//! for any attribution of the chord to cells, and every method's pieces add up to the exact
//! chord (the fixed step cuts its last step at the exact hit).
mod common;
use common::MeshKind;
use sightline::render_case;
use sightline_field::{SmokeFrame, SmokeQuantity};
use sightline_render::traverse::Method;

fn interpolated_frames(kind: MeshKind, method: Method) {
    let case_name = format!("{kind:?} × {method:?}");
    let domain = common::box_domain(kind, [0.0; 3], [10.0, 2.0, 2.0], [10, 2, 2], &[]);
    let cells = domain.cell_count();
    let case = common::synthetic_case_in(
        domain,
        sightline_field::Location::Cell,
        SmokeQuantity::Extinction,
        (0..5).map(f64::from).collect(),
        vec![],
        move |i| SmokeFrame::Extinction(vec![0.2 * i as f32; cells]),
    );
    let dir = tempfile::tempdir().unwrap();
    let scene = format!(
        "[data]\npath = \"{d}/input/none.smv\"\n[camera]\neye = [0.0, 1.0, 1.0]\ndirection = [1.0, 0.0, 0.0]\nvertical_fov_deg = 1.0\nresolution = [1, 1]\n{trace}[frames]\ntimes_s = [2.5, 3.0]\ninterpolate = true\n[output]\ndir = \"{d}/out\"\nanimation = \"none\"\n",
        d = dir.path().display(),
        trace = common::trace_section(method)
    );
    let plan = sightline::scene::plan_from_str(&scene, &dir.path().join("scene.toml")).unwrap();
    assert_eq!(plan.method, method);
    render_case(&plan, case, true).unwrap();
    let csv = std::fs::read_to_string(dir.path().join("out/frames.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 2, "{case_name}: {csv}");
    assert_eq!(rows[0][1], 2.5, "{case_name}");
    for (row, alpha) in rows.iter().zip([0.5f64, 0.6]) {
        let want = 1.0 - (-(alpha * 10.0)).exp();
        assert!(
            (row[2] - want).abs() < 1e-5,
            "{case_name}: t = {}: mean opacity {} vs {want}",
            row[1],
            row[2]
        );
    }
}

#[test]
fn interpolated_frames_blend_alpha_linearly() {
    interpolated_frames(MeshKind::Rect, Method::Exact);
}

/// Issue 9: the same expectations for every other method × mesh kind.
#[test]
fn issue_9_interpolated_frames_over_methods_and_meshes() {
    for (kind, method) in common::issue_9_combinations() {
        interpolated_frames(kind, method);
    }
}
