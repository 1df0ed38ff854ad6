//! The velocity constant across systems: A against the system parameters with the
//! correlation Eq. 29 (Fig. 15), and the mass flow rate against A theta_w L_y with the
//! effective exit density (Fig. 16). The paper's Table II points are drawn as such, beside
//! the points of the runs analysed here.

use super::spec::{Axis, Figure, LegendAt, Mark, Panel, Series, XyPanel};
use super::style::label;
use super::sweep::{Parameter, varied};
use super::{Made, SystemData, skip, system_list};
use crate::fit::{CorrelationPoint, FlowPoint, fit_correlation, fit_exit_density};
use crate::scene::{HopperScene, system};
use crate::theory::correlation::VelocityCorrelation;
use crate::theory::table_two::{TableTwoRow, table_two};

/// Table II with each row's full-scale scene (Table I).
fn paper_rows() -> Vec<(TableTwoRow, HopperScene)> {
    table_two()
        .unwrap_or_default()
        .into_iter()
        .filter_map(|r| system(&r.system).ok().map(|s| (r, s)))
        .collect()
}

fn point(s: &HopperScene, a: f64) -> CorrelationPoint {
    CorrelationPoint {
        g: s.g,
        r1: s.geometry.r1(),
        d_p: s.particles.d_p,
        r2: s.geometry.r2,
        mu_p: s.contact.mu_p,
        a,
    }
}

fn predict(c: &VelocityCorrelation, s: &HopperScene) -> f64 {
    c.predict_a(
        s.g,
        s.geometry.r1(),
        s.particles.d_p,
        s.geometry.r2,
        s.contact.mu_p,
    )
}

/// The Table II systems of one panel of Fig. 15 (the base case S2 in every panel).
fn paper_members(p: &[Parameter], rows: &[(TableTwoRow, HopperScene)]) -> Vec<usize> {
    let all: Vec<(usize, Option<Option<Parameter>>)> = rows
        .iter()
        .enumerate()
        .map(|(i, (_, s))| (i, paper_kind(s)))
        .collect();
    all.into_iter()
        .filter(|(_, k)| *k == Some(None) || k.is_some_and(|k| k.is_some_and(|k| p.contains(&k))))
        .map(|(i, _)| i)
        .collect()
}

/// What a full-scale Table I system varies (fill height 10 cm is the base).
fn paper_kind(s: &HopperScene) -> Option<Option<Parameter>> {
    let base = system("S2").ok()?;
    let d = |a: f64, b: f64| (a - b).abs() > 1e-6 * a.abs().max(1.0);
    let g = (&s.geometry, &base.geometry);
    let diffs = [
        d(g.0.d0, g.1.d0),
        d(g.0.theta_w_deg, g.1.theta_w_deg),
        (g.0.fill_height() - g.1.fill_height()).abs() > 0.05,
        d(s.contact.mu_p, base.contact.mu_p),
        d(s.particles.d_p, base.particles.d_p),
    ];
    match diffs {
        [false, false, false, false, false] => Some(None),
        [true, false, false, false, false] => Some(Some(Parameter::D0)),
        [false, true, false, false, false] => Some(Some(Parameter::ThetaW)),
        [true, true, false, false, false] => Some(Some(Parameter::ThetaWFixedR1)),
        [false, false, true, false, false] => Some(Some(Parameter::FillHeight)),
        [false, false, false, true, false] => Some(Some(Parameter::MuP)),
        [false, false, false, false, true] => Some(Some(Parameter::Dp)),
        _ => None,
    }
}

/// One panel of Fig. 15: the x value of a scene, its description, and the scene at x with
/// the base case's other parameters (for the Eq. 29 curve).
struct Fig15Panel {
    caption: &'static str,
    axis: &'static str,
    params: &'static [Parameter],
    x: fn(&HopperScene) -> f64,
    at: fn(&HopperScene, f64) -> HopperScene,
}

const PANELS: [Fig15Panel; 4] = [
    Fig15Panel {
        caption: "(a) A against r1 (d0, θ_w varied)",
        axis: "exit radius r1 (cm)",
        params: &[Parameter::D0, Parameter::ThetaW, Parameter::ThetaWFixedR1],
        x: |s| s.geometry.r1(),
        at: |b, r1| {
            let mut s = b.clone();
            let half = (0.5 * s.geometry.theta_w()).sin();
            s.geometry.d0 = 2.0 * r1 * half;
            s.geometry.r2 = r1 + b.geometry.fill_height();
            s
        },
    },
    Fig15Panel {
        caption: "(b) A against μ_p",
        axis: "particle friction μ_p (-)",
        params: &[Parameter::MuP],
        x: |s| s.contact.mu_p,
        at: |b, m| {
            let mut s = b.clone();
            s.contact.mu_p = m;
            s
        },
    },
    Fig15Panel {
        caption: "(c) A against r2",
        axis: "free-surface radius r2 (cm)",
        params: &[Parameter::FillHeight],
        x: |s| s.geometry.r2,
        at: |b, r2| {
            let mut s = b.clone();
            s.geometry.r2 = r2;
            s
        },
    },
    Fig15Panel {
        caption: "(d) A against d_p",
        axis: "particle diameter d_p (cm)",
        params: &[Parameter::Dp],
        x: |s| s.particles.d_p,
        at: |b, d| {
            let mut s = b.clone();
            s.particles.d_p = d;
            s
        },
    },
];

/// Fig. 15: A against r1, mu_p, r2 and d_p for the paper's Table II systems (markers) and
/// the runs analysed here (the base case and the members of each sweep), with Eq. 29 (the
/// paper's constants, solid; refitted here to Table II with `fit::fit_correlation`, dashed;
/// refitted to our runs when 6 or more have a fitted A), plus (e) A fitted against A from
/// Eq. 29 for every system.
pub fn fig15_velocity_constant(systems: &[SystemData]) -> Made {
    const NAME: &str = "fig15_velocity_constant";
    let rows = paper_rows();
    if rows.is_empty() {
        return Err(skip(NAME, "Table II or Table I could not be read"));
    }
    let Ok(base) = system("S2") else {
        return Err(skip(NAME, "no base case S2 in Table I"));
    };
    let paper = VelocityCorrelation::paper();
    let paper_pts: Vec<CorrelationPoint> = rows.iter().map(|(r, s)| point(s, r.a_fitted)).collect();
    let refit = fit_correlation(&paper_pts, None).ok();
    let ours: Vec<(&SystemData, f64, f64)> = systems
        .iter()
        .filter_map(|s| {
            let sum = &s.analysis.summary;
            sum.a_fitted.map(|a| (s, a.value, a.se.unwrap_or(f64::NAN)))
        })
        .collect();
    let our_fit = (ours.len() >= 6)
        .then(|| {
            fit_correlation(
                &ours
                    .iter()
                    .map(|(s, a, _)| point(s.scene, *a))
                    .collect::<Vec<_>>(),
                None,
            )
            .ok()
        })
        .flatten();
    let scenes: Vec<&HopperScene> = systems.iter().map(|s| s.scene).collect();
    let mut panels = Vec::new();
    for p in &PANELS {
        let idx = paper_members(p.params, &rows);
        let x: Vec<f64> = idx.iter().map(|&i| (p.x)(&rows[i].1)).collect();
        let y: Vec<f64> = idx.iter().map(|&i| rows[i].0.a_fitted).collect();
        let (lo, hi) = x
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let pad = 0.1 * (hi - lo).max(1e-3);
        // The parameters are non-negative (mu_p starts at 0).
        let lo = (lo - pad).max(0.0) + pad;
        let mut panel = XyPanel::new(p.caption, Axis::linear(p.axis), Axis::linear(label::A))
            .with(Series::new("paper, Table II", &x, &y, Mark::Square, 6))
            .with(Series::curve(
                "Eq. 29, paper's constants",
                lo - pad,
                hi + pad,
                80,
                |v| predict(&paper, &(p.at)(&base, v)),
                Mark::Line,
                0,
            ));
        if let Some(f) = &refit {
            panel = panel.with(Series::curve(
                "Eq. 29 refitted to Table II",
                lo - pad,
                hi + pad,
                80,
                |v| predict(&f.correlation, &(p.at)(&base, v)),
                Mark::Dashed,
                1,
            ));
        }
        let mine: Vec<&(&SystemData, f64, f64)> = ours
            .iter()
            .filter(|(s, _, _)| match varied(s.scene, &scenes) {
                Some(None) => true,
                Some(Some(k)) => p.params.contains(&k),
                None => false,
            })
            .collect();
        if !mine.is_empty() {
            let mx: Vec<f64> = mine.iter().map(|(s, _, _)| (p.x)(s.scene)).collect();
            let my: Vec<f64> = mine.iter().map(|m| m.1).collect();
            let me: Vec<f64> = mine.iter().map(|m| m.2).collect();
            let names: Vec<&str> = mine.iter().map(|m| m.0.label).collect();
            panel = panel.with(
                Series::new(
                    &format!("this work: {}", system_list(&names)),
                    &mx,
                    &my,
                    Mark::Circle,
                    2,
                )
                .with_y_err(&me),
            );
        }
        // A falls with mu_p and d_p (the upper right is free) and rises with r1 and r2 (the
        // upper left is free; the lower right holds reduced-scale runs below the paper's).
        panels.push(Panel::Xy(panel.legend_at(
            if p.params.contains(&Parameter::MuP) || p.params.contains(&Parameter::Dp) {
                LegendAt::UpperRight
            } else {
                LegendAt::UpperLeft
            },
        )));
    }
    // (e) parity.
    let px: Vec<f64> = rows.iter().map(|(_, s)| predict(&paper, s)).collect();
    let py: Vec<f64> = rows.iter().map(|(r, _)| r.a_fitted).collect();
    let mut parity = XyPanel::new(
        "(e) A fitted against Eq. 29 (paper's constants)",
        Axis::linear("A from Eq. 29 (cm²/s)"),
        Axis::linear("A fitted (cm²/s)"),
    )
    .with(Series::new("paper, Table II", &px, &py, Mark::Square, 6))
    .legend_at(LegendAt::UpperLeft);
    let ox: Vec<f64> = ours
        .iter()
        .map(|(s, _, _)| predict(&paper, s.scene))
        .collect();
    let oy: Vec<f64> = ours.iter().map(|o| o.1).collect();
    if !ours.is_empty() {
        let oe: Vec<f64> = ours.iter().map(|o| o.2).collect();
        parity = parity.with(Series::new("this work", &ox, &oy, Mark::Circle, 2).with_y_err(&oe));
    }
    let top = px
        .iter()
        .chain(&py)
        .chain(&ox)
        .chain(&oy)
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    parity = parity.with(Series::new(
        "A fitted = Eq. 29",
        &[0.0, top],
        &[0.0, top],
        Mark::Dashed,
        8,
    ));
    panels.push(Panel::Xy(parity));
    let mut title = "Fig. 15 analogue: velocity constant A and Eq. 29".to_string();
    if let Some(f) = &refit {
        let c = f.correlation;
        title += &format!(
            " (refit to Table II: C_A {:.2}, a1 {:.2}, a2 {:.2}, a3 {:.2}, μ_p0 {:.2})",
            c.c_a, c.a1, c.a2, c.a3, c.mu_p0
        );
    }
    if let Some(f) = &our_fit {
        let c = f.correlation;
        panels.push(Panel::Xy(
            XyPanel::new(
                "(f) our runs: A fitted against Eq. 29 refitted to them",
                Axis::linear("A from Eq. 29, our fit (cm²/s)"),
                Axis::linear("A fitted (cm²/s)"),
            )
            .with(Series::new(
                &format!(
                    "C_A {:.2}, a1 {:.2}, a2 {:.2}, a3 {:.2}, μ_p0 {:.2}",
                    c.c_a, c.a1, c.a2, c.a3, c.mu_p0
                ),
                &ours
                    .iter()
                    .map(|(s, _, _)| predict(&c, s.scene))
                    .collect::<Vec<_>>(),
                &oy,
                Mark::Circle,
                2,
            ))
            .with(Series::new(
                "A fitted = Eq. 29",
                &[0.0, top],
                &[0.0, top],
                Mark::Dashed,
                8,
            ))
            .legend_at(LegendAt::UpperLeft),
        ));
    }
    Ok(Figure::new(NAME, &title, 3, panels))
}

/// Fig. 16: mdot against A theta_w L_y for Table II (A fitted, Table I's theta_w and L_y)
/// and for the runs here (with +- one standard error), each with the line mdot = rho A
/// theta_w L_y of its fitted exit density (Eq. 10).
pub fn fig16_mass_flow_rate(systems: &[SystemData]) -> Made {
    const NAME: &str = "fig16_mass_flow_rate";
    let rows = paper_rows();
    let paper: Vec<FlowPoint> = rows
        .iter()
        .map(|(r, s)| FlowPoint {
            mdot: r.mdot,
            a: r.a_fitted,
            theta_w: s.geometry.theta_w(),
            l_y: s.geometry.l_y,
        })
        .collect();
    let ours: Vec<(&SystemData, FlowPoint, f64, f64)> = systems
        .iter()
        .filter_map(|s| {
            let m = &s.analysis.summary;
            let g = &s.scene.geometry;
            let (mdot, a) = (m.mdot_g_per_s?, m.a_fitted?);
            Some((
                s,
                FlowPoint {
                    mdot: mdot.value,
                    a: a.value,
                    theta_w: g.theta_w(),
                    l_y: g.l_y,
                },
                mdot.se.unwrap_or(f64::NAN),
                a.se.unwrap_or(f64::NAN) * g.theta_w() * g.l_y,
            ))
        })
        .collect();
    if paper.is_empty() && ours.is_empty() {
        return Err(skip(
            NAME,
            "no flow rates: Table II unreadable and no run has mdot and A",
        ));
    }
    let x = |p: &FlowPoint| p.a * p.theta_w * p.l_y;
    let rho_p = systems.first().map_or(2.5, |s| s.scene.particles.rho_p);
    let mut panel = XyPanel::new(
        "mdot against A θ_w L_y",
        Axis::linear("A θ_w L_y (cm³/s)"),
        Axis::linear(label::MDOT),
    )
    .legend_at(LegendAt::UpperLeft);
    let px: Vec<f64> = paper.iter().map(x).collect();
    let top = px
        .iter()
        .chain(ours.iter().map(|o| x(&o.1)).collect::<Vec<_>>().iter())
        .copied()
        .fold(0.0, f64::max)
        * 1.05;
    panel = panel.with(Series::new(
        "paper, Table II",
        &px,
        &paper.iter().map(|p| p.mdot).collect::<Vec<_>>(),
        Mark::Square,
        6,
    ));
    if let Ok(f) = fit_exit_density(&paper, rho_p) {
        panel = panel.with(Series::curve(
            &format!(
                "fit to Table II: ρ = {:.3} ± {:.3} g/cm³ (φ1 = {:.3})",
                f.rho, f.rho_se, f.phi1
            ),
            0.0,
            top,
            2,
            |v| f.rho * v,
            Mark::Line,
            0,
        ));
    }
    if !ours.is_empty() {
        let ox: Vec<f64> = ours.iter().map(|o| x(&o.1)).collect();
        let oy: Vec<f64> = ours.iter().map(|o| o.1.mdot).collect();
        let names: Vec<&str> = ours.iter().map(|o| o.0.label).collect();
        panel = panel.with(
            Series::new(
                &format!("this work: {}", system_list(&names)),
                &ox,
                &oy,
                Mark::Circle,
                2,
            )
            .with_y_err(&ours.iter().map(|o| o.2).collect::<Vec<_>>())
            .with_x_err(&ours.iter().map(|o| o.3).collect::<Vec<_>>()),
        );
        let pts: Vec<FlowPoint> = ours.iter().map(|o| o.1).collect();
        if let Ok(f) = fit_exit_density(&pts, rho_p) {
            panel = panel.with(Series::curve(
                &format!("fit to this work: ρ = {:.3} ± {:.3} g/cm³", f.rho, f.rho_se),
                0.0,
                top,
                2,
                |v| f.rho * v,
                Mark::Dashed,
                2,
            ));
        }
    }
    Ok(Figure::new(
        NAME,
        "Fig. 16 analogue: mass flow rate against A θ_w L_y (Eq. 10)",
        1,
        vec![Panel::Xy(panel)],
    ))
}
