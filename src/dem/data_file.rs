//! Configurations in the LAMMPS data-file format (`read_data`, `atom_style sphere`), so that
//! both engines can start from the very same grains: positions, velocities, angular
//! velocities, diameters and densities, written at full precision (shortest round-trip form
//! of every f64, so that the file reads back bit for bit).
//!
//! Layout written and read (LAMMPS `read_data` documentation, atom style sphere):
//!
//! ```text
//! <title line>
//!
//! N atoms
//! 1 atom types
//! xlo xhi xlo xhi
//! ylo yhi ylo yhi
//! zlo zhi zlo zhi
//!
//! Atoms # sphere
//!
//! id type diameter density x y z [ix iy iz]
//!
//! Velocities
//!
//! id vx vy vz omegax omegay omegaz
//! ```
//!
//! Masses are derived as LAMMPS derives them: density times the sphere volume 4/3 pi R^3.

use std::collections::HashMap;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::Path;

use super::error::DemError;
use super::state::Particles;
use super::wedge::WedgeLayout;
use crate::scene::HopperScene;

/// A configuration: box bounds (cm) and grains.
#[derive(Debug, Clone, PartialEq)]
pub struct DataFile {
    /// Lower box corner (cm).
    pub lo: [f64; 3],
    /// Upper box corner (cm).
    pub hi: [f64; 3],
    /// The grains, in file order (velocities and angular velocities zero when the file has no
    /// `Velocities` section; forces zero).
    pub particles: Particles,
}

/// Volume of a sphere of radius `r` (cm^3).
fn sphere_volume(r: f64) -> f64 {
    4.0 * PI / 3.0 * r * r * r
}

/// The text of a data file for `particles` in the box `lo`..`hi` (cm). The density column is
/// each grain's mass over its volume, so that `read_data` gives back the masses (to an ulp).
pub fn render_data_file(title: &str, lo: [f64; 3], hi: [f64; 3], particles: &Particles) -> String {
    let p = particles;
    let mut s = String::with_capacity(160 * p.len() + 256);
    let title = title.replace('\n', " ");
    let _ = writeln!(s, "{title}\n");
    let _ = writeln!(s, "{} atoms\n1 atom types\n", p.len());
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        let _ = writeln!(s, "{:e} {:e} {axis}lo {axis}hi", lo[k], hi[k]);
    }
    let _ = writeln!(s, "\nAtoms # sphere\n");
    for i in 0..p.len() {
        let r = p.radius[i];
        let x = p.pos[i];
        let _ = writeln!(
            s,
            "{} 1 {:e} {:e} {:e} {:e} {:e}",
            p.id[i],
            2.0 * r,
            p.mass[i] / sphere_volume(r),
            x[0],
            x[1],
            x[2]
        );
    }
    let _ = writeln!(s, "\nVelocities\n");
    for i in 0..p.len() {
        let (v, w) = (p.vel[i], p.omega[i]);
        let _ = writeln!(
            s,
            "{} {:e} {:e} {:e} {:e} {:e} {:e}",
            p.id[i], v[0], v[1], v[2], w[0], w[1], w[2]
        );
    }
    s
}

/// Writes [`render_data_file`] to `path`.
pub fn write_data_file(
    path: &Path,
    title: &str,
    lo: [f64; 3],
    hi: [f64; 3],
    particles: &Particles,
) -> Result<(), DemError> {
    std::fs::write(path, render_data_file(title, lo, hi, particles)).map_err(|source| {
        DemError::Io {
            path: path.display().to_string(),
            source,
        }
    })
}

/// Writes the native lattice fill of `scene` ([`WedgeLayout::fill`], from the scene's seed)
/// in the deck's box, as `wedge.in -var fill_from data` reads it (`fill.data` in a deck
/// folder): both engines then start from the same bed. Returns the number of grains.
pub fn write_wedge_fill(scene: &HopperScene, path: &Path) -> Result<usize, DemError> {
    let layout = WedgeLayout::from_scene(scene)?;
    let p = layout.fill(scene);
    let title = format!(
        "hopper-fit native lattice fill of {} seed {}",
        scene.name, scene.seed
    );
    write_data_file(path, &title, layout.domain.lo, layout.domain.hi, &p)?;
    Ok(p.len())
}

/// Reads a data file written by [`write_data_file`] or by LAMMPS `write_data` (atom style
/// sphere, one atom type or several; image flags ignored).
pub fn read_data_file(path: &Path) -> Result<DataFile, DemError> {
    let text = std::fs::read_to_string(path).map_err(|source| DemError::Io {
        path: path.display().to_string(),
        source,
    })?;
    parse_data_file(&text, &path.display().to_string())
}

/// Parses the text of a data file; `name` is used in error messages (`name:line: ...`).
pub fn parse_data_file(text: &str, name: &str) -> Result<DataFile, DemError> {
    let bad = |line: usize, what: String| DemError::Invalid(format!("{name}:{line}: {what}"));
    let lines: Vec<(usize, &str)> = text
        .lines()
        .enumerate()
        .skip(1) // the title line is free text
        .map(|(k, l)| (k + 1, l.split('#').next().unwrap_or("").trim()))
        .collect();
    let mut n_atoms: Option<usize> = None;
    let mut lo = [f64::NAN; 3];
    let mut hi = [f64::NAN; 3];
    let num = |line: usize, w: &str, what: &str| -> Result<f64, DemError> {
        w.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| bad(line, format!("expected {what}, found `{w}`")))
    };
    let mut k = 0;
    // Header: everything before the first section keyword.
    while k < lines.len() {
        let (ln, l) = lines[k];
        let words: Vec<&str> = l.split_whitespace().collect();
        if words.is_empty() {
            k += 1;
            continue;
        }
        if words.len() == 1 && words[0].chars().next().is_some_and(char::is_alphabetic) {
            break;
        }
        match words.as_slice() {
            [count, "atoms"] => {
                n_atoms = Some(
                    count
                        .parse()
                        .map_err(|_| bad(ln, format!("expected an atom count, found `{count}`")))?,
                )
            }
            [a, b, axis_lo, axis_hi] if axis_lo.ends_with("lo") && axis_hi.ends_with("hi") => {
                let axis = match *axis_lo {
                    "xlo" => 0,
                    "ylo" => 1,
                    "zlo" => 2,
                    _ => return Err(bad(ln, format!("unknown box line `{l}`"))),
                };
                lo[axis] = num(ln, a, "a box bound")?;
                hi[axis] = num(ln, b, "a box bound")?;
            }
            _ => {} // atom types, tilt factors, ...: not needed here
        }
        k += 1;
    }
    let n = n_atoms.ok_or_else(|| bad(1, "no `N atoms` line in the header".into()))?;
    if lo.iter().chain(&hi).any(|v| v.is_nan()) {
        return Err(bad(
            1,
            "the header lacks one of the xlo xhi, ylo yhi, zlo zhi lines".into(),
        ));
    }
    let mut atoms: Vec<(u64, f64, f64, [f64; 3])> = Vec::with_capacity(n);
    let mut vel: HashMap<u64, ([f64; 3], [f64; 3])> = HashMap::new();
    while k < lines.len() {
        let (ln, l) = lines[k];
        if l.is_empty() {
            k += 1;
            continue;
        }
        let section = l.split_whitespace().next().unwrap_or("");
        k += 1;
        // Section body: the next n non-blank lines.
        let mut body = Vec::with_capacity(n);
        while body.len() < n && k < lines.len() {
            let l = lines[k].1;
            if l.starts_with(char::is_alphabetic) {
                break; // the next section: this one is short
            }
            if !l.is_empty() {
                body.push(lines[k]);
            }
            k += 1;
        }
        if body.len() < n {
            return Err(bad(
                ln,
                format!(
                    "section {section} has {} lines, the header says {n} atoms",
                    body.len()
                ),
            ));
        }
        match section {
            "Atoms" => {
                for (bl, row) in body {
                    let w: Vec<&str> = row.split_whitespace().collect();
                    if w.len() != 7 && w.len() != 10 {
                        return Err(bad(
                            bl,
                            format!(
                                "expected `id type diameter density x y z [ix iy iz]` \
                                 (atom style sphere), found {} fields",
                                w.len()
                            ),
                        ));
                    }
                    let id: u64 = w[0]
                        .parse()
                        .map_err(|_| bad(bl, format!("expected an atom id, found `{}`", w[0])))?;
                    let d = num(bl, w[2], "a diameter")?;
                    let rho = num(bl, w[3], "a density")?;
                    if d <= 0.0 || rho <= 0.0 {
                        return Err(bad(
                            bl,
                            format!("diameter {d} and density {rho} must be positive"),
                        ));
                    }
                    let x = [
                        num(bl, w[4], "x")?,
                        num(bl, w[5], "y")?,
                        num(bl, w[6], "z")?,
                    ];
                    atoms.push((id, d, rho, x));
                }
            }
            "Velocities" => {
                for (bl, row) in body {
                    let w: Vec<&str> = row.split_whitespace().collect();
                    if w.len() != 7 {
                        return Err(bad(
                            bl,
                            format!(
                                "expected `id vx vy vz omegax omegay omegaz`, found {} fields",
                                w.len()
                            ),
                        ));
                    }
                    let id: u64 = w[0]
                        .parse()
                        .map_err(|_| bad(bl, format!("expected an atom id, found `{}`", w[0])))?;
                    let mut f = [0.0; 6];
                    for (c, slot) in f.iter_mut().enumerate() {
                        *slot = num(bl, w[c + 1], "a velocity component")?;
                    }
                    vel.insert(id, ([f[0], f[1], f[2]], [f[3], f[4], f[5]]));
                }
            }
            other => {
                return Err(bad(
                    ln,
                    format!("unsupported section `{other}` (expected Atoms or Velocities)"),
                ));
            }
        }
    }
    if atoms.len() != n {
        return Err(bad(1, format!("no Atoms section with {n} atoms")));
    }
    let mut p = Particles::default();
    let mut seen = std::collections::HashSet::with_capacity(n);
    for (id, d, rho, x) in atoms {
        if !seen.insert(id) {
            return Err(DemError::Invalid(format!(
                "{name}: atom id {id} appears twice"
            )));
        }
        let r = 0.5 * d;
        let (v, w) = vel.get(&id).copied().unwrap_or(([0.0; 3], [0.0; 3]));
        p.push(id, x, v, r, rho * sphere_volume(r));
        *p.omega.last_mut().expect("just pushed") = w;
    }
    Ok(DataFile {
        lo,
        hi,
        particles: p,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Particles {
        let mut p = Particles::default();
        p.push(7, [0.1, 0.2, 1.0 / 3.0], [1e-3, -2.5, 0.0], 0.0475, 1.1e-3);
        p.push(
            3,
            [-0.7, 0.45, 2.0f64.sqrt()],
            [0.0, 0.1, 1e-17],
            0.052,
            1.4e-3,
        );
        p.omega[1] = [3.0, -4.0, 1e-5];
        p
    }

    #[test]
    fn round_trip_is_exact_for_positions_velocities_and_radii() {
        let p = sample();
        let text = render_data_file("test", [-1.0, 0.0, 0.5], [1.0, 0.5, 3.0], &p);
        let back = parse_data_file(&text, "mem").unwrap();
        assert_eq!(back.lo, [-1.0, 0.0, 0.5]);
        assert_eq!(back.hi, [1.0, 0.5, 3.0]);
        let q = &back.particles;
        assert_eq!(q.id, p.id);
        assert_eq!(q.pos, p.pos);
        assert_eq!(q.vel, p.vel);
        assert_eq!(q.omega, p.omega);
        assert_eq!(q.radius, p.radius);
        for (a, b) in q.mass.iter().zip(&p.mass) {
            assert!((a / b - 1.0).abs() < 1e-15, "{a} vs {b}");
        }
    }

    #[test]
    fn the_wedge_fill_reads_back_as_the_native_fill() {
        let scene = crate::scene::system("S2")
            .unwrap()
            .at_scale(crate::scene::Scale::Tiny);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("fill.data");
        let n = write_wedge_fill(&scene, &path).unwrap();
        let back = read_data_file(&path).unwrap();
        let fill = WedgeLayout::from_scene(&scene).unwrap().fill(&scene);
        assert_eq!(n, fill.len());
        assert_eq!(back.particles.pos, fill.pos);
        assert_eq!(back.particles.vel, fill.vel);
        assert_eq!(back.particles.radius, fill.radius);
    }

    #[test]
    fn bad_input_is_named_with_its_line() {
        let p = sample();
        let text = render_data_file("t", [-1.0, 0.0, 0.5], [1.0, 0.5, 3.0], &p);
        let broken = text.replacen("0.0475", "fat", 1).replace("9.5e-2", "fat");
        let err = parse_data_file(&broken, "cfg.data")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("cfg.data:") && err.contains("diameter"),
            "{err}"
        );
        let short = text.replace("2 atoms", "3 atoms");
        let err = parse_data_file(&short, "cfg.data").unwrap_err().to_string();
        assert!(err.contains("3 atoms"), "{err}");
        let no_box: String = text
            .lines()
            .filter(|l| !l.contains("ylo"))
            .collect::<Vec<_>>()
            .join("\n");
        let err = parse_data_file(&no_box, "cfg.data")
            .unwrap_err()
            .to_string();
        assert!(err.contains("ylo yhi"), "{err}");
    }
}
