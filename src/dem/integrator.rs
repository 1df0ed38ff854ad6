//! Velocity Verlet for spheres, as LAMMPS `fix nve/sphere`: a half kick of v and omega with
//! the old force and torque and a drift of x ([`initial_integrate`]), the force evaluation,
//! then a second half kick ([`final_integrate`]). Moment of inertia I = 0.4 m R^2. Fixed
//! grains are not integrated (they are outside the deck's `nve/sphere` group).

use rayon::prelude::*;

use super::state::{Particles, SPHERE_INERTIA, add_scaled, dot};

/// Grains per parallel chunk of the integrator.
const CHUNK: usize = 512;

/// What a half kick of `fix nve/sphere` reads: dt/2, the forces, torques, masses and radii.
#[derive(Clone, Copy)]
struct HalfKick<'a> {
    dtf: f64,
    force: &'a [[f64; 3]],
    torque: &'a [[f64; 3]],
    mass: &'a [f64],
    radius: &'a [f64],
}

/// v += dt/2 F/m and omega += dt/2 T/I of grain `i` (I = 0.4 m R^2).
#[inline(always)]
fn kick(v: &mut [f64; 3], w: &mut [f64; 3], h: HalfKick<'_>, i: usize) {
    let (m, r) = (h.mass[i], h.radius[i]);
    add_scaled(v, h.dtf / m, h.force[i]);
    add_scaled(w, h.dtf / SPHERE_INERTIA / (r * r * m), h.torque[i]);
}

/// Half kick with the current force/torque and a full drift; returns the largest squared
/// displacement (cm^2) from each of the two reference positions `since` (the Verlet list's
/// build and the near list's refresh), for their skin checks.
pub fn initial_integrate(p: &mut Particles, dt: f64, since: [&[[f64; 3]]; 2]) -> [f64; 2] {
    let n = p.len();
    let half = HalfKick {
        dtf: 0.5 * dt,
        force: &p.force[..n],
        torque: &p.torque[..n],
        mass: &p.mass[..n],
        radius: &p.radius[..n],
    };
    let fixed = &p.fixed[..n];
    let since = since.map(|x| &x[..n]);
    p.pos
        .par_chunks_mut(CHUNK)
        .zip(p.vel.par_chunks_mut(CHUNK))
        .zip(p.omega.par_chunks_mut(CHUNK))
        .enumerate()
        .map(|(c, ((x, v), w))| {
            let base = c * CHUNK;
            let len = x.len().min(v.len()).min(w.len());
            let mut d2_max = [0.0f64; 2];
            for k in 0..len {
                let i = base + k;
                if fixed[i] {
                    continue;
                }
                kick(&mut v[k], &mut w[k], half, i);
                add_scaled(&mut x[k], dt, v[k]);
                for (m, x0) in d2_max.iter_mut().zip(since) {
                    let x0 = x0[i];
                    let d = [x[k][0] - x0[0], x[k][1] - x0[1], x[k][2] - x0[2]];
                    *m = m.max(dot(d, d));
                }
            }
            d2_max
        })
        .reduce(|| [0.0; 2], |a, b| [a[0].max(b[0]), a[1].max(b[1])])
}

/// Second half kick with the new force and torque.
pub fn final_integrate(p: &mut Particles, dt: f64) {
    let n = p.len();
    let half = HalfKick {
        dtf: 0.5 * dt,
        force: &p.force[..n],
        torque: &p.torque[..n],
        mass: &p.mass[..n],
        radius: &p.radius[..n],
    };
    let fixed = &p.fixed[..n];
    p.vel
        .par_chunks_mut(CHUNK)
        .zip(p.omega.par_chunks_mut(CHUNK))
        .enumerate()
        .for_each(|(c, (v, w))| {
            let base = c * CHUNK;
            let len = v.len().min(w.len());
            for k in 0..len {
                let i = base + k;
                if fixed[i] {
                    continue;
                }
                kick(&mut v[k], &mut w[k], half, i);
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_force_is_integrated_exactly() {
        let mut p = Particles::default();
        p.push(1, [0.0; 3], [1.0, 0.0, 0.0], 0.05, 2.0);
        let x0 = p.pos.clone();
        let dt = 1e-3;
        for _ in 0..1000 {
            p.force[0] = [0.0, 0.0, -4.0];
            initial_integrate(&mut p, dt, [&x0, &x0]);
            p.force[0] = [0.0, 0.0, -4.0];
            final_integrate(&mut p, dt);
        }
        // z = -a t^2 / 2 with a = 2, t = 1; x = t.
        assert!((p.pos[0][2] + 1.0).abs() < 1e-9, "{:?}", p.pos[0]);
        assert!((p.pos[0][0] - 1.0).abs() < 1e-9);
        assert!((p.vel[0][2] + 2.0).abs() < 1e-9);
    }
}
