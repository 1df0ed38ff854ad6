//! Velocity Verlet for spheres, as LAMMPS `fix nve/sphere`: a half kick of v and omega with
//! the old force and torque and a drift of x ([`initial_integrate`]), the force evaluation,
//! then a second half kick ([`final_integrate`]). Moment of inertia I = 0.4 m R^2.

use rayon::prelude::*;

use super::state::{Particles, SPHERE_INERTIA, add_scaled, dot};

/// Half kick with the current force/torque and a full drift; returns the largest squared
/// displacement from `pos_at_build` (cm^2), for the Verlet-skin check.
pub fn initial_integrate(p: &mut Particles, dt: f64, pos_at_build: &[[f64; 3]]) -> f64 {
    let dtf = 0.5 * dt;
    let dtfrot = dtf / SPHERE_INERTIA;
    p.pos
        .par_iter_mut()
        .zip(p.vel.par_iter_mut())
        .zip(p.omega.par_iter_mut())
        .zip(p.force.par_iter().zip(p.torque.par_iter()))
        .zip(p.mass.par_iter().zip(p.radius.par_iter()))
        .zip(pos_at_build.par_iter())
        .with_min_len(512)
        .map(|(((((x, v), w), (f, t)), (&m, &r)), x0)| {
            let dtfm = dtf / m;
            let dtirot = dtfrot / (r * r * m);
            add_scaled(v, dtfm, *f);
            add_scaled(x, dt, *v);
            add_scaled(w, dtirot, *t);
            let d = [x[0] - x0[0], x[1] - x0[1], x[2] - x0[2]];
            dot(d, d)
        })
        .reduce(|| 0.0, f64::max)
}

/// Second half kick with the new force and torque.
pub fn final_integrate(p: &mut Particles, dt: f64) {
    let dtf = 0.5 * dt;
    let dtfrot = dtf / SPHERE_INERTIA;
    p.vel
        .par_iter_mut()
        .zip(p.omega.par_iter_mut())
        .zip(p.force.par_iter().zip(p.torque.par_iter()))
        .zip(p.mass.par_iter().zip(p.radius.par_iter()))
        .with_min_len(512)
        .for_each(|(((v, w), (f, t)), (&m, &r))| {
            let dtfm = dtf / m;
            let dtirot = dtfrot / (r * r * m);
            add_scaled(v, dtfm, *f);
            add_scaled(w, dtirot, *t);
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
            initial_integrate(&mut p, dt, &x0);
            p.force[0] = [0.0, 0.0, -4.0];
            final_integrate(&mut p, dt);
        }
        // z = -a t^2 / 2 with a = 2, t = 1; x = t.
        assert!((p.pos[0][2] + 1.0).abs() < 1e-9, "{:?}", p.pos[0]);
        assert!((p.pos[0][0] - 1.0).abs() < 1e-9);
        assert!((p.vel[0][2] + 2.0).abs() < 1e-9);
    }
}
