//! Coarse-graining of synthetic frames with a known field: a jittered simple-cubic lattice of
//! spheres filling a wedge, velocities v = -A/r e_r plus Gaussian noise, and contact forces
//! built so that sum F (x) r / V equals a prescribed polar stress field. The coarse-grained
//! phi, A, streaming and contact stresses must come back to within the discretisation error
//! stated at each check.
//!
//! The ignored test `throughput_one_thread_and_all` measures particle-frames per second:
//! `cargo test --test cg_synthetic -- --ignored --nocapture`.

use std::f64::consts::PI;

use hopper_fit::analysis::Estimate;
use hopper_fit::cg::{
    Accumulator, Apex, Binning, CgFields, CgOptions, DeriveOptions, FrameRef, GridBins, RadialBins,
    ShearRate, StressSource, accumulate_par,
};
use hopper_fit::fit::{CentralRegion, fit_stress_ratio, fit_velocity_constant};
use hopper_fit::frame::{Contact, ContactFrame, ParticleFrame};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

const A: f64 = 100.0; // cm^2/s
const SIGMA_V: f64 = 5.0; // cm/s, per component
const K: f64 = 2.28;
const RHO_P: f64 = 2.5;
const LAT: f64 = 0.1; // lattice spacing (cm)
const RAD: f64 = 0.04; // particle radius (cm)
const THETA_W_DEG: f64 = 30.0;
const R1: f64 = 1.5;
const R_TOP: f64 = 6.5;
const NY: usize = 5; // L_y = NY * LAT

fn theta_w() -> f64 {
    THETA_W_DEG.to_radians()
}

fn sigma_rr_true(r: f64) -> f64 {
    1000.0 + 100.0 * r
}

/// Prescribed Cartesian stress at (x, z): sigma_rr(r) e_r e_r + k sigma_rr e_t e_t + yy.
fn sigma_cart(x: f64, z: f64) -> [[f64; 3]; 3] {
    let r = x.hypot(z);
    let (s, c) = (x / r, z / r);
    let er = [s, 0.0, c];
    let et = [c, 0.0, -s];
    let srr = sigma_rr_true(r);
    let stt = K * srr;
    let syy = 500.0;
    let mut t = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            t[a][b] = srr * er[a] * er[b] + stt * et[a] * et[b];
        }
    }
    t[1][1] = syy;
    t
}

fn inside(x: f64, z: f64) -> bool {
    let r = x.hypot(z);
    (R1 - 0.2..=R_TOP + 0.2).contains(&r) && x.atan2(z).abs() <= 0.5 * theta_w()
}

/// Parameter t in (0, 1] where the segment a -> b leaves the wedge (b outside).
fn wall_crossing(a: [f64; 2], b: [f64; 2]) -> f64 {
    let h = 0.5 * theta_w();
    let (s, c) = h.sin_cos();
    let mut t_hit: f64 = 1.0;
    for n in [[c, -s], [-c, -s]] {
        let fa = n[0] * a[0] + n[1] * a[1];
        let fb = n[0] * b[0] + n[1] * b[1];
        if fb > 0.0 && fa <= 0.0 {
            t_hit = t_hit.min(fa / (fa - fb));
        }
    }
    t_hit
}

fn gauss(rng: &mut Pcg64) -> f64 {
    // Box-Muller.
    let u1: f64 = rng.random::<f64>().max(1e-300);
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

struct Synthetic {
    frame: ParticleFrame,
    contacts: ContactFrame,
}

/// One realisation: lattice shifted by a random offset, each site jittered by up to
/// +-0.1 LAT, apex at `apex`.
fn make_frame(seed: u64, timestep: u64, apex: [f64; 2]) -> Synthetic {
    let mut rng = Pcg64::seed_from_u64(seed);
    let off = [rng.random::<f64>() * LAT, rng.random::<f64>() * LAT];
    let half = R_TOP * (0.5 * theta_w()).sin() + 0.5;
    let nx = (2.0 * half / LAT) as i64 + 2;
    let nz = ((R_TOP + 0.5) / LAT) as i64 + 2;
    let site = |ix: i64, iy: i64, iz: i64, rng: &mut Pcg64| -> [f64; 3] {
        [
            -half + off[0] + ix as f64 * LAT + 0.1 * LAT * (2.0 * rng.random::<f64>() - 1.0),
            (iy as f64 + 0.5) * LAT + 0.1 * LAT * (2.0 * rng.random::<f64>() - 1.0),
            off[1] + iz as f64 * LAT + 0.1 * LAT * (2.0 * rng.random::<f64>() - 1.0),
        ]
    };
    // All lattice sites with jitter (outside ones are only needed as bond ends).
    let mut pos = std::collections::HashMap::new();
    for ix in 0..nx {
        for iy in 0..NY as i64 {
            for iz in 0..nz {
                pos.insert((ix, iy, iz), site(ix, iy, iz, &mut rng));
            }
        }
    }
    let mut frame = ParticleFrame {
        timestep,
        ..Default::default()
    };
    let mut ids = std::collections::HashMap::new();
    let mut vel = Vec::new();
    let mut keys: Vec<_> = pos.keys().copied().collect();
    keys.sort();
    for key in &keys {
        let p = pos[key];
        if !inside(p[0], p[2]) {
            continue;
        }
        let id = frame.id.len() as u64 + 1;
        ids.insert(*key, id);
        frame.id.push(id);
        frame.pos.push([p[0] + apex[0], p[1], p[2] + apex[1]]);
        let r = p[0].hypot(p[2]);
        let er = [p[0] / r, 0.0, p[2] / r];
        vel.push([
            -A / r * er[0] + SIGMA_V * gauss(&mut rng),
            SIGMA_V * gauss(&mut rng),
            -A / r * er[2] + SIGMA_V * gauss(&mut rng),
        ]);
    }
    let n = frame.id.len();
    frame.vel = Some(vel);
    frame.radius = Some(vec![RAD; n]);
    frame.mass = Some(vec![RHO_P * 4.0 / 3.0 * PI * RAD.powi(3); n]);
    // Bonds i <- j with j = i - e_d; F on i = LAT^2 sigma(mid) e_d, so that the bonds of a
    // volume V sum to V sigma. Bonds leaving the wedge end at the wall, as a wall contact
    // (branch from the contact point to the centre).
    let mut contacts = Vec::new();
    let mut virial = vec![[[0.0f64; 3]; 3]; n];
    for key in &keys {
        let Some(&id_i) = ids.get(key) else { continue };
        let pi = pos[key];
        for d in 0..3 {
            let mut kj = *key;
            match d {
                0 => kj.0 -= 1,
                1 => kj.1 = (kj.1 + NY as i64 - 1) % NY as i64,
                _ => kj.2 -= 1,
            }
            let mut neighbours = vec![(kj, false)];
            // The +e_d neighbour too when it is outside the wedge: that bond ends on the wall
            // seen from i and has no partner inside to list it.
            let mut kp = *key;
            match d {
                0 => kp.0 += 1,
                1 => kp.1 = (kp.1 + 1) % NY as i64,
                _ => kp.2 += 1,
            }
            neighbours.push((kp, true));
            for (kn, plus) in neighbours {
                let Some(&pn) = pos.get(&kn) else { continue };
                let mut pj = pn;
                if d == 1 {
                    // Minimum image across periodic y.
                    let ly = NY as f64 * LAT;
                    pj[1] -= ly * ((pj[1] - pi[1]) / ly).round();
                }
                let j_inside = ids.contains_key(&kn);
                if plus && j_inside {
                    continue; // listed by the other particle
                }
                let (branch, mid, id_j) = if j_inside {
                    (
                        [pi[0] - pj[0], pi[1] - pj[1], pi[2] - pj[2]],
                        [0.5 * (pi[0] + pj[0]), 0.5 * (pi[2] + pj[2])],
                        ids[&kn],
                    )
                } else {
                    let t = wall_crossing([pi[0], pi[2]], [pj[0], pj[2]]);
                    let c = [
                        pi[0] + t * (pj[0] - pi[0]),
                        pi[1] + t * (pj[1] - pi[1]),
                        pi[2] + t * (pj[2] - pi[2]),
                    ];
                    (
                        [pi[0] - c[0], pi[1] - c[1], pi[2] - c[2]],
                        [0.5 * (pi[0] + pj[0]), 0.5 * (pi[2] + pj[2])],
                        0,
                    )
                };
                let s = sigma_cart(mid[0], mid[1]);
                let mut e = [0.0; 3];
                e[d] = if plus { -1.0 } else { 1.0 };
                let f: [f64; 3] = std::array::from_fn(|a| {
                    LAT * LAT * (0..3).map(|b| s[a][b] * e[b]).sum::<f64>()
                });
                contacts.push(Contact {
                    i: id_i,
                    j: id_j,
                    branch,
                    force: f,
                });
                // Per-atom virial: half of a pair to each partner, all of a wall contact to i.
                let share = if j_inside { 0.5 } else { 1.0 };
                let ii = (id_i - 1) as usize;
                for a in 0..3 {
                    for b in 0..3 {
                        virial[ii][a][b] += share * f[a] * branch[b];
                        if j_inside {
                            let jj = (id_j - 1) as usize;
                            virial[jj][a][b] += share * f[a] * branch[b];
                        }
                    }
                }
            }
        }
    }
    // LAMMPS stress/atom: S = -(m v v + W), order xx yy zz xy xz yz (W symmetrised, as
    // LAMMPS's virial of central and tangential forces is accumulated symmetrically).
    let vel = frame.vel.as_ref().unwrap();
    let m = frame.mass.as_ref().unwrap();
    let idx = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];
    for (k, (a, b)) in idx.iter().enumerate() {
        let col: Vec<f64> = (0..n)
            .map(|i| {
                -(m[i] * vel[i][*a] * vel[i][*b] + 0.5 * (virial[i][*a][*b] + virial[i][*b][*a]))
            })
            .collect();
        frame.extra.insert(format!("c_sa[{}]", k + 1), col);
    }
    Synthetic {
        frame,
        contacts: ContactFrame { timestep, contacts },
    }
}

fn radial_bins() -> RadialBins {
    RadialBins::from_exit(R1, R_TOP, LAT, theta_w(), NY as f64 * LAT)
}

fn derive() -> DeriveOptions {
    DeriveOptions {
        d_p: 2.0 * RAD,
        rho_p: RHO_P,
        shear_rate: ShearRate::Measured,
    }
}

fn run<B: Binning + PartialEq>(
    bins: B,
    stress: StressSource,
    frames: &[Synthetic],
    apex: Apex,
) -> CgFields {
    let acc = Accumulator::new(
        bins,
        CgOptions {
            apex,
            stress,
            rho_p: RHO_P,
        },
    );
    let refs: Vec<FrameRef> = frames
        .iter()
        .map(|s| FrameRef {
            particles: &s.frame,
            contacts: Some(&s.contacts),
        })
        .collect();
    accumulate_par(&acc, &refs)
        .unwrap()
        .fields(&derive())
        .unwrap()
}

fn frames(n: usize, apex: [f64; 2]) -> Vec<Synthetic> {
    (0..n as u64)
        .map(|k| make_frame(1000 + k, k * 100, apex))
        .collect()
}

const PHI_TRUE: f64 = 4.0 / 3.0 * PI * RAD * RAD * RAD / (LAT * LAT * LAT);

#[test]
fn radial_profile_recovers_phi_a_and_stresses() {
    let apex = [0.7, -0.3];
    let fr = frames(12, apex);
    let f = run(
        radial_bins(),
        StressSource::Contacts,
        &fr,
        Apex {
            x: apex[0],
            z: apex[1],
        },
    );
    let nb = f.len();
    // phi: each frame's lattice offset is uniform, so the expected count in any region is
    // its volume / LAT^3; the spread is sub-Poisson. Bound each bin by 5 Poisson standard
    // deviations of the total count, sqrt(N) / N, and the mean over bins by 0.5 %.
    let mut mean_rel = 0.0;
    for b in 0..nb {
        let n_total = f.samples[b] * f.frames as f64;
        let rel = f.phi[b] / PHI_TRUE - 1.0;
        assert!(
            rel.abs() < 5.0 / n_total.sqrt(),
            "bin {b} r = {}: phi {} vs {PHI_TRUE}",
            f.r[b],
            f.phi[b]
        );
        mean_rel += rel / nb as f64;
    }
    assert!(mean_rel.abs() < 5e-3, "mean phi error {mean_rel}");
    // v_r: the area average of 1/r over an annular bin is exactly 1/r_centre, so the fit of
    // -A/r must give A within its standard error; the noise SIGMA_V / sqrt(N) per bin sets it.
    let region = CentralRegion::between_boundary_layers(R1, R_TOP, LAT);
    let va = fit_velocity_constant(&f.r, &f.v_r, region).unwrap();
    assert!((va.a - A).abs() < 4.0 * va.a_se && va.a_se < 0.2, "{va:?}");
    assert!(va.r_squared > 0.999, "{va:?}");
    for b in 0..nb {
        assert!(f.v_theta[b].abs() < 5.0 * SIGMA_V / (f.samples[b] * f.frames as f64).sqrt());
    }
    // Streaming stress: isotropic noise gives sigma_s = phi rho_p SIGMA_V^2 on the diagonal
    // (the interpolation of -A/r between centres errs by A dr^2 / (8 r^3) < 0.05 cm/s, whose
    // square is negligible). The sample variance of N values has relative error sqrt(2/N);
    // allow 5 of those per bin and 1 % on the mean over bins.
    let want = PHI_TRUE * RHO_P * SIGMA_V * SIGMA_V;
    let (mut m_rr, mut m_tt, mut var_mean) = (0.0, 0.0, 0.0);
    for b in 0..nb {
        let tol = 5.0 * (2.0 / (f.samples[b] * f.frames as f64)).sqrt()
            + 5.0 / (f.samples[b] * f.frames as f64).sqrt();
        assert!(
            (f.sigma_s_rr[b] / want - 1.0).abs() < tol,
            "bin {b}: sigma_s_rr {} vs {want}",
            f.sigma_s_rr[b]
        );
        assert!(
            (f.sigma_s_tt[b] / want - 1.0).abs() < tol,
            "bin {b}: sigma_s_tt {}",
            f.sigma_s_tt[b]
        );
        assert!(f.sigma_s_rt[b].abs() < tol * want);
        var_mean += 2.0 / (f.samples[b] * f.frames as f64) / (nb * nb) as f64;
        m_rr += f.sigma_s_rr[b] / want / nb as f64;
        m_tt += f.sigma_s_tt[b] / want / nb as f64;
    }
    // The bins' errors are independent, so the mean over bins has standard error
    // sqrt(sum 2/N_b) / n_bins; allow 4 of those.
    let tol_mean = 4.0 * var_mean.sqrt();
    eprintln!("streaming: mean ratios rr {m_rr:.4} tt {m_tt:.4}, tolerance {tol_mean:.4}");
    assert!(
        (m_rr - 1.0).abs() < tol_mean && (m_tt - 1.0).abs() < tol_mean,
        "{m_rr} {m_tt} (tol {tol_mean})"
    );
    // Contact stress: the bonds of a region sum to its volume times sigma up to the lattice
    // jitter (mean zero) and the count fluctuation of bonds, as for phi; sigma_rr is linear in
    // r, whose area average over a bin exceeds r_centre by dr^2 / (12 r) (< 1e-4 relative).
    let mut worst: f64 = 0.0;
    for b in 0..nb {
        let n_total = f.samples[b] * f.frames as f64;
        let tol = 5.0 / n_total.sqrt();
        let srr = sigma_rr_true(f.r[b]);
        let e_rr = f.sigma_c_rr[b] / srr - 1.0;
        let e_tt = f.sigma_c_tt[b] / (K * srr) - 1.0;
        worst = worst.max(e_rr.abs()).max(e_tt.abs());
        assert!(
            e_rr.abs() < tol && e_tt.abs() < tol,
            "bin {b} r = {}: {e_rr} {e_tt} (tol {tol})",
            f.r[b]
        );
        assert!(
            f.sigma_c_rt[b].abs() < tol * srr,
            "bin {b}: sigma_rt {}",
            f.sigma_c_rt[b]
        );
    }
    eprintln!("radial: worst relative contact-stress error {worst:.4}");
    // k from the total stress (streaming is ~1 % of the contact part and isotropic).
    let kf = fit_stress_ratio(&f.r, &f.stress_ratio, region).unwrap();
    assert!(kf.flat, "{kf:?}");
    let k_expected = (K * 1500.0 + want) / (1500.0 + want);
    assert!(
        (kf.k / k_expected - 1.0).abs() < 0.01,
        "{kf:?} vs {k_expected}"
    );
    // Measured shear rate of v_r = -A/r is 2A/r^2 up to the noise of the central difference:
    // with D_rr = -D_tt, gamma_dot = sqrt(2 (D_rr^2 + D_tt^2)) moves by about the error of
    // D_rr, SIGMA_V sqrt(1/N_(b-1) + 1/N_(b+1)) / (2 dr); allow 4 of those plus the O(dr^2)
    // truncation of the difference quotient (A dr^2 / r^4 relative... < 1e-3).
    for b in 5..nb - 5 {
        let want = 2.0 * A / f.r[b].powi(2);
        let n = |k: usize| f.samples[k] * f.frames as f64;
        let sd = SIGMA_V * (1.0 / n(b - 1) + 1.0 / n(b + 1)).sqrt() / (2.0 * LAT);
        assert!(
            (f.shear_rate[b] - want).abs() < 4.0 * sd + 1e-3 * want,
            "bin {b}: {} vs {want} (sd {sd})",
            f.shear_rate[b]
        );
    }
}

#[test]
fn per_atom_stress_route_matches_the_contact_route() {
    let fr = frames(8, [0.0, 0.0]);
    let c = run(radial_bins(), StressSource::Contacts, &fr, Apex::default());
    let p = run(
        radial_bins(),
        StressSource::PerAtom {
            prefix: "c_sa".into(),
        },
        &fr,
        Apex::default(),
    );
    // The per-atom route puts each half-bond in its particle's bin instead of splitting it
    // along the branch, so bins differ by the bonds that cross their edges: about one bond
    // layer in ten (LAT / dr = 1 here) -- but both estimate the same field without bias.
    for b in 0..c.len() {
        let srr = sigma_rr_true(c.r[b]);
        let tol = 5.0 / (c.samples[b] * c.frames as f64).sqrt();
        assert!(
            (p.sigma_c_rr[b] / srr - 1.0).abs() < tol,
            "bin {b}: {}",
            p.sigma_c_rr[b]
        );
        assert!(
            (p.sigma_c_tt[b] / (K * srr) - 1.0).abs() < tol,
            "bin {b}: {}",
            p.sigma_c_tt[b]
        );
        // The kinetic part is removed exactly: streaming stresses agree.
        assert!((p.sigma_s_rr[b] - c.sigma_s_rr[b]).abs() < 1e-9 * c.sigma_s_rr[b].abs());
    }
}

#[test]
fn map_recovers_phi_and_stress_including_wall_bins() {
    let fr = frames(12, [0.0, 0.0]);
    let h = 0.2; // coarser squares to keep the counts per bin up
    let g = GridBins::new(-2.0, R1 + 0.2, h, 20, 22, theta_w(), NY as f64 * LAT);
    let f = run(g.clone(), StressSource::Contacts, &fr, Apex::default());
    let mut checked_wall_bins = 0;
    for b in 0..f.len() {
        let vol = g.volume(b);
        let full = h * h * NY as f64 * LAT;
        let r = f.r[b];
        if vol < 0.25 * full || r > R_TOP - 0.3 {
            continue;
        }
        if vol < 0.999 * full {
            checked_wall_bins += 1;
        }
        let n_total = f.samples[b] * f.frames as f64;
        let tol = 5.0 / n_total.sqrt();
        assert!(
            (f.phi[b] / PHI_TRUE - 1.0).abs() < tol,
            "bin {b} at {:?}: phi {}",
            [f.centre_a[b], f.centre_b[b]],
            f.phi[b]
        );
        // Polar components at the square's centre; the field varies across the square by
        // d(sigma)/dr h and rotates by h / r, second-order in the average.
        let srr = sigma_rr_true(r);
        let tol = tol + 0.5 * (h / r).powi(2) * (K - 1.0);
        assert!(
            (f.sigma_c_rr[b] / srr - 1.0).abs() < tol,
            "bin {b}: {} vs {srr}",
            f.sigma_c_rr[b]
        );
        assert!(
            (f.sigma_c_tt[b] / (K * srr) - 1.0).abs() < tol,
            "bin {b}: {}",
            f.sigma_c_tt[b]
        );
        let want_vr = -A / r;
        assert!(
            (f.v_r[b] - want_vr).abs()
                < 5.0 * SIGMA_V / n_total.sqrt()
                    + A * h * h / (8.0 * r.powi(3))
                    + 0.01 * want_vr.abs()
        );
    }
    assert!(
        checked_wall_bins > 20,
        "only {checked_wall_bins} wall bins checked"
    );
}

#[test]
fn parallel_and_sequential_accumulation_agree() {
    let fr = frames(4, [0.0, 0.0]);
    let opts = CgOptions {
        apex: Apex::default(),
        stress: StressSource::Contacts,
        rho_p: RHO_P,
    };
    let mut seq = Accumulator::new(radial_bins(), opts.clone());
    for s in &fr {
        seq.add_frame(&s.frame, Some(&s.contacts)).unwrap();
    }
    let refs: Vec<FrameRef> = fr
        .iter()
        .map(|s| FrameRef {
            particles: &s.frame,
            contacts: Some(&s.contacts),
        })
        .collect();
    let par = accumulate_par(&Accumulator::new(radial_bins(), opts), &refs).unwrap();
    let (a, b) = (seq.finish().unwrap(), par.finish().unwrap());
    for ((name, x), (_, y)) in a.columns().into_iter().zip(b.columns()) {
        for (u, v) in x.iter().zip(y) {
            assert!(
                u == v || (u.is_nan() && v.is_nan()) || (u - v).abs() <= 1e-9 * u.abs().max(1.0),
                "{name}: {u} vs {v}"
            );
        }
    }
    assert_eq!(seq.frames(), 4);
}

#[test]
fn missing_columns_and_contacts_are_named() {
    let mut s = make_frame(7, 5, [0.0, 0.0]);
    let opts = CgOptions {
        apex: Apex::default(),
        stress: StressSource::Contacts,
        rho_p: RHO_P,
    };
    let mut acc = Accumulator::new(radial_bins(), opts.clone());
    let e = acc.add_frame(&s.frame, None).unwrap_err();
    assert!(e.to_string().contains("contact"), "{e}");
    s.contacts.timestep = 6;
    let e = acc.add_frame(&s.frame, Some(&s.contacts)).unwrap_err();
    assert!(e.to_string().contains("timestep 6"), "{e}");
    let mut per_atom = Accumulator::new(
        radial_bins(),
        CgOptions {
            stress: StressSource::PerAtom {
                prefix: "c_x".into(),
            },
            ..opts
        },
    );
    let e = per_atom.add_frame(&s.frame, None).unwrap_err();
    assert!(e.to_string().contains("c_x[1]"), "{e}");
    let mut bad = s.contacts.clone();
    bad.timestep = s.frame.timestep;
    bad.contacts[0].i = 987_654;
    let e = acc.add_frame(&s.frame, Some(&bad)).unwrap_err();
    assert!(e.to_string().contains("atom 987654 absent"), "{e}");
    s.frame.radius = None;
    let e = acc.add_frame(&s.frame, Some(&s.contacts)).unwrap_err();
    assert!(e.to_string().contains("radius"), "{e}");
    assert!(acc.finish().is_err());
}

#[test]
#[ignore]
fn throughput_one_thread_and_all() {
    let fr: Vec<Synthetic> = (0..24u64)
        .map(|k| make_frame(50 + k, k, [0.0, 0.0]))
        .collect();
    let refs: Vec<FrameRef> = fr
        .iter()
        .map(|s| FrameRef {
            particles: &s.frame,
            contacts: Some(&s.contacts),
        })
        .collect();
    let pf: usize = fr.iter().map(|s| s.frame.len()).sum();
    let contacts: usize = fr.iter().map(|s| s.contacts.contacts.len()).sum();
    let bins = RadialBins::from_exit(R1, R_TOP, LAT, theta_w(), NY as f64 * LAT);
    let grid = GridBins::new(-2.0, R1, LAT, 40, 52, theta_w(), NY as f64 * LAT);
    for stress in [
        StressSource::Contacts,
        StressSource::PerAtom {
            prefix: "c_sa".into(),
        },
    ] {
        for threads in [1, rayon::current_num_threads()] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let opts = CgOptions {
                apex: Apex::default(),
                stress: stress.clone(),
                rho_p: RHO_P,
            };
            let (tr, tg) = pool.install(|| {
                let t0 = std::time::Instant::now();
                let a =
                    accumulate_par(&Accumulator::new(bins.clone(), opts.clone()), &refs).unwrap();
                let tr = t0.elapsed().as_secs_f64();
                let t0 = std::time::Instant::now();
                let g =
                    accumulate_par(&Accumulator::new(grid.clone(), opts.clone()), &refs).unwrap();
                let tg = t0.elapsed().as_secs_f64();
                assert_eq!(a.frames() + g.frames(), 48);
                (tr, tg)
            });
            eprintln!(
                "{stress:?} threads {threads}: profile {:.2e} particle-frames/s, map {:.2e} particle-frames/s ({pf} particle-frames, {contacts} contacts)",
                pf as f64 / tr,
                pf as f64 / tg
            );
        }
    }
}

/// A whole run through `RunAnalyzer`: the synthetic field in every frame, plus a reservoir of
/// grains below the exit (outside every bin) whose number follows the protocol: closed until
/// 40 ms, then a discharge rising to 20 000 grains/s with a 10 ms time constant, closed again
/// at 180 ms, static until 240 ms.
#[test]
fn run_analysis_end_to_end() {
    use hopper_fit::analysis::{AnalysisOptions, RunAnalyzer};
    use hopper_fit::scene::{SceneOverrides, system};
    let scene = system("S2")
        .unwrap()
        .with_overrides(&SceneOverrides {
            d0: Some(2.0 * R1 * (0.5 * theta_w()).sin()),
            r2: Some(R_TOP),
            l_y: Some(NY as f64 * LAT),
            ..Default::default()
        })
        .unwrap();
    assert!((scene.geometry.r1() - R1).abs() < 1e-12);
    let pool = frames(6, [0.0, 0.0]);
    let max_lattice = pool.iter().map(|p| p.frame.len()).max().unwrap();
    let m_grain = RHO_P * 4.0 / 3.0 * PI * RAD.powi(3);
    let (rate, tau, t_open, t_close) = (20_000.0, 0.01, 0.04, 0.18);
    let n0 = 6000.0;
    let discharged = |t: f64| -> f64 {
        let s = (t.min(t_close) - t_open).max(0.0);
        (rate * (s - tau * (1.0 - (-s / tau).exp()))).floor()
    };
    let mut an = RunAnalyzer::new(
        &scene,
        AnalysisOptions {
            maps: false,
            ..Default::default()
        },
    );
    let mut batch = Vec::new();
    for k in 0..=240u64 {
        let t = k as f64 * 1e-3;
        let mut s = ParticleFrame {
            ..pool[k as usize % pool.len()].frame.clone()
        };
        let mut c = pool[k as usize % pool.len()].contacts.clone();
        s.timestep = 1000 * k;
        s.time = Some(t);
        c.timestep = s.timestep;
        // Pad the reservoir so that the total count depends only on the discharge (the pool's
        // lattice realisations hold slightly different numbers of grains).
        let n_res = (n0 - discharged(t)) as usize + max_lattice - s.len();
        let first = 1_000_000u64;
        for q in 0..n_res {
            s.id.push(first + q as u64);
            s.pos.push([0.0, 0.1, R1 - 0.5]);
            s.vel.as_mut().unwrap().push([0.0; 3]);
            s.radius.as_mut().unwrap().push(RAD);
            s.mass.as_mut().unwrap().push(m_grain);
            for col in s.extra.values_mut() {
                col.push(0.0);
            }
        }
        // The first half frame by frame, the rest in parallel batches of 8.
        if k < 120 {
            an.add_frame(&s, Some(&c)).unwrap();
        } else {
            batch.push((s, c));
            if batch.len() == 8 || k == 240 {
                let refs: Vec<_> = batch.iter().map(|(p, c)| (p, Some(c))).collect();
                an.add_batch(&refs).unwrap();
                batch.clear();
            }
        }
    }
    let r = an.finish().unwrap();
    // Two identical seeds average to themselves with zero spread (through analysis::analyse,
    // the one path that averages runs); one seed takes its errors from the time blocks.
    let as_run = |r: &hopper_fit::analysis::RunAnalysis| {
        hopper_fit::analysis::RunResult::from_analysis(
            "synthetic".into(),
            r.clone(),
            "frames".into(),
            StressSource::Contacts,
            Vec::new(),
        )
    };
    let avg = hopper_fit::analysis::analyse(vec![as_run(&r), as_run(&r)], &scene).unwrap();
    let s = &avg.summary;
    assert_eq!(
        (s.runs, s.mdot_g_per_s),
        (2, Some(Estimate::new(r.mdot.mdot, 0.0)))
    );
    assert!(avg.static_profile.is_some());
    assert_eq!(
        avg.profile.as_ref().unwrap().se_source,
        hopper_fit::cg::ErrorSource::Seeds { n: 2 }
    );
    let one = hopper_fit::analysis::analyse(vec![as_run(&r)], &scene).unwrap();
    assert!((s.a_fitted.unwrap().value - one.summary.a_fitted.unwrap().value).abs() < 1e-9);
    assert_eq!(
        avg.profile.as_ref().unwrap().mean.sigma_rr,
        one.profile.as_ref().unwrap().mean.sigma_rr
    );
    let p = one.profile.as_ref().unwrap();
    assert_eq!(
        p.se_source,
        hopper_fit::cg::ErrorSource::TimeBlocks {
            n: r.frames_used as usize
        }
    );
    assert!(p.se.v_r.iter().filter(|v| v.is_finite()).count() > 10);
    let w = r.steady_window;
    eprintln!(
        "window {:.3}-{:.3} s, mdot {:.4} +- {:.4} g/s, A {:.3} +- {:.3}, k {:.4}",
        w.t_start,
        w.t_end,
        r.mdot.mdot,
        r.mdot.se,
        r.fits.velocity.a,
        r.fits.velocity.a_se,
        r.fits.stress_ratio.k
    );
    // The rate is within 10 % of steady 23 ms after opening; local fits span +-10 ms.
    assert!(
        w.t_start > t_open + 0.015 && w.t_start < t_open + 0.06,
        "{w:?}"
    );
    assert!(w.t_end < t_close && w.t_end > t_close - 0.03, "{w:?}");
    let deficit = (-(w.t_start - t_open) / tau).exp();
    assert!(
        (r.mdot.mdot / (rate * m_grain) - 1.0).abs() < deficit + 0.01,
        "{:?}",
        r.mdot
    );
    assert_eq!(r.frames_used as usize, w.end - w.start + 1);
    assert!(
        (r.fits.velocity.a - A).abs() < 4.0 * r.fits.velocity.a_se,
        "{:?}",
        r.fits.velocity
    );
    let want = PHI_TRUE * RHO_P * SIGMA_V * SIGMA_V;
    let k_expected = (K * 1500.0 + want) / (1500.0 + want);
    assert!((r.fits.stress_ratio.k / k_expected - 1.0).abs() < 0.01);
    // sigma_rr = 1000 + 100 r grows with r, so the exit bin is the smallest.
    let e = &r.fits.exit_stress;
    assert!(
        (e.fraction - sigma_rr_true(R1 + 0.05) / sigma_rr_true(e.r_max)).abs() < 0.03,
        "{e:?}"
    );
    let st = r.static_bed.expect("static bed after closing");
    assert!(
        st.window.t_start > t_close && (st.window.t_end - 0.24).abs() < 1e-9,
        "{:?}",
        st.window
    );
    assert!(st.frames_used >= 40, "{}", st.frames_used);
}

/// The same short run analysed in memory and through LAMMPS-format files written by
/// `io::DumpCustomWriter` / `DumpLocalWriter` and read back by `analysis::analyse_run`: identical
/// results (the writers print shortest round-trip numbers). Also: a missing contact frame is
/// named, and without contact files the per-atom stress columns are used.
#[test]
fn dumps_round_trip_matches_the_in_memory_analysis() {
    use hopper_fit::analysis::{AnalysisOptions, RunAnalyzer};
    use hopper_fit::analysis::{RunOptions, analyse_run, discover};
    use hopper_fit::io::{DumpCustomWriter, DumpLocalWriter};
    use hopper_fit::scene::{SceneOverrides, system};
    let r_keep = 3.2;
    let scene = system("S2")
        .unwrap()
        .with_overrides(&SceneOverrides {
            d0: Some(2.0 * R1 * (0.5 * theta_w()).sin()),
            r2: Some(r_keep),
            l_y: Some(NY as f64 * LAT),
            ..Default::default()
        })
        .unwrap();
    let pool = frames(3, [0.0, 0.0]);
    let m_grain = RHO_P * 4.0 / 3.0 * PI * RAD.powi(3);
    // Thin each realisation to r < r_keep (dropping the synthetic wall contacts, j = 0, which
    // LAMMPS files cannot hold: atom ids start at 1), then add a reservoir below the exit that loses 20
    // grains per ms from frame 3 to frame 22.
    let mut run = Vec::new();
    for k in 0..30u64 {
        let src = &pool[k as usize % pool.len()];
        let keep: Vec<usize> = (0..src.frame.len())
            .filter(|&i| src.frame.pos[i][0].hypot(src.frame.pos[i][2]) < r_keep)
            .collect();
        let mut f = ParticleFrame {
            timestep: 1000 * k,
            time: Some(k as f64 * 1e-3),
            sim_box: src.frame.sim_box.clone(),
            ..Default::default()
        };
        let pick = |v: &Vec<f64>| keep.iter().map(|&i| v[i]).collect::<Vec<f64>>();
        f.id = keep.iter().map(|&i| src.frame.id[i]).collect();
        f.pos = keep.iter().map(|&i| src.frame.pos[i]).collect();
        f.vel = Some(
            keep.iter()
                .map(|&i| src.frame.vel.as_ref().unwrap()[i])
                .collect(),
        );
        f.radius = Some(pick(src.frame.radius.as_ref().unwrap()));
        f.mass = Some(pick(src.frame.mass.as_ref().unwrap()));
        for (name, col) in &src.frame.extra {
            f.extra.insert(name.clone(), pick(col));
        }
        let ids: std::collections::HashSet<u64> = f.id.iter().copied().collect();
        let c = ContactFrame {
            timestep: f.timestep,
            contacts: src
                .contacts
                .contacts
                .iter()
                .filter(|c| ids.contains(&c.i) && c.j != 0)
                .copied()
                .collect(),
        };
        let left = 20 * (k.clamp(3, 22) - 3);
        let n_res = 2000 - left as usize + 4000 - f.id.len();
        for q in 0..n_res {
            f.id.push(1_000_000 + q as u64);
            f.pos.push([0.0, 0.1, R1 - 0.5]);
            f.vel.as_mut().unwrap().push([0.0; 3]);
            f.radius.as_mut().unwrap().push(RAD);
            f.mass.as_mut().unwrap().push(m_grain);
            for col in f.extra.values_mut() {
                col.push(0.0);
            }
        }
        run.push((f, c));
    }
    // Local slopes over +-3 ms: the 19 ms discharge then has 14 interior points (a span
    // not lengthened for the few grains that leave in it).
    let opts = AnalysisOptions {
        static_collect_s: Some(0.005),
        window_rule: hopper_fit::fit::discharge::WindowRule {
            half_span_s: 0.003,
            min_grains_per_span: 0.0,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut an = RunAnalyzer::new(&scene, opts.clone());
    for (f, c) in &run {
        an.add_frame(f, Some(c)).unwrap();
    }
    let mem = an.finish().unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dumps = tmp.path().join("run1/dumps");
    std::fs::create_dir_all(&dumps).unwrap();
    for (f, c) in &run {
        let mut w =
            DumpCustomWriter::create(dumps.join(format!("flow.{:010}.particles", f.timestep)))
                .unwrap();
        w.write_frame(f).unwrap();
        w.finish().unwrap();
        let mut w =
            DumpLocalWriter::create(dumps.join(format!("flow.{:010}.contacts", f.timestep)))
                .unwrap();
        w.write_frame(c, &f.sim_box).unwrap();
        w.finish().unwrap();
    }
    let run_opts = RunOptions {
        analysis: opts.clone(),
        threads: 2,
        progress: false,
    };
    let all = discover(&[dumps.display().to_string()]).unwrap();
    assert_eq!(all.len(), 1);
    let disk = analyse_run(&all[0], &scene, &run_opts).unwrap();
    let (window, mdot) = disk.flow.as_ref().unwrap();
    assert_eq!(*window, mem.steady_window);
    assert_eq!(mdot.mdot, mem.mdot.mdot);
    let profile = disk.flow_profile.as_ref().unwrap();
    for b in 0..mem.profile.len() {
        for (x, y) in [
            (profile.sigma_rr[b], mem.profile.sigma_rr[b]),
            (profile.v_r[b], mem.profile.v_r[b]),
        ] {
            assert!(x == y || (x.is_nan() && y.is_nan()), "bin {b}: {x} vs {y}");
        }
    }
    // With two threads the profile and the map are binned at once: the same bits.
    let (disk_map, mem_map) = (disk.flow_map.as_ref().unwrap(), mem.map.as_ref().unwrap());
    for b in 0..mem_map.len() {
        for (x, y) in [
            (disk_map.sigma_rr[b], mem_map.sigma_rr[b]),
            (disk_map.sigma_s_rt[b], mem_map.sigma_s_rt[b]),
            (disk_map.v_r[b], mem_map.v_r[b]),
        ] {
            assert!(
                x == y || (x.is_nan() && y.is_nan()),
                "map bin {b}: {x} vs {y}"
            );
        }
    }
    assert!(
        (mem.mdot.mdot / (20_000.0 * m_grain) - 1.0).abs() < 0.02,
        "{:?}",
        mem.mdot
    );
    // Per-atom fall-back without contact files: same streaming part, contact part from c_sa.
    let mut particles_only = all[0].clone();
    particles_only.contacts.clear();
    let per_atom = analyse_run(&particles_only, &scene, &run_opts).unwrap();
    assert!(matches!(
        per_atom.stress_source,
        StressSource::PerAtom { .. }
    ));
    let pv = &per_atom.flow_profile.as_ref().unwrap().v_r;
    for (x, y) in pv.iter().zip(&profile.v_r) {
        assert!(x == y || (x.is_nan() && y.is_nan()));
    }
    // A missing contact frame is named.
    std::fs::remove_file(dumps.join(format!("flow.{:010}.contacts", 5000))).unwrap();
    let all = discover(&[dumps.display().to_string()]).unwrap();
    let e = analyse_run(&all[0], &scene, &run_opts).unwrap_err();
    assert!(
        e.to_string()
            .contains("no `dump local` frame for timestep 5000"),
        "{e}"
    );
}
