//! What a figure shows, as plain data: panels of curves, points with error bars, shaded
//! intervals, and 2-D maps. The figure functions build these from analysis results; one
//! renderer ([`super::render()`]) draws them, so every figure shares the house style and the
//! same drawing reaches PNG and SVG.

/// A figure: a grid of panels under one title, written as `<name>.png` / `<name>.svg`.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File stem, e.g. `fig03_dndt`.
    pub name: String,
    /// Title printed above the panels (the paper's figure it is the analogue of).
    pub title: String,
    /// Panels, row-major.
    pub panels: Vec<Panel>,
    /// Panels per row.
    pub columns: usize,
}

impl Figure {
    /// A figure with `columns` panels per row.
    pub fn new(name: &str, title: &str, columns: usize, panels: Vec<Panel>) -> Self {
        Self {
            name: name.to_string(),
            title: title.to_string(),
            panels,
            columns: columns.max(1),
        }
    }

    /// Rows of panels.
    pub fn rows(&self) -> usize {
        self.panels.len().div_ceil(self.columns)
    }
}

/// One panel.
#[derive(Debug, Clone, PartialEq)]
pub enum Panel {
    /// Curves and points against two axes.
    Xy(XyPanel),
    /// A scalar field over the hopper's x-z plane with a colour bar.
    Map(MapPanel),
}

/// An axis: its description with units, and whether it is logarithmic.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Description with units, e.g. `r (cm)`.
    pub label: String,
    /// Base-10 logarithmic.
    pub log: bool,
    /// Fixed range; default: the data's with a margin.
    pub range: Option<(f64, f64)>,
}

impl Axis {
    /// A linear axis.
    pub fn linear(label: &str) -> Self {
        Self {
            label: label.to_string(),
            log: false,
            range: None,
        }
    }

    /// A logarithmic axis.
    pub fn log(label: &str) -> Self {
        Self {
            log: true,
            ..Self::linear(label)
        }
    }

    /// The same axis with a fixed range.
    pub fn with_range(mut self, lo: f64, hi: f64) -> Self {
        self.range = Some((lo, hi));
        self
    }
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mark {
    /// Solid line.
    Line,
    /// Dashed line.
    Dashed,
    /// Filled circles.
    Circle,
    /// Open circles.
    OpenCircle,
    /// Triangles.
    Triangle,
    /// Crosses.
    Cross,
    /// Filled squares.
    Square,
    /// Line through filled circles.
    LineCircle,
}

impl Mark {
    /// The i-th marker kind, for sweeps where each system gets its own.
    pub fn nth_marker(i: usize) -> Mark {
        [
            Mark::LineCircle,
            Mark::Triangle,
            Mark::Square,
            Mark::Cross,
            Mark::OpenCircle,
            Mark::Circle,
        ][i % 6]
    }

    /// The `i`-th marker for scattered points (never joined by a line: the bins of mu(I)
    /// are not ordered along I).
    pub fn nth_point(i: usize) -> Mark {
        [
            Mark::Triangle,
            Mark::Square,
            Mark::Cross,
            Mark::OpenCircle,
            Mark::Circle,
        ][i % 5]
    }

    /// Whether points are joined by a line.
    pub fn has_line(self) -> bool {
        matches!(self, Mark::Line | Mark::Dashed | Mark::LineCircle)
    }

    /// Whether points get a marker.
    pub fn has_marker(self) -> bool {
        !matches!(self, Mark::Line | Mark::Dashed)
    }
}

/// A named set of points; non-finite points break a line and are not drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry (empty: not in the legend).
    pub label: String,
    /// (x, y) points.
    pub points: Vec<[f64; 2]>,
    /// Standard errors of y (error bars of +- one se), when the data has them.
    pub y_err: Option<Vec<f64>>,
    /// Standard errors of x.
    pub x_err: Option<Vec<f64>>,
    /// Drawing style.
    pub mark: Mark,
    /// Palette index ([`super::style::colour`]).
    pub colour: usize,
}

impl Series {
    /// A series from x and y columns.
    pub fn new(label: &str, x: &[f64], y: &[f64], mark: Mark, colour: usize) -> Self {
        Self {
            label: label.to_string(),
            points: x.iter().zip(y).map(|(&x, &y)| [x, y]).collect(),
            y_err: None,
            x_err: None,
            mark,
            colour,
        }
    }

    /// The same series with y error bars (non-finite entries draw no bar).
    pub fn with_y_err(mut self, se: &[f64]) -> Self {
        if se.iter().any(|e| e.is_finite() && *e > 0.0) {
            self.y_err = Some(se.to_vec());
        }
        self
    }

    /// The same series with x error bars.
    pub fn with_x_err(mut self, se: &[f64]) -> Self {
        if se.iter().any(|e| e.is_finite() && *e > 0.0) {
            self.x_err = Some(se.to_vec());
        }
        self
    }

    /// A function sampled at `n` points over [lo, hi].
    pub fn curve(
        label: &str,
        lo: f64,
        hi: f64,
        n: usize,
        f: impl Fn(f64) -> f64,
        mark: Mark,
        colour: usize,
    ) -> Self {
        let n = n.max(2);
        let x: Vec<f64> = (0..n)
            .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
            .collect();
        let y: Vec<f64> = x.iter().map(|&x| f(x)).collect();
        Self::new(label, &x, &y, mark, colour)
    }

    /// Points with both coordinates finite.
    pub fn finite_points(&self) -> usize {
        self.points
            .iter()
            .filter(|p| p[0].is_finite() && p[1].is_finite())
            .count()
    }
}

/// A shaded interval of x (a time window), with its legend entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Span {
    /// Legend entry.
    pub label: String,
    /// Interval start.
    pub x0: f64,
    /// Interval end.
    pub x1: f64,
    /// Second fill colour instead of the first.
    pub alternate: bool,
}

/// Where the legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegendAt {
    /// Upper right corner.
    UpperRight,
    /// Upper left corner.
    UpperLeft,
    /// Lower right corner.
    LowerRight,
    /// Lower left corner.
    LowerLeft,
}

/// An x-y panel.
#[derive(Debug, Clone, PartialEq)]
pub struct XyPanel {
    /// Caption, e.g. `(a) v_r`.
    pub caption: String,
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// Data and curves, drawn in order.
    pub series: Vec<Series>,
    /// Shaded intervals, drawn under the series.
    pub spans: Vec<Span>,
    /// Legend position.
    pub legend: LegendAt,
}

impl XyPanel {
    /// A panel without series.
    pub fn new(caption: &str, x: Axis, y: Axis) -> Self {
        Self {
            caption: caption.to_string(),
            x,
            y,
            series: Vec::new(),
            spans: Vec::new(),
            legend: LegendAt::UpperRight,
        }
    }

    /// Adds a series.
    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    /// Sets the legend position.
    pub fn legend_at(mut self, at: LegendAt) -> Self {
        self.legend = at;
        self
    }

    /// Whether any series has a drawable point.
    pub fn has_data(&self) -> bool {
        self.series.iter().any(|s| s.finite_points() > 0)
    }
}

/// A 2-D map over the x-z plane (cm, apex at the origin) of square bins.
#[derive(Debug, Clone, PartialEq)]
pub struct MapPanel {
    /// Caption, e.g. `(a) v_r`.
    pub caption: String,
    /// Colour bar description with units.
    pub colour_label: String,
    /// Bin centres and values (x, z, value); non-finite values are not drawn.
    pub cells: Vec<[f64; 3]>,
    /// Side of a square bin (cm).
    pub cell_size: f64,
    /// Signed field: diverging colours, symmetric about zero.
    pub signed: bool,
    /// Outline polylines in (x, z) (the wedge walls, the orifice), drawn solid.
    pub outline: Vec<Vec<[f64; 2]>>,
    /// Polylines drawn dashed (the measured free surface).
    pub guides: Vec<Vec<[f64; 2]>>,
}

impl MapPanel {
    /// Colour-scale limits: the 1st and 99th percentiles of the finite values (a few extreme
    /// bins at the free surface or the exit would otherwise wash out the map); symmetric about
    /// zero for a signed field. `None` when no cell has a finite value.
    pub fn limits(&self) -> Option<(f64, f64)> {
        let mut v: Vec<f64> = self
            .cells
            .iter()
            .map(|c| c[2])
            .filter(|x| x.is_finite())
            .collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
        let (mut lo, mut hi) = (q(0.01), q(0.99));
        if self.signed {
            let m = lo.abs().max(hi.abs());
            (lo, hi) = (-m, m);
        }
        if hi - lo <= f64::EPSILON * hi.abs().max(1.0) {
            let pad = if hi == 0.0 { 1.0 } else { 0.05 * hi.abs() };
            (lo, hi) = (lo - pad, hi + pad);
        }
        Some((lo, hi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_limits_clip_outliers_and_centre_signed_fields() {
        let mut cells: Vec<[f64; 3]> = (0..200).map(|i| [0.0, 0.0, i as f64]).collect();
        cells.push([0.0, 0.0, 1e9]);
        cells.push([0.0, 0.0, f64::NAN]);
        let mut m = MapPanel {
            caption: String::new(),
            colour_label: String::new(),
            cells,
            cell_size: 0.1,
            signed: false,
            outline: vec![],
            guides: vec![],
        };
        let (lo, hi) = m.limits().unwrap();
        assert!((1.0..=3.0).contains(&lo), "{lo}");
        assert!(hi < 1000.0, "{hi}");
        m.signed = true;
        let (lo, hi) = m.limits().unwrap();
        assert_eq!(lo, -hi);
        m.cells = vec![[0.0, 0.0, 2.0]];
        m.signed = false;
        let (lo, hi) = m.limits().unwrap();
        assert!(lo < 2.0 && hi > 2.0);
        m.cells.clear();
        assert!(m.limits().is_none());
    }

    #[test]
    fn series_helpers() {
        let s = Series::new("a", &[1.0, 2.0, f64::NAN], &[1.0, 2.0, 3.0], Mark::Line, 0)
            .with_y_err(&[f64::NAN, f64::NAN, f64::NAN]);
        assert_eq!(s.finite_points(), 2);
        assert!(s.y_err.is_none());
        let c = Series::curve("c", 0.0, 1.0, 11, |x| x * x, Mark::Dashed, 1);
        assert_eq!(c.points.len(), 11);
        assert_eq!(c.points[10], [1.0, 1.0]);
        let f = Figure::new("f", "t", 2, vec![]);
        assert_eq!(f.rows(), 0);
    }
}
