//! Shared by the figure and report tests: checks that a file is a valid, non-blank PNG or SVG.

#![allow(dead_code)]

use std::collections::HashSet;
use std::path::Path;

/// Checks a PNG: it decodes, has the expected size range, and is not blank: the grey-level
/// standard deviation is above 20 (of 255) and it has more than 40 distinct colours (a blank
/// or single-colour image has one or two).
pub fn check_png(path: &Path) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(file)
        .read_info()
        .unwrap_or_else(|e| panic!("{}: not a PNG: {e}", path.display()));
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert!(
        info.width >= 400 && info.height >= 300,
        "{}: {}x{}",
        path.display(),
        info.width,
        info.height
    );
    assert_eq!(info.bit_depth, png::BitDepth::Eight, "{}", path.display());
    let channels = match info.color_type {
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        other => panic!("{}: colour type {other:?}", path.display()),
    };
    let px = &buf[..info.buffer_size()];
    let mut colours = HashSet::new();
    let (mut sum, mut sum2, mut n) = (0.0, 0.0, 0.0);
    for p in px.chunks_exact(channels) {
        colours.insert((p[0], p[1], p[2]));
        let g = (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0;
        sum += g;
        sum2 += g * g;
        n += 1.0;
    }
    let sd = (sum2 / n - (sum / n).powi(2)).max(0.0).sqrt();
    assert!(
        sd > 20.0,
        "{}: grey-level sd {sd:.1}: blank?",
        path.display()
    );
    assert!(
        colours.len() > 40,
        "{}: only {} colours",
        path.display(),
        colours.len()
    );
}

/// Checks an SVG: well-formed XML with an `svg` root, at least 10 `text` elements (axis
/// labels, ticks, legend) and drawn shapes.
pub fn check_svg(path: &Path) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = quick_xml::Reader::from_str(&text);
    let (mut root, mut texts, mut shapes) = (None, 0, 0);
    loop {
        match reader.read_event() {
            Ok(quick_xml::events::Event::Start(e)) | Ok(quick_xml::events::Event::Empty(e)) => {
                let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                if root.is_none() {
                    root = Some(name.clone());
                }
                match name.as_str() {
                    "text" => texts += 1,
                    "rect" | "polyline" | "circle" | "line" | "path" | "polygon" => shapes += 1,
                    _ => {}
                }
            }
            Ok(quick_xml::events::Event::Eof) => break,
            Ok(_) => {}
            Err(e) => panic!(
                "{}: not well-formed XML at {}: {e}",
                path.display(),
                reader.buffer_position()
            ),
        }
    }
    assert_eq!(root.as_deref(), Some("svg"), "{}", path.display());
    assert!(texts >= 10, "{}: {texts} text elements", path.display());
    assert!(shapes >= 20, "{}: {shapes} shapes", path.display());
}
