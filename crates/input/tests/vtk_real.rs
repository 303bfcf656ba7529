//! The same room-fire runs read in two forms — native OpenFOAM and foamToVTK legacy binary —
//! must give the same mesh and the same cell values: an independent check of both readers (two
//! formats, two parsers, one truth). Reads the shared data (`../shared/data/room_fire` beside
//! the repository); skipped with a reason when absent, an error under CI.
use sightline_field::{Domain, PolyMesh, SmokeFrame};
use sightline_input::openfoam::{self, FoamOptions};
use sightline_input::vtk::{self, VtkOptions};
use std::path::PathBuf;

/// `room_fire/<rel>` of the shared data, `None` (skipped) when absent.
fn shared(rel: &str) -> Option<PathBuf> {
    sightline_testkit::shared_data(&format!("room_fire/{rel}"))
}

fn poly(d: &Domain) -> &PolyMesh {
    match d {
        Domain::Polyhedral(p) => p,
        _ => panic!("expected a polyhedral domain"),
    }
}

fn split(f: SmokeFrame) -> (Vec<f32>, Vec<f32>) {
    match f {
        SmokeFrame::DensityAndMassFraction { density, mass_fraction } => (density, mass_fraction),
        other => panic!("unexpected {:?}", other.quantity()),
    }
}

/// Compares the OpenFOAM case `foam` with the VTK series `series` frame by frame; returns the
/// VTK series (`None`: skipped) after checking that `frames` frames were compared.
fn compare(foam: &str, series: &str, frames: usize) -> Option<PathBuf> {
    let fdir = shared(foam)?;
    let vpath = shared(series)?;
    assert!(
        fdir.is_dir() && vpath.is_file(),
        "{} / {}",
        fdir.display(),
        vpath.display()
    );
    let a = openfoam::open(&fdir, &FoamOptions::default()).unwrap();
    let t = std::time::Instant::now();
    let b = vtk::open(&vpath, &VtkOptions::default()).unwrap();
    println!("{series}: mesh read in {:?}", t.elapsed());
    let (pa, pb) = (poly(&a.domain), poly(&b.domain));
    assert_eq!(pa.cell_count(), pb.cell_count());
    assert_eq!(pa.face_count(), pb.face_count());
    assert_eq!(pa.internal_face_count(), pb.internal_face_count());
    let mut worst_c = 0.0f64;
    for (ca, cb) in pa.cell_centres().iter().zip(pb.cell_centres()) {
        for k in 0..3 {
            worst_c = worst_c.max((ca[k] - cb[k]).abs());
        }
    }
    assert!(worst_c <= 1e-6, "cell centres differ by {worst_c} m");
    let mut worst_v = 0.0f64;
    for (va, vb) in pa.cell_volumes().iter().zip(pb.cell_volumes()) {
        worst_v = worst_v.max((va - vb).abs() / va);
    }
    assert!(worst_v <= 1e-9, "cell volumes differ by {worst_v} (relative)");
    let (sa, sb) = (&a.sources[0], &b.sources[0]);
    let mut worst = 0.0f64;
    let (mut compared, mut frames_compared) = (0, 0);
    for (j, &t) in sb.info().times.iter().enumerate() {
        let i = sa
            .info()
            .times
            .iter()
            .position(|&u| u == t)
            .expect("VTK time not in the OpenFOAM case");
        let tr = std::time::Instant::now();
        let (rb, yb) = split(sb.read(j).unwrap());
        let dt = tr.elapsed();
        let (ra, ya) = split(sa.read(i).unwrap());
        for (x, y) in ra.iter().zip(&rb).chain(ya.iter().zip(&yb)) {
            // Both are the solver's double rounded to f32: equal, or one f32 ulp apart.
            let d = (*x as f64 - *y as f64).abs();
            assert!(
                d <= f32::EPSILON as f64 * (x.abs() as f64) + 1e-44,
                "t = {t}: {x} vs {y}"
            );
            if *y != 0.0 {
                worst = worst.max(d / y.abs() as f64);
            }
            compared += 1;
        }
        println!("{series}: t = {t} s, VTK frame read in {dt:?}");
        frames_compared += 1;
    }
    println!(
        "{series}: {} cells, {compared} values compared, worst value difference {worst:.1e} (relative), \
         worst centre difference {worst_c:.1e} m, worst volume difference {worst_v:.1e}",
        pa.cell_count()
    );
    assert_eq!(frames_compared, frames, "{series}: VTK frames compared");
    assert_eq!(compared, 2 * frames * pa.cell_count(), "{series}: values compared");
    Some(vpath)
}

#[test]
fn coarse_openfoam_and_vtk_agree() {
    let Some(vpath) = compare("openfoam_1m", "vtk_1m/roomfire_1m.vtk.series", 6) else {
        return;
    };
    // The per-patch POLYDATA files name the VTK patches with OpenFOAM's face counts.
    let b = vtk::open(&vpath, &VtkOptions::default()).unwrap();
    let p = poly(&b.domain);
    let mut got: Vec<(String, u32)> = p.patches().iter().map(|q| (q.name.clone(), q.count)).collect();
    got.sort();
    let mut want = vec![
        ("doors".to_string(), 24),
        ("dropCeiling".to_string(), 210),
        ("walls".to_string(), 2924),
        ("windows".to_string(), 16),
    ];
    want.sort();
    assert_eq!(got, want, "warnings: {:?}", b.warnings);
    assert_eq!(b.sources[0].info().times, vec![0.0, 60.0, 120.0, 180.0, 240.0, 300.0]);
}

#[test]
fn production_openfoam_and_vtk_agree() {
    let Some(vpath) = compare("openfoam_0.5m", "vtk_0.5m/roomfire.vtk.series", 3) else {
        return;
    };
    // One unnamed all-patch boundary file: the boundary is one wall patch with OpenFOAM's
    // 12,708 boundary faces.
    let b = vtk::open(&vpath, &VtkOptions::default()).unwrap();
    let p = poly(&b.domain);
    let got: Vec<(String, u32)> = p.patches().iter().map(|q| (q.name.clone(), q.count)).collect();
    assert_eq!(got, vec![("boundary".to_string(), 12708)], "warnings: {:?}", b.warnings);
}
