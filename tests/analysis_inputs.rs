//! What `hopper-fit --dumps` makes of runs laid out or set up otherwise than the decks'. The
//! committed LAMMPS reference run (per-frame gzip files, the decks' column order) is rewritten
//! as a user's own deck might leave it: all particle frames in one plain multi-frame file with
//! the columns in reverse order, all contact frames in one gzip file with theirs rotated, under
//! names that say nothing of their kind; both layouts must give the same numbers, bit for bit.
//! Runs with less output are analysed with what they have and say what is missing: no count
//! file (the steady window from the frames), no contact dumps (LAMMPS's per-atom stress, which
//! must give the contacts' k), neither contacts nor per-atom stress (a warning that the stress
//! is the streaming part alone). Runs the analysis cannot read right are refused with the
//! reason: frames that miss the steady window, dumps in SI units, a log whose units or time
//! step differ from the scene's.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::Command;

const RUN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/reference_data/lammps/S2-ci");

/// The text of a gzip file.
fn gunzip(path: &Path) -> String {
    let mut text = String::new();
    flate2::read::MultiGzDecoder::new(std::fs::File::open(path).unwrap())
        .read_to_string(&mut text)
        .unwrap();
    text
}

/// `text` with the columns of every `ITEM: <section>` table put in the order `order` gives for
/// the number of columns (new column j is old column order[j]; columns left out are dropped).
fn reorder_columns(text: &str, section: &str, order: impl Fn(usize) -> Vec<usize>) -> String {
    let prefix = format!("ITEM: {section} ");
    let mut out = String::with_capacity(text.len());
    let mut perm: Option<(usize, Vec<usize>)> = None;
    for line in text.lines() {
        let fields: Vec<&str> = if let Some(names) = line.strip_prefix(&prefix) {
            let names: Vec<&str> = names.split_whitespace().collect();
            let p = order(names.len());
            let line: Vec<&str> = p.iter().map(|&k| names[k]).collect();
            out.push_str(&prefix);
            out.push_str(&line.join(" "));
            out.push('\n');
            perm = Some((names.len(), p));
            continue;
        } else if line.starts_with("ITEM:") {
            perm = None;
            vec![line]
        } else if let Some((ncol, p)) = &perm {
            let f: Vec<&str> = line.split_whitespace().collect();
            assert_eq!(f.len(), *ncol, "a data line of the reference run: {line}");
            p.iter().map(|&k| f[k]).collect()
        } else {
            vec![line]
        };
        out.push_str(&fields.join(" "));
        out.push('\n');
    }
    out
}

/// The reference run's files of one kind (by name), in timestep order.
fn reference_files(kind: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(Path::new(RUN).join("dumps"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().contains(kind))
        .collect();
    // The step in the names is zero-padded, so the names sort in time order.
    files.sort();
    assert!(files.len() > 5, "the reference run has {kind} files");
    files
}

/// The main command's JSON summary for the run in `dumps`.
fn analyse(dumps: &[PathBuf], out: &Path) -> serde_json::Value {
    let o = Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
        .arg("--dumps")
        .args(dumps)
        .args(["--json", "--quiet", "--figures", "none", "--out"])
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// The reference run rewritten into `dir/my_run` (see the module doc); returns the particle
/// and contact files.
fn rewrite_reference_run(dir: &Path) -> [PathBuf; 2] {
    let run = dir.join("my_run");
    std::fs::create_dir(&run).unwrap();
    for f in ["scene.toml", "count.txt"] {
        std::fs::copy(Path::new(RUN).join(f), run.join(f)).unwrap();
    }
    let reversed = |n: usize| (0..n).rev().collect::<Vec<_>>();
    let rotated = |n: usize| (0..n).map(|j| (j + 3) % n).collect::<Vec<_>>();
    let mut particles = String::new();
    for f in reference_files("particles") {
        particles.push_str(&reorder_columns(&gunzip(&f), "ATOMS", reversed));
    }
    std::fs::write(run.join("trajectory.lammpstrj"), &particles).unwrap();
    let mut contacts = flate2::write::GzEncoder::new(
        std::fs::File::create(run.join("pairs.out")).unwrap(),
        flate2::Compression::fast(),
    );
    for f in reference_files("contacts") {
        contacts
            .write_all(reorder_columns(&gunzip(&f), "ENTRIES", rotated).as_bytes())
            .unwrap();
    }
    contacts.finish().unwrap();
    [run.join("trajectory.lammpstrj"), run.join("pairs.out")]
}

#[test]
fn one_plain_file_with_other_column_orders_gives_the_same_fits_as_the_lammps_files() {
    let dir = tempfile::tempdir().unwrap();
    let rewritten = rewrite_reference_run(dir.path());
    let original = analyse(
        &[reference_files("particles"), reference_files("contacts")].concat(),
        &dir.path().join("out-original"),
    );
    let rewritten = analyse(&rewritten, &dir.path().join("out-rewritten"));
    let (mut original, mut rewritten) = (original, rewritten);
    // The runs' folders and count files are named in the summary; they differ by design.
    for summary in [&mut original, &mut rewritten] {
        for window in summary["run_windows"].as_array_mut().unwrap() {
            let window = window.as_object_mut().unwrap();
            assert!(window.remove("run").is_some() && window.remove("count_source").is_some());
        }
    }
    let (original, rewritten) = (
        original.as_object().unwrap(),
        rewritten.as_object().unwrap(),
    );
    assert_eq!(original.len(), rewritten.len());
    let mut numbers = 0;
    for (key, value) in original {
        assert_eq!(Some(value), rewritten.get(key), "`{key}` differs");
        numbers += usize::from(value.is_f64());
    }
    assert!(numbers > 20, "only {numbers} numbers compared");
    assert!(original["frames_used"].as_u64().unwrap() >= 5);
    assert_eq!(original["stress_source"], "Contacts");
}

#[test]
fn a_run_without_a_count_file_is_analysed_from_its_frames_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let files = rewrite_reference_run(dir.path());
    let with_count = analyse(&files, &dir.path().join("out-count"));
    assert_eq!(with_count["warnings"], serde_json::json!([]));
    std::fs::remove_file(dir.path().join("my_run/count.txt")).unwrap();
    let frames_only = analyse(&files, &dir.path().join("out-frames"));
    let warnings = frames_only["warnings"].as_array().unwrap();
    assert!(
        warnings
            .iter()
            .any(|w| w.as_str().unwrap().contains("no particle count file")),
        "{warnings:?}"
    );
    assert_eq!(frames_only["run_windows"][0]["count_source"], "frames");
    assert!(frames_only["frames_used"].as_u64().unwrap() >= 5);
    let a = |s: &serde_json::Value| s["A_fitted"].as_f64().unwrap();
    assert!((a(&frames_only) / a(&with_count) - 1.0).abs() < 0.1);
}

#[test]
fn without_contacts_the_per_atom_stress_gives_the_same_k_and_without_either_the_analysis_warns() {
    let dir = tempfile::tempdir().unwrap();
    let [particles, contacts] = rewrite_reference_run(dir.path());
    let per_atom = analyse(
        std::slice::from_ref(&particles),
        &dir.path().join("out-per-atom"),
    );
    assert!(
        per_atom["stress_source"]
            .as_str()
            .unwrap()
            .contains("PerAtom")
    );
    assert_eq!(per_atom["warnings"], serde_json::json!([]));
    // LAMMPS's own per-atom stress and the contact list give the same stress ratio: the two
    // estimates differ by less than twice the larger standard error.
    let with_contacts = analyse(
        &[particles.clone(), contacts],
        &dir.path().join("out-contacts"),
    );
    let k = |s: &serde_json::Value| (s["k_fitted"].as_f64().unwrap(), s["k_se"].as_f64().unwrap());
    let ((k_atom, se_atom), (k_contacts, se_contacts)) = (k(&per_atom), k(&with_contacts));
    assert!(
        (k_atom - k_contacts).abs() < 2.0 * se_atom.max(se_contacts),
        "k {k_atom} +- {se_atom} (per-atom stress) against {k_contacts} +- {se_contacts} (contacts)"
    );
    // The columns after reversal: c_sa[6..1] first, then omega, v, x, mass, radius, type, id.
    let text = std::fs::read_to_string(&particles).unwrap();
    let no_stress = reorder_columns(&text, "ATOMS", |n| (6..n).collect());
    assert!(!no_stress.contains("c_sa"));
    std::fs::write(&particles, no_stress).unwrap();
    let streaming = analyse(&[particles], &dir.path().join("out-streaming"));
    assert_eq!(streaming["stress_source"], "None");
    let warnings = streaming["warnings"].as_array().unwrap();
    assert!(
        warnings
            .iter()
            .any(|w| w.as_str().unwrap().contains("streaming part alone")),
        "{warnings:?}"
    );
    // The kinematics do not depend on the stress; what needs the contact stress is not
    // fitted from the streaming part, and the summary says why.
    assert_eq!(streaming["A_fitted"], per_atom["A_fitted"]);
    assert_eq!(streaming["mdot_g_per_s"], per_atom["mdot_g_per_s"]);
    for key in [
        "k_fitted",
        "A_savage",
        "exit_stress_fraction",
        "mu_s",
        "phi0",
    ] {
        assert!(per_atom[key].is_f64(), "`{key}` with per-atom stress");
        assert!(streaming[key].is_null(), "`{key}` = {}", streaming[key]);
    }
    let errors = streaming["errors"].as_array().unwrap();
    assert!(
        errors
            .iter()
            .any(|e| e.as_str().unwrap().contains("no contact stress")),
        "{errors:?}"
    );
}

#[test]
fn runs_with_and_without_contact_stress_are_not_averaged() {
    let dir = tempfile::tempdir().unwrap();
    let [particles, contacts] = rewrite_reference_run(dir.path());
    // A second run of the same system: the same frames without stress columns or contacts.
    let bare = dir.path().join("bare_run");
    std::fs::create_dir(&bare).unwrap();
    std::fs::copy(
        dir.path().join("my_run/scene.toml"),
        bare.join("scene.toml"),
    )
    .unwrap();
    let text = std::fs::read_to_string(&particles).unwrap();
    std::fs::write(
        bare.join("trajectory.lammpstrj"),
        reorder_columns(&text, "ATOMS", |n| (6..n).collect()),
    )
    .unwrap();
    let bare_particles = bare.join("trajectory.lammpstrj");
    let stderr = refused(&[
        particles.as_os_str(),
        contacts.as_os_str(),
        bare_particles.as_os_str(),
    ]);
    assert!(
        stderr.contains("bare_run") && stderr.contains("no contact stress"),
        "{stderr}"
    );
}

#[test]
fn frames_that_miss_the_steady_window_are_refused_with_both_time_ranges() {
    let dir = tempfile::tempdir().unwrap();
    for f in ["scene.toml", "count.txt"] {
        std::fs::copy(Path::new(RUN).join(f), dir.path().join(f)).unwrap();
    }
    // The last flow frames, after the steady discharge, and the static ones.
    let late: Vec<PathBuf> = reference_files("particles")
        .into_iter()
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            name.starts_with("static") || name.as_str() >= "flow.0000240000"
        })
        .collect();
    let mut copies = Vec::new();
    for f in &late {
        let to = dir.path().join(f.file_name().unwrap());
        std::fs::copy(f, &to).unwrap();
        copies.push(to);
    }
    let err = refused(&copies.iter().map(|c| c.as_os_str()).collect::<Vec<_>>());
    assert!(
        err.contains("the steady discharge is t = 0.206 .. 0.2325 s")
            && err.contains(&format!("0 of the {} dumped frames", late.len())),
        "{err}"
    );
}

#[test]
fn dumps_in_si_units_are_refused_by_the_grain_size() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        Path::new(RUN).join("scene.toml"),
        dir.path().join("scene.toml"),
    )
    .unwrap();
    // The reference frames as `units si` would write them: metres and kilograms.
    let path = dir.path().join("si.dump");
    let mut w = hopper_fit::io::DumpCustomWriter::create(&path).unwrap();
    for f in
        hopper_fit::io::DumpCustomReader::open_many(&[format!("{RUN}/dumps/flow.*.particles.gz")])
            .unwrap()
            .take(3)
    {
        let mut f = f.unwrap();
        f.pos.iter_mut().flatten().for_each(|x| *x *= 0.01);
        f.radius.iter_mut().flatten().for_each(|r| *r *= 0.01);
        f.mass.iter_mut().flatten().for_each(|m| *m *= 0.001);
        w.write_frame(&f).unwrap();
    }
    w.finish().unwrap();
    let err = refused(&[path.as_os_str()]);
    assert!(
        err.contains("the grains' mean radius is") && err.contains("not in CGS units"),
        "{err}"
    );
}

/// Runs `hopper-fit --dumps` with `args` and returns its stderr; the run must fail.
fn refused(args: &[&std::ffi::OsStr]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
        .arg("--dumps")
        .args(args)
        .args(["--quiet", "--figures", "none", "--out"])
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn a_log_with_other_units_or_another_time_step_than_the_scene_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let log = std::fs::read_to_string(Path::new(RUN).join("log.lammps")).unwrap();
    assert!(log.contains("\nunits           cgs\n"));
    std::fs::write(
        dir.path().join("log.lammps"),
        log.replace("\nunits           cgs\n", "\nunits           si\n"),
    )
    .unwrap();
    std::fs::copy(
        Path::new(RUN).join("scene.toml"),
        dir.path().join("scene.toml"),
    )
    .unwrap();
    let frame = &reference_files("particles")[0];
    let copy = dir.path().join(frame.file_name().unwrap());
    std::fs::copy(frame, &copy).unwrap();
    let err = refused(&[copy.as_os_str()]);
    assert!(
        err.contains("log.lammps:") && err.contains("the run uses `units si`"),
        "{err}"
    );

    // The committed run's own log (dt = 1e-6 s) against a scene told dt = 2e-6 s.
    let scene = Path::new(RUN).join("scene.toml");
    let mut args: Vec<&std::ffi::OsStr> = Vec::new();
    let particles = reference_files("particles");
    args.extend(particles.iter().map(|p| p.as_os_str()));
    args.extend([
        "--scene".as_ref(),
        scene.as_os_str(),
        "--dt".as_ref(),
        "2e-6".as_ref(),
    ]);
    let err = refused(&args);
    assert!(
        err.contains("the run's timestep is 0.000001 s but the scene's dt is 0.000002 s"),
        "{err}"
    );
}

/// One frame's text cut into its header lines and data rows (`ITEM: <section>` ends the header).
fn header_and_rows<'a>(frame: &'a str, section: &str) -> (Vec<&'a str>, Vec<&'a str>) {
    let lines: Vec<&str> = frame.lines().collect();
    let end = lines
        .iter()
        .position(|l| l.starts_with(&format!("ITEM: {section}")))
        .expect("a column line")
        + 1;
    (lines[..end].to_vec(), lines[end..].to_vec())
}

/// The frame with `rows` and the count line set to their number.
fn frame_text(header: &[&str], rows: &[&str]) -> String {
    let mut out = String::new();
    for (k, line) in header.iter().enumerate() {
        let after_count = k > 0 && header[k - 1].starts_with("ITEM: NUMBER OF");
        out.push_str(&if after_count {
            rows.len().to_string()
        } else {
            line.to_string()
        });
        out.push('\n');
    }
    for row in rows {
        out.push_str(row);
        out.push('\n');
    }
    out
}

#[test]
fn a_run_written_one_file_per_processor_gives_the_same_fits_as_one_file_per_frame() {
    // As a 2-rank LAMMPS run writes it with `dump.*.%`: per-atom files each with a header and
    // that rank's count; contact files with the header in rank 0's file only (rank 1's holds
    // bare rows, as LAMMPS writes it) and, for one snapshot, an empty file of a rank without
    // contacts.
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("ranks");
    std::fs::create_dir(&run).unwrap();
    for f in ["scene.toml", "count.txt"] {
        std::fs::copy(Path::new(RUN).join(f), run.join(f)).unwrap();
    }
    for (kind, section) in [("particles", "ATOMS"), ("contacts", "ENTRIES")] {
        for (k, f) in reference_files(kind).iter().enumerate() {
            let text = gunzip(f);
            let (header, rows) = header_and_rows(&text, section);
            let half = rows.len() / 2;
            let name = |rank: usize| run.join(format!("{kind}.{k:03}.{rank}"));
            std::fs::write(name(0), frame_text(&header, &rows[..half])).unwrap();
            let rank1 = if kind == "contacts" {
                rows[half..].iter().map(|r| format!("{r}\n")).collect()
            } else {
                frame_text(&header, &rows[half..])
            };
            std::fs::write(name(1), rank1).unwrap();
            if kind == "contacts" && k == 3 {
                std::fs::write(name(2), "").unwrap();
            }
        }
    }
    let files: Vec<PathBuf> = std::fs::read_dir(&run)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    let per_rank = analyse(&files, &dir.path().join("out-ranks"));
    let one_file = analyse(
        &[reference_files("particles"), reference_files("contacts")].concat(),
        &dir.path().join("out-original"),
    );
    assert_eq!(per_rank["stress_source"], "Contacts");
    assert_eq!(per_rank["warnings"], serde_json::json!([]));
    for key in [
        "A_fitted",
        "k_fitted",
        "k_se",
        "mdot_g_per_s",
        "exit_stress_fraction",
        "mu_s",
        "a",
        "phi0",
        "c",
        "frames_used",
        "static_frames_used",
    ] {
        assert!(!one_file[key].is_null(), "`{key}`");
        assert_eq!(per_rank[key], one_file[key], "`{key}` differs");
    }
}

#[test]
fn figures_that_need_the_contact_stress_are_skipped_and_their_old_files_removed() {
    let dir = tempfile::tempdir().unwrap();
    let [particles, contacts] = rewrite_reference_run(dir.path());
    let out = dir.path().join("out");
    let run = |inputs: &[PathBuf]| {
        let o = Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
            .arg("--dumps")
            .args(inputs)
            .args(["--quiet", "--force", "--figures", "png", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let figure = |name: &str| out.join("figures").join(format!("{name}.png"));
    run(&[particles.clone(), contacts.clone()]);
    for name in ["fig07_exit_stress", "fig09_mu_phi_of_i", "fig05_profiles"] {
        assert!(figure(name).is_file(), "{name} with the contacts");
    }
    // The same run without its contacts and stress columns, into the same folder.
    std::fs::remove_file(&contacts).unwrap();
    let text = std::fs::read_to_string(&particles).unwrap();
    std::fs::write(
        &particles,
        reorder_columns(&text, "ATOMS", |n| (6..n).collect()),
    )
    .unwrap();
    let stdout = run(std::slice::from_ref(&particles));
    for name in ["fig07_exit_stress", "fig09_mu_phi_of_i"] {
        assert!(
            stdout.contains(&format!("{name} skipped: no contact stress")),
            "{stdout}"
        );
        assert!(
            !figure(name).exists(),
            "{name} of the earlier analysis is still there"
        );
    }
    assert!(figure("fig05_profiles").is_file());
}
