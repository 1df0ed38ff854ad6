//! The exit closures against the runs: A predicted (leave-one-out) against each run's fitted A,
//! one panel per closure, every rheology source in each, with Eq. 29 and Savage's Eq. 8 in a
//! panel of their own.

use super::spec::{Axis, Figure, LegendAt, Mark, Panel, Series, XyPanel};
use super::{Made, skip};
use crate::analysis::closure::ClosureComparison;

/// Parity figure of [`crate::analysis::closure::compare_closures`]: predicted against fitted
/// A with the line of equality and +-5 % about it.
pub fn fig_closure_parity(cmp: &ClosureComparison) -> Made {
    const NAME: &str = "fig_closure_parity";
    if cmp.systems.is_empty() {
        return Err(skip(NAME, "no system with a fitted A"));
    }
    let finite = |v: &[f64]| {
        v.iter()
            .copied()
            .filter(|x| x.is_finite())
            .collect::<Vec<_>>()
    };
    let dem = &cmp.a_dem;
    let hi = finite(dem).into_iter().fold(0.0, f64::max) * 1.3;
    let lines = |panel: XyPanel| {
        panel
            .with(Series::curve("equality", 0.0, hi, 2, |x| x, Mark::Line, 6))
            .with(Series::curve(
                "±5 %",
                0.0,
                hi,
                2,
                |x| 1.05 * x,
                Mark::Dashed,
                6,
            ))
            .with(Series::curve("", 0.0, hi, 2, |x| 0.95 * x, Mark::Dashed, 6))
    };
    let axes = |caption: &str| {
        XyPanel::new(
            caption,
            Axis::linear("A fitted to the run (cm²/s)"),
            Axis::linear("A predicted (cm²/s)"),
        )
        .legend_at(LegendAt::UpperLeft)
    };
    // Each closure once, in the order of the first rheology's columns.
    let mut closures: Vec<&str> = Vec::new();
    for c in &cmp.columns {
        if !closures.contains(&c.closure.as_str()) {
            closures.push(&c.closure);
        }
    }
    let mut panels = Vec::new();
    for name in closures {
        let mut panel = lines(axes(name));
        for (i, c) in cmp.columns.iter().filter(|c| c.closure == name).enumerate() {
            let pred: Vec<f64> = c
                .rows
                .iter()
                .map(|r| r.a_predicted.unwrap_or(f64::NAN))
                .collect();
            let source = match c.rheology {
                Some(r) => format!("{} rheology", r.name()),
                None => "no rheology".to_string(),
            };
            panel = panel.with(Series::new(
                &format!(
                    "{source}: max {:.1} %, RMS {:.1} %",
                    100.0 * c.max_abs_error,
                    100.0 * c.rms_error
                ),
                dem,
                &pred,
                Mark::nth_point(i),
                i,
            ));
        }
        panels.push(Panel::Xy(panel));
    }
    let savage: Vec<f64> = cmp.a_savage.iter().map(|a| a.unwrap_or(f64::NAN)).collect();
    panels.push(Panel::Xy(
        lines(axes("Eq. 29 and Savage (Eq. 8)"))
            .with(Series::new(
                "Eq. 29, paper's constants",
                dem,
                &cmp.a_eq29,
                Mark::Square,
                2,
            ))
            .with(Series::new("Eq. 8, fitted k", dem, &savage, Mark::Cross, 3)),
    ));
    Ok(Figure::new(
        NAME,
        &format!(
            "Exit closures, leave-one-out, against the runs ({} systems)",
            cmp.systems.len()
        ),
        3,
        panels,
    ))
}
