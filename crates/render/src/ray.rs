//! Rays, the segments a traversal yields, and what a ray hits.
//!
//! Invariants: a ray's direction is a unit vector, so its parameter t is distance in m from the
//! origin. Segments of one ray are contiguous or gapped but never overlap, and increase in t.
use sightline_field::SurfaceClass;

/// A half-line from `origin` along unit `dir`; positions are `origin + t·dir`, t in m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// Start point (m).
    pub origin: [f64; 3],
    /// Unit direction.
    pub dir: [f64; 3],
}

impl Ray {
    /// A ray from `origin` along `dir` (normalised here). `None` if `dir` is zero or not finite.
    pub fn new(origin: [f64; 3], dir: [f64; 3]) -> Option<Ray> {
        let n = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]).sqrt();
        if !(n.is_finite() && n > 0.0) || origin.iter().any(|c| !c.is_finite()) {
            return None;
        }
        Some(Ray {
            origin,
            dir: [dir[0] / n, dir[1] / n, dir[2] / n],
        })
    }

    /// The point at distance `t`.
    #[inline]
    pub fn at(&self, t: f64) -> [f64; 3] {
        [
            self.origin[0] + t * self.dir[0],
            self.origin[1] + t * self.dir[1],
            self.origin[2] + t * self.dir[2],
        ]
    }
}

/// A piece of a ray inside one cell: from distance `t0` to `t1` (m), `t1 ≥ t0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Global cell id.
    pub cell: u32,
    /// Entry distance (m).
    pub t0: f64,
    /// Exit distance (m).
    pub t1: f64,
}

impl Segment {
    /// Length (m).
    #[inline]
    pub fn length(&self) -> f64 {
        self.t1 - self.t0
    }
}

/// Where a ray stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Distance from the ray origin (m).
    pub t: f64,
    /// Index of the surface hit in the domain's surface list.
    pub surface: u32,
    /// What the surface is (wall, obstruction, opening).
    pub class: SurfaceClass,
    /// Unit normal of the surface at the hit, pointing back towards the ray origin's side.
    pub normal: [f64; 3],
}
