//! Hostile CGNS input: the files of `testdata/bad/cgns` (made by `tools/make_cgns_variants.py`
//! from the libcgns fixtures: sizes past the limits, ids out of range, wrong ranges, NaN, missing
//! arrays, bad MIXED tags, bad offsets, structured and 2-D zones, a 2^31-value claim, not CGNS)
//! each give a clear error of the expected kind naming the file; truncations and flipped bytes
//! of the good fixtures never panic. Also the CGNS 3 layouts and a time series.
use sightline_field::SmokeFrame;
use sightline_input::{cgns, FieldOptions, InputError, Limits};
use std::path::{Path, PathBuf};

fn testdata(dir: &str, name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata")
        .join(dir)
        .join(name)
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Want {
    Malformed,
    Limit,
    Unsupported,
}

fn kind(e: &InputError) -> Option<Want> {
    match e {
        InputError::Malformed { .. } => Some(Want::Malformed),
        InputError::Limit { .. } => Some(Want::Limit),
        InputError::Unsupported { .. } => Some(Want::Unsupported),
        _ => None,
    }
}

fn ext() -> FieldOptions {
    FieldOptions {
        extinction: Some("EXT".into()),
        ..FieldOptions::default()
    }
}

#[test]
fn every_bad_file_gives_a_clear_error() {
    use Want::*;
    let table: &[(&str, Want, &str)] = &[
        ("zone_size_huge.cgns", Limit, "claims 1099511627776 vertices"),
        ("conn_out_of_range.cgns", Malformed, "refers to vertex 99"),
        ("range_wrong.cgns", Malformed, "32 entries for 5 elements of 8 nodes"),
        (
            "coord_nan.cgns",
            Malformed,
            "vertex 3 has a coordinate that is not finite",
        ),
        ("coord_missing.cgns", Malformed, "CoordinateZ"),
        (
            "cells_count_wrong.cgns",
            Malformed,
            "4 volume elements but its size says 5 cells",
        ),
        ("field_short.cgns", Malformed, "3 values for the zone's 4 cells"),
        ("mixed_bad_type.cgns", Malformed, "element 1 has type 99"),
        ("ngon_offsets_bad.cgns", Malformed, "offsets"),
        ("nface_bad_face.cgns", Malformed, "face 99 is not an NGON_n element"),
        ("structured.cgns", Unsupported, "zone 'box' is Structured"),
        ("base_2d.cgns", Unsupported, "a camera view needs a 3-D case"),
        (
            "bc_bad_element.cgns",
            Malformed,
            "BC 'walls' names element 23, which no section holds",
        ),
        ("coords_huge.cgns", Limit, "2147483648 values"),
        ("not_cgns.cgns", Malformed, "not a CGNS file"),
    ];
    for &(name, want, text) in table {
        let path = testdata("bad/cgns", name);
        let e = cgns::inspect(&path, &ext()).unwrap_err();
        let m = e.to_string();
        assert_eq!(kind(&e), Some(want), "{name}: {m}");
        assert!(m.contains(text), "{name}: '{m}' should say '{text}'");
        assert!(m.contains(name), "{name}: '{m}' should name the file");
        let bytes = std::fs::read(&path).unwrap();
        let e2 = cgns::parse_bytes(&path, bytes, &Limits::default()).unwrap_err();
        assert_eq!(kind(&e2), Some(want), "{name} from bytes: {e2}");
    }
    // NaN in a field: the case opens, the frame read names the cell.
    let case = cgns::open(&testdata("bad/cgns", "field_nan.cgns"), &ext()).unwrap();
    let e = case.sources[0].read(0).unwrap_err();
    assert!(
        e.to_string().contains("cell 2 has value NaN") && e.to_string().contains("field_nan.cgns"),
        "{e}"
    );
    // A field the optics need and the file lacks.
    let opts = FieldOptions {
        density: "rho".into(),
        soot_mass_fraction: "Yfuel".into(),
        ..FieldOptions::default()
    };
    let e = cgns::open(&testdata("cgns", "hexa.cgns"), &opts).unwrap_err();
    assert!(
        matches!(e, InputError::Request { .. }) && e.to_string().contains("Density, EXT, Ysoot"),
        "{e}"
    );
    // A budget too small for the mesh.
    let tight = FieldOptions {
        limits: Limits::default().with_memory_limit(2000),
        ..ext()
    };
    assert!(matches!(
        cgns::open(&testdata("cgns", "hexa.cgns"), &tight).unwrap_err(),
        InputError::Budget { .. }
    ));
}

#[test]
fn cgns_3_layouts_read_as_cgns_4() {
    for (v3, v4) in [("ngon_v3.cgns", "ngon.cgns"), ("mixed_v3.cgns", "mixed.cgns")] {
        let a = cgns::open(&testdata("cgns", v3), &ext()).unwrap();
        let b = cgns::open(&testdata("cgns", v4), &ext()).unwrap();
        assert_eq!(a.domain.cell_count(), b.domain.cell_count(), "{v3}");
        assert_eq!(a.sources[0].read(0).unwrap(), b.sources[0].read(0).unwrap(), "{v3}");
        let (sightline_field::Domain::Polyhedral(p), sightline_field::Domain::Polyhedral(q)) = (&a.domain, &b.domain)
        else {
            panic!()
        };
        assert_eq!(p.cell_volumes(), q.cell_volumes(), "{v3}");
    }
}

#[test]
fn a_time_series_has_its_times() {
    let (case, listing) = cgns::inspect(&testdata("cgns", "series.cgns"), &ext()).unwrap();
    assert_eq!(listing.times_s, vec![10.0, 20.0]);
    let src = &case.sources[0];
    assert_eq!(src.info().times, vec![10.0, 20.0]);
    assert_eq!(src.read(0).unwrap(), SmokeFrame::Extinction(vec![0.5, 1.0, 1.5, 2.0]));
    assert_eq!(src.read(1).unwrap(), SmokeFrame::Extinction(vec![1.0, 2.0, 3.0, 4.0]));
    assert!(src.read(2).is_err());
    let e = listing.fields.iter().find(|f| f.name == "EXT").unwrap();
    assert_eq!((e.values, e.min, e.max), (8, 0.5, 4.0));
}

#[test]
fn truncations_and_flipped_bytes_never_panic() {
    let limits = Limits::default().with_max_values(1 << 20).with_max_mesh_items(1 << 20);
    for name in ["hexa.cgns", "mixed.cgns", "ngon.cgns", "ngon_v3.cgns"] {
        let path = testdata("cgns", name);
        let bytes = std::fs::read(&path).unwrap();
        let mut errors = 0;
        for len in (0..bytes.len()).step_by(29) {
            if let Err(e) = cgns::parse_bytes(&path, bytes[..len].to_vec(), &limits) {
                assert!(e.to_string().contains(name), "{name} at {len}: {e}");
                errors += 1;
            }
        }
        assert!(errors > bytes.len() / 29 / 2, "{name}: {errors} errors");
        for i in (0..bytes.len()).step_by(17) {
            let mut b = bytes.clone();
            b[i] ^= if i % 2 == 0 { 0xff } else { 0x01 };
            let _ = cgns::parse_bytes(&path, b, &limits);
        }
    }
}
