//! Draws a [`Figure`] with plotters: the same drawing code for the bitmap (PNG) and the SVG
//! backend, in the house style of [`super::style`].

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::PlotError;
use super::spec::{Figure, LegendAt, MapPanel, Mark, Panel, Series, XyPanel};
use super::style::{
    self, AXIS_SIZE, CAPTION_SIZE, FONT, Format, LEGEND_SIZE, LINE_WIDTH, MAP_PANEL, MARKER_SIZE,
    PANEL, SPAN_FILL, SPAN_FILL_2, TICK_SIZE, TITLE_BAND, TITLE_SIZE,
};

fn err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// Pixel size of a figure: its panels' grid plus the title band.
pub fn size(fig: &Figure) -> (u32, u32) {
    let maps = fig.panels.iter().any(|p| matches!(p, Panel::Map(_)));
    let (w, h) = if maps { MAP_PANEL } else { PANEL };
    // Wide enough for the title (DejaVu Sans averages about 0.55 em a character).
    let title = (fig.title.chars().count() as f64 * 0.55 * TITLE_SIZE) as u32 + 40;
    (
        (w * fig.columns.min(fig.panels.len().max(1)) as u32).max(title),
        h * fig.rows().max(1) as u32 + TITLE_BAND,
    )
}

/// Writes `fig` into `dir` once per format (`<name>.png`, `<name>.svg`) and returns the paths.
/// A figure with no drawable data is refused rather than written blank.
pub fn render(fig: &Figure, dir: &Path, formats: &[Format]) -> Result<Vec<PathBuf>, PlotError> {
    style::ensure_font()?;
    if let Some(p) = fig.panels.iter().find(|p| !panel_has_data(p)) {
        let caption = match p {
            Panel::Xy(x) => &x.caption,
            Panel::Map(m) => &m.caption,
        };
        return Err(PlotError::Empty(format!("{}: panel `{caption}`", fig.name)));
    }
    if fig.panels.is_empty() {
        return Err(PlotError::Empty(format!("{}: no panels", fig.name)));
    }
    std::fs::create_dir_all(dir).map_err(|e| PlotError::Io(dir.to_path_buf(), e))?;
    let dims = size(fig);
    let mut out = Vec::new();
    for f in formats {
        let path = dir.join(format!("{}.{}", fig.name, f.extension()));
        match f {
            Format::Png => {
                let root = BitMapBackend::new(&path, dims).into_drawing_area();
                draw(fig, &root)?;
                root.present().map_err(err)?;
            }
            Format::Svg => {
                let root = SVGBackend::new(&path, dims).into_drawing_area();
                draw(fig, &root)?;
                root.present().map_err(err)?;
            }
        }
        out.push(path);
    }
    Ok(out)
}

fn panel_has_data(p: &Panel) -> bool {
    match p {
        Panel::Xy(x) => x.has_data(),
        Panel::Map(m) => m.limits().is_some(),
    }
}

fn draw<DB: DrawingBackend>(fig: &Figure, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let body = root
        .titled(&fig.title, (FONT, TITLE_SIZE).into_font().color(&BLACK))
        .map_err(err)?;
    let areas = body.split_evenly((fig.rows(), fig.columns));
    for (panel, area) in fig.panels.iter().zip(areas.iter()) {
        match panel {
            Panel::Xy(p) => draw_xy(p, area)?,
            Panel::Map(m) => draw_map(m, area)?,
        }
    }
    Ok(())
}

/// Maps a value onto a (possibly logarithmic) axis; non-positive values on a log axis are
/// not drawable.
fn axis_value(log: bool, v: f64) -> f64 {
    if !log {
        v
    } else if v > 0.0 {
        v.log10()
    } else {
        f64::NAN
    }
}

fn padded(lo: f64, hi: f64, log: bool) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        let pad = if log {
            0.5
        } else {
            (0.05 * lo.abs()).max(1e-12)
        };
        return (lo - pad, hi + pad);
    }
    (lo - 0.04 * span, hi + 0.04 * span)
}

/// Ends of a bar of +- `e` around `v` on the axis (the lower end clipped on a log axis).
fn bar_ends(log: bool, v: f64, e: f64) -> (f64, f64) {
    let lo = if log && v - e <= 0.0 { v * 1e-3 } else { v - e };
    (axis_value(log, lo), axis_value(log, v + e))
}

struct Transformed {
    points: Vec<(f64, f64)>,
    y_bars: Vec<(f64, f64, f64)>,
    x_bars: Vec<(f64, f64, f64)>,
}

fn transform(s: &Series, xlog: bool, ylog: bool) -> Transformed {
    let mut t = Transformed {
        points: Vec::with_capacity(s.points.len()),
        y_bars: Vec::new(),
        x_bars: Vec::new(),
    };
    for (i, p) in s.points.iter().enumerate() {
        let (x, y) = (axis_value(xlog, p[0]), axis_value(ylog, p[1]));
        t.points.push((x, y));
        if !(x.is_finite() && y.is_finite()) {
            continue;
        }
        if let Some(e) = s
            .y_err
            .as_ref()
            .map(|e| e[i])
            .filter(|e| e.is_finite() && *e > 0.0)
        {
            let (lo, hi) = bar_ends(ylog, p[1], e);
            t.y_bars.push((x, lo, hi));
        }
        if let Some(e) = s
            .x_err
            .as_ref()
            .map(|e| e[i])
            .filter(|e| e.is_finite() && *e > 0.0)
        {
            let (lo, hi) = bar_ends(xlog, p[0], e);
            t.x_bars.push((y, lo, hi));
        }
    }
    t
}

/// Runs of consecutive finite points (a line breaks at a gap).
fn segments(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut out = vec![Vec::new()];
    for &(x, y) in points {
        if x.is_finite() && y.is_finite() {
            out.last_mut().expect("non-empty").push((x, y));
        } else if !out.last().expect("non-empty").is_empty() {
            out.push(Vec::new());
        }
    }
    out.retain(|s| !s.is_empty());
    out
}

fn range_of(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        })
}

fn draw_xy<DB: DrawingBackend>(p: &XyPanel, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let data: Vec<Transformed> = p
        .series
        .iter()
        .map(|s| transform(s, p.x.log, p.y.log))
        .collect();
    let xs = data.iter().flat_map(|t| {
        t.points
            .iter()
            .map(|q| q.0)
            .chain(t.x_bars.iter().flat_map(|b| [b.1, b.2]))
    });
    let spans = p
        .spans
        .iter()
        .flat_map(|s| [axis_value(p.x.log, s.x0), axis_value(p.x.log, s.x1)]);
    let (x0, x1) = match p.x.range {
        Some((a, b)) => (axis_value(p.x.log, a), axis_value(p.x.log, b)),
        None => {
            let (a, b) = range_of(xs.chain(spans));
            padded(a, b, p.x.log)
        }
    };
    let (y0, y1) = match p.y.range {
        Some((a, b)) => (axis_value(p.y.log, a), axis_value(p.y.log, b)),
        None => {
            let values = || {
                data.iter().flat_map(|t| {
                    t.points
                        .iter()
                        .filter(|q| q.0 >= x0 && q.0 <= x1)
                        .map(|q| q.1)
                })
            };
            // Error bars widen the range unless one is longer than three times the values'
            // own span: a near-empty bin's huge bar would flatten every curve, so such bars
            // are clipped at the panel's edge instead, while bars of the data's own size (a
            // few scattered points with wide errors) stay whole.
            let (va, vb) = range_of(values());
            let span = vb - va;
            let bars = data.iter().flat_map(|t| {
                t.y_bars
                    .iter()
                    .filter(move |b| span.is_nan() || span <= 0.0 || b.2 - b.1 <= 3.0 * span)
                    .flat_map(|b| [b.1, b.2])
            });
            let (a, b) = range_of(values().chain(bars));
            padded(a, b, p.y.log)
        }
    };
    let mut chart = ChartBuilder::on(area)
        .caption(&p.caption, (FONT, CAPTION_SIZE))
        .margin(10)
        .margin_right(18)
        .x_label_area_size(48)
        .y_label_area_size(78)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    let (xlog, ylog) = (p.x.log, p.y.log);
    let (xspan, yspan) = (x1 - x0, y1 - y0);
    let xf = move |v: &f64| {
        if xlog {
            style::log_tick(*v)
        } else {
            style::tick_on(*v, xspan)
        }
    };
    let yf = move |v: &f64| {
        if ylog {
            style::log_tick(*v)
        } else {
            style::tick_on(*v, yspan)
        }
    };
    chart
        .configure_mesh()
        .x_desc(p.x.label.as_str())
        .y_desc(p.y.label.as_str())
        .axis_desc_style((FONT, AXIS_SIZE))
        .label_style((FONT, TICK_SIZE))
        .x_labels(label_count(p.x.log, x0, x1))
        .y_labels(label_count(p.y.log, y0, y1))
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()
        .map_err(err)?;
    for s in &p.spans {
        let fill = if s.alternate { SPAN_FILL_2 } else { SPAN_FILL };
        let (a, b) = (axis_value(xlog, s.x0), axis_value(xlog, s.x1));
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(a, y0), (b, y1)],
                fill.mix(0.7).filled(),
            )))
            .map_err(err)?
            .label(s.label.as_str())
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 22, y + 6)], fill.filled()));
    }
    let mut labelled = !p.spans.is_empty();
    for (s, t) in p.series.iter().zip(&data) {
        let c = style::colour(s.colour);
        let thin = c.stroke_width(1);
        for &(x, lo, hi) in &t.y_bars {
            let mid = 0.5 * (lo + hi);
            let (lo, hi) = (lo.max(y0), hi.min(y1));
            chart
                .draw_series(std::iter::once(ErrorBar::new_vertical(
                    x, lo, mid, hi, thin, 8,
                )))
                .map_err(err)?;
        }
        for &(y, lo, hi) in &t.x_bars {
            let mid = 0.5 * (lo + hi);
            chart
                .draw_series(std::iter::once(ErrorBar::new_horizontal(
                    y, lo, mid, hi, thin, 8,
                )))
                .map_err(err)?;
        }
        if s.mark.has_line() {
            for seg in segments(&t.points) {
                if s.mark == Mark::Dashed {
                    chart
                        .draw_series(DashedLineSeries::new(
                            seg,
                            10,
                            6,
                            c.stroke_width(LINE_WIDTH),
                        ))
                        .map_err(err)?;
                } else {
                    chart
                        .draw_series(LineSeries::new(seg, c.stroke_width(LINE_WIDTH)))
                        .map_err(err)?;
                }
            }
        }
        if s.mark.has_marker() {
            let pts = t
                .points
                .iter()
                .copied()
                .filter(|q| q.0.is_finite() && q.1.is_finite());
            draw_markers(&mut chart, pts, s.mark, c)?;
        }
        if !s.label.is_empty() {
            legend_entry(&mut chart, &s.label, s.mark, c)?;
            labelled = true;
        }
    }
    if labelled {
        let pos = match p.legend {
            LegendAt::UpperRight => SeriesLabelPosition::UpperRight,
            LegendAt::UpperLeft => SeriesLabelPosition::UpperLeft,
            LegendAt::LowerRight => SeriesLabelPosition::LowerRight,
            LegendAt::LowerLeft => SeriesLabelPosition::LowerLeft,
        };
        chart
            .configure_series_labels()
            .position(pos)
            .label_font((FONT, LEGEND_SIZE))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .margin(6)
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

/// Tick labels of an axis: on a log axis spanning two or more decades, one per decade.
fn label_count(log: bool, lo: f64, hi: f64) -> usize {
    if log && hi - lo >= 2.0 {
        ((hi - lo).floor() as usize + 1).min(13)
    } else {
        7
    }
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

fn draw_markers<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    pts: impl Iterator<Item = (f64, f64)> + Clone,
    mark: Mark,
    c: RGBColor,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let r = MARKER_SIZE;
    let ri = r as i32;
    match mark {
        Mark::Circle | Mark::LineCircle => chart
            .draw_series(pts.map(|q| Circle::new(q, r, c.filled())))
            .map(|_| ()),
        Mark::OpenCircle => chart
            .draw_series(pts.map(|q| Circle::new(q, r, c.stroke_width(2))))
            .map(|_| ()),
        Mark::Triangle => chart
            .draw_series(pts.map(|q| TriangleMarker::new(q, r + 2, c.filled())))
            .map(|_| ()),
        Mark::Cross => chart
            .draw_series(pts.map(|q| Cross::new(q, r, c.stroke_width(2))))
            .map(|_| ()),
        Mark::Square => {
            chart
                .draw_series(pts.map(|q| {
                    EmptyElement::at(q) + Rectangle::new([(-ri, -ri), (ri, ri)], c.filled())
                }))
                .map(|_| ())
        }
        Mark::Line | Mark::Dashed => Ok(()),
    }
    .map_err(err)
}

fn legend_entry<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    label: &str,
    mark: Mark,
    c: RGBColor,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let ann = chart
        .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
        .map_err(err)?;
    ann.label(label);
    let r = MARKER_SIZE as i32;
    match mark {
        Mark::Line => ann.legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 22, y)], c.stroke_width(LINE_WIDTH))
        }),
        Mark::Dashed => ann.legend(move |(x, y)| {
            EmptyElement::at((x, y))
                + PathElement::new(vec![(0, 0), (8, 0)], c.stroke_width(LINE_WIDTH))
                + PathElement::new(vec![(14, 0), (22, 0)], c.stroke_width(LINE_WIDTH))
        }),
        Mark::LineCircle => ann.legend(move |(x, y)| {
            EmptyElement::at((x, y))
                + PathElement::new(vec![(0, 0), (22, 0)], c.stroke_width(LINE_WIDTH))
                + Circle::new((11, 0), MARKER_SIZE, c.filled())
        }),
        Mark::Circle => ann.legend(move |(x, y)| Circle::new((x + 11, y), MARKER_SIZE, c.filled())),
        Mark::OpenCircle => {
            ann.legend(move |(x, y)| Circle::new((x + 11, y), MARKER_SIZE, c.stroke_width(2)))
        }
        Mark::Triangle => {
            ann.legend(move |(x, y)| TriangleMarker::new((x + 11, y), MARKER_SIZE + 2, c.filled()))
        }
        Mark::Cross => {
            ann.legend(move |(x, y)| Cross::new((x + 11, y), MARKER_SIZE, c.stroke_width(2)))
        }
        Mark::Square => ann.legend(move |(x, y)| {
            Rectangle::new([(x + 11 - r, y - r), (x + 11 + r, y + r)], c.filled())
        }),
    };
    Ok(())
}

/// Width (px) of the colour-bar strip right of a map, with its tick labels.
const BAR_STRIP: u32 = 92;

fn draw_map<DB: DrawingBackend>(
    m: &MapPanel,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let (lo, hi) = m
        .limits()
        .ok_or_else(|| PlotError::Empty(m.caption.clone()))?;
    let (w, h) = area.dim_in_pixel();
    let (map_area, bar_area) = area.split_horizontally(w.saturating_sub(BAR_STRIP));
    let half = 0.5 * m.cell_size;
    let finite: Vec<&[f64; 3]> = m.cells.iter().filter(|c| c[2].is_finite()).collect();
    let outline = m.outline.iter().chain(&m.guides).flatten();
    let (mut x0, mut x1) = range_of(
        finite
            .iter()
            .flat_map(|c| [c[0] - half, c[0] + half])
            .chain(outline.clone().map(|p| p[0])),
    );
    let (mut z0, mut z1) = range_of(
        finite
            .iter()
            .flat_map(|c| [c[1] - half, c[1] + half])
            .chain(outline.map(|p| p[1])),
    );
    // Equal scales on x and z, so the wedge keeps its angle.
    let (left, bottom, margin, caption) = (58.0, 44.0, 8.0, 30.0);
    let pw = (w.saturating_sub(BAR_STRIP)) as f64 - left - 2.0 * margin;
    let ph = h as f64 - bottom - caption - 2.0 * margin;
    let (sx, sz) = (x1 - x0, z1 - z0);
    if sx / sz > pw / ph {
        let grow = 0.5 * (sx * ph / pw - sz);
        (z0, z1) = (z0 - grow, z1 + grow);
    } else {
        let grow = 0.5 * (sz * pw / ph - sx);
        (x0, x1) = (x0 - grow, x1 + grow);
    }
    let mut chart = ChartBuilder::on(&map_area)
        .caption(&m.caption, (FONT, CAPTION_SIZE))
        .margin(margin as u32)
        .x_label_area_size(bottom as u32)
        .y_label_area_size(left as u32)
        .build_cartesian_2d(x0..x1, z0..z1)
        .map_err(err)?;
    let tf = |v: &f64| style::tick(*v);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (cm)")
        .y_desc("z (cm)")
        .axis_desc_style((FONT, AXIS_SIZE))
        .label_style((FONT, TICK_SIZE))
        .x_labels(5)
        .y_labels(6)
        .x_label_formatter(&tf)
        .y_label_formatter(&tf)
        .draw()
        .map_err(err)?;
    let paint = |v: f64| {
        let t = (v - lo) / (hi - lo);
        if m.signed {
            style::diverging(t)
        } else {
            style::sequential(t)
        }
    };
    chart
        .draw_series(finite.iter().map(|c| {
            Rectangle::new(
                [(c[0] - half, c[1] - half), (c[0] + half, c[1] + half)],
                paint(c[2]).filled(),
            )
        }))
        .map_err(err)?;
    for line in &m.outline {
        chart
            .draw_series(LineSeries::new(
                line.iter().map(|p| (p[0], p[1])),
                BLACK.stroke_width(2),
            ))
            .map_err(err)?;
    }
    for line in &m.guides {
        chart
            .draw_series(DashedLineSeries::new(
                line.iter().map(|p| (p[0], p[1])),
                6,
                5,
                RGBColor(90, 90, 90).stroke_width(1),
            ))
            .map_err(err)?;
    }
    // Colour bar: the scale's range in 120 steps. Its tick labels are drawn left-aligned to
    // the right of the bar, so a label never runs into the bar whatever its width.
    let mut bar = ChartBuilder::on(&bar_area)
        .margin_top(caption as u32 + margin as u32)
        .margin_bottom(bottom as u32 + margin as u32)
        .margin_left(4)
        .margin_right(BAR_STRIP - 26)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(err)?;
    let steps = 120;
    bar.draw_series((0..steps).map(|i| {
        let a = lo + (hi - lo) * i as f64 / steps as f64;
        let b = lo + (hi - lo) * (i + 1) as f64 / steps as f64;
        Rectangle::new([(0.0, a), (1.0, b)], paint(0.5 * (a + b)).filled())
    }))
    .map_err(err)?;
    bar.draw_series(std::iter::once(Rectangle::new(
        [(0.0, lo), (1.0, hi)],
        BLACK.stroke_width(1),
    )))
    .map_err(err)?;
    let text =
        TextStyle::from((FONT, TICK_SIZE).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    bar.draw_series(nice_ticks(lo, hi, 6).into_iter().map(|v| {
        EmptyElement::at((1.0, v))
            + PathElement::new(vec![(0, 0), (4, 0)], BLACK.stroke_width(1))
            + Text::new(style::tick(v), (7, 0), text.clone())
    }))
    .map_err(err)?;
    Ok(())
}

/// Round tick values inside [lo, hi], about `n` of them (steps of 1, 2 or 5 x 10^k).
fn nice_ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let raw = (hi - lo) / n.max(1) as f64;
    if !(raw.is_finite() && raw > 0.0) {
        return vec![lo];
    }
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_break_at_gaps() {
        let s = segments(&[
            (0.0, 1.0),
            (1.0, 2.0),
            (2.0, f64::NAN),
            (3.0, 1.0),
            (f64::NAN, 0.0),
        ]);
        assert_eq!(s.len(), 2);
        assert_eq!(s[0].len(), 2);
        assert_eq!(s[1], vec![(3.0, 1.0)]);
    }

    #[test]
    fn log_axis_drops_non_positive_values() {
        assert!(axis_value(true, 0.0).is_nan());
        assert_eq!(axis_value(true, 100.0), 2.0);
        let (lo, hi) = bar_ends(true, 1.0, 2.0);
        assert!(lo.is_finite() && hi > 0.0);
        assert!(padded(1.0, 1.0, false).0 < 1.0);
        assert_eq!(
            nice_ticks(0.0, 1.0, 5),
            vec![0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]
        );
        assert_eq!(nice_ticks(-43.0, -11.0, 6), vec![-40.0, -30.0, -20.0]);
        assert_eq!(nice_ticks(0.0, 2600.0, 6).len(), 6);
    }
}
