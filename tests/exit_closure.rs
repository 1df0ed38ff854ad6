//! The exit closures of the mu-I model measured on the committed full-height study
//! (`reference_data/native/full-ly5`, leave-one-out): the numbers docs/theory.md prints,
//! held at the precision it prints them. About 8 s.

use std::path::PathBuf;

use hopper_fit::analysis::chute::ChuteRheologyTable;
use hopper_fit::analysis::closure::{ClosureComparison, compare_closures};
use hopper_fit::analysis::{RunOptions, StudyOptions, analyse_studies};
use hopper_fit::theory::exit_closure::ClosureOptions;

fn comparison() -> ClosureComparison {
    let dir = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/reference_data/native/full-ly5"
    ));
    let study = analyse_studies(
        &[dir],
        &StudyOptions {
            run: RunOptions::default(),
            progress: false,
            fail_fast: true,
        },
    )
    .unwrap();
    compare_closures(
        &study,
        &ClosureOptions::default(),
        &ChuteRheologyTable::default_table().unwrap(),
    )
    .unwrap()
}

/// The systems whose A `closure` with the rheology of `source` misses by more than 5 %.
fn outside_five_percent<'a>(
    cmp: &'a ClosureComparison,
    closure: &str,
    source: &str,
) -> Vec<&'a str> {
    let column = cmp
        .columns
        .iter()
        .find(|c| c.closure == closure && c.rheology_name() == source)
        .unwrap_or_else(|| panic!("no column {closure} ({source})"));
    column
        .rows
        .iter()
        .filter(|r| r.rel_error.is_some_and(|e| e.abs() > 0.05))
        .map(|r| r.name.as_str())
        .collect()
}

/// (closure, rheology source, max |error| %, RMS %), as docs/theory.md prints them.
const DOCUMENTED: [(&str, &str, f64, f64); 6] = [
    ("shift_law", "hopper", 7.7, 3.0),
    ("effective_exit_d0", "hopper", 26.6, 9.5),
    ("fraction_law", "hopper", 46.0, 17.9),
    ("shift_law", "paper", 24.6, 6.5),
    ("shift_law", "chute", 5.9, 2.2),
    ("free_fall", "none", 64.6, 22.1),
];

#[test]
fn the_documented_closure_errors_of_the_full_height_study() {
    let cmp = comparison();
    assert_eq!(
        cmp.systems.len(),
        31,
        "systems in the study: {:?}",
        cmp.systems
    );
    for (closure, source, max, rms) in DOCUMENTED {
        let c = cmp
            .columns
            .iter()
            .find(|c| c.closure == closure && c.rheology_name() == source)
            .unwrap_or_else(|| panic!("no column {closure} ({source})"));
        assert_eq!(c.failed, 0, "{closure} ({source})");
        let (m, r) = (100.0 * c.max_abs_error, 100.0 * c.rms_error);
        eprintln!("{closure} ({source}): max {m:.1} %, RMS {r:.1} %");
        assert!((m - max).abs() < 0.05, "{closure} ({source}): max {m:.2} %");
        assert!((r - rms).abs() < 0.05, "{closure} ({source}): RMS {r:.2} %");
    }
    // With the run's own rheology, the shift law puts every system but S8 (-6.7 %), mu_p = 0
    // (S10, +7.7 %), S17 (+5.5 %) and the stiffest grains (S19, +5.9 %) within 5 % of its
    // fitted A; the true prediction (the chute's rheology, the shift law left out one system
    // at a time) every system but S12 (+5.4 %) and S17 (+5.9 %).
    assert_eq!(
        outside_five_percent(&cmp, "shift_law", "hopper"),
        ["S8", "S10", "S17", "S19"]
    );
    assert_eq!(
        outside_five_percent(&cmp, "shift_law", "chute"),
        ["S12", "S17"]
    );

    // The free fall misses widely where theta_w, mu_p or d_p differ from the base case.
    let free_fall = outside_five_percent(&cmp, "free_fall", "none");
    for far in ["S6", "S9", "S10", "S31"] {
        assert!(free_fall.contains(&far), "{far} in {free_fall:?}");
    }

    // The parity figure of the same comparison: six closures and the Eq. 29 / Savage panel.
    let fig = hopper_fit::plot::closure::fig_closure_parity(&cmp).unwrap();
    assert_eq!(fig.panels.len(), 7);
    let dir = tempfile::tempdir().unwrap();
    let files =
        hopper_fit::plot::render(&fig, dir.path(), &[hopper_fit::plot::Format::Png]).unwrap();
    assert_eq!(files.len(), 1);
}
