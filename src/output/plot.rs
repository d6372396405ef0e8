//! Line plots for papers, written as SVG and PNG from one drawing: a single-column figure
//! (3.5 in) at 300 dpi, markers at computed points, error bars, a legend placed where it
//! covers no data, axis labels in rich text (`E_{tube} − E_{1p}`: sub- and superscripts),
//! true minus signs on the ticks, and no title (captions belong in the text). Text uses the
//! bundled DejaVu Sans (no system fonts needed).

use super::rich::{Rich, draw_rich, rich_width};
use super::{PlotError, with_suffix};
use plotters::coord::Shift;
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

/// Pixels per inch of the PNG (and of the SVG's pixel grid).
pub const DPI: f64 = 300.0;
/// A single journal column, in inches.
pub const COLUMN_WIDTH_IN: f64 = 3.5;
/// Height over width of an ordinary panel.
pub const ASPECT: f64 = 0.75;
/// Font sizes in points: tick labels, axis labels, legend.
const TICK_PT: f64 = 7.5;
const LABEL_PT: f64 = 8.5;
const LEGEND_PT: f64 = 7.0;

/// Pixels of a length in points at [`DPI`].
fn px(pt: f64) -> f64 {
    pt * DPI / 72.0
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Style {
    /// A line through markers at the computed points.
    LineMarkers,
    /// A line only (a dense curve such as a profile).
    Line,
    /// Markers only.
    Markers,
    /// A dashed black reference line (a limit, a guide).
    Reference,
    /// A dashed line in the series' colour (a second branch of the same curve).
    Dashed,
    /// A dotted line in the series' colour (a closed form beside computed branches).
    Dotted,
    /// Open rings, larger than the markers: distinguished points (an optimum) drawn over
    /// a curve's markers without hiding them.
    Ring,
}

/// One series of points.
#[derive(Clone, Debug)]
pub struct Series {
    /// Its legend entry in rich text (empty: no entry).
    pub label: String,
    /// Its (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// Half-heights of vertical error bars at the points (empty: none).
    pub errors: Vec<f64>,
    /// How it is drawn.
    pub style: Style,
    /// Palette index (default: the series' position).
    pub color: Option<usize>,
}

impl Series {
    /// A series drawn in `style`.
    pub fn new(style: Style, label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            errors: Vec::new(),
            style,
            color: None,
        }
    }

    /// A solid line.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(Style::Line, label, points)
    }

    /// A curve of computed states: a line with markers.
    pub fn computed(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(Style::LineMarkers, label, points)
    }

    /// A reference line (dashed, grey).
    pub fn reference(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(Style::Reference, label, points)
    }

    /// With error bars, one per point.
    pub fn with_errors(mut self, errors: Vec<f64>) -> Self {
        self.errors = errors;
        self
    }

    /// In palette colour `color`.
    pub fn with_color(mut self, color: usize) -> Self {
        self.color = Some(color);
        self
    }
}

/// A shaded region of the plane: the polygons of a class of states, filled beneath the
/// series.
#[derive(Clone, Debug)]
pub struct Region {
    /// Its legend entry in rich text (empty: no entry).
    pub label: String,
    /// Its fill colour.
    pub fill: RGBColor,
    /// Its polygons, each a list of corners.
    pub polygons: Vec<Vec<(f64, f64)>>,
}

/// `c` mixed into white: `amount` 0 is white, 1 is `c` (light tints keep the lines and
/// markers drawn over a region legible).
pub fn tint(c: RGBColor, amount: f64) -> RGBColor {
    let mix = |v: u8| (255.0 - amount * (255.0 - v as f64)).round() as u8;
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

/// A particle's outline in a profile panel: centre (x, y) and half-axes along x and y.
pub type Outline = (f64, f64, f64, f64);

/// A plot: axes, series, and optional particles (outlines) for profile panels.
#[derive(Clone, Debug, Default)]
pub struct Plot {
    /// Axis labels in rich text.
    pub x_label: String,
    /// The y axis label (rich text).
    pub y_label: String,
    /// The series drawn.
    pub series: Vec<Series>,
    /// Circles (centre x, centre y, radius) drawn filled in grey: the particles.
    pub circles: Vec<Outline>,
    /// Same scale on both axes (profiles).
    pub equal_aspect: bool,
    /// The x range (None: fitted to the data).
    pub x_range: Option<(f64, f64)>,
    /// The y range (None: fitted to the data).
    pub y_range: Option<(f64, f64)>,
    /// Shaded regions beneath the series; a plot with regions has its legend beside the
    /// chart (inside it would hide them).
    pub regions: Vec<Region>,
}

/// Colour-blind-safe palette (Okabe–Ito).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

/// Radius of a ring (an open marker around a point), in points: twice a marker's.
pub(crate) const RING_PT: f64 = 3.2;

/// A legend beside the chart may take this much of a column's width; a wider one makes
/// the picture two columns wide (7 in) so the chart keeps room.
const MAX_BESIDE_FRACTION: f64 = 0.4;

/// The ranges a chart shows and those its data span, ((x0, x1), (y0, y1)) each.
#[derive(Clone, Copy, Debug)]
struct Axes {
    shown: ((f64, f64), (f64, f64)),
    data: ((f64, f64), (f64, f64)),
}

impl Axes {
    /// Record the ranges in the SVG's `<desc>` (read by the gallery test and by anyone who
    /// wants to redraw the plot at its scale): `axes x [a, b] data [c, d]; y […] data […]`.
    fn describe_in(&self, svg: &Path) -> Result<(), PlotError> {
        let io =
            |e: std::io::Error| PlotError::Draw(format!("cannot describe {}: {e}", svg.display()));
        let text = std::fs::read_to_string(svg).map_err(io)?;
        let r = |(a, b): (f64, f64)| format!("[{a}, {b}]");
        let ((sx, sy), (dx, dy)) = (self.shown, self.data);
        let desc = format!(
            "<desc>axes x {} data {}; y {} data {}</desc>",
            r(sx),
            r(dx),
            r(sy),
            r(dy)
        );
        let at = text
            .find("<svg")
            .and_then(|i| text[i..].find('>').map(|j| i + j + 1));
        let Some(at) = at else {
            return Ok(());
        };
        let out = format!("{}\n{desc}{}", &text[..at], &text[at..]);
        super::write_atomic(svg, out.as_bytes()).map_err(io)
    }
}

/// Fraction of the data range added on each side.
const PAD: f64 = 0.04;

/// The smallest and largest finite coordinates of points (None if there are none).
fn bounds<'a>(pts: impl Iterator<Item = &'a (f64, f64)>) -> Option<((f64, f64), (f64, f64))> {
    let mut b: Option<((f64, f64), (f64, f64))> = None;
    for &(x, y) in pts.filter(|p| p.0.is_finite() && p.1.is_finite()) {
        let ((x0, x1), (y0, y1)) = b.unwrap_or(((x, x), (y, y)));
        b = Some(((x0.min(x), x1.max(x)), (y0.min(y), y1.max(y))));
    }
    b
}

fn padded((a, b): (f64, f64)) -> (f64, f64) {
    let d = if b > a { PAD * (b - a) } else { 0.5 };
    (a - d, b + d)
}

/// The part of a polyline inside y ∈ [y0, y1], from its first point inside to its last,
/// with the crossings of the range's edges interpolated (the reference lines drawn are
/// monotone or constant, so that part is one piece).
fn clipped(pts: &[(f64, f64)], (y0, y1): (f64, f64)) -> Vec<(f64, f64)> {
    let inside = |y: f64| (y0..=y1).contains(&y);
    let cross = |a: (f64, f64), b: (f64, f64), edge: f64| {
        let t = (edge - a.1) / (b.1 - a.1);
        (a.0 + t * (b.0 - a.0), edge)
    };
    let mut out = Vec::new();
    for (k, &p) in pts.iter().enumerate() {
        if let Some(&prev) = k.checked_sub(1).and_then(|j| pts.get(j)) {
            let mut hits: Vec<(f64, f64)> = [y0, y1]
                .into_iter()
                .filter(|&edge| (prev.1 - edge) * (p.1 - edge) < 0.0)
                .map(|edge| cross(prev, p, edge))
                .collect();
            hits.sort_by(|a, b| (a.0 - prev.0).abs().total_cmp(&(b.0 - prev.0).abs()));
            out.extend(hits);
        }
        if inside(p.1) {
            out.push(p);
        }
    }
    out
}

/// A number on a tick: shortest form, with a true minus sign.
fn tick(v: f64) -> String {
    let v = if v.abs() < 1e-12 { 0.0 } else { v };
    let s = format!("{}", (v * 1e9).round() / 1e9);
    s.replace('-', "−")
}

impl Plot {
    /// The data's ranges, padded, including error bars and particles. Reference lines do
    /// not stretch the axes (a zero line far below the data would squash them): they are
    /// drawn where they fall inside, and [`Self::noted`] says where one does not.
    fn data_ranges(&self) -> ((f64, f64), (f64, f64)) {
        let ((x0, x1), (y0, y1)) = self.data_bounds();
        (
            self.x_range.unwrap_or(padded((x0, x1))),
            self.y_range.unwrap_or(padded((y0, y1))),
        )
    }

    /// The smallest and largest coordinates of what the plot shows as data (its series but
    /// reference lines, with error bars; particles; regions), unpadded.
    fn data_bounds(&self) -> ((f64, f64), (f64, f64)) {
        let data = self.series.iter().any(|s| s.style != Style::Reference);
        let mut pts: Vec<(f64, f64)> = Vec::new();
        for s in self
            .series
            .iter()
            .filter(|s| !data || s.style != Style::Reference)
        {
            for (k, &(x, y)) in s.points.iter().enumerate() {
                let e = s.errors.get(k).copied().unwrap_or(0.0);
                pts.extend([(x, y - e), (x, y + e)]);
            }
        }
        for &(cx, cy, rx, ry) in &self.circles {
            pts.extend([(cx - rx, cy - ry), (cx + rx, cy + ry)]);
        }
        for poly in self.regions.iter().flat_map(|r| &r.polygons) {
            pts.extend(poly);
        }
        bounds(pts.iter()).unwrap_or(((0.0, 1.0), (0.0, 1.0)))
    }

    /// Pixel size: a column wide and 3:4 high, or of the data's aspect for equal-aspect
    /// plots, widened by a legend beside the chart.
    pub fn size(&self) -> (u32, u32) {
        self.size_with(self.beside().map_or(0.0, |b| b.width))
    }

    /// [`Self::size`] with `beside` pixels for a legend right of the chart: a journal's
    /// column wide, or two columns where the legend would take more than
    /// [`MAX_BESIDE_FRACTION`] of one; the chart takes what the legend leaves.
    fn size_with(&self, beside: f64) -> (u32, u32) {
        let column = COLUMN_WIDTH_IN * DPI;
        let w = match beside > MAX_BESIDE_FRACTION * column {
            true => 2.0 * column,
            false => column,
        };
        if !self.equal_aspect {
            return (w as u32, (column * ASPECT) as u32);
        }
        let ((x0, x1), (y0, y1)) = self.data_ranges();
        let ratio = ((y1 - y0) / (x1 - x0)).clamp(0.3, 3.0);
        let (left, bottom) = axis_space((y0, y1));
        let h = (w - beside - left - px(6.0)) * ratio + bottom + px(6.0);
        (w as u32, h.round() as u32)
    }

    /// The headroom (fraction of the y range added on top) a legend inside the chart
    /// needs so as to cover no data: 0 where a corner is free or there is no legend.
    /// Measured on a scratch bitmap of the plot's size without a legend beside it.
    fn inside_headroom(&self) -> f64 {
        let Some(legend) = super::legend::Legend::of(&self.series, &[], px(LEGEND_PT)) else {
            return 0.0;
        };
        register();
        let (w, h) = self.size_with(0.0);
        let mut buf = vec![0u8; 3 * w as usize * h as usize];
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let ranges = self.data_ranges();
        let Ok(chart) = chart_on(&root, 0.0, ranges, axis_space(ranges.1)) else {
            return 0.0;
        };
        legend.headroom(&chart, &self.series).unwrap_or(0.0)
    }

    /// The legend drawn beside the chart, if any: where the plot has regions, or where a
    /// legend inside it would need more than [`MAX_LEGEND_HEADROOM`] of headroom. Decided
    /// once per picture: the headroom is measured on a scratch chart of its size.
    fn beside(&self) -> Option<Beside> {
        let legend = super::legend::Legend::of(&self.series, &self.regions, px(LEGEND_PT))?;
        if self.regions.is_empty() && self.inside_headroom() <= MAX_LEGEND_HEADROOM {
            return None;
        }
        register();
        let mut buf = vec![0u8; 3 * 16 * 16];
        let area = BitMapBackend::with_buffer(&mut buf, (16, 16)).into_drawing_area();
        let width = legend.box_size(&area).0 + px(6.0);
        Some(Beside { legend, width })
    }

    /// The plot with its reference lines cut to the y range shown: a line that lies
    /// wholly outside keeps only its legend entry, labelled so (`y = 0, below the range
    /// shown`), and a line that leaves the range is drawn up to its edge.
    fn noted(&self) -> Plot {
        let (_, y) = self.data_ranges();
        let mut out = self.clone();
        for s in out
            .series
            .iter_mut()
            .filter(|s| s.style == Style::Reference)
        {
            let ys = || s.points.iter().map(|p| p.1);
            let side = if ys().all(|v| v < y.0) {
                "below"
            } else if ys().all(|v| v > y.1) {
                "above"
            } else {
                s.points = clipped(&s.points, y);
                continue;
            };
            let what = match (s.label.is_empty(), s.points.first()) {
                (true, Some(&(_, v))) => format!("y = {}", tick(v)),
                _ => s.label.clone(),
            };
            s.label = format!("{what}, {side} the range shown");
            s.points.clear();
        }
        out
    }

    /// Write `<base>.svg` and `<base>.png`.
    pub fn write(&self, base: &Path) -> Result<(), PlotError> {
        let noted = self.noted();
        let this = &noted;
        register();
        PlotError::create_parent(base)?;
        let beside = this.beside();
        let size = this.size_with(beside.as_ref().map_or(0.0, |b| b.width));
        let (svg, png) = (with_suffix(base, "svg"), with_suffix(base, "png"));
        let axes = this.draw(
            SVGBackend::new(&svg, size).into_drawing_area(),
            beside.as_ref(),
        )?;
        axes.describe_in(&svg)?;
        super::png::write_png(&png, size, |area| {
            this.draw(area, beside.as_ref()).map(drop)
        })
    }
}

/// Width of a tick label's character relative to the font size (DejaVu Sans digits are
/// 0.64 em wide; the minus sign 0.84 em, counted as one character plus slack).
const TICK_CHAR_EM: f64 = 0.66;
/// Tick labels on the y axis are at least this many characters wide (keeps the plots of a
/// figure aligned when their ticks are short).
const MIN_TICK_CHARS: usize = 4;

/// Space for the tick labels and axis label: left of and below the plotting area, wide
/// enough for the longest label of the y ticks plotters places in `y`.
fn axis_space(y: (f64, f64)) -> (f64, f64) {
    let range: plotters::coord::types::RangedCoordf64 = (y.0..y.1).into();
    let chars = range
        .key_points(Y_TICKS)
        .iter()
        .map(|v| tick(*v).chars().count())
        .max();
    let chars = chars.unwrap_or(0).max(MIN_TICK_CHARS) as f64;
    let left = px(TICK_PT) * (TICK_CHAR_EM * chars + 0.6) + px(LABEL_PT) * 1.6;
    (left, px(TICK_PT) * 1.6 + px(LABEL_PT) * 1.8)
}

/// How many ticks plotters is asked for on each axis.
const X_TICKS: usize = 6;
const Y_TICKS: usize = 6;

fn draw_err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError::Draw(format!("{e:?}"))
}

/// A legend beside the chart and the pixels it adds right of it.
struct Beside {
    legend: super::legend::Legend,
    width: f64,
}

/// The least share of each axis the data fill (unless a config sets the range): the axes
/// are fitted to the data, and padding and a legend's headroom may not halve them.
pub const MIN_DATA_FILL: f64 = 0.5;

/// A legend inside the chart may add at most this fraction of the y range on top (0.85:
/// the padded data then still fill [`MIN_DATA_FILL`] of the axis); one that needs more
/// goes beside the chart. Of the committed plots those that read well needed at most 0.71;
/// those that needed 1.24 and 1.65 ran their axes far past the data.
const MAX_LEGEND_HEADROOM: f64 = 1.0 / (MIN_DATA_FILL * (1.0 + 2.0 * PAD)) - 1.0;

/// The chart on `root` over `ranges` ((x0, x1), (y0, y1)), with `beside` pixels right of
/// it for a legend and (left, bottom) pixels for the axes' ticks and labels.
fn chart_on<'a, DB: DrawingBackend + 'a>(
    root: &DrawingArea<DB, Shift>,
    beside: f64,
    ((x0, x1), (y0, y1)): ((f64, f64), (f64, f64)),
    (left, bottom): (f64, f64),
) -> Result<Chart<'a, DB>, PlotError>
where
    DB::ErrorType: 'static,
{
    ChartBuilder::on(root)
        .margin_top(px(6.0) as u32)
        .margin_right((px(6.0) + beside) as u32)
        .x_label_area_size(bottom as u32)
        .y_label_area_size(left as u32)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(draw_err)
}

impl Plot {
    /// Draw the picture on `root`, its legend `outside` the chart if given (else inside).
    fn draw<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, Shift>,
        outside: Option<&Beside>,
    ) -> Result<Axes, PlotError>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(draw_err)?;
        let beside = outside.map_or(0.0, |b| b.width);
        let legend = match outside {
            Some(_) => None,
            None => super::legend::Legend::of(&self.series, &[], px(LEGEND_PT)),
        };
        let (x, (y0, y1)) = self.data_ranges();
        let (left, bottom) = axis_space((y0, y1));
        let mut chart = chart_on(&root, beside, (x, (y0, y1)), (left, bottom))?;
        let mut y = (y0, y1);
        // Room for the legend where it would cover data: more headroom, drawn again.
        if let Some(l) = &legend
            && let Some(grow) = l.headroom(&chart, &self.series)
        {
            y = (y0, y1 + grow * (y1 - y0));
            chart = chart_on(&root, beside, (x, y), (left, bottom))?;
        }
        let font = ("sans-serif", px(TICK_PT)).into_font();
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(X_TICKS)
            .y_labels(Y_TICKS)
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .label_style(font)
            .axis_style(BLACK.stroke_width(2))
            .draw()
            .map_err(draw_err)?;
        self.draw_regions(&mut chart)?;
        self.draw_circles(&mut chart)?;
        for (k, s) in self.series.iter().enumerate() {
            draw_series(&mut chart, s, k)?;
        }
        if let Some(l) = legend {
            l.draw(&chart, &self.series)?;
        }
        if let Some(b) = outside {
            let x = root.dim_in_pixel().0 as f64 - beside;
            b.legend.draw_at(&root, (x, px(6.0)), &self.series)?;
        }
        self.draw_axis_labels(&root, (left, bottom), beside)?;
        root.present().map_err(draw_err)?;
        Ok(Axes {
            shown: (x, y),
            data: self.data_bounds(),
        })
    }

    fn draw_regions<DB: DrawingBackend>(&self, chart: &mut Chart<DB>) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        for r in &self.regions {
            let fill = r.fill.filled();
            let polys = r.polygons.iter().map(|p| Polygon::new(p.clone(), fill));
            chart.draw_series(polys).map_err(draw_err)?;
            // Outlined in their own colour: no hairline seams between neighbours.
            let seam = r.fill.stroke_width(1);
            let outlines = r.polygons.iter().map(|p| {
                let closed: Vec<(f64, f64)> = p.iter().chain(p.first()).copied().collect();
                PathElement::new(closed, seam)
            });
            chart.draw_series(outlines).map_err(draw_err)?;
        }
        Ok(())
    }

    fn draw_circles<DB: DrawingBackend>(
        &self,
        chart: &mut ChartContext<
            DB,
            Cartesian2d<
                plotters::coord::types::RangedCoordf64,
                plotters::coord::types::RangedCoordf64,
            >,
        >,
    ) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        const SEGMENTS: usize = 200;
        for &(cx, cy, rx, ry) in &self.circles {
            let pts: Vec<(f64, f64)> = (0..=SEGMENTS)
                .map(|i| {
                    let t = std::f64::consts::TAU * i as f64 / SEGMENTS as f64;
                    (cx + rx * t.cos(), cy + ry * t.sin())
                })
                .collect();
            let fill = RGBColor(205, 205, 205).filled();
            chart
                .draw_series(std::iter::once(Polygon::new(pts, fill)))
                .map_err(draw_err)?;
        }
        Ok(())
    }

    /// The axis labels in rich text: centred below the x axis, rotated left of the y axis.
    fn draw_axis_labels<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        (left, bottom): (f64, f64),
        beside: f64,
    ) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        let (w, h) = root.dim_in_pixel();
        let w = w as f64 - beside;
        let size = px(LABEL_PT);
        let x = Rich::parse(&self.x_label);
        let xw = rich_width(root, &x, size);
        let plot_mid = left + (w - left - px(6.0)) / 2.0;
        let pos = (
            (plot_mid - xw / 2.0) as i32,
            (h as f64 - size * 1.25) as i32,
        );
        draw_rich(root, &x, pos, size, false)?;
        let y = Rich::parse(&self.y_label);
        let yw = rich_width(root, &y, size);
        let plot_mid = px(6.0) + (h as f64 - bottom - px(6.0)) / 2.0;
        let pos = ((size * 0.2) as i32, (plot_mid + yw / 2.0) as i32);
        draw_rich(root, &y, pos, size, true)
    }
}

pub(crate) type Chart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The colour of series k.
pub(crate) fn color_of(s: &Series, k: usize) -> RGBColor {
    match s.style {
        Style::Reference => BLACK,
        _ => PALETTE[s.color.unwrap_or(k) % PALETTE.len()],
    }
}

fn draw_series<DB: DrawingBackend>(
    chart: &mut Chart<DB>,
    s: &Series,
    k: usize,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let color = color_of(s, k);
    let line = color.stroke_width(px(1.0) as u32);
    let pts: Vec<(f64, f64)> = s
        .points
        .iter()
        .copied()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    match s.style {
        Style::Reference | Style::Dashed => {
            let dash = DashedLineSeries::new(pts.clone(), px(3.0) as u32, px(2.0) as u32, line);
            chart.draw_series(dash).map_err(draw_err)?;
        }
        Style::Dotted => {
            let dots = DashedLineSeries::new(pts.clone(), px(0.8) as u32, px(1.6) as u32, line);
            chart.draw_series(dots).map_err(draw_err)?;
        }
        Style::Line | Style::LineMarkers => {
            chart
                .draw_series(LineSeries::new(pts.clone(), line))
                .map_err(draw_err)?;
        }
        Style::Markers | Style::Ring => {}
    }
    if matches!(s.style, Style::LineMarkers | Style::Markers) {
        let r = px(1.6) as i32;
        let marks = pts.iter().map(|&p| Circle::new(p, r, color.filled()));
        chart.draw_series(marks).map_err(draw_err)?;
    }
    if s.style == Style::Ring {
        let ring = color.stroke_width(px(1.0) as u32);
        let marks = pts
            .iter()
            .map(|&p| Circle::new(p, px(RING_PT) as i32, ring));
        chart.draw_series(marks).map_err(draw_err)?;
    }
    draw_errors(chart, s, color)
}

/// Vertical error bars with caps.
fn draw_errors<DB: DrawingBackend>(
    chart: &mut Chart<DB>,
    s: &Series,
    color: RGBColor,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let style = color.stroke_width(px(0.6) as u32);
    let cap = px(1.8) as i32;
    for (&(x, y), &e) in s.points.iter().zip(&s.errors) {
        if !(e.is_finite() && e > 0.0 && x.is_finite() && y.is_finite()) {
            continue;
        }
        let bar = PathElement::new(vec![(x, y - e), (x, y + e)], style);
        chart.draw_series(std::iter::once(bar)).map_err(draw_err)?;
        for end in [y - e, y + e] {
            let c = EmptyElement::at((x, end)) + PathElement::new(vec![(-cap, 0), (cap, 0)], style);
            chart.draw_series(std::iter::once(c)).map_err(draw_err)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{COLUMN_WIDTH_IN, DPI, MAX_LEGEND_HEADROOM, Plot, Series};

    /// Lines filling the plot from corner to corner (every corner of the chart is covered).
    fn crossing_lines(n: usize) -> Vec<Series> {
        (0..n)
            .map(|k| {
                let pts = (0..=20)
                    .map(|i| (i as f64, (i as f64 - 10.0).abs() + k as f64 * 0.1))
                    .collect();
                Series::computed(format!("series {k}"), pts)
            })
            .collect()
    }

    /// Eight entries over data in every corner need more headroom than an axis may gain,
    /// so the legend goes beside the chart, the picture still a journal's width (one column,
    /// or two where the legend would crowd one); one entry over a line that leaves a corner
    /// free stays inside, the picture a column wide.
    #[test]
    fn a_legend_needing_much_headroom_goes_beside_the_chart() {
        let column = (COLUMN_WIDTH_IN * DPI) as u32;
        let crowded = Plot {
            series: crossing_lines(8),
            ..Plot::default()
        };
        let need = crowded.inside_headroom();
        assert!(need > MAX_LEGEND_HEADROOM, "headroom inside {need}");
        assert!(
            crowded.beside().is_some(),
            "the legend goes beside the chart"
        );
        let width = crowded.size().0;
        assert!(width == column || width == 2 * column, "width {width}");
        let sparse = Plot {
            series: vec![Series::computed("one", vec![(0.0, 0.0), (1.0, 0.2)])],
            ..Plot::default()
        };
        assert_eq!(
            sparse.inside_headroom(),
            0.0,
            "a free corner needs no headroom"
        );
        assert_eq!(sparse.size().0, column, "legend inside: a column wide");
    }

    /// A zero line far above the data neither stretches the y axis nor is drawn: it keeps
    /// its legend entry, which says where it is; a line leaving the range is cut at its
    /// edge.
    #[test]
    fn reference_lines_do_not_stretch_the_axis() {
        let data = Series::computed("ΔE", vec![(0.0, -2.8), (0.2, -3.4), (0.6, -2.2)]);
        let plot = Plot {
            series: vec![data, Series::reference("", vec![(0.0, 0.0), (0.6, 0.0)])],
            ..Plot::default()
        };
        let (_, (y0, y1)) = plot.data_ranges();
        let span = 1.2 * (1.0 + 2.0 * super::PAD);
        assert!((y1 - y0 - span).abs() < 1e-12, "y range [{y0}, {y1}]");
        let noted = plot.noted();
        assert_eq!(noted.series[1].label, "y = 0, above the range shown");
        assert!(noted.series[1].points.is_empty());
        let cut = super::clipped(&[(0.0, 0.0), (2.0, 0.0), (4.0, -8.0)], (-4.0, 1.0));
        assert_eq!(cut, vec![(0.0, 0.0), (2.0, 0.0), (3.0, -4.0)]);
    }
}
