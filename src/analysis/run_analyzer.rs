//! One run from frames to fitted constants, in one streaming pass: the count series, profiles
//! and maps accumulated in time blocks; after the last frame the steady window is detected,
//! the blocks inside it averaged, and A, k, the exit-stress fraction and the mu-I laws fitted;
//! the static bed after the orifice closes is analysed the same way.

use serde::Serialize;

use crate::cg::{
    Accumulator, Apex, Binning, BlockedAccumulator, CgError, CgFields, CgOptions, DeriveOptions,
    FrameRef, GridBins, PreparedFrame, RadialBins, ShearRate, StressSource,
};
use crate::fit::discharge::{
    CountSeries, MassFlowRate, SteadyWindow, WindowRule, detect_steady_window, mass_flow_rate,
    static_window,
};
use crate::fit::{
    CentralRegion, ExitStress, FitError, I_MIN, LinearFrictionFit, SolidFractionFit,
    StressRatioFit, VelocityFit, exit_stress_fraction, fit_linear_friction, fit_solid_fraction,
    fit_stress_ratio, fit_velocity_constant,
};
use crate::frame::{ContactFrame, ParticleFrame};
use crate::scene::HopperScene;

/// Why a run could not be analysed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// Coarse-graining failed.
    #[error(transparent)]
    Cg(#[from] CgError),
    /// A fit or the window detection failed.
    #[error(transparent)]
    Fit(#[from] FitError),
}

/// Which shear rate enters the inertial number of the profiles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum ShearRateChoice {
    /// From the measured velocity gradient ([`ShearRate::Measured`]).
    Measured,
    /// gamma_dot = 2 A / r^2 with the run's fitted A.
    FittedA,
}

/// Refuses a frame whose grains are not the scene's size: a dump of another scene, or one in
/// other units (LAMMPS `units si` writes metres and kilograms), would otherwise be binned as if
/// in cm and give wrong profiles without any error. Compares the mean radius with d_p / 2 (or,
/// without radii, the mean mass with the scene's), allowing a factor 1.5 either way.
fn check_grain_size(particles: &ParticleFrame, scene: &HopperScene) -> Result<(), AnalysisError> {
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let p = &scene.particles;
    // (what, found, expected, unit, size ratio): mass goes as the cube of the size.
    let (what, got, want, unit, size_ratio) = match (&particles.radius, &particles.mass) {
        (Some(r), _) if !r.is_empty() => {
            let (got, want) = (mean(r), p.d_p / 2.0);
            ("radius", got, want, "cm", got / want)
        }
        (_, Some(m)) if !m.is_empty() => {
            let (got, want) = (mean(m), p.mean_mass());
            ("mass", got, want, "g", (got / want).cbrt())
        }
        _ => return Ok(()),
    };
    if size_ratio.is_finite() && (1.0 / 1.5..=1.5).contains(&size_ratio) {
        return Ok(());
    }
    Err(FitError::Invalid {
        what: "run analysis",
        detail: format!(
            "frame at timestep {}: the grains' mean {what} is {got:.4e} {unit} but the scene's \
             is {want:.4e} {unit}: the dumps are not of this scene, or not in CGS units (cm, g, \
             s; LAMMPS `units si` writes metres and kilograms)",
            particles.timestep
        ),
    }
    .into())
}

/// Options of a run analysis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AnalysisOptions {
    /// Apex of the wedge in simulation coordinates.
    pub apex: Apex,
    /// Source of the contact stress.
    pub stress: StressSource,
    /// Frames per time block (the window snaps to block boundaries).
    pub block_frames: usize,
    /// Rule of the steady window; its `min_discharged_mass` is raised to 100 grains if lower.
    pub window_rule: WindowRule,
    /// Blocks of the batch-means error of mdot.
    pub mdot_blocks: usize,
    /// Also build 2-D maps.
    pub maps: bool,
    /// Shear rate of the inertial number.
    pub shear_rate: ShearRateChoice,
    /// Length (s) of the static-bed collection at the end of the closed phase (paper 0.05 s);
    /// `None` takes the scene's `protocol.collect_static_s`.
    pub static_collect_s: Option<f64>,
}

impl Default for AnalysisOptions {
    fn default() -> Self {
        Self {
            apex: Apex::default(),
            stress: StressSource::Contacts,
            block_frames: 1,
            window_rule: WindowRule::default(),
            mdot_blocks: 20,
            maps: true,
            shear_rate: ShearRateChoice::Measured,
            static_collect_s: None,
        }
    }
}

/// The fits of a flowing window.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FlowFits {
    /// A from v_r = -A/r (Eq. 4).
    pub velocity: VelocityFit,
    /// Level of k in the central region.
    pub stress_ratio: StressRatioFit,
    /// sigma_rr(r1) / sigma_rr,max (Fig. 7).
    pub exit_stress: ExitStress,
    /// mu = mu_s + a I (Eq. 26) over the profile's bins with I > 0.02 below the free-surface
    /// layer, when there are enough.
    pub friction: Option<LinearFrictionFit>,
    /// phi = phi0 - c I (Eq. 27), when there are enough bins.
    pub solid_fraction: Option<SolidFractionFit>,
}

/// Everything measured on one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunAnalysis {
    /// N(t) and M(t).
    pub series: CountSeries,
    /// The steady discharge window.
    pub steady_window: SteadyWindow,
    /// mdot over it.
    pub mdot: MassFlowRate,
    /// Radial profile averaged over the window.
    pub profile: CgFields,
    /// The same profile over each time block inside the window, for the per-bin standard
    /// errors of a single run ([`super::average_blocks`]); not serialised.
    #[serde(skip)]
    pub profile_blocks: Vec<CgFields>,
    /// 2-D map averaged over the window; `None` when maps were off or no map block (of
    /// coarser time resolution, see [`MAP_MAX_BLOCKS`]) lies wholly inside the window.
    pub map: Option<CgFields>,
    /// The map over each map block inside the window; not serialised.
    #[serde(skip)]
    pub map_blocks: Vec<CgFields>,
    /// Fits on the profile.
    pub fits: FlowFits,
    /// Frames inside the steady window that were averaged.
    pub frames_used: u64,
    /// Static bed after closing, when the run has one.
    pub static_bed: Option<StaticAnalysis>,
}

/// The static bed (paper Fig. 8): zero flow, stress compared with Eq. 20.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StaticAnalysis {
    /// Window.
    pub window: SteadyWindow,
    /// Radial profile.
    pub profile: CgFields,
    /// The profile over each time block of the window; not serialised.
    #[serde(skip)]
    pub profile_blocks: Vec<CgFields>,
    /// Level of k in the central region (paper: k = 1.21).
    pub stress_ratio: Option<StressRatioFit>,
    /// Frames averaged.
    pub frames_used: u64,
}

/// Eqs. 26-27 on a profile's bins with I > 0.02 below the free-surface boundary layer
/// (r <= region.r_hi): the loose surface layer, where phi falls to zero over a few diameters,
/// is not bulk material, while the exit bins carry the high-I data. `None` where fewer than 3
/// bins qualify or the fit is refused.
pub fn rheology_fits(
    p: &CgFields,
    region: CentralRegion,
) -> (Option<LinearFrictionFit>, Option<SolidFractionFit>) {
    let keep: Vec<usize> = (0..p.len()).filter(|&b| p.r[b] <= region.r_hi).collect();
    let pick = |c: &[f64]| keep.iter().map(|&b| c[b]).collect::<Vec<f64>>();
    let i = pick(&p.inertial_number);
    (
        fit_linear_friction(&i, &pick(&p.friction), I_MIN).ok(),
        fit_solid_fraction(&i, &pick(&p.phi), I_MIN).ok(),
    )
}

/// Mean grain mass (g) of a scene's size distribution, rho_p E(V_p): what a particle count is
/// converted to mass with when a file records counts only.
pub fn mean_grain_mass(scene: &HopperScene) -> f64 {
    scene.particles.rho_p * scene.particles.mean_volume()
}

/// Most time blocks kept for profiles (a profile accumulator is ~25 kB at full scale: 111 bins
/// of 28 sums).
pub const PROFILE_MAX_BLOCKS: usize = 1024;
/// Most time blocks kept for maps (a map accumulator is ~2.5 MB at full scale: 4390 of S2's
/// 7392 squares inside the wedge, of 70 sums).
pub const MAP_MAX_BLOCKS: usize = 16;

/// Streams the frames of one run; call [`RunAnalyzer::finish`] after the last.
#[derive(Debug, Clone)]
pub struct RunAnalyzer {
    scene: HopperScene,
    options: AnalysisOptions,
    series: CountSeries,
    profile: BlockedAccumulator<RadialBins>,
    map: Option<BlockedAccumulator<GridBins>>,
    /// Bin each frame into the profile and the map at once, on two rayon workers.
    binnings_in_parallel: bool,
    /// The windows, when known before the frames: frames outside them are passed over.
    known_windows: Option<Windows>,
}

/// The steady-flow window and the static-bed window after it (s), as the count series gives
/// them ([`RunAnalyzer::windows`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Windows {
    /// The steady discharge.
    pub steady: SteadyWindow,
    /// The static bed after it, if the series has one.
    pub static_bed: Option<SteadyWindow>,
}

impl RunAnalyzer {
    /// For a scene: annular bins of height d_p from r1 to r2' + d_p, squares of side d_p.
    pub fn new(scene: &HopperScene, options: AnalysisOptions) -> Self {
        let cg = CgOptions {
            apex: options.apex,
            stress: options.stress.clone(),
            rho_p: scene.particles.rho_p,
        };
        let profile = BlockedAccumulator::new(
            Accumulator::new(RadialBins::for_scene(scene), cg.clone()),
            options.block_frames,
            PROFILE_MAX_BLOCKS,
        );
        let map = options.maps.then(|| {
            BlockedAccumulator::new(
                Accumulator::new(GridBins::for_scene(scene), cg),
                options.block_frames,
                MAP_MAX_BLOCKS,
            )
        });
        Self {
            scene: scene.clone(),
            options,
            series: CountSeries::default(),
            profile,
            map,
            binnings_in_parallel: false,
            known_windows: None,
        }
    }

    /// The windows `series` gives under this analysis's rules: what
    /// [`finish_with_series`](Self::finish_with_series) averages over.
    pub fn windows(&self, series: &CountSeries) -> Result<Windows, AnalysisError> {
        let mut rule = self.options.window_rule;
        rule.min_discharged_mass = rule
            .min_discharged_mass
            .max(100.0 * mean_grain_mass(&self.scene));
        let steady = detect_steady_window(series, &rule)?;
        let static_bed = static_window(
            series,
            steady.end,
            self.options
                .static_collect_s
                .or(Some(self.scene.protocol.collect_static_s)),
        )
        .ok();
        Ok(Windows { steady, static_bed })
    }

    /// Coarse-grains only the frames inside `windows` (the map only those of the steady
    /// window), passing over the others: for a run whose count file gives the windows before
    /// the frames are read. The averages are the same to the bit as with every frame added
    /// (a block that spans a frame outside a window is never averaged over that window).
    pub fn only_inside(mut self, windows: Windows) -> Self {
        self.known_windows = Some(windows);
        self
    }

    /// Bins each frame of [`add_frame`](Self::add_frame) into the profile and the map at once,
    /// on two workers of the current rayon pool (same sums, the same bits: each binning's
    /// frames still go in one at a time, in order). For runs given more than one thread.
    pub fn binnings_in_parallel(mut self, yes: bool) -> Self {
        self.binnings_in_parallel = yes;
        self
    }

    /// Appends a frame to the count series and returns its time; refuses a frame that is not
    /// after the previous one.
    fn record_time(&mut self, particles: &ParticleFrame) -> Result<f64, AnalysisError> {
        let before = self.series.len();
        self.series
            .push_frame(particles, self.scene.dt, mean_grain_mass(&self.scene));
        let t = self.series.t[before];
        if before == 0 {
            check_grain_size(particles, &self.scene)?;
        }
        if before > 0 && t <= self.series.t[before - 1] {
            return Err(FitError::Invalid {
                what: "run analysis",
                detail: format!(
                    "frame at timestep {} (t = {t} s) is not after the previous one",
                    particles.timestep
                ),
            }
            .into());
        }
        Ok(t)
    }

    /// Adds a frame (in time order) with its contacts when the stress source needs them.
    pub fn add_frame(
        &mut self,
        particles: &ParticleFrame,
        contacts: Option<&ContactFrame>,
    ) -> Result<(), AnalysisError> {
        let t = self.record_time(particles)?;
        let (profile_needs, map_needs) = match &self.known_windows {
            None => (true, self.map.is_some()),
            Some(w) => {
                let steady = w.steady.contains(t);
                let in_static = w.static_bed.is_some_and(|s| s.contains(t));
                (steady || in_static, steady && self.map.is_some())
            }
        };
        if !profile_needs {
            self.profile.pass_over(t)?;
        }
        if let Some(m) = self.map.as_mut().filter(|_| !map_needs) {
            m.pass_over(t)?;
        }
        if !profile_needs && !map_needs {
            return Ok(());
        }
        let frame = self.prepare(particles, contacts)?;
        let profile = profile_needs.then_some(&mut self.profile);
        let map = self.map.as_mut().filter(|_| map_needs);
        match (profile, map) {
            (Some(profile), Some(m)) if self.binnings_in_parallel => {
                let (p, m) = rayon::join(
                    || profile.add_prepared(t, &frame),
                    || m.add_prepared(t, &frame),
                );
                p?;
                m?;
            }
            (profile, map) => {
                if let Some(p) = profile {
                    p.add_prepared(t, &frame)?;
                }
                if let Some(m) = map {
                    m.add_prepared(t, &frame)?;
                }
            }
        }
        Ok(())
    }

    /// The frame with its particles in polar form, once for the profile and the map.
    fn prepare<'a>(
        &self,
        particles: &'a ParticleFrame,
        contacts: Option<&'a ContactFrame>,
    ) -> Result<PreparedFrame<'a>, CgError> {
        let frame = FrameRef {
            particles,
            contacts,
        };
        PreparedFrame::new(frame, self.profile.options())
    }

    /// Adds a batch of frames (in time order) with their contacts, coarse-grained in parallel
    /// (one rayon task per frame).
    pub fn add_batch(
        &mut self,
        frames: &[(&ParticleFrame, Option<&ContactFrame>)],
    ) -> Result<(), AnalysisError> {
        use rayon::prelude::*;
        let mut t = Vec::with_capacity(frames.len());
        for (p, _) in frames {
            t.push(self.record_time(p)?);
        }
        type Sums = (Accumulator<RadialBins>, Option<Accumulator<GridBins>>);
        let parts: Vec<Result<Sums, CgError>> = frames
            .par_iter()
            .map(|&(p, c)| {
                let frame = self.prepare(p, c)?;
                let mut profile = self.profile.frame_accumulator();
                profile.add_prepared(&frame)?;
                let map = match &self.map {
                    Some(m) => {
                        let mut acc = m.frame_accumulator();
                        acc.add_prepared(&frame)?;
                        Some(acc)
                    }
                    None => None,
                };
                Ok((profile, map))
            })
            .collect();
        for (&ti, part) in t.iter().zip(parts) {
            let (profile, map) = part?;
            self.profile.add_accumulated(ti, &profile)?;
            if let (Some(m), Some(acc)) = (&mut self.map, &map) {
                m.add_accumulated(ti, acc)?;
            }
        }
        Ok(())
    }

    /// Detects the windows from the frames' own count series and fits.
    pub fn finish(self) -> Result<RunAnalysis, AnalysisError> {
        self.finish_with_series(None)
    }

    /// As [`finish`](Self::finish), but the windows and mdot come from `series` when given
    /// (e.g. a `fix ave/time` count file, finer than the dumps); the frames are then averaged
    /// over the blocks that fall inside the windows found there.
    pub fn finish_with_series(
        self,
        series: Option<CountSeries>,
    ) -> Result<RunAnalysis, AnalysisError> {
        let scene = &self.scene;
        let own = &self.series;
        let series = match series {
            Some(s) => CountSeries::new(s.t, s.n, s.mass)?,
            None => CountSeries::new(own.t.clone(), own.n.clone(), own.mass.clone())?,
        };
        let windows = self.windows(&series)?;
        let steady_window = windows.steady;
        let mdot = mass_flow_rate(&series, &steady_window, self.options.mdot_blocks)?;
        let g = &scene.geometry;
        let d_p = scene.particles.d_p;
        let derive = DeriveOptions {
            d_p,
            rho_p: scene.particles.rho_p,
            shear_rate: ShearRate::Measured,
        };
        let acc = match self
            .profile
            .window(steady_window.t_start, steady_window.t_end)
        {
            Err(CgError::NoFrames) => {
                let t = &own.t;
                return Err(CgError::NoFramesInWindow {
                    t_start: steady_window.t_start,
                    t_end: steady_window.t_end,
                    inside: t.iter().filter(|&&t| steady_window.contains(t)).count(),
                    frames: t.len(),
                    first: t.first().copied().unwrap_or(f64::NAN),
                    last: t.last().copied().unwrap_or(f64::NAN),
                }
                .into());
            }
            acc => acc?,
        };
        let frames_used = acc.frames();
        let mut profile = acc.fields(&derive)?;
        let block_fields = |blocks: Vec<&Accumulator<RadialBins>>, d: &DeriveOptions| {
            blocks
                .into_iter()
                .map(|b| b.fields(d))
                .collect::<Result<Vec<CgFields>, CgError>>()
        };
        let region = CentralRegion::between_boundary_layers(g.r1(), g.r2, d_p);
        let velocity = fit_velocity_constant(&profile.r, &profile.v_r, region)?;
        let derive = match self.options.shear_rate {
            ShearRateChoice::Measured => derive,
            ShearRateChoice::FittedA => DeriveOptions {
                shear_rate: ShearRate::FromA(velocity.a),
                ..derive
            },
        };
        profile.derive(acc.bins().layout(), &derive);
        let profile_blocks = block_fields(
            self.profile
                .window_blocks(steady_window.t_start, steady_window.t_end),
            &derive,
        )?;
        // Map blocks are coarser than profile blocks (MAP_MAX_BLOCKS): a short window in a
        // long run may hold none of them; the run then has no map rather than no analysis.
        let (map, map_blocks) = match &self.map {
            Some(m) => match m.window(steady_window.t_start, steady_window.t_end) {
                Ok(acc) => (
                    Some(acc.fields(&derive)?),
                    m.window_blocks(steady_window.t_start, steady_window.t_end)
                        .into_iter()
                        .map(|b| b.fields(&derive))
                        .collect::<Result<Vec<CgFields>, CgError>>()?,
                ),
                Err(CgError::NoFrames) => (None, Vec::new()),
                Err(e) => return Err(e.into()),
            },
            None => (None, Vec::new()),
        };
        let stress_ratio = fit_stress_ratio(&profile.r, &profile.stress_ratio, region)?;
        let exit_stress = exit_stress_fraction(&profile.r, &profile.sigma_rr, None, g.r1())?;
        let (friction, solid_fraction) = rheology_fits(&profile, region);
        let static_bed = match windows.static_bed {
            Some(w) => match self.profile.window(w.t_start, w.t_end) {
                Ok(acc) => {
                    let d = DeriveOptions {
                        shear_rate: ShearRate::Measured,
                        ..derive
                    };
                    let p = acc.fields(&d)?;
                    Some(StaticAnalysis {
                        window: w,
                        stress_ratio: fit_stress_ratio(&p.r, &p.stress_ratio, region).ok(),
                        frames_used: acc.frames(),
                        profile: p,
                        profile_blocks: block_fields(
                            self.profile.window_blocks(w.t_start, w.t_end),
                            &d,
                        )?,
                    })
                }
                Err(CgError::NoFrames) => None,
                Err(e) => return Err(e.into()),
            },
            None => None,
        };
        Ok(RunAnalysis {
            series,
            steady_window,
            mdot,
            profile,
            profile_blocks,
            map,
            map_blocks,
            fits: FlowFits {
                velocity,
                stress_ratio,
                exit_stress,
                friction,
                solid_fraction,
            },
            frames_used,
            static_bed,
        })
    }
}
