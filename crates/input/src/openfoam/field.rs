//! Volume fields (`volScalarField`, `volVectorField`): the `internalField` entry, uniform or
//! nonuniform, ASCII or binary.
//!
//! Invariant: the values returned are one per cell (`comps` per cell, flattened), in OpenFOAM's
//! cell order, as written (the field's own units; the `dimensions` entry is not converted).
use super::lexer::{Lexer, Source, Tok};
use super::list;
use super::mesh::skip_entry;
use crate::{InputError, Limits, Reservation};

/// The internal field of a volume field file.
#[derive(Debug, Clone, PartialEq)]
pub struct InternalField {
    /// Components per cell: 1 (scalar) or 3 (vector).
    pub comps: usize,
    /// Values, `comps` per cell, flattened.
    pub values: Vec<f64>,
}

/// Reads the internal field of a volume field file holding `n_cells` cells. `want` is 1 for a
/// scalar, 3 for a vector, or 0 to accept either.
pub(crate) fn parse_internal_field(
    src: &Source,
    n_cells: usize,
    want: usize,
    limits: &Limits,
    ledger: &Reservation,
) -> Result<InternalField, InputError> {
    let mut lx = Lexer::new(src, limits, ledger)?;
    let comps = match lx.header.class.as_str() {
        "volScalarField" => 1,
        "volVectorField" => 3,
        "" => want.max(1),
        other => {
            return Err(InputError::Unsupported {
                path: src.path.clone(),
                place: lx.place(0),
                message: format!("field class '{other}': volScalarField and volVectorField are read"),
            })
        }
    };
    if want != 0 && comps != want {
        return Err(lx.err_at(
            0,
            format!(
                "expected a {} field, found class {}",
                if want == 1 { "scalar" } else { "vector" },
                lx.header.class
            ),
        ));
    }
    loop {
        let at = lx.pos;
        match lx.next()? {
            Tok::Word("internalField") => break,
            // Directives (`#include "file"`, `#inputMode merge`) take one argument, no ';'.
            Tok::Word(w) if w.starts_with('#') => {
                if w == "#include" || w == "#includeEtc" || w == "#includeFunc" {
                    return Err(InputError::Unsupported {
                        path: src.path.clone(),
                        place: lx.place(at),
                        message: format!("{w} in a field file; expand it first (foamDictionary -expand)"),
                    });
                }
                lx.next()?;
            }
            Tok::Word(_) | Tok::Str(_) => {
                skip_entry(&mut lx)?;
            }
            Tok::Eof => return Err(lx.err_at(at, "no 'internalField' entry in the file")),
            t => return Err(lx.err_at(at, format!("expected a keyword, found {}", t.describe()))),
        }
    }
    let at = lx.pos;
    let values = match lx.next()? {
        Tok::Word("uniform") => {
            let v = if comps == 1 {
                vec![lx.scalar("(the uniform value)")?]
            } else {
                lx.expect_punct(b'(', "opening the uniform vector")?;
                let v = (0..comps)
                    .map(|_| lx.scalar("(a uniform vector component)"))
                    .collect::<Result<Vec<_>, _>>()?;
                lx.expect_punct(b')', "closing the uniform vector")?;
                v
            };
            let total = (n_cells as u64).saturating_mul(comps as u64);
            if total > limits.max_values {
                return Err(InputError::Limit {
                    path: src.path.clone(),
                    place: lx.place(at),
                    message: format!("a field of {n_cells} cells"),
                    limit: limits.max_values,
                });
            }
            lx.reserve(8 * total, &format!("a uniform field of {n_cells} cells"))?;
            let mut out = Vec::with_capacity(total as usize);
            for _ in 0..n_cells {
                out.extend_from_slice(&v);
            }
            out
        }
        Tok::Word("nonuniform") => {
            let lat = lx.pos;
            match lx.next()? {
                Tok::Word("List<scalar>") if comps == 1 => {}
                Tok::Word("List<vector>") if comps == 3 => {}
                t => {
                    return Err(lx.err_at(
                        lat,
                        format!(
                            "expected {} after 'nonuniform', found {}",
                            if comps == 1 { "List<scalar>" } else { "List<vector>" },
                            t.describe()
                        ),
                    ))
                }
            }
            let lat = lx.pos;
            // The count must be the mesh's: checked before the list (a uniform `N{v}` list
            // would otherwise be allocated from a few bytes).
            if let Tok::Num(n) = lx.peek()? {
                if n.parse::<u64>().ok() != Some(n_cells as u64) {
                    return Err(lx.err_at(
                        lat,
                        format!("the internal field has {n} values but the mesh has {n_cells} cells: the field belongs to another mesh"),
                    ));
                }
            }
            let v = list::scalars(&mut lx, comps, "field values", limits.max_values)?;
            if v.len() != n_cells * comps {
                return Err(lx.err_at(
                    lat,
                    format!(
                        "the internal field has {} values but the mesh has {n_cells} cells: the field belongs to \
                         another mesh",
                        v.len() / comps
                    ),
                ));
            }
            v
        }
        Tok::Word(w) if w.starts_with('$') || w.starts_with('#') => {
            return Err(InputError::Unsupported {
                path: src.path.clone(),
                place: lx.place(at),
                message: format!("internalField is '{w}' (a macro); expand the file first (foamDictionary -expand)"),
            })
        }
        t => {
            return Err(lx.err_at(
                at,
                format!(
                    "expected 'uniform' or 'nonuniform' after internalField, found {}",
                    t.describe()
                ),
            ))
        }
    };
    lx.expect_punct(b';', "ending the internalField entry")?;
    Ok(InternalField { comps, values })
}
