//! The measured-profile format: CSV with a header, then columns `x,z` or `x,z_left,z_right`
//! in metres, `x` rising in even steps. Read line by line, at most [`MAX_PROFILE_ROWS`] rows;
//! every error is one line naming the file, the row (counted from 1, the header included) and
//! the column.

use std::io::BufRead;
use std::path::Path;

/// The most rows a profile may have: $2^{23}$, 419 km at 5 cm (the limit of a synthesised
/// profile, `ridehold_road::MAX_SAMPLES`).
pub const MAX_PROFILE_ROWS: usize = ridehold_road::MAX_SAMPLES;

/// The largest profile file read: 512 MiB, about $2^{23}$ rows of three 20-character fields
/// (a pipe or `/dev/zero` is cut there, not read into memory).
pub const MAX_PROFILE_BYTES: u64 = 1 << 29;

/// The longest row read: a row of three numbers is under 100 bytes; a file without line
/// breaks is refused at its first row instead of read whole.
pub const MAX_LINE_BYTES: u64 = 1024;

/// How far a step of `x` may differ from the first step, relative: the rounding of a
/// profilometer's printed distances, not a missing sample.
pub const SPACING_TOLERANCE: f64 = 0.01;

/// A measured profile: its spacing and its tracks.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredProfile {
    /// The spacing $\Delta x$ \[m\] (the mean step).
    pub dx: f64,
    /// The first distance \[m\].
    pub start: f64,
    /// Each track's name (the header's) and heights \[m\].
    pub tracks: Vec<(String, Vec<f64>)>,
}

/// Reads the profile at `path`.
///
/// # Errors
/// One line naming the file and, where it applies, the row and the column: a missing or
/// malformed header, a row with the wrong number of fields, a field that is not a finite
/// number, `x` not rising or not evenly spaced, fewer than two rows or more than
/// [`MAX_PROFILE_ROWS`].
pub fn read_profile(path: &Path) -> Result<MeasuredProfile, String> {
    let display = path.display();
    let file = std::fs::File::open(path).map_err(|e| format!("{display}: cannot read: {e}"))?;
    let mut reader = std::io::BufReader::new(std::io::Read::take(file, MAX_PROFILE_BYTES));
    let mut next_line = |row: usize| -> Result<Option<String>, String> {
        let mut line = String::new();
        let read = std::io::Read::take(&mut reader, MAX_LINE_BYTES + 1)
            .read_line(&mut line)
            .map_err(|e| format!("{display}: row {row}: cannot read: {e}"))?;
        if read as u64 > MAX_LINE_BYTES {
            return Err(format!(
                "{display}: row {row}: longer than {MAX_LINE_BYTES} bytes (not a profile row)"
            ));
        }
        Ok((read > 0).then(|| line.trim_end_matches(['\n', '\r']).to_string()))
    };
    let Some(header) = next_line(1)? else {
        return Err(format!(
            "{display}: empty: expected a header x,z or x,z_left,z_right"
        ));
    };
    let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
    if names.len() < 2 || names.len() > 3 || names[0] != "x" {
        let shown: String = header.chars().take(60).collect();
        return Err(format!(
            "{display}: row 1: the header must be x,z or x,z_left,z_right, got {shown:?}"
        ));
    }
    let mut x = Vec::new();
    let mut tracks: Vec<Vec<f64>> = vec![Vec::new(); names.len() - 1];
    let mut bytes = header.len() as u64 + 1;
    for row in 2.. {
        let Some(line) = next_line(row)? else {
            break;
        };
        bytes += line.len() as u64 + 1;
        if bytes >= MAX_PROFILE_BYTES {
            return Err(format!(
                "{display}: row {row}: larger than {MAX_PROFILE_BYTES} bytes (the profile limit)"
            ));
        }
        if line.trim().is_empty() {
            continue;
        }
        if x.len() == MAX_PROFILE_ROWS {
            return Err(format!(
                "{display}: row {row}: more than {MAX_PROFILE_ROWS} rows (the profile limit)"
            ));
        }
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != names.len() {
            return Err(format!(
                "{display}: row {row}: {} fields where the header has {}",
                fields.len(),
                names.len()
            ));
        }
        for (column, field) in fields.iter().enumerate() {
            let value = number(field).map_err(|reason| {
                format!(
                    "{display}: row {row}, column {} ({}): {reason}",
                    column + 1,
                    names[column]
                )
            })?;
            if column == 0 {
                x.push(value);
            } else {
                tracks[column - 1].push(value);
            }
        }
        check_step(&x).map_err(|reason| format!("{display}: row {row}, column 1 (x): {reason}"))?;
    }
    if x.len() < 2 {
        return Err(format!("{display}: fewer than two rows of data"));
    }
    Ok(MeasuredProfile {
        dx: (x[x.len() - 1] - x[0]) / (x.len() - 1) as f64,
        start: x[0],
        tracks: names[1..].iter().cloned().zip(tracks).collect(),
    })
}

/// A field as a finite number.
fn number(field: &str) -> Result<f64, String> {
    let field = field.trim();
    match field.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("not a finite number: {field:?}")),
        Err(_) => Err(format!("not a number: {field:?}")),
    }
}

/// The newest `x` rises from the one before it by the first step, to [`SPACING_TOLERANCE`].
fn check_step(x: &[f64]) -> Result<(), String> {
    let n = x.len();
    if n < 2 {
        return Ok(());
    }
    let (last, before) = (x[n - 1], x[n - 2]);
    if last <= before {
        return Err(format!("x must rise: {last} after {before}"));
    }
    let first = x[1] - x[0];
    let step = last - before;
    if ((step - first) / first).abs() > SPACING_TOLERANCE {
        return Err(format!(
            "x steps by {step} m where the profile's first step is {first} m: the profile must be evenly spaced (resample it)"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(name: &str, text: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("ridehold-profile-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn one_and_two_tracks_are_read() {
        let p = read_profile(&file("one.csv", "x,z\n0,0.001\n0.05,0.002\n0.1,-0.001\n")).unwrap();
        assert!((p.dx - 0.05).abs() < 1e-15);
        assert_eq!(
            p.tracks,
            vec![("z".to_string(), vec![0.001, 0.002, -0.001])]
        );
        let text = "x,z_left,z_right\n10,1e-3,2e-3\n10.1,3e-3,4e-3\n";
        let p = read_profile(&file("two.csv", text)).unwrap();
        assert!((p.start - 10.0).abs() < 1e-15);
        assert_eq!(p.tracks[1], ("z_right".to_string(), vec![2e-3, 4e-3]));
    }

    #[test]
    fn bad_profiles_name_the_row_and_the_column() {
        for (text, needles) in [
            ("", vec!["empty"]),
            ("a,b\n0,1\n", vec!["row 1", "header"]),
            (
                "x,z\n0,1\n0.1,abc\n",
                vec!["row 3, column 2 (z)", "not a number"],
            ),
            (
                "x,z\n0,1\n0.1,NaN\n",
                vec!["row 3, column 2 (z)", "not a finite number"],
            ),
            ("x,z\n0,1\n0.1,2,3\n", vec!["row 3", "3 fields", "has 2"]),
            (
                "x,z\n0,1\n0.1,2\n0.1,3\n",
                vec!["row 4, column 1 (x)", "must rise"],
            ),
            ("x,z\n0,1\n0.1,2\n0.3,3\n", vec!["row 4", "evenly spaced"]),
            ("x,z\n0,1\n", vec!["fewer than two rows"]),
            (&"0".repeat(5000), vec!["row 1", "longer than 1024 bytes"]),
        ] {
            let e = read_profile(&file("bad.csv", text)).unwrap_err();
            for n in needles {
                assert!(e.contains(n), "{text:?}: {e}");
            }
            assert!(!e.contains('\n'), "{e}");
        }
    }
}
