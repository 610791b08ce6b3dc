//! What a figure is, before it is drawn: colours and strokes, lines,
//! panels with their axes and legends, figures as grids of panels, and bar
//! charts.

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
    pub(super) fn name_width(&self) -> u32 {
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

pub(super) const TITLE_HEIGHT: u32 = 44;
