//! CGNS element sections (`Elements_t`): fixed-type sections, `MIXED`, `NGON_n` and `NFACE_n`,
//! with or without `ElementStartOffset` (CGNS 4 and CGNS 3 layouts), into the faces of each
//! volume cell and the point lists of face elements.
//!
//! Invariants: element ids are the file's (1-based, `ElementRange`); point ids returned are
//! 0-based within the zone; higher-order elements keep their corner nodes only (CGNS lists
//! them first); every count and id is checked against the zone's vertex count and the limits
//! before it is used. A volume cell's faces come out in the VTK tables of
//! [`crate::vtk::cells`] (CGNS and VTK share the linear node orders) and are oriented later.
use crate::hdf5::H5;
use crate::{InputError, Limits, Reservation};

/// CGNS `ElementType_t` numbers used here.
pub const MIXED: i64 = 20;
/// `NGON_n`.
pub const NGON: i64 = 22;
/// `NFACE_n`.
pub const NFACE: i64 = 23;

/// A fixed element type: (nodes stored, corners, dimension, name, VTK type of a volume).
fn table(t: i64) -> Option<(usize, usize, usize, &'static str, u8)> {
    use crate::vtk::cells::{HEXAHEDRON, PYRAMID, TETRA, WEDGE};
    Some(match t {
        2 => (1, 1, 0, "NODE", 0),
        3 => (2, 2, 1, "BAR_2", 0),
        4 => (3, 2, 1, "BAR_3", 0),
        5 => (3, 3, 2, "TRI_3", 0),
        6 => (6, 3, 2, "TRI_6", 0),
        7 => (4, 4, 2, "QUAD_4", 0),
        8 => (8, 4, 2, "QUAD_8", 0),
        9 => (9, 4, 2, "QUAD_9", 0),
        10 => (4, 4, 3, "TETRA_4", TETRA),
        11 => (10, 4, 3, "TETRA_10", TETRA),
        12 => (5, 5, 3, "PYRA_5", PYRAMID),
        13 => (14, 5, 3, "PYRA_14", PYRAMID),
        14 => (6, 6, 3, "PENTA_6", WEDGE),
        15 => (15, 6, 3, "PENTA_15", WEDGE),
        16 => (18, 6, 3, "PENTA_18", WEDGE),
        17 => (8, 8, 3, "HEXA_8", HEXAHEDRON),
        18 => (20, 8, 3, "HEXA_20", HEXAHEDRON),
        19 => (27, 8, 3, "HEXA_27", HEXAHEDRON),
        21 => (13, 5, 3, "PYRA_13", PYRAMID),
        24 => (9, 3, 2, "TRI_9", 0),
        25 => (10, 3, 2, "TRI_10", 0),
        26 => (12, 4, 2, "QUAD_12", 0),
        27 => (16, 4, 2, "QUAD_16", 0),
        28 => (16, 4, 3, "TETRA_16", TETRA),
        29 => (20, 4, 3, "TETRA_20", TETRA),
        30 => (21, 5, 3, "PYRA_21", PYRAMID),
        31 => (29, 5, 3, "PYRA_29", PYRAMID),
        32 => (30, 5, 3, "PYRA_30", PYRAMID),
        33 => (24, 6, 3, "PENTA_24", WEDGE),
        34 => (38, 6, 3, "PENTA_38", WEDGE),
        35 => (40, 6, 3, "PENTA_40", WEDGE),
        36 => (32, 8, 3, "HEXA_32", HEXAHEDRON),
        37 => (56, 8, 3, "HEXA_56", HEXAHEDRON),
        38 => (64, 8, 3, "HEXA_64", HEXAHEDRON),
        _ => return None,
    })
}

/// The name of an element type, for messages and listings.
pub fn type_name(t: i64) -> String {
    match t {
        MIXED => "MIXED".into(),
        NGON => "NGON_n".into(),
        NFACE => "NFACE_n".into(),
        _ => table(t).map_or_else(|| format!("element type {t}"), |k| k.3.to_string()),
    }
}

/// A fixed element type: nodes stored, corners, dimension and the VTK type of a volume.
pub fn fixed(t: i64) -> Option<(usize, usize, usize, u8)> {
    table(t).map(|(stored, corners, dim, _, vtk)| (stored, corners, dim, vtk))
}

/// One element section as read.
#[derive(Debug)]
pub struct Section {
    /// Node name.
    pub name: String,
    /// Element type.
    pub kind: i64,
    /// First and last element id.
    pub range: (u64, u64),
    /// Per element: offsets into `conn` (elements + 1 entries).
    pub offsets: Vec<usize>,
    /// The connectivity as stored (MIXED: type then nodes; NGON: node ids; NFACE: signed face
    /// ids), counts of the CGNS 3 layout removed.
    pub conn: Vec<i64>,
    /// MIXED only: the type of each element.
    pub types: Vec<i64>,
}

impl Section {
    /// Elements in the section.
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// The stored node or face ids of element `k` (0-based within the section), without a
    /// MIXED type tag.
    pub fn element(&self, k: usize) -> &[i64] {
        let (a, b) = (self.offsets[k], self.offsets[k + 1]);
        if self.kind == MIXED {
            &self.conn[a + 1..b]
        } else {
            &self.conn[a..b]
        }
    }

    /// The type of element `k`.
    pub fn type_of(&self, k: usize) -> i64 {
        if self.kind == MIXED {
            self.types[k]
        } else {
            self.kind
        }
    }
}

/// Reads the section at `object` (a group labelled `Elements_t`).
pub fn read(h: &H5, object: &str, name: &str, limits: &Limits, ledger: &Reservation) -> Result<Section, InputError> {
    let head = h.read_i64(&format!("{object}/ data"), 2, limits, ledger)?.0;
    let kind = *head.first().ok_or_else(|| h.bad(object, "no element type"))?;
    let r = h
        .read_i64(&format!("{object}/ElementRange/ data"), 2, limits, ledger)?
        .0;
    if r.len() != 2 || r[0] < 1 || r[1] < r[0] {
        return Err(h.bad(
            &format!("{object}/ElementRange"),
            format!("range {r:?} is not start ≥ 1 .. end ≥ start"),
        ));
    }
    let n = (r[1] - r[0] + 1) as u64;
    if n > limits.max_mesh_items {
        return Err(InputError::Limit {
            path: h.path().to_path_buf(),
            place: crate::Place::File,
            message: format!("section '{name}' claims {n} elements"),
            limit: limits.max_mesh_items,
        });
    }
    let conn_obj = format!("{object}/ElementConnectivity/ data");
    let conn = h
        .read_i64(&conn_obj, limits.max_mesh_items.saturating_mul(32), limits, ledger)?
        .0;
    let offs_obj = format!("{object}/ElementStartOffset/ data");
    let given: Option<Vec<i64>> = if h.is_dataset(&offs_obj) {
        Some(h.read_i64(&offs_obj, n + 1, limits, ledger)?.0)
    } else {
        None
    };
    let n = n as usize;
    limits.grow(
        ledger,
        h.path(),
        crate::Place::File,
        8 * (n as u64 + 1) * 2,
        &format!("the offsets of section '{name}'"),
    )?;
    let bad = |m: String| h.bad(&conn_obj, format!("section '{name}': {m}"));
    let mut offsets = Vec::with_capacity(n + 1);
    let mut types = Vec::new();
    let mut out_conn = conn;
    match (kind, given) {
        (MIXED | NGON | NFACE, Some(o)) => {
            if o.len() != n + 1 || o[0] != 0 || o.windows(2).any(|w| w[1] <= w[0]) || o[n] as usize != out_conn.len() {
                return Err(h.bad(
                    &offs_obj,
                    format!(
                    "section '{name}': {} offsets for {n} elements do not rise from 0 to the {} connectivity entries",
                    o.len(),
                    out_conn.len()
                ),
                ));
            }
            offsets.extend(o.iter().map(|&x| x as usize));
            if kind == MIXED {
                for k in 0..n {
                    let t = out_conn[offsets[k]];
                    let (stored, _, _, _) =
                        fixed(t).ok_or_else(|| bad(format!("element {} has type {t}", r[0] as usize + k)))?;
                    if offsets[k + 1] - offsets[k] != stored + 1 {
                        return Err(bad(format!(
                            "element {} of type {} has {} nodes",
                            r[0] as usize + k,
                            type_name(t),
                            offsets[k + 1] - offsets[k] - 1
                        )));
                    }
                    types.push(t);
                }
            }
        }
        (MIXED, None) => {
            offsets.push(0);
            let mut at = 0usize;
            for k in 0..n {
                let t = *out_conn
                    .get(at)
                    .ok_or_else(|| bad(format!("ends before element {}", r[0] as usize + k)))?;
                let (stored, _, _, _) =
                    fixed(t).ok_or_else(|| bad(format!("element {} has type {t}", r[0] as usize + k)))?;
                at += 1 + stored;
                if at > out_conn.len() {
                    return Err(bad(format!("ends inside element {}", r[0] as usize + k)));
                }
                types.push(t);
                offsets.push(at);
            }
            if at != out_conn.len() {
                return Err(bad(format!("{} entries after the last element", out_conn.len() - at)));
            }
        }
        (NGON | NFACE, None) => {
            // CGNS 3: [k, ids…] per element; the counts are removed.
            let mut stripped = Vec::with_capacity(out_conn.len().saturating_sub(n));
            offsets.push(0);
            let mut at = 0usize;
            for k in 0..n {
                let c = *out_conn
                    .get(at)
                    .ok_or_else(|| bad(format!("ends before element {}", r[0] as usize + k)))?;
                if c < 1 || c as usize > out_conn.len() - at - 1 {
                    return Err(bad(format!("element {} claims {c} entries", r[0] as usize + k)));
                }
                stripped.extend_from_slice(&out_conn[at + 1..at + 1 + c as usize]);
                at += 1 + c as usize;
                offsets.push(stripped.len());
            }
            if at != out_conn.len() {
                return Err(bad(format!("{} entries after the last element", out_conn.len() - at)));
            }
            out_conn = stripped;
        }
        (t, _) => {
            let (stored, _, _, _) = fixed(t).ok_or_else(|| {
                h.bad(
                    object,
                    format!("section '{name}' has element type {t}, which is not a CGNS type"),
                )
            })?;
            if out_conn.len() != n * stored {
                return Err(bad(format!(
                    "{} entries for {n} elements of {} nodes",
                    out_conn.len(),
                    stored
                )));
            }
            offsets.extend((0..=n).map(|k| k * stored));
        }
    }
    for k in 0..n {
        let a = offsets[k] + usize::from(kind == MIXED);
        if offsets[k + 1] <= a && kind != MIXED {
            return Err(bad(format!("element {} is empty", r[0] as usize + k)));
        }
    }
    Ok(Section {
        name: name.to_string(),
        kind,
        range: (r[0] as u64, r[1] as u64),
        offsets,
        conn: out_conn,
        types,
    })
}
