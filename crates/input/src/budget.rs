//! The memory budget of one run: a byte count shared by every reader of the run and charged
//! before each large allocation, so that a header claiming more than the machine can hold is
//! refused with a message instead of aborting the process.
//!
//! Role: [`Budget`] is a shared counter (an `Arc` of atomics; cloning shares it) with a fixed
//! limit in bytes. Readers charge it through a [`Reservation`], which returns its bytes when it
//! is dropped (scratch buffers, one frame being decoded) or keeps them for the rest of the run
//! ([`Reservation::keep`]: a mesh that the [`crate::Case`] holds). This is image-rs's
//! `Limits::reserve`/`free`, made shareable across threads and across the readers of one run.
//!
//! Invariants: `used ≤ limit` at all times (a charge that would exceed the limit fails and
//! changes nothing); charges are estimates of heap bytes (element size × count, plus the
//! per-element overhead of nested vectors where that matters), rounded up, never down. Units:
//! bytes.
//!
//! The default limit ([`Budget::from_system`]) is half of the smallest of physical memory
//! (`MemTotal`), the cgroup memory limit and the address-space / data-size rlimits (`ulimit
//! -v`, `ulimit -d`), read once from `/proc` and `/sys`; 4 GiB where none of them can be read.
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, OnceLock};

/// Limit used when the machine's memory cannot be read (not Linux, no `/proc`).
pub const FALLBACK_BUDGET_BYTES: u64 = 4 << 30;

/// A memory budget shared by the readers of one run (cloning shares the counter).
#[derive(Clone)]
pub struct Budget {
    inner: Arc<Inner>,
}

struct Inner {
    limit: u64,
    used: AtomicU64,
    peak: AtomicU64,
}

/// A charge that did not fit: what was asked, what was in use, and the limit (bytes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BudgetExceeded {
    /// Bytes asked for.
    pub requested: u64,
    /// Bytes already charged when it was asked.
    pub used: u64,
    /// The budget's limit.
    pub limit: u64,
}

impl std::fmt::Display for BudgetExceeded {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} asked with {} of the {} memory budget in use",
            human_bytes(self.requested),
            human_bytes(self.used),
            human_bytes(self.limit)
        )
    }
}

impl std::error::Error for BudgetExceeded {}

impl Budget {
    /// A budget of `limit` bytes.
    pub fn new(limit: u64) -> Budget {
        Budget {
            inner: Arc::new(Inner {
                limit,
                used: AtomicU64::new(0),
                peak: AtomicU64::new(0),
            }),
        }
    }

    /// A budget that never refuses (still counts, for [`Budget::peak`]).
    pub fn unlimited() -> Budget {
        Budget::new(u64::MAX)
    }

    /// A budget of [`system_budget_bytes`]: half of what this process may use.
    pub fn from_system() -> Budget {
        Budget::new(system_budget_bytes())
    }

    /// The limit (bytes).
    pub fn limit(&self) -> u64 {
        self.inner.limit
    }

    /// Bytes charged now.
    pub fn used(&self) -> u64 {
        self.inner.used.load(Ordering::Relaxed)
    }

    /// Most bytes charged at any one time so far.
    pub fn peak(&self) -> u64 {
        self.inner.peak.load(Ordering::Relaxed)
    }

    /// Bytes that can still be charged.
    pub fn available(&self) -> u64 {
        self.limit().saturating_sub(self.used())
    }

    /// Charges `bytes`, returned when the reservation is dropped.
    pub fn try_reserve(&self, bytes: u64) -> Result<Reservation, BudgetExceeded> {
        let r = self.reservation();
        r.grow(bytes)?;
        Ok(r)
    }

    /// An empty reservation on this budget, to be grown as buffers are allocated.
    pub fn reservation(&self) -> Reservation {
        Reservation {
            budget: self.clone(),
            bytes: AtomicU64::new(0),
        }
    }

    /// True when both handles share one counter.
    pub fn same_as(&self, other: &Budget) -> bool {
        Arc::ptr_eq(&self.inner, &other.inner)
    }

    fn charge(&self, bytes: u64) -> Result<(), BudgetExceeded> {
        let inner = &self.inner;
        let mut used = inner.used.load(Ordering::Relaxed);
        loop {
            let new = used
                .checked_add(bytes)
                .filter(|&n| n <= inner.limit)
                .ok_or(BudgetExceeded {
                    requested: bytes,
                    used,
                    limit: inner.limit,
                })?;
            match inner
                .used
                .compare_exchange_weak(used, new, Ordering::AcqRel, Ordering::Relaxed)
            {
                Ok(_) => {
                    inner.peak.fetch_max(new, Ordering::Relaxed);
                    return Ok(());
                }
                Err(now) => used = now,
            }
        }
    }

    fn free(&self, bytes: u64) {
        let _ = self
            .inner
            .used
            .fetch_update(Ordering::AcqRel, Ordering::Relaxed, |u| Some(u.saturating_sub(bytes)));
    }
}

impl Default for Budget {
    fn default() -> Self {
        Budget::from_system()
    }
}

impl std::fmt::Debug for Budget {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Budget")
            .field("limit", &self.limit())
            .field("used", &self.used())
            .finish()
    }
}

/// Two budgets are equal when their limits are (a setting compared as a setting; the bytes in
/// use are not compared).
impl PartialEq for Budget {
    fn eq(&self, other: &Self) -> bool {
        self.limit() == other.limit()
    }
}

/// Bytes charged to a [`Budget`]; they are returned when this is dropped, unless
/// [`Reservation::keep`] made them last for the run.
#[derive(Debug)]
pub struct Reservation {
    budget: Budget,
    bytes: AtomicU64,
}

impl Reservation {
    /// Bytes held.
    pub fn bytes(&self) -> u64 {
        self.bytes.load(Ordering::Relaxed)
    }

    /// Charges `bytes` more; on failure nothing changes.
    pub fn grow(&self, bytes: u64) -> Result<(), BudgetExceeded> {
        self.budget.charge(bytes)?;
        self.bytes.fetch_add(bytes, Ordering::Relaxed);
        Ok(())
    }

    /// Returns up to `bytes` of the held bytes to the budget.
    pub fn shrink(&self, bytes: u64) {
        let mut taken = 0;
        let _ = self.bytes.fetch_update(Ordering::AcqRel, Ordering::Relaxed, |b| {
            taken = b.min(bytes);
            Some(b - taken)
        });
        self.budget.free(taken);
    }

    /// Moves the bytes of `other` (on the same budget) into this reservation.
    pub fn absorb(&self, other: Reservation) {
        if other.budget.same_as(&self.budget) {
            let b = other.bytes.swap(0, Ordering::AcqRel);
            self.bytes.fetch_add(b, Ordering::Relaxed);
        }
    }

    /// Keeps the bytes charged for the rest of the run (the data they stand for lives as long
    /// as the run: a mesh held by a [`crate::Case`]).
    pub fn keep(self) {
        self.bytes.store(0, Ordering::Relaxed);
    }

    /// The budget charged.
    pub fn budget(&self) -> &Budget {
        &self.budget
    }
}

impl Drop for Reservation {
    fn drop(&mut self) {
        let b = *self.bytes.get_mut();
        if b > 0 {
            self.budget.free(b);
        }
    }
}

/// Half of the smallest of: physical memory, the cgroup memory limit, the address-space and
/// data-size rlimits of this process; [`FALLBACK_BUDGET_BYTES`] when none can be read. Read
/// once per process.
pub fn system_budget_bytes() -> u64 {
    static BYTES: OnceLock<u64> = OnceLock::new();
    *BYTES.get_or_init(|| {
        let read = |p: &str| std::fs::read_to_string(p).ok();
        let mut caps = Vec::new();
        if let Some(m) = read("/proc/meminfo").and_then(|t| meminfo_total(&t)) {
            caps.push(m);
        }
        for p in [
            "/sys/fs/cgroup/memory.max",
            "/sys/fs/cgroup/memory/memory.limit_in_bytes",
        ] {
            if let Some(v) = read(p).and_then(|t| t.trim().parse::<u64>().ok()) {
                // cgroup v1 writes ~2^63 for "no limit".
                if v < 1 << 60 {
                    caps.push(v);
                }
            }
        }
        if let Some(t) = read("/proc/self/limits") {
            caps.extend(rlimits(&t));
        }
        caps.into_iter().min().map_or(FALLBACK_BUDGET_BYTES, |m| m / 2)
    })
}

/// `MemTotal` of `/proc/meminfo` text, bytes.
fn meminfo_total(text: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kb.checked_mul(1024)
}

/// The soft address-space and data-size limits of `/proc/self/limits` text, bytes (absent when
/// unlimited).
fn rlimits(text: &str) -> Vec<u64> {
    text.lines()
        .filter(|l| l.starts_with("Max address space") || l.starts_with("Max data size"))
        .filter_map(|l| {
            let rest = l.split_once("size").or_else(|| l.split_once("space"))?.1;
            rest.split_whitespace().next()?.parse::<u64>().ok()
        })
        .collect()
}

/// Parses a memory size as a user writes it: `8G`, `512M`, `1.5GiB`, `2e9`, `1048576` (bytes).
/// K, M, G, T are powers of 1024 (`KB`/`KiB` alike).
pub fn parse_memory_size(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let split = t
        .find(|c: char| c.is_ascii_alphabetic() && c != 'e' && c != 'E')
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let v: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a memory size (e.g. 8G, 512M, 2000000000)"))?;
    let mul = match unit.trim().to_ascii_uppercase().as_str() {
        "" | "B" => 1u64,
        "K" | "KB" | "KIB" => 1 << 10,
        "M" | "MB" | "MIB" => 1 << 20,
        "G" | "GB" | "GIB" => 1 << 30,
        "T" | "TB" | "TIB" => 1 << 40,
        _ => return Err(format!("'{s}': unknown unit '{unit}' (use K, M, G or T)")),
    };
    let bytes = v * mul as f64;
    if !(bytes.is_finite() && bytes >= 0.0 && bytes < u64::MAX as f64) {
        return Err(format!("'{s}' is not a memory size"));
    }
    Ok(bytes as u64)
}

/// A byte count for messages: `6.4 GiB (6912000000 bytes)`; plain bytes below 1 KiB.
pub fn human_bytes(b: u64) -> String {
    const UNITS: [(&str, u64); 4] = [("TiB", 1 << 40), ("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)];
    if b == u64::MAX {
        return "unlimited".into();
    }
    for (name, size) in UNITS {
        if b >= size {
            return format!("{:.1} {name} ({b} bytes)", b as f64 / size as f64);
        }
    }
    format!("{b} bytes")
}

/// A whole file's bytes (`len` of them, from its metadata), charged to the budget of `limits`
/// first (the charge lasts as long as the returned reservation); a file larger than 64 bytes per
/// value or mesh item the limits allow is refused before it is read.
pub(crate) fn read_file_charged(
    path: &std::path::Path,
    len: u64,
    limits: &crate::Limits,
) -> Result<(Vec<u8>, Reservation), crate::InputError> {
    use crate::{InputError, Place};
    let cap = limits
        .max_values
        .max(limits.max_mesh_items)
        .saturating_mul(64)
        .saturating_add(1 << 20);
    if len > cap {
        return Err(InputError::Limit {
            path: path.into(),
            place: Place::File,
            message: format!("the file has {len} bytes"),
            limit: cap,
        });
    }
    let charge = limits.reserve(path, Place::File, len, &format!("reading the file ({len} bytes)"))?;
    let bytes = std::fs::read(path).map_err(|e| InputError::io(path, e))?;
    Ok((bytes, charge))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reservations_charge_and_return() {
        let b = Budget::new(1000);
        let r = b.try_reserve(600).unwrap();
        assert_eq!(b.used(), 600);
        let e = b.try_reserve(500).unwrap_err();
        assert_eq!((e.requested, e.used, e.limit), (500, 600, 1000));
        assert_eq!(b.used(), 600, "a failed charge changes nothing");
        r.grow(400).unwrap();
        assert!(r.grow(1).is_err());
        r.shrink(300);
        assert_eq!((r.bytes(), b.used()), (700, 700));
        drop(r);
        assert_eq!(b.used(), 0);
        assert_eq!(b.peak(), 1000);
        let kept = b.try_reserve(10).unwrap();
        kept.keep();
        assert_eq!(b.used(), 10);
        let a = b.try_reserve(5).unwrap();
        let c = b.reservation();
        c.absorb(a);
        assert_eq!(c.bytes(), 5);
        drop(c);
        assert_eq!(b.used(), 10);
    }

    #[test]
    fn clones_share_one_counter() {
        let b = Budget::new(100);
        let c = b.clone();
        let _r = c.try_reserve(80).unwrap();
        assert!(b.try_reserve(30).is_err());
        assert!(b.same_as(&c));
        assert_eq!(b, Budget::new(100));
        assert!(!b.same_as(&Budget::new(100)));
    }

    #[test]
    fn system_figures_parse() {
        assert_eq!(
            meminfo_total("MemTotal:       24683580 kB\nMemFree: 1 kB\n"),
            Some(24683580 * 1024)
        );
        let limits = "Limit                     Soft Limit           Hard Limit           Units     \n\
                      Max data size             unlimited            unlimited            bytes     \n\
                      Max address space         2048000000           unlimited            bytes     \n";
        assert_eq!(rlimits(limits), vec![2048000000]);
        assert!(system_budget_bytes() > 0);
    }

    #[test]
    fn sizes_parse_and_print() {
        assert_eq!(parse_memory_size("8G"), Ok(8 << 30));
        assert_eq!(parse_memory_size("512 MiB"), Ok(512 << 20));
        assert_eq!(parse_memory_size("1.5g"), Ok(3 << 29));
        assert_eq!(parse_memory_size("2e9"), Ok(2_000_000_000));
        assert_eq!(parse_memory_size("1000"), Ok(1000));
        assert!(parse_memory_size("lots").is_err());
        assert!(parse_memory_size("3 parsecs").is_err());
        assert_eq!(human_bytes(512), "512 bytes");
        assert_eq!(human_bytes(3 << 29), "1.5 GiB (1610612736 bytes)");
    }
}
