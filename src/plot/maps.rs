//! Fig. 4: 2-D maps over the hopper's x-z plane of the flow fields (square bins of side d_p),
//! with the wedge walls and the orifice outlined and the measured free surface dashed.

use super::spec::{Figure, MapPanel, Panel};
use super::style::label;
use super::{Made, skip};
use crate::analysis::Analysis;
use crate::cg::CgFields;
use crate::scene::HopperScene;

const NAME: &str = "fig04_maps";

/// One field of Fig. 4.
struct MapField<'a> {
    /// Panel letter, e.g. `(a)`.
    letter: &'static str,
    /// Colour-bar description with units.
    label: &'static str,
    column: &'a [f64],
    /// Diverging colours about zero.
    signed: bool,
    /// Coloured by log10 of the value.
    log: bool,
}

/// The nine fields of the paper's Fig. 4, in its order (a)-(i).
fn fields(m: &CgFields) -> [MapField<'_>; 9] {
    fn f<'a>(
        letter: &'static str,
        label: &'static str,
        column: &'a [f64],
        signed: bool,
    ) -> MapField<'a> {
        MapField {
            letter,
            label,
            column,
            signed,
            log: false,
        }
    }
    [
        f("(a)", label::V_R, &m.v_r, false),
        f("(b)", label::SIGMA_RR, &m.sigma_rr, false),
        f("(c)", label::V_THETA, &m.v_theta, true),
        f("(d)", label::PHI, &m.phi, false),
        f("(e)", label::SIGMA_TT, &m.sigma_tt, false),
        f("(f)", label::SIGMA_RT, &m.sigma_rt, true),
        f("(g)", label::SHEAR_RATE, &m.shear_rate, false),
        f("(h)", label::P, &m.pressure, false),
        // I spans decades between the bulk and the free surface: a log scale shows both.
        MapField {
            log: true,
            ..f(
                "(i)",
                "log10 of inertial number I (-)",
                &m.inertial_number,
                false,
            )
        },
    ]
}

/// The wedge walls from the orifice to `r_top` and the orifice plane, in (x, z) about the
/// apex.
pub fn wedge_outline(theta_w: f64, r1: f64, r_top: f64) -> Vec<Vec<[f64; 2]>> {
    let (s, c) = (0.5 * theta_w).sin_cos();
    vec![
        vec![[-r1 * s, r1 * c], [-r_top * s, r_top * c]],
        vec![[r1 * s, r1 * c], [r_top * s, r_top * c]],
        vec![[-r1 * s, r1 * c], [r1 * s, r1 * c]],
    ]
}

/// The arc r = r2 between the walls.
pub fn arc(theta_w: f64, r2: f64) -> Vec<[f64; 2]> {
    (0..=40)
        .map(|i| {
            let th = -0.5 * theta_w + theta_w * i as f64 / 40.0;
            [r2 * th.sin(), r2 * th.cos()]
        })
        .collect()
}

/// Fig. 4 for one system: the run-averaged map. Bins with no grains are left white; the
/// colour scale spans the 1st-99th percentiles of each field (signed fields symmetric).
pub fn fig04_maps(analysis: &Analysis, scene: &HopperScene) -> Made {
    let Some(map) = &analysis.map else {
        return Err(skip(
            NAME,
            "no 2-D map (the steady window had no map blocks)",
        ));
    };
    let m = &map.mean;
    let occupied: Vec<usize> = (0..m.len())
        .filter(|&b| m.phi[b].is_finite() && m.phi[b] > 0.0)
        .collect();
    if occupied.is_empty() {
        return Err(skip(NAME, "the 2-D map has no occupied bins"));
    }
    let theta_w = scene.geometry.theta_w();
    let r1 = scene.geometry.r1();
    let r2 = analysis.summary.r2_cm;
    let r_top = occupied.iter().map(|&b| m.r[b]).fold(r2, f64::max) + scene.particles.d_p;
    let panels = fields(m)
        .into_iter()
        .map(|f| {
            let value = |b: usize| {
                if f.log {
                    f.column[b].log10()
                } else {
                    f.column[b]
                }
            };
            Panel::Map(MapPanel {
                caption: format!("{} {}", f.letter, f.label),
                colour_label: f.label.to_string(),
                cells: occupied
                    .iter()
                    .map(|&b| [m.centre_a[b], m.centre_b[b], value(b)])
                    .collect(),
                cell_size: scene.particles.d_p,
                signed: f.signed,
                outline: wedge_outline(theta_w, r1, r_top),
                guides: vec![arc(theta_w, r2)],
            })
        })
        .collect();
    Ok(Figure::new(
        NAME,
        &format!(
            "Fig. 4 analogue: fields of {} during steady discharge ({} frames; dashed: free surface r2 = {:.2} cm)",
            analysis.summary.system, analysis.summary.frames_used, r2
        ),
        3,
        panels,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outline_meets_the_orifice() {
        let o = wedge_outline(30f64.to_radians(), 1.5, 5.0);
        let half = 1.5 * 15f64.to_radians().sin();
        assert!((o[2][1][0] - half).abs() < 1e-12);
        assert!((o[0][1][0] + 5.0 * 15f64.to_radians().sin()).abs() < 1e-12);
        let a = arc(30f64.to_radians(), 2.0);
        assert!(
            a.iter()
                .all(|p| ((p[0].powi(2) + p[1].powi(2)).sqrt() - 2.0).abs() < 1e-12)
        );
    }
}
