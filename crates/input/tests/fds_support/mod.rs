//! Shared helpers of the FDS tests: temporary case folders and synthetic cases written with
//! `sightline_testkit::fds_writer` (layouts per shared/formats/fds.md).
#![allow(dead_code)]
use sightline_testkit::fds_writer::{self, MeshSpec, SmvWriter};
use std::path::{Path, PathBuf};

/// A temporary folder removed on drop.
pub struct Tmp(pub PathBuf);

impl Tmp {
    pub fn new(name: &str) -> Tmp {
        let p = std::env::temp_dir().join(format!("sightline-fds-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        Tmp(p)
    }
    pub fn path(&self, f: &str) -> PathBuf {
        self.0.join(f)
    }
    pub fn write(&self, f: &str, bytes: impl AsRef<[u8]>) -> PathBuf {
        let p = self.path(f);
        std::fs::write(&p, bytes).unwrap();
        p
    }
}

impl Drop for Tmp {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Two meshes of different resolution touching at x = 1 m; mesh A is stretched in x.
pub fn two_meshes() -> Vec<MeshSpec> {
    let a = MeshSpec {
        id: "A".into(),
        nodes: [vec![0.0, 0.1, 0.3, 0.6, 1.0], vec![0.0, 0.5, 1.0], vec![0.0, 0.5, 1.0]],
        obsts: Vec::new(),
        vents: Vec::new(),
    };
    let b = MeshSpec::uniform("B", [1.0, 0.0, 0.0], [2.0, 1.0, 1.0], [2, 3, 2]);
    vec![a, b]
}

/// Analytic test field (any units).
pub fn field(p: [f64; 3], t: f64) -> f32 {
    (1.0 + 10.0 * p[0] + 100.0 * p[1] + 1000.0 * p[2] + t) as f32
}

pub fn cells(m: &MeshSpec) -> [usize; 3] {
    [m.nodes[0].len() - 1, m.nodes[1].len() - 1, m.nodes[2].len() - 1]
}

/// Cell-centred 3-D slice values of `m` over cell bounds `b` (as FDS stores them: I1 lowered by
/// one, so file index 0 is the layer below the region; that layer gets `ghost`).
pub fn cell_slice_values(m: &MeshSpec, b: [i32; 6], t: f64, ghost: f32) -> Vec<f32> {
    let mut v = Vec::new();
    for kk in b[4]..=b[5] {
        for jj in b[2]..=b[3] {
            for ii in b[0]..=b[1] {
                if ii == b[0] || jj == b[2] || kk == b[4] {
                    v.push(ghost);
                    continue;
                }
                // FDS cell ii (1-based) lies between nodes ii-1 and ii.
                let c = |a: usize, i: i32| 0.5 * (m.nodes[a][i as usize - 1] + m.nodes[a][i as usize]);
                v.push(field([c(0, ii), c(1, jj), c(2, kk)], t));
            }
        }
    }
    v
}

/// Node-centred 3-D slice values of `m` over node bounds `b`.
pub fn node_slice_values(m: &MeshSpec, b: [i32; 6], t: f64) -> Vec<f32> {
    let mut v = Vec::new();
    for k in b[4]..=b[5] {
        for j in b[2]..=b[3] {
            for i in b[0]..=b[1] {
                v.push(field(
                    [m.nodes[0][i as usize], m.nodes[1][j as usize], m.nodes[2][k as usize]],
                    t,
                ));
            }
        }
    }
    v
}

pub const TIMES: [f64; 3] = [0.0, 2.5, 5.0];

/// Writes a slice file for `m` with bounds `b` over [`TIMES`].
pub fn write_slice(dir: &Tmp, file: &str, m: &MeshSpec, b: [i32; 6], cell: bool, label: &str, units: &str) -> PathBuf {
    let frames: Vec<(f32, Vec<f32>)> = TIMES
        .iter()
        .map(|&t| {
            (
                t as f32,
                if cell {
                    cell_slice_values(m, b, t, -7.0)
                } else {
                    node_slice_values(m, b, t)
                },
            )
        })
        .collect();
    dir.write(file, fds_writer::slice_file(label, "short", units, b, &frames))
}

/// Full-mesh bounds.
pub fn full(m: &MeshSpec) -> [i32; 6] {
    let c = cells(m);
    [0, c[0] as i32, 0, c[1] as i32, 0, c[2] as i32]
}

/// Writes a SMOKE3D file for `m` whose node bytes are `byte(i, j, k, frame)`.
pub fn write_s3d(dir: &Tmp, file: &str, m: &MeshSpec, nframes: usize, byte: impl Fn(usize, usize, usize, usize) -> u8) {
    let c = cells(m);
    let mut frames = Vec::new();
    for f in 0..nframes {
        let mut b = Vec::new();
        for k in 0..=c[2] {
            for j in 0..=c[1] {
                for i in 0..=c[0] {
                    b.push(byte(i, j, k, f));
                }
            }
        }
        frames.push((f as f32 * 1.5, b, false));
    }
    let (bytes, sz) = fds_writer::smoke3d_file(c, &frames, fds_writer::EmptyFrame::EmptyRecord);
    dir.write(file, bytes);
    dir.write(&format!("{file}.sz"), fds_writer::sz_file(&sz));
}

/// A `.smv` with the given meshes and entries.
pub fn smv(dir: &Tmp, meshes: Vec<MeshSpec>, entries: impl FnOnce(&mut SmvWriter)) -> PathBuf {
    let mut w = SmvWriter::new("case");
    w.meshes = meshes;
    entries(&mut w);
    dir.write("case.smv", w.text())
}

pub fn assert_close(a: f32, b: f32, tol: f32, what: &str) {
    assert!((a - b).abs() <= tol * b.abs().max(1.0), "{what}: {a} vs {b}");
}

pub fn exists(p: &Path) -> bool {
    p.exists()
}
