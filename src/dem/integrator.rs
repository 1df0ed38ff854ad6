//! Velocity Verlet for spheres, as LAMMPS `fix nve/sphere`: a half kick of v and omega with
//! the old force and torque and a drift of x ([`initial_integrate`]), the force evaluation,
//! then a second half kick ([`final_integrate`]). Moment of inertia I = 0.4 m R^2. Fixed
//! grains are not integrated (they are outside the deck's `nve/sphere` group).

use rayon::prelude::*;

use super::pass_latch::PassLatch;
use super::state::{Particles, SPHERE_INERTIA, add_scaled, dot};

/// Grains per parallel chunk of the passes over the grains (the half kicks and the drift here,
/// the engine's pass after the pair forces): each grain's sums there are its own, and chunks
/// this fine let a second worker that wakes late still take a share.
pub const GRAIN_CHUNK: usize = 256;

/// A grain's half-kick factors (dt/2) / m (s/g) and (dt/2) / I (s/(g cm^2)), I = 0.4 m R^2:
/// what `fix nve/sphere` multiplies the force and the torque by. They change only with dt,
/// the mass and the radius, so an engine computes them once per grain order rather than
/// dividing twice per grain and half kick; the same expressions, so the same bits.
pub type KickFactors = [f64; 2];

/// The [`KickFactors`] of every grain of `p` for time step `dt` (s), in the particles' order.
pub fn kick_factors(p: &Particles, dt: f64) -> Vec<KickFactors> {
    let dtf = 0.5 * dt;
    p.mass
        .iter()
        .zip(&p.radius)
        .map(|(&m, &r)| [dtf / m, dtf / SPHERE_INERTIA / (r * r * m)])
        .collect()
}

/// One grain's half kick of `fix nve/sphere`: v += (dt/2) F / m (cm/s) and
/// omega += (dt/2) T / I (1/s), with its factors `k` ([`kick_factors`]), force `f` (dyn) and
/// torque `t` (dyn cm). The engine's force pass ends with it for each grain whose force is
/// complete ([`final_integrate`] is the same kick as a pass of its own).
#[inline(always)]
pub fn half_kick(k: KickFactors, f: [f64; 3], t: [f64; 3], v: &mut [f64; 3], w: &mut [f64; 3]) {
    add_scaled(v, k[0], f);
    add_scaled(w, k[1], t);
}

/// Half kick with the current force/torque and a full drift over `dt` (s), with the grains'
/// factors `kick` ([`kick_factors`] of `p` and `dt`); returns the largest squared
/// displacement (cm^2) from each of the two reference positions `since` (the Verlet list's
/// build and the near list's refresh), for their skin checks.
pub fn initial_integrate(
    p: &mut Particles,
    dt: f64,
    kick: &[KickFactors],
    since: [&[[f64; 3]]; 2],
) -> [f64; 2] {
    let n = p.len();
    let (force, torque, fixed) = (&p.force[..n], &p.torque[..n], &p.fixed[..n]);
    let kick = &kick[..n];
    let since = since.map(|x| &x[..n]);
    let latch = PassLatch::new(n.div_ceil(GRAIN_CHUNK));
    p.pos[..n]
        .par_chunks_mut(GRAIN_CHUNK)
        .zip(p.vel[..n].par_chunks_mut(GRAIN_CHUNK))
        .zip(p.omega[..n].par_chunks_mut(GRAIN_CHUNK))
        .enumerate()
        .map(|(c, ((x, v), w))| {
            // Every array of the chunk zipped rather than indexed: no bounds check per grain.
            let grains = c * GRAIN_CHUNK..(c * GRAIN_CHUNK + x.len()).min(n);
            let state = x.iter_mut().zip(v.iter_mut().zip(w.iter_mut()));
            let loads = force[grains.clone()].iter().zip(&torque[grains.clone()]);
            let own = kick[grains.clone()].iter().zip(&fixed[grains.clone()]);
            let refs = since[0][grains.clone()].iter().zip(&since[1][grains]);
            let mut d2_max = [0.0f64; 2];
            for (((x, (v, w)), (f, t)), ((k, &frozen), (x0, x1))) in
                state.zip(loads).zip(own.zip(refs))
            {
                if frozen {
                    continue;
                }
                half_kick(*k, *f, *t, v, w);
                add_scaled(x, dt, *v);
                for (m, x0) in d2_max.iter_mut().zip([x0, x1]) {
                    let d = [x[0] - x0[0], x[1] - x0[1], x[2] - x0[2]];
                    *m = m.max(dot(d, d));
                }
            }
            latch.finish(c);
            d2_max
        })
        .reduce(|| [0.0; 2], |a, b| [a[0].max(b[0]), a[1].max(b[1])])
}

/// Second half kick with the new force and torque, over `dt` (s).
pub fn final_integrate(p: &mut Particles, dt: f64) {
    let n = p.len();
    let kick = kick_factors(p, dt);
    let (force, torque, fixed) = (&p.force[..n], &p.torque[..n], &p.fixed[..n]);
    p.vel
        .par_chunks_mut(GRAIN_CHUNK)
        .zip(p.omega.par_chunks_mut(GRAIN_CHUNK))
        .enumerate()
        .for_each(|(c, (v, w))| {
            let base = c * GRAIN_CHUNK;
            let len = v.len().min(w.len());
            for k in 0..len {
                let i = base + k;
                if !fixed[i] {
                    half_kick(kick[i], force[i], torque[i], &mut v[k], &mut w[k]);
                }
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
        let kick = kick_factors(&p, dt);
        for _ in 0..1000 {
            p.force[0] = [0.0, 0.0, -4.0];
            initial_integrate(&mut p, dt, &kick, [&x0, &x0]);
            p.force[0] = [0.0, 0.0, -4.0];
            final_integrate(&mut p, dt);
        }
        // z = -a t^2 / 2 with a = 2, t = 1; x = t.
        assert!((p.pos[0][2] + 1.0).abs() < 1e-9, "{:?}", p.pos[0]);
        assert!((p.pos[0][0] - 1.0).abs() < 1e-9);
        assert!((p.vel[0][2] + 2.0).abs() < 1e-9);
    }
}
