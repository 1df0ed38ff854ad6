//! `hopper-fit report` on the committed LAMMPS reference run: report.md and report.html hold
//! Table II beside the paper's, the fitted rheology and the summary numbers, every image they
//! reference exists and is a valid, non-blank PNG (every SVG link a valid SVG), the skipped
//! figures are named, and a non-empty --out is refused without --force. Cost: two analyses of
//! the reference run (~1 s each); the theory-solver figure is drawn from the committed timings
//! (benches/results/theory.json).

use std::path::Path;
use std::process::{Command, Output};

mod support;

use support::{check_png, check_svg};

const BIN: &str = env!("CARGO_BIN_EXE_hopper-fit");
const REFERENCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/reference_data/lammps/S2-ci");
/// The committed theory-solver timings (`hopper-fit bench theory --json`).
const THEORY_BENCH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/results/theory.json");

fn report(out: &Path, extra: &[&str]) -> Output {
    Command::new(BIN)
        .args(["report", "--runs", REFERENCE, "--quiet", "--out"])
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

/// The targets of `![alt](target)` in Markdown.
fn markdown_images(md: &str) -> Vec<String> {
    md.match_indices("![")
        .filter_map(|(i, _)| {
            let rest = &md[i..];
            let open = rest.find("](")? + 2;
            let close = rest[open..].find(')')?;
            Some(
                rest[open..open + close]
                    .trim_matches(['<', '>'])
                    .to_string(),
            )
        })
        .collect()
}

/// The values of `attr="..."` in HTML.
fn html_attrs(html: &str, attr: &str) -> Vec<String> {
    let key = format!("{attr}=\"");
    html.match_indices(&key)
        .filter_map(|(i, _)| {
            let rest = &html[i + key.len()..];
            Some(rest[..rest.find('"')?].to_string())
        })
        .collect()
}

/// The table row of `system` in the section that starts with `heading`.
fn row_in_section<'a>(md: &'a str, heading: &str, system: &str) -> &'a str {
    let at = md
        .find(heading)
        .unwrap_or_else(|| panic!("no `{heading}`:\n{md}"));
    md[at..]
        .lines()
        .find(|l| l.starts_with(&format!("| {system} |")))
        .unwrap_or_else(|| panic!("no row of {system} under `{heading}`:\n{md}"))
}

#[test]
fn report_of_the_reference_run() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("report");
    let o = report(&out, &["--theory-bench", THEORY_BENCH]);
    assert!(
        o.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();

    // Table II beside the paper's: the S2-ci row has measured values and S2's paper values.
    assert!(md.contains("## Table II") && md.contains("k paper"), "{md}");
    let t2 = row_in_section(&md, "## Table II", "S2-ci");
    assert!(t2.contains(" +- ") && t2.contains(" %"), "{t2}");
    // The fitted rheology: mu_s, a, phi0 and c, each with an error.
    let rh = row_in_section(&md, "## Fitted rheology", "S2-ci");
    assert_eq!(rh.matches(" +- ").count(), 4, "{rh}");
    let other = row_in_section(&md, "## Other numbers", "S2-ci");
    assert!(other.matches(" +- ").count() >= 3, "{other}");
    // The prediction without a run, against the run and against Table II (A and mdot).
    let pr = row_in_section(&md, "## A predicted without a run", "S2-ci");
    assert_eq!(pr.matches(" %").count(), 4, "{pr}");
    assert!(md.contains("| vs run | vs Table II |"), "{md}");
    assert!(md.contains("Not given: no settings.csv"), "{md}");
    assert!(md.contains("| law | method | rtol |"), "{md}");
    // Figures a single system cannot support are named with the reason.
    assert!(md.contains("fig05_geometry_sweeps skipped: "), "{md}");
    assert!(md.contains("work_precision_dem skipped: "), "{md}");

    // The HTML carries the same content.
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.contains("<h2>Table II</h2>") && html.contains("<h2>Fitted rheology</h2>"));
    assert!(html.matches("<table>").count() >= 4, "{html}");

    // Every image exists and is a valid non-blank PNG; Markdown and HTML name the same ones.
    let images = markdown_images(&md);
    assert!(images.len() >= 12, "{images:?}");
    assert_eq!(html_attrs(&html, "src"), images);
    for img in &images {
        assert!(
            img.starts_with("figures/") && img.ends_with(".png"),
            "{img}"
        );
        check_png(&out.join(img));
    }
    let svgs: Vec<String> = html_attrs(&html, "href")
        .into_iter()
        .filter(|h| h.ends_with(".svg"))
        .collect();
    assert_eq!(svgs.len(), images.len());
    for svg in &svgs {
        check_svg(&out.join(svg));
    }

    // A non-empty --out is refused, naming it; with --force it is written again, here with a
    // settings.csv so that the DEM table and figure appear.
    let again = report(&out, &[]);
    assert!(!again.status.success());
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(
        err.contains(&out.display().to_string()) && err.contains("--force"),
        "{err}"
    );
    // The committed speed-against-error sweep of the native DEM (hopper-fit bench settings).
    let csv = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("reference_data/native/S2-ci-settings/settings.csv");
    let forced = report(&out, &["--force", "--settings", csv.to_str().unwrap()]);
    assert!(
        forced.status.success(),
        "{}",
        String::from_utf8_lossy(&forced.stderr)
    );
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    // The dt25 row as the CSV has it: wall time and mdot +- se.
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let dt25: Vec<&str> = lines
        .find(|l| l.starts_with("dt25,"))
        .unwrap()
        .split(',')
        .collect();
    let col = |name: &str| -> f64 {
        dt25[header.iter().position(|h| *h == name).unwrap()]
            .parse()
            .unwrap()
    };
    let row = format!(
        "| dt25 | {:.1} | {:.2} +- {:.2} |",
        col("wall_s"),
        col("mdot_g_per_s"),
        col("mdot_se")
    );
    assert!(md.contains(&row), "no `{row}` in {md}");
    assert!(md.contains("| kn0.1 |"), "{md}");
    assert!(
        md.contains("Not measured: no theory-solver timings given (--theory-bench FILE"),
        "{md}"
    );
    check_png(&out.join("figures/work_precision_dem.png"));
}
