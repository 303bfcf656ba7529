//! The polyhedral traversals on the real room-fire OpenFOAM mesh (examples/room_fire/data: the
//! paper's 30 × 30 × 10 m hall on the 1 m mesh, 8,910 hexes, walls, drop ceiling, doors and
//! windows), with its soot field at 300 s (K = 10 000 m²/kg · ρ · Y_s).
//!
//! Truth: every hit lies on a boundary face of the patch reported, with that face's normal
//! (checked face by face, independently of the walker, tolerance 1e-9 m); the segments add up
//! to the hit distance (1e-9 relative); on this uniform hex mesh the paper's fixed step
//! converges to the walker's τ (mean error shrinking by at least 0.8 per halving of the step).
//! Skips (with a message) when the example data are absent.
use sightline_field::{PolyMesh, SmokeFrame, SurfaceClass};
use sightline_input::{openfoam, Limits};
use sightline_render::traverse::cell_walk::CellWalker;
use sightline_render::traverse::poly_march::PolyMarcher;
use sightline_render::{Hit, Ray, Segment};
use std::path::PathBuf;

fn case_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/room_fire/data");
    if dir.join("constant/polyMesh").is_dir() {
        Some(dir)
    } else {
        println!("skipped: {} is absent", dir.display());
        None
    }
}

/// Camera at (0.5, 15, 2) m looking +x, 60° horizontal field of view, `w × h` pixel centres.
fn camera(w: usize, h: usize) -> Vec<Ray> {
    let tx = 30f64.to_radians().tan();
    let ty = tx * h as f64 / w as f64;
    let mut rays = Vec::new();
    for j in 0..h {
        for i in 0..w {
            let x = (2.0 * (i as f64 + 0.5) / w as f64 - 1.0) * tx;
            let y = (1.0 - 2.0 * (j as f64 + 0.5) / h as f64) * ty;
            rays.push(Ray::new([0.5, 15.0, 2.0], [1.0, -x, y]).unwrap());
        }
    }
    rays
}

/// The hit point lies on a face of the hit patch (plane within 1e-9 m, inside the face's box),
/// and the hit normal is that face's unit normal turned towards the ray.
fn hit_on_patch(mesh: &PolyMesh, ray: &Ray, hit: &Hit) -> bool {
    let p = ray.at(hit.t);
    let Some(patch) = mesh.patches().iter().find(|q| q.surface == hit.surface) else {
        return false;
    };
    (patch.start..patch.start + patch.count).any(|f| {
        let (c, a) = mesh.face_centre_and_area(f as usize);
        let m = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        let n = [a[0] / m, a[1] / m, a[2] / m];
        let on_plane = ((p[0] - c[0]) * n[0] + (p[1] - c[1]) * n[1] + (p[2] - c[2]) * n[2]).abs() <= 1e-9;
        let pts = mesh.face(f as usize);
        let in_box = (0..3).all(|k| {
            let lo = pts
                .iter()
                .map(|&q| mesh.points()[q as usize][k])
                .fold(f64::INFINITY, f64::min);
            let hi = pts
                .iter()
                .map(|&q| mesh.points()[q as usize][k])
                .fold(f64::NEG_INFINITY, f64::max);
            p[k] >= lo - 1e-9 && p[k] <= hi + 1e-9
        });
        let normal = (0..3).all(|k| (hit.normal[k] + n[k]).abs() <= 1e-9);
        on_plane && in_box && normal
    })
}

#[test]
fn camera_rays_walk_the_real_mesh_to_its_walls_and_openings() {
    let Some(dir) = case_dir() else { return };
    let (mesh, _) = openfoam::read_mesh(&dir, &[], &Limits::default()).unwrap();
    let walker = CellWalker::new(&mesh);
    assert_eq!(
        walker.convex_cell_count(),
        mesh.cell_count(),
        "blockMesh hexes are convex and planar"
    );
    let rays = camera(60, 40);
    let mut segs: Vec<Segment> = Vec::new();
    let (mut walls, mut openings, mut total) = (0, 0, 0);
    for ray in &rays {
        segs.clear();
        let hit = walker.trace(&mesh, ray, &mut segs).unwrap();
        let mut t = 0.0;
        for s in &segs {
            assert_eq!(s.t0, t, "{ray:?}: contiguous");
            assert!(s.t1 > s.t0);
            t = s.t1;
        }
        assert_eq!(t, hit.t);
        assert!(hit_on_patch(&mesh, ray, &hit), "{ray:?}: {hit:?} is not on its patch");
        match hit.class {
            SurfaceClass::Opening => openings += 1,
            _ => walls += 1,
        }
        total += segs.len();
    }
    println!(
        "{} rays, {total} segments, {walls} end at walls, {openings} at openings",
        rays.len()
    );
    assert_eq!(walls + openings, rays.len());
    assert!(openings > 0, "the doors and windows in view let some rays out");
}

#[test]
fn fixed_step_converges_to_the_walker_on_the_real_soot_field() {
    let Some(dir) = case_dir() else { return };
    let case = openfoam::open(&dir, &Default::default()).unwrap();
    let sightline_field::Domain::Polyhedral(mesh) = &case.domain else {
        panic!("an OpenFOAM case is polyhedral")
    };
    let src = &case.sources[0];
    let last = src.info().times.len() - 1;
    let SmokeFrame::DensityAndMassFraction { density, mass_fraction } = src.read(last).unwrap() else {
        panic!("rho and Ysoot")
    };
    let alpha: Vec<f64> = density
        .iter()
        .zip(&mass_fraction)
        .map(|(r, y)| 1e4 * (*r as f64) * (*y as f64).max(0.0))
        .collect();
    let walker = CellWalker::new(mesh);
    let rays = camera(24, 16);
    let tau = |segs: &[Segment]| segs.iter().map(|s| alpha[s.cell as usize] * s.length()).sum::<f64>();
    let exact: Vec<f64> = rays
        .iter()
        .map(|r| {
            let mut s = Vec::new();
            walker.trace(mesh, r, &mut s).unwrap();
            tau(&s)
        })
        .collect();
    let mean_tau = exact.iter().sum::<f64>() / exact.len() as f64;
    assert!(mean_tau > 0.1, "smoke at 300 s: mean τ {mean_tau}");
    let mut errs = Vec::new();
    for h in [0.2, 0.1, 0.05] {
        let m = PolyMarcher::new(mesh).with_step(h);
        let mut sum = 0.0;
        for (r, e) in rays.iter().zip(&exact) {
            let mut s = Vec::new();
            m.trace(mesh, r, &mut s).unwrap();
            sum += (tau(&s) - e).abs();
        }
        errs.push(sum / rays.len() as f64);
    }
    println!("mean τ (walker) {mean_tau:.4}; mean |τ_step − τ_walk| at h = 0.2, 0.1, 0.05 m: {errs:?}");
    for w in errs.windows(2) {
        assert!(w[1] <= 0.8 * w[0], "{errs:?}");
    }
}
