//! General polyhedra: hexes merged into larger cells, convex ones with split (coplanar) faces
//! and non-convex L-shaped ones, walked exactly.
//!
//! Truth: the box chord (slab formula) and per-layer chords for a field layered in z (the merged
//! groups stay inside one layer), tolerance 1e-9 relative; every segment's midpoint lies in its
//! cell (the union of the merged hexes, checked on the lattice).
use proptest::prelude::*;
use sightline_field::PolyMesh;
use sightline_render::traverse::cell_walk::CellWalker;
use sightline_render::{Ray, Segment};
use sightline_testkit::testmesh::{box_exit, merge_cells, slab_length, BoxSpec, CellShape};
use std::sync::OnceLock;

const LO: [f64; 3] = [0.0, 0.0, 0.0];
const HI: [f64; 3] = [3.0, 2.0, 2.0];
const N: [usize; 3] = [6, 4, 4];
const ZS: [f64; 5] = [0.0, 0.3, 1.0, 1.2, 2.0];
const ALPHA: [f64; 4] = [0.4, 1.7, 0.05, 0.9];

struct Merged {
    name: &'static str,
    mesh: PolyMesh,
    walker: CellWalker,
    /// New cell of each lattice hex.
    group: Vec<u32>,
}

fn lattice(i: usize, j: usize, k: usize) -> usize {
    i + N[0] * (j + N[1] * k)
}

fn renumber(raw: Vec<u32>) -> Vec<u32> {
    // Make ids contiguous in order of first appearance.
    let mut map = std::collections::HashMap::new();
    raw.iter()
        .map(|r| {
            let n = map.len() as u32;
            *map.entry(*r).or_insert(n)
        })
        .collect()
}

fn cases() -> &'static [Merged] {
    static C: OnceLock<Vec<Merged>> = OnceLock::new();
    C.get_or_init(|| {
        let mut spec = BoxSpec::uniform(LO, HI, N, CellShape::Hex);
        spec.zs = ZS.to_vec();
        let hex = spec.build().unwrap();
        let n = hex.cell_count();
        let mut out = Vec::new();
        // Pairs along x: 2×1×1 boxes whose ±y and ±z sides are two coplanar faces.
        let pairs: Vec<u32> = (0..n)
            .map(|c| {
                let (i, j, k) = (c % N[0], (c / N[0]) % N[1], c / (N[0] * N[1]));
                lattice(i / 2 * 2, j, k) as u32
            })
            .collect();
        // L shapes: in every 2×2 block in xy, three hexes form an L, the fourth stays alone.
        let ls: Vec<u32> = (0..n)
            .map(|c| {
                let (i, j, k) = (c % N[0], (c / N[0]) % N[1], c / (N[0] * N[1]));
                let (bi, bj) = (i / 2 * 2, j / 2 * 2);
                // The lone hex alternates corners from block to block.
                let lone = [(1, 1), (0, 1), (1, 0), (0, 0)][(bi / 2 + bj / 2 + k) % 4];
                if (i - bi, j - bj) == lone {
                    c as u32
                } else {
                    lattice(bi + 1 - lone.0, bj + 1 - lone.1, k) as u32
                }
            })
            .collect();
        for (name, raw) in [("pairs", pairs), ("L", ls)] {
            let group = renumber(raw);
            let mesh = merge_cells(&hex, &group).unwrap();
            let walker = CellWalker::new(&mesh);
            out.push(Merged {
                name,
                mesh,
                walker,
                group,
            });
        }
        out
    })
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()) + 1e-12
}

/// The lattice hex holding `p` (p strictly inside a hex), by coordinates.
fn hex_of(p: [f64; 3]) -> Option<usize> {
    let ix = (p[0] / 0.5).floor();
    let iy = (p[1] / 0.5).floor();
    let iz = ZS.windows(2).position(|w| p[2] > w[0] && p[2] < w[1])?;
    (ix >= 0.0 && iy >= 0.0 && (ix as usize) < N[0] && (iy as usize) < N[1])
        .then(|| lattice(ix as usize, iy as usize, iz))
}

fn check(case: &Merged, o: [f64; 3], d: [f64; 3]) -> Result<(), String> {
    let Some(ray) = Ray::new(o, d) else { return Ok(()) };
    let (chord, _) = box_exit(LO, HI, ray.origin, ray.dir).unwrap();
    let mut segs: Vec<Segment> = Vec::new();
    let hit = case
        .walker
        .trace(&case.mesh, &ray, &mut segs)
        .map_err(|e| format!("{} {ray:?}: {e}", case.name))?;
    let mut t = 0.0;
    for s in &segs {
        if s.t0 != t || s.t1 <= s.t0 {
            return Err(format!("{} {ray:?}: {s:?} after {t}", case.name));
        }
        t = s.t1;
        // The midpoint's lattice hex belongs to the segment's cell (skip midpoints on lattice
        // planes, where two hexes meet).
        let p = ray.at(0.5 * (s.t0 + s.t1));
        let on_plane = (0..2).any(|a| ((p[a] / 0.5).round() * 0.5 - p[a]).abs() < 1e-9)
            || ZS.iter().any(|z| (p[2] - z).abs() < 1e-9);
        if let (false, Some(h)) = (on_plane, hex_of(p)) {
            if case.group[h] != s.cell {
                return Err(format!(
                    "{} {ray:?}: midpoint {p:?} of {s:?} is in hex {h} of cell {}",
                    case.name, case.group[h]
                ));
            }
        }
    }
    if !close(t, chord) || t != hit.t {
        return Err(format!(
            "{} {ray:?}: ends at {t}, hit {}, chord {chord}",
            case.name, hit.t
        ));
    }
    // Layered τ (cells lie within one layer).
    let layer = |c: u32| {
        let z = case.mesh.cell_centres()[c as usize][2];
        ZS.windows(2).position(|w| z > w[0] && z < w[1]).unwrap()
    };
    let tau: f64 = segs.iter().map(|s| ALPHA[layer(s.cell)] * s.length()).sum();
    let truth: f64 = (0..4)
        .map(|k| ALPHA[k] * slab_length(ray.origin, ray.dir, chord, ZS[k], ZS[k + 1]))
        .sum();
    let in_layer_plane = ray.dir[2] == 0.0 && ZS.contains(&ray.origin[2]);
    if !in_layer_plane && !close(tau, truth) {
        return Err(format!("{} {ray:?}: τ {tau} vs {truth}", case.name));
    }
    Ok(())
}

#[test]
fn merged_cells_take_the_polygon_path() {
    for c in cases() {
        println!(
            "{}: {} cells, {} on the fast convex path",
            c.name,
            c.mesh.cell_count(),
            c.walker.convex_cell_count()
        );
        // Every merged cell has coplanar faces (pairs) or is non-convex (L).
        let merged = (0..c.mesh.cell_count())
            .filter(|&m| c.group.iter().filter(|&&g| g as usize == m).count() > 1)
            .count();
        assert_eq!(c.walker.convex_cell_count(), c.mesh.cell_count() - merged, "{}", c.name);
        let v: f64 = c.mesh.cell_volumes().iter().sum();
        assert!(close(v, 12.0));
    }
}

#[test]
fn rays_across_split_faces_and_concave_corners() {
    for c in cases() {
        // Through the concave corners and along the split lines of the coplanar faces.
        for (o, d) in [
            ([0.1, 0.1, 0.5], [1.0, 1.0, 0.0]),
            ([0.5, 0.05, 0.5], [0.0, 1.0, 0.0]),
            ([0.25, 0.75, 0.6], [1.0, -0.2, 0.1]),
            ([2.9, 1.9, 1.9], [-1.0, -0.6, -0.8]),
            ([1.0, 1.0, 1.0], [0.3, 0.4, 0.5]),
            ([0.5, 0.5, 0.3], [1.0, 1.0, 1.0]),
            ([0.75, 0.75, 0.5], [-1.0, 0.0, 0.0]),
        ] {
            check(c, o, d).unwrap();
        }
        // Eyes in the concave part of an L and on its inner corner edge.
        for p in [[0.6, 0.6, 0.5], [0.5, 0.5, 0.5], [0.9, 0.1, 1.1]] {
            check(c, p, [0.2, 0.9, 0.1]).unwrap();
        }
    }
}

fn coord(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![3 => lo..=hi, 1 => (0..=12i32).prop_map(move |i| (lo + 0.25 * i as f64).min(hi))]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]
    #[test]
    fn any_ray_sums_to_the_chord_and_matches_layers(
        o in (coord(LO[0], HI[0]), coord(LO[1], HI[1]), coord(LO[2], HI[2])),
        d in prop_oneof![
            3 => [-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64],
            1 => [-2i32..=2, -2i32..=2, -2i32..=2].prop_map(|v| [v[0] as f64, v[1] as f64, v[2] as f64]),
        ],
    ) {
        for c in cases() {
            let r = check(c, [o.0, o.1, o.2], d);
            prop_assert!(r.is_ok(), "{}", r.unwrap_err());
        }
    }
}
