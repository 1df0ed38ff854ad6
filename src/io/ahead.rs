//! A series of files read several at a time. LAMMPS writes `dump.*.gz` as one compressed file
//! per snapshot; read one after the other, the decompression of each is a single thread's
//! work and bounds the read. Here `threads` workers each take the next file in the series,
//! read it through its own one-thread reader and hand its frames over through a small
//! channel of that file's; the frames come out in file order, at most a few per file being
//! read in memory.

use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use super::error::ReadError;
use super::join::{FileFrames, FramePart, JoinedFrames, OpenFile};

/// Frames a worker may read ahead in one file before the consumer takes them.
const AHEAD_PER_FILE: usize = 2;

/// A file waiting for a worker: its place in the series, path and channel.
type Job<T> = (PathBuf, SyncSender<Result<T, ReadError>>);

/// The frames of a series of files in file order, the files read `threads` at a time.
pub(crate) struct FilesAhead<T> {
    /// One channel per file, in file order; the front one is being delivered.
    channels: VecDeque<Receiver<Result<T, ReadError>>>,
    workers: Vec<JoinHandle<()>>,
    done: bool,
}

impl<T: Send + 'static> FilesAhead<T> {
    pub(crate) fn new(files: Vec<PathBuf>, threads: usize, open: OpenFile<T>) -> Self {
        let mut channels = VecDeque::with_capacity(files.len());
        let mut jobs = VecDeque::with_capacity(files.len());
        for file in files {
            let (send, receive) = sync_channel(AHEAD_PER_FILE);
            channels.push_back(receive);
            jobs.push_back((file, send));
        }
        let jobs: Arc<Mutex<VecDeque<Job<T>>>> = Arc::new(Mutex::new(jobs));
        let open: Arc<OpenFile<T>> = Arc::new(open);
        let workers = (0..threads.max(1))
            .map(|_| {
                let (jobs, open) = (Arc::clone(&jobs), Arc::clone(&open));
                std::thread::spawn(move || work(&jobs, open.as_ref()))
            })
            .collect();
        FilesAhead {
            channels,
            workers,
            done: false,
        }
    }
}

/// A worker: takes files in series order (so the file the consumer waits for is always
/// taken before any later one, and is never starved) and sends each one's frames; stops
/// when no file is left or the consumer has gone.
fn work<T>(jobs: &Mutex<VecDeque<Job<T>>>, open: &OpenFile<T>) {
    loop {
        let Some((file, send)) = jobs.lock().ok().and_then(|mut j| j.pop_front()) else {
            return;
        };
        let frames: FileFrames<T> = match open(&file) {
            Ok(frames) => frames,
            Err(e) => {
                let _ = send.send(Err(e));
                continue;
            }
        };
        for frame in frames {
            let failed = frame.is_err();
            if send.send(frame).is_err() || failed {
                break;
            }
        }
    }
}

impl<T> Iterator for FilesAhead<T> {
    type Item = Result<T, ReadError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        while let Some(current) = self.channels.front() {
            match current.recv() {
                Ok(item) => {
                    self.done = item.is_err();
                    return Some(item);
                }
                // The file's worker has sent all of it.
                Err(_) => {
                    self.channels.pop_front();
                }
            }
        }
        self.done = true;
        None
    }
}

impl<T> Drop for FilesAhead<T> {
    fn drop(&mut self) {
        // Closing the channels ends the workers' sends; then they find no file or fail fast.
        self.channels.clear();
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
    }
}

/// How a dump reader reads its files, chosen at its first frame.
pub(crate) enum ManyFiles<T> {
    /// One after the other through the reader's own pipeline (one file, or one thread).
    InTurn,
    /// The parts of snapshots written one file per processor, joined by timestep.
    Joined(JoinedFrames<T>),
    /// A series of files, several read at a time.
    Ahead(FilesAhead<T>),
}

impl<T: FramePart + 'static> ManyFiles<T> {
    /// The way to read `files` on `threads` threads; `parts` holds them with their first
    /// timesteps when they are the parts of snapshots written per processor, and `open` makes
    /// the one-file reader the other ways need.
    pub(crate) fn choose(
        parts: Option<Vec<(u64, PathBuf)>>,
        files: &[PathBuf],
        threads: usize,
        open: impl FnOnce() -> OpenFile<T>,
    ) -> Self {
        match parts {
            Some(parts) => ManyFiles::Joined(JoinedFrames::new(parts, threads, open())),
            None if files.len() > 1 && threads > 1 => {
                ManyFiles::Ahead(FilesAhead::new(files.to_vec(), threads, open()))
            }
            None => ManyFiles::InTurn,
        }
    }

    /// The next frame; `None` when the reader's own pipeline reads ([`ManyFiles::InTurn`]).
    pub(crate) fn next_frame(&mut self) -> Option<Option<Result<T, ReadError>>> {
        match self {
            ManyFiles::InTurn => None,
            ManyFiles::Joined(joined) => Some(joined.next()),
            ManyFiles::Ahead(ahead) => Some(ahead.next()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn series(
        names: &[&str],
        threads: usize,
        frames: fn(&str) -> Vec<Result<u64, ReadError>>,
    ) -> Vec<Result<u64, ReadError>> {
        let open: OpenFile<u64> = Box::new(move |p: &Path| {
            Ok(Box::new(frames(p.to_str().unwrap()).into_iter()) as FileFrames<u64>)
        });
        FilesAhead::new(names.iter().map(PathBuf::from).collect(), threads, open).collect()
    }

    #[test]
    fn frames_come_in_file_order_whatever_the_workers_finish_first() {
        let frames = |name: &str| -> Vec<Result<u64, ReadError>> {
            let k: u64 = name.parse().unwrap();
            // Files of different lengths, so workers finish out of order.
            (0..(k % 4) + 1).map(|j| Ok(k * 10 + j)).collect()
        };
        let names: Vec<String> = (0..40).map(|k| k.to_string()).collect();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let want: Vec<u64> = (0..40u64)
            .flat_map(|k| (0..(k % 4) + 1).map(move |j| k * 10 + j))
            .collect();
        for threads in [1, 2, 5] {
            let got: Vec<u64> = series(&names, threads, frames)
                .into_iter()
                .map(Result::unwrap)
                .collect();
            assert_eq!(got, want, "{threads} threads");
        }
    }

    #[test]
    fn an_error_ends_the_series_after_the_frames_before_it() {
        let frames = |name: &str| -> Vec<Result<u64, ReadError>> {
            match name {
                "b" => vec![Ok(2), Err(ReadError::truncated(Path::new("b"), 9, "cut"))],
                "a" => vec![Ok(1)],
                _ => vec![Ok(3)],
            }
        };
        let got = series(&["a", "b", "c"], 2, frames);
        assert_eq!(got.len(), 3);
        assert_eq!(*got[1].as_ref().unwrap(), 2);
        assert!(got[2].as_ref().unwrap_err().is_truncation());
    }

    #[test]
    fn dropping_the_reader_part_way_stops_the_workers() {
        let frames = |_: &str| -> Vec<Result<u64, ReadError>> { (0..100).map(Ok).collect() };
        let mut reader = {
            let open: OpenFile<u64> = Box::new(move |p: &Path| {
                Ok(Box::new(frames(p.to_str().unwrap()).into_iter()) as FileFrames<u64>)
            });
            FilesAhead::new(
                (0..8).map(|k| PathBuf::from(k.to_string())).collect(),
                3,
                open,
            )
        };
        assert_eq!(reader.next().unwrap().unwrap(), 0);
        drop(reader); // joins the workers: the test would hang if they did not stop
    }
}
