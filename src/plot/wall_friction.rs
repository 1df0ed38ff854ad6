//! Frictional walls (the paper's Fig. 17): the exit-stress fraction, A and mdot against the
//! orifice width for each wall friction mu_w in a study, and the flow across the wedge
//! (-r v_r / A against theta) of one system.

use super::spec::{Axis, Figure, LegendAt, Mark, Panel, Series, XyPanel};
use super::style::label;
use super::{Made, SystemData, skip};
use crate::analysis::Estimate;

/// Fig. 17 analogue: for each wall friction among `systems` (at least two, each with two
/// systems or more), (a) the exit-stress fraction, (b) A (the theta-mean fit, and the
/// centre-line A dashed where the analyses have it), (c) mdot, against d0.
pub fn fig17_wall_friction(systems: &[SystemData]) -> Made {
    const NAME: &str = "fig17_wall_friction";
    let mut mu_ws: Vec<f64> = systems.iter().map(|s| s.scene.wall.mu_w).collect();
    mu_ws.sort_by(f64::total_cmp);
    mu_ws.dedup();
    let groups: Vec<(f64, Vec<&SystemData>)> = mu_ws
        .iter()
        .map(|&mu| {
            let mut g: Vec<&SystemData> =
                systems.iter().filter(|s| s.scene.wall.mu_w == mu).collect();
            g.sort_by(|a, b| a.scene.geometry.d0.total_cmp(&b.scene.geometry.d0));
            (mu, g)
        })
        .filter(|(_, g)| g.len() >= 2)
        .collect();
    if groups.len() < 2 {
        return Err(skip(
            NAME,
            "needs systems at two wall frictions mu_w or more, two orifice widths each",
        ));
    }
    let mut scales: Vec<&str> = systems.iter().map(|s| s.scene.scale.name()).collect();
    scales.sort();
    scales.dedup();
    let d0_axis = || Axis::linear("orifice width d0 (cm)");
    let mut exit = XyPanel::new(
        "(a) exit stress σ_rr(r1) / max σ_rr",
        d0_axis(),
        Axis::linear("exit-stress fraction (-)"),
    )
    .legend_at(LegendAt::UpperRight);
    let mut a = XyPanel::new("(b) velocity constant A", d0_axis(), Axis::linear(label::A))
        .legend_at(LegendAt::UpperLeft);
    let mut mdot = XyPanel::new("(c) mass flow rate", d0_axis(), Axis::linear(label::MDOT))
        .legend_at(LegendAt::UpperLeft);
    for (i, (mu, g)) in groups.iter().enumerate() {
        let d0: Vec<f64> = g.iter().map(|s| s.scene.geometry.d0).collect();
        let column = |f: fn(&SystemData) -> Option<Estimate>| -> (Vec<f64>, Vec<f64>) {
            g.iter()
                .map(|s| {
                    f(s).map_or((f64::NAN, f64::NAN), |e| {
                        (e.value, e.se.unwrap_or(f64::NAN))
                    })
                })
                .unzip()
        };
        let name = format!("μ_w = {mu}");
        let mark = Mark::nth_marker(i);
        let (y, se) = column(|s| s.analysis.summary.exit_stress_fraction);
        exit = exit.with(Series::new(&name, &d0, &y, mark, i).with_y_err(&se));
        let (y, se) = column(|s| s.analysis.summary.a_fitted);
        a = a.with(Series::new(&format!("{name}, θ-mean"), &d0, &y, mark, i).with_y_err(&se));
        let (y, _) = column(|s| s.analysis.summary.a_centre_line);
        if y.iter().any(|v| v.is_finite()) {
            a = a.with(Series::new(
                &format!("{name}, centre line"),
                &d0,
                &y,
                Mark::Dashed,
                i,
            ));
        }
        let (y, se) = column(|s| s.analysis.summary.mdot_g_per_s);
        mdot = mdot.with(Series::new(&name, &d0, &y, mark, i).with_y_err(&se));
    }
    Ok(Figure::new(
        NAME,
        &format!(
            "Fig. 17 analogue: smooth and frictional side walls against d0 ({} scale)",
            scales.join(", ")
        ),
        3,
        vec![Panel::Xy(exit), Panel::Xy(a), Panel::Xy(mdot)],
    ))
}

/// The flow across the wedge of one system: -r v_r / A against theta at the radii of its
/// angular profiles (1 everywhere for the radial flow of Eq. 4).
pub fn fig_angular_profile(data: &SystemData) -> Made {
    const NAME: &str = "fig_angular_profile";
    let s = &data.analysis.summary;
    let (Some(a), false) = (s.a_fitted, data.analysis.angular.is_empty()) else {
        return Err(skip(NAME, "needs the 2-D map (map.csv) and a fitted A"));
    };
    let mut panel = XyPanel::new(
        &format!("μ_w = {}", data.scene.wall.mu_w),
        Axis::linear("θ (deg)"),
        Axis::linear("-r v_r / A (-)"),
    )
    // Frictional walls slow the grains beside them: the upper corners stay clear.
    .legend_at(LegendAt::UpperRight);
    for (i, p) in data.analysis.angular.iter().enumerate() {
        let theta: Vec<f64> = p.theta.iter().map(|t| t.to_degrees()).collect();
        let se: Vec<f64> = p.a_local_se.iter().map(|e| e / a.value).collect();
        panel = panel.with(
            Series::new(
                &format!("r = {:.2} cm", p.r),
                &theta,
                &p.relative_to(a.value),
                Mark::nth_marker(i),
                i,
            )
            .with_y_err(&se),
        );
    }
    Ok(Figure::new(
        NAME,
        &format!(
            "{}: flow across the wedge, A = {:.1} cm²/s (θ-mean fit)",
            data.label, a.value
        ),
        1,
        vec![Panel::Xy(panel)],
    ))
}
