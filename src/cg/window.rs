//! Accumulation in time blocks, so that the averaging window can be chosen after the frames
//! have been read (it is detected from the whole count series) without keeping the frames:
//! one pass, memory one accumulator per block.

use super::CgError;
use super::accumulate::{Accumulator, FrameRef, accumulate_par};
use super::bins::Binning;
use super::flow::SteadyWindow;

/// Accumulators over consecutive blocks of `block_frames` frames, each with its time span.
#[derive(Debug, Clone)]
pub struct BlockedAccumulator<B: Binning> {
    template: Accumulator<B>,
    block_frames: usize,
    blocks: Vec<Block<B>>,
}

#[derive(Debug, Clone)]
struct Block<B: Binning> {
    t_first: f64,
    t_last: f64,
    acc: Accumulator<B>,
}

impl<B: Binning + PartialEq> BlockedAccumulator<B> {
    /// Empty, with blocks of `block_frames` frames (at least 1) cloned from `template`.
    pub fn new(template: Accumulator<B>, block_frames: usize) -> Self {
        Self {
            template,
            block_frames: block_frames.max(1),
            blocks: Vec::new(),
        }
    }

    /// Adds a frame taken at time `t` (frames in time order).
    pub fn add_frame(&mut self, t: f64, frame: FrameRef<'_>) -> Result<(), CgError> {
        let start_new = self
            .blocks
            .last()
            .is_none_or(|b| b.acc.frames() as usize >= self.block_frames);
        if start_new {
            self.blocks.push(Block {
                t_first: t,
                t_last: t,
                acc: self.template.clone(),
            });
        }
        let b = self.blocks.last_mut().expect("a block exists");
        b.acc.add_frame(frame.particles, frame.contacts)?;
        b.t_last = t;
        Ok(())
    }

    /// Adds a batch of frames (times `t`) in parallel, as whole blocks where possible.
    pub fn add_batch(&mut self, t: &[f64], frames: &[FrameRef<'_>]) -> Result<(), CgError> {
        let mut k = 0;
        while k < frames.len() {
            let room = match self.blocks.last() {
                Some(b) if (b.acc.frames() as usize) < self.block_frames => {
                    self.block_frames - b.acc.frames() as usize
                }
                _ => {
                    self.blocks.push(Block {
                        t_first: t[k],
                        t_last: t[k],
                        acc: self.template.clone(),
                    });
                    self.block_frames
                }
            };
            let end = (k + room).min(frames.len());
            let part = accumulate_par(&self.template, &frames[k..end])?;
            let b = self.blocks.last_mut().expect("a block exists");
            b.acc.merge(&part)?;
            b.t_last = t[end - 1];
            k = end;
        }
        Ok(())
    }

    /// Frames accumulated in all blocks.
    pub fn frames(&self) -> u64 {
        self.blocks.iter().map(|b| b.acc.frames()).sum()
    }

    /// Merges the blocks that lie wholly inside the window; refuses a window with none.
    pub fn window(&self, w: &SteadyWindow) -> Result<Accumulator<B>, CgError> {
        let mut out = self.template.clone();
        for b in &self.blocks {
            if w.contains(b.t_first) && w.contains(b.t_last) {
                out.merge(&b.acc)?;
            }
        }
        if out.frames() == 0 {
            return Err(CgError::NoFrames);
        }
        Ok(out)
    }
}
