//! Targets against an analytic answer: in a box of uniform extinction α, a sign on the far
//! wall at distance L along the view axis has τ = α·L/cos θ per pixel; it is visible while the
//! mean τ ≤ C (S = C/K with C = 8 for a light-emitting sign).
//!
//! Issue 9: one tester runs these expectations over every traversal method (exact, the paper's
//! fixed step at its default and at an odd step) and mesh kind (rectilinear grid, polyhedral
//! hexahedra and tetrahedra of the same box), with the same bounds for all: the field is
//! uniform, so τ = α × chord whatever cells the chord is given to, and every method's pieces
//! add up to the exact chord to the sign's wall (the fixed step cuts its last step at the exact
//! hit).
mod common;
use common::MeshKind;
use sightline::render_case;
use sightline_field::{SmokeFrame, SmokeQuantity};
use sightline_render::traverse::Method;

fn sign_at_ten_metres(kind: MeshKind, method: Method) {
    let case_name = format!("{kind:?} × {method:?}");
    let domain = common::box_domain(kind, [0.0; 3], [10.0, 4.0, 3.0], [20, 8, 6], &[]);
    let cells = domain.cell_count();
    // α = 0.2 · frame (1/m).
    let case = common::synthetic_case_in(
        domain,
        sightline_field::Location::Cell,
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
{trace}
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
        d = dir.path().display(),
        trace = common::trace_section(method)
    );
    let plan = sightline::scene::plan_from_str(&scene, &dir.path().join("scene.toml")).unwrap();
    assert_eq!(plan.method, method);
    render_case(&plan, case, true).unwrap();
    let csv = std::fs::read_to_string(dir.path().join("out/targets.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("frame,time_s,target,pixels,mean_optical_depth,transmission,visibility_factor,visible"),
        "{case_name}"
    );
    let mut frames = 0;
    for (frame, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        let pixels: usize = f[3].parse().unwrap();
        let tau: f64 = f[4].parse().unwrap();
        assert!(pixels > 4, "{case_name}: the sign covers several pixels");
        let alpha = f64::from(0.2f32 * frame as f32);
        // Pixels near the axis: path lengths within 0.1 % of 10 m (half-angles below 2.6°).
        let l = 10.0 - 0.0001;
        assert!(
            tau >= alpha * l * (1.0 - 1e-9) && tau <= alpha * l * 1.001,
            "{case_name}: frame {frame}: τ {tau} vs {}",
            alpha * l
        );
        assert_eq!(f[7], if tau <= 8.0 { "1" } else { "0" }, "{case_name}: frame {frame}");
        frames += 1;
    }
    assert_eq!(frames, 8, "{case_name}");
}

#[test]
fn a_sign_at_ten_metres_disappears_when_alpha_l_exceeds_eight() {
    sign_at_ten_metres(MeshKind::Rect, Method::Exact);
}

/// Issue 9: the same expectations for every other method × mesh kind.
#[test]
fn issue_9_sign_at_ten_metres_over_methods_and_meshes() {
    for (kind, method) in common::issue_9_combinations() {
        sign_at_ten_metres(kind, method);
    }
}
