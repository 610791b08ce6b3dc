//! Heat maps of a score over two design variables, with contour lines, a
//! constraint boundary and marked designs, written as PNG and SVG.

use super::plot::{write_picture, Picture, PlotError};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Values on a grid, `z[j][i]` at `(x[i], y[j])`; None where there is none.
pub type Grid = Vec<Vec<Option<f64>>>;

/// One heat map: values on a grid, `z[j][i]` at `(x[i], y[j])`.
#[derive(Debug, Clone)]
pub struct HeatMap {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub z: Vec<Vec<Option<f64>>>,
    /// Number of contour levels between the least and largest value.
    pub contours: usize,
    /// A second field whose contour at `level` is drawn in red (a rating).
    pub boundary: Option<(Grid, f64, String)>,
    /// Designs drawn as labelled markers.
    pub markers: Vec<(f64, f64, String)>,
}

/// Viridis, by five stops.
fn colour(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = t.clamp(0.0, 1.0) * 4.0;
    let k = (t.floor() as usize).min(3);
    let f = t - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let mix = |p: f64, q: f64| (p + f * (q - p)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Marching squares: the segments of the contour `level` of `z` on the grid.
pub fn contour(x: &[f64], y: &[f64], z: &[Vec<Option<f64>>], level: f64) -> Vec<[(f64, f64); 2]> {
    let mut out = Vec::new();
    for j in 0..y.len().saturating_sub(1) {
        for i in 0..x.len().saturating_sub(1) {
            let c = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let v: Vec<Option<f64>> = c.iter().map(|&(a, b)| z[b][a]).collect();
            if v.iter().any(|v| v.is_none()) {
                continue;
            }
            let v: Vec<f64> = v.into_iter().flatten().collect();
            let mut pts = Vec::new();
            for e in 0..4 {
                let (p, q) = (e, (e + 1) % 4);
                if (v[p] - level) * (v[q] - level) < 0.0 {
                    let t = (level - v[p]) / (v[q] - v[p]);
                    let (pa, pb) = (c[p], c[q]);
                    pts.push((
                        x[pa.0] + t * (x[pb.0] - x[pa.0]),
                        y[pa.1] + t * (y[pb.1] - y[pa.1]),
                    ));
                }
            }
            if pts.len() >= 2 {
                out.push([pts[0], pts[1]]);
            }
            if pts.len() == 4 {
                out.push([pts[2], pts[3]]);
            }
        }
    }
    out
}

fn range(v: &[Vec<Option<f64>>]) -> Option<(f64, f64)> {
    let all: Vec<f64> = v
        .iter()
        .flatten()
        .flatten()
        .copied()
        .filter(|x| x.is_finite())
        .collect();
    let lo = all.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = all.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    maps: &[HeatMap],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((maps.len(), 1));
    for (area, m) in areas.iter().zip(maps) {
        let (main, bar) = area.split_horizontally(area.dim_in_pixel().0 - 110);
        let (x0, x1) = (m.x[0], *m.x.last().unwrap());
        let (y0, y1) = (m.y[0], *m.y.last().unwrap());
        let mut chart = ChartBuilder::on(&main)
            .caption(&m.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(&m.x_label)
            .y_desc(&m.y_label)
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| e.to_string())?;
        let (lo, hi) = range(&m.z).unwrap_or((0.0, 1.0));
        let span = if hi > lo { hi - lo } else { 1.0 };
        // cells centred on the grid points
        let edge = |v: &[f64], k: usize| -> (f64, f64) {
            let a = if k == 0 {
                v[0]
            } else {
                0.5 * (v[k - 1] + v[k])
            };
            let b = if k + 1 == v.len() {
                v[k]
            } else {
                0.5 * (v[k] + v[k + 1])
            };
            (a, b)
        };
        let mut cells = Vec::new();
        for (j, row) in m.z.iter().enumerate() {
            for (i, val) in row.iter().enumerate() {
                let (xa, xb) = edge(&m.x, i);
                let (ya, yb) = edge(&m.y, j);
                let fill = match val {
                    Some(v) if v.is_finite() => colour((v - lo) / span).filled(),
                    _ => RGBColor(200, 200, 200).filled(),
                };
                cells.push(Rectangle::new([(xa, ya), (xb, yb)], fill));
            }
        }
        chart.draw_series(cells).map_err(|e| e.to_string())?;
        for k in 1..=m.contours {
            let level = lo + span * k as f64 / (m.contours + 1) as f64;
            let segs = contour(&m.x, &m.y, &m.z, level);
            chart
                .draw_series(
                    segs.into_iter()
                        .map(|s| PathElement::new(s.to_vec(), WHITE.mix(0.8).stroke_width(1))),
                )
                .map_err(|e| e.to_string())?;
        }
        if let Some((field, level, label)) = &m.boundary {
            let segs = contour(&m.x, &m.y, field, *level);
            let red = RGBColor(220, 30, 30);
            chart
                .draw_series(
                    segs.into_iter()
                        .map(|s| PathElement::new(s.to_vec(), red.stroke_width(3))),
                )
                .map_err(|e| e.to_string())?
                .label(label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], red.stroke_width(3))
                });
        }
        for (mx, my, label) in &m.markers {
            chart
                .draw_series(std::iter::once(Circle::new(
                    (*mx, *my),
                    7,
                    RGBColor(255, 120, 0).filled(),
                )))
                .map_err(|e| e.to_string())?
                .label(label.clone())
                .legend(|(x, y)| Circle::new((x + 9, y), 6, RGBColor(255, 120, 0).filled()));
        }
        if m.boundary.is_some() || !m.markers.is_empty() {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 13))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(|e| e.to_string())?;
        }
        // the colour scale
        let mut scale = ChartBuilder::on(&bar)
            .margin_top(40)
            .margin_bottom(57)
            .margin_right(10)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..1.0, lo..(lo + span))
            .map_err(|e| e.to_string())?;
        scale
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(|e| e.to_string())?;
        let steps = 60;
        scale
            .draw_series((0..steps).map(|k| {
                let a = lo + span * k as f64 / steps as f64;
                let b = lo + span * (k + 1) as f64 / steps as f64;
                Rectangle::new(
                    [(0.0, a), (1.0, b)],
                    colour(k as f64 / (steps - 1) as f64).filled(),
                )
            }))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The maps stacked in a column, as one picture.
struct Stack<'a>(&'a [HeatMap]);

impl Picture for Stack<'_> {
    fn size(&self) -> (u32, u32) {
        (900, 620 * self.0.len() as u32)
    }
    fn paint<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), String> {
        draw(root, self.0)
    }
}

/// Write `<dir>/<stem>.png` and `.svg`, the maps stacked in a column.
pub fn write_heatmaps(dir: &Path, stem: &str, maps: &[HeatMap]) -> Result<[PathBuf; 2], PlotError> {
    write_picture(dir, stem, &Stack(maps))
}
