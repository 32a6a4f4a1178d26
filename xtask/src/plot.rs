//! The figures of the reproduction: ridehold-plot's charts written as files (an SVG and the
//! CSV of the data it draws).

pub(crate) use ridehold_plot::{
    canvas, cell, chart, err, log_grid, nominal, px, register_fonts, tick_label, Figure, Line,
    Point, S, SIZE,
};

use crate::Artifact;

/// The files a figure module writes, each announced as it is added.
#[derive(Default)]
pub(crate) struct Files(pub(crate) Vec<Artifact>);

impl Files {
    /// Adds `files` (a figure and its CSV), printing their names.
    pub(crate) fn push(&mut self, files: Vec<Artifact>) {
        for a in files {
            println!("  figure {}", a.name);
            self.0.push(a);
        }
    }
}

/// A figure as the files of the reproduction.
pub(crate) trait FigureFiles {
    /// `file` (an `.svg` name) and its data as `file` with `.csv`.
    fn artifacts(self, file: &str) -> Vec<Artifact>;
}

impl FigureFiles for Figure {
    fn artifacts(self, file: &str) -> Vec<Artifact> {
        vec![
            Artifact {
                name: file.to_string(),
                contents: self.svg.into(),
            },
            Artifact {
                name: file.replace(".svg", ".csv"),
                contents: self.csv.into(),
            },
        ]
    }
}

/// The SVG and the CSV of `figure` as `name` (`.svg`) and the same name with `.csv`.
pub(crate) fn svg(name: &str, figure: Figure) -> Vec<Artifact> {
    figure.artifacts(name)
}
