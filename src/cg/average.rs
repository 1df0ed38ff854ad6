//! Averages over runs (seeds) with standard errors, as the paper reports them (Sec. III: mean
//! over >= 30 runs, error bar = standard deviation / sqrt(number of runs)); for a single run,
//! the same estimate over the time blocks of its window (batch means).

use super::CgError;
use super::fields::CgFields;

/// Where the per-bin standard errors of a [`RunAverage`] come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ErrorSource {
    /// Spread of the per-seed values / sqrt(seeds), the paper's error bar.
    Seeds {
        /// Seeds (runs) averaged.
        n: usize,
    },
    /// One run: spread of the time-block means inside its window / sqrt(blocks) (batch
    /// means; blocks shorter than the correlation time make it too small).
    TimeBlocks {
        /// Blocks inside the window.
        n: usize,
    },
    /// Fewer than two seeds and fewer than two blocks: no error bar (NaN).
    None,
}

impl std::fmt::Display for ErrorSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ErrorSource::Seeds { n } => write!(f, "seed-to-seed spread over {n} runs"),
            ErrorSource::TimeBlocks { n } => write!(f, "time blocks of one run ({n} blocks)"),
            ErrorSource::None => write!(f, "none (one run, fewer than 2 time blocks)"),
        }
    }
}

impl ErrorSource {
    /// The inverse of its `Display` text (as `profile.csv`'s `se_source` column holds it).
    pub fn parse(text: &str) -> Option<Self> {
        let number = |s: &str| s.trim().parse::<usize>().ok();
        if let Some(rest) = text.strip_prefix("seed-to-seed spread over ") {
            return Some(Self::Seeds {
                n: number(rest.strip_suffix(" runs")?)?,
            });
        }
        if let Some(rest) = text.strip_prefix("time blocks of one run (") {
            return Some(Self::TimeBlocks {
                n: number(rest.strip_suffix(" blocks)")?)?,
            });
        }
        text.starts_with("none").then_some(Self::None)
    }
}

/// The run-averaged fields and their standard errors.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RunAverage {
    /// Per-bin mean over the runs with a finite value (for one run, its window average).
    pub mean: CgFields,
    /// Per-bin standard error s / sqrt(n) over the runs or, for one run, over its time
    /// blocks ([`RunAverage::se_source`]); NaN where fewer than 2 values are finite.
    pub se: CgFields,
    /// Runs averaged.
    pub runs: usize,
    /// What the standard errors are the spread of.
    pub se_source: ErrorSource,
}

impl RunAverage {
    /// Mean columns followed by their standard errors (`<name>_se`), for `io::table`.
    pub fn table_columns(&self) -> Vec<crate::io::table::TableColumn> {
        let mut cols = self.mean.table_columns();
        for (name, (_, c)) in CgFields::se_names().into_iter().zip(self.se.columns()) {
            cols.push(crate::io::table::TableColumn::F64(name, c.clone()));
        }
        cols
    }
}

/// Averages the fields of several runs on the same bins, column by column. Every column is
/// averaged as it is, the derived ones (P, k, mu, shear rate, I) included, so that their error
/// bars are the spread of the per-run values; a bin empty in some runs is averaged over the
/// others. Refuses no runs and runs on different bins.
pub fn average_runs(runs: &[CgFields]) -> Result<RunAverage, CgError> {
    let first = runs.first().ok_or(CgError::NoFrames)?;
    let n = first.len();
    for (k, r) in runs.iter().enumerate() {
        if r.len() != n || r.r != first.r || r.theta != first.theta {
            return Err(CgError::LayoutMismatch(format!(
                "run {k} has different bins from run 0"
            )));
        }
    }
    let mut mean = CgFields::with_len(n);
    let mut se = CgFields::with_len(n);
    mean.frames = runs.iter().map(|r| r.frames).sum();
    se.frames = mean.frames;
    let cols: Vec<Vec<&Vec<f64>>> = runs
        .iter()
        .map(|r| r.columns().into_iter().map(|(_, c)| c).collect())
        .collect();
    let mut mc = mean.columns_mut();
    let mut sc = se.columns_mut();
    // Column by column, run after run over the bins: each bin's values are still summed in
    // the order of the runs, from the neutral element `Iterator::sum` starts from, so the
    // results are those of summing each bin's values on their own, without walking the runs
    // once for every bin.
    let zero: f64 = std::iter::empty::<f64>().sum();
    for j in 0..mc.len() {
        let mut count = vec![0usize; n];
        let mut sum = vec![zero; n];
        for c in &cols {
            for ((k, x), &v) in count.iter_mut().zip(&mut sum).zip(c[j]) {
                if v.is_finite() {
                    *k += 1;
                    *x += v;
                }
            }
        }
        let mu: Vec<f64> = sum.iter().zip(&count).map(|(x, &k)| x / k as f64).collect();
        let mut squares = vec![zero; n];
        for c in &cols {
            for ((q, &v), &m) in squares.iter_mut().zip(c[j]).zip(&mu) {
                if v.is_finite() {
                    *q += (v - m).powi(2);
                }
            }
        }
        for b in 0..n {
            let k = count[b];
            if k == 0 {
                continue;
            }
            mc[j].1[b] = mu[b];
            if k >= 2 {
                let var = squares[b] / (k - 1) as f64;
                sc[j].1[b] = (var / k as f64).sqrt();
            }
        }
    }
    drop(mc);
    drop(sc);
    Ok(RunAverage {
        mean,
        se,
        runs: runs.len(),
        se_source: if runs.len() >= 2 {
            ErrorSource::Seeds { n: runs.len() }
        } else {
            ErrorSource::None
        },
    })
}

/// One run's window average `mean` with standard errors from its time blocks: per bin and
/// column, s / sqrt(n) over the blocks' own fields (each block coarse-grained on its own, the
/// derived columns derived per block), the same estimate [`average_runs`] makes over seeds.
/// A block's streaming stress is taken about its own mean velocity, so its spread, not its
/// level, is what is used. Blocks are treated as independent: with frames closer than the
/// correlation time the error is too small.
/// With fewer than 2 blocks the errors are NaN and the source [`ErrorSource::None`]. Refuses
/// blocks on other bins than `mean`.
pub fn average_blocks(mean: CgFields, blocks: &[CgFields]) -> Result<RunAverage, CgError> {
    if blocks.len() < 2 {
        let se = CgFields::with_len(mean.len());
        return Ok(RunAverage {
            mean,
            se,
            runs: 1,
            se_source: ErrorSource::None,
        });
    }
    if blocks[0].r != mean.r || blocks[0].theta != mean.theta {
        return Err(CgError::LayoutMismatch(
            "time blocks have different bins from the window average".into(),
        ));
    }
    let spread = average_runs(blocks)?;
    Ok(RunAverage {
        se: CgFields {
            frames: mean.frames,
            ..spread.se
        },
        mean,
        runs: 1,
        se_source: ErrorSource::TimeBlocks { n: blocks.len() },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_source_text_parses_back() {
        for e in [
            ErrorSource::Seeds { n: 30 },
            ErrorSource::TimeBlocks { n: 14 },
            ErrorSource::None,
        ] {
            assert_eq!(ErrorSource::parse(&e.to_string()), Some(e));
        }
        assert_eq!(ErrorSource::parse("seed-to-seed spread over x runs"), None);
        assert_eq!(ErrorSource::parse(""), None);
    }

    #[test]
    fn mean_and_standard_error_per_bin() {
        let mut runs = Vec::new();
        for v in [1.0, 2.0, 3.0, f64::NAN] {
            let mut f = CgFields::with_len(2);
            f.r = vec![1.0, 2.0];
            f.theta = vec![0.0, 0.0];
            f.v_r = vec![v, 5.0];
            f.frames = 10;
            runs.push(f);
        }
        let a = average_runs(&runs).unwrap();
        assert_eq!(a.mean.v_r, vec![2.0, 5.0]);
        assert!((a.se.v_r[0] - (1.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(a.se.v_r[1], 0.0);
        assert_eq!(a.mean.frames, 40);
        let df = crate::io::table::frame(a.table_columns()).unwrap();
        assert_eq!(df.width(), 2 * a.mean.columns().len());
        assert_eq!(df.height(), 2);
        assert!(df.column("v_r_se").is_ok());
        runs[1].r[0] = 9.0;
        assert!(average_runs(&runs).is_err());
    }

    /// One run of `n` frames whose grains sit still in position but share a frame-wide
    /// radial velocity offset eps_k ~ N(0, sigma): each block mean of v_r is the fixed part
    /// plus the mean eps of its frames, so the per-bin SE from the blocks must be
    /// std(block eps) / sqrt(blocks), and in expectation sigma / sqrt(frames).
    fn noisy_run(n: usize, sigma: f64, block_frames: usize) -> (RunAverage, Vec<f64>) {
        use crate::cg::{BlockedAccumulator, FrameRef};
        use crate::frame::ParticleFrame;
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let acc = super::super::window::tests::radial_template();
        let mut blocked = BlockedAccumulator::new(acc, block_frames, 1024);
        let radii: Vec<f64> = (0..20).map(|i| 1.05 + 0.1 * i as f64).collect();
        let mut eps = Vec::with_capacity(n);
        for k in 0..n {
            // Box-Muller from two uniforms.
            let (u1, u2): (f64, f64) = (rng.random::<f64>().max(1e-300), rng.random());
            let e = sigma * (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos();
            eps.push(e);
            let f = ParticleFrame {
                timestep: k as u64,
                id: (0..radii.len() as u64).collect(),
                pos: radii.iter().map(|&r| [0.0, 0.0, r]).collect(),
                radius: Some(vec![0.04; radii.len()]),
                mass: Some(vec![1e-3; radii.len()]),
                vel: Some(radii.iter().map(|&r| [0.0, 0.0, -50.0 / r + e]).collect()),
                ..Default::default()
            };
            let frame = FrameRef {
                particles: &f,
                contacts: None,
            };
            blocked.add_frame(k as f64, frame).unwrap();
        }
        let (t_start, t_end) = (0.0, (n - 1) as f64);
        let mean = blocked.window(t_start, t_end).unwrap().finish().unwrap();
        let blocks: Vec<CgFields> = blocked
            .window_blocks(t_start, t_end)
            .into_iter()
            .map(|b| b.finish().unwrap())
            .collect();
        let block_eps: Vec<f64> = eps
            .chunks(block_frames)
            .map(|c| c.iter().sum::<f64>() / c.len() as f64)
            .collect();
        (average_blocks(mean, &blocks).unwrap(), block_eps)
    }

    #[test]
    fn single_run_errors_come_from_time_blocks() {
        let (n, sigma) = (400, 2.0);
        for block_frames in [1, 4] {
            let (avg, block_eps) = noisy_run(n, sigma, block_frames);
            let nb = n / block_frames;
            assert_eq!(avg.se_source, ErrorSource::TimeBlocks { n: nb });
            let m = block_eps.iter().sum::<f64>() / nb as f64;
            let sd =
                (block_eps.iter().map(|e| (e - m).powi(2)).sum::<f64>() / (nb - 1) as f64).sqrt();
            let want = sd / (nb as f64).sqrt();
            for b in 0..20 {
                assert!(
                    (avg.se.v_r[b] / want - 1.0).abs() < 1e-9,
                    "bin {b}: {} vs {want}",
                    avg.se.v_r[b]
                );
                // The frame noise averages out of the mean; the SE is sigma / sqrt(frames)
                // within its own sampling error (3.5 % for 400 blocks, 7 % for 100).
                let expected = sigma / (n as f64).sqrt();
                assert!(
                    (avg.se.v_r[b] / expected - 1.0).abs() < 0.25,
                    "bin {b}: {} vs {expected}",
                    avg.se.v_r[b]
                );
            }
            // Positions do not move: no spread in phi.
            assert!(avg.se.phi[3].abs() < 1e-12);
        }
    }

    #[test]
    fn one_block_gives_no_error_bar() {
        let mut f = CgFields::with_len(2);
        f.r = vec![1.0, 2.0];
        f.theta = vec![0.0, 0.0];
        let a = average_blocks(f.clone(), std::slice::from_ref(&f)).unwrap();
        assert_eq!(a.se_source, ErrorSource::None);
        assert!(a.se.v_r.iter().all(|v| v.is_nan()));
        let mut other = f.clone();
        other.r[0] = 1.5;
        assert!(average_blocks(f, &[other.clone(), other]).is_err());
    }
}
