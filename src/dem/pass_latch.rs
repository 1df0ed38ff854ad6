//! The end of a parallel pass over the grains: the worker that finishes the pass's last item
//! waits, spinning for a few microseconds, until the other items are done too, rather than
//! going back to rayon while the others still work.
//!
//! A step is three short passes (the first half kick and drift, the pair forces, the pass
//! after them), 15 to 120 µs each on the settled bed. rayon parks a worker that has found no
//! work for a few tens of yields, about 10 µs here, and waking a parked worker took longer than
//! a pass's share: with two threads on the 2-core machine the second worker, idle at the end
//! of the pair pass while the first finished the larger block, was parked in about a third of
//! the steps, and the first then ran the second half of the pass after the pair forces as
//! well as its own (`bench dem` with a probe timing each chunk). Spinning at the end keeps it
//! awake for the next pass;
//! the wait is bounded, so a worker whose partner was descheduled gives up after
//! [`MAX_WAIT`].

use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Longest wait at the end of a pass: several times the imbalance of a step's passes, short
/// against a step.
pub const MAX_WAIT: Duration = Duration::from_micros(50);

/// Counts the finished items of one pass (chunks or blocks, `0..total`).
#[derive(Debug)]
pub struct PassLatch {
    done: AtomicUsize,
    total: usize,
    max_wait: Duration,
}

impl PassLatch {
    /// A latch for a pass of `total` items, run on the current rayon pool. A pool with more
    /// threads than the machine has cores does not wait: there a spinning worker holds a core
    /// that the one it waits for may need (four threads on two cores: 2.38e7 particle-steps/s
    /// with the wait, 2.44e7 without), and a parked worker is rarely the only one left.
    pub fn new(total: usize) -> Self {
        let oversubscribed = rayon::current_num_threads() > cores();
        Self::with_max_wait(
            total,
            if oversubscribed {
                Duration::ZERO
            } else {
                MAX_WAIT
            },
        )
    }

    /// A latch whose last item waits at most `max_wait`.
    pub fn with_max_wait(total: usize, max_wait: Duration) -> Self {
        Self {
            done: AtomicUsize::new(0),
            total,
            max_wait,
        }
    }

    /// Marks item `index` done. The task of the last item (which runs after the items before
    /// it on its own worker, so it never waits on work queued behind it) then spins until all
    /// are done, for at most the latch's longest wait ([`MAX_WAIT`] unless set).
    pub fn finish(&self, index: usize) {
        let done = self.done.fetch_add(1, Ordering::AcqRel) + 1;
        if index + 1 != self.total || done >= self.total {
            return;
        }
        let start = Instant::now();
        while self.done.load(Ordering::Acquire) < self.total && start.elapsed() < self.max_wait {
            std::hint::spin_loop();
        }
    }

    /// Items finished so far.
    pub fn finished(&self) -> usize {
        self.done.load(Ordering::Acquire)
    }
}

/// Cores of this machine (as the system reports them, once).
fn cores() -> usize {
    static CORES: OnceLock<usize> = OnceLock::new();
    *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, usize::from))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Longer than any test could take without waiting, so that only a wait reaches it.
    const LONG: Duration = Duration::from_secs(20);

    #[test]
    fn the_last_item_waits_for_the_others_but_not_forever() {
        let latch = PassLatch::with_max_wait(3, Duration::from_millis(5));
        latch.finish(0);
        // The last item with one still running: it gives up after the bound.
        let t = Instant::now();
        latch.finish(2);
        assert!(t.elapsed() >= Duration::from_millis(5));
        assert_eq!(latch.finished(), 2);
        latch.finish(1);
        assert_eq!(latch.finished(), 3);
    }

    #[test]
    fn only_the_last_item_waits_and_not_once_all_are_done() {
        let latch = PassLatch::with_max_wait(3, LONG);
        let t = Instant::now();
        // Items other than the last never wait, the last not when the others are done.
        latch.finish(1);
        latch.finish(0);
        latch.finish(2);
        assert!(t.elapsed() < LONG);
        assert_eq!(latch.finished(), 3);
    }

    #[test]
    fn a_pool_with_more_threads_than_cores_does_not_wait() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(cores() + 1)
            .build()
            .expect("a pool");
        let latch = pool.install(|| PassLatch::new(2));
        assert_eq!(latch.max_wait, Duration::ZERO);
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .expect("a pool");
        assert_eq!(one.install(|| PassLatch::new(2)).max_wait, MAX_WAIT);
    }

    #[test]
    fn a_waiting_last_item_is_released_by_the_other_worker() {
        let latch = PassLatch::with_max_wait(2, LONG);
        let t = Instant::now();
        std::thread::scope(|s| {
            s.spawn(|| latch.finish(1));
            std::thread::sleep(Duration::from_millis(1));
            latch.finish(0);
        });
        assert!(t.elapsed() < LONG);
        assert_eq!(latch.finished(), 2);
    }
}
