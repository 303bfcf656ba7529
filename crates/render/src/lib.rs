//! # sightline-render — from a domain and a camera to optical depth per pixel
//!
//! Pure compute, no I/O. The stages, each a module:
//! [`camera`] makes one [`Ray`] per pixel centre; [`traverse`] walks a ray through the domain and
//! yields [`Segment`]s `(cell, t0, t1)` up to the first surface it hits, never computing light;
//! [`table`] stores those segments once per camera as a sparse ray table and folds a frame of
//! extinction coefficients into optical depth τ = A·α; [`optics`] turns smoke quantities into
//! α (paper Eqs. 2–7) and τ into transmission (Eqs. 8–10); [`compose`] blends the clear scene
//! with the smoke mask.
//!
//! ```
//! use sightline_field::{Domain, MultiMesh, RectGrid};
//! use sightline_render::{traverse::{Method, Tracer}, Ray};
//! let grid = RectGrid::uniform("box", [0.0; 3], [10.0, 2.0, 2.0], [10, 2, 2]).unwrap();
//! let domain = Domain::Rectilinear(MultiMesh::new(vec![grid], vec![], vec![]).unwrap());
//! let tracer = Tracer::new(&domain, Method::Exact).unwrap();
//! let mut segments = Vec::new();
//! let ray = Ray::new([0.5, 1.0, 1.0], [1.0, 0.0, 0.0]).unwrap();
//! let hit = tracer.trace(&ray, &mut segments).unwrap();
//! assert!((hit.t - 9.5).abs() < 1e-12);
//! assert_eq!(segments.len(), 10);
//! ```
#![deny(missing_docs)]
// Index loops over the three axes read like the maths they implement.
#![allow(clippy::needless_range_loop)]

pub mod camera;
pub mod compose;
pub mod direct;
pub mod optics;
pub mod ray;
pub mod table;
pub mod traverse;

pub use ray::{Hit, Ray, Segment};
