//! The OpenFOAM reader on a hand-written two-hexahedron case (testdata/openfoam/two_hex), in
//! ASCII as committed and rewritten by this test in binary (label 32/64, scalar 32/64, LSB and
//! MSB), as faceCompactList, and gzipped. Truth: the hand-made geometry (cell centres, unit
//! volumes, outward normals) and the values written in the files.
use sightline_field::{Domain, PolyMesh, SmokeFrame, SurfaceClass};
use sightline_input::openfoam::{open, parse_field_bytes, FoamOptions};
use sightline_input::{InputError, Limits};
use std::io::Write;
use std::path::{Path, PathBuf};

fn tiny() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/openfoam/two_hex")
}

fn poly(d: &Domain) -> &PolyMesh {
    match d {
        Domain::Polyhedral(p) => p,
        _ => panic!("expected a polyhedral domain"),
    }
}

fn check_geometry(p: &PolyMesh) {
    assert_eq!(p.cell_count(), 2);
    assert_eq!(p.face_count(), 11);
    assert_eq!(p.internal_face_count(), 1);
    assert_eq!(p.owner()[0], 0);
    assert_eq!(p.neighbour(), &[1]);
    let c = p.cell_centres();
    for (got, want) in c.iter().zip([[0.5, 0.5, 0.5], [1.5, 0.5, 0.5]]) {
        for k in 0..3 {
            assert!((got[k] - want[k]).abs() < 1e-12, "{got:?} vs {want:?}");
        }
    }
    for v in p.cell_volumes() {
        assert!((v - 1.0).abs() < 1e-12);
    }
    // Every face's area vector points out of its owner, unit area.
    for f in 0..p.face_count() {
        let (fc, a) = p.face_centre_and_area(f);
        let o = c[p.owner()[f] as usize];
        let out: f64 = (0..3).map(|k| (fc[k] - o[k]) * a[k]).sum();
        assert!((out - 0.5).abs() < 1e-12, "face {f}: (fc - cc)·A = {out}");
    }
    let (_, a0) = p.face_centre_and_area(0);
    assert_eq!(a0, [1.0, 0.0, 0.0]);
}

#[test]
fn ascii_two_hex_case() {
    let c = open(&tiny(), &FoamOptions::default()).unwrap();
    let p = poly(&c.domain);
    check_geometry(p);
    let classes: Vec<_> = p
        .patches()
        .iter()
        .map(|q| (q.name.clone(), q.kind.clone(), p.surfaces()[q.surface as usize].class))
        .collect();
    assert_eq!(
        classes,
        vec![
            ("walls".to_string(), "wall".to_string(), SurfaceClass::Wall),
            ("inlet".to_string(), "patch".to_string(), SurfaceClass::Opening),
            ("outlet".to_string(), "patch".to_string(), SurfaceClass::Opening),
        ]
    );
    assert_eq!(c.sources.len(), 1);
    let s = &c.sources[0];
    assert_eq!(s.info().times, vec![0.0, 1.5]);
    assert_eq!(s.info().label, "rho*Ysoot");
    assert!(
        c.warnings.iter().any(|w| w.contains("time(s) 2 lack")),
        "{:?}",
        c.warnings
    );
    assert_eq!(
        s.read(0).unwrap(),
        SmokeFrame::DensityAndMassFraction {
            density: vec![1.2, 1.2],
            mass_fraction: vec![0.001, 0.002]
        }
    );
    assert_eq!(
        s.read(1).unwrap(),
        SmokeFrame::DensityAndMassFraction {
            density: vec![1.1, 1.1],
            mass_fraction: vec![0.25, 0.5]
        }
    );
    assert!(matches!(s.read(2), Err(InputError::Request { .. })));
}

#[test]
fn patch_overrides_and_named_fields() {
    let mut o = FoamOptions {
        patch_classes: vec![("inlet".into(), SurfaceClass::Wall)],
        ..Default::default()
    };
    let c = open(&tiny(), &o).unwrap();
    let p = poly(&c.domain);
    assert_eq!(p.surfaces()[p.patches()[1].surface as usize].class, SurfaceClass::Wall);
    assert_eq!(
        p.surfaces()[p.patches()[2].surface as usize].class,
        SurfaceClass::Opening
    );
    o.patch_classes = vec![("roof".into(), SurfaceClass::Opening)];
    match open(&tiny(), &o) {
        Err(InputError::Request { message }) => assert!(
            message.contains("roof") && message.contains("walls, inlet, outlet"),
            "{message}"
        ),
        other => panic!("expected a Request error, got {other:?}"),
    }
    // A field named as the soot density becomes the first source.
    let o = FoamOptions {
        soot_density: Some("Ysoot".into()),
        ..Default::default()
    };
    let c = open(&tiny(), &o).unwrap();
    assert_eq!(c.sources.len(), 2);
    assert_eq!(c.sources[0].read(1).unwrap(), SmokeFrame::SootDensity(vec![0.25, 0.5]));
    // Naming a field no time holds is the caller's error, with what exists.
    let o = FoamOptions {
        extinction: Some("K".into()),
        ..Default::default()
    };
    match open(&tiny(), &o) {
        Err(InputError::Request { message }) => assert!(message.contains("K") && message.contains("rho"), "{message}"),
        other => panic!("expected a Request error, got {other:?}"),
    }
    let o = FoamOptions {
        density: "rhoX".into(),
        ..Default::default()
    };
    assert!(matches!(open(&tiny(), &o), Err(InputError::Request { .. })));
}

#[test]
fn vector_field() {
    let data = std::fs::read(tiny().join("1.5/U")).unwrap();
    let f = parse_field_bytes(Path::new("U"), data.clone(), 2, 3, &Limits::default()).unwrap();
    assert_eq!(f.comps, 3);
    assert_eq!(f.values, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    // Asking for a scalar from a vector field is an error naming the class.
    let e = parse_field_bytes(Path::new("U"), data, 2, 1, &Limits::default()).unwrap_err();
    assert!(e.to_string().contains("volVectorField"), "{e}");
}

// ---- binary rewrite of the same case --------------------------------------------------------

#[derive(Clone, Copy)]
struct Arch {
    label64: bool,
    scalar32: bool,
    msb: bool,
    gz: bool,
    compact: bool,
}

impl Arch {
    fn header(&self, class: &str, object: &str) -> Vec<u8> {
        format!(
            "FoamFile\n{{\n    version 2.0;\n    format binary;\n    class {class};\n    arch \"{};label={};scalar={}\";\n    object {object};\n}}\n\n",
            if self.msb { "MSB" } else { "LSB" },
            if self.label64 { 64 } else { 32 },
            if self.scalar32 { 32 } else { 64 }
        )
        .into_bytes()
    }
    fn label(&self, v: i64, out: &mut Vec<u8>) {
        match (self.label64, self.msb) {
            (true, true) => out.extend_from_slice(&v.to_be_bytes()),
            (true, false) => out.extend_from_slice(&v.to_le_bytes()),
            (false, true) => out.extend_from_slice(&(v as i32).to_be_bytes()),
            (false, false) => out.extend_from_slice(&(v as i32).to_le_bytes()),
        }
    }
    fn scalar(&self, v: f64, out: &mut Vec<u8>) {
        match (self.scalar32, self.msb) {
            (true, true) => out.extend_from_slice(&(v as f32).to_be_bytes()),
            (true, false) => out.extend_from_slice(&(v as f32).to_le_bytes()),
            (false, true) => out.extend_from_slice(&v.to_be_bytes()),
            (false, false) => out.extend_from_slice(&v.to_le_bytes()),
        }
    }
    fn labels(&self, v: &[i64], out: &mut Vec<u8>) {
        out.extend_from_slice(format!("{}\n(", v.len()).as_bytes());
        for &x in v {
            self.label(x, out);
        }
        out.extend_from_slice(b")\n");
    }
    fn write(&self, path: &Path, body: Vec<u8>) {
        if self.gz {
            let f = std::fs::File::create(path.with_extension("gz")).unwrap();
            let mut e = flate2::write::GzEncoder::new(f, flate2::Compression::default());
            e.write_all(&body).unwrap();
            e.finish().unwrap();
        } else {
            std::fs::write(path, body).unwrap();
        }
    }
}

fn write_binary_case(dir: &Path, a: Arch) {
    let _ = std::fs::remove_dir_all(dir);
    let pm = dir.join("constant/polyMesh");
    std::fs::create_dir_all(&pm).unwrap();
    std::fs::create_dir_all(dir.join("1.5")).unwrap();
    let src = tiny();
    // points
    let mut b = a.header("vectorField", "points");
    b.extend_from_slice(b"12\n(");
    for z in [0.0, 1.0] {
        for y in [0.0, 1.0] {
            for x in [0.0, 1.0, 2.0] {
                for v in [x, y, z] {
                    a.scalar(v, &mut b);
                }
            }
        }
    }
    b.extend_from_slice(b")\n");
    a.write(&pm.join(if a.gz { "points.gz" } else { "points" }), b);
    // faces, from the ASCII file
    let text = std::fs::read_to_string(src.join("constant/polyMesh/faces")).unwrap();
    let faces: Vec<Vec<i64>> = text
        .lines()
        .filter(|l| l.starts_with("4("))
        .map(|l| {
            l[2..l.len() - 1]
                .split_whitespace()
                .map(|x| x.parse().unwrap())
                .collect()
        })
        .collect();
    assert_eq!(faces.len(), 11);
    let mut b = a.header(if a.compact { "faceCompactList" } else { "faceList" }, "faces");
    if a.compact {
        let offs: Vec<i64> = (0..=faces.len() as i64).map(|i| 4 * i).collect();
        a.labels(&offs, &mut b);
        a.labels(&faces.concat(), &mut b);
    } else {
        b.extend_from_slice(b"11\n(\n");
        for f in &faces {
            a.labels(f, &mut b);
        }
        b.extend_from_slice(b")\n");
    }
    a.write(&pm.join(if a.gz { "faces.gz" } else { "faces" }), b);
    let mut b = a.header("labelList", "owner");
    a.labels(&[0, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1], &mut b);
    a.write(&pm.join(if a.gz { "owner.gz" } else { "owner" }), b);
    let mut b = a.header("labelList", "neighbour");
    a.labels(&[1], &mut b);
    a.write(&pm.join(if a.gz { "neighbour.gz" } else { "neighbour" }), b);
    // boundary: text even in binary files, as OpenFOAM writes it
    let text = std::fs::read_to_string(src.join("constant/polyMesh/boundary")).unwrap();
    let body = text.replace(
        "format      ascii;",
        &format!("format binary; arch \"{}\";", if a.msb { "MSB" } else { "LSB" }),
    );
    a.write(
        &pm.join(if a.gz { "boundary.gz" } else { "boundary" }),
        body.into_bytes(),
    );
    // fields at 1.5 s, with a binary nonuniform patch value before and after internalField
    for (name, vals) in [("rho", [1.1, 1.1]), ("Ysoot", [0.25, 0.5])] {
        let mut b = a.header("volScalarField", name);
        b.extend_from_slice(b"dimensions [0 0 0 0 0 0 0];\nfoo nonuniform List<scalar> 2(");
        a.scalar(7.0, &mut b);
        a.scalar(8.0, &mut b);
        b.extend_from_slice(b");\ninternalField nonuniform List<scalar> 2\n(");
        for v in vals {
            a.scalar(v, &mut b);
        }
        b.extend_from_slice(b")\n;\nboundaryField { outlet { type fixedValue; value nonuniform List<scalar> 1(");
        a.scalar(9.0, &mut b);
        b.extend_from_slice(b"); } }\n");
        a.write(
            &dir.join("1.5")
                .join(if a.gz { format!("{name}.gz") } else { name.to_string() }),
            b,
        );
    }
}

#[test]
fn binary_variants_read_the_same() {
    let base = std::env::temp_dir().join(format!("sightline_foam_bin_{}", std::process::id()));
    let mut n = 0;
    for label64 in [false, true] {
        for scalar32 in [false, true] {
            for msb in [false, true] {
                for gz in [false, true] {
                    for compact in [false, true] {
                        let a = Arch {
                            label64,
                            scalar32,
                            msb,
                            gz,
                            compact,
                        };
                        let dir = base.join(format!("case{n}"));
                        n += 1;
                        write_binary_case(&dir, a);
                        let c = open(&dir, &FoamOptions::default()).unwrap_or_else(|e| panic!("variant {n}: {e}"));
                        check_geometry(poly(&c.domain));
                        let s = &c.sources[0];
                        assert_eq!(s.info().times, vec![1.5]);
                        let SmokeFrame::DensityAndMassFraction { density, mass_fraction } = s.read(0).unwrap() else {
                            panic!()
                        };
                        // 1.1 is not exact in f32: compare to its f32 rounding.
                        assert_eq!(density, vec![1.1f32, 1.1]);
                        assert_eq!(mass_fraction, vec![0.25f32, 0.5]);
                    }
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&base);
}
