//! Surfaces a ray can stop at: the classes, names and optional colours of walls, obstructions
//! and openings.
//!
//! Invariant: a [`crate::Domain`] owns a list of surfaces; every blocked cell, opening and patch
//! refers to one by its index (`u32`) in that list. Colours are linear RGB in 0..1.

/// What kind of thing a surface is, which decides what a ray does there.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SurfaceClass {
    /// A solid boundary of the domain (wall, floor, ceiling): the ray stops.
    Wall,
    /// A solid block inside the domain (an FDS OBST): the ray stops.
    Obstruction,
    /// An opening to clear ambient (door, window, open vent): the ray leaves the domain.
    Opening,
}

impl SurfaceClass {
    /// Numeric code used in array outputs: 0 wall, 1 obstruction, 2 opening.
    pub fn code(self) -> u8 {
        match self {
            SurfaceClass::Wall => 0,
            SurfaceClass::Obstruction => 1,
            SurfaceClass::Opening => 2,
        }
    }

    /// Lower-case name used in outputs (`wall`, `obstruction`, `opening`).
    pub fn name(self) -> &'static str {
        match self {
            SurfaceClass::Wall => "wall",
            SurfaceClass::Obstruction => "obstruction",
            SurfaceClass::Opening => "opening",
        }
    }
}

/// One named surface.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    /// Name from the input (patch name, OBST id, vent id), unique enough for messages.
    pub name: String,
    /// What a ray does when it reaches this surface.
    pub class: SurfaceClass,
    /// Colour given by the input, linear RGB 0..1, if any.
    pub colour: Option<[f32; 3]>,
}

impl Surface {
    /// A surface without a colour.
    pub fn new(name: impl Into<String>, class: SurfaceClass) -> Self {
        Surface {
            name: name.into(),
            class,
            colour: None,
        }
    }
}
