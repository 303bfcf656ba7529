//! Hostile Fluent CFF input: the files of `testdata/bad/cff` (made by
//! `tools/make_cff_fixtures.py` from the box case: wrong counts, ids out of range, NaN, missing
//! datasets, datasets claiming 2^31 values) each give a clear error of the expected kind naming
//! the file; truncations at many lengths and flipped bytes of the box and of the real room case
//! never panic.
use sightline_input::{cff, FieldOptions, InputError, Limits};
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
    Request,
}

fn kind(e: &InputError) -> Option<Want> {
    match e {
        InputError::Malformed { .. } => Some(Want::Malformed),
        InputError::Limit { .. } => Some(Want::Limit),
        InputError::Request { .. } => Some(Want::Request),
        _ => None,
    }
}

#[test]
fn every_bad_case_file_gives_a_clear_error() {
    use Want::*;
    let table: &[(&str, Want, &str)] = &[
        ("node_count_huge.cas.h5", Limit, "nodeCount"),
        ("cell_count_small.cas.h5", Malformed, "names cell 4, not within 1..3"),
        ("dimension_4.cas.h5", Malformed, "dimension is 4"),
        ("c0_out_of_range.cas.h5", Malformed, "face 4 names cell 99"),
        (
            "node_nan.cas.h5",
            Malformed,
            "node 2 has a coordinate that is not finite",
        ),
        (
            "nnodes_wrong.cas.h5",
            Malformed,
            "node ids where the node counts add up to 85",
        ),
        ("c0_missing.cas.h5", Malformed, "/meshes/1/faces/c0"),
        ("zones_overlap.cas.h5", Malformed, "face 3 is in two face zones"),
        (
            "interior_one_sided.cas.h5",
            Malformed,
            "face 4 is in interior zone 'interior' but has a cell on one side only",
        ),
        ("coords_huge.cas.h5", Limit, "2147483648 values"),
        ("not_hdf5.cas.h5", Malformed, "not an HDF5 file"),
    ];
    for &(name, want, text) in table {
        let path = testdata("bad/cff", name);
        let e = cff::inspect(&path, &FieldOptions::default()).unwrap_err();
        let m = e.to_string();
        assert_eq!(kind(&e), Some(want), "{name}: {m}");
        assert!(m.contains(text), "{name}: '{m}' should say '{text}'");
        assert!(m.contains(name), "{name}: '{m}' should name the file");
        // The same from bytes.
        let bytes = std::fs::read(&path).unwrap();
        let e2 = cff::parse_case_bytes(&path, bytes, &Limits::default()).unwrap_err();
        assert_eq!(kind(&e2), Some(want), "{name} from bytes: {e2}");
    }
}

#[test]
fn every_bad_data_file_gives_a_clear_error() {
    use Want::*;
    let table: &[(&str, Want, &str)] = &[
        ("density_nan.dat.h5", Malformed, "cell 2 has value NaN"),
        ("density_short.dat.h5", Malformed, "ids 1..4 but 3 items stored"),
        ("density_huge.dat.h5", Malformed, "ids 1..4 but 2147483648 items stored"),
        ("no_results.dat.h5", Malformed, "/results/1/phase-1/cells"),
    ];
    for &(name, want, text) in table {
        let path = testdata("bad/cff", name);
        let bytes = std::fs::read(&path).unwrap();
        let e = cff::parse_data_bytes(&path, bytes, 4, &Limits::default()).unwrap_err();
        let m = e.to_string();
        assert_eq!(kind(&e), Some(want), "{name}: {m}");
        assert!(
            m.contains(text) && m.contains(name),
            "{name}: '{m}' should say '{text}'"
        );
    }
}

/// A copy of the box case with `dat` as its data file, in a fresh folder.
fn box_with(dat: &Path, tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sightline-cff-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(testdata("cff", "box.cas.h5"), dir.join("b.cas.h5")).unwrap();
    std::fs::copy(dat, dir.join("b.dat.h5")).unwrap();
    dir.join("b.cas.h5")
}

#[test]
fn bad_data_through_the_case() {
    let names = FieldOptions {
        density: "SV_DENSITY".into(),
        soot_mass_fraction: "SV_YSOOT".into(),
        ..FieldOptions::default()
    };
    // A missing field the optics need: a request error listing what the file has.
    let cas = box_with(&testdata("bad/cff", "ysoot_missing.dat.h5"), "missing");
    let e = cff::open(&cas, &names).unwrap_err();
    let m = e.to_string();
    assert_eq!(kind(&e), Some(Want::Request), "{m}");
    assert!(
        m.contains("SV_YSOOT") && m.contains("SV_DENSITY, SV_EXT, SV_VEL"),
        "{m}"
    );
    // NaN density: the case opens, the frame read fails naming the cell and the file.
    let cas = box_with(&testdata("bad/cff", "density_nan.dat.h5"), "nan");
    let case = cff::open(&cas, &names).unwrap();
    let e = case.sources[0].read(0).unwrap_err();
    assert!(
        e.to_string().contains("cell 2 has value NaN") && e.to_string().contains("b.dat.h5"),
        "{e}"
    );
    assert!(case.sources[0].read(1).is_err(), "one frame only");
    // A vector field is not a scalar.
    let vel = FieldOptions {
        extinction: Some("SV_VEL".into()),
        ..FieldOptions::default()
    };
    let case = cff::open(&testdata("cff", "box.cas.h5"), &vel).unwrap();
    let e = case.sources[0].read(0).unwrap_err();
    assert!(e.to_string().contains("3 components"), "{e}");
    // A data file without its case file.
    let lone = std::env::temp_dir().join(format!("sightline-cff-{}-lone.dat.h5", std::process::id()));
    std::fs::copy(testdata("cff", "box.dat.h5"), &lone).unwrap();
    let e = cff::open(&lone, &names).unwrap_err();
    assert!(
        matches!(e, InputError::Missing { .. }) && e.to_string().contains("lone.cas.h5"),
        "{e}"
    );
    // A memory budget too small for the mesh.
    let tight = FieldOptions {
        limits: Limits::default().with_memory_limit(4000),
        ..names.clone()
    };
    let e = cff::open(&testdata("cff", "box.cas.h5"), &tight).unwrap_err();
    assert!(matches!(e, InputError::Budget { .. }), "{e}");
}

#[test]
fn the_box_reads_as_built() {
    let opts = FieldOptions {
        extinction: Some("SV_EXT".into()),
        ..FieldOptions::default()
    };
    let (case, listing) = cff::inspect(&testdata("cff", "box.cas.h5"), &opts).unwrap();
    assert_eq!(case.domain.cell_count(), 4);
    assert_eq!(listing.times_s, vec![42.0]);
    let sightline_field::Domain::Polyhedral(p) = &case.domain else {
        panic!()
    };
    assert!(
        p.cell_volumes().iter().all(|v| (v - 1.0).abs() < 1e-12),
        "{:?}",
        p.cell_volumes()
    );
    let c = p.cell_centres()[3];
    assert!(
        (c[0] - 3.5).abs() + (c[1] - 0.5).abs() + (c[2] - 0.5).abs() < 1e-12,
        "{c:?}"
    );
    let src = &case.sources[0];
    assert_eq!(src.info().times, vec![42.0]);
    assert_eq!(
        src.read(0).unwrap(),
        sightline_field::SmokeFrame::Extinction(vec![0.5, 1.0, 1.5, 2.0])
    );
    // rho finds SV_DENSITY; Ysoot finds SV_YSOOT.
    assert_eq!(case.sources[1].info().label, "SV_DENSITY*SV_YSOOT");
    let vel = listing.fields.iter().find(|f| f.name == "SV_VEL").unwrap();
    assert_eq!((vel.components, vel.min, vel.max), (3, 0.0, 11.0));
}

fn no_panic_prefixes(
    path: &Path,
    bytes: &[u8],
    step: usize,
    parse: &dyn Fn(Vec<u8>) -> Result<(), InputError>,
) -> usize {
    let mut errors = 0;
    let mut len = 0;
    while len < bytes.len() {
        if let Err(e) = parse(bytes[..len].to_vec()) {
            let m = e.to_string();
            let name = path.file_name().unwrap().to_string_lossy();
            assert!(m.contains(&*name), "truncated at {len}: '{m}' should name the file");
            errors += 1;
        }
        len += step;
    }
    errors
}

#[test]
fn truncations_never_panic() {
    let limits = Limits::default();
    for (name, step) in [("box.cas.h5", 7), ("room.cas.h5", 1601)] {
        let path = testdata("cff", name);
        let bytes = std::fs::read(&path).unwrap();
        let errors = no_panic_prefixes(&path, &bytes, step, &|b| {
            cff::parse_case_bytes(&path, b, &limits).map(|_| ())
        });
        // A prefix without the mesh's data cannot hold a mesh (the rest of the file is the
        // solver's settings).
        assert!(errors >= (bytes.len() / 4).min(8192) / step, "{name}: {errors} errors");
    }
    for (name, cells, step) in [("box.dat.h5", 4, 5), ("room.dat.h5", 4338, 1301)] {
        let path = testdata("cff", name);
        let bytes = std::fs::read(&path).unwrap();
        no_panic_prefixes(&path, &bytes, step, &|b| {
            cff::parse_data_bytes(&path, b, cells, &limits).map(|_| ())
        });
    }
}

#[test]
fn flipped_bytes_never_panic() {
    let limits = Limits::default().with_max_values(1 << 20).with_max_mesh_items(1 << 20);
    for name in ["box.cas.h5", "box.dat.h5"] {
        let path = testdata("cff", name);
        let bytes = std::fs::read(&path).unwrap();
        for i in (0..bytes.len()).step_by(3) {
            let mut b = bytes.clone();
            b[i] ^= [0xff, 0x01, 0x80][i % 3];
            if name.contains("cas") {
                let _ = cff::parse_case_bytes(&path, b, &limits);
            } else {
                let _ = cff::parse_data_bytes(&path, b, 4, &limits);
            }
        }
    }
}
