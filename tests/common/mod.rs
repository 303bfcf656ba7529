//! Helpers shared by the CLI tests: scene files around the shipped room-fire example.
#![allow(dead_code)]
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub mod cache;

/// The shipped example's data folder.
pub fn room_fire_data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/room_fire/data")
}

/// A scene on the shipped room fire, with `extra` TOML appended inside the given sections.
pub fn room_fire_scene(dir: &Path, out: &str, frames: &str, extra_output: &str) -> PathBuf {
    let text = format!(
        r#"[data]
path = "{data}"

[optics]
preset = "polystyrene"

[camera]
eye = [0.5, 15.0, 2.0]
look_at = [30.0, 15.0, 2.0]
up = [0.0, 0.0, 1.0]
viewport_distance_m = 1.0
viewport_width_m = 2.4
viewport_height_m = 1.6
resolution = [60, 40]

[frames]
{frames}

[output]
dir = "{out}"
{extra_output}
"#,
        data = room_fire_data().display()
    );
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// A scene file in `dir` for the committed two-mesh FDS fixture (`testdata/fds/room_fire_2mesh`):
/// a camera along the room at `resolution`, output `out`, no animation.
pub fn fds_fixture_scene(dir: &Path, resolution: [usize; 2]) -> PathBuf {
    let smv = Path::new(env!("CARGO_MANIFEST_DIR")).join("testdata/fds/room_fire_2mesh/model.smv");
    let scene = dir.join("scene.toml");
    std::fs::write(
        &scene,
        format!(
            "[data]\npath = \"{}\"\n[camera]\neye = [0.3, 3.9, 2.0]\nlook_at = [9.5, 3.9, 2.0]\nvertical_fov_deg = 60.0\nresolution = [{}, {}]\n[output]\ndir = \"out\"\nanimation = \"none\"\n",
            smv.display(),
            resolution[0],
            resolution[1]
        ),
    )
    .unwrap();
    scene
}

/// Runs the binary.
pub fn sightline(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sightline"))
        .args(args)
        .output()
        .unwrap()
}

/// All files under `dir` (relative names, sorted), with their bytes.
pub fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap())
        .filter(|e| e.path().is_file())
        .map(|e| {
            (
                e.file_name().to_string_lossy().to_string(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

use sightline_field::{Domain, Location, MultiMesh, SmokeFrame, SmokeQuantity};
use sightline_input::{Case, FrameReader, InputError, SolidEvent, SourceInfo, SourceKind};

/// A smoke source whose frame `i` is `f(i)`.
pub struct FnReader<F> {
    info: SourceInfo,
    f: F,
}

impl<F: Fn(usize) -> SmokeFrame + Send + Sync> FrameReader for FnReader<F> {
    fn info(&self) -> &SourceInfo {
        &self.info
    }
    fn read(&self, index: usize) -> Result<SmokeFrame, InputError> {
        Ok((self.f)(index))
    }
}

/// An in-memory case on `mesh` with cell data of `quantity` at `times`, frame `i` being `f(i)`.
pub fn synthetic_case(
    mesh: MultiMesh,
    quantity: SmokeQuantity,
    times: Vec<f64>,
    solid_events: Vec<SolidEvent>,
    f: impl Fn(usize) -> SmokeFrame + Send + Sync + 'static,
) -> Case {
    synthetic_case_at(mesh, Location::Cell, quantity, times, solid_events, f)
}

/// [`synthetic_case`] with the data at `location` (cells or nodes).
pub fn synthetic_case_at(
    mesh: MultiMesh,
    location: Location,
    quantity: SmokeQuantity,
    times: Vec<f64>,
    solid_events: Vec<SolidEvent>,
    f: impl Fn(usize) -> SmokeFrame + Send + Sync + 'static,
) -> Case {
    synthetic_case_in(Domain::Rectilinear(mesh), location, quantity, times, solid_events, f)
}

/// [`synthetic_case_at`] on any `domain` (rectilinear or polyhedral).
pub fn synthetic_case_in(
    domain: Domain,
    location: Location,
    quantity: SmokeQuantity,
    times: Vec<f64>,
    solid_events: Vec<SolidEvent>,
    f: impl Fn(usize) -> SmokeFrame + Send + Sync + 'static,
) -> Case {
    let info = SourceInfo {
        label: quantity.name().to_uppercase(),
        units: String::new(),
        quantity,
        location,
        kind: SourceKind::FdsSlice3d,
        times,
        files: vec![],
    };
    Case {
        domain,
        sources: vec![Box::new(FnReader { info, f })],
        warnings: vec![],
        format: "synthetic".into(),
        solid_events,
    }
}

/// The values of frame `frame` of the float32 array `name` (`optical_depth`, `map_<slug>`, …)
/// that a run wrote into `out`: its per-frame file `name_NNNN.npy` where there is one, else
/// that frame of the stacked `name.npy` (frames × rows × cols), so that the tests read the same
/// numbers whichever layout the run's `[output]` settings write.
pub fn frame_f32(out: &Path, name: &str, frame: usize) -> Vec<f32> {
    let single = out.join(format!("{name}_{frame:04}.npy"));
    if single.exists() {
        return npy_f32(&single);
    }
    let path = out.join(format!("{name}.npy"));
    let b = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let n = u16::from_le_bytes([b[8], b[9]]) as usize;
    let head = std::str::from_utf8(&b[10..10 + n]).unwrap();
    let shape: Vec<usize> = head
        .split("'shape': (")
        .nth(1)
        .and_then(|r| r.split(')').next())
        .unwrap_or_else(|| panic!("{}: no shape in {head}", path.display()))
        .split(',')
        .filter(|v| !v.trim().is_empty())
        .map(|v| v.trim().parse().unwrap())
        .collect();
    assert!(
        shape.len() == 3 && frame < shape[0],
        "{}: shape {shape:?}, frame {frame}",
        path.display()
    );
    let len = shape[1] * shape[2];
    let values = npy_f32(&path);
    assert_eq!(values.len(), shape[0] * len, "{}", path.display());
    values[frame * len..(frame + 1) * len].to_vec()
}

/// Values of a float32 NPY file.
pub fn npy_f32(path: &Path) -> Vec<f32> {
    let b = std::fs::read(path).unwrap();
    let n = u16::from_le_bytes([b[8], b[9]]) as usize;
    b[10 + n..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Issue 9: the root tests run over traversal method × mesh kind.

use sightline_field::{Patch, PolyMesh, RectGrid, Surface, SurfaceClass};
use sightline_render::traverse::{Method, Tracer};
use sightline_testkit::testmesh::{BoxSpec, CellShape};

/// The mesh kinds a box scene is built as.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshKind {
    /// One uniform rectilinear grid (`Domain::Rectilinear`), walked by `dda` / `march`.
    Rect,
    /// The same lattice as polyhedral hexahedra (`Domain::Polyhedral`), walked by `cell_walk` /
    /// `poly_march`. Its cell centres are the grid's, so nearest centre = containing cell.
    PolyHex,
    /// The same lattice, each lattice cell split into six tetrahedra (Kuhn split): faces on the
    /// lattice planes and diagonals, cell centres that are *not* the containing cell's nearest.
    PolyTet,
}

/// Every mesh kind.
pub const MESH_KINDS: [MeshKind; 3] = [MeshKind::Rect, MeshKind::PolyHex, MeshKind::PolyTet];

/// An explicit fixed step (m) that divides none of the tests' cell widths (0.25, 0.5, 1 m), so
/// steps straddle cell faces.
pub const ODD_STEP_M: f64 = 0.4;

/// Every traversal method: exact, the paper's fixed step at its default (half the smallest
/// cell) and at [`ODD_STEP_M`].
pub const METHODS: [Method; 3] = [
    Method::Exact,
    Method::FixedStep { step_m: None },
    Method::FixedStep {
        step_m: Some(ODD_STEP_M),
    },
];

/// Every (mesh kind, method) pair except rectilinear × exact, which the original tests run.
pub fn issue_9_combinations() -> Vec<(MeshKind, Method)> {
    MESH_KINDS
        .iter()
        .flat_map(|&k| METHODS.iter().map(move |&m| (k, m)))
        .filter(|&(k, m)| !(k == MeshKind::Rect && m == Method::Exact))
        .collect()
}

/// The `[trace]` section of a scene file selecting `method`.
pub fn trace_section(method: Method) -> String {
    match method {
        Method::Exact => "[trace]\nmethod = \"exact\"\n".to_string(),
        Method::FixedStep { step_m: None } => "[trace]\nmethod = \"fixed-step\"\n".to_string(),
        Method::FixedStep { step_m: Some(s) } => format!("[trace]\nmethod = \"fixed-step\"\nstep_m = {s:?}\n"),
    }
}

/// A solid block of a box scene: an obstruction named `name` filling `min..max` (m), aligned
/// with the lattice.
#[derive(Debug, Clone, Copy)]
pub struct Solid {
    /// Name of its surface.
    pub name: &'static str,
    /// Lower corner (m).
    pub min: [f64; 3],
    /// Upper corner (m).
    pub max: [f64; 3],
}

fn inside(p: [f64; 3], s: &Solid) -> bool {
    (0..3).all(|a| p[a] > s.min[a] && p[a] < s.max[a])
}

/// The box `lo..hi` with `n` lattice cells per axis, all sides walls, as `kind`. Solid `i` has
/// surface `i` in both kinds: on the rectilinear grid its cells are blocked (`block_box`, cells
/// whose centre lies inside); on a polyhedral mesh the cells whose centre lies inside are
/// removed and the faces they shared with the rest become one obstruction patch per solid (an
/// OpenFOAM mesh around an obstacle). The polyhedral sides are the test kit's six wall patches
/// (`xmin` … `zmax`, surfaces after the solids'), the rectilinear one the outer boundary.
pub fn box_domain(kind: MeshKind, lo: [f64; 3], hi: [f64; 3], n: [usize; 3], solids: &[Solid]) -> Domain {
    let surfaces: Vec<Surface> = solids
        .iter()
        .map(|s| Surface::new(s.name, SurfaceClass::Obstruction))
        .collect();
    let shape = match kind {
        MeshKind::Rect => {
            let mut grid = RectGrid::uniform("room", lo, hi, n).unwrap();
            for (i, s) in solids.iter().enumerate() {
                assert!(
                    grid.block_box(s.min, s.max, i as u32) > 0,
                    "solid {} fills no cell",
                    s.name
                );
            }
            return Domain::Rectilinear(MultiMesh::new(vec![grid], surfaces, vec![]).unwrap());
        }
        MeshKind::PolyHex => CellShape::Hex,
        MeshKind::PolyTet => CellShape::Tet6,
    };
    let mesh = BoxSpec::uniform(lo, hi, n, shape).build().unwrap();
    Domain::Polyhedral(carve(&mesh, solids, surfaces))
}

/// `mesh` without the cells whose centre lies inside a solid; faces between a kept cell and a
/// cell of solid `i` become patch `solid i` (surface `i`, oriented out of the kept cell), the
/// mesh's own patches follow the solids' surfaces.
fn carve(mesh: &PolyMesh, solids: &[Solid], mut surfaces: Vec<Surface>) -> PolyMesh {
    let k = surfaces.len() as u32;
    let solid_of: Vec<Option<usize>> = mesh
        .cell_centres()
        .iter()
        .map(|&c| solids.iter().position(|s| inside(c, s)))
        .collect();
    for (i, s) in solids.iter().enumerate() {
        assert!(solid_of.contains(&Some(i)), "solid {} holds no cell centre", s.name);
    }
    let mut new_id = vec![u32::MAX; mesh.cell_count()];
    let mut next = 0u32;
    for (c, s) in solid_of.iter().enumerate() {
        if s.is_none() {
            new_id[c] = next;
            next += 1;
        }
    }
    let (owner, neighbour) = (mesh.owner(), mesh.neighbour());
    let mut face_offsets = vec![0u32];
    let mut face_points: Vec<u32> = Vec::new();
    let (mut owners, mut neighbours) = (Vec::new(), Vec::new());
    let mut push = |pts: &[u32], reverse: bool, face_offsets: &mut Vec<u32>| {
        if reverse {
            face_points.extend(pts.iter().rev());
        } else {
            face_points.extend_from_slice(pts);
        }
        face_offsets.push(face_points.len() as u32);
    };
    // Internal faces between kept cells.
    let mut walls: Vec<Vec<(usize, bool, u32)>> = vec![Vec::new(); solids.len()];
    for f in 0..mesh.internal_face_count() {
        let (o, n) = (owner[f] as usize, neighbour[f] as usize);
        match (solid_of[o], solid_of[n]) {
            (None, None) => {
                push(mesh.face(f), false, &mut face_offsets);
                owners.push(new_id[o]);
                neighbours.push(new_id[n]);
            }
            (None, Some(s)) => walls[s].push((f, false, new_id[o])),
            (Some(s), None) => walls[s].push((f, true, new_id[n])),
            (Some(_), Some(_)) => {}
        }
    }
    let mut patches = Vec::new();
    let mut start = neighbours.len() as u32;
    for p in mesh.patches() {
        let mut count = 0;
        for f in p.start..p.start + p.count {
            let o = owner[f as usize] as usize;
            if solid_of[o].is_none() {
                push(mesh.face(f as usize), false, &mut face_offsets);
                owners.push(new_id[o]);
                count += 1;
            }
        }
        patches.push(Patch {
            surface: p.surface + k,
            start,
            count,
            ..p.clone()
        });
        start += count;
    }
    for (i, faces) in walls.iter().enumerate() {
        for &(f, reverse, cell) in faces {
            push(mesh.face(f), reverse, &mut face_offsets);
            owners.push(cell);
        }
        patches.push(Patch {
            name: format!("solid {i}"),
            kind: "wall".into(),
            start,
            count: faces.len() as u32,
            surface: i as u32,
        });
        start += faces.len() as u32;
    }
    surfaces.extend(mesh.surfaces().iter().cloned());
    PolyMesh::new(
        mesh.points().to_vec(),
        face_offsets,
        face_points,
        owners,
        neighbours,
        patches,
        surfaces,
    )
    .unwrap()
}

/// Cell centres of `domain` in global cell order (m).
pub fn cell_centres(domain: &Domain) -> Vec<[f64; 3]> {
    match domain {
        Domain::Rectilinear(mm) => {
            let mut out = Vec::with_capacity(mm.cell_count());
            for g in mm.meshes() {
                let [nx, ny, nz] = g.cells();
                let c = |a: usize, i: usize| 0.5 * (g.nodes(a)[i] + g.nodes(a)[i + 1]);
                for k in 0..nz {
                    for j in 0..ny {
                        for i in 0..nx {
                            out.push([c(0, i), c(1, j), c(2, k)]);
                        }
                    }
                }
            }
            out
        }
        Domain::Polyhedral(p) => p.cell_centres().to_vec(),
    }
}

/// The step (m) a fixed-step `method` takes on `domain` (`None` for exact), as the tracer
/// chooses it (the default is half the smallest cell).
pub fn step_of(domain: &Domain, method: Method) -> Option<f64> {
    Tracer::new(domain, method).unwrap().step()
}
