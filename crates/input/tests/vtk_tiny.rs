//! The VTK readers on small hand-made data sets written by this test in every supported
//! encoding. Truth: analytic geometry (volumes, centres, outward normals, face sharing) and the
//! values written.
use proptest::prelude::*;
use sightline_field::{Domain, Location, PolyMesh, SmokeFrame};
use sightline_input::vtk::{open, VtkOptions};
use std::io::Write;
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sightline_vtk_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn poly(d: &Domain) -> &PolyMesh {
    match d {
        Domain::Polyhedral(p) => p,
        _ => panic!("expected a polyhedral domain"),
    }
}

/// Every face's area vector points out of its owner (towards the neighbour).
fn assert_outward(p: &PolyMesh) {
    let c = p.cell_centres();
    for f in 0..p.face_count() {
        let (fc, a) = p.face_centre_and_area(f);
        let o = c[p.owner()[f] as usize];
        let d: f64 = (0..3).map(|k| (fc[k] - o[k]) * a[k]).sum();
        assert!(d > 0.0, "face {f} points into its owner");
        if f < p.internal_face_count() {
            let n = c[p.neighbour()[f] as usize];
            let d: f64 = (0..3).map(|k| (n[k] - fc[k]) * a[k]).sum();
            assert!(d > 0.0, "internal face {f} points away from its neighbour");
        }
    }
}

fn close(a: [f64; 3], b: [f64; 3]) {
    for k in 0..3 {
        assert!((a[k] - b[k]).abs() < 1e-12, "{a:?} vs {b:?}");
    }
}

const TWO_HEX_PTS: [[f64; 3]; 12] = [
    [0., 0., 0.],
    [1., 0., 0.],
    [2., 0., 0.],
    [0., 1., 0.],
    [1., 1., 0.],
    [2., 1., 0.],
    [0., 0., 1.],
    [1., 0., 1.],
    [2., 0., 1.],
    [0., 1., 1.],
    [1., 1., 1.],
    [2., 1., 1.],
];
const TWO_HEX_CELLS: [[u64; 8]; 2] = [[0, 1, 4, 3, 6, 7, 10, 9], [1, 2, 5, 4, 7, 8, 11, 10]];

fn legacy_ascii(points: &[[f64; 3]], cells: &[(u8, Vec<u64>)], cell_data: &str) -> String {
    let mut s = format!(
        "# vtk DataFile Version 3.0\ntest\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS {} double\n",
        points.len()
    );
    for p in points {
        s += &format!("{} {} {}\n", p[0], p[1], p[2]);
    }
    let size: usize = cells.iter().map(|c| c.1.len() + 1).sum();
    s += &format!("CELLS {} {size}\n", cells.len());
    for (_, c) in cells {
        s += &format!(
            "{} {}\n",
            c.len(),
            c.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(" ")
        );
    }
    s += &format!("CELL_TYPES {}\n", cells.len());
    for (t, _) in cells {
        s += &format!("{t}\n");
    }
    s + cell_data
}

fn two_hex_cells() -> Vec<(u8, Vec<u64>)> {
    TWO_HEX_CELLS.iter().map(|c| (12u8, c.to_vec())).collect()
}

fn check_two_hex(p: &PolyMesh) {
    assert_eq!(p.cell_count(), 2);
    assert_eq!(p.face_count(), 11);
    assert_eq!(p.internal_face_count(), 1);
    assert_eq!((p.owner()[0], p.neighbour()[0]), (0, 1));
    assert_eq!(p.face_centre_and_area(0).1, [1.0, 0.0, 0.0]);
    close(p.cell_centres()[0], [0.5, 0.5, 0.5]);
    close(p.cell_centres()[1], [1.5, 0.5, 0.5]);
    assert_outward(p);
    assert_eq!(p.patches().len(), 1);
    assert_eq!(p.patches()[0].name, "boundary");
}

fn rho_y(c: &sightline_input::Case, i: usize) -> (Vec<f32>, Vec<f32>) {
    match c.sources[0].read(i).unwrap() {
        SmokeFrame::DensityAndMassFraction { density, mass_fraction } => (density, mass_fraction),
        other => panic!("{:?}", other.quantity()),
    }
}

const CD: &str = "CELL_DATA 2\nSCALARS rho float 1\nLOOKUP_TABLE default\n1.2 1.1\nFIELD FieldData 1\nYsoot 1 2 double\n0.001 0.002\n";

#[test]
fn two_hex_legacy_ascii() {
    let d = tmp("hex_ascii");
    let f = d.join("a.vtk");
    std::fs::write(&f, legacy_ascii(&TWO_HEX_PTS, &two_hex_cells(), CD)).unwrap();
    let c = open(&f, &VtkOptions::default()).unwrap();
    check_two_hex(poly(&c.domain));
    assert_eq!(rho_y(&c, 0), (vec![1.2, 1.1], vec![0.001, 0.002]));
    assert_eq!(c.sources[0].info().times, vec![0.0]);
}

#[test]
fn single_cells_of_each_type() {
    // (type, points, cell point ids, volume, centre)
    let tet = vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [0., 0., 1.]];
    let wedge = vec![
        [0., 0., 0.],
        [0., 1., 0.],
        [1., 0., 0.],
        [0., 0., 1.],
        [0., 1., 1.],
        [1., 0., 1.],
    ];
    let pyr = vec![[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.], [0.5, 0.5, 1.]];
    let vox = vec![
        [0., 0., 0.],
        [1., 0., 0.],
        [0., 1., 0.],
        [1., 1., 0.],
        [0., 0., 1.],
        [1., 0., 1.],
        [0., 1., 1.],
        [1., 1., 1.],
    ];
    type Cell = (u8, Vec<[f64; 3]>, f64, [f64; 3]);
    let cases: Vec<Cell> = vec![
        (10, tet, 1.0 / 6.0, [0.25, 0.25, 0.25]),
        (13, wedge, 0.5, [1.0 / 3.0, 1.0 / 3.0, 0.5]),
        (14, pyr, 1.0 / 3.0, [0.5, 0.5, 0.25]),
        (11, vox, 1.0, [0.5, 0.5, 0.5]),
    ];
    for (t, pts, vol, centre) in cases {
        let d = tmp(&format!("type{t}"));
        let f = d.join("c.vtk");
        let ids: Vec<u64> = (0..pts.len() as u64).collect();
        let cd = "CELL_DATA 1\nSCALARS rho float\n1\nSCALARS Ysoot float\n0.5\n";
        std::fs::write(&f, legacy_ascii(&pts, &[(t, ids)], cd)).unwrap();
        let c = open(&f, &VtkOptions::default()).unwrap_or_else(|e| panic!("type {t}: {e}"));
        let p = poly(&c.domain);
        assert_eq!(p.internal_face_count(), 0);
        assert!(
            (p.cell_volumes()[0] - vol).abs() < 1e-12,
            "type {t}: volume {}",
            p.cell_volumes()[0]
        );
        close(p.cell_centres()[0], centre);
        assert_outward(p);
    }
}

#[test]
fn polyhedron_and_inverted_cells_are_oriented_outward() {
    // A unit cube as a polyhedron whose faces are written in mixed orientations, next to an
    // inverted hexahedron (top and bottom swapped), sharing the x = 1 face.
    let pts = TWO_HEX_PTS;
    let faces: Vec<Vec<u64>> = vec![
        vec![0, 1, 4, 3],
        vec![6, 7, 10, 9],
        vec![0, 1, 7, 6],
        vec![3, 9, 10, 4],
        vec![0, 6, 9, 3],
        vec![1, 4, 10, 7],
    ];
    let mut stream = vec![faces.len() as u64];
    for f in &faces {
        stream.push(f.len() as u64);
        stream.extend_from_slice(f);
    }
    let inverted = vec![7, 8, 11, 10, 1, 2, 5, 4];
    let cd = "CELL_DATA 2\nSCALARS rho float\n1 1\nSCALARS Ysoot float\n0 0\n";
    let d = tmp("polyh");
    let f = d.join("p.vtk");
    std::fs::write(&f, legacy_ascii(&pts, &[(42, stream), (12, inverted)], cd)).unwrap();
    let c = open(&f, &VtkOptions::default()).unwrap();
    let p = poly(&c.domain);
    assert_eq!(p.internal_face_count(), 1);
    assert_eq!(p.face_count(), 11);
    for v in p.cell_volumes() {
        assert!((v - 1.0).abs() < 1e-12);
    }
    close(p.cell_centres()[1], [1.5, 0.5, 0.5]);
    assert_outward(p);
}

#[test]
fn hex_with_pyramid_on_top_shares_a_face() {
    let mut pts = TWO_HEX_PTS[..].to_vec();
    pts.push([0.5, 0.5, 2.0]);
    let cells = vec![(12u8, TWO_HEX_CELLS[0].to_vec()), (14u8, vec![6, 7, 10, 9, 12])];
    let cd = "CELL_DATA 2\nSCALARS rho float\n1 1\nSCALARS Ysoot float\n0 0\n";
    let d = tmp("hexpyr");
    let f = d.join("p.vtk");
    std::fs::write(&f, legacy_ascii(&pts, &cells, cd)).unwrap();
    let c = open(&f, &VtkOptions::default()).unwrap();
    let p = poly(&c.domain);
    assert_eq!((p.cell_count(), p.internal_face_count(), p.face_count()), (2, 1, 10));
    assert!((p.cell_volumes()[1] - 1.0 / 3.0).abs() < 1e-12);
    assert_outward(p);
}

#[test]
fn point_data_is_averaged_to_cells() {
    let mut s = legacy_ascii(&TWO_HEX_PTS, &two_hex_cells(), "");
    // rho = x, Ysoot = z at the points: cell averages are the centre's x and z.
    s += "POINT_DATA 12\nSCALARS rho double\nLOOKUP_TABLE default\n";
    for p in TWO_HEX_PTS {
        s += &format!("{}\n", p[0]);
    }
    s += "SCALARS Ysoot double\nLOOKUP_TABLE default\n";
    for p in TWO_HEX_PTS {
        s += &format!("{}\n", p[2]);
    }
    let d = tmp("pointdata");
    let f = d.join("p.vtk");
    std::fs::write(&f, s).unwrap();
    let c = open(&f, &VtkOptions::default()).unwrap();
    assert_eq!(c.sources[0].info().location, Location::Cell);
    assert!(c.warnings.iter().any(|w| w.contains("averaged")), "{:?}", c.warnings);
    assert_eq!(rho_y(&c, 0), (vec![0.5, 1.5], vec![0.5, 0.5]));
}

// ---- binary legacy and version 5.1 -------------------------------------------------------

fn legacy_binary_two_hex(v51: bool) -> Vec<u8> {
    let mut b = format!(
        "# vtk DataFile Version {}\nbin\nBINARY\nDATASET UNSTRUCTURED_GRID\nFIELD FieldData 1\nTimeValue 1 1 double\n",
        if v51 { "5.1" } else { "3.0" }
    )
    .into_bytes();
    b.extend_from_slice(&7.5f64.to_be_bytes());
    b.extend_from_slice(b"\nPOINTS 12 float\n");
    for p in TWO_HEX_PTS {
        for x in p {
            b.extend_from_slice(&(x as f32).to_be_bytes());
        }
    }
    if v51 {
        b.extend_from_slice(b"\nCELLS 3 16\nOFFSETS vtktypeint64\n");
        for o in [0i64, 8, 16] {
            b.extend_from_slice(&o.to_be_bytes());
        }
        b.extend_from_slice(b"\nCONNECTIVITY vtktypeint64\n");
        for c in TWO_HEX_CELLS {
            for x in c {
                b.extend_from_slice(&(x as i64).to_be_bytes());
            }
        }
    } else {
        b.extend_from_slice(b"\nCELLS 2 18\n");
        for c in TWO_HEX_CELLS {
            b.extend_from_slice(&8i32.to_be_bytes());
            for x in c {
                b.extend_from_slice(&(x as i32).to_be_bytes());
            }
        }
    }
    b.extend_from_slice(b"\nCELL_TYPES 2\n");
    for _ in 0..2 {
        b.extend_from_slice(&12i32.to_be_bytes());
    }
    b.extend_from_slice(b"\nCELL_DATA 2\nFIELD FieldData 2\nrho 1 2 float\n");
    for v in [1.2f32, 1.1] {
        b.extend_from_slice(&v.to_be_bytes());
    }
    b.extend_from_slice(b"\nYsoot 1 2 double\n");
    for v in [0.001f64, 0.002] {
        b.extend_from_slice(&v.to_be_bytes());
    }
    b.push(b'\n');
    b
}

#[test]
fn two_hex_legacy_binary_and_v51() {
    for v51 in [false, true] {
        let d = tmp(&format!("hex_bin{v51}"));
        let f = d.join("b.vtk");
        std::fs::write(&f, legacy_binary_two_hex(v51)).unwrap();
        let c = open(&f, &VtkOptions::default()).unwrap_or_else(|e| panic!("v51 {v51}: {e}"));
        check_two_hex(poly(&c.domain));
        assert_eq!(c.sources[0].info().times, vec![7.5]);
        assert_eq!(rho_y(&c, 0), (vec![1.2, 1.1], vec![0.001, 0.002]));
    }
}

#[test]
fn structured_legacy_kinds() {
    // 3 x 2 x 2 points = 2 x 1 x 1 cells, all three structured kinds.
    let cd = "CELL_DATA 2\nSCALARS rho float\n1.2 1.1\nSCALARS Ysoot float\n0.001 0.002\n";
    let head = "# vtk DataFile Version 3.0\ns\nASCII\n";
    let sp = format!("{head}DATASET STRUCTURED_POINTS\nDIMENSIONS 3 2 2\nORIGIN 0 0 0\nSPACING 1 1 1\n{cd}");
    let rg = format!("{head}DATASET RECTILINEAR_GRID\nDIMENSIONS 3 2 2\nX_COORDINATES 3 float\n0 1 2\nY_COORDINATES 2 float\n0 1\nZ_COORDINATES 2 float\n0 1\n{cd}");
    let mut sg = format!("{head}DATASET STRUCTURED_GRID\nDIMENSIONS 3 2 2\nPOINTS 12 float\n");
    for p in TWO_HEX_PTS {
        sg += &format!("{} {} {}\n", p[0], p[1], p[2]);
    }
    sg += cd;
    let d = tmp("structured");
    for (name, text, rect) in [("sp.vtk", sp, true), ("rg.vtk", rg, true), ("sg.vtk", sg, false)] {
        let f = d.join(name);
        std::fs::write(&f, text).unwrap();
        let c = open(&f, &VtkOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
        match (&c.domain, rect) {
            (Domain::Rectilinear(m), true) => {
                assert_eq!(m.meshes()[0].cells(), [2, 1, 1]);
                assert_eq!(m.bounds(), ([0.0; 3], [2.0, 1.0, 1.0]));
            }
            (Domain::Polyhedral(p), false) => check_two_hex(p),
            _ => panic!("{name}: wrong domain kind"),
        }
        assert_eq!(rho_y(&c, 0), (vec![1.2, 1.1], vec![0.001, 0.002]), "{name}");
    }
}

// ---- XML ----------------------------------------------------------------------------------

fn b64(data: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in data.chunks(3) {
        let v = (c[0] as u32) << 16 | (*c.get(1).unwrap_or(&0) as u32) << 8 | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(T[(v >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

#[derive(Clone, Copy, Debug)]
enum Mode {
    Ascii,
    Inline,
    AppendedRaw,
    AppendedB64,
}

struct Xw {
    mode: Mode,
    zlib: bool,
    h64: bool,
    big: bool,
    appended: Vec<u8>,
}

impl Xw {
    fn uint(&self, v: u64, out: &mut Vec<u8>) {
        match (self.h64, self.big) {
            (true, true) => out.extend_from_slice(&v.to_be_bytes()),
            (true, false) => out.extend_from_slice(&v.to_le_bytes()),
            (false, true) => out.extend_from_slice(&(v as u32).to_be_bytes()),
            (false, false) => out.extend_from_slice(&(v as u32).to_le_bytes()),
        }
    }
    /// Header bytes and data bytes of one array.
    fn pack(&self, raw: &[u8]) -> (Vec<u8>, Vec<u8>) {
        let mut h = Vec::new();
        if !self.zlib {
            self.uint(raw.len() as u64, &mut h);
            return (h, raw.to_vec());
        }
        // Blocks of 7 bytes, to exercise several blocks and a short last one.
        let bs = 7usize;
        let blocks: Vec<&[u8]> = raw.chunks(bs).collect();
        let comp: Vec<Vec<u8>> = blocks
            .iter()
            .map(|b| {
                let mut e = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
                e.write_all(b).unwrap();
                e.finish().unwrap()
            })
            .collect();
        self.uint(blocks.len() as u64, &mut h);
        self.uint(bs as u64, &mut h);
        self.uint(blocks.last().map(|b| b.len()).unwrap_or(0) as u64, &mut h);
        for c in &comp {
            self.uint(c.len() as u64, &mut h);
        }
        (h, comp.concat())
    }
    fn array(&mut self, name: &str, ty: &str, comps: usize, vals: &[f64]) -> String {
        let mut raw = Vec::new();
        for &v in vals {
            match (ty, self.big) {
                ("Float32", false) => raw.extend_from_slice(&(v as f32).to_le_bytes()),
                ("Float32", true) => raw.extend_from_slice(&(v as f32).to_be_bytes()),
                ("Float64", false) => raw.extend_from_slice(&v.to_le_bytes()),
                ("Float64", true) => raw.extend_from_slice(&v.to_be_bytes()),
                ("Int64", false) => raw.extend_from_slice(&(v as i64).to_le_bytes()),
                ("Int64", true) => raw.extend_from_slice(&(v as i64).to_be_bytes()),
                ("UInt8", _) => raw.push(v as u8),
                _ => panic!(),
            }
        }
        let head = format!("<DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{comps}\"");
        match self.mode {
            Mode::Ascii => format!(
                "{head} format=\"ascii\">\n{}\n</DataArray>\n",
                vals.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(" ")
            ),
            Mode::Inline => {
                let (h, d) = self.pack(&raw);
                // VTK encodes header and data separately (each padded).
                format!("{head} format=\"binary\">\n  {}{}\n</DataArray>\n", b64(&h), b64(&d))
            }
            Mode::AppendedRaw | Mode::AppendedB64 => {
                let (h, d) = self.pack(&raw);
                let off = self.appended.len();
                if let Mode::AppendedRaw = self.mode {
                    self.appended.extend_from_slice(&h);
                    self.appended.extend_from_slice(&d);
                } else {
                    self.appended.extend_from_slice(b64(&h).as_bytes());
                    self.appended.extend_from_slice(b64(&d).as_bytes());
                }
                format!("{head} format=\"appended\" offset=\"{off}\"/>\n")
            }
        }
    }
    fn finish(&self, kind: &str, body: &str) -> Vec<u8> {
        let mut out = format!(
            "<?xml version=\"1.0\"?>\n<!-- test -->\n<VTKFile type=\"{kind}\" version=\"1.0\" byte_order=\"{}\" header_type=\"{}\"{}>\n{body}",
            if self.big { "BigEndian" } else { "LittleEndian" },
            if self.h64 { "UInt64" } else { "UInt32" },
            if self.zlib { " compressor=\"vtkZLibDataCompressor\"" } else { "" }
        )
        .into_bytes();
        match self.mode {
            Mode::AppendedRaw | Mode::AppendedB64 => {
                let enc = if let Mode::AppendedRaw = self.mode {
                    "raw"
                } else {
                    "base64"
                };
                out.extend_from_slice(format!("<AppendedData encoding=\"{enc}\">\n   _").as_bytes());
                out.extend_from_slice(&self.appended);
                out.extend_from_slice(b"\n</AppendedData>\n</VTKFile>\n");
            }
            _ => out.extend_from_slice(b"</VTKFile>\n"),
        }
        out
    }
}

fn vtu(w: &mut Xw) -> Vec<u8> {
    let pts: Vec<f64> = TWO_HEX_PTS.iter().flatten().copied().collect();
    let conn: Vec<f64> = TWO_HEX_CELLS.iter().flatten().map(|&x| x as f64).collect();
    let mut b = String::from("<UnstructuredGrid>\n<FieldData>\n");
    b += &w.array("TimeValue", "Float64", 1, &[2.5]);
    b += "</FieldData>\n<Piece NumberOfPoints=\"12\" NumberOfCells=\"2\">\n<Points>\n";
    b += &w.array("Points", "Float32", 3, &pts);
    b += "</Points>\n<Cells>\n";
    b += &w.array("connectivity", "Int64", 1, &conn);
    b += &w.array("offsets", "Int64", 1, &[8.0, 16.0]);
    b += &w.array("types", "UInt8", 1, &[12.0, 12.0]);
    b += "</Cells>\n<CellData>\n";
    b += &w.array("rho", "Float32", 1, &[1.2, 1.1]);
    b += &w.array("Ysoot", "Float64", 1, &[0.001, 0.002]);
    b += "</CellData>\n</Piece>\n</UnstructuredGrid>\n";
    w.finish("UnstructuredGrid", &b)
}

#[test]
fn xml_unstructured_all_encodings() {
    let d = tmp("vtu");
    let mut n = 0;
    for mode in [Mode::Ascii, Mode::Inline, Mode::AppendedRaw, Mode::AppendedB64] {
        for zlib in [false, true] {
            for h64 in [false, true] {
                for big in [false, true] {
                    if matches!(mode, Mode::Ascii) && (zlib || h64 || big) {
                        continue;
                    }
                    let mut w = Xw {
                        mode,
                        zlib,
                        h64,
                        big,
                        appended: Vec::new(),
                    };
                    let f = d.join(format!("c{n}.vtu"));
                    n += 1;
                    std::fs::write(&f, vtu(&mut w)).unwrap();
                    let what = format!("{mode:?} zlib {zlib} h64 {h64} big {big}");
                    let c = open(&f, &VtkOptions::default()).unwrap_or_else(|e| panic!("{what}: {e}"));
                    check_two_hex(poly(&c.domain));
                    assert_eq!(c.sources[0].info().times, vec![2.5], "{what}");
                    assert_eq!(rho_y(&c, 0), (vec![1.2, 1.1], vec![0.001, 0.002]), "{what}");
                }
            }
        }
    }
}

#[test]
fn xml_structured_kinds_and_pvd() {
    let d = tmp("xmlstruct");
    let cd = |w: &mut Xw, k: f64| {
        let mut s = String::from("<CellData>\n");
        s += &w.array("rho", "Float32", 1, &[1.2 * k, 1.1 * k]);
        s += &w.array("Ysoot", "Float32", 1, &[0.001, 0.002]);
        s + "</CellData>\n"
    };
    for mode in [Mode::Ascii, Mode::AppendedRaw] {
        let mut w = Xw {
            mode,
            zlib: false,
            h64: false,
            big: false,
            appended: Vec::new(),
        };
        let body = format!("<ImageData WholeExtent=\"0 2 0 1 0 1\" Origin=\"0 0 0\" Spacing=\"1 1 1\">\n<Piece Extent=\"0 2 0 1 0 1\">\n{}</Piece>\n</ImageData>\n", cd(&mut w, 1.0));
        std::fs::write(d.join("a.vti"), w.finish("ImageData", &body)).unwrap();
        let mut w = Xw {
            mode,
            zlib: false,
            h64: false,
            big: false,
            appended: Vec::new(),
        };
        let mut body = String::from(
            "<RectilinearGrid WholeExtent=\"0 2 0 1 0 1\">\n<Piece Extent=\"0 2 0 1 0 1\">\n<Coordinates>\n",
        );
        body += &w.array("x", "Float64", 1, &[0.0, 1.0, 2.0]);
        body += &w.array("y", "Float64", 1, &[0.0, 1.0]);
        body += &w.array("z", "Float64", 1, &[0.0, 1.0]);
        body += "</Coordinates>\n";
        body += &cd(&mut w, 1.0);
        body += "</Piece>\n</RectilinearGrid>\n";
        std::fs::write(d.join("a.vtr"), w.finish("RectilinearGrid", &body)).unwrap();
        let mut w = Xw {
            mode,
            zlib: false,
            h64: false,
            big: false,
            appended: Vec::new(),
        };
        let pts: Vec<f64> = TWO_HEX_PTS.iter().flatten().copied().collect();
        let mut body =
            String::from("<StructuredGrid WholeExtent=\"0 2 0 1 0 1\">\n<Piece Extent=\"0 2 0 1 0 1\">\n<Points>\n");
        body += &w.array("Points", "Float64", 3, &pts);
        body += "</Points>\n";
        body += &cd(&mut w, 1.0);
        body += "</Piece>\n</StructuredGrid>\n";
        std::fs::write(d.join("a.vts"), w.finish("StructuredGrid", &body)).unwrap();
        for (name, rect) in [("a.vti", true), ("a.vtr", true), ("a.vts", false)] {
            let c = open(&d.join(name), &VtkOptions::default()).unwrap_or_else(|e| panic!("{name} {mode:?}: {e}"));
            match (&c.domain, rect) {
                (Domain::Rectilinear(m), true) => assert_eq!(m.meshes()[0].cells(), [2, 1, 1]),
                (Domain::Polyhedral(p), false) => check_two_hex(p),
                _ => panic!("{name}: wrong domain kind"),
            }
            assert_eq!(rho_y(&c, 0), (vec![1.2, 1.1], vec![0.001, 0.002]), "{name}");
        }
    }
    // A .pvd series of two .vti files and a .vtk.series of the same.
    let mut w = Xw {
        mode: Mode::Inline,
        zlib: true,
        h64: false,
        big: false,
        appended: Vec::new(),
    };
    let body = format!("<ImageData WholeExtent=\"0 2 0 1 0 1\" Origin=\"0 0 0\" Spacing=\"1 1 1\">\n<Piece Extent=\"0 2 0 1 0 1\">\n{}</Piece>\n</ImageData>\n", cd(&mut w, 2.0));
    std::fs::write(d.join("b.vti"), w.finish("ImageData", &body)).unwrap();
    std::fs::write(d.join("s.pvd"), "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n<DataSet timestep=\"10\" part=\"0\" file=\"a.vti\"/>\n<DataSet timestep=\"20\" part=\"0\" file=\"b.vti\"/>\n</Collection>\n</VTKFile>\n").unwrap();
    std::fs::write(
        d.join("s.vtk.series"),
        r#"{"file-series-version": "1.0", "files": [{"name": "a.vti", "time": 10}, {"name": "b.vti", "time": 20}]}"#,
    )
    .unwrap();
    for s in ["s.pvd", "s.vtk.series"] {
        let c = open(&d.join(s), &VtkOptions::default()).unwrap_or_else(|e| panic!("{s}: {e}"));
        assert_eq!(c.sources[0].info().times, vec![10.0, 20.0]);
        assert_eq!(rho_y(&c, 1).0, vec![2.4, 2.2]);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    /// A rigidly moved and scaled two-hex mesh: volumes scale by s³, the internal face stays
    /// shared, every face points outward, and the cell centres move with the mesh.
    #[test]
    fn moved_two_hex(angle in 0.0f64..std::f64::consts::TAU, axis in 0usize..3, s in 0.01f64..100.0, t in prop::array::uniform3(-1e3f64..1e3)) {
        let (c, si) = (angle.cos(), angle.sin());
        let rot = |p: [f64; 3]| -> [f64; 3] {
            let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
            let mut q = p;
            q[a] = c * p[a] - si * p[b];
            q[b] = si * p[a] + c * p[b];
            [s * q[0] + t[0], s * q[1] + t[1], s * q[2] + t[2]]
        };
        let pts: Vec<[f64; 3]> = TWO_HEX_PTS.iter().map(|&p| rot(p)).collect();
        let mut text = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 12 double\n".to_string();
        for p in &pts {
            text += &format!("{:e} {:e} {:e}\n", p[0], p[1], p[2]);
        }
        text += "CELLS 2 18\n8 0 1 4 3 6 7 10 9\n8 1 2 5 4 7 8 11 10\nCELL_TYPES 2\n12\n12\n";
        text += CD;
        let d = tmp("prop");
        let f = d.join("m.vtk");
        std::fs::write(&f, text).unwrap();
        let case = open(&f, &VtkOptions::default()).unwrap();
        let p = poly(&case.domain);
        prop_assert_eq!(p.internal_face_count(), 1);
        for v in p.cell_volumes() {
            prop_assert!((v / (s * s * s) - 1.0).abs() < 1e-9);
        }
        let want = rot([1.5, 0.5, 0.5]);
        for k in 0..3 {
            prop_assert!((p.cell_centres()[1][k] - want[k]).abs() < 1e-9 * (1.0 + s + t[k].abs()));
        }
        assert_outward(p);
    }
}
