//! The pool of jobs: each keeps the camera table of the last camera it rendered, so a request
//! for the same camera at another time is one sparse product, and a new camera rebuilds only
//! the camera table ([`sightline_job::Job::set_camera`]).
//!
//! Invariant: a job is used by one request at a time; a request takes the free job whose camera
//! matches, else the free job used least recently. At most `max_waiting` requests wait; the
//! others, and any that waits longer than the timeout, are told the server is busy.
use std::sync::{Condvar, Mutex, MutexGuard};
use std::time::{Duration, Instant};

/// Which camera a job's table is for: eye and look-at bits, width, height.
pub type CameraKey = [u64; 8];

/// A job (`J`: a `sightline_job::Job` in the server) and the camera its table holds.
pub struct Slot<J> {
    /// The job.
    pub job: J,
    /// Its camera.
    pub key: CameraKey,
    used: u64,
}

struct Inner<J> {
    free: Vec<Slot<J>>,
    waiting: usize,
    clock: u64,
}

/// A few jobs shared by the request threads.
pub struct Pool<J> {
    inner: Mutex<Inner<J>>,
    returned: Condvar,
    max_waiting: usize,
    timeout: Duration,
}

/// The pool has no job for this request (too many wait, or the wait was too long).
#[derive(Debug)]
pub struct Busy;

/// A job taken from the pool; it goes back when dropped.
pub struct Lease<'a, J> {
    pool: &'a Pool<J>,
    slot: Option<Slot<J>>,
}

impl<J> Lease<'_, J> {
    /// The slot.
    pub fn slot(&mut self) -> &mut Slot<J> {
        self.slot.as_mut().expect("a lease holds its slot until dropped")
    }
}

impl<J> Drop for Lease<'_, J> {
    fn drop(&mut self) {
        if let Some(mut slot) = self.slot.take() {
            let mut inner = self.pool.lock();
            inner.clock += 1;
            slot.used = inner.clock;
            inner.free.push(slot);
            drop(inner);
            self.pool.returned.notify_all();
        }
    }
}

impl<J> Pool<J> {
    /// A pool of `jobs`, each with its camera `key`.
    pub fn new(jobs: Vec<(J, CameraKey)>, max_waiting: usize, timeout: Duration) -> Pool<J> {
        let free = jobs.into_iter().map(|(job, key)| Slot { job, key, used: 0 }).collect();
        Pool {
            inner: Mutex::new(Inner {
                free,
                waiting: 0,
                clock: 0,
            }),
            returned: Condvar::new(),
            max_waiting,
            timeout,
        }
    }

    fn lock(&self) -> MutexGuard<'_, Inner<J>> {
        // A request thread that panicked left the pool's bookkeeping consistent (slots move
        // whole), so a poisoned lock is still usable.
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// A job, preferably one whose table is for `key`.
    pub fn take(&self, key: &CameraKey) -> Result<Lease<'_, J>, Busy> {
        let deadline = Instant::now() + self.timeout;
        let mut inner = self.lock();
        if inner.free.is_empty() && inner.waiting >= self.max_waiting {
            return Err(Busy);
        }
        inner.waiting += 1;
        loop {
            if !inner.free.is_empty() {
                let i = inner
                    .free
                    .iter()
                    .position(|s| &s.key == key)
                    .or_else(|| (0..inner.free.len()).min_by_key(|&i| inner.free[i].used))
                    .unwrap_or(0);
                let slot = inner.free.swap_remove(i);
                inner.waiting -= 1;
                return Ok(Lease {
                    pool: self,
                    slot: Some(slot),
                });
            }
            let now = Instant::now();
            if now >= deadline {
                inner.waiting -= 1;
                return Err(Busy);
            }
            inner = self
                .returned
                .wait_timeout(inner, deadline - now)
                .map(|(g, _)| g)
                .unwrap_or_else(|e| e.into_inner().0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Arc;

    #[test]
    fn a_matching_job_is_preferred_then_the_least_recent() {
        let pool = Pool::new(vec![(1, [1; 8]), (2, [2; 8])], 4, Duration::from_secs(1));
        assert_eq!(pool.take(&[2; 8]).unwrap().slot().job, 2);
        // Job 2 was used last, so a new camera takes job 1.
        let mut lease = pool.take(&[9; 8]).unwrap();
        assert_eq!(lease.slot().job, 1);
        lease.slot().key = [9; 8];
        drop(lease);
        assert_eq!(pool.take(&[9; 8]).unwrap().slot().job, 1);
    }

    #[test]
    fn at_most_the_jobs_run_and_the_queue_is_bounded() {
        let pool = Arc::new(Pool::new(vec![(0, [0; 8]), (1, [0; 8])], 3, Duration::from_millis(400)));
        let (running, most, busy) = (
            Arc::new(AtomicUsize::new(0)),
            Arc::new(AtomicUsize::new(0)),
            Arc::new(AtomicUsize::new(0)),
        );
        let threads: Vec<_> = (0..12)
            .map(|i| {
                let (pool, running, most, busy) = (pool.clone(), running.clone(), most.clone(), busy.clone());
                std::thread::spawn(move || match pool.take(&[i; 8]) {
                    Ok(_lease) => {
                        let now = running.fetch_add(1, Ordering::SeqCst) + 1;
                        most.fetch_max(now, Ordering::SeqCst);
                        std::thread::sleep(Duration::from_millis(50));
                        running.fetch_sub(1, Ordering::SeqCst);
                    }
                    Err(Busy) => {
                        busy.fetch_add(1, Ordering::SeqCst);
                    }
                })
            })
            .collect();
        for t in threads {
            t.join().unwrap();
        }
        assert!(most.load(Ordering::SeqCst) <= 2);
        // 2 run, at most 3 wait: of 12 at once, some are refused.
        assert!(busy.load(Ordering::SeqCst) >= 1);
    }

    #[test]
    fn a_wait_longer_than_the_timeout_is_busy() {
        let pool = Pool::new(vec![(0, [0; 8])], 4, Duration::from_millis(50));
        let _held = pool.take(&[0; 8]).unwrap();
        let clock = Instant::now();
        assert!(pool.take(&[0; 8]).is_err());
        assert!(clock.elapsed() >= Duration::from_millis(50));
    }
}
