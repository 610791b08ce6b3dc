//! Drawing figures with plotters into PNG and SVG, each file written
//! under a temporary name and renamed into place, text in the bundled font.

use super::axes::*;
use super::model::*;
use crate::report::files::temp_path;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The font every figure uses (see `assets/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");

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

/// A picture that draws the same on any plotters backend: a figure, a
/// bar chart, a stack of heat maps.
pub(crate) trait Picture {
    /// Pixels, width by height.
    fn size(&self) -> (u32, u32);
    /// Draw onto `root`; the error in words.
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

impl Picture for Figure {
    fn size(&self) -> (u32, u32) {
        Figure::size(self)
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        draw(root, self).map_err(|e| e.to_string())
    }
}

impl Picture for BarChart {
    fn size(&self) -> (u32, u32) {
        BarChart::size(self)
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        draw_bars(root, self).map_err(|e| e.to_string())
    }
}

/// Write `<dir>/<stem>.png` and `<dir>/<stem>.svg` of a picture; returns
/// both paths. Each is drawn under a temporary name, then renamed into
/// place: a kill leaves the old picture or the new one, never half of one.
pub(crate) fn write_picture(
    dir: &Path,
    stem: &str,
    picture: &impl Picture,
) -> Result<[PathBuf; 2], PlotError> {
    ensure_font()?;
    std::fs::create_dir_all(dir).map_err(|source| PlotError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    let size = picture.size();
    // plotters picks the image format by the extension, which the temporary
    // name keeps
    let (png_tmp, svg_tmp) = (temp_path(&png), temp_path(&svg));
    let fail = |path: &Path, message: String| PlotError::Draw {
        path: path.to_path_buf(),
        message,
    };
    {
        let root = BitMapBackend::new(&png_tmp, size).into_drawing_area();
        picture.paint(&root).map_err(|e| fail(&png, e))?;
        root.present().map_err(|e| fail(&png, e.to_string()))?;
    }
    {
        let root = SVGBackend::new(&svg_tmp, size).into_drawing_area();
        picture.paint(&root).map_err(|e| fail(&svg, e))?;
        root.present().map_err(|e| fail(&svg, e.to_string()))?;
    }
    rename(&png_tmp, &png)?;
    rename(&svg_tmp, &svg)?;
    Ok([png, svg])
}

/// Write `<dir>/<stem>.png` and `<dir>/<stem>.svg`; returns both paths.
pub fn write_figure(dir: &Path, stem: &str, fig: &Figure) -> Result<[PathBuf; 2], PlotError> {
    write_picture(dir, stem, fig)
}

fn rename(from: &Path, to: &Path) -> Result<(), PlotError> {
    std::fs::rename(from, to).map_err(|source| PlotError::Io {
        path: to.to_path_buf(),
        source,
    })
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

/// Write `<dir>/<stem>.png` and `<dir>/<stem>.svg` of a bar chart; returns both paths.
pub fn write_bar_chart(
    dir: &Path,
    stem: &str,
    chart: &BarChart,
) -> Result<[PathBuf; 2], PlotError> {
    write_picture(dir, stem, chart)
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
