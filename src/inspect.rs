//! `sightline inspect`: what a case holds, as text or JSON. FDS cases use the FDS reader's own
//! detailed inspection; other formats are described from the opened case.
use crate::error::RunError;
use serde_json::json;
use sightline_field::Domain;
use std::path::Path;

/// Describes the case at `path`; JSON when `as_json`.
pub fn inspect(path: &Path, as_json: bool) -> Result<String, RunError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    if ext == "smv" {
        let report = sightline_input::fds::inspect(path, &sightline_input::fds::InspectOptions::default())?;
        return Ok(if as_json { report.to_json() } else { report.to_string() });
    }
    let case = if path.is_dir() || path.to_string_lossy().ends_with(".foam") {
        sightline_input::openfoam::open(path, &Default::default())?
    } else {
        sightline_input::vtk::open(path, &Default::default())?
    };
    let (lo, hi) = case.domain.bounds();
    let mesh = match &case.domain {
        Domain::Rectilinear(mm) => json!({
            "kind": "rectilinear",
            "meshes": mm.meshes().iter().map(|g| json!({"name": g.name, "cells": g.cells(), "min": g.min(), "max": g.max(), "stretched": g.is_stretched()})).collect::<Vec<_>>(),
        }),
        Domain::Polyhedral(p) => json!({
            "kind": "polyhedral",
            "cells": p.cell_count(),
            "faces": p.face_count(),
            "points": p.points().len(),
            "patches": p.patches().iter().map(|pa| json!({"name": pa.name, "type": pa.kind, "faces": pa.count, "class": p.surfaces()[pa.surface as usize].class.name()})).collect::<Vec<_>>(),
        }),
    };
    let sources: Vec<_> = case
        .sources
        .iter()
        .map(|s| {
            let i = s.info();
            json!({"label": i.label, "units": i.units, "quantity": i.quantity.name(), "location": i.location.name(), "kind": format!("{:?}", i.kind), "frames": i.times.len(), "first_time_s": i.times.first(), "last_time_s": i.times.last()})
        })
        .collect();
    let value = json!({"format": case.format, "bounds_m": [lo, hi], "mesh": mesh, "sources": sources, "warnings": case.warnings});
    if as_json {
        return Ok(serde_json::to_string_pretty(&value).unwrap_or_default());
    }
    let mut t = format!("{} case: {}\n", case.format, path.display());
    t += &format!(
        "bounds: ({:.3}, {:.3}, {:.3}) .. ({:.3}, {:.3}, {:.3}) m\n",
        lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]
    );
    match &case.domain {
        Domain::Rectilinear(mm) => {
            for g in mm.meshes() {
                let c = g.cells();
                t += &format!(
                    "mesh '{}': {}x{}x{} cells{}\n",
                    g.name,
                    c[0],
                    c[1],
                    c[2],
                    if g.is_stretched() { ", stretched" } else { "" }
                );
            }
        }
        Domain::Polyhedral(p) => {
            t += &format!(
                "polyhedral mesh: {} cells, {} faces, {} points\n",
                p.cell_count(),
                p.face_count(),
                p.points().len()
            );
            for pa in p.patches() {
                t += &format!(
                    "  patch '{}' ({}): {} faces, rays: {}\n",
                    pa.name,
                    pa.kind,
                    pa.count,
                    p.surfaces()[pa.surface as usize].class.name()
                );
            }
        }
    }
    for s in &case.sources {
        let i = s.info();
        let span = match (i.times.first(), i.times.last()) {
            (Some(a), Some(b)) => format!("{} frames, {a} .. {b} s", i.times.len()),
            _ => "no frames".into(),
        };
        t += &format!(
            "source '{}' [{}] ({}, {} data): {span}\n",
            i.label,
            i.units,
            i.quantity.name(),
            i.location.name()
        );
    }
    for w in &case.warnings {
        t += &format!("warning: {w}\n");
    }
    Ok(t)
}
