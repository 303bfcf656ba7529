//! Targets against an analytic answer: in a box of uniform extinction α, a sign on the far
//! wall at distance L along the view axis has τ = α·L/cos θ per pixel; it is visible while the
//! mean τ ≤ C (S = C/K with C = 8 for a light-emitting sign).
mod common;
use sightline::render_case;
use sightline_field::{MultiMesh, RectGrid, SmokeFrame, SmokeQuantity};

#[test]
fn a_sign_at_ten_metres_disappears_when_alpha_l_exceeds_eight() {
    let grid = RectGrid::uniform("room", [0.0; 3], [10.0, 4.0, 3.0], [20, 8, 6]).unwrap();
    let cells = grid.cell_count();
    // α = 0.2 · frame (1/m).
    let case = common::synthetic_case(
        MultiMesh::new(vec![grid], vec![], vec![]).unwrap(),
        SmokeQuantity::Extinction,
        (0..8).map(f64::from).collect(),
        vec![],
        move |i| SmokeFrame::Extinction(vec![0.2 * i as f32; cells]),
    );
    let dir = tempfile::tempdir().unwrap();
    let scene = format!(
        r#"[data]
path = "{d}/input/none.smv"
[camera]
eye = [0.0001, 2.0, 1.5]
direction = [1.0, 0.0, 0.0]
vertical_fov_deg = 20.0
resolution = [41, 41]
[output]
dir = "{d}/out"
animation = "none"
[[sign]]
name = "exit"
centre = [10.0, 2.0, 1.5]
width_m = 0.4
height_m = 0.2
width_direction = [0.0, 1.0, 0.0]
"#,
        d = dir.path().display()
    );
    let plan = sightline::scene::plan_from_str(&scene, &dir.path().join("scene.toml")).unwrap();
    render_case(&plan, case, true).unwrap();
    let csv = std::fs::read_to_string(dir.path().join("out/targets.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("frame,time_s,target,pixels,mean_optical_depth,transmission,visibility_factor,visible")
    );
    for (frame, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        let pixels: usize = f[3].parse().unwrap();
        let tau: f64 = f[4].parse().unwrap();
        assert!(pixels > 4, "the sign covers several pixels");
        let alpha = f64::from(0.2f32 * frame as f32);
        // Pixels near the axis: path lengths within 0.1 % of 10 m (half-angles below 2.6°).
        let l = 10.0 - 0.0001;
        assert!(
            tau >= alpha * l * (1.0 - 1e-9) && tau <= alpha * l * 1.001,
            "frame {frame}: τ {tau} vs {}",
            alpha * l
        );
        assert_eq!(f[7], if tau <= 8.0 { "1" } else { "0" });
    }
}
