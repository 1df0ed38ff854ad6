//! The scene a command works on: a Table I system or a scene file, at a scale, with overrides.

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args;

use crate::scene::{HopperScene, Scale, SceneOverrides, SceneSelection};

/// Scene selection shared by every command that takes a scene.
#[derive(Debug, Clone, Args, Default)]
pub struct SceneArgs {
    /// Table I system (S1..S31).
    #[arg(long, conflicts_with = "scene")]
    pub system: Option<String>,
    /// Scene file (TOML or JSON), as written by `hopper-fit deck`.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Scale of a catalogued system: full, ci or tiny.
    #[arg(long, value_parser = parse_scale)]
    pub scale: Option<Scale>,
    /// Orifice width d0 (cm).
    #[arg(long)]
    pub d0: Option<f64>,
    /// Full wedge angle theta_w (degrees).
    #[arg(long = "theta-w")]
    pub theta_w: Option<f64>,
    /// Free-surface radius r2 (cm).
    #[arg(long, conflicts_with = "fill_height")]
    pub r2: Option<f64>,
    /// Fill height r2 - r1 (cm), instead of --r2.
    #[arg(long = "fill-height")]
    pub fill_height: Option<f64>,
    /// Thickness L_y (cm).
    #[arg(long)]
    pub ly: Option<f64>,
    /// Mean particle diameter d_p (cm); re-derives kn, gamma_n, dt and L_y = 10 d_p as
    /// Table I does, unless those are given too.
    #[arg(long)]
    pub dp: Option<f64>,
    /// Particle friction coefficient mu_p.
    #[arg(long = "mu-p")]
    pub mu_p: Option<f64>,
    /// Friction coefficient mu_w of the two side walls (default 0: smooth walls, as the
    /// paper; the orifice plate stays frictionless).
    #[arg(long = "mu-w")]
    pub mu_w: Option<f64>,
    /// Time step (s).
    #[arg(long)]
    pub dt: Option<f64>,
    /// Multiple of the normal stiffness kn (walls too); dampings scale with its square root
    /// (same restitution) and dt keeps its fraction of the new t_col unless --dt is given.
    #[arg(long = "kn-factor")]
    pub kn_factor: Option<f64>,
    /// Random seed.
    #[arg(long)]
    pub seed: Option<u64>,
}

fn parse_scale(s: &str) -> Result<Scale, String> {
    Scale::parse(s).ok_or_else(|| format!("unknown scale `{s}`: expected full, ci or tiny"))
}

impl SceneArgs {
    /// True when neither a system nor a scene file was named.
    pub fn is_unset(&self) -> bool {
        self.system.is_none() && self.scene.is_none()
    }

    /// The selection these flags make.
    pub fn selection(&self) -> SceneSelection {
        SceneSelection {
            system: self.system.clone(),
            file: self.scene.clone(),
            scale: self.scale,
            seed: self.seed,
            overrides: SceneOverrides {
                d0: self.d0,
                theta_w_deg: self.theta_w,
                r2: self.r2,
                l_y: self.ly,
                d_p: self.dp,
                mu_p: self.mu_p,
                mu_w: self.mu_w,
                dt: self.dt,
                kn_factor: self.kn_factor,
                fill_height: self.fill_height,
            },
        }
    }

    /// Resolves to a validated scene; `default_system` is used when neither `--system` nor
    /// `--scene` is given (`None`: one of them is required).
    pub fn resolve(&self, default_system: Option<&str>) -> Result<HopperScene> {
        if self.is_unset() && default_system.is_none() {
            bail!("no scene: give --system S1..S31 or --scene FILE");
        }
        Ok(self.selection().resolve(default_system)?)
    }
}
