//! Frame selection: from the scene's time range and stride, or list of times, to the frames of
//! the source (nearest frame, or linear interpolation between the two around a time).
//!
//! Units: s. Invariant: picks are in increasing output order; `ordinal` numbers the outputs.
use crate::error::JobError;
use crate::plan::{FrameSpec, Plan};

/// One output frame.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FramePick {
    /// Output number (0, 1, …), used in file names.
    pub ordinal: usize,
    /// Source frame read.
    pub index: usize,
    /// Time of the output (s).
    pub time_s: f64,
    /// Second source frame and its weight in 0..1, when interpolating.
    pub blend: Option<(usize, f64)>,
}

/// Index of the source time nearest `t` (the earlier one on a tie).
pub fn nearest(times: &[f64], t: f64) -> usize {
    let mut best = 0;
    for (i, &ti) in times.iter().enumerate() {
        if (ti - t).abs() < (times[best] - t).abs() {
            best = i;
        }
    }
    best
}

/// The frames a plan asks for, given the source's frame times.
/// Frames selected twice are kept once; `notes` says how many were dropped.
pub fn select_frames(plan: &Plan, times: &[f64], notes: &mut Vec<String>) -> Result<Vec<FramePick>, JobError> {
    let err = |key: &str, message: String| plan.bad(key, message);
    if times.is_empty() {
        return Err(err(
            "data",
            format!("{}: the smoke source has no frames", plan.data.path.display()),
        ));
    }
    let (first, last) = (times[0], times[times.len() - 1]);
    let picks: Vec<FramePick> = match &plan.frames {
        FrameSpec::Range { start_s, end_s, stride } => times
            .iter()
            .enumerate()
            .filter(|(_, &t)| t >= *start_s - 1e-9 && t <= *end_s + 1e-9)
            .step_by(*stride)
            .enumerate()
            .map(|(ordinal, (index, &time_s))| FramePick {
                ordinal,
                index,
                time_s,
                blend: None,
            })
            .collect(),
        FrameSpec::Times { times_s, interpolate } => {
            let mut out = Vec::new();
            for (ordinal, &t) in times_s.iter().enumerate() {
                if *interpolate {
                    if t < first - 1e-9 || t > last + 1e-9 {
                        return Err(err(
                            "frames.times_s",
                            format!(
                                "{t} s is outside the data's {first}..{last} s; interpolation does not extrapolate"
                            ),
                        ));
                    }
                    let upper = times.partition_point(|&x| x < t).min(times.len() - 1);
                    let lower = upper.saturating_sub(1);
                    let pick = if upper == lower || (times[upper] - t).abs() < 1e-12 {
                        FramePick {
                            ordinal,
                            index: upper,
                            time_s: t,
                            blend: None,
                        }
                    } else {
                        let w = (t - times[lower]) / (times[upper] - times[lower]);
                        FramePick {
                            ordinal,
                            index: lower,
                            time_s: t,
                            blend: Some((upper, w)),
                        }
                    };
                    out.push(pick);
                } else {
                    // Half a frame interval of slack at each end: FDS writes 179.98 s for 180 s.
                    let slack = if times.len() > 1 {
                        0.5 * (last - first) / (times.len() - 1) as f64
                    } else {
                        1e-9
                    };
                    if t < first - slack || t > last + slack {
                        return Err(err(
                            "frames.times_s",
                            format!(
                                "{t} s is outside the data, which has {} frames from {first} s to {last} s",
                                times.len()
                            ),
                        ));
                    }
                    let index = nearest(times, t);
                    out.push(FramePick {
                        ordinal,
                        index,
                        time_s: times[index],
                        blend: None,
                    });
                }
            }
            out
        }
    };
    // A time asked for twice (or two times whose nearest frame is the same) is rendered once.
    let asked = picks.len();
    let mut seen = std::collections::HashSet::new();
    let mut picks: Vec<FramePick> = picks
        .into_iter()
        .filter(|p| seen.insert((p.index, p.blend.map(|(i, w)| (i, w.to_bits())), p.time_s.to_bits())))
        .collect();
    for (ordinal, p) in picks.iter_mut().enumerate() {
        p.ordinal = ordinal;
    }
    if picks.len() < asked {
        notes.push(format!(
            "{} of the {asked} requested times give a frame already selected; each frame is rendered once",
            asked - picks.len()
        ));
    }
    if let FrameSpec::Range { start_s, end_s, .. } = &plan.frames {
        let beyond: Vec<String> = [
            (*start_s, start_s.is_finite() && *start_s < first - 1e-9),
            (*end_s, end_s.is_finite() && *end_s > last + 1e-9),
        ]
        .iter()
        .filter(|(_, out)| *out)
        .map(|(t, _)| format!("{t} s"))
        .collect();
        if !beyond.is_empty() && !picks.is_empty() {
            notes.push(format!(
                "frames: {} lies outside the data ({first} s to {last} s); frames {} s to {} s are rendered",
                beyond.join(" and "),
                picks[0].time_s,
                picks[picks.len() - 1].time_s
            ));
        }
    }
    if picks.is_empty() {
        return Err(err(
            "frames",
            format!(
                "no frame falls in the range; the data has {} frames from {first} s to {last} s",
                times.len()
            ),
        ));
    }
    Ok(picks)
}

#[cfg(test)]
mod tests {
    use super::*;
    use sightline_render::camera::{Aim, Camera, Viewport};

    fn plan(frames: FrameSpec) -> Plan {
        let camera = Camera::new(
            [0.5, 0.5, 0.5],
            Aim::Direction([1.0, 0.0, 0.0]),
            [0.0, 0.0, 1.0],
            Viewport::VerticalFov { degrees: 60.0 },
            [4, 4],
        )
        .unwrap();
        let mut p = Plan::new("case.smv", camera);
        p.frames = frames;
        p
    }

    fn range(start_s: f64, end_s: f64, stride: usize) -> FrameSpec {
        FrameSpec::Range { start_s, end_s, stride }
    }

    fn times(times_s: &[f64], interpolate: bool) -> FrameSpec {
        FrameSpec::Times {
            times_s: times_s.to_vec(),
            interpolate,
        }
    }

    fn select_frames_for(plan: &Plan, times: &[f64]) -> Result<Vec<FramePick>, JobError> {
        select_frames(plan, times, &mut Vec::new())
    }

    #[test]
    fn issue_10_repeated_times_are_rendered_once() {
        let mut notes = Vec::new();
        let many = vec![7.4; 100_000];
        let p = select_frames(&plan(times(&many, false)), &TIMES, &mut notes).unwrap();
        assert_eq!(p.len(), 1);
        let p = select_frames(&plan(times(&[7.4, 5.0, 11.0, 10.0], false)), &TIMES, &mut notes).unwrap();
        assert_eq!(
            p.iter().map(|p| (p.ordinal, p.index)).collect::<Vec<_>>(),
            vec![(0, 1), (1, 2)]
        );
        assert!(notes[0].starts_with("99999 of the 100000 requested times"), "{notes:?}");
    }

    const TIMES: [f64; 6] = [0.0, 5.0, 10.0, 15.0, 20.0, 25.0];

    #[test]
    fn range_and_stride() {
        let p = select_frames_for(&plan(range(4.0, 21.0, 2)), &TIMES).unwrap();
        assert_eq!(
            p.iter().map(|p| (p.ordinal, p.index)).collect::<Vec<_>>(),
            vec![(0, 1), (1, 3)]
        );
        assert_eq!(select_frames_for(&plan(FrameSpec::all()), &TIMES).unwrap().len(), 6);
        assert!(select_frames_for(&plan(range(30.0, 40.0, 1)), &TIMES).is_err());
    }

    #[test]
    fn nearest_times_and_interpolation() {
        // Within half a frame interval past the last frame: the last frame.
        let p = select_frames_for(&plan(times(&[7.4, 7.6, 27.0], false)), &TIMES).unwrap();
        assert_eq!(p.iter().map(|p| p.index).collect::<Vec<_>>(), vec![1, 2, 5]);
        assert_eq!(p[0].time_s, 5.0);
        // Issue 11: a time beyond the data is an error naming the range, not the last frame.
        let e = select_frames_for(&plan(times(&[100.0], false)), &TIMES)
            .unwrap_err()
            .to_string();
        assert!(e.contains("100 s") && e.contains("0 s to 25 s"), "{e}");
        let p = select_frames_for(&plan(times(&[7.5, 10.0], true)), &TIMES).unwrap();
        assert_eq!((p[0].index, p[0].blend), (1, Some((2, 0.5))));
        assert_eq!(p[0].time_s, 7.5);
        assert_eq!((p[1].index, p[1].blend), (2, None));
        assert!(select_frames_for(&plan(times(&[30.0], true)), &TIMES).is_err());
    }

    #[test]
    fn nearest_prefers_the_earlier_frame_on_a_tie() {
        assert_eq!(nearest(&TIMES, 2.5), 0);
        assert_eq!(nearest(&TIMES, 2.6), 1);
    }
}
