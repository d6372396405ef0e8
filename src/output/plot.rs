//! Line plots in the style of the paper's panels, written as SVG and PNG. Text on PNGs uses
//! the bundled DejaVu Sans (no system fonts needed).

use super::PlotError;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use std::path::Path;
use std::sync::Once;

static FONT: Once = Once::new();

pub(crate) fn register() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../assets/DejaVuSans.ttf");
        let _ = register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

/// One curve.
#[derive(Clone, Debug)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// Dashed reference lines (limits, guides).
    pub dashed: bool,
    /// Draw markers instead of a line.
    pub markers: bool,
    /// Palette index (default: the series' position).
    pub color: Option<usize>,
}

impl Series {
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            dashed: false,
            markers: false,
            color: None,
        }
    }
    pub fn dashed(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            dashed: true,
            markers: false,
            color: None,
        }
    }
    pub fn markers(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            dashed: false,
            markers: true,
            color: None,
        }
    }
}

/// A plot: axes, curves, and optional particles (circles) for profile panels.
#[derive(Clone, Debug, Default)]
pub struct Plot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Circles (centre x, centre y, radius) drawn filled in grey: the particles.
    pub circles: Vec<(f64, f64, f64)>,
    /// Same scale on both axes (profiles).
    pub equal_aspect: bool,
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

impl Plot {
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let pts = self
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|p| p.0.is_finite() && p.1.is_finite());
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        for &(cx, cy, r) in &self.circles {
            x0 = x0.min(cx - r);
            x1 = x1.max(cx + r);
            y0 = y0.min(cy - r);
            y1 = y1.max(cy + r);
        }
        if !x0.is_finite() {
            (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
        }
        let pad = |a: f64, b: f64| {
            let d = if b > a { 0.04 * (b - a) } else { 0.5 };
            (a - d, b + d)
        };
        (
            self.x_range.unwrap_or(pad(x0, x1)),
            self.y_range.unwrap_or(pad(y0, y1)),
        )
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        let e = |err: DrawingAreaErrorKind<DB::ErrorType>| PlotError::Draw(format!("{err:?}"));
        root.fill(&WHITE).map_err(e)?;
        let ((x0, x1), (y0, y1)) = self.ranges();
        let mut chart = ChartBuilder::on(&root)
            .caption(&self.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(e)?;
        for &(cx, cy, r) in &self.circles {
            let n = 200;
            let pts: Vec<(f64, f64)> = (0..=n)
                .map(|i| {
                    let t = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
                    (cx + r * t.cos(), cy + r * t.sin())
                })
                .collect();
            chart
                .draw_series(std::iter::once(Polygon::new(
                    pts,
                    RGBColor(200, 200, 200).filled(),
                )))
                .map_err(e)?;
        }
        for (k, s) in self.series.iter().enumerate() {
            let color = if s.dashed {
                BLACK
            } else {
                PALETTE[s.color.unwrap_or(k) % PALETTE.len()]
            };
            let style = color.stroke_width(2);
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .collect();
            let anno = if s.markers {
                chart
                    .draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))
                    .map_err(e)?
            } else if s.dashed {
                chart
                    .draw_series(DashedLineSeries::new(pts, 6, 4, style))
                    .map_err(e)?
            } else {
                chart.draw_series(LineSeries::new(pts, style)).map_err(e)?
            };
            if !s.label.is_empty() {
                anno.label(s.label.clone()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            }
        }
        if self.series.iter().any(|s| !s.label.is_empty()) {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 15))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(e)?;
        }
        root.present().map_err(e)?;
        Ok(())
    }

    /// Pixel size: 800 × 600, or with the data's aspect ratio for equal-aspect plots.
    fn size(&self) -> (u32, u32) {
        if !self.equal_aspect {
            return (800, 600);
        }
        let ((x0, x1), (y0, y1)) = self.ranges();
        let ratio = ((y1 - y0) / (x1 - x0)).clamp(0.3, 3.0);
        let w = 800.0;
        let h = (w - 72.0) * ratio + 57.0 + 30.0;
        (w as u32, h.round() as u32)
    }

    /// Write `<base>.svg` and `<base>.png`.
    pub fn write(&self, base: &Path) -> Result<(), PlotError> {
        register();
        PlotError::create_parent(base)?;
        let size = self.size();
        let svg = base.with_extension("svg");
        let png = base.with_extension("png");
        self.draw(SVGBackend::new(&svg, size).into_drawing_area())?;
        self.draw(BitMapBackend::new(&png, size).into_drawing_area())?;
        Ok(())
    }
}
