//! The per-frame tables of a run besides `frames.csv`: `targets.csv` (signs and targets),
//! `visibility.csv` (line-of-sight visibility distance) and `maps.csv` (floor maps). Plain CSV
//! with a header line; names are quoted where they need it (RFC 4180); numbers with 6 decimals,
//! so outputs are deterministic. Units: s, m; τ dimensionless.
use crate::error::RunError;
use crate::scene::Plan;
use sightline_report as report;

/// A CSV field: quoted (RFC 4180) when it holds a comma, a quote or a line break.
pub(crate) fn csv_field(s: &str) -> std::borrow::Cow<'_, str> {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\"")).into()
    } else {
        s.into()
    }
}

/// `maps.csv`: per frame and map, the observer points with data, the fraction of them that see
/// the target (τ ≤ C) and the fraction whose line of sight a surface blocks.
pub(crate) fn write_maps_csv(
    plan: &Plan,
    rows: &[report::FrameRow],
    maps: &[Vec<(usize, f64, f64)>],
) -> Result<(), RunError> {
    let mut text = String::from("frame,time_s,map,target,points,visible_fraction,blocked_fraction\n");
    for (row, per_map) in rows.iter().zip(maps) {
        for (spec, (points, seen, blocked)) in plan.maps.iter().zip(per_map) {
            text += &format!(
                "{},{:.6},{},{},{},{:.6},{:.6}\n",
                row.frame,
                row.time_s,
                csv_field(&spec.name),
                csv_field(&spec.target),
                points,
                seen,
                blocked
            );
        }
    }
    report::atomic_write(plan.out_dir.join("maps.csv"), |w| w.write_all(text.as_bytes()))?;
    Ok(())
}

/// `visibility.csv`: per frame, the mean over pixels of the distance at which τ reaches C (or the
/// surface where it never does), and the fraction of pixels whose line of sight the smoke cuts
/// short.
pub(crate) fn write_visibility_csv(
    plan: &Plan,
    rows: &[report::FrameRow],
    vis: &[Option<(f64, f64)>],
) -> Result<(), RunError> {
    let mut text = String::from("frame,time_s,mean_visibility_distance_m,limited_fraction,visibility_factor\n");
    for (row, v) in rows.iter().zip(vis) {
        if let Some((mean, limited)) = v {
            text += &format!(
                "{},{:.6},{:.6},{:.6},{}\n",
                row.frame, row.time_s, mean, limited, plan.visibility_factor
            );
        }
    }
    report::atomic_write(plan.out_dir.join("visibility.csv"), |w| w.write_all(text.as_bytes()))?;
    Ok(())
}

/// `targets.csv`: per frame and target, the mean optical depth τ over the target's pixels, the
/// transmission exp(−τ) and whether it is visible, τ ≤ C (the visibility constant of
/// S = C/K: 8 for light-emitting signs, 3 for light-reflecting surfaces).
pub(crate) fn write_targets_csv(
    plan: &Plan,
    rows: &[report::FrameRow],
    targets: &[Vec<(usize, f64)>],
) -> Result<(), RunError> {
    let mut text =
        String::from("frame,time_s,target,pixels,mean_optical_depth,transmission,visibility_factor,visible\n");
    for (row, per_target) in rows.iter().zip(targets) {
        for ((rect, c), &(px, t)) in plan.targets.iter().zip(per_target) {
            let visible = if px == 0 {
                ""
            } else if t <= *c {
                "1"
            } else {
                "0"
            };
            text += &format!(
                "{},{:.6},{},{},{:.6},{:.6},{},{}\n",
                row.frame,
                row.time_s,
                csv_field(&rect.name),
                px,
                t,
                (-t).exp(),
                c,
                visible
            );
        }
    }
    report::atomic_write(plan.out_dir.join("targets.csv"), |w| w.write_all(text.as_bytes()))?;
    Ok(())
}
