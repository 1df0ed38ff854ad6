use super::G_CGS;
use super::contact::{ContactParams, WallParams};
use super::error::SceneError;
use super::geometry::WedgeGeometry;
use super::hopper::HopperScene;
use super::particles::ParticleParams;
use super::protocol::Scale;

/// Table I of the paper, as shipped in `reference_data/table1_systems.csv`.
pub const TABLE1_CSV: &str = include_str!("../../reference_data/table1_systems.csv");

/// Particle density (g/cm^3), polydispersity and wall restitution common to all of Table I.
const RHO_P: f64 = 2.5;
const POLYDISPERSITY: f64 = 0.1;
const WALL_RESTITUTION: f64 = 0.88;
/// Fill height r2 - r1 (cm) where Table I leaves r2 blank.
const DEFAULT_FILL_HEIGHT: f64 = 10.0;

/// One row of Table I, as typed up from the paper.
#[derive(Debug, Clone, PartialEq)]
pub struct TableOneRow {
    /// System name, `S1` to `S31`.
    pub system: String,
    /// Orifice width (cm).
    pub d0: f64,
    /// Full wedge angle (degrees).
    pub theta_w_deg: f64,
    /// Particle friction.
    pub mu_p: f64,
    /// Normal stiffness (dyn/cm).
    pub kn: f64,
    /// Normal damping (1/s).
    pub gamma_n: f64,
    /// Time step (s).
    pub dt: f64,
    /// Free-surface radius (cm), `None` for r1 + 10 cm.
    pub r2: Option<f64>,
    /// Mean diameter (cm).
    pub d_p: f64,
    /// Thickness (cm).
    pub l_y: f64,
}

impl TableOneRow {
    /// The full-scale scene of this row.
    pub fn scene(&self) -> HopperScene {
        let particles = ParticleParams {
            d_p: self.d_p,
            polydispersity: POLYDISPERSITY,
            rho_p: RHO_P,
        };
        let mut geometry = WedgeGeometry {
            d0: self.d0,
            theta_w_deg: self.theta_w_deg,
            r2: 0.0,
            l_y: self.l_y,
        };
        geometry.r2 = self.r2.unwrap_or(geometry.r1() + DEFAULT_FILL_HEIGHT);
        let mass = particles.mean_diameter_mass();
        HopperScene {
            name: self.system.clone(),
            scale: Scale::Full,
            seed: 1,
            geometry,
            particles,
            contact: ContactParams {
                kn: self.kn,
                kt: 2.0 / 7.0 * self.kn,
                gamma_n: self.gamma_n,
                gamma_t: 0.0,
                mu_p: self.mu_p,
            },
            wall: WallParams::for_restitution(self.kn, mass, WALL_RESTITUTION),
            dt: self.dt,
            g: G_CGS,
            protocol: Scale::Full.protocol(),
        }
    }
}

/// All rows of Table I in order.
pub fn catalogue() -> Result<Vec<TableOneRow>, SceneError> {
    let mut lines = TABLE1_CSV.lines().enumerate();
    let header: Vec<&str> = match lines.next() {
        Some((_, h)) => h.split(',').map(str::trim).collect(),
        None => {
            return Err(SceneError::Catalogue {
                line: 1,
                message: "empty file".into(),
            });
        }
    };
    let col = |name: &str| -> Result<usize, SceneError> {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| SceneError::Catalogue {
                line: 1,
                message: format!("missing column `{name}`"),
            })
    };
    let idx = [
        col("system")?,
        col("d0_cm")?,
        col("theta_w_deg")?,
        col("mu_p")?,
        col("kn_dyn_per_cm")?,
        col("gamma_n_per_s")?,
        col("dt_s")?,
        col("r2_cm")?,
        col("dp_cm")?,
        col("Ly_cm")?,
    ];
    let mut rows = Vec::new();
    for (i, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let get = |k: usize| -> Result<&str, SceneError> {
            fields
                .get(idx[k])
                .copied()
                .ok_or_else(|| SceneError::Catalogue {
                    line: i + 1,
                    message: format!("expected {} fields, found {}", header.len(), fields.len()),
                })
        };
        let num = |k: usize| -> Result<f64, SceneError> {
            let s = get(k)?;
            s.parse::<f64>().map_err(|_| SceneError::Catalogue {
                line: i + 1,
                message: format!(
                    "column `{}`: expected a number, found `{s}`",
                    header[idx[k]]
                ),
            })
        };
        let r2 = if get(7)?.is_empty() {
            None
        } else {
            Some(num(7)?)
        };
        rows.push(TableOneRow {
            system: get(0)?.to_string(),
            d0: num(1)?,
            theta_w_deg: num(2)?,
            mu_p: num(3)?,
            kn: num(4)?,
            gamma_n: num(5)?,
            dt: num(6)?,
            r2,
            d_p: num(8)?,
            l_y: num(9)?,
        });
    }
    Ok(rows)
}

/// The full-scale scene of a Table I system, by name (`S2`, case-insensitive).
pub fn system(name: &str) -> Result<HopperScene, SceneError> {
    catalogue()?
        .into_iter()
        .find(|r| r.system.eq_ignore_ascii_case(name))
        .map(|r| r.scene())
        .ok_or_else(|| SceneError::UnknownSystem(name.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn catalogue_has_31_valid_systems() {
        let rows = catalogue().unwrap();
        assert_eq!(rows.len(), 31);
        for r in &rows {
            let s = r.scene();
            s.validate().unwrap_or_else(|e| panic!("{}: {e}", r.system));
            assert!(
                (s.restitution() - 0.88).abs() < 0.01,
                "{}: e = {}",
                r.system,
                s.restitution()
            );
            assert!((s.wall_restitution() - 0.88).abs() < 1e-9);
            // Table I's time step is t_col / 50 for every system.
            assert!(
                (s.dt * 50.0 / s.collision_time() - 1.0).abs() < 0.03,
                "{}",
                r.system
            );
        }
    }

    #[test]
    fn lookup_is_case_insensitive_and_refuses_unknown_names() {
        assert_eq!(system("s24").unwrap().geometry.r2, 9.0);
        assert_eq!(system("S32"), Err(SceneError::UnknownSystem("S32".into())));
    }
}
