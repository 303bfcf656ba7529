//! # sightline-field — the mesh and field model
//!
//! The one vocabulary every stage of sightline shares: where the smoke lives (a [`Domain`], either
//! rectilinear multi-mesh grids or a polyhedral mesh), what a ray can hit ([`Surface`]s: walls,
//! obstructions, openings), and what one time step of smoke data is ([`SmokeFrame`]).
//!
//! Invariants: lengths are in metres, coordinates are world coordinates (FDS or OpenFOAM frame,
//! z up by convention but not required). Cell and node ids are global across meshes, `u32`.
//! This crate does no I/O and pulls in nothing heavy.
//!
//! ```
//! use sightline_field::{RectGrid, MultiMesh, Domain};
//! let grid = RectGrid::uniform("box", [0.0, 0.0, 0.0], [10.0, 4.0, 3.0], [10, 4, 3]).unwrap();
//! let domain = Domain::Rectilinear(MultiMesh::new(vec![grid], vec![], vec![]).unwrap());
//! assert_eq!(domain.cell_count(), 120);
//! ```
#![deny(missing_docs)]
// Index loops over the three axes read like the maths they implement.
#![allow(clippy::needless_range_loop)]

mod domain;
mod error;
mod frame;
mod poly;
mod rect;
mod surface;
pub mod vec3;

pub use domain::{Domain, Location};
pub use error::FieldError;
pub use frame::{SmokeFrame, SmokeQuantity};
pub use poly::{Patch, PolyMesh};
pub use rect::{MultiMesh, Opening, RectGrid, Vent, GAS};
pub use surface::{Surface, SurfaceClass};
