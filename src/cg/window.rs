//! Accumulation in time blocks, so that the averaging window can be chosen after the frames
//! have been read (it is detected from the whole count series) without keeping the frames:
//! one pass, memory one accumulator per block.

use super::CgError;
use super::accumulate::Accumulator;
use super::bins::Binning;
use super::options::{CgOptions, FrameRef};
use super::prepared::PreparedFrame;

/// Accumulators over consecutive blocks of `block_frames` frames, each with its time span.
/// When there would be more than `max_blocks` blocks, neighbouring blocks are merged pairwise
/// and the block length doubles, so memory stays below `max_blocks` accumulators however long
/// the run; the window then snaps to the coarser blocks.
#[derive(Debug, Clone)]
pub struct BlockedAccumulator<B: Binning> {
    template: Accumulator<B>,
    block_frames: usize,
    max_blocks: usize,
    blocks: Vec<Block<B>>,
    /// Accumulators freed by a merge, reused for the next blocks: zeroing one costs less than
    /// the page faults of fresh memory, megabytes for a full-scale map.
    spare: Vec<Accumulator<B>>,
}

#[derive(Debug, Clone)]
struct Block<B: Binning> {
    t_first: f64,
    t_last: f64,
    /// Frames the block spans, accumulated or passed over ([`BlockedAccumulator::pass_over`]).
    frames: usize,
    acc: Accumulator<B>,
}

impl<B: Binning + PartialEq> BlockedAccumulator<B> {
    /// Empty, with blocks of `block_frames` frames (at least 1) cloned from `template`, at
    /// most `max_blocks` (at least 2) blocks.
    pub fn new(template: Accumulator<B>, block_frames: usize, max_blocks: usize) -> Self {
        Self {
            template,
            block_frames: block_frames.max(1),
            max_blocks: max_blocks.max(2),
            blocks: Vec::new(),
            spare: Vec::new(),
        }
    }

    /// The coarse-graining options of the blocks.
    pub fn options(&self) -> &CgOptions {
        self.template.options()
    }

    /// Frames per block now.
    pub fn block_frames(&self) -> usize {
        self.block_frames
    }

    /// Blocks held now.
    pub fn n_blocks(&self) -> usize {
        self.blocks.len()
    }

    fn push_block(&mut self, t: f64) -> Result<(), CgError> {
        if self.blocks.len() == self.max_blocks {
            let old = std::mem::take(&mut self.blocks);
            let mut it = old.into_iter();
            while let Some(mut a) = it.next() {
                if let Some(b) = it.next() {
                    a.acc.merge(&b.acc)?;
                    a.t_last = b.t_last;
                    a.frames += b.frames;
                    self.spare.push(b.acc);
                }
                self.blocks.push(a);
            }
            self.block_frames *= 2;
            // The last block may now have room again.
            if let Some(b) = self.blocks.last() {
                if b.frames < self.block_frames {
                    return Ok(());
                }
            }
        }
        let acc = match self.spare.pop() {
            Some(mut a) => {
                a.clear();
                a
            }
            None => self.template.empty_like(),
        };
        self.blocks.push(Block {
            t_first: t,
            t_last: t,
            frames: 0,
            acc,
        });
        Ok(())
    }

    /// Adds a frame taken at time `t` (frames in time order).
    pub fn add_frame(&mut self, t: f64, frame: FrameRef<'_>) -> Result<(), CgError> {
        self.add_prepared(t, &PreparedFrame::new(frame, self.options())?)
    }

    /// [`add_frame`](Self::add_frame) with the particles already in polar form.
    pub fn add_prepared(&mut self, t: f64, frame: &PreparedFrame<'_>) -> Result<(), CgError> {
        self.current_block(t)?.add_prepared(frame)
    }

    /// Counts a frame taken at time `t` into the blocks without its sums: for a frame outside
    /// every window the blocks will be averaged over, known beforehand. Its block then spans
    /// `t`, so no window that excludes `t` takes that block, and the blocks are cut exactly as
    /// if the frame had been added: the windows' averages are the same to the bit.
    pub fn pass_over(&mut self, t: f64) -> Result<(), CgError> {
        self.current_block(t).map(|_| ())
    }

    /// The block that a frame at time `t` goes into (a new one when the last is full), its
    /// span extended to `t` and its frame counted.
    fn current_block(&mut self, t: f64) -> Result<&mut Accumulator<B>, CgError> {
        let start_new = self
            .blocks
            .last()
            .is_none_or(|b| b.frames >= self.block_frames);
        if start_new {
            self.push_block(t)?;
        }
        let b = self.blocks.last_mut().expect("a block exists");
        b.t_last = t;
        b.frames += 1;
        Ok(&mut b.acc)
    }

    /// An empty accumulator of this layout, for one frame to go into
    /// [`add_accumulated`](Self::add_accumulated).
    pub fn frame_accumulator(&self) -> Accumulator<B> {
        self.template.empty_like()
    }

    /// Adds the sums of one frame taken at time `t`, accumulated apart (e.g. on another
    /// thread) in an accumulator from [`frame_accumulator`](Self::frame_accumulator).
    pub fn add_accumulated(&mut self, t: f64, frame: &Accumulator<B>) -> Result<(), CgError> {
        self.current_block(t)?.merge(frame)
    }

    /// Adds a batch of frames (times `t`, in order) in parallel: each frame is accumulated on
    /// its own by a rayon worker, and the results are merged into the blocks in order.
    pub fn add_batch(&mut self, t: &[f64], frames: &[FrameRef<'_>]) -> Result<(), CgError> {
        use rayon::prelude::*;
        let parts: Vec<Result<Accumulator<B>, CgError>> = frames
            .par_iter()
            .map(|f| {
                let mut a = self.frame_accumulator();
                a.add_frame(f.particles, f.contacts)?;
                Ok(a)
            })
            .collect();
        for (&ti, part) in t.iter().zip(parts) {
            self.add_accumulated(ti, &part?)?;
        }
        Ok(())
    }

    /// Frames accumulated in all blocks.
    pub fn frames(&self) -> u64 {
        self.blocks.iter().map(|b| b.acc.frames()).sum()
    }

    /// The blocks that lie wholly inside the window [t_start, t_end] (s), in time order: their
    /// spread gives the per-bin standard error of a single run (batch means,
    /// [`super::average_blocks`]).
    pub fn window_blocks(&self, t_start: f64, t_end: f64) -> Vec<&Accumulator<B>> {
        let inside = |t: f64| t >= t_start && t <= t_end;
        self.blocks
            .iter()
            .filter(|b| inside(b.t_first) && inside(b.t_last))
            .map(|b| &b.acc)
            .collect()
    }

    /// Merges the blocks that lie wholly inside the window [t_start, t_end] (s); refuses a
    /// window with none.
    pub fn window(&self, t_start: f64, t_end: f64) -> Result<Accumulator<B>, CgError> {
        let mut out = self.template.clone();
        for b in self.window_blocks(t_start, t_end) {
            out.merge(b)?;
        }
        if out.frames() == 0 {
            return Err(CgError::NoFrames);
        }
        Ok(out)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::cg::{Apex, CgOptions, RadialBins, StressSource};
    use crate::frame::ParticleFrame;

    /// Annular bins of 0.1 cm from r = 1 to 3 in a 0.5 rad wedge, streaming stress only.
    pub(crate) fn radial_template() -> Accumulator<RadialBins> {
        Accumulator::new(
            RadialBins::from_exit(1.0, 3.0, 0.1, 0.5, 1.0),
            CgOptions {
                apex: Apex::default(),
                stress: StressSource::None,
                rho_p: 2.5,
            },
        )
    }

    fn frame(k: u64) -> ParticleFrame {
        ParticleFrame {
            timestep: k,
            id: vec![1],
            pos: vec![[0.0, 0.0, 1.5 + 0.01 * k as f64]],
            radius: Some(vec![0.05]),
            mass: Some(vec![1e-3]),
            vel: Some(vec![[0.0, 0.0, -(k as f64)]]),
            ..Default::default()
        }
    }

    #[test]
    fn blocks_coalesce_and_windows_snap_to_them() {
        let acc = radial_template();
        let mut b = BlockedAccumulator::new(acc, 1, 4);
        let frames: Vec<ParticleFrame> = (0..10).map(frame).collect();
        for f in &frames {
            b.add_frame(
                f.timestep as f64,
                FrameRef {
                    particles: f,
                    contacts: None,
                },
            )
            .unwrap();
        }
        assert_eq!(b.frames(), 10);
        let acc2 = radial_template();
        let mut c = BlockedAccumulator::new(acc2, 1, 4);
        let refs: Vec<FrameRef> = frames
            .iter()
            .map(|f| FrameRef {
                particles: f,
                contacts: None,
            })
            .collect();
        let t: Vec<f64> = (0..10).map(f64::from).collect();
        c.add_batch(&t[..7], &refs[..7]).unwrap();
        c.add_batch(&t[7..], &refs[7..]).unwrap();
        assert_eq!(
            (c.frames(), c.n_blocks(), c.block_frames()),
            (10, b.n_blocks(), 4)
        );
        let all = (0.0, 9.0);
        let (fc, fb) = (
            c.window(all.0, all.1).unwrap().finish().unwrap(),
            b.window(all.0, all.1).unwrap().finish().unwrap(),
        );
        assert_eq!(
            (fc.samples[5], fc.v_r[5], fc.sigma_s_rr[5]),
            (fb.samples[5], fb.v_r[5], fb.sigma_s_rr[5])
        );
        assert_eq!(fc.v_r[5], -4.5);
        assert!(b.n_blocks() <= 4, "{} blocks", b.n_blocks());
        assert_eq!(b.block_frames(), 4);
        // Blocks now: [0-3], [4-7], [8-9]; a window 3..9 keeps the last two.
        let w = (3.0, 9.0);
        assert_eq!(b.window(w.0, w.1).unwrap().frames(), 6);
        let w = (1.0, 2.0);
        assert!(matches!(b.window(w.0, w.1), Err(CgError::NoFrames)));
    }

    #[test]
    fn frames_passed_over_outside_a_window_leave_its_average_the_same_to_the_bit() {
        let frames: Vec<ParticleFrame> = (0..40).map(frame).collect();
        fn fr(f: &ParticleFrame) -> FrameRef<'_> {
            FrameRef {
                particles: f,
                contacts: None,
            }
        }
        let (mut all, mut some) = (
            BlockedAccumulator::new(radial_template(), 1, 4),
            BlockedAccumulator::new(radial_template(), 1, 4),
        );
        // 40 frames in at most 4 blocks: [0-15], [16-31], [32-39]; the window takes the middle one
        // and frames of the two others, which are added but not averaged.
        let window = (14.0, 33.0);
        for f in &frames {
            let t = f.timestep as f64;
            all.add_frame(t, fr(f)).unwrap();
            if t >= window.0 && t <= window.1 {
                some.add_frame(t, fr(f)).unwrap();
            } else {
                some.pass_over(t).unwrap();
            }
        }
        assert_eq!(
            (some.n_blocks(), some.block_frames()),
            (all.n_blocks(), all.block_frames())
        );
        assert!(some.frames() < all.frames());
        let (a, b) = (
            all.window(window.0, window.1).unwrap(),
            some.window(window.0, window.1).unwrap(),
        );
        assert_eq!(a.frames(), b.frames());
        let (fa, fb) = (a.finish().unwrap(), b.finish().unwrap());
        for bin in 0..fa.v_r.len() {
            for (x, y) in [
                (fa.v_r[bin], fb.v_r[bin]),
                (fa.sigma_s_rr[bin], fb.sigma_s_rr[bin]),
            ] {
                assert!(x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()));
            }
        }
        // The same blocks lie inside the window with and without the frames passed over.
        assert_eq!(
            all.window_blocks(window.0, window.1).len(),
            some.window_blocks(window.0, window.1).len()
        );
    }
}
