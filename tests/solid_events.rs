//! An obstruction removed during the run (FDS HIDE_OBST) stops blocking rays from that time on:
//! before, the axis ray stops at the block (τ = α·5 m); after, it reaches the far wall
//! (τ = α·10 m). Also the FDS reader's mapping of HIDE_OBST lines to solid events.
use sightline::{render_case, Plan};
use sightline_field::{Domain, Location, MultiMesh, RectGrid, SmokeFrame, SmokeQuantity, Surface, SurfaceClass};
use sightline_input::{Case, FrameReader, InputError, SolidEvent, SourceInfo, SourceKind};

struct Uniform {
    info: SourceInfo,
    cells: usize,
}
impl FrameReader for Uniform {
    fn info(&self) -> &SourceInfo {
        &self.info
    }
    fn read(&self, _: usize) -> Result<SmokeFrame, InputError> {
        Ok(SmokeFrame::Extinction(vec![0.1; self.cells]))
    }
}

fn npy_f32(path: &std::path::Path) -> Vec<f32> {
    let b = std::fs::read(path).unwrap();
    let n = u16::from_le_bytes([b[8], b[9]]) as usize;
    b[10 + n..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

#[test]
fn a_hidden_obstruction_stops_blocking_from_its_time_on() {
    let mut grid = RectGrid::uniform("room", [0.0; 3], [10.0, 4.0, 3.0], [20, 8, 6]).unwrap();
    grid.block_box([5.0, 0.0, 0.0], [6.0, 4.0, 3.0], 0);
    let cells = grid.cell_count();
    let mm = MultiMesh::new(
        vec![grid],
        vec![Surface::new("partition", SurfaceClass::Obstruction)],
        vec![],
    )
    .unwrap();
    let info = SourceInfo {
        label: "EXTINCTION COEFFICIENT".into(),
        units: "1/m".into(),
        quantity: SmokeQuantity::Extinction,
        location: Location::Cell,
        kind: SourceKind::FdsSlice3d,
        times: vec![0.0, 1.0, 2.0, 3.0],
        files: vec![],
    };
    let case = Case {
        domain: Domain::Rectilinear(mm),
        sources: vec![Box::new(Uniform { info, cells })],
        warnings: vec![],
        format: "synthetic".into(),
        solid_events: vec![SolidEvent {
            time_s: 2.0,
            surface: 0,
            present: false,
        }],
    };
    assert_eq!(case.removed_solids_at(1.9), Vec::<u32>::new());
    assert_eq!(case.removed_solids_at(2.0), vec![0]);
    let dir = tempfile::tempdir().unwrap();
    let scene = format!(
        "[data]\npath = \"{d}/input/none.smv\"\n[camera]\neye = [0.0, 2.0, 1.5]\ndirection = [1.0, 0.0, 0.0]\nvertical_fov_deg = 10.0\nresolution = [1, 1]\n[output]\ndir = \"{d}/out\"\nanimation = \"none\"\n",
        d = dir.path().display()
    );
    let plan = Plan::from_str(&scene, &dir.path().join("scene.toml")).unwrap();
    let summary = render_case(&plan, case, true).unwrap();
    assert!(
        summary.warnings.iter().any(|w| w.contains("2 geometry states")),
        "{:?}",
        summary.warnings
    );
    for (frame, want) in [(0, 0.5), (1, 0.5), (2, 1.0), (3, 1.0)] {
        let tau = npy_f32(&dir.path().join(format!("out/optical_depth_{frame:04}.npy")))[0] as f64;
        assert!((tau - want).abs() < 1e-6, "frame {frame}: τ = {tau}, want {want}");
    }
}
