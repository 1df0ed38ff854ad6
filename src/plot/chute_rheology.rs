//! The rheology of the inclined-plane runs (`analysis::chute::fit_chute_rheology`): each run's
//! bulk point in the mu(I) plane with each kind of grain's fitted Eq. 26, and the fitted mu_s
//! and a against mu_p (the paper's Fig. 11, from the chute instead of the hopper), with the
//! hopper runs' own fits beside when a study is given.

use super::spec::{Axis, Figure, LegendAt, Mark, Panel, Series, XyPanel};
use super::{Made, skip};
use crate::analysis::Study;
use crate::analysis::chute::{ChuteRheologyTable, dimensionless_stiffness, same_stiffness};

/// The figure's file name.
pub const NAME: &str = "fig_chute_rheology";

/// mu(I) of every kind of grain in `table` (panel a), mu_s and a against mu_p (panels b and c),
/// with the fits of `study`'s hopper runs of the base stiffness where given.
pub fn fig_chute_rheology(table: &ChuteRheologyTable, study: Option<&Study>) -> Made {
    if table.kinds.is_empty() {
        return Err(skip(NAME, "no kind of grain in the chute rheology"));
    }
    let i_max = table.kinds.iter().map(|k| k.i_range[1]).fold(0.0, f64::max) * 1.2;
    // Room on the right for the legend.
    let mut mu_i = XyPanel::new(
        "(a) bulk of each chute run and Eq. 26 fitted per kind of grain",
        Axis::linear("I").with_range(0.0, 1.8 * i_max),
        Axis::linear("μ"),
    )
    .legend_at(LegendAt::LowerRight);
    for (c, k) in table.kinds.iter().enumerate() {
        let i: Vec<f64> = k.runs.iter().map(|r| r.mean_i).collect();
        let mu: Vec<f64> = k.runs.iter().map(|r| r.mean_mu).collect();
        mu_i = mu_i
            .with(Series::new("", &i, &mu, Mark::nth_point(c), c))
            .with(Series::curve(
                &format!("μp = {}: μs = {:.3}, a = {:.2}", k.mu_p, k.mu_s, k.a),
                0.0,
                i_max,
                2,
                |x| k.mu_s + k.a * x,
                Mark::Line,
                c,
            ));
    }
    let mu_p: Vec<f64> = table.kinds.iter().map(|k| k.mu_p).collect();
    let param = |caption: &str, y: &str, chute: Vec<f64>, hopper: Option<(Vec<f64>, Vec<f64>)>| {
        let mut p = XyPanel::new(caption, Axis::linear("μp"), Axis::linear(y))
            .legend_at(LegendAt::LowerRight)
            .with(Series::new(
                "inclined plane",
                &mu_p,
                &chute,
                Mark::LineCircle,
                0,
            ));
        if let Some((x, v)) = hopper {
            p = p.with(Series::new("hopper runs", &x, &v, Mark::Triangle, 1));
        }
        Panel::Xy(p)
    };
    // The hopper runs of the chute's stiffness (S18 and S19 left out).
    let stiffness = table.kinds[0].stiffness;
    let hopper = |pick: fn(&crate::analysis::Summary) -> Option<f64>| {
        let study = study?;
        let (x, y): (Vec<f64>, Vec<f64>) = study
            .systems
            .iter()
            .filter(|s| {
                let (c, p) = (&s.scene.contact, &s.scene.particles);
                let k = dimensionless_stiffness(c.kn, p.rho_p, s.scene.g, p.d_p);
                same_stiffness(k, stiffness)
            })
            .filter_map(|s| Some((s.scene.contact.mu_p, pick(&s.analysis.summary)?)))
            .unzip();
        (!x.is_empty()).then_some((x, y))
    };
    let panels = vec![
        Panel::Xy(mu_i),
        param(
            "(b) μs of Eq. 26",
            "μs",
            table.kinds.iter().map(|k| k.mu_s).collect(),
            hopper(|s| s.mu_s.map(|e| e.value)),
        ),
        param(
            "(c) a of Eq. 26",
            "a",
            table.kinds.iter().map(|k| k.a).collect(),
            hopper(|s| s.a.map(|e| e.value)),
        ),
    ];
    Ok(Figure::new(
        NAME,
        "Rheology of the grains from the inclined plane (Eq. 26)",
        3,
        panels,
    ))
}
