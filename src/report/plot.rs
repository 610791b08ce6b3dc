//! Line plots written twice: PNG for viewing, SVG for print.
//!
//! A [`Figure`] is a grid of [`Panel`]s; a panel holds [`Line`]s on shared
//! axes with labels and units. Text is set in the bundled DejaVu Sans, so the
//! figures look the same on every machine and need no system fonts.
//! Long series are thinned to a min/max pair per pixel column before they
//! are drawn, which keeps every peak and keeps the SVG files small.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The font every figure uses (see `assets/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
/// The family name the font is registered under; plotters' default family.
const FAMILY: &str = "sans-serif";

/// Why a figure could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("cannot create {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("the bundled font could not be loaded")]
    Font,
    #[error("cannot draw {path}: {message}")]
    Draw { path: PathBuf, message: String },
}

/// Register the bundled font with plotters, once per process (for the
/// other figure writers of `report`).
pub(crate) fn ensure_font_public() -> Result<(), PlotError> {
    ensure_font()
}

/// Register the bundled font with plotters, once per process.
fn ensure_font() -> Result<(), PlotError> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE
        .get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok());
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

/// An RGB colour.
pub type Colour = (u8, u8, u8);

/// A few colours that stay apart in print and for common colour blindness.
pub mod colours {
    use super::Colour;
    pub const BLUE: Colour = (0, 92, 171);
    pub const RED: Colour = (200, 40, 30);
    pub const GREEN: Colour = (0, 130, 80);
    pub const GREY: Colour = (110, 110, 110);
    pub const ORANGE: Colour = (230, 130, 0);
    pub const BLACK: Colour = (0, 0, 0);
}

/// How a line is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stroke {
    Solid,
    Dashed,
    /// A filled circle at each point, no line.
    Markers,
}

/// One data series of a panel.
#[derive(Debug, Clone)]
pub struct Line {
    /// Legend text; `None` leaves the line out of the legend.
    pub label: Option<String>,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub colour: Colour,
    pub stroke: Stroke,
    /// Line width or marker radius, px.
    pub width: u32,
}

impl Line {
    /// A solid line, 2 px wide.
    pub fn new(label: Option<&str>, x: Vec<f64>, y: Vec<f64>, colour: Colour) -> Line {
        Line {
            label: label.map(str::to_string),
            x,
            y,
            colour,
            stroke: Stroke::Solid,
            width: 2,
        }
    }

    /// The same line drawn with another stroke and width.
    pub fn styled(mut self, stroke: Stroke, width: u32) -> Line {
        self.stroke = stroke;
        self.width = width;
        self
    }
}

/// The y axis of a panel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum YScale {
    Linear,
    /// Decades; values below `floor` are drawn at `floor`.
    Log10 {
        floor: f64,
    },
}

/// Where a panel's legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Corner {
    UpperRight,
    LowerRight,
    UpperLeft,
    LowerLeft,
}

/// One set of axes.
#[derive(Debug, Clone)]
pub struct Panel {
    pub title: String,
    /// With its unit, e.g. "time t (s)".
    pub x_label: String,
    /// With its unit.
    pub y_label: String,
    pub lines: Vec<Line>,
    pub y_scale: YScale,
    /// Fixed x range; `None` spans the data.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range (in data units, also for a log axis); `None` spans the data.
    pub y_range: Option<(f64, f64)>,
    pub legend: Corner,
    /// Names written on the y axis at y = 0, 1, 2, ... instead of numbers
    /// (a bar chart's categories); empty for a numeric axis.
    pub y_categories: Vec<String>,
}

impl Panel {
    /// A linear panel with the legend in the upper right.
    pub fn new(title: &str, x_label: &str, y_label: &str, lines: Vec<Line>) -> Panel {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            lines,
            y_scale: YScale::Linear,
            x_range: None,
            y_range: None,
            legend: Corner::UpperRight,
            y_categories: Vec::new(),
        }
    }
}

/// Panels in a grid, filled row by row.
#[derive(Debug, Clone)]
pub struct Figure {
    /// Drawn across the top; `None` for no title.
    pub title: Option<String>,
    pub panels: Vec<Panel>,
    pub columns: usize,
    /// Size of one panel, px.
    pub panel_size: (u32, u32),
}

impl Figure {
    /// Panels stacked in one column.
    pub fn column(title: &str, panels: Vec<Panel>) -> Figure {
        Figure {
            title: Some(title.into()),
            panels,
            columns: 1,
            panel_size: (960, 340),
        }
    }

    /// Size of the whole figure, px.
    pub fn size(&self) -> (u32, u32) {
        let cols = self.columns.max(1) as u32;
        let rows = self.panels.len().div_ceil(self.columns.max(1)).max(1) as u32;
        let title = if self.title.is_some() {
            TITLE_HEIGHT
        } else {
            0
        };
        (cols * self.panel_size.0, rows * self.panel_size.1 + title)
    }
}

const TITLE_HEIGHT: u32 = 44;

/// Write `<dir>/<stem>.png` and `<dir>/<stem>.svg`; returns both paths.
pub fn write_figure(dir: &Path, stem: &str, fig: &Figure) -> Result<[PathBuf; 2], PlotError> {
    ensure_font()?;
    std::fs::create_dir_all(dir).map_err(|source| PlotError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    let size = fig.size();
    // each drawn under a temporary name, then renamed into place: a kill
    // leaves the old figure or the new one, never half of one
    let (png_tmp, svg_tmp) = (temp_name(&png), temp_name(&svg));
    {
        let root = BitMapBackend::new(&png_tmp, size).into_drawing_area();
        draw(&root, fig).map_err(|e| draw_error(&png, e))?;
        root.present().map_err(|e| draw_error(&png, e))?;
    }
    {
        let root = SVGBackend::new(&svg_tmp, size).into_drawing_area();
        draw(&root, fig).map_err(|e| draw_error(&svg, e))?;
        root.present().map_err(|e| draw_error(&svg, e))?;
    }
    rename(&png_tmp, &png)?;
    rename(&svg_tmp, &svg)?;
    Ok([png, svg])
}

/// A temporary name beside `path` with the same extension (plotters picks
/// the image format by it), unique to this process and call.
fn temp_name(path: &Path) -> PathBuf {
    static N: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}-{n}.tmp.{ext}", std::process::id()))
}

fn rename(from: &Path, to: &Path) -> Result<(), PlotError> {
    std::fs::rename(from, to).map_err(|source| PlotError::Io {
        path: to.to_path_buf(),
        source,
    })
}

fn draw_error<E: std::error::Error + Send + Sync>(
    path: &Path,
    e: DrawingAreaErrorKind<E>,
) -> PlotError {
    PlotError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Thin a series to at most two points (its least and its largest, in
/// order) per bucket of consecutive samples; short series pass unchanged.
pub fn decimate(x: &[f64], y: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let n = x.len().min(y.len());
    if buckets == 0 || n <= 2 * buckets {
        return x.iter().zip(y).map(|(&a, &b)| (a, b)).collect();
    }
    let mut out = Vec::with_capacity(2 * buckets + 2);
    for b in 0..buckets {
        let lo = b * n / buckets;
        let hi = ((b + 1) * n / buckets).max(lo + 1);
        let (mut imin, mut imax) = (lo, lo);
        for k in lo..hi {
            if y[k] < y[imin] {
                imin = k;
            }
            if y[k] > y[imax] {
                imax = k;
            }
        }
        let (first, second) = if imin <= imax {
            (imin, imax)
        } else {
            (imax, imin)
        };
        out.push((x[first], y[first]));
        if second != first {
            out.push((x[second], y[second]));
        }
    }
    if let (Some(&last), Some(&(lx, _))) = (x.get(n - 1), out.last()) {
        if lx != last {
            out.push((last, y[n - 1]));
        }
    }
    out
}

/// The value as drawn on a y axis.
fn to_axis(scale: YScale, v: f64) -> f64 {
    match scale {
        YScale::Linear => v,
        YScale::Log10 { floor } => v.max(floor).log10(),
    }
}

/// Whether a value can be drawn on an axis (finite, and above a log floor).
fn drawable(scale: YScale, v: f64) -> bool {
    match scale {
        YScale::Linear => v.is_finite(),
        YScale::Log10 { floor } => v.is_finite() && v >= floor,
    }
}

/// The thinned line in axis units, broken where it cannot be drawn (a
/// non-finite value, or below a log axis's floor).
fn segments(x: &[f64], y: &[f64], scale: YScale, buckets: usize) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open = false;
    for (px, py) in decimate(x, y, buckets) {
        if drawable(scale, py) && px.is_finite() {
            if !open {
                out.push(Vec::new());
                open = true;
            }
            if let Some(seg) = out.last_mut() {
                seg.push((px, to_axis(scale, py)));
            }
        } else {
            open = false;
        }
    }
    out
}

/// The span of finite values, padded; never empty.
fn span(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let width = hi - lo;
    if width <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        let d = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return (lo - d, hi + d);
    }
    (lo - pad * width, hi + pad * width)
}

fn rgb(c: Colour) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Figure,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let body = match &fig.title {
        Some(t) => {
            let (top, body) = root.split_vertically(TITLE_HEIGHT);
            top.draw_text(
                t,
                &(FAMILY, 22).into_font().color(&BLACK),
                (16, (TITLE_HEIGHT as i32 - 22) / 2),
            )?;
            body
        }
        None => root.clone(),
    };
    let cols = fig.columns.max(1);
    let rows = fig.panels.len().div_ceil(cols).max(1);
    let areas = body.split_evenly((rows, cols));
    for (panel, area) in fig.panels.iter().zip(areas.iter()) {
        draw_panel(area, panel, fig.panel_size.0)?;
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
    width_px: u32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let scale = p.y_scale;
    let (x0, x1) = p
        .x_range
        .unwrap_or_else(|| span(p.lines.iter().flat_map(|l| l.x.iter().copied()), 0.0));
    let cats = &p.y_categories;
    let (y0, y1) = match (p.y_range, scale) {
        (Some((a, b)), _) => (to_axis(scale, a), to_axis(scale, b)),
        (None, _) if !cats.is_empty() => (-0.6, cats.len() as f64 - 0.4),
        (None, YScale::Linear) => span(p.lines.iter().flat_map(|l| l.y.iter().copied()), 0.05),
        (None, YScale::Log10 { .. }) => {
            let (a, b) = span(
                p.lines
                    .iter()
                    .flat_map(|l| l.y.iter().map(move |&v| to_axis(scale, v))),
                0.0,
            );
            (a.floor(), b.ceil().max(a.floor() + 1.0))
        }
    };
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, (FAMILY, 17))
        .margin(8)
        .margin_right(24)
        .x_label_area_size(48)
        .y_label_area_size(if cats.is_empty() {
            78
        } else {
            // about 8 px a character at 14 px, and a margin
            24 + 8 * cats.iter().map(|c| c.chars().count()).max().unwrap_or(0) as u32
        })
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let decades = (y1 - y0).round().max(1.0) as usize;
    let log_label = |v: &f64| decade(v.round() as i64);
    let x_span = x1 - x0;
    let y_span = y1 - y0;
    let x_tick = |v: &f64| format_tick(*v, x_span);
    let y_tick = |v: &f64| format_tick(*v, y_span);
    let category = |v: &f64| {
        let k = v.round();
        if (v - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < cats.len() {
            cats[k as usize].clone()
        } else {
            String::new()
        }
    };
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 15))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .x_labels(10)
        .x_label_formatter(&x_tick);
    match scale {
        _ if !cats.is_empty() => mesh.y_labels(cats.len()).y_label_formatter(&category),
        YScale::Linear => mesh.y_labels(7).y_label_formatter(&y_tick),
        YScale::Log10 { .. } => mesh
            .y_labels(decades + 1)
            .y_label_formatter(&log_label)
            .light_line_style(TRANSPARENT),
    };
    mesh.draw()?;
    let buckets = width_px as usize;
    let mut labelled = false;
    for line in &p.lines {
        let colour = rgb(line.colour);
        let style = ShapeStyle {
            color: colour.to_rgba(),
            filled: line.stroke == Stroke::Markers,
            stroke_width: line.width,
        };
        let anno = match line.stroke {
            Stroke::Markers => {
                let r = line.width.max(1);
                let points: Vec<(f64, f64)> = line
                    .x
                    .iter()
                    .zip(&line.y)
                    .filter(|(_, &y)| drawable(scale, y))
                    .map(|(&x, &y)| (x, to_axis(scale, y)))
                    .collect();
                chart.draw_series(points.into_iter().map(|pt| Circle::new(pt, r, style)))?
            }
            Stroke::Solid => chart.draw_series(
                segments(&line.x, &line.y, scale, buckets)
                    .into_iter()
                    .map(|seg| PathElement::new(seg, style)),
            )?,
            Stroke::Dashed => chart.draw_series(
                segments(&line.x, &line.y, scale, buckets)
                    .into_iter()
                    .map(|seg| DashedPathElement::new(seg, 8, 6, style)),
            )?,
        };
        if let Some(label) = &line.label {
            labelled = true;
            let stroke = line.stroke;
            let width = line.width;
            anno.label(label.as_str()).legend(
                move |(x, y)| -> DynElement<'static, DB, (i32, i32)> {
                    match stroke {
                        Stroke::Markers => Circle::new((x + 10, y), width.max(1), style).into_dyn(),
                        Stroke::Dashed => PathElement::new(
                            vec![(x, y), (x + 8, y), (x + 12, y), (x + 20, y)],
                            ShapeStyle {
                                stroke_width: width,
                                ..style
                            },
                        )
                        .into_dyn(),
                        Stroke::Solid => {
                            PathElement::new(vec![(x, y), (x + 20, y)], style).into_dyn()
                        }
                    }
                },
            );
        }
    }
    if labelled {
        let pos = match p.legend {
            Corner::UpperRight => SeriesLabelPosition::UpperRight,
            Corner::LowerRight => SeriesLabelPosition::LowerRight,
            Corner::UpperLeft => SeriesLabelPosition::UpperLeft,
            Corner::LowerLeft => SeriesLabelPosition::LowerLeft,
        };
        chart
            .configure_series_labels()
            .position(pos)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font((FAMILY, 14))
            .draw()?;
    }
    Ok(())
}

/// A tick label on an axis spanning `span`: short, without trailing zeros,
/// with a true minus sign; a value within 1e-9 of the span of zero is 0.
pub fn format_tick(v: f64, span: f64) -> String {
    if v.abs() <= 1e-9 * span.abs() || !v.is_finite() {
        return "0".into();
    }
    let a = v.abs();
    let s = if !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else {
        let decimals = (3.0 - a.log10().floor()).clamp(0.0, 6.0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    if s == "-0" {
        "0".into()
    } else {
        s.replace('-', "\u{2212}")
    }
}

/// `10` with a superscript exponent, e.g. "10⁻³".
pub fn decade(exponent: i64) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::from("10");
    if exponent < 0 {
        s.push('⁻');
    }
    for c in exponent.unsigned_abs().to_string().chars() {
        s.push(SUP[c.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

/// Markers drawn over the bars of a [`BarPanel`], one per category (a
/// prediction to compare the bars with, say).
#[derive(Debug, Clone)]
pub struct BarMarkers {
    /// Legend text; `None` for no legend entry.
    pub label: Option<String>,
    pub values: Vec<Option<f64>>,
    pub colour: Colour,
}

/// One panel of a [`BarChart`]: a horizontal bar per category.
#[derive(Debug, Clone)]
pub struct BarPanel {
    pub title: String,
    /// With its unit.
    pub x_label: String,
    /// One value per category; `None` draws no bar and writes "n/a".
    pub values: Vec<Option<f64>>,
    /// One colour per category (cycled if shorter).
    pub colours: Vec<Colour>,
    /// Legend text of the bars; `None` for no legend entry.
    pub bar_label: Option<String>,
    pub markers: Option<BarMarkers>,
}

/// Horizontal bar panels side by side, sharing the categories (top to
/// bottom in the given order, named on the left of the first panel).
#[derive(Debug, Clone)]
pub struct BarChart {
    /// Drawn across the top; `None` for no title.
    pub title: Option<String>,
    pub categories: Vec<String>,
    pub panels: Vec<BarPanel>,
    /// Size of one panel, px (the first is widened by the category names).
    pub panel_size: (u32, u32),
}

impl BarChart {
    /// Width of the category names beside the first panel, px.
    fn name_width(&self) -> u32 {
        let longest = self
            .categories
            .iter()
            .map(|c| c.chars().count())
            .max()
            .unwrap_or(0);
        (longest as u32 * 8 + 16).clamp(40, 360)
    }

    /// Size of the whole chart, px.
    pub fn size(&self) -> (u32, u32) {
        let title = if self.title.is_some() {
            TITLE_HEIGHT
        } else {
            0
        };
        let n = self.panels.len().max(1) as u32;
        (
            n * self.panel_size.0 + self.name_width(),
            self.panel_size.1 + title,
        )
    }
}

/// Write `<dir>/<stem>.png` and `<dir>/<stem>.svg` of a bar chart; returns both paths.
pub fn write_bar_chart(
    dir: &Path,
    stem: &str,
    chart: &BarChart,
) -> Result<[PathBuf; 2], PlotError> {
    ensure_font()?;
    std::fs::create_dir_all(dir).map_err(|source| PlotError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    let size = chart.size();
    // each drawn under a temporary name, then renamed into place: a kill
    // leaves the old figure or the new one, never half of one
    let (png_tmp, svg_tmp) = (temp_name(&png), temp_name(&svg));
    {
        let root = BitMapBackend::new(&png_tmp, size).into_drawing_area();
        draw_bars(&root, chart).map_err(|e| draw_error(&png, e))?;
        root.present().map_err(|e| draw_error(&png, e))?;
    }
    {
        let root = SVGBackend::new(&svg_tmp, size).into_drawing_area();
        draw_bars(&root, chart).map_err(|e| draw_error(&svg, e))?;
        root.present().map_err(|e| draw_error(&svg, e))?;
    }
    rename(&png_tmp, &png)?;
    rename(&svg_tmp, &svg)?;
    Ok([png, svg])
}

/// A bar's value as written at its end: four significant digits.
fn bar_value(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format_tick(v, 1.0);
    }
    let digits = (3 - v.abs().log10().floor() as i32).clamp(0, 8) as usize;
    format!("{v:.digits$}").replace('-', "\u{2212}")
}

fn draw_bars<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &BarChart,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let body = match &chart.title {
        Some(t) => {
            let (top, body) = root.split_vertically(TITLE_HEIGHT);
            top.draw_text(
                t,
                &(FAMILY, 22).into_font().color(&BLACK),
                (16, (TITLE_HEIGHT as i32 - 22) / 2),
            )?;
            body
        }
        None => root.clone(),
    };
    let names = chart.name_width();
    let (left, rest) = body.split_horizontally(names + chart.panel_size.0);
    let mut areas = vec![left];
    let mut rest = rest;
    for _ in 1..chart.panels.len() {
        let (a, b) = rest.split_horizontally(chart.panel_size.0);
        areas.push(a);
        rest = b;
    }
    for (k, (panel, area)) in chart.panels.iter().zip(&areas).enumerate() {
        let names_here = if k == 0 { names } else { 0 };
        draw_bar_panel(area, panel, &chart.categories, names_here)?;
    }
    Ok(())
}

fn draw_bar_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &BarPanel,
    categories: &[String],
    names: u32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let n = categories.len().max(1);
    let marks = p.markers.iter().flat_map(|m| m.values.iter().flatten());
    let all: Vec<f64> = p
        .values
        .iter()
        .flatten()
        .chain(marks)
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    let lo = all.iter().copied().fold(0.0_f64, f64::min);
    let hi = all.iter().copied().fold(0.0_f64, f64::max);
    let width = if hi - lo > 0.0 { hi - lo } else { 1.0 };
    // room for the value written at the end of each bar
    let (x0, x1) = (
        if lo < 0.0 { lo - 0.2 * width } else { 0.0 },
        hi + 0.2 * width,
    );
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, (FAMILY, 17))
        .margin(8)
        .margin_right(24)
        .x_label_area_size(48)
        .y_label_area_size(names.max(8))
        .build_cartesian_2d(x0..x1, 0.0..n as f64)?;
    let x_span = x1 - x0;
    let x_tick = |v: &f64| format_tick(*v, x_span);
    chart
        .configure_mesh()
        .x_desc(&p.x_label)
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 15))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .disable_y_mesh()
        .y_labels(0)
        .x_labels(8)
        .x_label_formatter(&x_tick)
        .draw()?;
    // category k sits in the band [n - k - 1, n - k], the first at the top
    let centre = |k: usize| (n - k) as f64 - 0.5;
    let text = (FAMILY, 13).into_font().color(&BLACK);
    let right = text.pos(plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Left,
        plotters::style::text_anchor::VPos::Center,
    ));
    let mut bars = Vec::new();
    let mut labels = Vec::new();
    for (k, v) in p.values.iter().enumerate().take(n) {
        let c = p
            .colours
            .get(k % p.colours.len().max(1))
            .copied()
            .unwrap_or(colours::BLUE);
        match v {
            Some(v) if v.is_finite() => {
                let y = centre(k);
                bars.push(Rectangle::new(
                    [(0.0, y - 0.32), (*v, y + 0.32)],
                    rgb(c).filled(),
                ));
                let at = if *v >= 0.0 { *v } else { 0.0 };
                labels.push(
                    EmptyElement::at((at, y)) + Text::new(bar_value(*v), (7, 0), right.clone()),
                );
            }
            _ => labels.push(
                EmptyElement::at((0.0, centre(k)))
                    + Text::new("n/a".to_string(), (7, 0), right.clone()),
            ),
        }
    }
    let first = p.colours.first().copied().unwrap_or(colours::BLUE);
    let anno = chart.draw_series(bars)?;
    if let Some(label) = &p.bar_label {
        anno.label(label.as_str()).legend(move |(x, y)| {
            Rectangle::new([(x, y - 5), (x + 20, y + 5)], rgb(first).filled())
        });
    }
    chart.draw_series(labels)?;
    if let Some(m) = &p.markers {
        let style = ShapeStyle {
            color: rgb(m.colour).to_rgba(),
            filled: true,
            stroke_width: 1,
        };
        let points: Vec<(f64, f64)> = m
            .values
            .iter()
            .enumerate()
            .take(n)
            .filter_map(|(k, v)| v.filter(|v| v.is_finite()).map(|v| (v, centre(k))))
            .collect();
        let anno = chart.draw_series(
            points
                .into_iter()
                .map(|pt| EmptyElement::at(pt) + Rectangle::new([(-2, -11), (2, 11)], style)),
        )?;
        if let Some(label) = &m.label {
            anno.label(label.as_str())
                .legend(move |(x, y)| Rectangle::new([(x + 8, y - 7), (x + 12, y + 7)], style));
        }
    }
    if p.bar_label.is_some() || p.markers.as_ref().is_some_and(|m| m.label.is_some()) {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font((FAMILY, 14))
            .draw()?;
    }
    // the category names, right-aligned beside the first panel
    if names > 0 {
        let base = area.get_base_pixel();
        let font =
            (FAMILY, 14)
                .into_font()
                .color(&BLACK)
                .pos(plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Right,
                    plotters::style::text_anchor::VPos::Center,
                ));
        for (k, name) in categories.iter().enumerate() {
            let (px, py) = chart.backend_coord(&(x0, centre(k)));
            area.draw(&Text::new(
                name.clone(),
                (px - base.0 - 8, py - base.1),
                font.clone(),
            ))?;
        }
    }
    Ok(())
}

/// The colour of the i-th mechanism (or variant) of a figure.
pub fn mech_colour(i: usize) -> Colour {
    [
        colours::BLUE,
        colours::GREEN,
        colours::ORANGE,
        colours::GREY,
    ][i % 4]
}

/// A vertical segment.
pub fn vline(
    label: Option<&str>,
    x: f64,
    (y0, y1): (f64, f64),
    c: Colour,
    s: Stroke,
    w: u32,
) -> Line {
    Line::new(label, vec![x, x], vec![y0, y1], c).styled(s, w)
}

/// The span of the finite values, or (0, 1).
pub fn yspan<'a>(v: impl Iterator<Item = &'a f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &x in v.filter(|x| x.is_finite()) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if lo.is_finite() {
        (lo, hi)
    } else {
        (0.0, 1.0)
    }
}
