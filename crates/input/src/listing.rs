//! What a file holds beyond the smoke sources, for `inspect`: its zones (cell, face and node
//! zones, element sections) and every field with its range.
//!
//! Invariant: a listing describes the file as written (counts as the file states them, ranges
//! over the values read, NaN never hidden: a field holding one is listed with `finite: false`).
//! Units: as in the file (the CFD solver's SI units); times in s.
use serde::Serialize;

/// Zones and fields of a case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Listing {
    /// Spatial dimension of the mesh as the file states it (2 or 3).
    pub dimension: u32,
    /// Zones, in file order.
    pub zones: Vec<ZoneEntry>,
    /// Fields, sorted by name.
    pub fields: Vec<FieldEntry>,
    /// Times of the frames (s).
    pub times_s: Vec<f64>,
}

/// One zone or section of a mesh.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ZoneEntry {
    /// Name.
    pub name: String,
    /// `cells`, `faces`, `nodes` or `elements`.
    pub holds: &'static str,
    /// Its type as the file names it (`fluid`, `wall`, `velocity-inlet`, `HEXA_8`, …).
    #[serde(rename = "type")]
    pub kind: String,
    /// Items in the zone.
    pub count: u64,
}

/// One field and its range.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FieldEntry {
    /// Name as the file spells it.
    pub name: String,
    /// `cell` (or `face`, `node` where the file says so).
    pub location: &'static str,
    /// Components per item (1 for a scalar).
    pub components: usize,
    /// Values (items × components).
    pub values: u64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// False when some value is NaN or infinite.
    pub finite: bool,
}

impl FieldEntry {
    /// The entry of `values` (items × `components`), its range over the finite values.
    pub fn of(name: &str, location: &'static str, components: usize, values: &[f64]) -> FieldEntry {
        let mut min = f64::INFINITY;
        let mut max = f64::NEG_INFINITY;
        let mut finite = true;
        for &v in values {
            if v.is_finite() {
                min = min.min(v);
                max = max.max(v);
            } else {
                finite = false;
            }
        }
        if min > max {
            (min, max) = (f64::NAN, f64::NAN);
        }
        FieldEntry {
            name: name.to_string(),
            location,
            components,
            values: values.len() as u64,
            min,
            max,
            finite,
        }
    }
}

impl std::fmt::Display for Listing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "{}-D mesh", self.dimension)?;
        for z in &self.zones {
            writeln!(f, "  zone '{}' ({}): {} {}", z.name, z.kind, z.count, z.holds)?;
        }
        for x in &self.fields {
            let comps = if x.components == 1 {
                String::new()
            } else {
                format!(", {} components", x.components)
            };
            let nan = if x.finite { "" } else { ", has non-finite values" };
            writeln!(
                f,
                "  field '{}' ({} data{comps}): {} values, {} .. {}{nan}",
                x.name, x.location, x.values, x.min, x.max
            )?;
        }
        Ok(())
    }
}
