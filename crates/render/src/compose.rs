//! The clear scene and compositing: the smoke image is a mask over the scene without smoke (the
//! paper's separation of volume data from surface geometry).
//!
//! The clear scene is flat colour by surface class, with no lighting, as in the paper: walls,
//! floor, ceiling, obstructions and openings each have a colour, any surface may have its own,
//! optional edge lines outline the geometry's edges (where neighbouring pixels see differently
//! facing surfaces, surfaces at different depths, an opening's rim or a sign's border — not
//! where a flat wall is merely split into pieces, meshes or painted vents), and exit signs are
//! emissive rectangles. Colours are linear RGB in 0..1. Compositing is pixel = T·clear + (1 − T)·smoke.
//! Pixel order as in [`crate::camera`]: row 0 at the top.
use crate::camera::Camera;
use crate::ray::Hit;
use sightline_field::vec3::{cross, dot};
use sightline_field::{Surface, SurfaceClass, Vent};

/// Linear RGB colour.
pub type Rgb = [f32; 3];

/// The surface category a pixel shows, finer than [`SurfaceClass`]: walls split by the way they
/// face.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Category {
    /// A wall facing sideways.
    Wall,
    /// A wall facing up (the floor).
    Floor,
    /// A wall facing down (the ceiling).
    Ceiling,
    /// An obstruction.
    Obstruction,
    /// An opening to ambient.
    Opening,
    /// An exit sign.
    Sign,
}

/// Colours of the clear scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Palette {
    /// Side walls.
    pub wall: Rgb,
    /// Floor.
    pub floor: Rgb,
    /// Ceiling.
    pub ceiling: Rgb,
    /// Obstructions.
    pub obstruction: Rgb,
    /// Openings (doors, windows, open vents): what is seen through them.
    pub opening: Rgb,
    /// Colour of opaque smoke.
    pub smoke: Rgb,
    /// Edge line colour; `None` draws no edges.
    pub edges: Option<Rgb>,
    /// Per-surface colours, indexed like the domain's surfaces; `None` keeps the class colour.
    pub per_surface: Vec<Option<Rgb>>,
    /// Per-vent colours, indexed like the domain's vents; `None` keeps the vent's own colour.
    pub per_vent: Vec<Option<Rgb>>,
}

impl Default for Palette {
    fn default() -> Self {
        Palette {
            wall: [0.60, 0.60, 0.58],
            floor: [0.30, 0.28, 0.26],
            ceiling: [0.80, 0.80, 0.80],
            obstruction: [0.45, 0.30, 0.18],
            opening: [0.55, 0.75, 1.00],
            smoke: [0.05, 0.05, 0.05],
            edges: Some([0.10, 0.10, 0.10]),
            per_surface: Vec::new(),
            per_vent: Vec::new(),
        }
    }
}

/// An emissive rectangle: `corner`, `corner + edge_u`, `corner + edge_u + edge_v`, `corner + edge_v`.
#[derive(Debug, Clone, PartialEq)]
pub struct Sign {
    /// Name, for outputs.
    pub name: String,
    /// One corner (m).
    pub corner: [f64; 3],
    /// First edge (m).
    pub edge_u: [f64; 3],
    /// Second edge (m).
    pub edge_v: [f64; 3],
    /// Colour.
    pub colour: Rgb,
}

impl Sign {
    /// Distance along the ray (`origin`, unit `dir`) to the sign, if the ray meets it.
    pub fn intersect(&self, origin: [f64; 3], dir: [f64; 3]) -> Option<f64> {
        let n = cross(self.edge_u, self.edge_v);
        let denom = dot(n, dir);
        if denom == 0.0 {
            return None;
        }
        let w = [
            self.corner[0] - origin[0],
            self.corner[1] - origin[1],
            self.corner[2] - origin[2],
        ];
        let t = dot(n, w) / denom;
        if !(t.is_finite() && t > 0.0) {
            return None;
        }
        let p = [
            origin[0] + t * dir[0] - self.corner[0],
            origin[1] + t * dir[1] - self.corner[1],
            origin[2] + t * dir[2] - self.corner[2],
        ];
        let u = dot(p, self.edge_u) / dot(self.edge_u, self.edge_u);
        let v = dot(p, self.edge_v) / dot(self.edge_v, self.edge_v);
        ((0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v)).then_some(t)
    }
}

/// The category of the surface a hit landed on.
pub fn category(hit: &Hit) -> Category {
    match hit.class {
        SurfaceClass::Obstruction => Category::Obstruction,
        SurfaceClass::Opening => Category::Opening,
        SurfaceClass::Wall if hit.normal[2] > 0.5 => Category::Floor,
        SurfaceClass::Wall if hit.normal[2] < -0.5 => Category::Ceiling,
        SurfaceClass::Wall => Category::Wall,
    }
}

/// The pixels whose line of sight reaches `rect` (it lies in front of, or within a few cm of,
/// the surface the ray stops at): the pixels over which a target's visibility is measured.
pub fn pixels_seeing(camera: &Camera, hits: &[Hit], rect: &Sign) -> Vec<usize> {
    (0..camera.pixel_count().min(hits.len()))
        .filter(|&p| {
            let ray = camera.ray_of_pixel(p);
            rect.intersect(ray.origin, ray.dir)
                .is_some_and(|t| t <= hits[p].t + SIGN_MOUNT_TOL)
        })
        .collect()
}

/// What each pixel shows without smoke.
#[derive(Debug, Clone, PartialEq)]
pub struct ClearScene {
    /// Colour per pixel.
    pub colour: Vec<Rgb>,
    /// Category per pixel.
    pub category: Vec<Category>,
    /// For each sign, the pixels that see it.
    pub sign_pixels: Vec<Vec<usize>>,
}

/// How far in front of a wall a sign may be and still count as mounted on it (m).
const SIGN_MOUNT_TOL: f64 = 0.05;

/// How far from a vent's plane a hit point may be and still lie on the vent (m).
const VENT_TOL: f64 = 1e-4;

/// Paints the clear scene for `hits` (one per pixel of `camera`). Vents (coloured rectangles on
/// surfaces) are painted over the surface they lie on.
pub fn clear_scene(
    camera: &Camera,
    hits: &[Hit],
    surfaces: &[Surface],
    vents: &[Vent],
    palette: &Palette,
    signs: &[Sign],
) -> ClearScene {
    let n = camera.pixel_count();
    let mut colour = Vec::with_capacity(n);
    let mut cats = Vec::with_capacity(n);
    let mut ids = Vec::with_capacity(n);
    let mut sign_pixels = vec![Vec::new(); signs.len()];
    for (p, hit) in hits.iter().enumerate().take(n) {
        let ray = camera.ray_of_pixel(p);
        let seen_sign = signs
            .iter()
            .enumerate()
            .filter_map(|(s, sign)| {
                sign.intersect(ray.origin, ray.dir)
                    .filter(|&t| t <= hit.t + SIGN_MOUNT_TOL)
                    .map(|t| (t, s))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0));
        if let Some((_, s)) = seen_sign {
            colour.push(signs[s].colour);
            cats.push(Category::Sign);
            ids.push(u64::MAX - s as u64);
            sign_pixels[s].push(p);
            continue;
        }
        let cat = category(hit);
        let point = ray.at(hit.t);
        let tol = VENT_TOL + 1e-9 * hit.t;
        let vent = vents
            .iter()
            .enumerate()
            .find(|(_, v)| v.contains(point, tol))
            .and_then(|(i, v)| palette.per_vent.get(i).copied().flatten().or(v.colour).map(|c| (i, c)));
        if let Some((i, c)) = vent {
            colour.push(c);
            cats.push(cat);
            ids.push((1u64 << 62) | i as u64);
            continue;
        }
        let own = palette
            .per_surface
            .get(hit.surface as usize)
            .copied()
            .flatten()
            .or(surfaces.get(hit.surface as usize).and_then(|s| s.colour));
        let c = own.unwrap_or(match cat {
            Category::Wall => palette.wall,
            Category::Floor => palette.floor,
            Category::Ceiling => palette.ceiling,
            Category::Obstruction => palette.obstruction,
            Category::Opening => palette.opening,
            Category::Sign => unreachable!("signs are handled above"),
        });
        colour.push(c);
        cats.push(cat);
        ids.push(((hit.surface as u64) << 3) | cat as u64);
    }
    if let Some(edge) = palette.edges {
        let (w, h) = (camera.width(), camera.height());
        let px: Vec<Seen> = (0..n.min(hits.len()))
            .map(|p| {
                let ray = camera.ray_of_pixel(p);
                Seen {
                    point: ray.at(hits[p].t),
                    normal: hits[p].normal,
                    t: hits[p].t,
                    category: cats[p],
                    sign: (cats[p] == Category::Sign).then_some(ids[p]),
                }
            })
            .collect();
        let mut edged = colour.clone();
        for r in 0..h {
            for c in 0..w {
                let p = r * w + c;
                if p >= px.len() {
                    continue;
                }
                let right = c + 1 < w && p + 1 < px.len() && geometric_edge(&px[p], &px[p + 1]);
                let below = r + 1 < h && p + w < px.len() && geometric_edge(&px[p], &px[p + w]);
                if right || below {
                    edged[p] = edge;
                }
            }
        }
        colour = edged;
    }
    ClearScene {
        colour,
        category: cats,
        sign_pixels,
    }
}

/// What one pixel sees, for edge lines.
struct Seen {
    point: [f64; 3],
    normal: [f64; 3],
    t: f64,
    category: Category,
    /// The sign's identity when the pixel shows one.
    sign: Option<u64>,
}

/// Cosine below which two surface normals make a crease (about 2.6°).
const CREASE_COS: f64 = 0.999;

/// Whether neighbouring pixels `a` and `b` straddle an edge of the geometry: their surfaces face
/// differently (a corner), lie at different depths (a silhouette: `b`'s point is off `a`'s plane
/// by more than 1 mm + 0.1 % of the distance, or the reverse), one is an opening and the other
/// is not (an opening's rim), or they show different signs (a sign's border). Pieces of one flat
/// surface (mesh boundaries, FDS's vent patches, painted vents, several openings side by side)
/// are not edges: their colours already tell them apart where they differ.
fn geometric_edge(a: &Seen, b: &Seen) -> bool {
    if a.sign != b.sign {
        return true;
    }
    if (a.category == Category::Opening) != (b.category == Category::Opening) {
        return true;
    }
    if dot(a.normal, b.normal) < CREASE_COS {
        return true;
    }
    let tol = 1e-3 + 1e-3 * a.t.max(b.t);
    let d = [
        b.point[0] - a.point[0],
        b.point[1] - a.point[1],
        b.point[2] - a.point[2],
    ];
    dot(a.normal, d).abs() > tol || dot(b.normal, d).abs() > tol
}

/// pixel = T·clear + (1 − T)·smoke in linear RGB, with T = 1 − opacity.
pub fn composite(clear: &[Rgb], opacity: &[f64], smoke: Rgb) -> Vec<Rgb> {
    clear
        .iter()
        .zip(opacity)
        .map(|(c, &o)| {
            let t = (1.0 - o) as f32;
            [
                t * c[0] + (1.0 - t) * smoke[0],
                t * c[1] + (1.0 - t) * smoke[1],
                t * c[2] + (1.0 - t) * smoke[2],
            ]
        })
        .collect()
}

/// The smoke mask alone, as the paper draws it: RGBA with the smoke colour and alpha = opacity.
pub fn smoke_mask(opacity: &[f64], smoke: Rgb) -> Vec<[f32; 4]> {
    opacity
        .iter()
        .map(|&o| [smoke[0], smoke[1], smoke[2], o as f32])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn composite_is_linear_blend() {
        let out = composite(&[[1.0, 0.5, 0.0]], &[0.25], [0.0, 0.0, 1.0]);
        assert_eq!(out[0], [0.75, 0.375, 0.25]);
        assert_eq!(composite(&[[0.2; 3]], &[0.0], [0.9; 3])[0], [0.2; 3]);
        assert_eq!(composite(&[[0.2; 3]], &[1.0], [0.9; 3])[0], [0.9; 3]);
    }

    #[test]
    fn sign_intersection() {
        let s = Sign {
            name: "exit".into(),
            corner: [10.0, -0.5, 2.0],
            edge_u: [0.0, 1.0, 0.0],
            edge_v: [0.0, 0.0, 0.3],
            colour: [0.0, 1.0, 0.0],
        };
        assert_eq!(s.intersect([0.0, 0.0, 2.1], [1.0, 0.0, 0.0]), Some(10.0));
        assert_eq!(s.intersect([0.0, 0.0, 2.5], [1.0, 0.0, 0.0]), None);
        assert_eq!(s.intersect([0.0, 0.0, 2.1], [-1.0, 0.0, 0.0]), None);
    }
}
