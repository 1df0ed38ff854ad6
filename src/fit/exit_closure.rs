//! The constants of the exit closures ([`crate::theory::exit_closure`]) fitted over many
//! systems with leave-one-out cross-validation, so that no system's prediction uses its own
//! run:
//! - the effective exit radius r_e = r1 + lambda x, x one of d_p, d0 or r1: each system with a
//!   fitted A gives its own lambda (where the model with that A has sigma_rr = 0); the lambda
//!   used for system i is the mean over the others;
//! - the exit-stress fraction of Fig. 7 as a linear law in d0/d_p and mu_p, fitted to the other
//!   systems' measured fractions.

use serde::{Deserialize, Serialize};

use super::FitError;
use super::linear::least_squares;
use crate::theory::exit_closure::{
    ClosedFlow, ClosureOptions, ExitCondition, close_at_exit, zero_stress_radius,
};
use crate::theory::{MuIModel, TheoryError};

/// The length that scales the shift of the effective exit radius.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ExitLength {
    /// The particle diameter d_p (Beverloo's empty annulus).
    ParticleDiameter,
    /// The orifice width d0.
    OrificeWidth,
    /// The exit radius r1 itself.
    ExitRadius,
}

impl ExitLength {
    /// Every choice, in the order of the tables.
    pub const ALL: [ExitLength; 3] = [
        ExitLength::ParticleDiameter,
        ExitLength::OrificeWidth,
        ExitLength::ExitRadius,
    ];

    /// Its symbol in tables (d_p, d0, r1).
    pub fn symbol(self) -> &'static str {
        match self {
            ExitLength::ParticleDiameter => "d_p",
            ExitLength::OrificeWidth => "d0",
            ExitLength::ExitRadius => "r1",
        }
    }
}

/// One system as the closures see it.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosureCase {
    /// The system's name.
    pub name: String,
    /// Its mu-I model: geometry, grains and rheology (the model's A is not used).
    pub model: MuIModel,
    /// Particle diameter d_p (cm).
    pub d_p: f64,
    /// Orifice width d0 (cm).
    pub d0: f64,
    /// Particle friction mu_p.
    pub mu_p: f64,
    /// The A fitted to its run (cm^2/s), the quantity predicted.
    pub a_dem: f64,
    /// Its measured exit-stress fraction (Fig. 7), where the run has one.
    pub exit_fraction: Option<f64>,
}

impl ClosureCase {
    /// The length `x` of `length` for this system (cm).
    pub fn length(&self, length: ExitLength) -> f64 {
        match length {
            ExitLength::ParticleDiameter => self.d_p,
            ExitLength::OrificeWidth => self.d0,
            ExitLength::ExitRadius => self.model.r1,
        }
    }

    /// The effective exit radius r_e (cm) at which this system's own fitted A meets
    /// sigma_rr = 0.
    pub fn own_exit_radius(&self, opts: &ClosureOptions) -> Result<f64, TheoryError> {
        let flowing = MuIModel {
            velocity_constant: self.a_dem,
            ..self.model
        };
        zero_stress_radius(&flowing, opts)
    }

    /// lambda of r_e = r1 + lambda x at which this system's own fitted A meets sigma_rr = 0.
    pub fn own_lambda(
        &self,
        length: ExitLength,
        opts: &ClosureOptions,
    ) -> Result<f64, TheoryError> {
        let r_e = self.own_exit_radius(opts)?;
        Ok((r_e - self.model.r1) / self.length(length))
    }

    /// The closed flow for the effective exit radius r1 + lambda x.
    pub fn close_with_lambda(
        &self,
        lambda: f64,
        length: ExitLength,
        opts: &ClosureOptions,
    ) -> Result<ClosedFlow, TheoryError> {
        let r_e = self.model.r1 + lambda * self.length(length);
        close_at_exit(&self.model, ExitCondition::ZeroStressAt { r_e }, opts)
    }
}

/// One system's prediction in a leave-one-out comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LooPrediction {
    /// The system.
    pub name: String,
    /// The closure's constant used for it, fitted without it (lambda, or the predicted exit
    /// fraction).
    pub constant: f64,
    /// The system's own value of that constant, from its own run (lambda where its fitted A
    /// meets the condition; its measured fraction), for comparison.
    pub own_constant: Option<f64>,
    /// Predicted A (cm^2/s), or the reason there is none.
    #[serde(rename = "A_predicted")]
    pub a_predicted: Option<f64>,
    /// The A fitted to its run (cm^2/s).
    #[serde(rename = "A_dem")]
    pub a_dem: f64,
    /// (predicted - DEM) / DEM.
    pub rel_error: Option<f64>,
    /// The model's exit density with the predicted A (g/cm^3).
    pub rho_exit: Option<f64>,
    /// Why no prediction was made.
    pub error: Option<String>,
}

impl LooPrediction {
    fn new(
        case: &ClosureCase,
        constant: f64,
        own_constant: Option<f64>,
        flow: Result<ClosedFlow, TheoryError>,
    ) -> Self {
        match flow {
            Ok(f) => Self {
                name: case.name.clone(),
                constant,
                own_constant,
                a_predicted: Some(f.velocity_constant),
                a_dem: case.a_dem,
                rel_error: Some(f.velocity_constant / case.a_dem - 1.0),
                rho_exit: Some(f.rho_exit),
                error: None,
            },
            Err(e) => Self {
                name: case.name.clone(),
                constant,
                own_constant,
                a_predicted: None,
                a_dem: case.a_dem,
                rel_error: None,
                rho_exit: None,
                error: Some(e.to_string()),
            },
        }
    }
}

/// Each system's own lambda for `length`, in the order of `cases`.
pub fn own_lambdas(
    cases: &[ClosureCase],
    length: ExitLength,
    opts: &ClosureOptions,
) -> Vec<Result<f64, TheoryError>> {
    cases.iter().map(|c| c.own_lambda(length, opts)).collect()
}

/// The effective-exit closure, leave-one-out: system i is predicted with the mean of the
/// other systems' own lambdas. Needs at least two systems with a lambda.
pub fn leave_one_out_exit_radius(
    cases: &[ClosureCase],
    length: ExitLength,
    opts: &ClosureOptions,
) -> Result<Vec<LooPrediction>, FitError> {
    let lambdas = own_lambdas(cases, length, opts);
    let ok: Vec<(usize, f64)> = lambdas
        .iter()
        .enumerate()
        .filter_map(|(i, l)| l.as_ref().ok().map(|&l| (i, l)))
        .collect();
    if ok.len() < 2 {
        return Err(FitError::TooFewPoints {
            what: "effective exit radius (leave-one-out)",
            need: 2,
            got: ok.len(),
            hint: ": a system counts where its fitted A gives a zero-stress radius".into(),
        });
    }
    Ok(cases
        .iter()
        .enumerate()
        .map(|(i, case)| {
            let others: Vec<f64> = ok.iter().filter(|(j, _)| *j != i).map(|p| p.1).collect();
            let lambda = others.iter().sum::<f64>() / others.len() as f64;
            let own = lambdas[i].as_ref().ok().copied();
            LooPrediction::new(
                case,
                lambda,
                own,
                case.close_with_lambda(lambda, length, opts),
            )
        })
        .collect())
}

/// The free-fall arch of the Beverloo picture (paper Sec. VI), leave-one-out: above the
/// orifice the grains leave an arch spanning it and fall freely, so that they cross r1 at
/// u = sqrt(lambda g d0) and A = r1 u (v_r = -A / r). One constant, lambda, for system i the
/// mean of the others' own lambda_j = (A_j / r1_j)^2 / (g d0_j). It assumes the exit speed is
/// set by the orifice alone: the wedge angle, the friction and the stress of the bed above
/// do not enter, and the mu-I model is not used (no exit density: `rho_exit` is empty).
/// Needs at least two systems.
pub fn leave_one_out_free_fall(cases: &[ClosureCase]) -> Result<Vec<LooPrediction>, FitError> {
    if cases.len() < 2 {
        return Err(FitError::TooFewPoints {
            what: "free-fall arch (leave-one-out)",
            need: 2,
            got: cases.len(),
            hint: String::new(),
        });
    }
    let exit_speed = |c: &ClosureCase| c.a_dem / c.model.r1;
    let own: Vec<f64> = cases
        .iter()
        .map(|c| exit_speed(c).powi(2) / (c.model.g * c.d0))
        .collect();
    Ok(cases
        .iter()
        .enumerate()
        .map(|(i, case)| {
            let others = own.iter().enumerate().filter(|(j, _)| *j != i);
            let lambda = others.clone().map(|(_, l)| l).sum::<f64>() / others.count() as f64;
            let a = case.model.r1 * (lambda * case.model.g * case.d0).sqrt();
            LooPrediction {
                name: case.name.clone(),
                constant: lambda,
                own_constant: Some(own[i]),
                a_predicted: Some(a),
                a_dem: case.a_dem,
                rel_error: Some(a / case.a_dem - 1.0),
                rho_exit: None,
                error: None,
            }
        })
        .collect())
}

/// The exit-shift law r_e = r1 - (c0 + c1 d_p + c2 r1) with its constants (cm, -, -).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ShiftLaw {
    /// c0 (cm).
    pub c0: f64,
    /// c1, per d_p.
    pub c1: f64,
    /// c2, per r1.
    pub c2: f64,
}

impl ShiftLaw {
    /// The shift r1 - r_e (cm) for grains of diameter `d_p` at an exit of radius `r1` (cm).
    pub fn shift(&self, d_p: f64, r1: f64) -> f64 {
        self.c0 + self.c1 * d_p + self.c2 * r1
    }
}

/// Each case's own shift r1 - r_e (cm), where its fitted A gives a zero-stress radius.
fn own_shifts(cases: &[ClosureCase], opts: &ClosureOptions) -> Vec<Option<f64>> {
    cases
        .iter()
        .map(|c| c.own_exit_radius(opts).ok().map(|r_e| c.model.r1 - r_e))
        .collect()
}

/// The shift law fitted by least squares to every case's own shift (at least four): the
/// calibration a prediction of a new system uses.
pub fn fit_shift_law(cases: &[ClosureCase], opts: &ClosureOptions) -> Result<ShiftLaw, FitError> {
    const WHAT: &str = "exit-shift law";
    let shifts = own_shifts(cases, opts);
    let with: Vec<usize> = (0..cases.len()).filter(|&i| shifts[i].is_some()).collect();
    let c = fit_linear_law(WHAT, SHIFT_HINT, cases, &shifts, &with, shift_row)?;
    Ok(ShiftLaw {
        c0: c[0],
        c1: c[1],
        c2: c[2],
    })
}

const SHIFT_HINT: &str = ": a system counts where its fitted A gives a zero-stress radius";

fn shift_row(c: &ClosureCase) -> [f64; 3] {
    [1.0, c.d_p, c.model.r1]
}

/// The effective exit as a linear law of the shift, r_e = r1 - (c0 + c1 d_p + c2 r1), a
/// Beverloo-type empty annulus (the d_p term) that also grows with the exit (the r1 term),
/// leave-one-out: the constants for system i are a least-squares fit to the other systems'
/// own shifts r1 - r_e. The row's `constant` is the shift used (cm), `own_constant` the
/// system's own.
pub fn leave_one_out_shift_law(
    cases: &[ClosureCase],
    opts: &ClosureOptions,
) -> Result<Vec<LooPrediction>, FitError> {
    let shifts = own_shifts(cases, opts);
    let predicted = leave_one_out_linear_law(
        "exit-shift law (leave-one-out)",
        SHIFT_HINT,
        cases,
        &shifts,
        shift_row,
    )?;
    Ok(cases
        .iter()
        .zip(predicted)
        .zip(&shifts)
        .map(|((case, shift), &own)| {
            let r_e = case.model.r1 - shift;
            let flow = close_at_exit(&case.model, ExitCondition::ZeroStressAt { r_e }, opts);
            LooPrediction::new(case, shift, own, flow)
        })
        .collect())
}

/// The fraction law of Fig. 7, leave-one-out: the exit fraction of system i from a linear law
/// f = c0 + c1 d0/d_p + c2 mu_p fitted to the others' measured fractions, then A from
/// [`ExitCondition::ExitFraction`].
pub fn leave_one_out_fraction_law(
    cases: &[ClosureCase],
    opts: &ClosureOptions,
) -> Result<Vec<LooPrediction>, FitError> {
    let fractions: Vec<Option<f64>> = cases
        .iter()
        .map(|c| c.exit_fraction.filter(|f| f.is_finite()))
        .collect();
    let predicted = leave_one_out_linear_law(
        "exit-fraction law (leave-one-out)",
        ": a system counts where its run measured the exit-stress fraction",
        cases,
        &fractions,
        |c| [1.0, c.d0 / c.d_p, c.mu_p],
    )?;
    Ok(cases
        .iter()
        .zip(predicted)
        .map(|(case, fraction)| {
            let condition = ExitCondition::ExitFraction {
                fraction: fraction.clamp(0.0, 0.99),
            };
            let flow = close_at_exit(&case.model, condition, opts);
            LooPrediction::new(case, fraction, case.exit_fraction, flow)
        })
        .collect())
}

/// For each case, the value of a linear law y = c . row(case) (three constants) fitted by
/// least squares to the other cases' `values` (those that have one). Needs five cases with a
/// value.
fn leave_one_out_linear_law(
    what: &'static str,
    hint: &str,
    cases: &[ClosureCase],
    values: &[Option<f64>],
    row: impl Fn(&ClosureCase) -> [f64; 3],
) -> Result<Vec<f64>, FitError> {
    let with: Vec<usize> = (0..cases.len()).filter(|&i| values[i].is_some()).collect();
    if with.len() < 5 {
        return Err(FitError::TooFewPoints {
            what,
            need: 5,
            got: with.len(),
            hint: hint.into(),
        });
    }
    (0..cases.len())
        .map(|i| {
            let train: Vec<usize> = with.iter().copied().filter(|&j| j != i).collect();
            let c = fit_linear_law(what, hint, cases, values, &train, &row)?;
            let x = row(&cases[i]);
            Ok((0..3).map(|k| c[k] * x[k]).sum())
        })
        .collect()
}

/// The three constants of y = c . row(case) fitted by least squares to the `values` of the
/// cases `train` (at least four: one more than the constants).
fn fit_linear_law(
    what: &'static str,
    hint: &str,
    cases: &[ClosureCase],
    values: &[Option<f64>],
    train: &[usize],
    row: impl Fn(&ClosureCase) -> [f64; 3],
) -> Result<[f64; 3], FitError> {
    if train.len() < 4 {
        return Err(FitError::TooFewPoints {
            what,
            need: 4,
            got: train.len(),
            hint: hint.into(),
        });
    }
    let design: Vec<f64> = train.iter().flat_map(|&j| row(&cases[j])).collect();
    let y: Vec<f64> = train
        .iter()
        .map(|&j| values[j].unwrap_or(f64::NAN))
        .collect();
    let fit = least_squares(what, &design, 3, &y, None)?;
    Ok(std::array::from_fn(|k| fit.param(k).0))
}

/// Largest and root-mean-square |relative error| of the predictions that were made, and how
/// many were not.
pub fn error_summary(rows: &[LooPrediction]) -> (f64, f64, usize) {
    let e: Vec<f64> = rows.iter().filter_map(|r| r.rel_error).collect();
    let max = e.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let rms = (e.iter().map(|x| x * x).sum::<f64>() / e.len().max(1) as f64).sqrt();
    (max, rms, rows.len() - e.len())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::theory::exit_closure::tests::base_case_with_orifice;

    /// A wedge of full angle 30 degrees with orifice `d0` (cm), the base-case rheology.
    fn case(name: &str, d0: f64, mu_p: f64) -> ClosureCase {
        let model = base_case_with_orifice(d0);
        ClosureCase {
            name: name.into(),
            model,
            d_p: 0.1,
            d0,
            mu_p,
            a_dem: f64::NAN,
            exit_fraction: None,
        }
    }

    /// Systems whose "DEM" A is the closure's own with one lambda: leave-one-out gives each
    /// of them back to the root's tolerance, and each system's own lambda is that lambda.
    #[test]
    fn one_shared_lambda_is_recovered_by_leave_one_out() {
        let o = ClosureOptions::default();
        let lambda = -1.3;
        let cases: Vec<ClosureCase> = [("a", 0.6, 0.5), ("b", 0.8, 0.5), ("c", 1.2, 0.5)]
            .into_iter()
            .map(|(n, d0, mu_p)| {
                let mut c = case(n, d0, mu_p);
                c.a_dem = c
                    .close_with_lambda(lambda, ExitLength::ParticleDiameter, &o)
                    .unwrap()
                    .velocity_constant;
                c
            })
            .collect();
        for l in own_lambdas(&cases, ExitLength::ParticleDiameter, &o) {
            assert!((l.unwrap() - lambda).abs() < 1e-6);
        }
        let rows = leave_one_out_exit_radius(&cases, ExitLength::ParticleDiameter, &o).unwrap();
        for r in &rows {
            assert!(r.rel_error.unwrap().abs() < 1e-7, "{r:?}");
            assert!((r.constant - lambda).abs() < 1e-6);
        }
        let (max, rms, failed) = error_summary(&rows);
        assert!(max < 1e-7 && rms <= max && failed == 0);
        // Larger orifices drain faster at the same lambda.
        assert!(cases[0].a_dem < cases[1].a_dem && cases[1].a_dem < cases[2].a_dem);
    }

    /// Systems that leave at sqrt(lambda g d0) with one lambda are predicted exactly, and
    /// the one whose exit is faster is predicted too slow by the others' mean.
    #[test]
    fn the_free_fall_recovers_one_shared_lambda_and_misses_an_outlier() {
        let lambda = 5.5;
        let mut cases: Vec<ClosureCase> = [("a", 0.6), ("b", 0.8), ("c", 1.2)]
            .into_iter()
            .map(|(n, d0)| {
                let mut c = case(n, d0, 0.5);
                c.a_dem = c.model.r1 * (lambda * c.model.g * d0).sqrt();
                c
            })
            .collect();
        for r in leave_one_out_free_fall(&cases).unwrap() {
            assert!(r.rel_error.unwrap().abs() < 1e-12, "{r:?}");
            assert!((r.constant - lambda).abs() < 1e-12);
            assert!(r.rho_exit.is_none());
        }
        let mut fast = case("d", 0.8, 0.0);
        fast.a_dem = fast.model.r1 * (4.0 * lambda * fast.model.g * 0.8).sqrt();
        cases.push(fast);
        let rows = leave_one_out_free_fall(&cases).unwrap();
        assert!(
            (rows[3].rel_error.unwrap() + 0.5).abs() < 1e-12,
            "{:?}",
            rows[3]
        );
        assert!((rows[3].own_constant.unwrap() - 4.0 * lambda).abs() < 1e-9);
    }

    #[test]
    fn too_few_systems_are_refused() {
        let o = ClosureOptions::default();
        let mut c = case("a", 0.8, 0.5);
        c.a_dem = 100.0;
        let e = leave_one_out_exit_radius(&[c.clone()], ExitLength::OrificeWidth, &o).unwrap_err();
        assert!(e.to_string().contains("too few"), "{e}");
        let e = leave_one_out_fraction_law(&[c.clone()], &o).unwrap_err();
        assert!(e.to_string().contains("exit-fraction"), "{e}");
        let e = leave_one_out_free_fall(&[c]).unwrap_err();
        assert!(e.to_string().contains("free-fall"), "{e}");
    }
}
