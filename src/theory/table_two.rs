//! Table II of the paper (fitted k and A, Savage A, measured mdot), as shipped in
//! `reference_data/table2_paper.csv`.

use thiserror::Error;

/// The CSV, embedded at build time.
pub const TABLE2_CSV: &str = include_str!("../../reference_data/table2_paper.csv");

/// One row of Table II.
#[derive(Debug, Clone, PartialEq)]
pub struct TableTwoRow {
    /// System, `S1`..`S31`.
    pub system: String,
    /// Stress ratio k fitted in the central region (Eq. 2).
    pub k_fitted: f64,
    /// A fitted to v_r = -A/r (cm^2/s, Eq. 4).
    pub a_fitted: f64,
    /// A of the Savage model (cm^2/s, Eq. 8) with k_fitted.
    pub a_savage: f64,
    /// Measured mass flow rate (g/s).
    pub mdot: f64,
}

/// A malformed line of the embedded table (a build defect, never user input).
#[derive(Debug, Error, PartialEq)]
#[error("reference_data/table2_paper.csv line {line}: {message}")]
pub struct TableTwoError {
    /// 1-based line number.
    pub line: usize,
    /// What was expected.
    pub message: String,
}

/// Parses [`TABLE2_CSV`].
pub fn table_two() -> Result<Vec<TableTwoRow>, TableTwoError> {
    parse(TABLE2_CSV)
}

/// The row of `system` (a scaled name such as `S2-ci` maps to `S2`), if catalogued.
pub fn table_two_row(system: &str) -> Result<Option<TableTwoRow>, TableTwoError> {
    let base = system.split('-').next().unwrap_or(system);
    Ok(table_two()?.into_iter().find(|r| r.system == base))
}

fn parse(text: &str) -> Result<Vec<TableTwoRow>, TableTwoError> {
    let mut lines = text.lines().enumerate();
    let header = "system,varied,value,k_fitted,A_fitted_cm2_per_s,A_savage_cm2_per_s,mdot_g_per_s";
    match lines.next() {
        Some((_, h)) if h.trim() == header => {}
        _ => {
            return Err(TableTwoError {
                line: 1,
                message: format!("expected header `{header}`"),
            });
        }
    }
    let mut rows = Vec::new();
    for (i, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let err = |message: String| TableTwoError {
            line: i + 1,
            message,
        };
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 7 {
            return Err(err(format!("expected 7 fields, found {}", f.len())));
        }
        let num = |j: usize, name: &str| {
            f[j].trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| err(format!("field `{name}` = `{}` is not a number", f[j])))
        };
        rows.push(TableTwoRow {
            system: f[0].trim().to_string(),
            k_fitted: num(3, "k_fitted")?,
            a_fitted: num(4, "A_fitted_cm2_per_s")?,
            a_savage: num(5, "A_savage_cm2_per_s")?,
            mdot: num(6, "mdot_g_per_s")?,
        });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_table_has_31_rows() {
        let t = table_two().unwrap();
        assert_eq!(t.len(), 31);
        assert_eq!(t[1].system, "S2");
        assert_eq!(t[1].k_fitted, 2.28);
        assert_eq!(table_two_row("S2-ci").unwrap().unwrap().a_fitted, 103.315);
        assert!(table_two_row("S99").unwrap().is_none());
    }

    #[test]
    fn malformed_lines_name_the_line() {
        let bad = format!(
            "{}\nS1,d0_cm,0.6,x,1,2,3\n",
            TABLE2_CSV.lines().next().unwrap()
        );
        let e = parse(&bad).unwrap_err();
        assert_eq!(e.line, 2);
        assert!(e.message.contains("k_fitted"));
        assert_eq!(parse("nope\n").unwrap_err().line, 1);
    }
}
