//! The particle-particle contact law, computed as LAMMPS `pair_style gran/hooke/history` does
//! (Silbert et al. L3; paper Sec. III): Hookean normal spring with velocity damping on the
//! effective mass, a tangential spring on the accumulated shear displacement, Coulomb cap.
//!
//! With `del = r_i - r_j`, `r = |del|`, `vr = v_i - v_j`:
//! - normal: `F_n = (kn (R_i + R_j - r) / r - m_eff gamma_n (vr . del) / r^2) del`,
//!   `m_eff = m_i m_j / (m_i + m_j)`;
//! - relative surface velocity `vtr = vt - del x (R_i w_i + R_j w_j) / r` (vt: tangential part
//!   of vr);
//! - history: `s += vtr dt`, then the component of `s` along `del` is removed;
//! - tangential: `F_t = -(kt s + m_eff gamma_t vtr)`; if `|F_t| > mu_p |F_n|`, both `F_t` and
//!   `s` are scaled so that `|F_t| = mu_p |F_n|` (sliding);
//! - torque on i: `-R_i (del x F_t) / r`, on j: `-R_j (del x F_t) / r` (the same sign: both
//!   grains are spun the same way by the tangential pair force).

use pulp::Simd;

use super::lanes::{Lanes, dot};
use crate::scene::ContactParams;

/// Below `SLIDE_GUARD * fn_cap^2`, `|F_t|^2` is certainly below the Coulomb cap even after
/// rounding of the squares, so the square root of the sliding test can be skipped.
const SLIDE_GUARD: f64 = 1.0 - 1e-12;

/// Parameters of the pair law in the form the force loop uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairLaw {
    /// Normal stiffness (dyn/cm).
    pub kn: f64,
    /// Tangential stiffness (dyn/cm).
    pub kt: f64,
    /// Normal damping (1/s).
    pub gamma_n: f64,
    /// Tangential damping (1/s; L3: 0).
    pub gamma_t: f64,
    /// Friction coefficient.
    pub mu_p: f64,
    /// Time step (s), for the history increment.
    pub dt: f64,
}

/// Forces of one contact on particle i (dyn) and the torque lever used for both grains.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PairForce {
    /// Normal force on i (dyn).
    pub normal: [f64; 3],
    /// Tangential force on i (dyn).
    pub tangential: [f64; 3],
    /// `(del x F_t) / r` (dyn); the torque on i is `-R_i` times this, on j `-R_j` times this.
    pub torque_lever: [f64; 3],
}

/// One contact as `compute pair/local` + `property/local` report it (dump local columns
/// `c_cp[1] c_cp[2] c_cf[1..10]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactRecord {
    /// Id of particle i.
    pub id_i: u64,
    /// Id of particle j.
    pub id_j: u64,
    /// Centre distance (cm).
    pub dist: f64,
    /// Branch vector r_i - r_j (cm), minimum image.
    pub branch: [f64; 3],
    /// Normal force on i (dyn).
    pub normal: [f64; 3],
    /// Tangential force on i (dyn).
    pub tangential: [f64; 3],
}

impl PairLaw {
    /// The law of a scene's contact parameters with time step `dt` (s).
    pub fn new(c: &ContactParams, dt: f64) -> Self {
        Self {
            kn: c.kn,
            kt: c.kt,
            gamma_n: c.gamma_n,
            gamma_t: c.gamma_t,
            mu_p: c.mu_p,
            dt,
        }
    }

    /// True when the tangential force can be non-zero, so history must be stored. With
    /// mu_p = 0 LAMMPS rescales the tangential force to zero every step; skipping it is exact.
    pub fn needs_history(&self) -> bool {
        self.mu_p > 0.0
    }

    /// Force of a touching pair (`rsq < (R_i + R_j)^2`). `shear` is the pair's history seen
    /// from i; it is advanced (increment, rotation, Coulomb rescale) when `update` is true, as
    /// in a force evaluation, and only read when false, as in `compute pair/local`.
    ///
    /// One lane of [`Self::force_lanes`]: the engine's force pass runs the same code on several
    /// contacts at once and gets the same bits.
    #[allow(clippy::too_many_arguments)]
    pub fn force(
        &self,
        del: [f64; 3],
        rsq: f64,
        radi: f64,
        radj: f64,
        vr: [f64; 3],
        omega_i: [f64; 3],
        omega_j: [f64; 3],
        meff: f64,
        shear: Option<&mut [f64; 3]>,
        update: bool,
    ) -> PairForce {
        let s = pulp::Scalar::new();
        let v = |x: [f64; 3]| x.map(|c| Lanes(s, c));
        let input = ContactLanes {
            del: v(del),
            rsq: Lanes(s, rsq),
            radi: Lanes(s, radi),
            radj: Lanes(s, radj),
            vr: v(vr),
            omega_i: v(omega_i),
            omega_j: v(omega_j),
            meff: Lanes(s, meff),
            shear: v(shear.as_deref().copied().unwrap_or([0.0; 3])),
        };
        let scalar = |x: [Lanes<pulp::Scalar>; 3]| x.map(|c| c.1);
        if let Some(shear) = shear {
            let out = self.force_lanes::<_, true>(s, &input, update);
            if update {
                *shear = scalar(out.shear);
            }
            PairForce {
                normal: scalar(out.normal),
                tangential: scalar(out.tangential),
                torque_lever: scalar(out.torque_lever),
            }
        } else {
            let out = self.force_lanes::<_, false>(s, &input, update);
            PairForce {
                normal: scalar(out.normal),
                ..Default::default()
            }
        }
    }

    /// [`Self::force`] on every lane of `c` at once (`HIST`: the pair has a history, i.e.
    /// mu_p > 0; without it only the normal force is computed and the rest is zero). The
    /// returned `shear` is the advanced history when `update`, else the input's.
    #[inline(always)]
    pub fn force_lanes<S: Simd, const HIST: bool>(
        &self,
        simd: S,
        c: &ContactLanes<S>,
        update: bool,
    ) -> PairForceLanes<S> {
        let k = |x: f64| Lanes::splat(simd, x);
        let zero = k(0.0);
        let del = c.del;
        let r = c.rsq.sqrt();
        let rinv = k(1.0) / r;
        let rsqinv = rinv * rinv;
        let vnnr = dot(c.vr, del);
        let damp = c.meff * k(self.gamma_n) * vnnr * rsqinv;
        let ccel = k(self.kn) * (c.radi + c.radj - r) * rinv - damp;
        let normal = [del[0] * ccel, del[1] * ccel, del[2] * ccel];
        if !HIST {
            return PairForceLanes {
                normal,
                tangential: [zero; 3],
                torque_lever: [zero; 3],
                shear: c.shear,
            };
        }
        let vn = [
            del[0] * vnnr * rsqinv,
            del[1] * vnnr * rsqinv,
            del[2] * vnnr * rsqinv,
        ];
        let vt = [c.vr[0] - vn[0], c.vr[1] - vn[1], c.vr[2] - vn[2]];
        let (wi, wj) = (c.omega_i, c.omega_j);
        let wr = [
            (c.radi * wi[0] + c.radj * wj[0]) * rinv,
            (c.radi * wi[1] + c.radj * wj[1]) * rinv,
            (c.radi * wi[2] + c.radj * wj[2]) * rinv,
        ];
        let vtr = [
            vt[0] - (del[2] * wr[1] - del[1] * wr[2]),
            vt[1] - (del[0] * wr[2] - del[2] * wr[0]),
            vt[2] - (del[1] * wr[0] - del[0] * wr[1]),
        ];
        let mut s = c.shear;
        if update {
            let dt = k(self.dt);
            s = [s[0] + vtr[0] * dt, s[1] + vtr[1] * dt, s[2] + vtr[2] * dt];
        }
        // Keep the shear displacement in the tangent plane as the contact rotates.
        let rsht = dot(s, del) * rsqinv;
        // |s| before the projection, needed only when sliding (LAMMPS `shrmag`).
        let s_before = s;
        if update {
            s = [
                s[0] - rsht * del[0],
                s[1] - rsht * del[1],
                s[2] - rsht * del[2],
            ];
        }
        let (kt, mgt) = (k(self.kt), c.meff * k(self.gamma_t));
        let mut fs = [
            -(kt * s[0] + mgt * vtr[0]),
            -(kt * s[1] + mgt * vtr[1]),
            -(kt * s[2] + mgt * vtr[2]),
        ];
        let fs_sq = dot(fs, fs);
        let fn_cap = k(self.mu_p) * (ccel * r).abs();
        // `sqrt(fs_sq) > fn_cap` decides sliding, as in LAMMPS; below the guard it is
        // certainly false, so the square roots are taken only when some lane is near the cap.
        let near_cap = fs_sq.gt(fn_cap * fn_cap * k(SLIDE_GUARD));
        if near_cap.any() {
            let fs_mag = fs_sq.sqrt();
            let sliding = near_cap & fs_mag.gt(fn_cap);
            if sliding.any() {
                let shrmag = dot(s_before, s_before).sqrt();
                let no_shear = shrmag.eq(zero);
                let rescaled = sliding.and_not(no_shear);
                let ratio = fn_cap / fs_mag;
                if update {
                    for a in 0..3 {
                        let visc = mgt * vtr[a] / kt;
                        s[a] = rescaled.select(ratio * (s[a] + visc) - visc, s[a]);
                    }
                }
                let zeroed = sliding & no_shear;
                for f in &mut fs {
                    *f = zeroed.select(zero, rescaled.select(*f * ratio, *f));
                }
            }
        }
        let torque_lever = [
            rinv * (del[1] * fs[2] - del[2] * fs[1]),
            rinv * (del[2] * fs[0] - del[0] * fs[2]),
            rinv * (del[0] * fs[1] - del[1] * fs[0]),
        ];
        PairForceLanes {
            normal,
            tangential: fs,
            torque_lever,
            shear: s,
        }
    }
}

/// The inputs of [`PairLaw::force_lanes`], one contact per lane: the arguments of
/// [`PairLaw::force`].
#[derive(Debug, Clone, Copy)]
pub struct ContactLanes<S: Simd> {
    /// Branch vector r_i - r_j (cm).
    pub del: [Lanes<S>; 3],
    /// |del|^2 (cm^2).
    pub rsq: Lanes<S>,
    /// Radius of i (cm).
    pub radi: Lanes<S>,
    /// Radius of j (cm).
    pub radj: Lanes<S>,
    /// Relative velocity v_i - v_j (cm/s).
    pub vr: [Lanes<S>; 3],
    /// Angular velocity of i (1/s).
    pub omega_i: [Lanes<S>; 3],
    /// Angular velocity of j (1/s).
    pub omega_j: [Lanes<S>; 3],
    /// Effective mass (g).
    pub meff: Lanes<S>,
    /// Tangential history seen from i (cm).
    pub shear: [Lanes<S>; 3],
}

/// The outputs of [`PairLaw::force_lanes`], one contact per lane.
#[derive(Debug, Clone, Copy)]
pub struct PairForceLanes<S: Simd> {
    /// Normal force on i (dyn).
    pub normal: [Lanes<S>; 3],
    /// Tangential force on i (dyn).
    pub tangential: [Lanes<S>; 3],
    /// `(del x F_t) / r` (dyn).
    pub torque_lever: [Lanes<S>; 3],
    /// History after the step (cm).
    pub shear: [Lanes<S>; 3],
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law(mu_p: f64) -> PairLaw {
        PairLaw {
            kn: 2.568e6,
            kt: 2.0 / 7.0 * 2.568e6,
            gamma_n: 4952.0,
            gamma_t: 0.0,
            mu_p,
            dt: 1e-6,
        }
    }

    #[test]
    fn static_overlap_gives_kn_delta_along_the_branch() {
        let f = law(0.5).force(
            [0.0, 0.0, 0.099],
            0.099f64.powi(2),
            0.05,
            0.05,
            [0.0; 3],
            [0.0; 3],
            [0.0; 3],
            1e-3,
            Some(&mut [0.0; 3]),
            true,
        );
        assert!(
            (f.normal[2] - 2.568e6 * 0.001).abs() < 1e-6,
            "{:?}",
            f.normal
        );
        assert_eq!(f.tangential, [0.0; 3]);
    }

    #[test]
    fn swapping_i_and_j_negates_force_and_history_exactly() {
        let l = law(0.5);
        let del = [0.013, -0.02, 0.09];
        let rsq = del.iter().map(|d| d * d).sum::<f64>();
        let (mut s_ij, mut s_ji) = ([1e-5, 2e-6, -3e-6], [-1e-5, -2e-6, 3e-6]);
        let (wi, wj) = ([3.0, -1.0, 2.0], [0.5, 4.0, -7.0]);
        let vr = [1.2, -0.3, 0.7];
        for _ in 0..5 {
            let a = l.force(
                del,
                rsq,
                0.05,
                0.052,
                vr,
                wi,
                wj,
                1e-3,
                Some(&mut s_ij),
                true,
            );
            let nd = [-del[0], -del[1], -del[2]];
            let nv = [-vr[0], -vr[1], -vr[2]];
            let b = l.force(
                nd,
                rsq,
                0.052,
                0.05,
                nv,
                wj,
                wi,
                1e-3,
                Some(&mut s_ji),
                true,
            );
            for k in 0..3 {
                assert_eq!(a.normal[k], -b.normal[k]);
                assert_eq!(a.tangential[k], -b.tangential[k]);
                assert_eq!(a.torque_lever[k], b.torque_lever[k]);
                assert_eq!(s_ij[k], -s_ji[k]);
            }
        }
    }
}
