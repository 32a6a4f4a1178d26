//! `ridehold`: ride comfort and road holding of a vehicle file on an ISO 8608 road.
//!
//! ```text
//! ridehold eval examples/vehicles/table-5-2.toml --speed 25 --road B --json
//! ```

mod cases;
mod design;
mod fixed_design;
mod output;
mod ranges;
mod serve;
mod spectrum;
mod sweep;
mod time_domain;
mod warnings;

use std::io;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

use output::Failure;
use ridehold_scenario::vehicle_file::Overrides;

#[derive(Parser)]
#[command(
    name = "ridehold",
    version,
    about = "Ride comfort (J1) and road holding (J2) of passive suspensions on ISO 8608 random roads"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Comfort and road-holding indices of a vehicle file, with per-wheel RMS values.
    Eval(EvalArgs),
    /// Optimal springs and dampers for comfort or road holding, with the QCM baseline.
    #[command(alias = "optimize")]
    Optimise(OptimiseArgs),
    /// The optimum at each speed of a range, warm-started from its neighbour. Every speed gets
    /// its row with a status (converged, unconverged, infeasible, failed) and the reason; the
    /// speeds without an optimum are named on stderr, and the exit status is 0 when at least
    /// one speed has an optimum.
    Sweep(SweepArgs),
    /// An index over a grid of two parameters.
    Grid(GridArgs),
    /// The J1-J2 Pareto front (weighted sum of the normalised indices), from the road-holding
    /// end (w = 0) to the comfort end (w = 1). Every weight gets its row with a status
    /// (converged, unconverged, infeasible, failed) and the reason; the weights without a point
    /// are named on stderr, and the exit status is 0 when the road-holding end has its point.
    Pareto(ParetoArgs),
    /// A random ISO 8608 road profile, as CSV x,r (x,r1,r2 with two tracks).
    Road(RoadProfileArgs),
    /// ISO 8608 class of a measured profile (CSV x,z or x,z_left,z_right in metres): the
    /// displacement PSD by Welch's method, fitted with w = 2 and with w free, each with its
    /// 95 % interval; --toml writes the fitted [road] table.
    RoadFit(RoadFitArgs),
    /// Time-domain simulation on a synthesised road, against the covariance analysis.
    Simulate(SimulateArgs),
    /// Every parameter of a vehicle file with its value and unit; design parameters marked.
    Params(ParamsArgs),
    /// The vibration modes (frequency, damping ratio, shape) and the static checks (sag, tyre
    /// loads, ride frequencies, roll stiffness) of a vehicle file.
    Modes(ParamsArgs),
    /// One-sided PSDs [unit^2/Hz] of every output (head accelerations, unweighted and ISO
    /// 2631-1 weighted, each wheel's tyre load and travel), with the cumulative RMS and the
    /// transmissibility from the road.
    Spectrum(SpectrumArgs),
    /// One self-contained HTML report of a vehicle file (parameters, modes, the response with
    /// every wheel, a speed table, spectra, optima, a Pareto front and a sweep), to print or send.
    Report(ReportArgs),
    /// The explorer: a page in the browser (sliders for every design parameter, J1, J2, ISO
    /// 2631-1 and every wheel as they move, spectra, a J map, the Pareto front, optimise
    /// buttons) and its JSON API (/api/evaluate, /api/spectrum, /api/optimise, /api/pareto,
    /// /api/map, /api/design). Prints "listening on http://HOST:PORT" first, then serves until
    /// Ctrl-C.
    Serve(ServeArgs),
}

#[derive(Args)]
struct ServeArgs {
    /// The vehicle file (TOML).
    file: PathBuf,
    /// The port; 0 picks a free one.
    #[arg(long, default_value_t = 8080)]
    port: u16,
    /// The address to listen on (127.0.0.1: this machine only).
    #[arg(long, value_name = "ADDR", default_value = "127.0.0.1")]
    host: String,
}

#[derive(Args)]
struct RoadFitArgs {
    /// The profile (CSV: a header, then x,z or x,z_left,z_right, in metres, evenly spaced).
    profile: PathBuf,
    /// Lowest spatial frequency fitted [cycle/m] (default: ISO 8608's 0.011).
    #[arg(long = "n-min", allow_negative_numbers = true)]
    n_min: Option<f64>,
    /// Highest spatial frequency fitted [cycle/m] (default: ISO 8608's 2.83, or the Nyquist
    /// frequency below it).
    #[arg(long = "n-max", allow_negative_numbers = true)]
    n_max: Option<f64>,
    /// Print JSON instead of text.
    #[arg(long, conflicts_with = "toml")]
    json: bool,
    /// Print the fitted road as a [road] table for a vehicle file.
    #[arg(long)]
    toml: bool,
    /// Also fit a low-frequency cut-off n_c with Gd(n0) and w (Gd = Gd(n0) (n0^2 / (n^2 +
    /// n_c^2))^(w/2)); --toml then writes it.
    #[arg(long)]
    cutoff: bool,
    /// Also write the PSD, the class bounds and the fitted line to this file: SVG, or PNG for
    /// a name ending in .png.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
}

#[derive(Args)]
struct ReportArgs {
    /// The vehicle file (TOML).
    file: PathBuf,
    #[command(flatten)]
    road: RoadArgs,
    /// The HTML file to write (whole or not at all).
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    output: PathBuf,
}

#[derive(Args)]
struct SpectrumArgs {
    /// The vehicle file (TOML).
    file: PathBuf,
    #[command(flatten)]
    road: RoadArgs,
    /// The lowest frequency [Hz].
    #[arg(
        long = "f-min",
        value_name = "HZ",
        default_value_t = 0.1,
        allow_negative_numbers = true
    )]
    f_min: f64,
    /// The highest frequency [Hz].
    #[arg(
        long = "f-max",
        value_name = "HZ",
        default_value_t = 100.0,
        allow_negative_numbers = true
    )]
    f_max: f64,
    /// The number of frequencies, evenly spaced on a log scale (2 to 1e6).
    #[arg(long, default_value_t = 400)]
    points: usize,
    /// JSON output: the frequencies and, per output, its PSD, cumulative RMS and transmissibility.
    #[arg(long, conflicts_with = "csv")]
    json: bool,
    /// CSV output, one row per frequency.
    #[arg(long)]
    csv: bool,
    /// Also draw the head accelerations' PSDs into this file: SVG, or PNG for a name ending in
    /// .png.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
}

#[derive(Args)]
struct ParamsArgs {
    /// The vehicle file (TOML).
    file: PathBuf,
    /// JSON output.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct RoadProfileArgs {
    /// ISO 8608 road class A-H.
    #[arg(
        long,
        value_name = "CLASS",
        conflicts_with = "gd_n0",
        required_unless_present = "gd_n0"
    )]
    class: Option<String>,
    /// Displacement PSD level Gd(n0) [m^3] instead of a class.
    #[arg(long = "gd-n0", value_name = "M3", allow_negative_numbers = true)]
    gd_n0: Option<f64>,
    /// Length of the profile [m].
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    length: f64,
    /// Sample spacing [m].
    #[arg(
        long,
        value_name = "M",
        default_value_t = 0.05,
        allow_negative_numbers = true
    )]
    dx: f64,
    /// Seed of the generator.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Lowest spatial frequency [cycle/m] (default: ISO's 0.011).
    #[arg(long = "n-min", allow_negative_numbers = true)]
    n_min: Option<f64>,
    /// Highest spatial frequency [cycle/m] (default: ISO's 2.83, at most 1/(2 dx)).
    #[arg(long = "n-max", allow_negative_numbers = true)]
    n_max: Option<f64>,
    /// Number of tracks (1 or 2).
    #[arg(long, default_value_t = 1)]
    tracks: usize,
    /// Coherence of two tracks: independent (default), isotropic (one isotropic surface, Dodds
    /// and Robson; needs --track-separation) or rational (needs --coherence-corner).
    #[arg(long, value_name = "MODEL")]
    coherence: Option<String>,
    /// Lateral distance B between the two tracks [m], for --coherence isotropic.
    #[arg(
        long = "track-separation",
        value_name = "M",
        allow_negative_numbers = true
    )]
    track_separation: Option<f64>,
    /// Corner n_c [cycle/m] of --coherence rational, gamma = 1/(1 + (n/n_c)^2).
    #[arg(
        long = "coherence-corner",
        value_name = "CYCLE_PER_M",
        allow_negative_numbers = true
    )]
    coherence_corner: Option<f64>,
    /// Waviness w of Gd(n) = Gd(n0) (n0^2 / (n^2 + cutoff^2))^(w/2) (ISO 8608's; 2 is the
    /// classes' white road velocity).
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    waviness: f64,
    /// Low-frequency cut-off [cycle/m] of the same spectrum (0: none).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    cutoff: f64,
    /// CSV output (the only format; accepted for symmetry with the other commands).
    #[arg(long)]
    csv: bool,
}

#[derive(Args)]
struct SimulateArgs {
    /// The vehicle file (TOML).
    file: PathBuf,
    /// Length of the record [s].
    #[arg(long, default_value_t = 1200.0, allow_negative_numbers = true)]
    duration: f64,
    /// Drive over this measured profile instead of a synthesised road (CSV x,z, or
    /// x,z_left,z_right for the roll half car and the full car; the rear wheels read it a
    /// wheelbase later); the record is the profile's length at the file's speed.
    #[arg(long, value_name = "PROFILE.csv", conflicts_with_all = ["duration", "seeds", "n_min", "n_max"])]
    profile: Option<PathBuf>,
    /// Seed of the road generator.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Independent drives: the values are their means and the standard errors their spread
    /// (with 1, the standard errors come from batch means of the one record).
    #[arg(long, default_value_t = 1)]
    seeds: usize,
    /// Lowest spatial frequency [cycle/m] (default: chosen from the dynamics).
    #[arg(long = "n-min", allow_negative_numbers = true, requires = "n_max")]
    n_min: Option<f64>,
    /// Highest spatial frequency [cycle/m] (default: chosen from the dynamics).
    #[arg(long = "n-max", allow_negative_numbers = true, requires = "n_min")]
    n_max: Option<f64>,
    #[command(flatten)]
    road: RoadArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Write the output time histories to this CSV file (every 10th step).
    #[arg(long, value_name = "OUT.csv")]
    histories: Option<PathBuf>,
}

#[derive(Args)]
struct ParetoArgs {
    /// The vehicle file (TOML).
    file: PathBuf,
    /// Number of points on the front.
    #[arg(long, default_value_t = 20)]
    points: usize,
    /// The comfort measure of the front: comfort (J1) or comfort-iso2631 (the ISO 2631-1
    /// weighted total), against road-holding (J2).
    #[arg(long, default_value = "comfort")]
    comfort: String,
    /// Parameters to vary, comma separated (default: every spring and damper).
    #[arg(
        long,
        value_name = "NAME,...",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    vary: Option<Vec<String>>,
    /// Lower bound, NAME=VALUE (repeatable).
    #[arg(long, value_name = "NAME=V", allow_hyphen_values = true)]
    min: Vec<String>,
    /// Upper bound, NAME=VALUE (repeatable).
    #[arg(long, value_name = "NAME=V", allow_hyphen_values = true)]
    max: Vec<String>,
    /// Constraint NAME<=LIMIT on an RMS output (repeatable): j1 [m/s^2], j2 [N],
    /// suspension_deflection.WHEEL [m], tyre_load.WHEEL [N], tyre_load_ratio.WHEEL (RMS dynamic
    /// over static load).
    #[arg(long, value_name = "NAME<=LIMIT", allow_hyphen_values = true)]
    constraint: Vec<String>,
    #[command(flatten)]
    road: RoadArgs,
    /// The front of one design for the file's load cases ([[case]]): mean (the duty cycle's
    /// weighted mean of each point's weighted sum) or worst (its largest case's); every
    /// constraint holds in every case.
    #[arg(long, value_name = "mean|worst")]
    cases: Option<String>,
    /// CSV output, one line per point (the default).
    #[arg(long, conflicts_with = "json")]
    csv: bool,
    /// JSON output.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct DesignArgs {
    /// comfort (J1), comfort-iso2631 (the ISO 2631-1 weighted total) or road-holding (J2).
    #[arg(long, value_name = "OBJECTIVE", allow_hyphen_values = true)]
    objective: String,
    /// Parameters to vary, comma separated (default: springs and dampers for road holding, the
    /// dampers for comfort).
    #[arg(
        long,
        value_name = "NAME,...",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    vary: Option<Vec<String>>,
    /// Lower bound, NAME=VALUE (repeatable).
    #[arg(long, value_name = "NAME=V", allow_hyphen_values = true)]
    min: Vec<String>,
    /// Upper bound, NAME=VALUE (repeatable).
    #[arg(long, value_name = "NAME=V", allow_hyphen_values = true)]
    max: Vec<String>,
    /// Constraint NAME<=LIMIT on an RMS output (repeatable): j1 [m/s^2], j2 [N],
    /// suspension_deflection.WHEEL [m], tyre_load.WHEEL [N], tyre_load_ratio.WHEEL (RMS dynamic
    /// over static load).
    #[arg(long, value_name = "NAME<=LIMIT", allow_hyphen_values = true)]
    constraint: Vec<String>,
}

#[derive(Args)]
struct OptimiseArgs {
    /// The vehicle file (TOML).
    file: PathBuf,
    #[command(flatten)]
    design: DesignArgs,
    #[command(flatten)]
    road: RoadArgs,
    /// Optimise one design for the file's load cases ([[case]]): mean (the duty cycle's
    /// weighted mean of the objective) or worst (its largest case's value, as an epigraph
    /// problem); every constraint holds in every case.
    #[arg(long, value_name = "mean|worst")]
    cases: Option<String>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct SweepArgs {
    /// The vehicle file (TOML).
    file: PathBuf,
    #[command(flatten)]
    design: DesignArgs,
    /// Speeds START:STOP:STEP [m/s].
    #[arg(long, value_name = "START:STOP:STEP", allow_hyphen_values = true)]
    speeds: String,
    /// ISO 8608 road class A-H; overrides the file's road.
    #[arg(long, value_name = "CLASS", conflicts_with = "gd_n0")]
    road: Option<String>,
    /// Displacement PSD level Gd(n0) [m^3]; overrides the file's road.
    #[arg(long = "gd-n0", value_name = "M3", allow_negative_numbers = true)]
    gd_n0: Option<f64>,
    /// One design per speed for the file's load cases, every case at that speed on its own
    /// road: mean or worst (as optimise --cases).
    #[arg(long, value_name = "mean|worst")]
    cases: Option<String>,
    /// CSV output (the default).
    #[arg(long, conflicts_with = "json")]
    csv: bool,
    /// JSON output.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct GridArgs {
    /// The vehicle file (TOML).
    file: PathBuf,
    /// comfort (J1), comfort-iso2631 (the ISO 2631-1 weighted total) or road-holding (J2).
    #[arg(long, value_name = "OBJECTIVE", allow_hyphen_values = true)]
    objective: String,
    /// First parameter and its values, NAME=START:STOP:COUNT (at most 100000 values, and
    /// 1000000 points in all).
    #[arg(long, value_name = "NAME=START:STOP:COUNT", allow_hyphen_values = true)]
    x: String,
    /// Second parameter and its values, NAME=START:STOP:COUNT.
    #[arg(long, value_name = "NAME=START:STOP:COUNT", allow_hyphen_values = true)]
    y: String,
    #[command(flatten)]
    road: RoadArgs,
    /// CSV output, one line per point: X_NAME,Y_NAME,j1 or j2 (the default).
    #[arg(long, conflicts_with = "json")]
    csv: bool,
    /// JSON output.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct RoadArgs {
    /// Vehicle speed V [m/s]; overrides [road] speed.
    #[arg(long, value_name = "M_PER_S", allow_negative_numbers = true)]
    speed: Option<f64>,
    /// ISO 8608 road class A-H; overrides the file's road (eval: a list B,C,... evaluates
    /// each).
    #[arg(long, value_name = "CLASS", conflicts_with = "gd_n0")]
    road: Option<String>,
    /// Displacement PSD level Gd(n0) at n0 = 0.1 cycle/m [m^3]; overrides the file's road.
    #[arg(long = "gd-n0", value_name = "M3", allow_negative_numbers = true)]
    gd_n0: Option<f64>,
}

#[derive(Args)]
struct EvalArgs {
    /// The vehicle file (TOML).
    file: PathBuf,
    #[command(flatten)]
    road: RoadArgs,
    /// The fixed design over speeds START:STOP:STEP [m/s], as a table (or --csv, --json).
    #[arg(
        long,
        value_name = "START:STOP:STEP",
        allow_hyphen_values = true,
        conflicts_with = "speed"
    )]
    speeds: Option<String>,
    /// CSV output (with --speeds or a list of classes).
    #[arg(long, conflicts_with = "json")]
    csv: bool,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Check every value against a second route (the spectral integral of every output) and
    /// fail when they disagree beyond the routes' stated accuracy (one speed and class).
    #[arg(long, conflicts_with = "speeds")]
    verify: bool,
    /// Also print the elasticity (p/J) dJ/dp of J1, J2 and the ISO 2631-1 total to every
    /// design parameter, from the exact adjoint, ranked (one speed and class).
    #[arg(long, conflicts_with = "speeds")]
    sensitivity: bool,
    /// Also print what the file's [tolerance] table (relative spreads of design parameters, such
    /// as "front.damping" = 0.1) does: the linearised worst case from the exact adjoint, and a
    /// seeded Monte Carlo (each parameter uniform in its band) with the mean, standard
    /// deviation, 95th percentile and range of J1, J2 and the ISO 2631-1 total, and the yield
    /// against --constraint limits (one speed and class).
    #[arg(long, conflicts_with = "speeds")]
    tolerance: bool,
    /// Monte Carlo designs of --tolerance (1 to 1000000).
    #[arg(
        long,
        value_name = "N",
        default_value_t = 10000,
        requires = "tolerance"
    )]
    samples: usize,
    /// Seed of the --tolerance designs.
    #[arg(long, value_name = "SEED", default_value_t = 1, requires = "tolerance")]
    seed: u64,
    /// A limit NAME<=LIMIT whose yield --tolerance counts (repeatable; the names of
    /// optimise --constraint).
    #[arg(
        long,
        value_name = "NAME<=LIMIT",
        allow_hyphen_values = true,
        requires = "tolerance"
    )]
    constraint: Vec<String>,
}

/// mimalloc for the binary (the default feature `mimalloc`): argmin allocates at every
/// iteration of an optimisation (about 17 small allocations per evaluation of a sweep), and
/// mimalloc serves them faster than the system allocator (a sweep 4 % faster,
/// `docs/performance.md`). The library crates leave the choice of allocator to the program that
/// links them.
#[cfg(feature = "mimalloc")]
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return clap_exit(&e),
    };
    let warnings = warnings::implausible(&cli.command);
    let stdout = io::stdout();
    let mut out = io::BufWriter::new(stdout.lock());
    let result = match cli.command {
        Command::Road(args) => time_domain::road_cmd(args, &mut out),
        Command::Serve(args) => serve::serve_cmd(args).map(drop).map_err(Failure::from),
        command => text_command(command).and_then(|text| Ok(output::emit(&mut out, &text)?)),
    };
    if result.is_ok() {
        for w in &warnings {
            output::warn(w);
        }
    }
    output::finish(result)
}

/// The commands whose output is a bounded text, formed before it is written.
/// `ridehold report FILE -o REPORT.html`: writes the report, prints where.
fn report_cmd(args: ReportArgs) -> Result<String, String> {
    let s = ridehold_scenario::load(&args.file, &overrides(&args.road))?;
    let html = ridehold_scenario::html_report::html_report(&s, &args.file.display().to_string())
        .map_err(|e| format!("{}: {e}", args.file.display()))?;
    output::write_whole("--output", &args.output, &html)?;
    Ok(format!("report written to {}", args.output.display()))
}

fn text_command(command: Command) -> Result<String, Failure> {
    Ok(match command {
        Command::Eval(args) => fixed_design::eval(args)?,
        Command::Optimise(args) => design::optimise_cmd(args)?,
        Command::Sweep(args) => sweep::sweep_cmd(args)?,
        Command::Grid(args) => design::grid_cmd(args)?,
        Command::Pareto(args) => design::pareto_cmd(args)?,
        Command::Simulate(args) => time_domain::simulate_cmd(args)?,
        Command::Params(args) => fixed_design::params(args)?,
        Command::Modes(args) => fixed_design::modes(args)?,
        Command::Spectrum(args) => spectrum::spectrum_cmd(args)?,
        Command::Report(args) => report_cmd(args)?,
        Command::RoadFit(args) => time_domain::road_fit_cmd(args)?,
        Command::Road(_) | Command::Serve(_) => unreachable!("run by main"),
    })
}

/// Help and version go to stdout in full; a usage error is one line on stderr (clap's first
/// line, which names the argument and the reason) with clap's exit code.
fn clap_exit(e: &clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::DisplayHelp
        | ErrorKind::DisplayVersion
        | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            let text = e.render().to_string();
            let mut out = io::stdout().lock();
            output::finish(output::emit(&mut out, text.trim_end()).map_err(Failure::Io))
        }
        _ => {
            // clap's message runs to the first blank line (a missing argument is named on the
            // line after the reason); the usage that follows is left out
            let rendered = e.render().to_string();
            let message: Vec<&str> = rendered
                .lines()
                .take_while(|l| !l.trim().is_empty())
                .map(str::trim)
                .collect();
            let message = message.join(" ");
            output::report(message.strip_prefix("error: ").unwrap_or(&message));
            ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(2))
        }
    }
}

fn overrides(r: &RoadArgs) -> Overrides {
    Overrides {
        speed: r.speed,
        class: r.road.clone(),
        gd_n0: r.gd_n0,
    }
}
