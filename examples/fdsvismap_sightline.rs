//! sightline's side of the fdsvismap comparison (`tools/fdsvismap_compare.py`): the floor maps
//! of fdsvismap's room-fire example from the same 2-D extinction plane (SLCC PBZ = 2.0 m, the
//! cell layer 2.0–2.1 m), one map per sign at fdsvismap's settings: eye height 2.05 m (the
//! layer's centre, where fdsvismap takes the obstructions), 0.1 m points on the cell centres of
//! the whole 20 × 10 m floor, C = 3, signs that face one way (normal from fdsvismap's alpha,
//! clockwise from +y) with the 30 m cap (`max_distance_m`), and fdsvismap's "visual
//! obstruction" x 8–8.8, y 4.6–4.8 m added to the slab as a solid.
//!
//! Usage: `cargo run --release --example fdsvismap_sightline -- <model.smv> <out dir>`; writes
//! `sightline_sign<k>_t<t>.npy` (uint8, rows from the smallest y up: 0 not visible, 1 visible,
//! 2 no data) for signs 1–4 at t = 60, 120, 180 s.
use sightline_analysis::maps::Looked;
use sightline_analysis::{Facing, MapSpec, MapView};
use sightline_field::{Domain, MultiMesh, SmokeFrame, Surface, SurfaceClass};
use sightline_input::fds::{self, FdsOptions};
use sightline_input::SourceKind;
use sightline_render::compose::Sign;
use sightline_render::traverse::{Method, Tracer};
use std::io::Write;
use std::path::Path;

/// fdsvismap's example signs: id, x, y (m), alpha (degrees clockwise from +y); sign 4 is sign 1
/// moved 1 cm north (fdsvismap snaps sign 1, on the cell boundary y = 4.8 m, into the visual
/// obstruction's cell below it, so it never sees it; 4.81 m snaps to the gas cell above).
const SIGNS: [(u32, f64, f64, f64); 4] = [
    (1, 8.4, 4.8, 0.0),
    (2, 9.8, 4.0, 270.0),
    (3, 17.0, 10.0, 180.0),
    (4, 8.4, 4.81, 0.0),
];
const EYE_Z: f64 = 2.05;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (smv, out) = match &args[..] {
        [_, s, o] => (Path::new(s), Path::new(o)),
        _ => return Err("usage: fdsvismap_sightline <model.smv> <out dir>".into()),
    };
    std::fs::create_dir_all(out)?;
    let opts = FdsOptions {
        prefer: Some(SourceKind::FdsSlice2d),
        ..FdsOptions::default()
    };
    let case = fds::open(smv, &opts)?;
    let source = case
        .sources
        .iter()
        .find(|s| s.info().label.ends_with("EXTINCTION COEFFICIENT"))
        .ok_or("no 2-D extinction plane")?;
    let Some(Domain::Rectilinear(slab)) = source.domain() else {
        return Err("the source has no slab".into());
    };
    let domain = Domain::Rectilinear(with_visual_obstruction(slab)?);
    let tracer = Tracer::new(&domain, Method::Exact)?;
    let location = source.info().location;
    let times = &source.info().times;
    for (id, x, y, alpha) in SIGNS {
        let a = alpha.to_radians();
        let normal = [a.sin(), a.cos(), 0.0];
        // A 0.1 m square facing `normal`, centred at (x, y, EYE_Z).
        let across = [normal[1], -normal[0], 0.0];
        let rect = Sign {
            name: format!("sign {id}"),
            corner: [x - 0.05 * across[0], y - 0.05 * across[1], EYE_Z - 0.05],
            edge_u: [0.1 * across[0], 0.1 * across[1], 0.0],
            edge_v: [0.0, 0.0, 0.1],
            colour: [0.0, 0.8, 0.2],
        };
        let looked = Looked {
            rect: &rect,
            visibility_factor: 3.0,
            facing: Facing {
                normal: Some(normal),
                max_distance_m: Some(30.0),
            },
        };
        let spec = MapSpec {
            name: format!("sign {id}"),
            targets: vec![rect.name.clone()],
            z_m: EYE_Z,
            spacing_m: 0.1,
            min_xy: Some([0.0, 0.0]),
            max_xy: Some([20.0, 10.0]),
        };
        let view = MapView::prepare(&tracer, domain.bounds(), location, &spec, &[looked])?;
        for t in [60.0, 120.0, 180.0] {
            let f = (0..times.len())
                .min_by(|&i, &j| (times[i] - t).abs().total_cmp(&(times[j] - t).abs()))
                .ok_or("no frames")?;
            let k = match source.read(f)? {
                SmokeFrame::Extinction(k) => k,
                _ => return Err("not an extinction frame".into()),
            };
            let frame = view.frame(&k)?;
            let (nx, ny) = (view.grid.nx, view.grid.ny);
            // Map row 0 is the largest y; the file's row 0 is the smallest, as fdsvismap's.
            let mut cells = vec![0u8; nx * ny];
            for r in 0..ny {
                for c in 0..nx {
                    let p = r * nx + c;
                    let v = if frame.optical_depth[p].is_nan() {
                        2
                    } else {
                        u8::from(frame.sees[p])
                    };
                    cells[(ny - 1 - r) * nx + c] = v;
                }
            }
            let path = out.join(format!("sightline_sign{id}_t{}.npy", t as u32));
            write_npy_u8(&path, ny, nx, &cells)?;
            println!(
                "sign {id} t = {t} s (frame at {} s): {} of {} points see it",
                times[f],
                frame.sees.iter().filter(|&&s| s).count(),
                frame.points
            );
        }
    }
    Ok(())
}

/// The slab with fdsvismap's visual obstruction (x 8–8.8, y 4.6–4.8 m, the closed door) as one
/// more solid.
fn with_visual_obstruction(slab: &MultiMesh) -> Result<MultiMesh, Box<dyn std::error::Error>> {
    let all = slab.surfaces();
    let mut surfaces = all[..all.len() - 1].to_vec();
    let s = surfaces.len() as u32;
    surfaces.push(Surface::new("visual obstruction", SurfaceClass::Obstruction));
    let (lo, hi) = slab.bounds();
    let mut grids = slab.meshes().to_vec();
    for g in &mut grids {
        g.block_box([8.0, 4.6, lo[2]], [8.8, 4.8, hi[2]], s);
    }
    let mut mm = MultiMesh::new(grids, surfaces, slab.openings().to_vec())?;
    mm.set_vents(slab.vents().to_vec());
    Ok(mm)
}

/// A 2-D uint8 array as `.npy` (format 1.0).
fn write_npy_u8(path: &Path, rows: usize, cols: usize, data: &[u8]) -> std::io::Result<()> {
    let mut header = format!("{{'descr': '|u1', 'fortran_order': False, 'shape': ({rows}, {cols}), }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut f = std::fs::File::create(path)?;
    f.write_all(b"\x93NUMPY\x01\x00")?;
    f.write_all(&(header.len() as u16).to_le_bytes())?;
    f.write_all(header.as_bytes())?;
    f.write_all(data)
}
