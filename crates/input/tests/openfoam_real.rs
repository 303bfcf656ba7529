//! The OpenFOAM reader on the real room-fire runs in the shared data (`../shared/data/room_fire`
//! beside the repository; skipped with a reason when absent, an error under CI), checked against
//! numbers the solver itself reported (the case README) and the mesh's known geometry.
use sightline_field::{Domain, SmokeFrame, SurfaceClass};
use sightline_input::openfoam::{open, FoamOptions};

/// The case folder `room_fire/<name>`; a present folder without `constant/` is an error.
fn case(name: &str) -> Option<std::path::PathBuf> {
    let p = sightline_testkit::shared_data(&format!("room_fire/{name}"))?;
    assert!(p.join("constant").is_dir(), "{} has no constant/ folder", p.display());
    Some(p)
}

/// Soot mass in the room, Σ ρ Y V (kg).
fn soot_mass(domain: &Domain, frame: &SmokeFrame) -> f64 {
    let Domain::Polyhedral(p) = domain else {
        panic!("not polyhedral")
    };
    let SmokeFrame::DensityAndMassFraction { density, mass_fraction } = frame else {
        panic!("wrong quantity")
    };
    p.cell_volumes()
        .iter()
        .zip(density.iter().zip(mass_fraction))
        .map(|(v, (r, y))| v * *r as f64 * *y as f64)
        .sum()
}

#[test]
fn coarse_case_mesh_and_frames() {
    let Some(dir) = case("openfoam_1m") else { return };
    let c = open(&dir, &FoamOptions::default()).unwrap();
    let Domain::Polyhedral(p) = &c.domain else { panic!() };
    assert_eq!(p.cell_count(), 8910);
    assert_eq!(p.points().len(), 10571);
    assert_eq!(p.face_count(), 28317);
    assert_eq!(p.internal_face_count(), 25143);
    // Room minus the drop ceiling (90 cells of 1 m³): 8910 m³, to rounding.
    let vol: f64 = p.cell_volumes().iter().sum();
    assert!((vol - 8910.0).abs() < 1e-6, "{vol}");
    let names: Vec<(&str, SurfaceClass)> = p
        .patches()
        .iter()
        .map(|q| (q.name.as_str(), p.surfaces()[q.surface as usize].class))
        .collect();
    assert_eq!(
        names,
        vec![
            ("walls", SurfaceClass::Wall),
            ("dropCeiling", SurfaceClass::Wall),
            ("doors", SurfaceClass::Opening),
            ("windows", SurfaceClass::Opening)
        ]
    );
    let s = &c.sources[0];
    assert_eq!(s.info().times.len(), 61);
    assert_eq!(s.info().times[1], 5.0);
    assert_eq!(s.info().times[60], 300.0);
    let f0 = s.read(0).unwrap();
    let SmokeFrame::DensityAndMassFraction { density, mass_fraction } = &f0 else {
        panic!()
    };
    assert!(mass_fraction.iter().all(|&y| y == 0.0));
    // Hydrostatic air at 293.15 K: rho = p / (R T) between 1.2035 (floor) and 1.2021 (ceiling).
    assert!(
        density.iter().all(|&r| (1.19..1.21).contains(&r)),
        "{:?}",
        &density[..4]
    );
    let m300 = soot_mass(&c.domain, &s.read(60).unwrap());
    assert!(m300 > 0.5 && m300 < 1.7, "{m300}");
}

#[test]
fn production_case_soot_balance_matches_the_solver() {
    let Some(dir) = case("openfoam_0.5m") else { return };
    let t = std::time::Instant::now();
    let c = open(&dir, &FoamOptions::default()).unwrap();
    let t_mesh = t.elapsed();
    assert_eq!(c.domain.cell_count(), 71640);
    let s = &c.sources[0];
    assert_eq!(s.info().times.len(), 61);
    // The solver's roomContent function object (case README): 0.104 kg at 120 s, 1.477 kg at
    // 300 s. Values printed to 3 digits, so 0.5 % + half a digit.
    for (i, want) in [(24usize, 0.104), (60, 1.477)] {
        let t = std::time::Instant::now();
        let f = s.read(i).unwrap();
        let t_frame = t.elapsed();
        let m = soot_mass(&c.domain, &f);
        println!(
            "t = {} s: soot in room {m:.4} kg (solver {want}); mesh {t_mesh:?}, frame {t_frame:?}",
            s.info().times[i]
        );
        assert!((m - want).abs() < 0.005 * want + 0.0005, "{m} vs {want}");
    }
}
