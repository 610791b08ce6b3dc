//! Everything a study leaves for people, over its typed report: one writer
//! per study kind (the files of [`optimise`], [`front`], [`map`], [`frf`],
//! [`sensitivity`], [`thresholds`], [`calibrate`], [`compare`], [`paper`];
//! the Slurm scripts of a sharded study, [`slurm`]), one run's files
//! ([`run`]), the result files a crash cannot tear ([`files`]), the number
//! formats ([`mod@format`]) and the figures ([`plot`], [`heatmap`], [`shape`]).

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
