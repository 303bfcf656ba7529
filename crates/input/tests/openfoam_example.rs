//! The shipped example's trimmed room fire (examples/room_fire/data) opens with the OpenFOAM
//! reader, has the 61 frames, and — where the shared data (`../shared/data` beside the
//! repository) hold the full run — agrees with it cell by cell to the 6 significant digits the
//! trimming keeps.
use sightline_field::{Domain, SmokeFrame};
use sightline_input::openfoam::{open, FoamOptions};
use std::path::Path;

fn example() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/room_fire/data")
}

fn split(f: SmokeFrame) -> (Vec<f32>, Vec<f32>) {
    match f {
        SmokeFrame::DensityAndMassFraction { density, mass_fraction } => (density, mass_fraction),
        other => panic!("unexpected quantity {:?}", other.quantity()),
    }
}

#[test]
fn example_data_opens() {
    let c = open(&example(), &FoamOptions::default()).unwrap();
    assert_eq!(c.domain.cell_count(), 8910);
    let Domain::Polyhedral(p) = &c.domain else { panic!() };
    let vol: f64 = p.cell_volumes().iter().sum();
    assert!((vol - 8910.0).abs() < 1e-6);
    let s = &c.sources[0];
    let want: Vec<f64> = (0..=60).map(|i| 5.0 * i as f64).collect();
    assert_eq!(s.info().times, want);
    assert!(c.warnings.is_empty(), "{:?}", c.warnings);
    // Smoke grows: the soot mass Σ ρ Y V increases from 0 at t = 0 over the run.
    let mass = |i| {
        let (r, y) = split(s.read(i).unwrap());
        p.cell_volumes()
            .iter()
            .zip(r.iter().zip(&y))
            .map(|(v, (r, y))| v * *r as f64 * *y as f64)
            .sum::<f64>()
    };
    let m: Vec<f64> = [0, 12, 24, 36, 48, 60].iter().map(|&i| mass(i)).collect();
    assert_eq!(m[0], 0.0);
    assert!(m.windows(2).all(|w| w[1] > w[0]), "{m:?}");
}

#[test]
fn example_data_matches_the_full_run() {
    let Some(full) = sightline_testkit::shared_data("room_fire/openfoam_1m") else {
        return;
    };
    let a = open(&example(), &FoamOptions::default()).unwrap();
    let b = open(&full, &FoamOptions::default()).unwrap();
    assert_eq!(a.domain, b.domain);
    let (sa, sb) = (&a.sources[0], &b.sources[0]);
    assert_eq!(sa.info().times, sb.info().times);
    let mut worst = 0.0f64;
    let mut frames = 0;
    for i in 0..sa.info().times.len() {
        let (ra, ya) = split(sa.read(i).unwrap());
        let (rb, yb) = split(sb.read(i).unwrap());
        for (x, y) in ra.iter().zip(&rb).chain(ya.iter().zip(&yb)) {
            let (x, y) = (*x as f64, *y as f64);
            // 6 significant digits: |x - y| <= 5e-6 |y|, plus f32 rounding of both; below the
            // smallest normal f32 (1.2e-38, subnormal Ysoot far from the fire) f32 keeps fewer
            // digits, hence the absolute 1e-37.
            assert!((x - y).abs() <= 5.2e-6 * y.abs() + 1e-37, "frame {i}: {x} vs {y}");
            if y.abs() > 1e-30 {
                worst = worst.max((x - y).abs() / y.abs());
            }
        }
        frames += 1;
    }
    println!("largest relative difference, trimmed vs full, all {frames} frames: {worst:.2e}");
    assert_eq!(frames, 61);
}
