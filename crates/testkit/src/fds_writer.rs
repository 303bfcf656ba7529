//! Writers of FDS-format files, for tests, fixtures and fuzz seeds (FDS cannot run here).
//! Used by the tests of `sightline-input` (`crates/input/tests/fds_*.rs`).
//!
//! Role: produce `.sf`, `.s3d`, `.s3d.sz`, `.q` bytes and `.smv` text laid out as FDS writes
//! them (fds.md §2–§5; Fortran unformatted sequential records, little-endian). The slice writer
//! reproduces real FDS 6.7.9 files byte for byte (checked in `crates/input/tests/fds_real.rs`).
//!
//! Invariants: output is deterministic; numbers are formatted with FDS's Fortran edit
//! descriptors where the reader depends on them (F14.5 node coordinates, I5/I6 integers).
use std::fmt::Write as _;

/// Appends one Fortran record (marker, payload, marker) to `out`.
pub fn record(out: &mut Vec<u8>, payload: &[u8]) {
    let n = (payload.len() as i32).to_le_bytes();
    out.extend_from_slice(&n);
    out.extend_from_slice(payload);
    out.extend_from_slice(&n);
}

/// A 30-character blank-padded label (longer labels are cut).
pub fn label30(s: &str) -> [u8; 30] {
    let mut b = [b' '; 30];
    for (d, c) in b.iter_mut().zip(s.bytes()) {
        *d = c;
    }
    b
}

fn f32s(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn i32s(v: &[i32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// Bytes of a slice file: header (label, short label, units, bounds) and frames (time, values).
pub fn slice_file(label: &str, short: &str, units: &str, bounds: [i32; 6], frames: &[(f32, Vec<f32>)]) -> Vec<u8> {
    let mut out = Vec::new();
    record(&mut out, &label30(label));
    record(&mut out, &label30(short));
    record(&mut out, &label30(units));
    record(&mut out, &i32s(&bounds));
    for (t, v) in frames {
        record(&mut out, &t.to_le_bytes());
        record(&mut out, &f32s(v));
    }
    out
}

/// FDS run-length encoding (fds.md §4.2): runs of 4–254 equal bytes become `255 v n`, shorter
/// runs are literal, longer runs are split at 254.
pub fn rle_encode(input: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < input.len() {
        let v = input[i];
        let mut n = 1;
        while i + n < input.len() && input[i + n] == v && n < 254 {
            n += 1;
        }
        if n >= 4 {
            out.extend_from_slice(&[255, v, n as u8]);
        } else {
            out.extend(std::iter::repeat_n(v, n));
        }
        i += n;
    }
    out
}

/// One `.sz` line: time, n_in, n_out, max byte.
pub type SzRow = (f32, usize, usize, f32);

/// How a SMOKE3D writer treats a frame whose RLE output is empty.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EmptyFrame {
    /// Old writers (S4): no byte record.
    Omit,
    /// New writers (S5): an empty record.
    EmptyRecord,
}

/// Bytes of a SMOKE3D file for a mesh of `cells`; each frame is (time, node bytes, force_empty):
/// a frame with `force_empty` is written with n_out = 0 as `empty` says.
pub fn smoke3d_file(cells: [usize; 3], frames: &[(f32, Vec<u8>, bool)], empty: EmptyFrame) -> (Vec<u8>, Vec<SzRow>) {
    let mut out = Vec::new();
    let n_in = (cells[0] + 1) * (cells[1] + 1) * (cells[2] + 1);
    record(
        &mut out,
        &i32s(&[1, 0, 0, cells[0] as i32, 0, cells[1] as i32, 0, cells[2] as i32]),
    );
    let mut sz = Vec::new();
    for (t, bytes, force_empty) in frames {
        let enc = if *force_empty { Vec::new() } else { rle_encode(bytes) };
        record(&mut out, &t.to_le_bytes());
        record(&mut out, &i32s(&[n_in as i32, enc.len() as i32]));
        if !enc.is_empty() || empty == EmptyFrame::EmptyRecord {
            record(&mut out, &enc);
        }
        let maxv = bytes.iter().copied().max().unwrap_or(0) as f32;
        sz.push((*t, n_in, enc.len(), maxv));
    }
    (out, sz)
}

/// Text of a `.s3d.sz` file for (time, n_in, n_out, max) lines.
pub fn sz_file(lines: &[SzRow]) -> String {
    let mut s = String::from("           0\n");
    for (t, a, b, m) in lines {
        let _ = writeln!(s, "{t:15.7E} {a:11} {b:11} {m:15.7E}");
    }
    s
}

/// Bytes of a Plot3D `.q` file with `nodes` per axis and five quantities (each nodes-long).
pub fn plot3d_file(nodes: [usize; 3], quantities: &[Vec<f32>; 5]) -> Vec<u8> {
    let mut out = Vec::new();
    record(&mut out, &i32s(&[nodes[0] as i32, nodes[1] as i32, nodes[2] as i32]));
    record(&mut out, &f32s(&[0.0; 4]));
    let all: Vec<f32> = quantities.iter().flat_map(|q| q.iter().copied()).collect();
    record(&mut out, &f32s(&all));
    out
}

/// Opacity byte FDS writes for soot density `rho` (kg/m³), mass extinction `km` (m²/kg) and
/// first-cell width `dx` (m): NINT(254·(1 − exp(−km·dx·max(0,ρ)))).
pub fn soot_byte(rho: f64, km: f64, dx: f64) -> u8 {
    (254.0 * (1.0 - (-km * dx * rho.max(0.0)).exp()))
        .round()
        .clamp(0.0, 254.0) as u8
}

/// An obstruction for [`SmvWriter`]: node index box and surface index of all faces.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstSpec {
    /// Node index bounds i1 i2 j1 j2 k1 k2.
    pub ijk: [i64; 6],
    /// Surface index of every face.
    pub surface: i64,
    /// Optional `! ID`.
    pub id: Option<String>,
}

/// A vent for [`SmvWriter`].
#[derive(Debug, Clone, PartialEq)]
pub struct VentSpec {
    /// Node index bounds.
    pub ijk: [i64; 6],
    /// Surface index.
    pub surface: i64,
}

/// A mesh for [`SmvWriter`].
#[derive(Debug, Clone, PartialEq)]
pub struct MeshSpec {
    /// Mesh ID.
    pub id: String,
    /// Node coordinates per axis (m).
    pub nodes: [Vec<f64>; 3],
    /// Obstructions.
    pub obsts: Vec<ObstSpec>,
    /// Vents.
    pub vents: Vec<VentSpec>,
}

impl MeshSpec {
    /// A uniform mesh.
    pub fn uniform(id: &str, min: [f64; 3], max: [f64; 3], cells: [usize; 3]) -> MeshSpec {
        let axis = |a: usize| {
            (0..=cells[a])
                .map(|i| min[a] + (max[a] - min[a]) * i as f64 / cells[a] as f64)
                .collect()
        };
        MeshSpec {
            id: id.to_string(),
            nodes: [axis(0), axis(1), axis(2)],
            obsts: Vec::new(),
            vents: Vec::new(),
        }
    }
    fn cells(&self) -> [usize; 3] {
        [
            self.nodes[0].len().saturating_sub(1),
            self.nodes[1].len().saturating_sub(1),
            self.nodes[2].len().saturating_sub(1),
        ]
    }
    fn coord(&self, a: usize, i: i64) -> f64 {
        self.nodes[a].get(i.max(0) as usize).copied().unwrap_or(0.0)
    }
}

/// Builds `.smv` text in FDS's layout (global section, mesh blocks, then output entries).
#[derive(Debug, Clone, Default)]
pub struct SmvWriter {
    /// Version line, e.g. `FDS6.7.9-0-gec52dee-HEAD`.
    pub version: String,
    /// CHID.
    pub chid: String,
    /// Surfaces: (name, RGB).
    pub surfaces: Vec<(String, [f32; 3])>,
    /// Meshes.
    pub meshes: Vec<MeshSpec>,
    /// Output entries, already formatted (see the `*_entry` methods).
    pub entries: String,
    /// NMESHES to write (None = the real count).
    pub nmeshes_override: Option<usize>,
}

impl SmvWriter {
    /// A writer with FDS's default surfaces (INERT, OPEN, MIRROR).
    pub fn new(chid: &str) -> SmvWriter {
        SmvWriter {
            version: "FDS6.7.9-0-gec52dee-HEAD".into(),
            chid: chid.into(),
            surfaces: vec![
                ("INERT".into(), [1.0, 0.8, 0.4]),
                ("OPEN".into(), [1.0, 0.0, 1.0]),
                ("MIRROR".into(), [1.0, 0.8, 0.4]),
            ],
            meshes: Vec::new(),
            entries: String::new(),
            nmeshes_override: None,
        }
    }

    /// Adds a slice entry (`SLCF` when `cell` is false, `SLCC` when true) for 1-based `mesh`.
    #[allow(clippy::too_many_arguments)]
    pub fn slice_entry(
        &mut self,
        cell: bool,
        mesh: usize,
        bounds: [i32; 6],
        slcf_index: usize,
        file: &str,
        label: &str,
        short: &str,
        units: &str,
    ) {
        let kw = if cell { "SLCC" } else { "SLCF" };
        let _ = write!(self.entries, "{kw}{mesh:6} # STRUCTURED &");
        for b in bounds {
            let _ = write!(self.entries, "{b:6}");
        }
        let _ = writeln!(
            self.entries,
            " !{slcf_index:7}{:7}\n {file}\n {label}\n {short}\n {units}",
            if cell { 1 } else { 0 }
        );
    }

    /// Adds a `SMOKF3D` entry.
    pub fn smoke3d_entry(&mut self, mesh: usize, km: Option<f64>, file: &str, label: &str, units: &str) {
        let k = km.map(|k| format!("{k:11.3}")).unwrap_or_default();
        let _ = writeln!(self.entries, "SMOKF3D{mesh:6}{k}\n {file}\n {label}\n rho_C\n {units}");
    }

    /// Adds a `PL3D` entry.
    pub fn plot3d_entry(&mut self, time: f64, mesh: usize, file: &str, q: &[(&str, &str); 5]) {
        let _ = writeln!(self.entries, "PL3D {time:11.2}{mesh:6}\n {file}");
        for (l, u) in q {
            let _ = writeln!(self.entries, " {l}\n {}\n {u}", l.to_ascii_lowercase());
        }
    }

    /// Adds a raw line block.
    pub fn raw(&mut self, text: &str) {
        self.entries.push_str(text);
    }

    /// The `.smv` text.
    pub fn text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "TITLE\n {}\n\nFDSVERSION\n{}\n\nCHID\n {}\n",
            self.chid, self.version, self.chid
        );
        let _ = writeln!(
            s,
            "NMESHES\n{:6}\n\nTIMES\n      0.000     10.000\n",
            self.nmeshes_override.unwrap_or(self.meshes.len())
        );
        for (name, rgb) in &self.surfaces {
            let _ = writeln!(
                s,
                "SURFACE\n {name:<60}\n 5000.00    1.00\n 0      1.00000      1.00000{:13.5}{:13.5}{:13.5}      1.00000\n null\n",
                rgb[0], rgb[1], rgb[2]
            );
        }
        for m in &self.meshes {
            let c = m.cells();
            let _ = writeln!(s, "OFFSET\n      0.00000      0.00000      0.00000\n");
            let _ = writeln!(s, "GRID   {}\n{:5}{:5}{:5}    0\n", m.id, c[0], c[1], c[2]);
            let _ = writeln!(
                s,
                "PDIM\n{:14.5}{:14.5}{:14.5}{:14.5}{:14.5}{:14.5}       0.00000       0.00000       0.00000\n",
                m.nodes[0].first().unwrap_or(&0.0),
                m.nodes[0].last().unwrap_or(&0.0),
                m.nodes[1].first().unwrap_or(&0.0),
                m.nodes[1].last().unwrap_or(&0.0),
                m.nodes[2].first().unwrap_or(&0.0),
                m.nodes[2].last().unwrap_or(&0.0)
            );
            for (a, kw) in ["TRNX", "TRNY", "TRNZ"].iter().enumerate() {
                let _ = writeln!(s, "{kw}\n    0");
                for (i, x) in m.nodes[a].iter().enumerate() {
                    let _ = writeln!(s, "{i:5}{x:14.5}");
                }
                s.push('\n');
            }
            let _ = writeln!(s, "OBST\n{:12}", m.obsts.len());
            for (k, o) in m.obsts.iter().enumerate() {
                let _ = write!(
                    s,
                    "{:14.5}{:14.5}{:14.5}{:14.5}{:14.5}{:14.5}{:7}",
                    m.coord(0, o.ijk[0]),
                    m.coord(0, o.ijk[1]),
                    m.coord(1, o.ijk[2]),
                    m.coord(1, o.ijk[3]),
                    m.coord(2, o.ijk[4]),
                    m.coord(2, o.ijk[5]),
                    k + 1
                );
                for _ in 0..6 {
                    let _ = write!(s, "{:4}", o.surface);
                }
                if let Some(id) = &o.id {
                    let _ = write!(s, "  ! {id}");
                }
                s.push('\n');
            }
            for o in &m.obsts {
                for v in o.ijk {
                    let _ = write!(s, "{v:5}");
                }
                let _ = writeln!(s, "   -1   -1");
            }
            let _ = writeln!(s, "\nVENT\n{:5}    0", m.vents.len());
            for (k, v) in m.vents.iter().enumerate() {
                let _ = writeln!(
                    s,
                    "{:14.5}{:14.5}{:14.5}{:14.5}{:14.5}{:14.5}{:6}{:4}    -999.00000    -999.00000    -999.00000",
                    m.coord(0, v.ijk[0]),
                    m.coord(0, v.ijk[1]),
                    m.coord(1, v.ijk[2]),
                    m.coord(1, v.ijk[3]),
                    m.coord(2, v.ijk[4]),
                    m.coord(2, v.ijk[5]),
                    k + 1,
                    v.surface
                );
            }
            for v in &m.vents {
                for x in v.ijk {
                    let _ = write!(s, "{x:5}");
                }
                let _ = writeln!(s, "  -99    0");
            }
            let _ = writeln!(s, "\nCVENT\n    0\n\n");
        }
        s.push_str(&self.entries);
        s
    }
}
