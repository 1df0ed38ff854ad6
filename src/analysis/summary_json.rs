//! The JSON form of [`Summary`] (`fits.json`, `hopper-fit --dumps ... --json`): flat, each
//! [`Estimate`] as two keys, the value's and its standard error's (`"k_fitted"`, `"k_se"`),
//! in the order of the CLI's contract (which interleaves some of them: `mu_s`, `a`, `mu_s_se`,
//! `a_se`). [`Summary`] is (de)serialized through [`SummaryJson`], whose fields are the keys
//! in their order; fields missing from a file (written by an older version) read back empty,
//! and an error whose value is null is dropped with it.

use serde::{Deserialize, Serialize};

use super::{Estimate, RunWindows, Summary};
use crate::cg::StressSource;

/// [`Summary`] with its estimates as value and error columns; see [`Summary`] for the fields.
#[derive(Serialize, Deserialize, Default)]
#[serde(default)]
pub(super) struct SummaryJson {
    system: String,
    runs: usize,
    frames_used: u64,
    static_frames_used: u64,
    steady_window_s: Vec<[f64; 2]>,
    run_windows: Vec<RunWindows>,
    #[serde(rename = "A_fitted")]
    a_fitted: Option<f64>,
    #[serde(rename = "A_fitted_se")]
    a_fitted_se: Option<f64>,
    #[serde(rename = "A_r_squared")]
    a_r_squared: Option<f64>,
    // Only where the analysis had a 2-D map (absent from older files, which keep their bytes).
    #[serde(rename = "A_centre_line", skip_serializing_if = "Option::is_none")]
    a_centre_line: Option<f64>,
    #[serde(rename = "A_centre_line_se", skip_serializing_if = "Option::is_none")]
    a_centre_line_se: Option<f64>,
    k_fitted: Option<f64>,
    k_se: Option<f64>,
    k_flat: Option<bool>,
    #[serde(rename = "A_savage")]
    a_savage: Option<f64>,
    mdot_g_per_s: Option<f64>,
    mdot_se: Option<f64>,
    exit_stress_fraction: Option<f64>,
    exit_stress_fraction_se: Option<f64>,
    mu_s: Option<f64>,
    a: Option<f64>,
    mu_s_se: Option<f64>,
    a_se: Option<f64>,
    phi0: Option<f64>,
    c: Option<f64>,
    phi0_se: Option<f64>,
    c_se: Option<f64>,
    r2_measured_cm: Option<f64>,
    r1_cm: f64,
    r2_cm: f64,
    mu_i_sigma_rr_rms: Option<f64>,
    mu_i_phi_rms: Option<f64>,
    mu_i_k_rms: Option<f64>,
    savage_sigma_rr_rms: Option<f64>,
    stress_source: StressSource,
    profile_se_source: String,
    errors: Vec<String>,
    warnings: Vec<String>,
}

impl From<Summary> for SummaryJson {
    fn from(s: Summary) -> Self {
        let (a_fitted, a_fitted_se) = Estimate::split(s.a_fitted);
        let (a_centre_line, a_centre_line_se) = Estimate::split(s.a_centre_line);
        let (k_fitted, k_se) = Estimate::split(s.k_fitted);
        let (mdot_g_per_s, mdot_se) = Estimate::split(s.mdot_g_per_s);
        let (exit_stress_fraction, exit_stress_fraction_se) =
            Estimate::split(s.exit_stress_fraction);
        let (mu_s, mu_s_se) = Estimate::split(s.mu_s);
        let (a, a_se) = Estimate::split(s.a);
        let (phi0, phi0_se) = Estimate::split(s.phi0);
        let (c, c_se) = Estimate::split(s.c);
        Self {
            system: s.system,
            runs: s.runs,
            frames_used: s.frames_used,
            static_frames_used: s.static_frames_used,
            steady_window_s: s.steady_window_s,
            run_windows: s.run_windows,
            a_fitted,
            a_fitted_se,
            a_r_squared: s.a_r_squared,
            a_centre_line,
            a_centre_line_se,
            k_fitted,
            k_se,
            k_flat: s.k_flat,
            a_savage: s.a_savage,
            mdot_g_per_s,
            mdot_se,
            exit_stress_fraction,
            exit_stress_fraction_se,
            mu_s,
            a,
            mu_s_se,
            a_se,
            phi0,
            c,
            phi0_se,
            c_se,
            r2_measured_cm: s.r2_measured_cm,
            r1_cm: s.r1_cm,
            r2_cm: s.r2_cm,
            mu_i_sigma_rr_rms: s.mu_i_sigma_rr_rms,
            mu_i_phi_rms: s.mu_i_phi_rms,
            mu_i_k_rms: s.mu_i_k_rms,
            savage_sigma_rr_rms: s.savage_sigma_rr_rms,
            stress_source: s.stress_source,
            profile_se_source: s.profile_se_source,
            errors: s.errors,
            warnings: s.warnings,
        }
    }
}

impl From<SummaryJson> for Summary {
    fn from(j: SummaryJson) -> Self {
        Self {
            system: j.system,
            runs: j.runs,
            frames_used: j.frames_used,
            static_frames_used: j.static_frames_used,
            steady_window_s: j.steady_window_s,
            run_windows: j.run_windows,
            a_fitted: Estimate::join(j.a_fitted, j.a_fitted_se),
            a_r_squared: j.a_r_squared,
            a_centre_line: Estimate::join(j.a_centre_line, j.a_centre_line_se),
            k_fitted: Estimate::join(j.k_fitted, j.k_se),
            k_flat: j.k_flat,
            a_savage: j.a_savage,
            mdot_g_per_s: Estimate::join(j.mdot_g_per_s, j.mdot_se),
            exit_stress_fraction: Estimate::join(j.exit_stress_fraction, j.exit_stress_fraction_se),
            mu_s: Estimate::join(j.mu_s, j.mu_s_se),
            a: Estimate::join(j.a, j.a_se),
            phi0: Estimate::join(j.phi0, j.phi0_se),
            c: Estimate::join(j.c, j.c_se),
            r2_measured_cm: j.r2_measured_cm,
            r1_cm: j.r1_cm,
            r2_cm: j.r2_cm,
            mu_i_sigma_rr_rms: j.mu_i_sigma_rr_rms,
            mu_i_phi_rms: j.mu_i_phi_rms,
            mu_i_k_rms: j.mu_i_k_rms,
            savage_sigma_rr_rms: j.savage_sigma_rr_rms,
            stress_source: j.stress_source,
            profile_se_source: j.profile_se_source,
            errors: j.errors,
            warnings: j.warnings,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A summary with estimates of every kind: with an error, with a NaN error, without one,
    /// with a NaN value, and missing.
    fn mixed() -> Summary {
        Summary {
            system: "S2-ci".into(),
            runs: 2,
            a_fitted: Some(Estimate::new(83.50796665307297, 0.2100645297398253)),
            a_r_squared: Some(0.99),
            k_fitted: Some(Estimate::new(2.25, f64::NAN)),
            k_flat: Some(true),
            exit_stress_fraction: Some(Estimate::bare(0.125)),
            mu_s: Some(Estimate::new(0.3471181456259273, 0.009)),
            phi0: Some(Estimate::new(f64::NAN, 0.0015)),
            c: Some(Estimate::new(0.26, 0.017)),
            r1_cm: 1.5,
            r2_cm: 5.5,
            ..Default::default()
        }
    }

    /// What the version with a value field and an error field per estimate wrote for
    /// [`mixed`].
    const MIXED_JSON: &str = r#"{
  "system": "S2-ci",
  "runs": 2,
  "frames_used": 0,
  "static_frames_used": 0,
  "steady_window_s": [],
  "run_windows": [],
  "A_fitted": 83.50796665307297,
  "A_fitted_se": 0.2100645297398253,
  "A_r_squared": 0.99,
  "k_fitted": 2.25,
  "k_se": null,
  "k_flat": true,
  "A_savage": null,
  "mdot_g_per_s": null,
  "mdot_se": null,
  "exit_stress_fraction": 0.125,
  "exit_stress_fraction_se": null,
  "mu_s": 0.3471181456259273,
  "a": null,
  "mu_s_se": 0.009,
  "a_se": null,
  "phi0": null,
  "c": 0.26,
  "phi0_se": 0.0015,
  "c_se": 0.017,
  "r2_measured_cm": null,
  "r1_cm": 1.5,
  "r2_cm": 5.5,
  "mu_i_sigma_rr_rms": null,
  "mu_i_phi_rms": null,
  "mu_i_k_rms": null,
  "savage_sigma_rr_rms": null,
  "stress_source": "None",
  "profile_se_source": "",
  "errors": [],
  "warnings": []
}"#;

    #[test]
    fn estimates_are_written_as_flat_value_and_error_keys() {
        assert_eq!(serde_json::to_string_pretty(&mixed()).unwrap(), MIXED_JSON);
    }

    #[test]
    fn estimates_read_back_from_their_two_keys() {
        let s: Summary = serde_json::from_str(MIXED_JSON).unwrap();
        assert_eq!(
            s.a_fitted,
            Some(Estimate::new(83.50796665307297, 0.2100645297398253))
        );
        // A null error (NaN when written) reads back as none.
        assert_eq!(s.k_fitted, Some(Estimate::bare(2.25)));
        assert_eq!(s.exit_stress_fraction, Some(Estimate::bare(0.125)));
        assert_eq!(s.mu_s, Some(Estimate::new(0.3471181456259273, 0.009)));
        // No value: no estimate, its error dropped.
        assert_eq!((s.mdot_g_per_s, s.a, s.phi0), (None, None, None));
        assert_eq!(s.c, Some(Estimate::new(0.26, 0.017)));
        // Keys missing (an older fits.json): empty, and an error alone is dropped.
        let s: Summary = serde_json::from_str(r#"{"k_fitted": 2.0, "A_fitted_se": 0.5}"#).unwrap();
        assert_eq!((s.k_fitted, s.a_fitted), (Some(Estimate::bare(2.0)), None));
        assert_eq!(s.system, "");
    }

    /// Every committed fits.json reads back and is written again byte for byte.
    #[test]
    fn committed_fits_json_round_trip_unchanged() {
        let pattern = concat!(env!("CARGO_MANIFEST_DIR"), "/reference_data/**/fits.json");
        let mut n = 0;
        for path in glob::glob(pattern).unwrap() {
            let path = path.unwrap();
            let text = std::fs::read_to_string(&path).unwrap();
            let s: Summary = serde_json::from_str(&text).unwrap();
            let again = serde_json::to_string_pretty(&s).unwrap();
            assert_eq!(
                serde_json::from_str::<serde_json::Value>(&again).unwrap(),
                serde_json::from_str::<serde_json::Value>(&text).unwrap(),
                "{}",
                path.display()
            );
            assert_eq!(again, text, "{}", path.display());
            n += 1;
        }
        assert!(n > 0, "no fits.json under reference_data");
    }
}
