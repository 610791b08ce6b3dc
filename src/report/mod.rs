//! Figures for people: reusable line plots written as PNG and SVG
//! ([`plot`]), the beam's deflected shape ([`shape`]) and the figures of the
//! paper reproduction ([`paper_figures`]) and of the sensitivity methods
//! ([`sensitivity`]).

pub mod calibrate;
pub mod compare;
pub mod evaluations;
pub mod files;
pub mod format;
pub mod frf;
pub mod front;
pub mod heatmap;
pub mod map;
pub mod optimise;
pub mod paper;
pub mod plot;
pub mod run;
pub mod sensitivity;
pub mod shape;
pub mod slurm;
pub mod thresholds;
