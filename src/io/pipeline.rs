//! Parallel parsing with order preserved and memory bounded: worker threads take turns at the
//! input, each splitting off the next raw frame and then parsing it itself, and the consumer
//! receives the parsed frames in input order. At most `in_flight` frames exist at any time
//! (being parsed, or parsed and waiting), so memory stays bounded by a few frames whatever the
//! file size.
//!
//! The thread that reads a frame parses it: its bytes are still in that core's cache, and its
//! buffer is freed where the next one is allocated (no page faults for fresh buffers). A
//! separate splitter thread handing frames to parsers cost 10 % more CPU time on two cores
//! (the frames crossed cores, and the third thread was switched in and out).
//!
//! Plain threads rather than a rayon pool: the consumer is a lazy iterator that may stop at any
//! time, and each job (a whole frame) is coarse, so a shared lock on the input is all the
//! scheduling needed.

use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, Sender, SyncSender, channel, sync_channel};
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
        reason: e,
    }
}

fn panicked(what: &str) -> ReadError {
    ReadError::format(
        Path::new("<reader threads>"),
        0,
        format!("internal error: a reader thread panicked {what} (please report this input)"),
    )
}

/// The input the workers share: the producer and the number of the next item.
struct Input<P> {
    producer: P,
    next_seq: u64,
    /// The producer is exhausted, failed or panicked: no more items.
    done: bool,
}

/// Starts `threads` workers, each taking the next item of `producer` in turn and applying
/// `work` to it.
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
    let (res_tx, res_rx) = channel::<Tagged<T>>();
    let input = Arc::new(Mutex::new(Input {
        producer,
        next_seq: 0,
        done: false,
    }));
    let work = Arc::new(work);
    for k in 0..threads {
        let input = Arc::clone(&input);
        let permits = permit_tx.clone();
        let results = res_tx.clone();
        let work = Arc::clone(&work);
        std::thread::Builder::new()
            .name(format!("hopper-fit-read-{k}"))
            .spawn(move || worker(&input, &permits, &results, &*work))
            .map_err(thread_error)?;
    }
    Ok(Ordered {
        results: Some(res_rx),
        permits: Some(permit_rx),
        pending: BTreeMap::new(),
        next: 0,
    })
}

/// Takes the next item and its number, or `None` when there are no more. A producer error or
/// panic is the last item.
fn take<R, P>(input: &Mutex<Input<P>>) -> Option<(u64, Result<R, ReadError>)>
where
    P: Iterator<Item = Result<R, ReadError>>,
{
    let mut input = input.lock().ok()?;
    if input.done {
        return None;
    }
    let item = catch_unwind(AssertUnwindSafe(|| input.producer.next()))
        .unwrap_or_else(|_| Some(Err(panicked("splitting the input"))));
    let Some(item) = item else {
        input.done = true;
        return None;
    };
    input.done = item.is_err();
    let seq = input.next_seq;
    input.next_seq += 1;
    Some((seq, item))
}

fn worker<R, T, P, F>(
    input: &Mutex<Input<P>>,
    permits: &SyncSender<()>,
    results: &Sender<Tagged<T>>,
    work: &F,
) where
    P: Iterator<Item = Result<R, ReadError>>,
    F: Fn(R) -> Result<T, ReadError>,
{
    // The permit is taken before the item, so that a worker never holds the input while it
    // waits for the consumer. At the end a worker may take a permit and find nothing: it is
    // never given back, which only matters once no items are left.
    while permits.send(()).is_ok() {
        let Some((seq, item)) = take(input) else {
            return;
        };
        let result = item.and_then(|raw| {
            catch_unwind(AssertUnwindSafe(|| work(raw)))
                .unwrap_or_else(|_| Err(panicked("parsing a frame")))
        });
        if results.send((seq, result)).is_err() {
            return;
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
