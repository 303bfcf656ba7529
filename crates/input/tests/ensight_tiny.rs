//! The EnSight Gold reader on small cases written by this test in ASCII, C Binary little- and
//! big-endian: every volume element type, boundary parts, id modes, parts sharing faces,
//! structured blocks (uniform, iblanked), per-node and per-element values, transient cases
//! (wildcards, file sets of BEGIN TIME STEP blocks, change_coords_only, a moving geometry).
//! Truth: analytic geometry (volumes, centres, face sharing) and the values written.
use sightline_field::{Domain, Location, PolyMesh, SmokeFrame, SurfaceClass};
use sightline_input::ensight::open;
use sightline_input::{FieldOptions, InputError};
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sightline_ensight_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[derive(Clone, Copy, PartialEq, Debug)]
enum Enc {
    Ascii,
    Le,
    Be,
}

const ENCODINGS: [Enc; 3] = [Enc::Ascii, Enc::Le, Enc::Be];

/// Writes EnSight records in one encoding.
struct W {
    enc: Enc,
    b: Vec<u8>,
}

impl W {
    fn new(enc: Enc) -> W {
        W { enc, b: Vec::new() }
    }
    fn geo(enc: Enc, node_ids: &str, element_ids: &str) -> W {
        let mut w = W::new(enc);
        if enc != Enc::Ascii {
            w.s("C Binary");
        }
        w.s("test geometry").s("written by ensight_tiny.rs");
        w.s(&format!("node id {node_ids}"))
            .s(&format!("element id {element_ids}"));
        w
    }
    fn s(&mut self, t: &str) -> &mut W {
        if self.enc == Enc::Ascii {
            self.b.extend_from_slice(t.as_bytes());
            self.b.push(b'\n');
        } else {
            let mut r = [0u8; 80];
            r[..t.len()].copy_from_slice(t.as_bytes());
            self.b.extend_from_slice(&r);
        }
        self
    }
    fn i(&mut self, v: &[i32]) -> &mut W {
        for &x in v {
            match self.enc {
                Enc::Ascii => self.b.extend_from_slice(format!("{x:10}\n").as_bytes()),
                Enc::Le => self.b.extend_from_slice(&x.to_le_bytes()),
                Enc::Be => self.b.extend_from_slice(&x.to_be_bytes()),
            }
        }
        self
    }
    fn f(&mut self, v: &[f32]) -> &mut W {
        for &x in v {
            match self.enc {
                Enc::Ascii => self.b.extend_from_slice(format!("{x:12.5e}\n").as_bytes()),
                Enc::Le => self.b.extend_from_slice(&x.to_le_bytes()),
                Enc::Be => self.b.extend_from_slice(&x.to_be_bytes()),
            }
        }
        self
    }
    /// `part`, number, description, `coordinates`, the nodes (with ids 101.. when `ids`).
    fn part(&mut self, n: i32, name: &str, pts: &[[f32; 3]], ids: bool) -> &mut W {
        self.s("part").i(&[n]).s(name).s("coordinates").i(&[pts.len() as i32]);
        if ids {
            let ids: Vec<i32> = (0..pts.len() as i32).map(|k| 101 + k).collect();
            self.i(&ids);
        }
        for k in 0..3 {
            let c: Vec<f32> = pts.iter().map(|p| p[k]).collect();
            self.f(&c);
        }
        self
    }
    /// An element block: type, count, (ids), connectivity (1-based).
    fn elems(&mut self, ty: &str, conn: &[Vec<i32>], ids: bool) -> &mut W {
        self.s(ty).i(&[conn.len() as i32]);
        if ids {
            let ids: Vec<i32> = (0..conn.len() as i32).map(|k| 7 + 3 * k).collect();
            self.i(&ids);
        }
        for c in conn {
            self.i(c);
        }
        self
    }
    fn write(&self, path: &Path) {
        std::fs::write(path, &self.b).unwrap();
    }
}

/// The 12 points of two unit cubes side by side along x (x = 0, 1, 2).
fn two_cube_points() -> Vec<[f32; 3]> {
    let mut v = Vec::new();
    for z in [0.0, 1.0] {
        for y in [0.0, 1.0] {
            for x in [0.0, 1.0, 2.0] {
                v.push([x, y, z]);
            }
        }
    }
    v
}

/// 1-based hexa8 connectivity of the two cubes.
fn two_hexes() -> Vec<Vec<i32>> {
    vec![vec![1, 2, 5, 4, 7, 8, 11, 10], vec![2, 3, 6, 5, 8, 9, 12, 11]]
}

fn poly(d: &Domain) -> &PolyMesh {
    match d {
        Domain::Polyhedral(p) => p,
        _ => panic!("expected a polyhedral domain"),
    }
}

fn case_text(model: &str, vars: &str, time: &str) -> String {
    format!("FORMAT\ntype: ensight gold\n\nGEOMETRY\nmodel: {model}\n\nVARIABLE\n{vars}\n{time}")
}

fn extinction(name: &str) -> FieldOptions {
    FieldOptions {
        extinction: Some(name.into()),
        ..FieldOptions::default()
    }
}

fn values(c: &sightline_input::Case, k: usize) -> Vec<f32> {
    match c.sources[0].read(k).unwrap() {
        SmokeFrame::Extinction(v) | SmokeFrame::SootDensity(v) => v,
        SmokeFrame::DensityAndMassFraction { density, mass_fraction } => {
            density.iter().zip(&mass_fraction).map(|(a, b)| a * b).collect()
        }
        other => panic!("{:?}", other.quantity()),
    }
}

#[test]
fn two_hexes_with_a_boundary_part_in_every_encoding_and_id_mode() {
    for enc in ENCODINGS {
        for (nid, eid) in [
            ("off", "off"),
            ("given", "given"),
            ("assign", "ignore"),
            ("ignore", "assign"),
        ] {
            let d = tmp(&format!("two_{enc:?}_{nid}_{eid}"));
            let (ni, ei) = (nid == "given" || nid == "ignore", eid == "given" || eid == "ignore");
            let mut g = W::geo(enc, nid, eid);
            g.part(1, "fluid", &two_cube_points(), ni)
                .elems("hexa8", &two_hexes(), ei);
            // The end face x = 2 (a quad) and the end face x = 0 (as an n-sided face).
            let ends = [[2.0, 0.0, 0.0], [2.0, 1.0, 0.0], [2.0, 1.0, 1.0], [2.0, 0.0, 1.0]];
            g.part(2, "outlet", &ends, ni).elems("quad4", &[vec![1, 2, 3, 4]], ei);
            let starts = [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 1.0], [0.0, 0.0, 1.0]];
            g.part(3, "inlet", &starts, ni);
            g.s("nsided").i(&[1]);
            if ei {
                g.i(&[42]);
            }
            g.i(&[4]).i(&[1, 2, 3, 4]);
            g.write(&d.join("two.geo"));
            let mut v = W::new(enc);
            v.s("rho").s("part").i(&[1]).s("hexa8").f(&[1.25, 0.75]);
            v.write(&d.join("two.rho"));
            let mut v = W::new(enc);
            v.s("Ysoot").s("part").i(&[1]).s("hexa8").f(&[0.002, 0.004]);
            // A variable may also hold the boundary parts' values; they are not used.
            v.s("part").i(&[2]).s("quad4").f(&[9.0]);
            v.write(&d.join("two.ysoot"));
            let vars = "scalar per element: rho two.rho\nscalar per element: Ysoot two.ysoot\n";
            std::fs::write(d.join("two.case"), case_text("two.geo", vars, "")).unwrap();
            let o = FieldOptions {
                patch_classes: vec![("outlet".into(), SurfaceClass::Opening)],
                ..FieldOptions::default()
            };
            let c = open(&d.join("two.case"), &o).unwrap();
            let p = poly(&c.domain);
            assert_eq!(p.cell_count(), 2, "{enc:?} {nid} {eid}");
            assert_eq!(p.internal_face_count(), 1);
            assert_eq!((p.owner()[0], p.neighbour()[0]), (0, 1));
            let names: Vec<(&str, u32)> = p.patches().iter().map(|x| (x.name.as_str(), x.count)).collect();
            assert_eq!(names, [("outlet", 1), ("inlet", 1), ("boundary", 8)]);
            let cls: Vec<SurfaceClass> = p.surfaces().iter().map(|s| s.class).collect();
            assert_eq!(cls, [SurfaceClass::Opening, SurfaceClass::Wall, SurfaceClass::Wall]);
            assert_eq!(p.patches()[0].kind, "ensight");
            for (c, x) in p.cell_centres().iter().zip([0.5, 1.5]) {
                assert!((c[0] - x).abs() < 1e-12 && (c[1] - 0.5).abs() < 1e-12 && (c[2] - 0.5).abs() < 1e-12);
            }
            assert!(
                p.cell_volumes().iter().all(|v| (v - 1.0).abs() < 1e-12),
                "{:?}",
                p.cell_volumes()
            );
            match c.sources[0].read(0).unwrap() {
                SmokeFrame::DensityAndMassFraction { density, mass_fraction } => {
                    assert_eq!(density, [1.25, 0.75]);
                    assert_eq!(mass_fraction, [0.002, 0.004]);
                }
                other => panic!("{:?}", other.quantity()),
            }
            assert_eq!(c.sources[0].info().times, [0.0]);
            // A class for a part that does not exist names the parts.
            let o = FieldOptions {
                patch_classes: vec![("door".into(), SurfaceClass::Opening)],
                ..FieldOptions::default()
            };
            let e = open(&d.join("two.case"), &o).unwrap_err().to_string();
            assert!(e.contains("'door'") && e.contains("outlet, inlet"), "{e}");
        }
    }
}

/// Each volume element type alone: (type, points, connectivity, volume, centre).
#[test]
fn each_volume_element_type_has_its_volume_and_centre() {
    type One = (&'static str, Vec<[f32; 3]>, Vec<i32>, f64, [f64; 3]);
    let cube = || -> Vec<[f32; 3]> {
        vec![
            [0., 0., 0.],
            [1., 0., 0.],
            [1., 1., 0.],
            [0., 1., 0.],
            [0., 0., 1.],
            [1., 0., 1.],
            [1., 1., 1.],
            [0., 1., 1.],
        ]
    };
    let cases: Vec<One> = vec![
        (
            "tetra4",
            vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [0., 0., 1.]],
            vec![1, 2, 3, 4],
            1.0 / 6.0,
            [0.25; 3],
        ),
        (
            "pyramid5",
            vec![[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.], [0.5, 0.5, 1.]],
            vec![1, 2, 3, 4, 5],
            1.0 / 3.0,
            [0.5, 0.5, 0.25],
        ),
        (
            "penta6",
            vec![
                [0., 0., 0.],
                [1., 0., 0.],
                [0., 1., 0.],
                [0., 0., 1.],
                [1., 0., 1.],
                [0., 1., 1.],
            ],
            vec![1, 2, 3, 4, 5, 6],
            0.5,
            [1.0 / 3.0, 1.0 / 3.0, 0.5],
        ),
        ("hexa8", cube(), (1..=8).collect(), 1.0, [0.5; 3]),
    ];
    for enc in ENCODINGS {
        for (ty, pts, conn, vol, centre) in &cases {
            let d = tmp(&format!("one_{ty}_{enc:?}"));
            let mut g = W::geo(enc, "off", "off");
            g.part(1, "cell", pts, false)
                .elems(ty, std::slice::from_ref(conn), false);
            g.write(&d.join("c.geo"));
            let mut v = W::new(enc);
            v.s("K").s("part").i(&[1]).s(ty).f(&[0.5]);
            v.write(&d.join("c.k"));
            std::fs::write(d.join("c.case"), case_text("c.geo", "scalar per element: K c.k\n", "")).unwrap();
            let c = open(&d.join("c.case"), &extinction("K")).unwrap();
            let p = poly(&c.domain);
            assert_eq!(p.cell_count(), 1);
            assert!(
                (p.cell_volumes()[0] - vol).abs() < 1e-12,
                "{ty}: {}",
                p.cell_volumes()[0]
            );
            for (k, want) in centre.iter().enumerate() {
                assert!((p.cell_centres()[0][k] - want).abs() < 1e-12, "{ty} {enc:?}");
            }
            assert_eq!(values(&c, 0), [0.5]);
        }
        // The cube as an n-faced element: 6 faces of 4 nodes (some listed inward: repaired).
        let d = tmp(&format!("nfaced_{enc:?}"));
        let mut g = W::geo(enc, "off", "off");
        g.part(1, "poly", &cube(), false);
        let faces: [[i32; 4]; 6] = [
            [1, 4, 3, 2],
            [5, 6, 7, 8],
            [1, 2, 6, 5],
            [2, 3, 7, 6],
            [3, 4, 8, 7],
            [1, 5, 8, 4],
        ];
        g.s("nfaced").i(&[1]).i(&[6]).i(&[4; 6]);
        for f in faces {
            g.i(&f);
        }
        g.write(&d.join("p.geo"));
        let mut v = W::new(enc);
        v.s("K").s("part").i(&[1]).s("nfaced").f(&[0.25]);
        v.write(&d.join("p.k"));
        std::fs::write(d.join("p.case"), case_text("p.geo", "scalar per element: K p.k\n", "")).unwrap();
        let c = open(&d.join("p.case"), &extinction("K")).unwrap();
        let p = poly(&c.domain);
        assert_eq!((p.cell_count(), p.face_count()), (1, 6));
        assert!((p.cell_volumes()[0] - 1.0).abs() < 1e-12);
        assert_eq!(values(&c, 0), [0.25]);
    }
}

#[test]
fn parts_sharing_a_face_are_joined_and_node_values_average_to_cells() {
    for enc in ENCODINGS {
        let d = tmp(&format!("join_{enc:?}"));
        let pts = two_cube_points();
        let left: Vec<[f32; 3]> = pts.iter().copied().filter(|p| p[0] <= 1.0).collect();
        let right: Vec<[f32; 3]> = pts.iter().copied().filter(|p| p[0] >= 1.0).collect();
        // left: x = 0, 1 (8 nodes, x fastest); right: x = 1, 2.
        let hex = vec![vec![1, 2, 4, 3, 5, 6, 8, 7]];
        let mut g = W::geo(enc, "off", "off");
        g.part(1, "left", &left, false).elems("hexa8", &hex, false);
        g.part(2, "right", &right, false).elems("hexa8", &hex, false);
        g.write(&d.join("j.geo"));
        // Node values: x of each node, so each cell's average is its centre's x.
        let mut v = W::new(enc);
        v.s("K").s("part").i(&[1]).s("coordinates");
        v.f(&left.iter().map(|p| p[0]).collect::<Vec<_>>());
        v.s("part").i(&[2]).s("coordinates");
        v.f(&right.iter().map(|p| p[0]).collect::<Vec<_>>());
        v.write(&d.join("j.k"));
        std::fs::write(d.join("j.case"), case_text("j.geo", "scalar per node: K j.k\n", "")).unwrap();
        let c = open(&d.join("j.case"), &extinction("K")).unwrap();
        let p = poly(&c.domain);
        assert_eq!((p.cell_count(), p.internal_face_count(), p.points().len()), (2, 1, 12));
        assert_eq!(c.sources[0].info().location, Location::Cell);
        assert_eq!(values(&c, 0), [0.5, 1.5]);
        assert!(c.warnings.iter().any(|w| w.contains("averaged")), "{:?}", c.warnings);
    }
}

#[test]
fn structured_blocks_uniform_and_iblanked() {
    for enc in ENCODINGS {
        // A uniform block alone: a rectilinear grid, node values at its nodes.
        let d = tmp(&format!("uniform_{enc:?}"));
        let mut g = W::geo(enc, "off", "off");
        g.s("part").i(&[1]).s("box").s("block uniform").i(&[3, 2, 2]);
        g.f(&[0.0, 0.0, 0.0]).f(&[0.5, 1.0, 2.0]);
        g.write(&d.join("u.geo"));
        let node_vals: Vec<f32> = (0..12).map(|k| k as f32).collect();
        let mut v = W::new(enc);
        v.s("K").s("part").i(&[1]).s("block").f(&node_vals);
        v.write(&d.join("u.k"));
        std::fs::write(d.join("u.case"), case_text("u.geo", "scalar per node: K u.k\n", "")).unwrap();
        let c = open(&d.join("u.case"), &extinction("K")).unwrap();
        let Domain::Rectilinear(m) = &c.domain else {
            panic!("rectilinear")
        };
        assert_eq!(m.cell_count(), 2);
        assert_eq!(c.domain.bounds(), ([0.0; 3], [1.0, 1.0, 2.0]));
        assert_eq!(c.sources[0].info().location, Location::Node);
        assert_eq!(values(&c, 0), node_vals);
        // A curvilinear 3x2x2 block with its middle node column at x = 1 blanked on one side:
        // iblank 0 on node (0,0,0) removes the first cell; cell values skip it.
        let d = tmp(&format!("iblank_{enc:?}"));
        let mut g = W::geo(enc, "given", "given");
        g.s("part").i(&[1]).s("block").s("block iblanked").i(&[3, 2, 2]);
        let (mut x, mut y, mut z) = (vec![], vec![], vec![]);
        for k in 0..2 {
            for j in 0..2 {
                for i in 0..3 {
                    x.push(i as f32);
                    y.push(j as f32);
                    z.push(k as f32);
                }
            }
        }
        g.f(&x).f(&y).f(&z);
        let mut ib = vec![1; 12];
        ib[0] = 0;
        g.i(&ib);
        g.s("node_ids").i(&(1..=12).collect::<Vec<_>>());
        g.s("element_ids").i(&[1, 2]);
        g.write(&d.join("b.geo"));
        let mut v = W::new(enc);
        v.s("K").s("part").i(&[1]).s("block").f(&[0.1, 0.2]);
        v.write(&d.join("b.k"));
        std::fs::write(d.join("b.case"), case_text("b.geo", "scalar per element: K b.k\n", "")).unwrap();
        let c = open(&d.join("b.case"), &extinction("K")).unwrap();
        let p = poly(&c.domain);
        assert_eq!(p.cell_count(), 1);
        assert!((p.cell_centres()[0][0] - 1.5).abs() < 1e-12);
        assert_eq!(values(&c, 0), [0.2]);
    }
}

/// The two-hex geometry and per-element values `v` at one step.
fn two_hex_geo(enc: Enc, dx: f32) -> W {
    let mut g = W::geo(enc, "off", "off");
    let pts: Vec<[f32; 3]> = two_cube_points().iter().map(|p| [p[0] + dx, p[1], p[2]]).collect();
    g.part(1, "fluid", &pts, false).elems("hexa8", &two_hexes(), false);
    g
}

fn two_hex_var(enc: Enc, v: [f32; 2]) -> W {
    let mut w = W::new(enc);
    w.s("K").s("part").i(&[1]).s("hexa8").f(&v);
    w
}

#[test]
fn transient_wildcards_file_sets_and_static_geometry() {
    for enc in ENCODINGS {
        // Wildcards: K.0005, K.0010, K.0015 (start 5, increment 5), static geometry.
        let d = tmp(&format!("wild_{enc:?}"));
        two_hex_geo(enc, 0.0).write(&d.join("g.geo"));
        for (k, n) in [5, 10, 15].iter().enumerate() {
            two_hex_var(enc, [k as f32, 10.0 + k as f32]).write(&d.join(format!("K.{n:04}")));
        }
        let time = "TIME\ntime set: 1\nnumber of steps: 3\nfilename start number: 5\nfilename increment: 5\ntime values:\n 1.5\n 3.0\n 4.5\n";
        std::fs::write(
            d.join("w.encas"),
            case_text("g.geo", "scalar per element: 1 K K.****\n", time),
        )
        .unwrap();
        let c = open(&d.join("w.encas"), &extinction("K")).unwrap();
        assert_eq!(c.sources[0].info().times, [1.5, 3.0, 4.5]);
        for k in 0..3 {
            assert_eq!(values(&c, k), [k as f32, 10.0 + k as f32]);
        }
        assert!(c.sources[0].read(3).is_err());
        // A missing step's file names the case file.
        std::fs::remove_file(d.join("K.0010")).unwrap();
        let e = c.sources[0].read(1).unwrap_err();
        assert!(
            matches!(e, InputError::Missing { .. }) && e.to_string().contains("K.0010"),
            "{e}"
        );

        // One file per variable and geometry holding both steps (a file set), transient
        // geometry that stays the same.
        let d = tmp(&format!("single_{enc:?}"));
        let mut g = W::new(enc);
        if enc != Enc::Ascii {
            g.s("C Binary");
        }
        for _ in 0..2 {
            g.s("BEGIN TIME STEP");
            let mut one = two_hex_geo(enc, 0.0);
            if enc != Enc::Ascii {
                one.b.drain(..80); // the C Binary line is the file's, not the step's
            }
            g.b.extend_from_slice(&one.b);
            g.s("END TIME STEP");
        }
        g.write(&d.join("g.geo"));
        let mut v = W::new(enc);
        for k in 0..2 {
            v.s("BEGIN TIME STEP");
            v.b.extend_from_slice(&two_hex_var(enc, [k as f32 + 0.5, 2.0]).b);
            v.s("END TIME STEP");
        }
        v.write(&d.join("K"));
        let time = "TIME\ntime set: 1\nnumber of steps: 2\ntime values: 0 60\nFILE\nfile set: 1\nnumber of steps: 2\n";
        std::fs::write(
            d.join("s.case"),
            case_text("1 1 g.geo", "scalar per element: 1 1 K K\n", time),
        )
        .unwrap();
        let c = open(&d.join("s.case"), &extinction("K")).unwrap();
        assert_eq!(c.sources[0].info().times, [0.0, 60.0]);
        assert_eq!(values(&c, 1), [1.5, 2.0]);
        assert_eq!(values(&c, 0), [0.5, 2.0]);
    }
}

#[test]
fn change_coords_only_and_a_moving_geometry() {
    for enc in ENCODINGS {
        let d = tmp(&format!("moving_{enc:?}"));
        // Step 0: the full geometry; steps 1, 2: coordinates only, the same (1) and moved (2).
        two_hex_geo(enc, 0.0).write(&d.join("g.geo0"));
        for (n, dx) in [(1, 0.0f32), (2, 0.5)] {
            let mut g = W::geo(enc, "off", "off");
            let pts: Vec<[f32; 3]> = two_cube_points().iter().map(|p| [p[0] + dx, p[1], p[2]]).collect();
            g.part(1, "fluid", &pts, false);
            g.write(&d.join(format!("g.geo{n}")));
        }
        for n in 0..3 {
            two_hex_var(enc, [n as f32, 1.0]).write(&d.join(format!("K{n}")));
        }
        let time = "TIME\ntime set: 1\nnumber of steps: 3\ntime values: 0 1 2\n";
        let case = case_text("1 g.geo* change_coords_only", "scalar per element: 1 K K*\n", time);
        std::fs::write(d.join("m.case"), case).unwrap();
        let c = open(&d.join("m.case"), &extinction("K")).unwrap();
        assert_eq!(values(&c, 0), [0.0, 1.0]);
        assert_eq!(values(&c, 1), [1.0, 1.0]);
        let e = c.sources[0].read(2).unwrap_err();
        assert!(matches!(e, InputError::Unsupported { .. }), "{e}");
        assert!(
            e.to_string().contains("moving") && e.to_string().contains("g.geo2"),
            "{e}"
        );
        // Without change_coords_only, a later full geometry that differs is refused too.
        two_hex_geo(enc, 0.25).write(&d.join("g.geo1"));
        let case = case_text("1 g.geo*", "scalar per element: 1 K K*\n", time);
        std::fs::write(d.join("f.case"), case).unwrap();
        let c = open(&d.join("f.case"), &extinction("K")).unwrap();
        assert_eq!(values(&c, 0), [0.0, 1.0]);
        assert!(c.sources[0].read(1).is_err());
    }
}

#[test]
fn undefined_and_non_finite_values_are_refused() {
    for enc in ENCODINGS {
        let d = tmp(&format!("undef_{enc:?}"));
        two_hex_geo(enc, 0.0).write(&d.join("g.geo"));
        let mut v = W::new(enc);
        v.s("K").s("part").i(&[1]).s("hexa8 undef").f(&[-99.0]).f(&[1.0, -99.0]);
        v.write(&d.join("u"));
        let mut v = W::new(enc);
        v.s("K").s("part").i(&[1]).s("hexa8").f(&[1.0, f32::NAN]);
        v.write(&d.join("n"));
        for (file, needle) in [("u", "undefined"), ("n", "not a finite")] {
            std::fs::write(
                d.join("c.case"),
                case_text("g.geo", &format!("scalar per element: K {file}\n"), ""),
            )
            .unwrap();
            let c = open(&d.join("c.case"), &extinction("K")).unwrap();
            let e = c.sources[0].read(0).unwrap_err().to_string();
            assert!(e.contains(needle) && e.contains("value 2"), "{enc:?}: {e}");
        }
    }
}

#[test]
fn missing_fields_and_ensight6_are_clear_errors() {
    let d = tmp("errors");
    two_hex_geo(Enc::Le, 0.0).write(&d.join("g.geo"));
    two_hex_var(Enc::Le, [1.0, 2.0]).write(&d.join("t"));
    std::fs::write(d.join("c.case"), case_text("g.geo", "scalar per element: T t\n", "")).unwrap();
    let e = open(&d.join("c.case"), &FieldOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("rho and Ysoot") && e.contains("T (scalar per element)"),
        "{e}"
    );
    std::fs::write(d.join("six.case"), "FORMAT\ntype: ensight\nGEOMETRY\nmodel: g.geo\n").unwrap();
    let e = open(&d.join("six.case"), &FieldOptions::default()).unwrap_err();
    assert!(
        matches!(e, InputError::Unsupported { .. }) && e.to_string().contains("EnSight 6"),
        "{e}"
    );
}
