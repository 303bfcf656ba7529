//! Linear interpolation in time between frames: with α(frame i) = 0.2·i (1/m) uniform in a
//! 10 m box, a frame asked at t = 2.5 s (between frames 2 and 3, one per second) has α = 0.5
//! and the axis ray τ = 0.5 × 10 m.
mod common;
use sightline::render_case;
use sightline_field::{MultiMesh, RectGrid, SmokeFrame, SmokeQuantity};

#[test]
fn interpolated_frames_blend_alpha_linearly() {
    let grid = RectGrid::uniform("box", [0.0; 3], [10.0, 2.0, 2.0], [10, 2, 2]).unwrap();
    let cells = grid.cell_count();
    let case = common::synthetic_case(
        MultiMesh::new(vec![grid], vec![], vec![]).unwrap(),
        SmokeQuantity::Extinction,
        (0..5).map(f64::from).collect(),
        vec![],
        move |i| SmokeFrame::Extinction(vec![0.2 * i as f32; cells]),
    );
    let dir = tempfile::tempdir().unwrap();
    let scene = format!(
        "[data]\npath = \"{d}/input/none.smv\"\n[camera]\neye = [0.0, 1.0, 1.0]\ndirection = [1.0, 0.0, 0.0]\nvertical_fov_deg = 1.0\nresolution = [1, 1]\n[frames]\ntimes_s = [2.5, 3.0]\ninterpolate = true\n[output]\ndir = \"{d}/out\"\nanimation = \"none\"\n",
        d = dir.path().display()
    );
    let plan = sightline::scene::plan_from_str(&scene, &dir.path().join("scene.toml")).unwrap();
    render_case(&plan, case, true).unwrap();
    let csv = std::fs::read_to_string(dir.path().join("out/frames.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows[0][1], 2.5);
    for (row, alpha) in rows.iter().zip([0.5f64, 0.6]) {
        let want = 1.0 - (-(alpha * 10.0)).exp();
        assert!(
            (row[2] - want).abs() < 1e-5,
            "t = {}: mean opacity {} vs {want}",
            row[1],
            row[2]
        );
    }
}
