//! Time series of image statistics: the paper's points on λ(t) (Fig. 6a), A the global maximum
//! and B the lowest value after it, before λ climbs back.
//!
//! Units: times in s, values as given. Invariant: non-finite points are skipped, the first of
//! equal values wins, so the marks are deterministic. This is the one implementation of the
//! marks: plots, summaries and shard merges all call it.

/// A marked point of a time series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mark {
    /// Index of the frame.
    pub index: usize,
    /// Its time (s).
    pub time_s: f64,
    /// The value there.
    pub value: f64,
}

/// A, the global maximum, and B, the lowest value after A (the paper's B at 200 s after A at
/// 135 s). Points whose time or value is not finite are skipped; the first of equal values
/// wins. `None` when the lengths differ or no point is finite; B is `None` when no finite point
/// follows A.
pub fn peak_and_dip(times: &[f64], values: &[f64]) -> Option<(Mark, Option<Mark>)> {
    if times.len() != values.len() {
        return None;
    }
    let finite = |i: &usize| times[*i].is_finite() && values[*i].is_finite();
    let a = (0..values.len())
        .filter(finite)
        .fold(None, |best: Option<usize>, i| match best {
            Some(b) if values[b] >= values[i] => Some(b),
            _ => Some(i),
        })?;
    let b = (a + 1..values.len())
        .filter(finite)
        .fold(None, |best: Option<usize>, i| match best {
            Some(b) if values[b] <= values[i] => Some(b),
            _ => Some(i),
        });
    let mark = |i: usize| Mark {
        index: i,
        time_s: times[i],
        value: values[i],
    };
    Some((mark(a), b.map(mark)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn marks_a_then_b() {
        let t = [0.0, 5.0, 10.0, 15.0, 20.0, 25.0];
        let l = [0.0, 0.3, 0.45, 0.2, 0.1, 0.4];
        let (a, b) = peak_and_dip(&t, &l).unwrap();
        assert_eq!((a.index, a.time_s), (2, 10.0));
        assert_eq!(b.unwrap().index, 4);
        let (a, b) = peak_and_dip(&[0.0, 1.0], &[0.0, 1.0]).unwrap();
        assert_eq!(a.index, 1);
        assert!(b.is_none());
        assert!(peak_and_dip(&[], &[]).is_none());
    }

    #[test]
    fn ties_keep_the_first_and_non_finite_points_are_skipped() {
        let (a, b) = peak_and_dip(&[0.0, 1.0, 2.0, 3.0, 4.0], &[0.5, 0.5, 0.1, 0.1, 0.3]).unwrap();
        assert_eq!((a.index, b.unwrap().index), (0, 2));
        let (a, b) = peak_and_dip(&[0.0, 1.0, 2.0], &[f64::NAN, 0.1, 0.2]).unwrap();
        assert_eq!((a.index, a.value), (2, 0.2));
        assert!(b.is_none());
        let (a, b) = peak_and_dip(&[0.0, 1.0, 2.0], &[0.3, f64::INFINITY, 0.2]).unwrap();
        assert_eq!((a.index, b.unwrap().index), (0, 2));
        assert!(peak_and_dip(&[0.0], &[]).is_none());
        assert!(peak_and_dip(&[0.0], &[f64::NAN]).is_none());
    }
}
