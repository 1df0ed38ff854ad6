//! Every fit refuses degenerate data with an error that names what is missing.

use hopper_fit::fit::{
    CentralRegion, CorrelationPoint, FitError, FlowPoint, exit_stress_fraction, fit_correlation,
    fit_exit_density, fit_jop, fit_linear_friction, fit_solid_fraction, fit_stress_ratio,
    fit_velocity_constant,
};

fn region() -> CentralRegion {
    CentralRegion::between_boundary_layers(1.55, 11.55, 0.1)
}

#[test]
fn velocity_fit_needs_bins_in_the_central_region_and_flow() {
    // All bins in the boundary layers.
    let r = [1.6, 1.7, 11.4, 11.5];
    let v = [-60.0, -58.0, -9.0, -9.0];
    let e = fit_velocity_constant(&r, &v, region()).unwrap_err();
    assert!(matches!(e, FitError::TooFewPoints { got: 0, .. }), "{e}");
    assert!(
        e.to_string()
            .contains("central region 2.550 <= r <= 10.550"),
        "{e}"
    );
    // NaN bins are skipped, not fitted.
    let r: Vec<f64> = (0..30).map(|i| 3.0 + 0.1 * i as f64).collect();
    let v = vec![f64::NAN; 30];
    assert!(matches!(
        fit_velocity_constant(&r, &v, region()),
        Err(FitError::TooFewPoints { .. })
    ));
    // Zero velocity everywhere: constant response.
    let e = fit_velocity_constant(&r, &[0.0; 30], region()).unwrap_err();
    assert!(matches!(e, FitError::ConstantResponse { .. }), "{e}");
    // Upward flow is not a discharge.
    let v: Vec<f64> = r.iter().map(|r| 50.0 / r).collect();
    assert!(matches!(
        fit_velocity_constant(&r, &v, region()),
        Err(FitError::NoFlow { .. })
    ));
    // Mismatched lengths.
    assert!(matches!(
        fit_velocity_constant(&r, &v[..3], region()),
        Err(FitError::Invalid { .. })
    ));
}

#[test]
fn stress_ratio_needs_three_finite_bins() {
    let e = fit_stress_ratio(&[3.0, 4.0, 5.0], &[2.2, f64::NAN, 2.3], region()).unwrap_err();
    assert!(
        matches!(
            e,
            FitError::TooFewPoints {
                got: 2,
                need: 3,
                ..
            }
        ),
        "{e}"
    );
    // A perfectly constant k is flat, not an error.
    let f = fit_stress_ratio(&[3.0, 4.0, 5.0], &[2.2; 3], region()).unwrap();
    assert!(f.flat && f.k == 2.2 && f.k_se == 0.0);
}

#[test]
fn rheology_fits_refuse_low_i_only_and_constant_data() {
    let i = [0.005, 0.01, 0.015, 0.019];
    let e = fit_linear_friction(&i, &[0.3, 0.31, 0.32, 0.33], 0.02).unwrap_err();
    assert!(e.to_string().contains("I > 0.02"), "{e}");
    let i = [0.03, 0.05, 0.07, 0.09];
    let e = fit_solid_fraction(&i, &[0.6; 4], 0.02).unwrap_err();
    assert!(matches!(e, FitError::ConstantResponse { .. }), "{e}");
    // All points at one I: the slope is not identifiable.
    let e = fit_linear_friction(&[0.05; 5], &[0.3, 0.31, 0.32, 0.33, 0.34], 0.02).unwrap_err();
    assert!(matches!(e, FitError::SingularDesign { .. }), "{e}");
    let e = fit_jop(&[0.05, 0.06, 0.07], &[0.4, 0.41, 0.42], 0.0, None).unwrap_err();
    assert!(matches!(e, FitError::TooFewPoints { need: 4, .. }), "{e}");
}

#[test]
fn exit_density_and_stress_fraction_refusals() {
    let one = [FlowPoint {
        mdot: 76.4,
        a: 103.3,
        theta_w: 0.52,
        l_y: 1.0,
    }];
    let e = fit_exit_density(&one, 2.5).unwrap_err();
    assert!(
        matches!(
            e,
            FitError::TooFewPoints {
                got: 1,
                need: 2,
                ..
            }
        ),
        "{e}"
    );
    let e = exit_stress_fraction(&[1.0, 1.2], &[10.0, 20.0], None, 1.5).unwrap_err();
    assert!(e.to_string().contains("r >= r1 = 1.5000"), "{e}");
    let e = exit_stress_fraction(&[1.6, 1.7], &[-1.0, -2.0], None, 1.5).unwrap_err();
    assert!(e.to_string().contains("not positive"), "{e}");
}

#[test]
fn correlation_needs_enough_systems_and_finite_values() {
    let p = CorrelationPoint {
        g: 981.0,
        r1: 1.5,
        d_p: 0.1,
        r2: 11.5,
        mu_p: 0.5,
        a: 100.0,
    };
    let e = fit_correlation(&[p; 5], None).unwrap_err();
    assert!(matches!(e, FitError::TooFewPoints { need: 6, .. }), "{e}");
    let mut pts = vec![p; 8];
    pts[3].a = f64::NAN;
    let e = fit_correlation(&pts, None).unwrap_err();
    assert!(matches!(e, FitError::NonFinite { index: 3, .. }), "{e}");
}
