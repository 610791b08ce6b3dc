//! Line plots written twice: PNG for viewing, SVG for print.
//!
//! A [`Figure`] is a grid of [`Panel`]s; a panel holds [`Line`]s on shared
//! axes with labels and units. Text is set in the bundled DejaVu Sans, so the
//! figures look the same on every machine and need no system fonts.
//! Long series are thinned to a min/max pair per pixel column before they
//! are drawn, which keeps every peak and keeps the SVG files small.
//!
//! The figure model is in [`model`], the axes in [`axes`] and the drawing in
//! [`render`].

pub mod axes;
pub mod model;
pub mod render;

pub use axes::{decade, decimate, format_tick};
pub use model::*;
pub use render::{write_bar_chart, write_figure, PlotError};
pub(crate) use render::{write_picture, Picture};
