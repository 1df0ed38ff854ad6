//! Radial profiles: v_r, phi, sigma_rr and k against r (Figs. 5, 6), the exit stress (Fig. 7),
//! the static bed against Eq. 20 (Fig. 8), and the theories against the data (Figs. 12, 14).

use super::spec::{Axis, Figure, LegendAt, Mark, Panel, Series, XyPanel};
use super::style::label;
use super::{Made, SystemData, skip};
use crate::analysis::{Analysis, TheoryRow};
use crate::cg::{CgFields, RunAverage};
use crate::fit::{CentralRegion, exit_stress_fraction, fit_stress_ratio};
use crate::scene::HopperScene;
use crate::theory::SavageModel;

/// A column of a run-averaged profile as a series with +- one standard error (over runs),
/// over the occupied bins (phi > 0).
pub fn profile_series(
    name: &str,
    avg: &RunAverage,
    col: fn(&CgFields) -> &Vec<f64>,
    mark: Mark,
    colour: usize,
) -> Series {
    profile_series_within(name, avg, col, mark, colour, f64::INFINITY)
}

/// [`profile_series`] over the bins with r <= `r_max` only: the stress ratio is drawn up to
/// the free surface, not in the few grains above it, where both stresses are near zero and
/// their ratio is noise (it set a k axis from -5 to 10 in the sweeps).
pub fn profile_series_within(
    name: &str,
    avg: &RunAverage,
    col: fn(&CgFields) -> &Vec<f64>,
    mark: Mark,
    colour: usize,
    r_max: f64,
) -> Series {
    let m = &avg.mean;
    let keep: Vec<usize> = (0..m.len())
        .filter(|&b| m.phi[b].is_finite() && m.phi[b] > 0.0 && m.r[b] <= r_max)
        .collect();
    let pick = |c: &Vec<f64>| keep.iter().map(|&b| c[b]).collect::<Vec<f64>>();
    Series::new(name, &pick(&m.r), &pick(col(m)), mark, colour).with_y_err(&pick(col(&avg.se)))
}

/// What the error bars of the systems' profiles are, for a figure title.
pub fn error_note(systems: &[&RunAverage]) -> String {
    let mut notes: Vec<String> = systems.iter().map(|a| a.se_source.to_string()).collect();
    notes.dedup();
    format!("error bars ± 1 se: {}", notes.join("; "))
}

/// The four quantities of Figs. 5, 6, 12 and 14: (caption, axis, column).
type Quantity = (&'static str, &'static str, fn(&CgFields) -> &Vec<f64>);

const QUANTITIES: [Quantity; 4] = [
    ("v_r", label::V_R, |m| &m.v_r),
    ("φ", label::PHI, |m| &m.phi),
    ("σ_rr", label::SIGMA_RR, |m| &m.sigma_rr),
    ("k", label::K, |m| &m.stress_ratio),
];

fn letter(i: usize) -> char {
    (b'a' + (i % 26) as u8) as char
}

/// Figs. 5 and 6: one column per sweep (its caption and systems), rows v_r, phi, sigma_rr, k
/// against r, one curve per system with +- one standard error over seeds.
pub fn profile_sweeps(name: &str, title: &str, sweeps: &[(String, Vec<SystemData>)]) -> Made {
    let sweeps: Vec<&(String, Vec<SystemData>)> = sweeps
        .iter()
        .filter(|(_, s)| s.iter().filter(|s| s.analysis.profile.is_some()).count() >= 1)
        .collect();
    if sweeps.is_empty() {
        return Err(skip(name, "no system has a flow profile"));
    }
    let cols = sweeps.len();
    let mut panels = vec![None; 4 * cols];
    for (c, (caption, systems)) in sweeps.iter().enumerate() {
        for (q, (what, axis, col)) in QUANTITIES.iter().enumerate() {
            let mut p = XyPanel::new(
                &format!("({}) {what}: {caption}", letter(4 * c + q)),
                Axis::linear(label::R),
                Axis::linear(axis),
            );
            p = p.legend_at(match q {
                0 => LegendAt::LowerRight,
                1 => LegendAt::LowerLeft,
                _ => LegendAt::UpperRight,
            });
            for (i, s) in systems.iter().enumerate() {
                if let Some(avg) = &s.analysis.profile {
                    // k (the last quantity) inside the bed: r up to the measured free surface.
                    let r_max = if q == 3 {
                        s.analysis.summary.r2_cm
                    } else {
                        f64::INFINITY
                    };
                    let mark = Mark::nth_marker(i);
                    p = p.with(profile_series_within(s.label, avg, *col, mark, i, r_max));
                }
            }
            panels[q * cols + c] = Some(Panel::Xy(p));
        }
    }
    Ok(Figure::new(
        name,
        title,
        cols,
        panels.into_iter().flatten().collect(),
    ))
}

/// The profiles of the given systems in one column (the single-run analogue of Figs. 5/6).
pub fn profiles(systems: &[SystemData]) -> Made {
    let names: Vec<&str> = systems.iter().map(|s| s.label).collect();
    let avgs: Vec<&RunAverage> = systems
        .iter()
        .filter_map(|s| s.analysis.profile.as_ref())
        .collect();
    profile_sweeps(
        "fig05_profiles",
        &format!(
            "Figs. 5/6 analogue: radial profiles during flow, {} ({})",
            names.join(", "),
            error_note(&avgs)
        ),
        &[("flow".to_string(), systems.to_vec())],
    )
}

/// Fig. 7 for one system: sigma_rr against r with the exit bin and the maximum marked; the
/// exit-stress fraction sigma_rr(r1)/sigma_rr,max in the legend.
pub fn fig07_exit_stress(analysis: &Analysis, scene: &HopperScene) -> Made {
    const NAME: &str = "fig07_exit_stress";
    let Some(avg) = &analysis.profile else {
        return Err(skip(NAME, "no flow profile"));
    };
    let m = &avg.mean;
    let x = exit_stress_fraction(
        &m.r,
        &m.sigma_rr,
        Some(&avg.se.sigma_rr),
        scene.geometry.r1(),
    )
    .map_err(|e| skip(NAME, format!("exit stress: {e}")))?;
    let se = if x.fraction_se.is_finite() {
        format!(" ± {:.3}", x.fraction_se)
    } else {
        String::new()
    };
    let p = XyPanel::new(
        "σ_rr during flow; exit and maximum marked",
        Axis::linear(label::R),
        Axis::linear(label::SIGMA_RR),
    )
    .with(profile_series(
        "data",
        avg,
        |m| &m.sigma_rr,
        Mark::LineCircle,
        0,
    ))
    .with(Series::new(
        &format!("exit σ_rr(r1) = {:.0} dyn/cm²", x.sigma_exit),
        &[x.r_exit],
        &[x.sigma_exit],
        Mark::Square,
        1,
    ))
    .with(Series::new(
        &format!("max σ_rr = {:.0}; ratio {:.3}{se}", x.sigma_max, x.fraction),
        &[x.r_max],
        &[x.sigma_max],
        Mark::Triangle,
        2,
    ))
    .legend_at(LegendAt::LowerLeft);
    Ok(Figure::new(
        NAME,
        &format!(
            "Fig. 7 analogue: exit stress of {}",
            analysis.summary.system
        ),
        1,
        vec![Panel::Xy(p)],
    ))
}

/// The Savage static profile (Eq. 20) for a static bed: k fitted over the bed's central
/// region, rho its mean bulk density there. `None` when the fit is refused.
fn static_theory(avg: &RunAverage, scene: &HopperScene, r2: f64) -> Option<(f64, SavageModel)> {
    let m = &avg.mean;
    let region =
        CentralRegion::between_boundary_layers(scene.geometry.r1(), r2, scene.particles.d_p);
    let k = fit_stress_ratio(&m.r, &m.stress_ratio, region).ok()?.k;
    let rho: Vec<f64> = (0..m.len())
        .filter(|&b| region.contains(m.r[b]) && m.rho[b].is_finite())
        .map(|b| m.rho[b])
        .collect();
    if rho.is_empty() {
        return None;
    }
    let rho = rho.iter().sum::<f64>() / rho.len() as f64;
    let model = SavageModel::new(k, scene.savage_exit_radius(), r2, rho, scene.g).ok()?;
    Some((k, model))
}

/// Fig. 8 for one system: phi, sigma_rr and k of the static bed after the orifice closed,
/// with the Savage static solution (Eq. 20, k fitted to the bed, rho its mean).
pub fn fig08_static_bed(analysis: &Analysis, scene: &HopperScene) -> Made {
    const NAME: &str = "fig08_static_bed";
    let Some(avg) = &analysis.static_profile else {
        return Err(skip(
            NAME,
            "no static-bed window (no constant-count stretch after the flow)",
        ));
    };
    let r2 = analysis.summary.r2_cm;
    let mut sigma = XyPanel::new(
        "(b) σ_rr",
        Axis::linear(label::R),
        Axis::linear(label::SIGMA_RR),
    )
    .with(profile_series(
        "static bed",
        avg,
        |m| &m.sigma_rr,
        Mark::LineCircle,
        0,
    ));
    // Lower left: the static k rises toward the free surface, under an upper-right legend.
    let mut k = XyPanel::new("(c) k", Axis::linear(label::R), Axis::linear(label::K))
        .with(profile_series(
            "static bed",
            avg,
            |m| &m.stress_ratio,
            Mark::LineCircle,
            0,
        ))
        .legend_at(LegendAt::LowerLeft);
    if let Some((k_fit, model)) = static_theory(avg, scene, r2) {
        sigma = sigma.with(Series::curve(
            &format!("Eq. 20 (Savage static, k = {k_fit:.2})"),
            model.r1,
            r2,
            100,
            |r| model.static_sigma_rr(r).unwrap_or(f64::NAN),
            Mark::Line,
            1,
        ));
        k = k.with(Series::new(
            &format!("fitted k = {k_fit:.2}"),
            &[model.r1, r2],
            &[k_fit, k_fit],
            Mark::Dashed,
            1,
        ));
    }
    let phi = XyPanel::new("(a) φ", Axis::linear(label::R), Axis::linear(label::PHI))
        .with(profile_series(
            "static bed",
            avg,
            |m| &m.phi,
            Mark::LineCircle,
            0,
        ))
        // Lower left: phi falls to 0 at the free surface, at the lower right.
        .legend_at(LegendAt::LowerLeft);
    Ok(Figure::new(
        NAME,
        &format!(
            "Fig. 8 analogue: static bed of {} ({} frames; {})",
            analysis.summary.system,
            analysis.summary.static_frames_used,
            error_note(&[avg])
        ),
        3,
        vec![Panel::Xy(phi), Panel::Xy(sigma), Panel::Xy(k)],
    ))
}

/// One column of [`Analysis::theory`].
fn theory_col(a: &Analysis, f: fn(&TheoryRow) -> f64) -> Vec<f64> {
    a.theory.iter().map(f).collect()
}

/// Fig. 12 for one system: data against the Savage model (k fitted, Eqs. 4, 8, 11) and the
/// mu-I model (A fitted, Eq. 18 with the fitted rheology).
pub fn fig12_savage_mu_i(analysis: &Analysis, scene: &HopperScene) -> Made {
    const NAME: &str = "fig12_savage_mu_i";
    let s = &analysis.summary;
    let Some(avg) = &analysis.profile else {
        return Err(skip(NAME, "no flow profile"));
    };
    let (Some(a_fit), Some(k_fit)) = (s.a_fitted, s.k_fitted) else {
        return Err(skip(NAME, "no fitted A (Eq. 4) or k"));
    };
    let (a_fit, k_fit) = (a_fit.value, k_fit.value);
    if analysis.theory.is_empty() {
        return Err(skip(
            NAME,
            "no mu-I solution (the rheology fits of Eqs. 26-27 failed)",
        ));
    }
    let (r1, r2) = (scene.geometry.r1(), s.r2_cm);
    let r = theory_col(analysis, |t| t.r_cm);
    let data =
        |col: fn(&CgFields) -> &Vec<f64>| profile_series("DEM data", avg, col, Mark::Circle, 6);
    let mut panels = Vec::new();
    let mut v = XyPanel::new("(a) v_r", Axis::linear(label::R), Axis::linear(label::V_R))
        .with(data(|m| &m.v_r))
        .with(Series::curve(
            &format!("μ-I: -A/r, A = {a_fit:.1} cm²/s (fitted)"),
            r1,
            r2,
            100,
            |r| -a_fit / r,
            Mark::Line,
            0,
        ))
        .legend_at(LegendAt::LowerRight);
    if let Some(a_sav) = s.a_savage {
        v = v.with(Series::curve(
            &format!("Savage: A = {a_sav:.1} cm²/s (Eq. 8)"),
            r1,
            r2,
            100,
            |r| -a_sav / r,
            Mark::Dashed,
            1,
        ));
    }
    panels.push(Panel::Xy(v));
    let phi_mean = {
        let region = CentralRegion::between_boundary_layers(r1, r2, scene.particles.d_p);
        let m = &avg.mean;
        let v: Vec<f64> = (0..m.len())
            .filter(|&b| region.contains(m.r[b]) && m.phi[b].is_finite())
            .map(|b| m.phi[b])
            .collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    panels.push(Panel::Xy(
        XyPanel::new("(b) φ", Axis::linear(label::R), Axis::linear(label::PHI))
            .with(data(|m| &m.phi))
            .with(Series::new(
                "μ-I (Eq. 18)",
                &r,
                &theory_col(analysis, |t| t.mu_i_phi),
                Mark::Line,
                0,
            ))
            .with(Series::new(
                "Savage: constant density",
                &[r1, r2],
                &[phi_mean, phi_mean],
                Mark::Dashed,
                1,
            ))
            // Lower left: the free-surface points fall to phi = 0 at the lower right.
            .legend_at(LegendAt::LowerLeft),
    ));
    panels.push(Panel::Xy(
        XyPanel::new(
            "(c) σ_rr",
            Axis::linear(label::R),
            Axis::linear(label::SIGMA_RR),
        )
        .with(data(|m| &m.sigma_rr))
        .with(Series::new(
            "μ-I (Eq. 18)",
            &r,
            &theory_col(analysis, |t| t.mu_i_sigma_rr),
            Mark::Line,
            0,
        ))
        .with(Series::new(
            "Savage (Eq. 11)",
            &r,
            &theory_col(analysis, |t| t.savage_sigma_rr),
            Mark::Dashed,
            1,
        )),
    ));
    panels.push(Panel::Xy(
        XyPanel::new("(d) k", Axis::linear(label::R), Axis::linear(label::K))
            .with(data(|m| &m.stress_ratio))
            .with(Series::new(
                "μ-I (Eq. 18)",
                &r,
                &theory_col(analysis, |t| t.mu_i_k_d),
                Mark::Line,
                0,
            ))
            .with(Series::new(
                &format!("Savage: k = {k_fit:.2} (fitted)"),
                &[r1, r2],
                &[k_fit, k_fit],
                Mark::Dashed,
                1,
            ))
            // Lower left: the mu-I k rises steeply at the free surface, at the upper right.
            .legend_at(LegendAt::LowerLeft),
    ));
    Ok(Figure::new(
        NAME,
        &format!(
            "Fig. 12 analogue: Savage and μ-I models against the data, {} ({})",
            s.system,
            error_note(&[avg])
        ),
        2,
        panels,
    ))
}

/// Most systems of Fig. 14 whose data and model are both named in the legend.
const MODELS_IN_LEGEND: usize = 4;

/// Fig. 14: the mu-I model (A fitted, fitted rheology) against the data for each system (the
/// paper: a mu_p sweep); data as markers, the model as a line of the same colour.
pub fn fig14_mu_i_vs_data(systems: &[SystemData]) -> Made {
    const NAME: &str = "fig14_mu_i_vs_data";
    let with: Vec<&SystemData> = systems
        .iter()
        .filter(|s| s.analysis.profile.is_some() && !s.analysis.theory.is_empty())
        .collect();
    if with.is_empty() {
        return Err(skip(
            NAME,
            "no system has both a flow profile and a mu-I solution",
        ));
    }
    let mut panels = Vec::new();
    for (q, (what, axis, col)) in QUANTITIES.iter().enumerate() {
        let mut p = XyPanel::new(
            &format!("({}) {what}", letter(q)),
            Axis::linear(label::R),
            Axis::linear(axis),
        );
        // v_r: lower right is free; phi: the free-surface points fall to 0 at the lower
        // right, and the mu-I k rises steeply there at the top, so lower left for both.
        match q {
            0 => p = p.legend_at(LegendAt::LowerRight),
            1 | 3 => p = p.legend_at(LegendAt::LowerLeft),
            _ => {}
        }
        // With many systems each is named once (its data); its model line has its colour.
        let many = with.len() > MODELS_IN_LEGEND;
        for (i, s) in with.iter().enumerate() {
            let a = s.analysis;
            let avg = a.profile.as_ref().expect("filtered");
            let r_max = if q == 3 {
                a.summary.r2_cm
            } else {
                f64::INFINITY
            };
            let data_name = if many {
                s.label.to_string()
            } else {
                format!("{} data", s.label)
            };
            p = p.with(profile_series_within(
                &data_name,
                avg,
                *col,
                Mark::nth_point(i),
                i,
                r_max,
            ));
            let (r, y) = match q {
                0 => {
                    let a_fit = a.summary.a_fitted.map_or(f64::NAN, |e| e.value);
                    let r = theory_col(a, |t| t.r_cm);
                    let v = r.iter().map(|r| -a_fit / r).collect();
                    (r, v)
                }
                1 => (theory_col(a, |t| t.r_cm), theory_col(a, |t| t.mu_i_phi)),
                2 => (
                    theory_col(a, |t| t.r_cm),
                    theory_col(a, |t| t.mu_i_sigma_rr),
                ),
                _ => (theory_col(a, |t| t.r_cm), theory_col(a, |t| t.mu_i_k_d)),
            };
            let model_name = if many {
                String::new()
            } else {
                format!("{} μ-I", s.label)
            };
            p = p.with(Series::new(&model_name, &r, &y, Mark::Line, i));
        }
        panels.push(Panel::Xy(p));
    }
    let title = if with.len() > MODELS_IN_LEGEND {
        "Fig. 14 analogue: μ-I model (A fitted, Eq. 18; lines, each in its system's colour) against the data (markers)"
    } else {
        "Fig. 14 analogue: μ-I model (A fitted, Eq. 18) against the data"
    };
    Ok(Figure::new(NAME, title, 2, panels))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_series_keeps_occupied_bins_and_their_errors() {
        let mut mean = CgFields::with_len(3);
        let mut se = CgFields::with_len(3);
        mean.r = vec![1.0, 2.0, 3.0];
        mean.phi = vec![0.5, 0.0, 0.6];
        mean.v_r = vec![-10.0, -5.0, -3.0];
        se.v_r = vec![0.5, 0.5, 0.25];
        let avg = RunAverage {
            mean,
            se,
            runs: 2,
            se_source: crate::cg::ErrorSource::Seeds { n: 2 },
        };
        let s = profile_series("x", &avg, |m| &m.v_r, Mark::Circle, 0);
        assert_eq!(s.points, vec![[1.0, -10.0], [3.0, -3.0]]);
        assert_eq!(s.y_err, Some(vec![0.5, 0.25]));
    }
}
