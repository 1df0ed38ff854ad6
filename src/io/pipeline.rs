//! Parallel parsing with order preserved and memory bounded: one thread splits the input into
//! raw frames, worker threads parse them, the consumer receives them in input order. At most
//! `in_flight` frames exist at any time (queued, being parsed, or parsed and waiting), so
//! memory stays bounded by a few frames whatever the file size.
//!
//! Plain threads rather than a rayon pool: the consumer is a lazy iterator that may stop at any
//! time, and each job (a whole frame) is coarse, so a shared queue is all the scheduling needed.

use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Mutex};

use super::error::ReadError;

type Tagged<T> = (u64, Result<T, ReadError>);

/// The consumer's end: an iterator over results in input order. Stops after the first error.
pub(crate) struct Ordered<T> {
    results: Option<Receiver<Tagged<T>>>,
    permits: Option<Receiver<()>>,
    pending: BTreeMap<u64, Result<T, ReadError>>,
    next: u64,
}

fn thread_error(e: std::io::Error) -> ReadError {
    ReadError::Io {
        file: PathBuf::from("<reader threads>"),
        line: 0,
        source: e,
    }
}

/// Starts `threads` workers applying `work` to every item of `producer` (run on its own
/// thread).
pub(crate) fn ordered<R, T, P, F>(
    producer: P,
    threads: usize,
    work: F,
) -> Result<Ordered<T>, ReadError>
where
    R: Send + 'static,
    T: Send + 'static,
    P: Iterator<Item = Result<R, ReadError>> + Send + 'static,
    F: Fn(R) -> Result<T, ReadError> + Send + Sync + 'static,
{
    let threads = threads.max(1);
    let in_flight = 2 * threads + 2;
    let (permit_tx, permit_rx) = sync_channel::<()>(in_flight);
    let (job_tx, job_rx) = sync_channel::<(u64, R)>(in_flight);
    let (res_tx, res_rx) = std::sync::mpsc::channel::<Tagged<T>>();
    let job_rx = Arc::new(Mutex::new(job_rx));
    let work = Arc::new(work);
    for k in 0..threads {
        let job_rx = Arc::clone(&job_rx);
        let res_tx = res_tx.clone();
        let work = Arc::clone(&work);
        std::thread::Builder::new()
            .name(format!("hopper-fit-parse-{k}"))
            .spawn(move || worker(&job_rx, &res_tx, &*work))
            .map_err(thread_error)?;
    }
    std::thread::Builder::new()
        .name("hopper-fit-split".into())
        .spawn(move || split(producer, &permit_tx, &job_tx, &res_tx))
        .map_err(thread_error)?;
    Ok(Ordered {
        results: Some(res_rx),
        permits: Some(permit_rx),
        pending: BTreeMap::new(),
        next: 0,
    })
}

fn worker<R, T, F>(
    jobs: &Mutex<Receiver<(u64, R)>>,
    results: &std::sync::mpsc::Sender<Tagged<T>>,
    work: &F,
) where
    F: Fn(R) -> Result<T, ReadError>,
{
    loop {
        let job = match jobs.lock() {
            Ok(rx) => rx.recv(),
            Err(_) => return,
        };
        let Ok((seq, raw)) = job else { return };
        let result = catch_unwind(AssertUnwindSafe(|| work(raw))).unwrap_or_else(|_| {
            Err(ReadError::format(
                std::path::Path::new("<reader threads>"),
                0,
                "internal error: a parser thread panicked (please report this input)",
            ))
        });
        if results.send((seq, result)).is_err() {
            return;
        }
    }
}

fn split<R, T, P>(
    producer: P,
    permits: &SyncSender<()>,
    jobs: &SyncSender<(u64, R)>,
    results: &std::sync::mpsc::Sender<Tagged<T>>,
) where
    P: Iterator<Item = Result<R, ReadError>>,
{
    for (seq, item) in (0u64..).zip(producer) {
        if permits.send(()).is_err() {
            return;
        }
        match item {
            Ok(raw) => {
                if jobs.send((seq, raw)).is_err() {
                    return;
                }
            }
            Err(e) => {
                let _ = results.send((seq, Err(e)));
                return;
            }
        }
    }
}

impl<T> Iterator for Ordered<T> {
    type Item = Result<T, ReadError>;

    fn next(&mut self) -> Option<Self::Item> {
        let results = self.results.as_ref()?;
        loop {
            if let Some(r) = self.pending.remove(&self.next) {
                self.next += 1;
                if let Some(p) = &self.permits {
                    let _ = p.recv();
                }
                if r.is_err() {
                    // Dropping the receivers stops the splitter and the workers.
                    self.results = None;
                    self.permits = None;
                    self.pending.clear();
                }
                return Some(r);
            }
            match results.recv() {
                Ok((seq, r)) => {
                    self.pending.insert(seq, r);
                }
                Err(_) => {
                    self.results = None;
                    self.permits = None;
                    return None;
                }
            }
        }
    }
}

/// The state of a frame reader: not started (frames are split and parsed in the calling
/// thread until the first `next` with more than one thread starts the pipeline), parallel, or
/// ended. Shared by the `dump custom` and `dump local` readers, which differ only in `parse`.
pub(crate) enum FrameState<T> {
    /// Not started, or reading in the calling thread.
    Ready(super::source::Splitter),
    /// Parsing in worker threads.
    Parallel(Ordered<T>),
    /// Ended (after the last frame or the first error).
    Done,
}

impl<T: Send + 'static> FrameState<T> {
    /// The next parsed frame; the stream ends after the first error.
    pub(crate) fn next_frame<F>(&mut self, threads: usize, parse: F) -> Option<Result<T, ReadError>>
    where
        F: Fn(super::source::RawFrame) -> Result<T, ReadError> + Send + Sync + 'static,
    {
        let item = match std::mem::replace(self, FrameState::Done) {
            FrameState::Done => return None,
            FrameState::Ready(splitter) if threads > 1 => match ordered(splitter, threads, parse) {
                Ok(mut o) => {
                    let item = o.next();
                    *self = FrameState::Parallel(o);
                    item
                }
                Err(e) => Some(Err(e)),
            },
            FrameState::Ready(mut splitter) => {
                let item = splitter.next().map(|r| r.and_then(parse));
                *self = FrameState::Ready(splitter);
                item
            }
            FrameState::Parallel(mut o) => {
                let item = o.next();
                *self = FrameState::Parallel(o);
                item
            }
        };
        if !matches!(item, Some(Ok(_))) {
            *self = FrameState::Done;
        }
        item
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_order_and_stops_at_error() {
        let items: Vec<Result<u64, ReadError>> = (0..50)
            .map(|i| {
                if i == 40 {
                    Err(ReadError::format(std::path::Path::new("x"), 7, "bad"))
                } else {
                    Ok(i)
                }
            })
            .collect();
        let out: Vec<_> = ordered(items.into_iter(), 3, |i: u64| {
            std::thread::sleep(std::time::Duration::from_micros((i * 37) % 200));
            Ok(i * 2)
        })
        .unwrap()
        .collect();
        assert_eq!(out.len(), 41);
        for (i, r) in out.iter().take(40).enumerate() {
            assert_eq!(*r.as_ref().unwrap(), 2 * i as u64);
        }
        assert!(out[40].is_err());
    }
}
