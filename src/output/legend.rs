//! The legend of a plot: entries in rich text with a sample of each series' line and marker,
//! boxed in the corner of the plotting area that covers the fewest data points; if every
//! corner covers some, the plot gains headroom and the legend goes on top. Plots with shaded
//! regions, and plots whose legend would need more than doubling the y range, put it beside
//! the chart instead.

use super::PlotError;
use super::plot::{Chart, Region, Series, Style, color_of};
use super::rich::{Rich, draw_rich, rich_width};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Length of the line sample, padding inside the box and between entries, as multiples of
/// the font size.
const SAMPLE: f64 = 2.0;
const INSET: f64 = 0.45;
const GAP: f64 = 0.35;
/// Distance of the box from the plotting area's edge, in font sizes.
const MARGIN: f64 = 0.4;
/// Each line segment is checked at this many points for falling under the legend.
const SUBDIVIDE: usize = 6;
/// Extra headroom beyond the legend's height, as a fraction of it.
const HEADROOM_SLACK: f64 = 0.15;

pub struct Legend {
    entries: Vec<(Sample, Rich)>,
    size: f64,
}

/// What an entry shows beside its text: a series' line and marker, or a region's swatch.
#[derive(Clone, Copy, Debug)]
enum Sample {
    Series(usize),
    Swatch(RGBColor),
}

#[derive(Clone, Copy, Debug)]
enum Corner {
    UpperRight,
    UpperLeft,
    LowerRight,
    LowerLeft,
}

const CORNERS: [Corner; 4] = [
    Corner::UpperRight,
    Corner::UpperLeft,
    Corner::LowerRight,
    Corner::LowerLeft,
];

impl Legend {
    /// The legend of the labelled regions and series (None if none has a label).
    pub fn of(series: &[Series], regions: &[Region], size: f64) -> Option<Self> {
        let swatches = regions
            .iter()
            .filter(|r| !r.label.is_empty())
            .map(|r| (Sample::Swatch(r.fill), Rich::parse(&r.label)));
        let lines = series
            .iter()
            .enumerate()
            .filter(|(_, s)| !s.label.is_empty())
            .map(|(k, s)| (Sample::Series(k), Rich::parse(&s.label)));
        let entries: Vec<(Sample, Rich)> = swatches.chain(lines).collect();
        (!entries.is_empty()).then_some(Self { entries, size })
    }

    /// The box's width and height in pixels, its text measured in `area`.
    pub fn box_size<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> (f64, f64) {
        let text = self
            .entries
            .iter()
            .map(|(_, r)| rich_width(area, r, self.size))
            .fold(0.0, f64::max);
        let w = text + self.size * (SAMPLE + 3.0 * INSET);
        let h = self.entries.len() as f64 * self.size * (1.0 + GAP) + self.size * 2.0 * INSET;
        (w, h)
    }

    fn chart_box<DB: DrawingBackend>(&self, chart: &Chart<DB>) -> (f64, f64) {
        self.box_size(&chart.plotting_area().strip_coord_spec())
    }

    /// The box (x0, y0, x1, y1) in pixels at a corner.
    fn rect<DB: DrawingBackend>(&self, chart: &Chart<DB>, c: Corner) -> (f64, f64, f64, f64) {
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        let (w, h) = self.chart_box(chart);
        let m = MARGIN * self.size;
        let (l, r, t, b) = (
            xr.start as f64 + m,
            xr.end as f64 - m,
            yr.start as f64 + m,
            yr.end as f64 - m,
        );
        match c {
            Corner::UpperRight => (r - w, t, r, t + h),
            Corner::UpperLeft => (l, t, l + w, t + h),
            Corner::LowerRight => (r - w, b - h, r, b),
            Corner::LowerLeft => (l, b - h, l + w, b),
        }
    }

    /// How many points (and points along the lines) of the series fall in the box.
    fn covered<DB: DrawingBackend>(
        &self,
        chart: &Chart<DB>,
        series: &[Series],
        rect: (f64, f64, f64, f64),
    ) -> usize {
        let inside = |p: (i32, i32)| {
            let (x, y) = (p.0 as f64, p.1 as f64);
            x >= rect.0 && x <= rect.2 && y >= rect.1 && y <= rect.3
        };
        let mut n = 0;
        for s in series {
            let px: Vec<(i32, i32)> = s
                .points
                .iter()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .map(|p| chart.backend_coord(p))
                .collect();
            n += px.iter().filter(|&&p| inside(p)).count();
            if !matches!(s.style, Style::Markers | Style::Ring) {
                for w in px.windows(2) {
                    let (a, b) = (w[0], w[1]);
                    n += (1..SUBDIVIDE)
                        .map(|k| k as f64 / SUBDIVIDE as f64)
                        .map(|t| {
                            (
                                (a.0 as f64 + t * (b.0 - a.0) as f64) as i32,
                                (a.1 as f64 + t * (b.1 - a.1) as f64) as i32,
                            )
                        })
                        .filter(|&p| inside(p))
                        .count();
                }
            }
        }
        n
    }

    /// The corner covering the fewest points, and how many it covers.
    fn best<DB: DrawingBackend>(&self, chart: &Chart<DB>, series: &[Series]) -> (Corner, usize) {
        CORNERS
            .iter()
            .map(|&c| (c, self.covered(chart, series, self.rect(chart, c))))
            .min_by_key(|&(_, n)| n)
            .unwrap_or((Corner::UpperRight, 0))
    }

    /// If every corner covers data: the fraction of the y range to add at the top so the
    /// legend fits above the data.
    pub fn headroom<DB: DrawingBackend>(
        &self,
        chart: &Chart<DB>,
        series: &[Series],
    ) -> Option<f64> {
        if self.best(chart, series).1 == 0 {
            return None;
        }
        let (_, yr) = chart.plotting_area().get_pixel_range();
        let plot_h = (yr.end - yr.start) as f64;
        let (_, h) = self.chart_box(chart);
        let need = h * (1.0 + HEADROOM_SLACK) + MARGIN * self.size;
        Some(need / (plot_h - need).max(plot_h * 0.2))
    }

    /// Draw the legend in its best corner.
    pub fn draw<DB: DrawingBackend>(
        &self,
        chart: &Chart<DB>,
        series: &[Series],
    ) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        let (corner, _) = self.best(chart, series);
        let (x0, y0, x1, y1) = self.rect(chart, corner);
        let area = chart.plotting_area().strip_coord_spec();
        let (ox, oy) = (
            area.get_base_pixel().0 as f64,
            area.get_base_pixel().1 as f64,
        );
        self.draw_box(&area, (x0 - ox, y0 - oy, x1 - ox, y1 - oy), series)
    }

    /// Draw the legend with its top-left corner at `(x, y)` of `area` (beside the chart).
    pub fn draw_at<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        (x, y): (f64, f64),
        series: &[Series],
    ) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        let (w, h) = self.box_size(area);
        self.draw_box(area, (x, y, x + w, y + h), series)
    }

    /// The box and its entries in `rect` (pixels of `area`).
    fn draw_box<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        (x0, y0, x1, y1): (f64, f64, f64, f64),
        series: &[Series],
    ) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        let err = |e| PlotError::Draw(format!("{e:?}"));
        let rect = [(x0 as i32, y0 as i32), (x1 as i32, y1 as i32)];
        area.draw(&Rectangle::new(rect, WHITE.filled()))
            .map_err(err)?;
        area.draw(&Rectangle::new(
            rect,
            BLACK.stroke_width((self.size / 18.0).max(1.0) as u32),
        ))
        .map_err(err)?;
        for (row, (sample, text)) in self.entries.iter().enumerate() {
            let top = y0 + self.size * (INSET + row as f64 * (1.0 + GAP));
            let mid = (top + self.size * 0.55) as i32;
            let sx0 = (x0 + self.size * INSET) as i32;
            let sx1 = sx0 + (self.size * SAMPLE) as i32;
            match *sample {
                Sample::Series(k) => self.draw_sample(area, &series[k], k, (sx0, sx1, mid))?,
                Sample::Swatch(c) => {
                    let h = (self.size * 0.4) as i32;
                    let sw = [(sx0, mid - h), (sx1, mid + h)];
                    area.draw(&Rectangle::new(sw, c.filled())).map_err(err)?;
                    area.draw(&Rectangle::new(sw, BLACK.stroke_width(1)))
                        .map_err(err)?;
                }
            }
            let tx = sx1 + (self.size * INSET) as i32;
            draw_rich(area, text, (tx, top as i32), self.size, false)?;
        }
        Ok(())
    }

    /// A series' line (dashed for a reference) and marker from `sx0` to `sx1` at `mid`.
    fn draw_sample<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        s: &Series,
        k: usize,
        (sx0, sx1, mid): (i32, i32, i32),
    ) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        let err = |e| PlotError::Draw(format!("{e:?}"));
        let color = color_of(s, k);
        let stroke = color.stroke_width((self.size / 10.0).max(1.0) as u32);
        let sample: Vec<(i32, i32)> = vec![(sx0, mid), (sx1, mid)];
        match s.style {
            Style::Reference | Style::Dashed | Style::Dotted => {
                let dash = match s.style {
                    Style::Dotted => (self.size * 0.15) as i32,
                    _ => (self.size * 0.5) as i32,
                };
                for a in (sx0..sx1).step_by((2 * dash).max(1) as usize) {
                    area.draw(&PathElement::new(
                        vec![(a, mid), ((a + dash).min(sx1), mid)],
                        stroke,
                    ))
                    .map_err(err)?;
                }
            }
            Style::Markers | Style::Ring => {}
            _ => area.draw(&PathElement::new(sample, stroke)).map_err(err)?,
        }
        if s.style == Style::Ring {
            let r = (self.size / 2.5) as i32;
            area.draw(&Circle::new(((sx0 + sx1) / 2, mid), r, stroke))
                .map_err(err)?;
        }
        if matches!(s.style, Style::LineMarkers | Style::Markers) {
            let r = (self.size / 5.0) as i32;
            area.draw(&Circle::new(((sx0 + sx1) / 2, mid), r, color.filled()))
                .map_err(err)?;
        }
        Ok(())
    }
}
