//! Averages over runs (seeds) with standard errors, as the paper reports them (Sec. III: mean
//! over >= 30 runs, error bar = standard deviation / sqrt(number of runs)).

use super::CgError;
use super::fields::CgFields;

/// The run-averaged fields and their standard errors.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RunAverage {
    /// Per-bin mean over the runs with a finite value.
    pub mean: CgFields,
    /// Per-bin standard error s / sqrt(n) over those runs (NaN with fewer than 2).
    pub se: CgFields,
    /// Runs averaged.
    pub runs: usize,
}

impl RunAverage {
    /// Mean columns followed by their standard errors (`<name>_se`), for `report::table`.
    pub fn table_columns(&self) -> Vec<crate::report::table::TableColumn> {
        let mut cols = self.mean.table_columns();
        for (name, (_, c)) in CgFields::se_names().into_iter().zip(self.se.columns()) {
            cols.push(crate::report::table::TableColumn::F64(name, c.clone()));
        }
        cols
    }
}

/// Averages the fields of several runs on the same bins, column by column. Every column is
/// averaged as it is, the derived ones (P, k, mu, shear rate, I) included, so that their error
/// bars are the spread of the per-run values; a bin empty in some runs is averaged over the
/// others. Refuses no runs and runs on different bins.
pub fn average_runs(runs: &[CgFields]) -> Result<RunAverage, CgError> {
    let first = runs.first().ok_or(CgError::NoFrames)?;
    let n = first.len();
    for (k, r) in runs.iter().enumerate() {
        if r.len() != n || r.r != first.r || r.theta != first.theta {
            return Err(CgError::LayoutMismatch(format!(
                "run {k} has different bins from run 0"
            )));
        }
    }
    let mut mean = CgFields::with_len(n);
    let mut se = CgFields::with_len(n);
    mean.frames = runs.iter().map(|r| r.frames).sum();
    se.frames = mean.frames;
    let cols: Vec<Vec<&Vec<f64>>> = runs
        .iter()
        .map(|r| r.columns().into_iter().map(|(_, c)| c).collect())
        .collect();
    let mut mc = mean.columns_mut();
    let mut sc = se.columns_mut();
    for j in 0..mc.len() {
        for b in 0..n {
            let vals: Vec<f64> = cols
                .iter()
                .map(|c| c[j][b])
                .filter(|v| v.is_finite())
                .collect();
            let k = vals.len();
            if k == 0 {
                continue;
            }
            let mu = vals.iter().sum::<f64>() / k as f64;
            mc[j].1[b] = mu;
            if k >= 2 {
                let var = vals.iter().map(|v| (v - mu).powi(2)).sum::<f64>() / (k - 1) as f64;
                sc[j].1[b] = (var / k as f64).sqrt();
            }
        }
    }
    drop(mc);
    drop(sc);
    Ok(RunAverage {
        mean,
        se,
        runs: runs.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_standard_error_per_bin() {
        let mut runs = Vec::new();
        for v in [1.0, 2.0, 3.0, f64::NAN] {
            let mut f = CgFields::with_len(2);
            f.r = vec![1.0, 2.0];
            f.theta = vec![0.0, 0.0];
            f.v_r = vec![v, 5.0];
            f.frames = 10;
            runs.push(f);
        }
        let a = average_runs(&runs).unwrap();
        assert_eq!(a.mean.v_r, vec![2.0, 5.0]);
        assert!((a.se.v_r[0] - (1.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(a.se.v_r[1], 0.0);
        assert_eq!(a.mean.frames, 40);
        let df = crate::report::table::frame(a.table_columns()).unwrap();
        assert_eq!(df.width(), 2 * a.mean.columns().len());
        assert_eq!(df.height(), 2);
        assert!(df.column("v_r_se").is_ok());
        runs[1].r[0] = 9.0;
        assert!(average_runs(&runs).is_err());
    }
}
