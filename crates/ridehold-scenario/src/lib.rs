//! # ridehold-scenario: the vehicle file and the reports
//!
//! What every front end of ridehold shares: the vehicle-file format ([`vehicle_file`]: a TOML
//! file of a model, its parameters and its road, with the one-line messages that name a bad
//! field) and the JSON reports ([`report`]: the objects `ridehold ... --json` prints). The
//! command line and the Python package both use it, so a vehicle file means the same thing and
//! a result prints the same keys and numbers everywhere. No numerics live here: everything is
//! computed by the library crates.

pub mod cases_report;
pub mod html_report;
pub mod load_cases;
pub mod modes_report;
pub mod profile_file;
mod refusal_hints;
pub mod report;
pub mod request;
pub mod road_fit_report;
pub mod simulation_report;
pub mod spectrum_report;
pub mod tolerances;
pub mod vehicle_file;

pub use vehicle_file::{load, parse, Overrides, Scenario};

/// Writes `contents` to `path` whole or not at all: into a sibling `.partial` file first, then
/// renamed over `path`; on any error the partial file is removed and the error names `what`
/// (the flag) and the path.
pub fn write_whole(
    what: &str,
    path: &std::path::Path,
    contents: impl AsRef<[u8]>,
) -> Result<(), String> {
    let mut partial = path.as_os_str().to_owned();
    partial.push(".partial");
    let partial = std::path::PathBuf::from(partial);
    let result =
        std::fs::write(&partial, contents.as_ref()).and_then(|()| std::fs::rename(&partial, path));
    result.map_err(|e| {
        let _ = std::fs::remove_file(&partial);
        format!("{what}: cannot write {}: {e}", path.display())
    })
}

/// [`write_whole`] of a figure: a path ending in `.png` (any case) gets the SVG rendered to PNG
/// ([`ridehold_plot::png`]), any other the SVG itself.
///
/// # Errors
/// As [`write_whole`]; a figure that does not render, named by `what`.
pub fn write_figure(what: &str, path: &std::path::Path, svg: &str) -> Result<(), String> {
    let png = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if png {
        let bytes = ridehold_plot::png(svg).map_err(|e| format!("{what}: {}", e.0))?;
        write_whole(what, path, bytes)
    } else {
        write_whole(what, path, svg)
    }
}
