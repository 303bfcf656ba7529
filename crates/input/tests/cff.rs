//! Fluent CFF (`.cas.h5` + `.dat.h5`): the real 2-D room case from VTK's test data, checked
//! against VTK's own reader, and the generated 3-D box (`tools/make_cff_box.py`) against its
//! analytic construction.
//!
//! The reference numbers of the room case were printed by `tools/cff_reference.py`
//! (`vtkFLUENTCFFReader`, VTK 9.7.2, pip `vtk`), an independent implementation:
//! 4338 cells, 4565 points, total cell area 8.800000190734863 m², and the ranges below.
use sightline_input::{cff, FieldOptions, InputError, Limits};
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/cff")
        .join(name)
}

/// (name, min, max, sum) of the scalar cell arrays, as `tools/cff_reference.py` printed them.
const VTK_ROOM: &[(&str, f64, f64, f64)] = &[
    ("SV_D", 0.0009997687302529812, 50.610313415527344, 6416.216729214997),
    ("SV_DENSITY", 1.2262225151062012, 1.2472254037857056, 5383.582115530968),
    ("SV_DPM_PARTITION", 0.0, 0.0, 0.0),
    ("SV_H", -15085.8740234375, -10215.7841796875, -59430438.13574219),
    ("SV_K", 0.001269119093194604, 1.8499001264572144, 656.5482688437914),
    (
        "SV_MU_LAM",
        1.7894000848173164e-05,
        1.7894000848173164e-05,
        0.07762417567937518,
    ),
    (
        "SV_MU_T",
        0.00010099948121933267,
        0.021393876522779465,
        16.438217063805496,
    ),
    ("SV_P", -31.612628936767578, 44.53117752075195, 133146.21919766432),
    ("SV_T", 283.1479187011719, 287.99945068359375, 1234298.4618225098),
    ("SV_U", -7.624338150024414, 4.4533891677856445, 374.9636615662821),
    ("SV_V", -5.492946624755859, 8.702373504638672, -201.73979949153727),
];

#[test]
fn room_counts_and_ranges_match_vtk() {
    let (case, listing) = cff::inspect(&fixture("room.cas.h5"), &FieldOptions::default()).unwrap();
    assert_eq!(listing.dimension, 2);
    assert_eq!(case.domain.cell_count(), 4338);
    let sightline_field::Domain::Polyhedral(p) = &case.domain else {
        panic!("a polyhedral domain")
    };
    // Extruded by 1 m: twice the 4565 nodes, volume = VTK's total cell area × 1 m.
    assert_eq!(p.points().len(), 2 * 4565);
    let volume: f64 = p.cell_volumes().iter().sum();
    assert!((volume - 8.800000190734863).abs() < 1e-6, "volume {volume}");
    assert!(p.cell_volumes().iter().all(|&v| v > 0.0));
    // Zones as the file names them.
    let names: Vec<(&str, &str, u64)> = listing
        .zones
        .iter()
        .map(|z| (z.name.as_str(), z.kind.as_str(), z.count))
        .collect();
    assert_eq!(
        names,
        vec![
            ("fluid", "fluid", 4338),
            ("interior", "interior", 20),
            ("wall-4", "wall", 232),
            ("wall-5", "wall", 100),
            ("wall-6", "wall", 100),
            ("inlet", "velocity-inlet", 10),
            ("outlet", "pressure-outlet", 10),
            ("default-interior", "interior", 8430),
        ]
    );
    // Every boundary face zone is a patch; walls stop rays, inlet and outlet are openings.
    let patches: Vec<(&str, u32, &str)> = p
        .patches()
        .iter()
        .map(|pa| {
            (
                pa.name.as_str(),
                pa.count,
                p.surfaces()[pa.surface as usize].class.name(),
            )
        })
        .collect();
    assert_eq!(
        &patches[..5],
        &[
            ("wall-4", 232, "wall"),
            ("wall-5", 100, "wall"),
            ("wall-6", 100, "wall"),
            ("inlet", 10, "opening"),
            ("outlet", 10, "opening"),
        ]
    );
    assert_eq!(p.internal_face_count(), 20 + 8430);
    // Fields and ranges: VTK's numbers, exactly (f32 values widened to f64).
    for &(name, min, max, _) in VTK_ROOM {
        let f = listing
            .fields
            .iter()
            .find(|f| f.name == name)
            .unwrap_or_else(|| panic!("{name}"));
        assert_eq!((f.components, f.values), (1, 4338), "{name}");
        assert_eq!((f.min, f.max), (min, max), "{name}");
        assert!(f.finite);
    }
    let bf = listing.fields.iter().find(|f| f.name == "SV_BF_V").unwrap();
    assert_eq!((bf.components, bf.values), (2, 2 * 4338));
    assert_eq!(listing.fields.len(), VTK_ROOM.len() + 1);
    assert_eq!(listing.times_s, vec![0.0]);
    // The default smoke fields are not there: inspection says so and goes on.
    assert!(case.sources.is_empty());
    assert!(
        case.warnings.iter().any(|w| w.contains("2-D case")),
        "{:?}",
        case.warnings
    );
}

#[test]
fn room_field_sums_match_vtk() {
    // A named density source reads every cell in Fluent's order: the sum is VTK's.
    for &(name, _, _, sum) in VTK_ROOM {
        let opts = FieldOptions {
            soot_density: Some(name.to_string()),
            ..FieldOptions::default()
        };
        let (case, _) = cff::inspect(&fixture("room.cas.h5"), &opts).unwrap();
        let src = &case.sources[0];
        assert_eq!(src.info().label, name);
        let sightline_field::SmokeFrame::SootDensity(v) = src.read(0).unwrap() else {
            panic!("soot density")
        };
        let s: f64 = v.iter().map(|&x| x as f64).sum();
        assert!((s - sum).abs() <= 1e-9 * sum.abs().max(1.0), "{name}: {s} vs {sum}");
    }
}

#[test]
fn a_2d_case_is_not_rendered() {
    let e = cff::open(&fixture("room.cas.h5"), &FieldOptions::default()).unwrap_err();
    let m = e.to_string();
    assert!(matches!(e, InputError::Unsupported { .. }), "{m}");
    assert!(
        m.contains("2-D") && m.contains("3-D case") && m.contains("room.cas.h5"),
        "{m}"
    );
    // Through the data file too.
    let e = cff::open(&fixture("room.dat.h5"), &FieldOptions::default()).unwrap_err();
    assert!(e.to_string().contains("3-D case"), "{e}");
}

#[test]
fn room_parses_from_bytes() {
    let bytes = std::fs::read(fixture("room.cas.h5")).unwrap();
    let (cells, faces) = cff::parse_case_bytes(Path::new("room.cas.h5"), bytes, &Limits::default()).unwrap();
    // 8902 edge faces, plus the two caps of each cell.
    assert_eq!((cells, faces), (4338, 8902 + 2 * 4338));
    let bytes = std::fs::read(fixture("room.dat.h5")).unwrap();
    let fields = cff::parse_data_bytes(Path::new("room.dat.h5"), bytes, 4338, &Limits::default()).unwrap();
    assert_eq!(fields.len(), 12);
}
