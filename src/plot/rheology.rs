//! The mu-I rheology: mu and phi against I with the fits of Eqs. 26-28 (Figs. 9, 10), the
//! fitted constants against mu_p (Fig. 11), and the mu-I model's variants (Fig. 13).

use super::spec::{Axis, Figure, LegendAt, Mark, Panel, Series, Span, XyPanel};
use super::style::label;
use super::{Made, SystemData, skip, system_list};
use crate::analysis::{Analysis, Estimate};
use crate::fit::inclined_plane::RheologyPoint;
use crate::fit::{CentralRegion, I_MIN, fit_jop};
use crate::scene::HopperScene;
use crate::theory::rheology::PHI_MIN_DEFAULT;
use crate::theory::{
    FrictionLaw, JopFriction, LinearFriction, MuILaw, MuIModel, OdeOptions, SolidFraction,
};

/// The bins of a system's flow profile that carry rheology data: below the free-surface
/// layer (as `analysis::rheology_fits` selects them), finite I > 0. Returns (I, mu, mu_se, phi,
/// phi_se).
fn rheology_bins(s: &SystemData) -> Vec<[f64; 5]> {
    let Some(avg) = &s.analysis.profile else {
        return Vec::new();
    };
    let (m, se) = (&avg.mean, &avg.se);
    let sum = &s.analysis.summary;
    let region =
        CentralRegion::between_boundary_layers(sum.r1_cm, sum.r2_cm, s.scene.particles.d_p);
    (0..m.len())
        .filter(|&b| {
            m.r[b] <= region.r_hi && m.inertial_number[b].is_finite() && m.inertial_number[b] > 0.0
        })
        .map(|b| {
            [
                m.inertial_number[b],
                m.friction[b],
                se.friction[b],
                m.phi[b],
                se.phi[b],
            ]
        })
        .collect()
}

/// Most systems whose fits of Eqs. 26 and 27 are named in the legend of Figs. 9 and 10.
const FITS_IN_LEGEND: usize = 5;

/// Figs. 9 and 10: mu(I) and phi(I) of each system's bins (markers, +- one se), the fits of
/// Eqs. 26 and 27 over I > 0.02 (solid), the paper's inclined-plane Jop law (Eq. 28,
/// mu_s = 0.364, mu_m = 0.968, I0 = 0.875; dashed), and inclined-plane points when given,
/// with Eq. 28 fitted to them (legend: mu_s, mu_m, I0 +- se; the title says why when the fit
/// fails, as it may with one or two angles).
pub fn fig09_rheology(
    systems: &[SystemData],
    name: &str,
    inclined: &[(String, Vec<RheologyPoint>)],
) -> Made {
    let data: Vec<(&SystemData, Vec<[f64; 5]>)> = systems
        .iter()
        .map(|s| (s, rheology_bins(s)))
        .filter(|(_, b)| !b.is_empty())
        .collect();
    if data.is_empty() && inclined.iter().all(|(_, p)| p.is_empty()) {
        return Err(skip(name, "no profile bins with a finite inertial number"));
    }
    let i_max = data
        .iter()
        .flat_map(|(_, b)| b.iter().map(|x| x[0]))
        .chain(inclined.iter().flat_map(|(_, p)| p.iter().map(|x| x.i)))
        .fold(0.0, f64::max);
    let below = Span {
        label: format!("I < {I_MIN} (not fitted)"),
        x0: 0.0,
        x1: I_MIN,
        alternate: true,
    };
    // Upper left: the points rise to the right and the lower left holds the quasi-static bins.
    let mut mu = XyPanel::new("(a) μ(I)", Axis::linear(label::I), Axis::linear(label::MU))
        .legend_at(LegendAt::UpperLeft);
    let mut phi = XyPanel::new("(b) φ(I)", Axis::linear(label::I), Axis::linear(label::PHI))
        .legend_at(LegendAt::LowerLeft);
    mu.spans.push(below.clone());
    phi.spans.push(below);
    // With many systems the fits go unnamed (Fig. 11 gives their constants), so that the
    // legend stays inside the panel.
    let many = data.len() > FITS_IN_LEGEND;
    let fit_label = |text: String| if many { String::new() } else { text };
    for (i, (s, b)) in data.iter().enumerate() {
        let col = |j: usize| b.iter().map(|x| x[j]).collect::<Vec<f64>>();
        let mark = Mark::nth_point(i);
        mu = mu.with(Series::new(s.label, &col(0), &col(1), mark, i).with_y_err(&col(2)));
        phi = phi.with(Series::new(s.label, &col(0), &col(3), mark, i).with_y_err(&col(4)));
        let sum = &s.analysis.summary;
        if let (Some(mu_s), Some(a)) = (sum.mu_s, sum.a) {
            let (mu_s, a) = (mu_s.value, a.value);
            mu = mu.with(Series::curve(
                &fit_label(format!("Eq. 26: {mu_s:.3} + {a:.2} I")),
                I_MIN,
                i_max,
                50,
                |x| mu_s + a * x,
                Mark::Line,
                i,
            ));
        }
        if let (Some(phi0), Some(c)) = (sum.phi0, sum.c) {
            let (phi0, c) = (phi0.value, c.value);
            phi = phi.with(Series::curve(
                &fit_label(format!("Eq. 27: {phi0:.3} - {c:.2} I")),
                I_MIN,
                i_max,
                50,
                |x| phi0 - c * x,
                Mark::Line,
                i,
            ));
        }
    }
    let n = data.len();
    for (j, (what, pts)) in inclined.iter().enumerate() {
        let i: Vec<f64> = pts.iter().map(|p| p.i).collect();
        mu = mu.with(Series::new(
            &format!("inclined plane {what}"),
            &i,
            &pts.iter().map(|p| p.mu).collect::<Vec<_>>(),
            Mark::OpenCircle,
            n + j,
        ));
        phi = phi.with(Series::new(
            &format!("inclined plane {what}"),
            &i,
            &pts.iter().map(|p| p.phi).collect::<Vec<_>>(),
            Mark::OpenCircle,
            n + j,
        ));
    }
    let jop = JopFriction::paper();
    mu = mu.with(Series::curve(
        "Eq. 28, paper's inclined-plane fit",
        0.0,
        i_max,
        80,
        |x| jop.friction(x),
        Mark::Dashed,
        6,
    ));
    let mut inclined_note = String::new();
    if !inclined.is_empty() {
        inclined_note.push_str(" and inclined plane");
        let (i, m): (Vec<f64>, Vec<f64>) = inclined
            .iter()
            .flat_map(|(_, p)| p.iter().map(|x| (x.i, x.mu)))
            .unzip();
        match fit_jop(&i, &m, 0.0, None) {
            Ok(f)
                if [f.mu_s_se, f.mu_m_se, f.i0_se]
                    .iter()
                    .all(|e| e.is_finite()) =>
            {
                let law = f.law;
                mu = mu.with(Series::curve(
                    &format!(
                        "Eq. 28 fit, incl. plane: {:.3}±{:.3}, {:.2}±{:.2}, {:.2}±{:.2}",
                        law.mu_s, f.mu_s_se, law.mu_m, f.mu_m_se, law.i0, f.i0_se
                    ),
                    0.0,
                    i_max,
                    80,
                    |x| law.friction(x),
                    Mark::Line,
                    7,
                ));
            }
            Ok(_) => inclined_note.push_str(" (Eq. 28 not fitted: its errors are not finite)"),
            Err(e) => inclined_note.push_str(&format!(" (Eq. 28 not fitted: {e})")),
        }
    }
    let names: Vec<&str> = data.iter().map(|(s, _)| s.label).collect();
    Ok(Figure::new(
        name,
        &format!(
            "Figs. 9/10 analogue: μ and φ against I, hopper flow ({}){inclined_note}",
            system_list(&names),
        ),
        2,
        vec![Panel::Xy(mu), Panel::Xy(phi)],
    ))
}

/// Fig. 11: the fitted constants of Eqs. 26 and 27 against the particle friction mu_p, with
/// +- one standard error. Needs two or more values of mu_p.
pub fn fig11_rheology_vs_mu_p(systems: &[SystemData]) -> Made {
    const NAME: &str = "fig11_rheology_vs_mu_p";
    let mut rows: Vec<(f64, &crate::analysis::Summary)> = systems
        .iter()
        .filter(|s| s.analysis.summary.mu_s.is_some() || s.analysis.summary.phi0.is_some())
        .map(|s| (s.scene.contact.mu_p, &s.analysis.summary))
        .collect();
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut distinct: Vec<f64> = rows.iter().map(|r| r.0).collect();
    distinct.dedup();
    if distinct.len() < 2 {
        return Err(skip(
            NAME,
            format!(
                "needs fitted rheology for 2 or more values of mu_p, found {}",
                distinct.len()
            ),
        ));
    }
    let x: Vec<f64> = rows.iter().map(|r| r.0).collect();
    // The values and the errors of one estimate of every row, NaN where missing.
    let get = |f: fn(&crate::analysis::Summary) -> Option<Estimate>| -> (Vec<f64>, Vec<f64>) {
        rows.iter()
            .map(|r| {
                let (v, se) = Estimate::split(f(r.1));
                (v.unwrap_or(f64::NAN), se.unwrap_or(f64::NAN))
            })
            .unzip()
    };
    let ((mu_s, mu_s_se), (a, a_se)) = (get(|s| s.mu_s), get(|s| s.a));
    let ((phi0, phi0_se), (c, c_se)) = (get(|s| s.phi0), get(|s| s.c));
    let panel_a = XyPanel::new(
        "(a) μ_s and a of Eq. 26",
        Axis::linear("particle friction μ_p (-)"),
        Axis::linear("fitted constant (-)"),
    )
    .with(Series::new("μ_s", &x, &mu_s, Mark::LineCircle, 0).with_y_err(&mu_s_se))
    .with(Series::new("a", &x, &a, Mark::Triangle, 1).with_y_err(&a_se));
    let panel_b = XyPanel::new(
        "(b) φ0 and c of Eq. 27",
        Axis::linear("particle friction μ_p (-)"),
        Axis::linear("fitted constant (-)"),
    )
    .with(Series::new("φ0", &x, &phi0, Mark::LineCircle, 0).with_y_err(&phi0_se))
    .with(Series::new("c", &x, &c, Mark::Triangle, 1).with_y_err(&c_se));
    Ok(Figure::new(
        NAME,
        "Fig. 11 analogue: fitted rheology against μ_p",
        2,
        vec![Panel::Xy(panel_a), Panel::Xy(panel_b)],
    ))
}

/// The mu-I model of a system with its fitted A and rheology (Eqs. 18, 26, 27), the way the
/// analysis builds it: exit at r1, free surface at the measured r2.
fn fitted_model(analysis: &Analysis, scene: &HopperScene, law: Option<MuILaw>) -> Option<MuIModel> {
    let s = &analysis.summary;
    let (a_fit, phi0, c) = (s.a_fitted?.value, s.phi0?.value, s.c?.value);
    let law = match law {
        Some(l) => l,
        None => MuILaw::Linear(LinearFriction::new(s.mu_s?.value, s.a?.value).ok()?),
    };
    let sf = SolidFraction::new(phi0, c.max(0.0), PHI_MIN_DEFAULT.min(phi0)).ok()?;
    MuIModel::new(
        law,
        sf,
        scene.particles.rho_p,
        scene.particles.d_p,
        scene.g,
        a_fit,
        scene.geometry.r1(),
        s.r2_cm,
    )
    .ok()
}

/// Root tolerance (in ln I) of Eq. 19 in the figures.
const APPROX_TOL: f64 = 1e-10;

/// Fig. 13 for one system: sigma_rr of the mu-I model's variants, (a) with the fitted
/// linear law (Eq. 26) and (b) with the paper's Jop law (Eq. 28): full solution (Eq. 18),
/// approximate solution (Eq. 19), pure friction (Eq. 19 with a = 0), no inertia (Eq. 18
/// without the rho A^2/r^3 terms); the data as markers.
pub fn fig13_mu_i_variants(analysis: &Analysis, scene: &HopperScene) -> Made {
    const NAME: &str = "fig13_mu_i_variants";
    let Some(linear) = fitted_model(analysis, scene, None) else {
        return Err(skip(NAME, "no fitted A (Eq. 4) and rheology (Eqs. 26-27)"));
    };
    let jop = fitted_model(analysis, scene, Some(MuILaw::Jop(JopFriction::paper())))
        .expect("the linear model built");
    let n = 120;
    let radii: Vec<f64> = (0..=n)
        .map(|i| linear.r1 + (linear.r2 - linear.r1) * i as f64 / n as f64)
        .collect();
    let mut panels = Vec::new();
    for (caption, model) in [
        (
            format!(
                "(a) linear law μ = {:.3} + {:.2} I (fitted)",
                analysis.summary.mu_s.map_or(f64::NAN, |e| e.value),
                analysis.summary.a.map_or(f64::NAN, |e| e.value)
            ),
            linear,
        ),
        ("(b) Jop law, paper's inclined-plane fit".to_string(), jop),
    ] {
        let mut p = XyPanel::new(
            &caption,
            Axis::linear(label::R),
            Axis::linear(label::SIGMA_RR),
        );
        if let Some(avg) = &analysis.profile {
            p = p.with(super::profiles::profile_series(
                "DEM data",
                avg,
                |m| &m.sigma_rr,
                Mark::Circle,
                6,
            ));
        }
        let opts = OdeOptions::default();
        let sig = |pts: &[crate::theory::ProfilePoint]| {
            pts.iter().map(|q| q.sigma_rr).collect::<Vec<f64>>()
        };
        let variants: [(&str, Mark, Option<Vec<crate::theory::ProfilePoint>>); 4] = [
            (
                "full solution (Eq. 18)",
                Mark::Line,
                model.solve(&radii, &opts).ok().map(|s| s.points),
            ),
            (
                "approximate (Eq. 19)",
                Mark::Dashed,
                model.approximate(&radii, APPROX_TOL).ok(),
            ),
            (
                "pure friction (Eq. 19, a = 0)",
                Mark::Dashed,
                model.pure_friction().approximate(&radii, APPROX_TOL).ok(),
            ),
            (
                "no inertia (Eq. 18, A = 0)",
                Mark::Line,
                model
                    .without_inertia()
                    .solve(&radii, &opts)
                    .ok()
                    .map(|s| s.points),
            ),
        ];
        for (k, (name, mark, pts)) in variants.into_iter().enumerate() {
            if let Some(pts) = pts {
                p = p.with(Series::new(name, &radii, &sig(&pts), mark, k));
            }
        }
        // Headroom above the curves for the five-line legend, which would otherwise cover the
        // curves' maxima in the middle of the hopper.
        let top = p
            .series
            .iter()
            .flat_map(|s| {
                let e = s.y_err.as_deref();
                s.points
                    .iter()
                    .enumerate()
                    .map(move |(i, q)| q[1] + e.and_then(|e| e.get(i)).copied().unwrap_or(0.0))
            })
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        if top > 0.0 {
            p.y = p.y.with_range(0.0, 1.45 * top);
        }
        panels.push(Panel::Xy(p));
    }
    Ok(Figure::new(
        NAME,
        &format!(
            "Fig. 13 analogue: μ-I model variants, {} (A = {:.1} cm²/s fitted)",
            analysis.summary.system, linear.velocity_constant
        ),
        2,
        panels,
    ))
}
