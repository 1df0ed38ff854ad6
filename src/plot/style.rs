//! The one house style of every figure: the embedded font, sizes, the palette, the colour maps
//! and the output formats. Figures never choose their own fonts or colours.

use std::str::FromStr;
use std::sync::OnceLock;

use plotters::style::colors::colormaps::{ColorMap, DerivedColorMap, ViridisRGB};
use plotters::style::{FontStyle, RGBColor, register_font};

use super::PlotError;

/// DejaVu Sans (Bitstream Vera licence, `assets/fonts/LICENSE-DejaVu.txt`), embedded so text
/// renders on a machine with no system fonts (plotters' `ab_glyph` backend reads no files).
static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// The family name every text style uses; the embedded font is registered under it.
pub const FONT: &str = "sans-serif";

/// Registers the embedded font once per process (idempotent, thread-safe).
pub fn ensure_font() -> Result<(), PlotError> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| register_font(FONT, FontStyle::Normal, DEJAVU_SANS).is_ok());
    if ok { Ok(()) } else { Err(PlotError::Font) }
}

/// Pixel size of one panel of an x-y figure.
pub const PANEL: (u32, u32) = (520, 390);
/// Pixel size of one panel of a 2-D map (with its colour bar).
pub const MAP_PANEL: (u32, u32) = (440, 420);
/// Height of the figure title band.
pub const TITLE_BAND: u32 = 40;
/// Font sizes (px): figure title, panel caption, axis description, tick labels, legend.
pub const TITLE_SIZE: f64 = 22.0;
/// Panel caption size.
pub const CAPTION_SIZE: f64 = 18.0;
/// Axis description size.
pub const AXIS_SIZE: f64 = 17.0;
/// Tick label size.
pub const TICK_SIZE: f64 = 14.0;
/// Legend text size.
pub const LEGEND_SIZE: f64 = 13.0;
/// Line width of curves (px).
pub const LINE_WIDTH: u32 = 2;
/// Marker radius (px).
pub const MARKER_SIZE: u32 = 4;

/// Axis descriptions with units (CGS, as the paper).
pub mod label {
    /// Radial distance from the apex.
    pub const R: &str = "r (cm)";
    /// Time.
    pub const T: &str = "t (s)";
    /// Radial velocity.
    pub const V_R: &str = "v_r (cm/s)";
    /// Tangential velocity.
    pub const V_THETA: &str = "v_θ (cm/s)";
    /// Solid fraction (Eq. 21).
    pub const PHI: &str = "solid fraction φ (-)";
    /// Radial normal stress.
    pub const SIGMA_RR: &str = "σ_rr (dyn/cm²)";
    /// Tangential normal stress.
    pub const SIGMA_TT: &str = "σ_θθ (dyn/cm²)";
    /// Shear stress.
    pub const SIGMA_RT: &str = "σ_rθ (dyn/cm²)";
    /// Pressure.
    pub const P: &str = "P (dyn/cm²)";
    /// Shear rate.
    pub const SHEAR_RATE: &str = "shear rate (1/s)";
    /// Stress ratio (Eqs. 2, 17).
    pub const K: &str = "k = σ_θθ/σ_rr (-)";
    /// Inertial number (Eq. 14).
    pub const I: &str = "inertial number I (-)";
    /// Friction coefficient (Eq. 25).
    pub const MU: &str = "friction coefficient μ (-)";
    /// Velocity constant of Eq. 4.
    pub const A: &str = "A (cm²/s)";
    /// Mass flow rate.
    pub const MDOT: &str = "mass flow rate (g/s)";
}

/// Okabe-Ito colours (distinguishable with the common colour-vision deficiencies), then a
/// few more for long sweeps.
const PALETTE: [RGBColor; 10] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(120, 80, 40),
    RGBColor(110, 110, 110),
    RGBColor(150, 40, 40),
];

/// Colour `i` of the palette (cycling).
pub fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Fill of a shaded x interval (a time window).
pub const SPAN_FILL: RGBColor = RGBColor(255, 221, 150);
/// Fill of a second kind of shaded interval.
pub const SPAN_FILL_2: RGBColor = RGBColor(190, 215, 245);

/// Viridis (plotters' colour map), for fields of one sign: t in [0, 1].
pub fn sequential(t: f64) -> RGBColor {
    ViridisRGB::get_color(clamp_unit(t))
}

/// Blue-white-red, for signed fields centred on zero (v_theta, sigma_rtheta): t in [0, 1],
/// 0.5 is zero.
pub fn diverging(t: f64) -> RGBColor {
    // ColorBrewer RdBu, reversed.
    static MAP: OnceLock<DerivedColorMap<RGBColor>> = OnceLock::new();
    MAP.get_or_init(|| {
        DerivedColorMap::new(&[
            RGBColor(33, 102, 172),
            RGBColor(103, 169, 207),
            RGBColor(209, 229, 240),
            RGBColor(247, 247, 247),
            RGBColor(253, 219, 199),
            RGBColor(239, 138, 98),
            RGBColor(178, 24, 43),
        ])
    })
    .get_color(clamp_unit(t))
}

fn clamp_unit(t: f64) -> f64 {
    if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// Output file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// PNG raster (plotters' bitmap backend).
    Png,
    /// SVG vector (plotters' SVG backend); text stays text.
    Svg,
}

impl Format {
    /// File extension.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Png => "png",
            Format::Svg => "svg",
        }
    }

    /// Parses a comma-separated list such as `png,svg`.
    pub fn parse_list(s: &str) -> Result<Vec<Format>, PlotError> {
        s.split(',')
            .filter(|x| !x.trim().is_empty())
            .map(|x| x.trim().parse())
            .collect()
    }
}

impl FromStr for Format {
    type Err = PlotError;
    fn from_str(s: &str) -> Result<Self, PlotError> {
        match s.to_ascii_lowercase().as_str() {
            "png" => Ok(Format::Png),
            "svg" => Ok(Format::Svg),
            other => Err(PlotError::Format(other.to_string())),
        }
    }
}

/// Tick label: at most 4 significant digits, scientific outside [1e-3, 1e5).
pub fn tick(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.1e}");
        return s.replace(".0e", "e");
    }
    let digits = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Tick label of a log10 axis: the value 10^v.
pub fn log_tick(v: f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        let k = v.round() as i64;
        if (-3..=4).contains(&k) {
            tick(10f64.powi(k as i32))
        } else {
            format!("1e{k}")
        }
    } else {
        // Between decades the label is the value at the tick to 3 significant digits.
        let x = 10f64.powf(v);
        let digits = (2 - x.log10().floor() as i32).max(0) as usize;
        tick(format!("{x:.digits$}").parse().unwrap_or(x))
    }
}

/// Tick label of a linear axis spanning `span`: values within 1e-9 of the span of zero are
/// zero (the tick positions are sums of steps, so zero comes out as, say, 3.5e-18).
pub fn tick_on(v: f64, span: f64) -> String {
    if v.abs() <= 1e-9 * span.abs() {
        "0".into()
    } else {
        tick(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_short() {
        assert_eq!(tick(0.30000000000000004), "0.3");
        assert_eq!(tick(2500.0), "2500");
        assert_eq!(tick(1.5e-5), "1.5e-5");
        assert_eq!(tick(-12.25), "-12.25");
        assert_eq!(log_tick(-6.0), "1e-6");
        assert_eq!(log_tick(2.0), "100");
        assert_eq!(log_tick(-2.0), "0.01");
        // Regression: a short log axis was labelled 158.5, 251.2, 398.1.
        assert_eq!(log_tick(2.2), "158");
        assert_eq!(log_tick(0.4), "2.51");
        // Regression: the zero tick of a linear axis was labelled 3.5e-18.
        assert_eq!(tick_on(3.5e-18, 0.04), "0");
        assert_eq!(tick_on(0.01, 0.04), "0.01");
    }

    #[test]
    fn colour_maps_hit_their_ends() {
        assert_eq!(sequential(0.0), RGBColor(68, 1, 84));
        assert_eq!(sequential(1.0), RGBColor(254, 232, 37));
        assert_eq!(diverging(0.5), RGBColor(247, 247, 247));
        assert_eq!(sequential(f64::NAN), sequential(0.0));
    }

    #[test]
    fn formats_parse() {
        assert_eq!(
            Format::parse_list("png, SVG").unwrap(),
            vec![Format::Png, Format::Svg]
        );
        assert!(Format::parse_list("png,jpeg").is_err());
        ensure_font().unwrap();
    }
}
