//! Particle state as a structure of arrays (one vector per quantity), as `atom_style sphere`.

use std::f64::consts::PI;

/// Moment of inertia factor of a solid sphere, I = 0.4 m r^2 (LAMMPS `fix nve/sphere`).
pub const SPHERE_INERTIA: f64 = 0.4;

/// The grains of a run. Every vector has one entry per particle; the engine reorders them
/// (spatial sort at each neighbour rebuild), so a particle is known by its `id`, not its index.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Particles {
    /// Atom ids (1-based, unique, never reused after a deletion).
    pub id: Vec<u64>,
    /// Radius (cm).
    pub radius: Vec<f64>,
    /// Mass (g).
    pub mass: Vec<f64>,
    /// Position (cm).
    pub pos: Vec<[f64; 3]>,
    /// Velocity (cm/s).
    pub vel: Vec<[f64; 3]>,
    /// Angular velocity (rad/s).
    pub omega: Vec<[f64; 3]>,
    /// Force of the last evaluation (dyn).
    pub force: Vec<[f64; 3]>,
    /// Torque of the last evaluation (dyn cm).
    pub torque: Vec<[f64; 3]>,
    /// Fixed grains (the rough base of the inclined plane, LAMMPS `fix freeze`): never move,
    /// feel no gravity, and a pair with one of them has m_eff = mass of the other.
    pub fixed: Vec<bool>,
    /// Tangential history of each grain against each frictional wall (cm), `wall_slots`
    /// entries per grain in the grain's order (LAMMPS's `fix wall/gran` keeps it per atom
    /// too); empty without wall friction.
    pub wall_shear: Vec<[f64; 3]>,
    /// Entries of `wall_shear` per grain: the number of frictional walls.
    pub wall_slots: usize,
}

impl Particles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Adds a particle at rest of radius `radius` (cm) and density `rho` (g/cm^3).
    pub fn push_sphere(&mut self, id: u64, pos: [f64; 3], radius: f64, rho: f64) {
        self.push(
            id,
            pos,
            [0.0; 3],
            radius,
            rho * 4.0 / 3.0 * PI * radius.powi(3),
        );
    }

    /// Adds a particle with an explicit velocity (cm/s) and mass (g).
    pub fn push(&mut self, id: u64, pos: [f64; 3], vel: [f64; 3], radius: f64, mass: f64) {
        self.id.push(id);
        self.radius.push(radius);
        self.mass.push(mass);
        self.pos.push(pos);
        self.vel.push(vel);
        self.omega.push([0.0; 3]);
        self.force.push([0.0; 3]);
        self.torque.push([0.0; 3]);
        self.fixed.push(false);
        self.wall_shear
            .extend(std::iter::repeat_n([0.0; 3], self.wall_slots));
    }

    /// Gives every grain `slots` wall histories, all zero (the engine's frictional walls).
    pub fn set_wall_slots(&mut self, slots: usize) {
        self.wall_slots = slots;
        self.wall_shear = vec![[0.0; 3]; slots * self.len()];
    }

    /// True when some grain is fixed.
    pub fn any_fixed(&self) -> bool {
        self.fixed.iter().any(|&f| f)
    }

    /// Largest radius (cm), 0 when empty.
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().copied().fold(0.0, f64::max)
    }

    /// Smallest mass (g), infinite when empty.
    pub fn min_mass(&self) -> f64 {
        self.mass.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Translational plus rotational kinetic energy (erg).
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.len())
            .map(|i| {
                let v = self.vel[i];
                let w = self.omega[i];
                let inertia = SPHERE_INERTIA * self.mass[i] * self.radius[i].powi(2);
                0.5 * self.mass[i] * dot(v, v) + 0.5 * inertia * dot(w, w)
            })
            .sum()
    }

    /// Keeps the particles whose `keep[i]` is true, in order.
    pub fn retain(&mut self, keep: &[bool]) {
        fn filter<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
            let mut k = keep.iter();
            v.retain(|_| *k.next().unwrap_or(&false));
        }
        filter(&mut self.id, keep);
        filter(&mut self.radius, keep);
        filter(&mut self.mass, keep);
        filter(&mut self.pos, keep);
        filter(&mut self.vel, keep);
        filter(&mut self.omega, keep);
        filter(&mut self.force, keep);
        filter(&mut self.torque, keep);
        filter(&mut self.fixed, keep);
        let slots = self.wall_slots;
        if slots > 0 {
            let mut k = 0;
            self.wall_shear.retain(|_| {
                k += 1;
                keep.get((k - 1) / slots).copied().unwrap_or(false)
            });
        }
    }

    /// Reorders the particles so that new index `k` holds old particle `order[k]`.
    pub fn permute(&mut self, order: &[usize]) {
        fn apply<T: Copy>(v: &mut Vec<T>, order: &[usize]) {
            *v = order.iter().map(|&o| v[o]).collect();
        }
        apply(&mut self.id, order);
        apply(&mut self.radius, order);
        apply(&mut self.mass, order);
        apply(&mut self.pos, order);
        apply(&mut self.vel, order);
        apply(&mut self.omega, order);
        apply(&mut self.force, order);
        apply(&mut self.torque, order);
        apply(&mut self.fixed, order);
        let slots = self.wall_slots;
        if slots > 0 {
            self.wall_shear = order
                .iter()
                .flat_map(|&o| self.wall_shear[o * slots..(o + 1) * slots].iter().copied())
                .collect();
        }
    }
}

/// `y += s a`, componentwise (written out: a loop over three is not unrolled in the dev
/// profile's debug-assertion build).
#[inline(always)]
pub(crate) fn add_scaled(y: &mut [f64; 3], s: f64, a: [f64; 3]) {
    y[0] += s * a[0];
    y[1] += s * a[1];
    y[2] += s * a[2];
}

/// `y -= s a`, componentwise.
#[inline(always)]
pub(crate) fn sub_scaled(y: &mut [f64; 3], s: f64, a: [f64; 3]) {
    y[0] -= s * a[0];
    y[1] -= s * a[1];
    y[2] -= s * a[2];
}

/// `y += a`, componentwise.
#[inline(always)]
pub(crate) fn add_assign(y: &mut [f64; 3], a: [f64; 3]) {
    y[0] += a[0];
    y[1] += a[1];
    y[2] += a[2];
}

/// `y -= a`, componentwise.
#[inline(always)]
pub(crate) fn sub_assign(y: &mut [f64; 3], a: [f64; 3]) {
    y[0] -= a[0];
    y[1] -= a[1];
    y[2] -= a[2];
}

/// Dot product.
#[inline(always)]
pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn retain_and_permute_keep_columns_together() {
        let mut p = Particles::default();
        for k in 0..4 {
            p.push_sphere(k + 1, [k as f64, 0.0, 0.0], 0.05 + 0.01 * k as f64, 2.5);
        }
        p.retain(&[true, false, true, true]);
        assert_eq!(p.id, vec![1, 3, 4]);
        p.permute(&[2, 0, 1]);
        assert_eq!(p.id, vec![4, 1, 3]);
        assert_eq!(p.pos[0][0], 3.0);
        assert!((p.radius[0] - 0.08).abs() < 1e-15);
    }

    #[test]
    fn wall_histories_follow_their_grains() {
        let mut p = Particles::default();
        for k in 0..4 {
            p.push_sphere(k + 1, [k as f64, 0.0, 0.0], 0.05, 2.5);
        }
        p.set_wall_slots(2);
        for (k, s) in p.wall_shear.iter_mut().enumerate() {
            *s = [k as f64, 0.0, 0.0];
        }
        p.retain(&[true, false, true, true]);
        p.permute(&[2, 0, 1]);
        assert_eq!(p.id, vec![4, 1, 3]);
        let first: Vec<f64> = p.wall_shear.iter().map(|s| s[0]).collect();
        assert_eq!(first, vec![6.0, 7.0, 0.0, 1.0, 4.0, 5.0]);
        p.push_sphere(9, [0.0; 3], 0.05, 2.5);
        assert_eq!(p.wall_shear.len(), 8);
    }
}
