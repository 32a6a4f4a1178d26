//! The warnings a command prints after it succeeds: the implausible values of its vehicle file.

use crate::Command;

/// The vehicle file a command reads, if any.
fn file_of(command: &Command) -> Option<&std::path::Path> {
    Some(match command {
        Command::Eval(a) => &a.file,
        Command::Optimise(a) => &a.file,
        Command::Sweep(a) => &a.file,
        Command::Grid(a) => &a.file,
        Command::Pareto(a) => &a.file,
        Command::Simulate(a) => &a.file,
        Command::Params(a) | Command::Modes(a) => &a.file,
        Command::Spectrum(a) => &a.file,
        Command::Report(a) => &a.file,
        Command::Serve(a) => &a.file,
        Command::Road(_) | Command::RoadFit(_) => return None,
    })
}

/// One line for each implausible value of the command's vehicle file
/// (`ridehold_vehicle::statics::implausible`), printed as warnings when the command succeeds (a
/// failure stays one line); a file that does not load is the command's to report.
pub(crate) fn implausible(command: &Command) -> Vec<String> {
    let Some(path) = file_of(command) else {
        return Vec::new();
    };
    // only a regular file is read twice: a pipe (/dev/stdin) is the command's alone
    if !std::fs::metadata(path).is_ok_and(|m| m.is_file()) {
        return Vec::new();
    }
    let Ok(s) = ridehold_scenario::load(path, &ridehold_scenario::Overrides::default()) else {
        return Vec::new();
    };
    match ridehold_vehicle::statics::statics(&s.vehicle) {
        Ok(statics) => ridehold_vehicle::statics::implausible(&statics)
            .into_iter()
            .map(|w| format!("{}: {w}", path.display()))
            .collect(),
        Err(_) => Vec::new(),
    }
}
