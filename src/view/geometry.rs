//! The clear scene as triangles for the page: the domain's boundary (walls, floor, ceiling,
//! openings), the faces of solids, coloured vents, exit signs, and target outlines, each with a
//! material whose colour follows the clear scene's rules (`sightline_render::compose`): a
//! surface's own colour (scene `colours` by name, then the input's), else its category's (walls
//! split into floor and ceiling by the way they face).
//!
//! Invariant: one material per thing the clear scene gives an identity (surface × category,
//! vent, sign), and every triangle carries the plane it lies in (unit normal up to sign and
//! offset, to 1e-3), so the page draws edge lines where the clear scene does
//! (`sightline_render::compose`'s geometric edges): between pixels on different planes (a
//! corner or a silhouette), around openings and signs — not where only the material changes on
//! one flat surface (mesh boundaries, vent patches). Geometry states (FDS `HIDE_OBST` /
//! `SHOW_OBST`) share one palette: a later state's materials extend the earlier's.
//! Coordinates in m (f32), triangles unindexed.
use sightline_field::{Domain, MultiMesh, PolyMesh, SurfaceClass, GAS};
use sightline_job::Plan;
use sightline_render::compose::{Category, Palette, Rgb};

/// A colour and what it stands for.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// For the page's legend: surface name and category, vent or sign name.
    pub label: String,
    /// `surface`, `vent`, `sign` or `target`.
    pub kind: &'static str,
    /// Linear RGB, 0..1.
    pub colour: Rgb,
    /// For edge lines: 0 a surface, 1 an opening, 2 a sign, 3 a target outline (no edges).
    pub edge_class: u8,
}

/// Triangles and lines with a material each.
#[derive(Debug, Default)]
pub struct Geometry {
    /// Triangle corners, xyz each (m).
    pub positions: Vec<f32>,
    /// Material of each corner.
    pub materials: Vec<u32>,
    /// Plane of each corner (1, 2, …; the same for coplanar triangles).
    pub planes: Vec<u32>,
    /// Line ends (target outlines), xyz each (m).
    pub line_positions: Vec<f32>,
    /// Material of each line end.
    pub line_materials: Vec<u32>,
    /// The materials.
    pub palette: Vec<Material>,
    /// Triangle corners of the domain's own surfaces; the rest (vents, signs) are decals that
    /// the page draws just in front of the surface they lie on.
    pub surface_corners: usize,
    keys: Vec<(u8, u64)>,
    plane_ids: std::collections::HashMap<([i64; 3], i64), u32>,
}

const KIND_SURFACE: u8 = 0;
const KIND_VENT: u8 = 1;
const KIND_SIGN: u8 = 2;
const KIND_TARGET: u8 = 3;

fn category_name(c: Category) -> &'static str {
    match c {
        Category::Wall => "wall",
        Category::Floor => "floor",
        Category::Ceiling => "ceiling",
        Category::Obstruction => "obstruction",
        Category::Opening => "opening",
        Category::Sign => "sign",
    }
}

/// The category of a surface of `class` whose normal into the gas is `inward`.
fn category(class: SurfaceClass, inward: [f64; 3]) -> Category {
    match class {
        SurfaceClass::Obstruction => Category::Obstruction,
        SurfaceClass::Opening => Category::Opening,
        SurfaceClass::Wall if inward[2] > 0.5 => Category::Floor,
        SurfaceClass::Wall if inward[2] < -0.5 => Category::Ceiling,
        SurfaceClass::Wall => Category::Wall,
    }
}

struct Colours<'a> {
    palette: &'a Palette,
    per_surface: Vec<Option<Rgb>>,
    per_vent: Vec<Option<Rgb>>,
}

impl Geometry {
    fn material(&mut self, key: (u8, u64), make: impl FnOnce() -> Material) -> u32 {
        if let Some(i) = self.keys.iter().position(|k| *k == key) {
            return i as u32;
        }
        self.keys.push(key);
        self.palette.push(make());
        (self.palette.len() - 1) as u32
    }

    fn surface_material(
        &mut self,
        domain: &Domain,
        colours: &Colours,
        surface: u32,
        class: SurfaceClass,
        inward: [f64; 3],
    ) -> u32 {
        let cat = category(class, inward);
        let key = (KIND_SURFACE, (u64::from(surface) << 3) | cat as u64);
        self.material(key, || {
            let s = domain.surfaces().get(surface as usize);
            let own = colours
                .per_surface
                .get(surface as usize)
                .copied()
                .flatten()
                .or(s.and_then(|s| s.colour));
            let p = colours.palette;
            let colour = own.unwrap_or(match cat {
                Category::Wall => p.wall,
                Category::Floor => p.floor,
                Category::Ceiling => p.ceiling,
                Category::Obstruction => p.obstruction,
                Category::Opening | Category::Sign => p.opening,
            });
            Material {
                label: format!(
                    "{} ({})",
                    s.map(|s| s.name.as_str()).unwrap_or("surface"),
                    category_name(cat)
                ),
                kind: "surface",
                colour,
                edge_class: u8::from(cat == Category::Opening),
            }
        })
    }

    /// The id of the plane through `a`, `b`, `c`: unit normal with its largest component made
    /// positive, and offset, both rounded to 1e-3 (m for the offset).
    fn plane(&mut self, a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> u32 {
        let (e1, e2) = (sub(b, a), sub(c, a));
        let n = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if len == 0.0 || !len.is_finite() {
            return 0;
        }
        let big = (0..3).max_by(|&i, &j| n[i].abs().total_cmp(&n[j].abs())).unwrap_or(0);
        let s = if n[big] < 0.0 { -1.0 / len } else { 1.0 / len };
        let n = [n[0] * s, n[1] * s, n[2] * s];
        let d = n[0] * a[0] + n[1] * a[1] + n[2] * a[2];
        let key = (
            [
                (n[0] * 1e3).round() as i64,
                (n[1] * 1e3).round() as i64,
                (n[2] * 1e3).round() as i64,
            ],
            (d * 1e3).round() as i64,
        );
        let next = self.plane_ids.len() as u32 + 1;
        *self.plane_ids.entry(key).or_insert(next)
    }

    fn triangle(&mut self, a: [f64; 3], b: [f64; 3], c: [f64; 3], m: u32) {
        let plane = self.plane(a, b, c);
        for p in [a, b, c] {
            self.positions.extend(p.iter().map(|&v| v as f32));
            self.materials.push(m);
            self.planes.push(plane);
        }
    }

    fn quad(&mut self, corners: [[f64; 3]; 4], m: u32) {
        self.triangle(corners[0], corners[1], corners[2], m);
        self.triangle(corners[0], corners[2], corners[3], m);
    }

    fn line(&mut self, a: [f64; 3], b: [f64; 3], m: u32) {
        for p in [a, b] {
            self.line_positions.extend(p.iter().map(|&v| v as f32));
            self.line_materials.push(m);
        }
    }

    /// Little-endian bytes: counts (triangle corners, line ends, corners of the domain's own
    /// surfaces) as u32, then positions (f32), materials (u32), planes (u32), line positions
    /// (f32), line materials (u32).
    pub fn to_bytes(&self) -> Vec<u8> {
        let floats = self.positions.len()
            + self.materials.len()
            + self.planes.len()
            + self.line_positions.len()
            + self.line_materials.len();
        let mut out = Vec::with_capacity(12 + 4 * floats);
        out.extend((self.materials.len() as u32).to_le_bytes());
        out.extend((self.line_materials.len() as u32).to_le_bytes());
        out.extend((self.surface_corners as u32).to_le_bytes());
        for v in &self.positions {
            out.extend(v.to_le_bytes());
        }
        for v in &self.materials {
            out.extend(v.to_le_bytes());
        }
        for v in &self.planes {
            out.extend(v.to_le_bytes());
        }
        for v in &self.line_positions {
            out.extend(v.to_le_bytes());
        }
        for v in &self.line_materials {
            out.extend(v.to_le_bytes());
        }
        out
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// The clear scene of `plan` in each of `domains` (the geometry states, in order), as
/// triangles, with one palette: the materials of each are those of the ones before and its own.
pub fn build_states(plan: &Plan, domains: &[&Domain]) -> Vec<Geometry> {
    let mut out: Vec<Geometry> = Vec::with_capacity(domains.len());
    for d in domains {
        let start = out.last().map(|g| Geometry {
            palette: g.palette.clone(),
            keys: g.keys.clone(),
            plane_ids: g.plane_ids.clone(),
            ..Geometry::default()
        });
        out.push(build_from(plan, d, start.unwrap_or_default()));
    }
    out
}

fn build_from(plan: &Plan, domain: &Domain, mut g: Geometry) -> Geometry {
    let (surfaces, vents) = (domain.surfaces(), domain.vents());
    let mut per_surface = vec![None; surfaces.len()];
    let mut per_vent = vec![None; vents.len()];
    // Scene colours by name (the job has checked every name exists).
    for (name, colour) in &plan.look.surface_colours {
        for (i, _) in surfaces.iter().enumerate().filter(|(_, s)| &s.name == name) {
            per_surface[i] = Some(*colour);
        }
        for (i, _) in vents.iter().enumerate().filter(|(_, v)| &v.name == name) {
            per_vent[i] = Some(*colour);
        }
    }
    let colours = Colours {
        palette: &plan.look.palette,
        per_surface,
        per_vent,
    };
    match domain {
        Domain::Polyhedral(p) => polyhedral(&mut g, domain, p, &colours),
        Domain::Rectilinear(m) => rectilinear(&mut g, domain, m, &colours),
    }
    g.surface_corners = g.materials.len();
    // Vents: coloured rectangles on surfaces (the page draws them just in front).
    for (i, v) in vents.iter().enumerate() {
        let Some(colour) = colours.per_vent.get(i).copied().flatten().or(v.colour) else {
            continue;
        };
        let m = g.material((KIND_VENT, i as u64), || Material {
            label: v.name.clone(),
            kind: "vent",
            colour,
            edge_class: 0,
        });
        let flat = (0..3).find(|&a| v.max[a] == v.min[a]).unwrap_or(2);
        let (u, w) = ((flat + 1) % 3, (flat + 2) % 3);
        let corner = |a: f64, b: f64| {
            let mut p = v.min;
            p[u] = a;
            p[w] = b;
            p
        };
        g.quad(
            [
                corner(v.min[u], v.min[w]),
                corner(v.max[u], v.min[w]),
                corner(v.max[u], v.max[w]),
                corner(v.min[u], v.max[w]),
            ],
            m,
        );
    }
    // Signs (drawn) and targets (outlined).
    for (i, t) in plan.targets.iter().enumerate() {
        let r = &t.rect;
        let add = |a: [f64; 3], b: [f64; 3]| [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
        let c = [
            r.corner,
            add(r.corner, r.edge_u),
            add(add(r.corner, r.edge_u), r.edge_v),
            add(r.corner, r.edge_v),
        ];
        if t.drawn {
            let m = g.material((KIND_SIGN, i as u64), || Material {
                label: r.name.clone(),
                kind: "sign",
                colour: r.colour,
                edge_class: 2,
            });
            g.quad(c, m);
        } else {
            let m = g.material((KIND_TARGET, i as u64), || Material {
                label: r.name.clone(),
                kind: "target",
                colour: [1.0, 0.85, 0.1],
                edge_class: 3,
            });
            for k in 0..4 {
                g.line(c[k], c[(k + 1) % 4], m);
            }
        }
    }
    g
}

/// Boundary faces of a polyhedral mesh, fanned into triangles.
fn polyhedral(g: &mut Geometry, domain: &Domain, p: &PolyMesh, colours: &Colours) {
    let points = p.points();
    for f in p.internal_face_count()..p.face_count() {
        let Some(patch) = p.face_patch(f) else { continue };
        let surface = p.patches()[patch].surface;
        let class = domain
            .surfaces()
            .get(surface as usize)
            .map(|s| s.class)
            .unwrap_or(SurfaceClass::Wall);
        let (_, area) = p.face_centre_and_area(f);
        let n = (area[0] * area[0] + area[1] * area[1] + area[2] * area[2]).sqrt();
        if n == 0.0 {
            continue;
        }
        // The area vector points out of the owner cell, out of the domain.
        let inward = [-area[0] / n, -area[1] / n, -area[2] / n];
        let m = g.surface_material(domain, colours, surface, class, inward);
        let ids = p.face(f);
        for k in 1..ids.len().saturating_sub(1) {
            g.triangle(
                points[ids[0] as usize],
                points[ids[k] as usize],
                points[ids[k + 1] as usize],
                m,
            );
        }
    }
}

/// What the face of a gas cell on side `side` (−1/+1) of axis `axis` shows, if anything: a
/// solid's surface, the outer boundary or an opening.
fn rect_face(mm: &MultiMesh, mesh: usize, ijk: [usize; 3], axis: usize, side: i32) -> Option<u32> {
    let g = &mm.meshes()[mesh];
    let cells = g.cells();
    let mut n = ijk;
    let inside = if side < 0 {
        n[axis] > 0
    } else {
        n[axis] + 1 < cells[axis]
    };
    if inside {
        if side < 0 {
            n[axis] -= 1;
        } else {
            n[axis] += 1;
        }
        let b = g.blockers()[g.cell_index(n[0], n[1], n[2])];
        return (b != GAS).then_some(b);
    }
    // On the mesh's box: another mesh, or the domain's boundary.
    let mut centre = [0.0; 3];
    for a in 0..3 {
        let nodes = g.nodes(a);
        centre[a] = if a == axis {
            if side < 0 {
                nodes[ijk[a]]
            } else {
                nodes[ijk[a] + 1]
            }
        } else {
            0.5 * (nodes[ijk[a]] + nodes[ijk[a] + 1])
        };
    }
    let (lo, hi) = mm.bounds();
    let eps = 1e-7 * (0..3).map(|a| hi[a] - lo[a]).fold(0.0, f64::max).max(1e-9);
    let mut beyond = centre;
    beyond[axis] += f64::from(side) * eps;
    if let Some(other) = mm.meshes().iter().position(|o| o.contains(beyond)) {
        let o = &mm.meshes()[other];
        let c = [
            o.locate_axis(0, beyond[0]),
            o.locate_axis(1, beyond[1]),
            o.locate_axis(2, beyond[2]),
        ];
        let b = o.blockers()[o.cell_index(c[0], c[1], c[2])];
        return (b != GAS).then_some(b);
    }
    Some(
        mm.opening_at(centre, eps.max(1e-6))
            .map(|o| o.surface)
            .unwrap_or(mm.boundary_surface()),
    )
}

/// Faces between gas and anything else on rectilinear meshes, merged into rectangles per layer
/// (greedy meshing) so a wall is a few quads, not one per cell.
fn rectilinear(g: &mut Geometry, domain: &Domain, mm: &MultiMesh, colours: &Colours) {
    for (mi, grid) in mm.meshes().iter().enumerate() {
        let cells = grid.cells();
        let blockers = grid.blockers();
        for axis in 0..3 {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            for side in [-1i32, 1] {
                let mut inward = [0.0; 3];
                inward[axis] = -f64::from(side);
                for layer in 0..cells[axis] {
                    // The material of each face of this layer, u fastest; u32::MAX: none.
                    let (nu, nv) = (cells[u], cells[v]);
                    let mut mask = vec![u32::MAX; nu * nv];
                    for jv in 0..nv {
                        for iu in 0..nu {
                            let mut ijk = [0; 3];
                            ijk[axis] = layer;
                            ijk[u] = iu;
                            ijk[v] = jv;
                            if blockers[grid.cell_index(ijk[0], ijk[1], ijk[2])] != GAS {
                                continue;
                            }
                            if let Some(s) = rect_face(mm, mi, ijk, axis, side) {
                                let class = domain
                                    .surfaces()
                                    .get(s as usize)
                                    .map(|x| x.class)
                                    .unwrap_or(SurfaceClass::Wall);
                                mask[jv * nu + iu] = g.surface_material(domain, colours, s, class, inward);
                            }
                        }
                    }
                    let plane = if side < 0 {
                        grid.nodes(axis)[layer]
                    } else {
                        grid.nodes(axis)[layer + 1]
                    };
                    for (u0, v0, u1, v1, m) in greedy(&mut mask, nu, nv) {
                        let at = |a: usize, b: usize| {
                            let mut p = [0.0; 3];
                            p[axis] = plane;
                            p[u] = grid.nodes(u)[a];
                            p[v] = grid.nodes(v)[b];
                            p
                        };
                        g.quad([at(u0, v0), at(u1, v0), at(u1, v1), at(u0, v1)], m);
                    }
                }
            }
        }
    }
}

/// Greedy rectangles of equal values (not `u32::MAX`) in an `nu × nv` mask (u fastest), as
/// node ranges `(u0, v0, u1, v1, value)`; the mask is consumed.
fn greedy(mask: &mut [u32], nu: usize, nv: usize) -> Vec<(usize, usize, usize, usize, u32)> {
    let mut out = Vec::new();
    for v0 in 0..nv {
        let mut u0 = 0;
        while u0 < nu {
            let m = mask[v0 * nu + u0];
            if m == u32::MAX {
                u0 += 1;
                continue;
            }
            let mut u1 = u0 + 1;
            while u1 < nu && mask[v0 * nu + u1] == m {
                u1 += 1;
            }
            let mut v1 = v0 + 1;
            while v1 < nv && (u0..u1).all(|x| mask[v1 * nu + x] == m) {
                v1 += 1;
            }
            for y in v0..v1 {
                for x in u0..u1 {
                    mask[y * nu + x] = u32::MAX;
                }
            }
            out.push((u0, v0, u1, v1, m));
            u0 = u1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{build_states, greedy, Geometry};
    use sightline_field::{Domain, MultiMesh, RectGrid, Surface, SurfaceClass, Vent};
    use sightline_render::camera::{Aim, Camera, Viewport};

    /// A 10 × 6 × 4 m room in two meshes stacked at z = 2 m, a block standing on the floor
    /// against the wall x = 10 m (x 8–9, y 2–4, z 0–1 m), and the wall y = 0 covered by two
    /// painted vent patches.
    fn room() -> Domain {
        let mut low = RectGrid::uniform("low", [0.0; 3], [10.0, 6.0, 2.0], [20, 12, 4]).unwrap();
        let high = RectGrid::uniform("high", [0.0, 0.0, 2.0], [10.0, 6.0, 4.0], [20, 12, 4]).unwrap();
        low.block_box([8.0, 2.0, 0.0], [9.0, 4.0, 1.0], 0);
        let mut mm = MultiMesh::new(
            vec![low, high],
            vec![Surface::new("block", SurfaceClass::Obstruction)],
            Vec::new(),
        )
        .unwrap();
        mm.set_vents(vec![
            Vent {
                name: "patch a".into(),
                min: [0.0, 0.0, 0.0],
                max: [5.0, 0.0, 4.0],
                colour: Some([0.3, 0.3, 0.3]),
            },
            Vent {
                name: "patch b".into(),
                min: [5.0, 0.0, 0.0],
                max: [10.0, 0.0, 4.0],
                colour: Some([0.35, 0.3, 0.3]),
            },
        ]);
        Domain::Rectilinear(mm)
    }

    /// The planes of the triangles whose corners all satisfy `inside`.
    fn planes_where(g: &Geometry, inside: impl Fn([f32; 3]) -> bool) -> Vec<u32> {
        let mut out: Vec<u32> = (0..g.materials.len() / 3)
            .filter(|&t| {
                (0..3).all(|k| {
                    inside([
                        g.positions[9 * t + 3 * k],
                        g.positions[9 * t + 3 * k + 1],
                        g.positions[9 * t + 3 * k + 2],
                    ])
                })
            })
            .map(|t| g.planes[3 * t])
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Edge lines follow the clear scene's rule (`sightline_render::compose`): pieces of one
    /// flat surface share a plane (the side walls split at the mesh seam z = 2 m, the wall under
    /// its vent patches), surfaces that meet at a corner or lie at other depths do not.
    #[test]
    fn planes_are_shared_by_flat_surfaces_only() {
        let domain = room();
        let camera = Camera::new(
            [1.0, 3.0, 1.5],
            Aim::Direction([1.0, 0.0, 0.0]),
            [0.0, 0.0, 1.0],
            Viewport::VerticalFov { degrees: 60.0 },
            [8, 6],
        )
        .unwrap();
        let plan = sightline_job::Plan::new("none", camera);
        let g = build_states(&plan, &[&domain]).remove(0);
        let at = |axis: usize, v: f32| move |p: [f32; 3]| (p[axis] - v).abs() < 1e-6;
        // The wall y = 6 spans both meshes: one plane.
        let far = planes_where(&g, at(1, 6.0));
        assert_eq!(far.len(), 1, "{far:?}");
        // The wall y = 0 and its two vent patches: one plane.
        let near = planes_where(&g, at(1, 0.0));
        assert_eq!(near.len(), 1, "{near:?}");
        assert!(g.materials.len() > g.surface_corners, "the vents are drawn");
        // The floor (z = 0, around the block), the ceiling, the walls x = 0 and x = 10, the
        // block's top (z = 1) and front (x = 8): each one plane, all different.
        let mut all = Vec::new();
        for (axis, v) in [(2, 0.0), (2, 4.0), (0, 0.0), (0, 10.0), (2, 1.0), (0, 8.0)] {
            let p = planes_where(&g, at(axis, v));
            assert_eq!(p.len(), 1, "axis {axis} at {v}: {p:?}");
            all.push(p[0]);
        }
        all.extend([far[0], near[0]]);
        let n = all.len();
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), n, "distinct surfaces have distinct planes");
        assert!(g.planes.iter().all(|&p| p > 0));
    }

    #[test]
    fn greedy_merges_equal_rectangles() {
        let x = u32::MAX;
        let mut mask = vec![1, 1, 2, 1, 1, 2, x, x, 2];
        let mut quads = greedy(&mut mask, 3, 3);
        quads.sort();
        assert_eq!(quads, vec![(0, 0, 2, 2, 1), (2, 0, 3, 3, 2)]);
    }
}
