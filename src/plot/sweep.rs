//! Figures across systems: which parameter each system varies from the base case (S2: d0 =
//! 0.8 cm, theta_w = 30 deg, mu_p = 0.5, k_n = 2.568e6 dyn/cm, d_p = 0.1 cm), and the sweep
//! figures built from that grouping (Figs. 3, 5-11, 14).

use super::flow::dndt_panel;
use super::profiles::{fig14_mu_i_vs_data, profile_series, profile_sweeps};
use super::rheology::{fig09_rheology, fig11_rheology_vs_mu_p};
use super::spec::{Axis, Figure, LegendAt, Mark, Panel, Series, XyPanel};
use super::style::label;
use super::{Made, SystemData, skip};
use crate::fit::exit_stress_fraction;
use crate::fit::linear::fit_line;
use crate::scene::HopperScene;

/// A parameter the paper varies from the base case (Table I).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Parameter {
    /// Orifice width d0 (S1-S5).
    D0,
    /// Wedge angle theta_w at fixed d0 (S6-S9).
    ThetaW,
    /// Wedge angle and d0 together, r1 fixed (S20-S23).
    ThetaWFixedR1,
    /// Fill height r2 - r1 (S24-S27).
    FillHeight,
    /// Particle friction mu_p (S10-S17).
    MuP,
    /// Normal stiffness k_n (S18, S19).
    Kn,
    /// Particle diameter d_p, with k_n following it (S28-S31).
    Dp,
}

impl Parameter {
    /// Every parameter, in the paper's order.
    pub const ALL: [Parameter; 7] = [
        Parameter::D0,
        Parameter::ThetaW,
        Parameter::ThetaWFixedR1,
        Parameter::FillHeight,
        Parameter::MuP,
        Parameter::Kn,
        Parameter::Dp,
    ];

    /// The parameter's value in a scene, in the unit of [`Parameter::axis`].
    pub fn value(self, s: &HopperScene) -> f64 {
        match self {
            Parameter::D0 => s.geometry.d0,
            Parameter::ThetaW | Parameter::ThetaWFixedR1 => s.geometry.theta_w_deg,
            Parameter::FillHeight => s.geometry.fill_height(),
            Parameter::MuP => s.contact.mu_p,
            Parameter::Kn => s.contact.kn,
            Parameter::Dp => s.particles.d_p,
        }
    }

    /// Axis description with units.
    pub fn axis(self) -> &'static str {
        match self {
            Parameter::D0 => "orifice width d0 (cm)",
            Parameter::ThetaW | Parameter::ThetaWFixedR1 => "wedge angle θ_w (deg)",
            Parameter::FillHeight => "fill height r2 - r1 (cm)",
            Parameter::MuP => "particle friction μ_p (-)",
            Parameter::Kn => "stiffness k_n (dyn/cm)",
            Parameter::Dp => "particle diameter d_p (cm)",
        }
    }

    /// Caption of a sweep column.
    pub fn caption(self) -> &'static str {
        match self {
            Parameter::D0 => "orifice width d0",
            Parameter::ThetaW => "wedge angle θ_w",
            Parameter::ThetaWFixedR1 => "θ_w at fixed r1",
            Parameter::FillHeight => "fill height r2",
            Parameter::MuP => "friction μ_p",
            Parameter::Kn => "stiffness k_n",
            Parameter::Dp => "diameter d_p",
        }
    }

    /// Legend text of one system, named `label` (its folder in the study), in a sweep of
    /// this parameter. The folder name rather than the scene's: two engines' runs of one
    /// scene (LAMMPS and native) differ only there.
    pub fn legend(self, label: &str, s: &HopperScene) -> String {
        let v = self.value(s);
        match self {
            Parameter::D0 => format!("{label}: d0 = {v} cm"),
            Parameter::ThetaW => format!("{label}: θ_w = {v}°"),
            Parameter::ThetaWFixedR1 => format!("{label}: θ_w = {v}°, d0 = {}", s.geometry.d0),
            Parameter::FillHeight => format!("{label}: r2 - r1 = {v:.1} cm"),
            Parameter::MuP => format!("{label}: μ_p = {v}"),
            Parameter::Kn => format!("{label}: k_n = {v:.3e}"),
            Parameter::Dp => format!("{label}: d_p = {v} cm"),
        }
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-6 * a.abs().max(b.abs()).max(1e-12)
}

/// The base case's values: S2's, and the fill height most of the systems share (scaled
/// scenes shrink it).
fn base_values(scenes: &[&HopperScene]) -> [f64; 6] {
    let mut heights: Vec<f64> = scenes.iter().map(|s| s.geometry.fill_height()).collect();
    heights.sort_by(f64::total_cmp);
    let mode = heights
        .iter()
        .copied()
        .max_by_key(|h| heights.iter().filter(|x| (*x - h).abs() < 0.05).count())
        .unwrap_or(10.0);
    [0.8, 30.0, mode, 0.5, 2.568e6, 0.1]
}

/// What a system varies from the base case: `Some(None)` for the base case itself,
/// `Some(Some(p))` for a one-parameter sweep member, `None` when it varies several (it
/// appears only in Figs. 15 and 16).
pub fn varied(scene: &HopperScene, scenes: &[&HopperScene]) -> Option<Option<Parameter>> {
    let base = base_values(scenes);
    let v = [
        scene.geometry.d0,
        scene.geometry.theta_w_deg,
        scene.geometry.fill_height(),
        scene.contact.mu_p,
        scene.contact.kn,
        scene.particles.d_p,
    ];
    let differs: Vec<usize> = (0..6)
        .filter(|&i| {
            if i == 2 {
                (v[i] - base[i]).abs() > 0.05
            } else {
                !close(v[i], base[i])
            }
        })
        .collect();
    match differs.as_slice() {
        [] => Some(None),
        [0] => Some(Some(Parameter::D0)),
        [1] => Some(Some(Parameter::ThetaW)),
        [0, 1] => Some(Some(Parameter::ThetaWFixedR1)),
        [2] => Some(Some(Parameter::FillHeight)),
        [3] => Some(Some(Parameter::MuP)),
        [4] => Some(Some(Parameter::Kn)),
        [4, 5] | [5] => Some(Some(Parameter::Dp)),
        _ => None,
    }
}

/// A sweep: the base case (if present) and the systems varying one parameter, ordered by it,
/// with legend labels.
pub struct Sweep {
    /// The parameter.
    pub parameter: Parameter,
    /// Indices into the systems, ordered by the parameter's value.
    pub members: Vec<usize>,
    /// Legend labels, one per member.
    pub labels: Vec<String>,
}

/// The sweeps with two or more systems.
pub fn sweeps(systems: &[SystemData]) -> Vec<Sweep> {
    let scenes: Vec<&HopperScene> = systems.iter().map(|s| s.scene).collect();
    let kinds: Vec<Option<Option<Parameter>>> = scenes.iter().map(|s| varied(s, &scenes)).collect();
    Parameter::ALL
        .iter()
        .filter_map(|&p| {
            let mut members: Vec<usize> = (0..systems.len())
                .filter(|&i| kinds[i] == Some(None) || kinds[i] == Some(Some(p)))
                .collect();
            if members.len() < 2 || !members.iter().any(|&i| kinds[i] == Some(Some(p))) {
                return None;
            }
            members.sort_by(|&a, &b| {
                p.value(systems[a].scene)
                    .total_cmp(&p.value(systems[b].scene))
            });
            let labels = members
                .iter()
                .map(|&i| p.legend(systems[i].label, systems[i].scene))
                .collect();
            Some(Sweep {
                parameter: p,
                members,
                labels,
            })
        })
        .collect()
}

fn members<'a>(sw: &'a Sweep, systems: &[SystemData<'a>]) -> Vec<SystemData<'a>> {
    sw.members
        .iter()
        .zip(&sw.labels)
        .map(|(&i, l)| SystemData {
            label: l.as_str(),
            ..systems[i]
        })
        .collect()
}

fn pick<'a>(all: &'a [Sweep], which: &[Parameter]) -> Vec<&'a Sweep> {
    all.iter()
        .filter(|s| which.contains(&s.parameter))
        .collect()
}

fn names(which: &[Parameter]) -> String {
    which
        .iter()
        .map(|p| p.caption())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Every figure across systems that the systems support, in the paper's order (Figs. 3, 5,
/// 6, 7, 8, 9, 10, 11, 14); the others come back as [`super::Skipped`] naming the sweep they
/// need. Figs. 15 and 16 are in [`super::correlation`].
pub fn sweep_figures(systems: &[SystemData]) -> Vec<Made> {
    let all = sweeps(systems);
    let mut out = Vec::new();
    let need = |name: &str, which: &[Parameter]| {
        skip(
            name,
            format!(
                "needs the base case and systems varying {} (runs found: {})",
                names(which),
                systems.len()
            ),
        )
    };
    let profile_fig = |name: &str, title: &str, which: &[Parameter]| -> Made {
        let chosen = pick(&all, which);
        if chosen.is_empty() {
            return Err(need(name, which));
        }
        let cols: Vec<(String, Vec<SystemData>)> = chosen
            .iter()
            .map(|s| (s.parameter.caption().to_string(), members(s, systems)))
            .collect();
        profile_sweeps(name, title, &cols)
    };
    // Fig. 3: dN/dt for the d0 and fill-height sweeps.
    let geo = [Parameter::D0, Parameter::FillHeight];
    let panels: Vec<Panel> = pick(&all, &geo)
        .iter()
        .enumerate()
        .filter_map(|(i, s)| {
            dndt_panel(
                &members(s, systems),
                &format!("({}) {}", (b'a' + i as u8) as char, s.parameter.caption()),
            )
        })
        .map(Panel::Xy)
        .collect();
    out.push(if panels.is_empty() {
        Err(need("fig03_dndt_sweeps", &geo))
    } else {
        let n = panels.len();
        Ok(Figure::new(
            "fig03_dndt_sweeps",
            "Fig. 3 analogue: dN/dt against time since the orifice opened",
            n,
            panels,
        ))
    });
    out.push(profile_fig(
        "fig05_geometry_sweeps",
        "Fig. 5 analogue: v_r, φ, σ_rr and k against r for hopper parameters",
        &[
            Parameter::D0,
            Parameter::ThetaWFixedR1,
            Parameter::ThetaW,
            Parameter::FillHeight,
        ],
    ));
    out.push(profile_fig(
        "fig06_particle_sweeps",
        "Fig. 6 analogue: v_r, φ, σ_rr and k against r for particle parameters",
        &[Parameter::MuP, Parameter::Kn, Parameter::Dp],
    ));
    out.push(fig07_exit_stress_sweeps(&all, systems));
    out.push(static_sweeps(&all, systems));
    // Figs. 9 and 10: rheology of the geometry (and stiffness) sweeps, then mu_p and d_p,
    // one column per sweep.
    for (name, which) in [
        (
            "fig09_mu_phi_of_i_hopper",
            &[
                Parameter::D0,
                Parameter::ThetaW,
                Parameter::FillHeight,
                Parameter::Kn,
            ][..],
        ),
        (
            "fig10_mu_phi_of_i_particles",
            &[Parameter::MuP, Parameter::Dp][..],
        ),
    ] {
        let chosen = pick(&all, which);
        out.push(if chosen.is_empty() {
            Err(need(name, which))
        } else {
            rheology_sweeps(name, &chosen, systems)
        });
    }
    let mu_p = pick(&all, &[Parameter::MuP]);
    match mu_p.first() {
        Some(s) => {
            let m = members(s, systems);
            out.push(fig11_rheology_vs_mu_p(&m));
            out.push(fig14_mu_i_vs_data(&m).map(|mut f| {
                f.name = "fig14_mu_i_vs_data_mu_p".into();
                f
            }));
        }
        None => {
            out.push(Err(need("fig11_rheology_vs_mu_p", &[Parameter::MuP])));
            out.push(Err(need("fig14_mu_i_vs_data_mu_p", &[Parameter::MuP])));
        }
    }
    out
}

/// Figs. 9 (c, d) and 10: mu(I) above phi(I), one column per sweep, each column the two
/// panels of [`fig09_rheology`] on the sweep's systems.
fn rheology_sweeps(name: &str, chosen: &[&Sweep], systems: &[SystemData]) -> Made {
    let cols = chosen.len();
    let mut mu = Vec::new();
    let mut phi = Vec::new();
    for (c, s) in chosen.iter().enumerate() {
        let Ok(fig) = fig09_rheology(&members(s, systems), name, &[]) else {
            continue;
        };
        let mut panels = fig.panels.into_iter();
        if let (Some(Panel::Xy(mut m)), Some(Panel::Xy(mut p))) = (panels.next(), panels.next()) {
            let caption = s.parameter.caption();
            m.caption = format!("({}) μ(I): {caption}", (b'a' + c as u8) as char);
            p.caption = format!("({}) φ(I): {caption}", (b'a' + (cols + c) as u8) as char);
            mu.push(Panel::Xy(m));
            phi.push(Panel::Xy(p));
        }
    }
    if mu.is_empty() {
        return Err(skip(
            name,
            "no sweep system has profile bins with a finite inertial number",
        ));
    }
    let n = mu.len();
    let captions: Vec<&str> = chosen.iter().map(|s| s.parameter.caption()).collect();
    Ok(Figure::new(
        name,
        &format!(
            "Figs. 9/10 analogue: μ and φ against I by sweep ({}); fits of Eqs. 26, 27 (solid) and the paper's Eq. 28 (dashed)",
            captions.join(", ")
        ),
        n,
        mu.into_iter().chain(phi).collect(),
    ))
}

/// The paper's fit of a Fig. 7 panel through `(x, y)`: a straight line, or for mu_p an
/// exponential `y = y0 exp(b x)` (a line through ln y). `None` with fewer than 3 points or a
/// failed fit.
fn exit_stress_fit(x: &[f64], y: &[f64], exponential: bool) -> Option<(String, f64, f64)> {
    if x.len() < 3 {
        return None;
    }
    if exponential {
        if y.iter().any(|&v| v <= 0.0) {
            return None;
        }
        let ln: Vec<f64> = y.iter().map(|v| v.ln()).collect();
        let f = fit_line("exit stress, exponential fit", x, &ln).ok()?;
        let (y0, b) = (f.params[0].exp(), f.params[1]);
        Some((format!("fit: {y0:.0} exp({b:.2} x)"), y0, b))
    } else {
        let f = fit_line("exit stress, straight-line fit", x, y).ok()?;
        let (a, b) = (f.params[0], f.params[1]);
        Some((format!("fit: {a:.0} {:+.0} x", b), a, b))
    }
}

/// Fig. 7: sigma_rr at the exit against d0, theta_w and mu_p with +- one standard error and
/// the paper's fits (straight lines; exponential for mu_p), and the fraction of the maximum
/// it is, one row per sweep.
fn fig07_exit_stress_sweeps(all: &[Sweep], systems: &[SystemData]) -> Made {
    const NAME: &str = "fig07_exit_stress_sweeps";
    let mut panels = Vec::new();
    for s in pick(all, &[Parameter::D0, Parameter::ThetaW, Parameter::MuP]) {
        let mut x = Vec::new();
        let mut y = Vec::new();
        let mut e = Vec::new();
        let mut f = Vec::new();
        let mut f_se = Vec::new();
        for &i in &s.members {
            let sys = &systems[i];
            let Some(avg) = &sys.analysis.profile else {
                continue;
            };
            let m = &avg.mean;
            if let Ok(ex) = exit_stress_fraction(
                &m.r,
                &m.sigma_rr,
                Some(&avg.se.sigma_rr),
                sys.scene.geometry.r1(),
            ) {
                x.push(s.parameter.value(sys.scene));
                y.push(ex.sigma_exit);
                e.push(
                    m.r.iter()
                        .position(|&r| r == ex.r_exit)
                        .map_or(f64::NAN, |b| avg.se.sigma_rr[b]),
                );
                f.push(ex.fraction);
                f_se.push(ex.fraction_se);
            }
        }
        if x.len() < 2 {
            continue;
        }
        let first = panels.len();
        let letter = |k: usize| (b'a' + (first + k) as u8) as char;
        let caption = s.parameter.caption();
        let mut stress = XyPanel::new(
            &format!("({}) exit stress: {caption}", letter(0)),
            Axis::linear(s.parameter.axis()),
            Axis::linear("σ_rr(r1) (dyn/cm²)"),
        )
        .with(Series::new("exit stress", &x, &y, Mark::Circle, 0).with_y_err(&e));
        let exponential = s.parameter == Parameter::MuP;
        if let Some((label, a, b)) = exit_stress_fit(&x, &y, exponential) {
            let (lo, hi) = x
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
                    (l.min(v), h.max(v))
                });
            stress = stress.with(Series::curve(
                &label,
                lo,
                hi,
                40,
                move |v| {
                    if exponential {
                        a * (b * v).exp()
                    } else {
                        a + b * v
                    }
                },
                Mark::Line,
                0,
            ));
        }
        panels.push(Panel::Xy(stress));
        panels.push(Panel::Xy(
            XyPanel::new(
                &format!("({}) exit / max σ_rr: {caption}", letter(1)),
                Axis::linear(s.parameter.axis()),
                Axis::linear("σ_rr(r1) / σ_rr,max (-)"),
            )
            .with(Series::new("fraction", &x, &f, Mark::Circle, 1).with_y_err(&f_se)),
        ));
    }
    if panels.is_empty() {
        return Err(skip(
            NAME,
            format!(
                "needs the base case and systems varying d0, θ_w or μ_p with flow profiles (runs found: {})",
                systems.len()
            ),
        ));
    }
    Ok(Figure::new(
        NAME,
        "Fig. 7 analogue: stress at the exit against system parameters (fits: straight lines; exponential for μ_p)",
        2,
        panels,
    ))
}

/// (caption, axis, column) of a static-bed panel.
type StaticQuantity = (
    &'static str,
    &'static str,
    fn(&crate::cg::CgFields) -> &Vec<f64>,
);

/// Fig. 8: the static bed's phi, sigma_rr and k for the mu_p and d_p sweeps.
fn static_sweeps(all: &[Sweep], systems: &[SystemData]) -> Made {
    const NAME: &str = "fig08_static_sweeps";
    let chosen = pick(all, &[Parameter::MuP, Parameter::Dp]);
    let cols = chosen.len();
    if cols == 0 {
        return Err(skip(
            NAME,
            format!(
                "needs the base case and systems varying μ_p or d_p (runs found: {})",
                systems.len()
            ),
        ));
    }
    let q: [StaticQuantity; 3] = [
        ("φ", label::PHI, |m| &m.phi),
        ("σ_rr", label::SIGMA_RR, |m| &m.sigma_rr),
        ("k", label::K, |m| &m.stress_ratio),
    ];
    let mut panels = vec![None; 3 * cols];
    for (c, s) in chosen.iter().enumerate() {
        for (row, (what, axis, col)) in q.iter().enumerate() {
            let mut p = XyPanel::new(
                &format!(
                    "({}) static {what}: {}",
                    (b'a' + (3 * c + row) as u8) as char,
                    s.parameter.caption()
                ),
                Axis::linear(label::R),
                Axis::linear(axis),
            );
            if row == 0 {
                p = p.legend_at(LegendAt::LowerRight);
            }
            for (i, m) in members(s, systems).iter().enumerate() {
                if let Some(avg) = &m.analysis.static_profile {
                    p = p.with(profile_series(m.label, avg, *col, Mark::nth_marker(i), i));
                }
            }
            panels[row * cols + c] = Some(Panel::Xy(p));
        }
    }
    Ok(Figure::new(
        NAME,
        "Fig. 8 analogue: static bed after the orifice closed",
        cols,
        panels.into_iter().flatten().collect(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::system;

    #[test]
    fn table_one_systems_fall_into_the_paper_sweeps() {
        let names = ["S1", "S2", "S6", "S12", "S18", "S20", "S24", "S28"];
        let scenes: Vec<HopperScene> = names.iter().map(|n| system(n).unwrap()).collect();
        let refs: Vec<&HopperScene> = scenes.iter().collect();
        let kinds: Vec<Option<Option<Parameter>>> = refs.iter().map(|s| varied(s, &refs)).collect();
        use Parameter::*;
        assert_eq!(
            kinds,
            vec![
                Some(Some(D0)),
                Some(None),
                Some(Some(ThetaW)),
                Some(Some(MuP)),
                Some(Some(Kn)),
                Some(Some(ThetaWFixedR1)),
                Some(Some(FillHeight)),
                Some(Some(Dp)),
            ]
        );
        let mut odd = system("S2").unwrap();
        odd.geometry.d0 = 1.0;
        odd.contact.mu_p = 0.2;
        assert_eq!(varied(&odd, &refs), None);
    }
}
