//! The thesis's figures as SVG, drawn with plotters from library results, one module per
//! chapter (the primitives are in `plot.rs`, the contour maps in `maps.rs`).

mod chapter2;
pub(crate) mod chapter3;
mod chapter4;
pub(crate) mod chapter5;
mod simulation;

use anyhow::Result;

use crate::plot::register_fonts;
use crate::report::Facts;
use crate::vehicles::Shared;
use crate::Artifact;

/// Every figure, in a fixed order, and the numbers the README quotes from them.
pub fn all(shared: &Shared) -> Result<(Vec<Artifact>, Facts)> {
    register_fonts()?;
    let mut out = chapter2::figures()?;
    out.extend(chapter4::figures()?);
    out.extend(chapter3::figures()?);
    out.extend(chapter5::figures(shared)?);
    let (sim, simulation_deviation) = simulation::figures()?;
    out.extend(sim);
    Ok((
        out,
        Facts {
            simulation_deviation,
        },
    ))
}
