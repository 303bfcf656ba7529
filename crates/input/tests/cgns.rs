//! CGNS/HDF5: the fixtures of `testdata/cgns`, written by the CGNS library itself
//! (`tools/make_cgns_fixtures.c`, libcgns 3.4 with CGNS 4 element offsets), read with the counts,
//! volumes and field sums that VTK's `vtkCGNSReader` gives for them (`tools/cgns_reference.py`,
//! VTK 9.7.2: 4, 16, 4, 4 cells, total volume 4 m³ each; EXT sums 5.0, 25.5, 5.0, 5.0), the
//! boundary conditions as patches, and the ADF container refused with the conversion to use.
use sightline_field::{Domain, SmokeFrame};
use sightline_input::{cgns, FieldOptions, InputError, Limits};
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/cgns")
        .join(name)
}

fn ext_options() -> FieldOptions {
    FieldOptions {
        extinction: Some("EXT".into()),
        ..FieldOptions::default()
    }
}

/// (file, cells, EXT sum, Ysoot sum) from tools/cgns_reference.py.
const VTK: &[(&str, usize, f64, f64)] = &[
    ("hexa.cgns", 4, 5.0, 0.1),
    ("mixed.cgns", 16, 25.5, 0.51),
    ("ngon.cgns", 4, 5.0, 0.1),
    ("two_zones.cgns", 4, 5.0, 0.1),
];

#[test]
fn fixtures_match_vtk() {
    for &(name, cells, ext_sum, ysoot_sum) in VTK {
        let (case, listing) = cgns::inspect(&fixture(name), &ext_options()).unwrap();
        assert_eq!(case.domain.cell_count(), cells, "{name}");
        let Domain::Polyhedral(p) = &case.domain else { panic!() };
        let volume: f64 = p.cell_volumes().iter().sum();
        assert!((volume - 4.0).abs() < 1e-12, "{name}: volume {volume}");
        assert!(p.cell_volumes().iter().all(|&v| v > 0.0), "{name}");
        // Every cell of cube i holds EXT = 0.5 (i + 1): the cube is where its centre lies.
        let SmokeFrame::Extinction(ext) = case.sources[0].read(0).unwrap() else {
            panic!()
        };
        for (c, &k) in ext.iter().enumerate() {
            let cube = p.cell_centres()[c][0].floor();
            assert_eq!(k as f64, 0.5 * (cube + 1.0), "{name}: cell {c}");
        }
        let sum: f64 = ext.iter().map(|&x| x as f64).sum();
        assert!((sum - ext_sum).abs() < 1e-9, "{name}: {sum}");
        let y = listing.fields.iter().find(|f| f.name == "Ysoot").unwrap();
        assert_eq!((y.values as usize, y.min, y.max), (cells, 0.01, 0.04), "{name}");
        let sums = [("Density", 1.2 * cells as f64), ("Ysoot", ysoot_sum)];
        for (field, want) in sums {
            let opts = FieldOptions {
                soot_density: Some(field.into()),
                ..FieldOptions::default()
            };
            let case = cgns::open(&fixture(name), &opts).unwrap();
            let SmokeFrame::SootDensity(v) = case.sources[0].read(0).unwrap() else {
                panic!()
            };
            let s: f64 = v.iter().map(|&x| x as f64).sum();
            assert!((s - want).abs() < 1e-6, "{name} {field}: {s} vs {want}");
        }
        // rho finds SIDS Density, Ysoot as written.
        assert!(case.sources.iter().any(|s| s.info().label == "Density*Ysoot"), "{name}");
        assert_eq!(listing.times_s, vec![0.0]);
    }
}

#[test]
fn boundary_conditions_become_patches() {
    let patches = |name: &str| {
        let case = cgns::open(&fixture(name), &ext_options()).unwrap();
        let Domain::Polyhedral(p) = &case.domain else { panic!() };
        let v: Vec<(String, String, u32, &'static str)> = p
            .patches()
            .iter()
            .map(|pa| {
                (
                    pa.name.clone(),
                    pa.kind.clone(),
                    pa.count,
                    p.surfaces()[pa.surface as usize].class.name(),
                )
            })
            .collect();
        (v, p.internal_face_count())
    };
    let s = |a: &str, b: &str, n: u32, c: &'static str| (a.to_string(), b.to_string(), n, c);
    assert_eq!(
        patches("hexa.cgns"),
        (
            vec![s("ends", "BCOutflow", 2, "opening"), s("walls", "BCWall", 16, "wall")],
            3
        )
    );
    // Two zones: the nodes on x = 2 are merged, so the faces there are internal.
    assert_eq!(
        patches("two_zones.cgns"),
        (
            vec![
                s("left/ends", "BCOutflow", 1, "opening"),
                s("left/walls", "BCWall", 8, "wall"),
                s("right/ends", "BCOutflow", 1, "opening"),
                s("right/walls", "BCWall", 8, "wall"),
            ],
            3
        )
    );
    // No boundary sections: every boundary face is the wall 'boundary'.
    let (p, internal) = patches("mixed.cgns");
    assert_eq!((p.len(), p[0].0.as_str(), p[0].3), (1, "boundary", "wall"));
    // The 18 unit squares of the box's outside, in pieces: cube 0 (hexahedron) 5, cube 1 (two
    // prisms: y-faces split in two) 6, cube 2 (pyramids) 4, cube 3 (the end split in two) 6.
    assert_eq!(p[0].2, 5 + 6 + 4 + 6, "{p:?}");
    assert!(internal > 0);
    let (p, internal) = patches("ngon.cgns");
    assert_eq!((p.len(), p[0].2, internal), (1, 18, 3));
}

#[test]
fn adf_files_are_refused_with_the_conversion() {
    let e = cgns::open(&fixture("hexa_adf.cgns"), &FieldOptions::default()).unwrap_err();
    let m = e.to_string();
    assert!(matches!(e, InputError::Unsupported { .. }), "{m}");
    assert!(
        m.contains("ADF") && m.contains("adf2hdf") && m.contains("cgns-convert") && m.contains("hexa_adf.cgns"),
        "{m}"
    );
    let bytes = std::fs::read(fixture("hexa_adf.cgns")).unwrap();
    assert!(cgns::parse_bytes(Path::new("x.cgns"), bytes, &Limits::default()).is_err());
}

#[test]
fn listing_names_zones_and_sections() {
    let (_, l) = cgns::inspect(&fixture("ngon.cgns"), &FieldOptions::default()).unwrap();
    let z: Vec<(&str, &str, u64)> = l
        .zones
        .iter()
        .map(|z| (z.name.as_str(), z.kind.as_str(), z.count))
        .collect();
    assert_eq!(
        z,
        vec![
            ("box", "Unstructured", 4),
            ("box/cells", "NFACE_n", 4),
            ("box/faces", "NGON_n", 21)
        ]
    );
    let (_, l) = cgns::inspect(&fixture("mixed.cgns"), &FieldOptions::default()).unwrap();
    assert_eq!(l.zones[1].kind, "MIXED");
    let names: Vec<&str> = l.fields.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["Density", "EXT", "Ysoot"]);
}
