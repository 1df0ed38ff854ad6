//! Byte-level input: opening a file with transparent decompression, and a line source that hands out
//! header lines one by one and blocks of data lines in one piece, tracking line numbers,
//! without a heap allocation per data line.

use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;
use std::sync::Arc;

use flate2::read::MultiGzDecoder;

use super::error::{ReadError, excerpt};

/// A boxed byte stream that can move to a reader thread.
pub(crate) type Stream = Box<dyn Read + Send>;

/// Magic bytes of a gzip member.
const GZIP_MAGIC: [u8; 2] = [0x1f, 0x8b];
/// Magic bytes of a zstd frame (what LAMMPS's `dump custom/zstd` and `local/zstd` write).
const ZSTD_MAGIC: [u8; 4] = [0x28, 0xb5, 0x2f, 0xfd];
/// Magic bytes of an xz stream (first 4 of its 6).
const XZ_MAGIC: [u8; 4] = [0xfd, 0x37, 0x7a, 0x58];
/// Magic bytes of a bzip2 stream (`BZh`).
const BZIP2_MAGIC: [u8; 3] = *b"BZh";

/// Opens `path` for reading; gzip and zstd streams (what LAMMPS writes) and xz and bzip2
/// streams (what runs are often archived in) are recognised by their magic bytes, whatever
/// the file is called, and decompressed on the fly (concatenated members, frames and streams
/// included).
pub(crate) fn open_stream(path: &Path) -> Result<Stream, ReadError> {
    let open_err = |reason| ReadError::Open {
        file: path.to_path_buf(),
        reason,
    };
    let mut file = File::open(path).map_err(open_err)?;
    let mut magic = [0u8; 4];
    let mut got = 0;
    while got < magic.len() {
        match file.read(&mut magic[got..]) {
            Ok(0) => break,
            Ok(k) => got += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(open_err(e)),
        }
    }
    file.seek(SeekFrom::Start(0)).map_err(open_err)?;
    if got >= 2 && magic[..2] == GZIP_MAGIC {
        Ok(Box::new(MultiGzDecoder::new(file)))
    } else if got == 4 && magic == ZSTD_MAGIC {
        Ok(Box::new(
            zstd::stream::read::Decoder::new(file).map_err(open_err)?,
        ))
    } else if got == 4 && magic == XZ_MAGIC {
        Ok(Box::new(liblzma::read::XzDecoder::new_multi_decoder(file)))
    } else if got >= 3 && magic[..3] == BZIP2_MAGIC {
        Ok(Box::new(bzip2::read::MultiBzDecoder::new(file)))
    } else {
        Ok(Box::new(file))
    }
}

/// Largest header line accepted; a longer one means the file is not what it claims to be.
const MAX_HEADER_LINE: usize = 1 << 20;
/// Initial buffer size and smallest read; the buffer grows to hold the largest frame.
const INITIAL_BUFFER: usize = 1 << 20;

/// A run of consecutive data lines taken in one piece.
#[derive(Debug, Default)]
pub(crate) struct Block {
    /// The bytes of the lines, newlines included, from `start` on.
    pub bytes: Vec<u8>,
    /// Where the lines begin in `bytes` (a block handed over with its read buffer keeps the
    /// header bytes before it).
    pub start: usize,
    /// Number of lines in `bytes` (the last one may lack its newline, see `unterminated`).
    pub lines: u64,
    /// Line number of the first line (1-based).
    pub first_line: u64,
    /// The block stopped early at a line starting with `ITEM:` (that line is not included).
    pub stopped_at_item: bool,
    /// The last line has no newline: the input ended inside it.
    pub unterminated: bool,
}

/// Start of the first line of `lines` (after its first byte) that begins with `ITEM:`.
/// Searches for the colon, which numeric data lines never hold, so the scan is one fast
/// `memchr` pass over the data.
fn find_item_line(lines: &[u8]) -> Option<usize> {
    memchr::memchr_iter(b':', lines).find_map(|q| {
        let start = q.checked_sub(4)?;
        (start > 0 && lines[start - 1] == b'\n' && &lines[start..q] == b"ITEM").then_some(start)
    })
}

impl Block {
    /// The bytes of the lines.
    pub(crate) fn data(&self) -> &[u8] {
        &self.bytes[self.start..]
    }
}

/// Line source over a byte stream.
pub(crate) struct ByteLines {
    src: Stream,
    /// The file the stream comes from, for error messages.
    pub file: Arc<Path>,
    /// Read but not yet handed out from `pos` to its end; its spare capacity is where reads
    /// land (no zero-filling).
    buf: Vec<u8>,
    /// Smallest read.
    chunk: usize,
    /// A read error met after some bytes had arrived, reported at the next read.
    pending: Option<std::io::Error>,
    pos: usize,
    eof: bool,
    /// 1-based number of the next line to be handed out.
    line: u64,
    /// Set when `next_line` handed out a last line that had no newline (the input was cut).
    pub unterminated_line: Option<u64>,
    /// Bytes per line of the last block taken (0 before the first), to size the reads of the
    /// next one.
    line_bytes: usize,
}

impl ByteLines {
    pub(crate) fn new(src: Stream, file: Arc<Path>) -> Self {
        ByteLines {
            src,
            file,
            buf: Vec::with_capacity(INITIAL_BUFFER),
            chunk: INITIAL_BUFFER,
            pending: None,
            pos: 0,
            eof: false,
            line: 1,
            unterminated_line: None,
            line_bytes: 0,
        }
    }

    /// Opens a file (plain, or compressed as [`open_stream`] recognises).
    pub(crate) fn open(path: &Path) -> Result<Self, ReadError> {
        Ok(Self::new(open_stream(path)?, Arc::from(path)))
    }

    /// 1-based number of the next line.
    pub(crate) fn line(&self) -> u64 {
        self.line
    }

    /// Reads more input after what is buffered (up to the buffer's capacity, which doubles
    /// when less than a quarter of it is free); sets `eof` when the stream is exhausted.
    fn fill(&mut self) -> Result<(), ReadError> {
        self.fill_at_least(0)
    }

    /// [`Self::fill`], but reading `hint` bytes when `hint > 0`: the rest of a block at its
    /// expected size, so that the read ends just past the block, which is then handed over
    /// with its buffer, and only a few bytes of the next frame are moved.
    fn fill_at_least(&mut self, hint: usize) -> Result<(), ReadError> {
        if self.pos > 0 {
            self.buf.drain(..self.pos);
            self.pos = 0;
        }
        // Large reads: at least `chunk`, and as much as is buffered already, so that a frame
        // larger than the buffer is gathered in a few doublings.
        let free = self.buf.capacity() - self.buf.len();
        let want = if hint > 0 {
            hint
        } else if free < self.chunk {
            self.chunk.max(self.buf.len())
        } else {
            free
        };
        let io_error = |reason| ReadError::Io {
            file: self.file.to_path_buf(),
            line: self.line,
            reason,
        };
        if let Some(e) = self.pending.take() {
            return Err(io_error(e));
        }
        self.buf.reserve(want);
        let before = self.buf.len();
        match (&mut self.src).take(want as u64).read_to_end(&mut self.buf) {
            // `read_to_end` on `take` stops early only at the end of the stream.
            Ok(got) if got < want => self.eof = true,
            Ok(_) => {}
            // What was read before the error (a cut gzip stream, say) is handed out first.
            Err(e) if self.buf.len() > before => self.pending = Some(e),
            Err(e) => return Err(io_error(e)),
        }
        Ok(())
    }

    /// The next line as text without its line ending, with its line number; `None` at the end
    /// of the input.
    pub(crate) fn next_line(&mut self) -> Result<Option<(u64, String)>, ReadError> {
        let mut scanned = 0;
        loop {
            let avail = &self.buf[self.pos + scanned..self.buf.len()];
            if let Some(k) = memchr::memchr(b'\n', avail) {
                let end = self.pos + scanned + k;
                let text = String::from_utf8_lossy(&self.buf[self.pos..end])
                    .trim_end_matches('\r')
                    .to_string();
                self.pos = end + 1;
                let n = self.line;
                self.line += 1;
                return Ok(Some((n, text)));
            }
            scanned = self.buf.len() - self.pos;
            if scanned > MAX_HEADER_LINE {
                return Err(ReadError::format(
                    &self.file,
                    self.line,
                    format!(
                        "expected a header line, found more than {MAX_HEADER_LINE} bytes without a newline (`{}`)",
                        excerpt(&self.buf[self.pos..self.pos + 40])
                    ),
                ));
            }
            if self.eof {
                if self.pos == self.buf.len() {
                    return Ok(None);
                }
                let text = String::from_utf8_lossy(&self.buf[self.pos..self.buf.len()])
                    .trim_end_matches('\r')
                    .to_string();
                self.pos = self.buf.len();
                let n = self.line;
                self.line += 1;
                self.unterminated_line = Some(n);
                return Ok(Some((n, text)));
            }
            self.fill()?;
        }
    }

    /// Bytes to read for `lines` more lines of a block: their size at the last block's bytes
    /// per line plus room for the next header, or 0 (the default read) before the first
    /// block.
    fn block_read_hint(&self, lines: u64) -> usize {
        const NEXT_HEADER: usize = 4096;
        if self.line_bytes == 0 {
            return 0;
        }
        (lines as usize)
            .saturating_mul(self.line_bytes)
            .saturating_add(NEXT_HEADER)
    }

    /// Takes up to `n` data lines in one block. Stops early at the end of the input or at a
    /// line that starts with `ITEM:` (a new section: the count in the header was too large),
    /// which is left for the next call.
    ///
    /// Works on whole buffers rather than line by line: one search for `\nITEM:` and one
    /// newline count per buffer, so the cost per data line is a few bytes' worth of vector
    /// work; only a block with more lines than asked for is walked line by line.
    pub(crate) fn take_lines(&mut self, n: u64) -> Result<Block, ReadError> {
        let first_line = self.line;
        let mut count = 0u64;
        let mut rel = 0usize; // bytes taken, relative to self.pos, always at a line start
        let mut stopped_at_item = false;
        let mut unterminated = false;
        while count < n {
            let start = self.pos + rel;
            if self.buf.len() - start < 5 && !self.eof {
                self.fill_at_least(self.block_read_hint(n - count))?;
                continue;
            }
            let avail = &self.buf[start..self.buf.len()];
            if avail.starts_with(b"ITEM:") {
                stopped_at_item = true;
                break;
            }
            let Some(last_nl) = memchr::memrchr(b'\n', avail) else {
                if self.eof {
                    if !avail.is_empty() {
                        rel += avail.len();
                        count += 1;
                        unterminated = true;
                    }
                    break;
                }
                self.fill()?;
                continue;
            };
            // Complete lines up to the first `ITEM:` line start, else to the last newline.
            let (end, at_item) = match find_item_line(&avail[..=last_nl]) {
                Some(q) => (q, true),
                None => (last_nl + 1, false),
            };
            let lines = &avail[..end];
            let here = memchr::memchr_iter(b'\n', lines).count() as u64;
            if count + here > n {
                // More lines than asked for: end after the n-th.
                let k = memchr::memchr_iter(b'\n', lines)
                    .nth((n - count - 1) as usize)
                    .map_or(end, |k| k + 1);
                rel += k;
                count = n;
                break;
            }
            rel += end;
            count += here;
            if at_item && count < n {
                stopped_at_item = true;
                break;
            }
            if !self.eof && count < n {
                self.fill_at_least(self.block_read_hint(n - count))?;
            }
        }
        let end = self.pos + rel;
        // Hand the buffer itself over when the block is most of it, keeping only the (smaller)
        // rest: one copy fewer of every data byte.
        let (bytes, start) = if self.buf.len() - end < rel {
            let mut rest = Vec::with_capacity(self.buf.capacity());
            rest.extend_from_slice(&self.buf[end..]);
            let mut taken = std::mem::replace(&mut self.buf, rest);
            taken.truncate(end);
            (taken, std::mem::take(&mut self.pos))
        } else {
            let bytes = self.buf[self.pos..end].to_vec();
            self.pos = end;
            (bytes, 0)
        };
        self.line += count;
        if count > 0 {
            self.line_bytes = rel.div_ceil(count as usize);
        }
        Ok(Block {
            bytes,
            start,
            lines: count,
            first_line,
            stopped_at_item,
            unterminated,
        })
    }
}

/// The first line of `path` (plain or gzip) that is not blank, if there is one.
pub(crate) fn first_nonblank_line(path: &Path) -> Result<Option<String>, ReadError> {
    let mut lines = ByteLines::open(path)?;
    while let Some((_, text)) = lines.next_line()? {
        if !text.trim().is_empty() {
            return Ok(Some(text));
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_pcg::Pcg64;

    fn lines(text: &'static [u8]) -> ByteLines {
        ByteLines::new(Box::new(text), Arc::from(Path::new("t.txt")))
    }

    /// The reason a file cannot be opened was printed twice under anyhow's `{:#}`: once in
    /// the message and once more as the error's source.
    #[test]
    fn a_file_that_cannot_be_opened_names_its_reason_once() {
        let dir = tempfile::tempdir().unwrap();
        let plain = dir.path().join("plain");
        std::fs::write(&plain, "x").unwrap();
        let Err(e) = open_stream(&plain.join("run.dump")) else {
            panic!("a path below a plain file opened");
        };
        let ReadError::Open { reason, .. } = &e else {
            panic!("not an open error: {e}");
        };
        let reason = reason.to_string();
        let printed = format!("{:#}", anyhow::Error::new(e));
        assert!(printed.contains("run.dump: cannot open"), "{printed}");
        assert_eq!(printed.matches(&reason).count(), 1, "{printed}");
    }

    #[test]
    fn header_lines_strip_crlf_and_count() {
        let mut l = lines(b"a\r\nb\nc");
        assert_eq!(l.next_line().unwrap(), Some((1, "a".into())));
        assert_eq!(l.next_line().unwrap(), Some((2, "b".into())));
        assert_eq!(l.next_line().unwrap(), Some((3, "c".into())));
        assert_eq!(l.next_line().unwrap(), None);
    }

    #[test]
    fn block_stops_at_item_and_eof() {
        let mut l = lines(b"1 2\n3 4\nITEM: X\n5 6\n7");
        let b = l.take_lines(5).unwrap();
        assert_eq!((b.lines, b.stopped_at_item, b.first_line), (2, true, 1));
        assert_eq!(b.bytes, b"1 2\n3 4\n");
        assert_eq!(l.next_line().unwrap(), Some((3, "ITEM: X".into())));
        let b = l.take_lines(5).unwrap();
        assert_eq!((b.lines, b.unterminated), (2, true));
        assert_eq!(b.first_line, 4);
    }

    /// Hands out at most `step` bytes per read, to cut lines at every possible place.
    struct Trickle(Vec<u8>, usize, usize);

    impl Read for Trickle {
        fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
            let k = self.2.min(out.len()).min(self.0.len() - self.1);
            out[..k].copy_from_slice(&self.0[self.1..self.1 + k]);
            self.1 += k;
            Ok(k)
        }
    }

    #[test]
    fn blocks_agree_with_a_line_by_line_reference_whatever_the_reads() {
        let pieces: [&[u8]; 6] = [
            b"1 2\n",
            b"-3.5e-2 x:y\n",
            b"ITEM: A\n",
            b"\n",
            b"ITEMS\n",
            b"7",
        ];
        let mut rng = Pcg64::seed_from_u64(1);
        let mut next = |m: u64| rng.random_range(0..m);
        for _ in 0..300 {
            let text: Vec<u8> = (0..next(12))
                .flat_map(|_| pieces[next(6) as usize].iter().copied())
                .collect();
            let step = 1 + next(9) as usize;
            let mut src = ByteLines::new(
                Box::new(Trickle(text.clone(), 0, step)),
                Arc::from(Path::new("t")),
            );
            src.chunk = 1 + next(9) as usize;
            // Two blocks in a row: the second starts inside a buffer that was handed over or
            // copied from.
            let (mut offset, mut first_line) = (0, 1);
            for _ in 0..2 {
                let n = next(8);
                // Reference: whole lines, up to n, stopping before a line starting with `ITEM:`.
                let rest = &text[offset..];
                let lines: Vec<&[u8]> = rest.split_inclusive(|&b| b == b'\n').collect();
                let (mut want, mut bytes, mut stopped) = (0, 0, false);
                for l in &lines {
                    if want == n {
                        break;
                    }
                    if l.starts_with(b"ITEM:") {
                        stopped = true;
                        break;
                    }
                    want += 1;
                    bytes += l.len();
                }
                let b = src.take_lines(n).unwrap();
                assert_eq!(
                    (b.lines, b.stopped_at_item),
                    (want, stopped),
                    "{text:?} n={n}"
                );
                assert_eq!(b.data(), &rest[..bytes], "{text:?} n={n}");
                assert_eq!(b.unterminated, want > 0 && !rest[..bytes].ends_with(b"\n"));
                assert_eq!(b.first_line, first_line);
                offset += bytes;
                first_line += want;
            }
        }
    }

    #[test]
    fn exact_block_leaves_rest() {
        let mut l = lines(b"1\n2\n3\n");
        let b = l.take_lines(2).unwrap();
        assert_eq!((b.lines, b.unterminated), (2, false));
        assert_eq!(l.next_line().unwrap(), Some((3, "3".into())));
    }
}
