//! Shards: the I-th of N equal, contiguous parts of a run's work, so that N processes (a job
//! array of a cluster's scheduler) can share it and a merge can put their results together.
//!
//! The work is the run's units ([`crate::Job::unit_count`]: (frame, camera) pairs, frame-major,
//! or frames when a plan has no camera). Shard `I` of `N` takes units
//! `⌊I·U/N⌋ .. ⌊(I+1)·U/N⌋`: the parts cover every unit exactly once, in order, and differ in
//! size by at most one. Invariant: `index < count`, `count ≥ 1`.
use std::ops::Range;
use std::path::{Path, PathBuf};

/// One part of a split run: shard `index` of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// Which part, `0..count`.
    pub index: usize,
    /// How many parts.
    pub count: usize,
}

impl Shard {
    /// Shard `index` of `count`, or why not.
    pub fn new(index: usize, count: usize) -> Result<Shard, String> {
        if count == 0 {
            return Err("the number of shards must be at least 1".into());
        }
        if index >= count {
            return Err(format!(
                "shard {index} does not exist: shards of {count} are numbered 0 to {}",
                count - 1
            ));
        }
        Ok(Shard { index, count })
    }

    /// `I/N` as the command line writes it (`--shard 3/8`).
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = || format!("'{text}' is not a shard such as 0/4 (index/count, 0 ≤ index < count)");
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let i: usize = i.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        Shard::new(i, n)
    }

    /// The units of `total` this shard does.
    pub fn units(&self, total: usize) -> Range<usize> {
        let at = |i: usize| (i as u128 * total as u128 / self.count as u128) as usize;
        at(self.index)..at(self.index + 1)
    }

    /// The shard's folder beside the run folder `run_dir`: `<run_dir>.shard-I-of-N`.
    pub fn dir_beside(&self, run_dir: &Path) -> PathBuf {
        let name = run_dir
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_else(|| "out".into());
        run_dir.with_file_name(format!("{name}.shard-{}-of-{}", self.index, self.count))
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::Shard;

    #[test]
    fn shards_cover_every_unit_once_in_order() {
        for total in [0usize, 1, 2, 5, 17, 100] {
            for count in 1..=9 {
                let mut next = 0;
                for i in 0..count {
                    let r = Shard::new(i, count).unwrap().units(total);
                    assert_eq!(r.start, next, "total {total}, {i}/{count}");
                    assert!(r.len() == total / count || r.len() == total / count + 1);
                    next = r.end;
                }
                assert_eq!(next, total);
            }
        }
    }

    #[test]
    fn parse_accepts_i_of_n_only() {
        assert_eq!(Shard::parse("2/5").unwrap(), Shard { index: 2, count: 5 });
        assert!(Shard::parse("5/5").unwrap_err().contains("numbered 0 to 4"));
        assert!(Shard::parse("0/0").is_err());
        assert!(Shard::parse("1-4").is_err());
        assert!(Shard::parse("a/4").is_err());
        let d = Shard::new(1, 3).unwrap().dir_beside(std::path::Path::new("runs/out"));
        assert_eq!(d, std::path::Path::new("runs/out.shard-1-of-3"));
    }
}
