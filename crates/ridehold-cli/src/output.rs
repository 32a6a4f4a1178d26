//! Writing results and errors without panicking: a closed pipe ends quietly, a full disk is one
//! line on stderr and a non-zero exit, and every message is one line of bounded length.

use std::io::{self, Write};
use std::process::ExitCode;

/// Exit code of a bad input or a refused computation.
pub const FAILURE: u8 = 1;

/// What a command failed with: an error for the user (its context chain is printed as one
/// line, outermost first: `FILE: field: reason`), or the output could not be written.
#[derive(Debug)]
pub enum Failure {
    /// The error, with its context.
    Error(anyhow::Error),
    /// Writing the output failed.
    Io(io::Error),
}

impl From<String> for Failure {
    fn from(s: String) -> Self {
        Failure::Error(anyhow::Error::msg(s))
    }
}

impl From<anyhow::Error> for Failure {
    fn from(e: anyhow::Error) -> Self {
        Failure::Error(e)
    }
}

impl From<io::Error> for Failure {
    fn from(e: io::Error) -> Self {
        Failure::Io(e)
    }
}

/// The longest message printed [characters]; longer ones are cut with a note.
const MAX_MESSAGE: usize = 600;
/// A number written with more digits than this is shown in scientific notation.
const MAX_DIGITS: usize = 24;
/// A quoted value longer than this [characters] is shown by its start and its length.
const MAX_QUOTED: usize = 60;

/// Makes `msg` one line of bounded length: newlines become spaces, a quoted value ('...' or
/// "...") longer than [`MAX_QUOTED`] characters is shortened to its start and its length, and
/// the whole is cut at [`MAX_MESSAGE`] characters.
pub fn one_line(msg: &str) -> String {
    let flat: String = msg
        .chars()
        .map(|c| if c == '\n' || c == '\r' { ' ' } else { c })
        .collect();
    let chars: Vec<char> = flat.chars().collect();
    let mut out = String::with_capacity(chars.len().min(MAX_MESSAGE + 40));
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c == '"' || c == '\'' || c == '`' {
            if let Some(len) = chars[i + 1..].iter().position(|&d| d == c) {
                if len > MAX_QUOTED {
                    out.push(c);
                    out.extend(&chars[i + 1..i + 1 + MAX_QUOTED / 2]);
                    out.push_str(&format!("... ({len} characters)"));
                    out.push(c);
                    i += len + 2;
                    continue;
                }
            }
        }
        if c.is_ascii_digit() && (i == 0 || !chars[i - 1].is_alphanumeric()) {
            // a number printed in full (f64's Display writes 1e300 with 301 digits)
            let len = chars[i..]
                .iter()
                .take_while(|d| d.is_ascii_digit() || **d == '.')
                .count();
            if len > MAX_DIGITS {
                let digits: String = chars[i..i + len].iter().collect();
                match digits.parse::<f64>() {
                    Ok(v) => out.push_str(&format!("{v:e}")),
                    Err(_) => out.push_str(&digits),
                }
                i += len;
                continue;
            }
        }
        out.push(c);
        i += 1;
    }
    if out.chars().count() > MAX_MESSAGE {
        let total = out.chars().count();
        let mut cut: String = out.chars().take(MAX_MESSAGE).collect();
        cut.push_str(&format!("... ({total} characters)"));
        cut
    } else {
        out
    }
}

/// Writes `text` and a newline to `out` and flushes.
pub fn emit(out: &mut dyn Write, text: &str) -> io::Result<()> {
    out.write_all(text.as_bytes())?;
    out.write_all(b"\n")?;
    out.flush()
}

/// Prints `error: MSG` as one line on stderr; a failure to write it is ignored (there is nowhere
/// left to report it).
pub fn report(msg: &str) {
    let mut err = io::stderr().lock();
    let _ = writeln!(
        err,
        "error: {}",
        one_line(&ridehold_scenario::report::short_numbers(msg))
    );
    let _ = err.flush();
}

/// Prints `warning: MSG` as one line on stderr (a failure to write it is ignored).
pub fn warn(msg: &str) {
    let mut err = io::stderr().lock();
    let _ = writeln!(err, "warning: {}", one_line(msg));
    let _ = err.flush();
}

/// The exit of a command's result: success, quiet success on a closed pipe, or one line.
pub fn finish(result: Result<(), Failure>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Io(e)) if e.kind() == io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(Failure::Io(e)) => {
            report(&format!("cannot write the output: {e}"));
            ExitCode::from(FAILURE)
        }
        Err(Failure::Error(e)) => {
            // `{:#}` joins the context chain: "FILE: field: reason"
            report(&format!("{e:#}"));
            ExitCode::from(FAILURE)
        }
    }
}

pub use ridehold_scenario::report::short;

pub use ridehold_scenario::write_whole;

/// A number for a table: fixed with `decimals` decimals where that reads well, scientific with
/// six significant digits when the magnitude is beyond $10^9$ or below $10^{-3}$ (and not 0).
pub fn fixed(v: f64, decimals: usize) -> String {
    let a = v.abs();
    if v != 0.0 && !(1e-3..1e9).contains(&a) {
        format!("{v:.5e}")
    } else {
        format!("{v:.decimals$}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_quoted_values_are_shortened_and_lines_joined() {
        let long = "x".repeat(100_000);
        let msg = format!("model: unknown model \"{long}\": expected one of a, b\nsecond line");
        let line = one_line(&msg);
        assert!(line.len() < 200, "{line}");
        assert!(line.contains("(100000 characters)"));
        assert!(line.ends_with("second line"));
        assert!(!line.contains('\n'));
    }

    #[test]
    fn numbers_printed_in_full_become_scientific() {
        let line = one_line(&format!("--duration: duration {} s is too long", 1e300));
        assert_eq!(line, "--duration: duration 1e300 s is too long");
        assert_eq!(one_line("got 0.00025 and 12"), "got 0.00025 and 12");
    }

    #[test]
    fn overlong_messages_are_cut() {
        let line = one_line(&"word ".repeat(10_000));
        assert!(line.chars().count() < MAX_MESSAGE + 40);
    }

    #[test]
    fn fixed_switches_to_scientific_outside_the_readable_range() {
        assert_eq!(fixed(1.5, 3), "1.500");
        assert_eq!(fixed(0.0, 3), "0.000");
        assert_eq!(fixed(9.750078e151, 6), "9.75008e151");
        assert_eq!(fixed(2.5e-7, 3), "2.50000e-7");
    }

    #[test]
    fn short_numbers_stay_plain_long_ones_become_scientific() {
        assert_eq!(short(25.0), "25");
        assert_eq!(short(0.5), "0.5");
        assert_eq!(short(1e-300), "1e-300");
        assert_eq!(short(1e300), "1e300");
    }

    #[test]
    fn a_closed_pipe_is_a_quiet_success() {
        let e = io::Error::from(io::ErrorKind::BrokenPipe);
        assert_eq!(finish(Err(Failure::Io(e))), ExitCode::SUCCESS);
        let full = io::Error::from_raw_os_error(28);
        assert_eq!(finish(Err(Failure::Io(full))), ExitCode::from(FAILURE));
    }
}
