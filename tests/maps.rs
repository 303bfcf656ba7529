//! Floor maps against analytic answers: in uniform extinction α, a point at distance d from a
//! sign sees it while α·(d − 0.05 m) ≤ 8 (the line of sight is cut 5 cm before the sign); a
//! partition blocks the points behind it.
//!
//! Issue 9: one tester runs these expectations over every traversal method (exact, the paper's
//! fixed step at its default and at an odd step) and mesh kind (rectilinear grid, the same
//! lattice as polyhedral hexahedra and as tetrahedra, the partition being cut out of the
//! polyhedral meshes as an obstruction patch). The tolerance is the same for all: the field is
//! uniform, so τ = α × (length of the line of sight) whatever cell each piece of it is given
//! to, and every method's pieces add up to the same exact length (the fixed step cuts its last
//! step at the exact surface or limit). What remains is f32 rounding of the weights and of τ.
mod common;
use common::MeshKind;
use sightline::render_case;
use sightline_field::{SmokeFrame, SmokeQuantity};
use sightline_render::traverse::Method;

fn sign_visibility(kind: MeshKind, method: Method) {
    let case_name = format!("{kind:?} × {method:?}");
    // A partition across y 0–1 m at x = 10–10.5 m, full height.
    let partition = common::Solid {
        name: "partition",
        min: [10.0, 0.0, 0.0],
        max: [10.5, 1.0, 3.0],
    };
    let domain = common::box_domain(kind, [0.0; 3], [20.0, 4.0, 3.0], [40, 8, 6], &[partition]);
    let cells = domain.cell_count();
    let alpha = 0.5f32;
    let case = common::synthetic_case_in(
        domain,
        sightline_field::Location::Cell,
        SmokeQuantity::Extinction,
        vec![0.0],
        vec![],
        move |_| SmokeFrame::Extinction(vec![alpha; cells]),
    );
    let dir = tempfile::tempdir().unwrap();
    let scene = format!(
        r#"[data]
path = "{d}/input/none.smv"
[camera]
eye = [1.0, 2.0, 1.5]
direction = [1.0, 0.0, 0.0]
resolution = [8, 6]
{trace}
[output]
dir = "{d}/out"
animation = "none"
[[sign]]
name = "exit"
centre = [20.0, 3.5, 1.5]
width_m = 0.4
height_m = 0.2
width_direction = [0.0, 1.0, 0.0]
[[map]]
name = "Exit sign, 1.5 m"
target = "exit"
z_m = 1.5
spacing_m = 1.0
"#,
        d = dir.path().display(),
        trace = common::trace_section(method)
    );
    let plan = sightline::scene::plan_from_str(&scene, &dir.path().join("scene.toml")).unwrap();
    assert_eq!(plan.method, method);
    render_case(&plan, case, true).unwrap();
    let tau = common::frame_f32(&dir.path().join("out"), "map_exit_sign__1_5_m", 0);
    assert_eq!(tau.len(), 20 * 4);
    let (mut seen, mut blocked) = (0, 0);
    for r in 0..4 {
        let y = 4.0 - (r as f64 + 0.5);
        for c in 0..20 {
            let x = c as f64 + 0.5;
            let (dx, dy) = (20.0 - x, 3.5 - y);
            let d = (dx * dx + dy * dy).sqrt();
            // Behind the partition: the segment to the sign crosses x = 10..10.5 at y < 1.
            let y_at = |xq: f64| y + (xq - x) / dx * dy;
            let crosses = x < 10.5 && (y_at(10.0) < 1.0 || y_at(10.5) < 1.0);
            let v = tau[r * 20 + c];
            if crosses {
                assert!(v.is_infinite(), "{case_name}: ({x}, {y}) should be blocked, τ = {v}");
                blocked += 1;
            } else {
                let want = f64::from(alpha) * (d - 0.05);
                assert!(
                    (f64::from(v) - want).abs() < 1e-4 * want,
                    "{case_name}: ({x}, {y}): τ {v} vs {want}"
                );
                if want <= 8.0 {
                    seen += 1;
                }
            }
        }
    }
    let csv = std::fs::read_to_string(dir.path().join("out/maps.csv")).unwrap();
    let line = csv.lines().nth(1).unwrap();
    assert!(
        line.starts_with("0,0.000000,\"Exit sign, 1.5 m\",exit,"),
        "{case_name}: the name with a comma is quoted: {line}"
    );
    let row: Vec<&str> = line.rsplitn(4, ',').collect();
    assert_eq!(row[2], "80", "{case_name}");
    assert!(
        (row[1].parse::<f64>().unwrap() - seen as f64 / 80.0).abs() < 1e-6,
        "{case_name}: {csv}"
    );
    assert!(
        (row[0].parse::<f64>().unwrap() - blocked as f64 / 80.0).abs() < 1e-6,
        "{case_name}: {csv}"
    );
    assert!(seen > 0 && blocked > 0 && seen + blocked < 80, "{case_name}");
}

#[test]
fn sign_visibility_over_a_floor() {
    sign_visibility(MeshKind::Rect, Method::Exact);
}

/// Issue 9: the same expectations for every other method × mesh kind.
#[test]
fn issue_9_sign_visibility_over_methods_and_meshes() {
    for (kind, method) in common::issue_9_combinations() {
        sign_visibility(kind, method);
    }
}
