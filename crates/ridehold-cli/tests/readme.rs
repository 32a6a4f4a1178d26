//! Every `ridehold ...` command in the README runs as written (from the repository root, with
//! the binary under test as `ridehold`), and the README's printed outputs are this binary's.

mod common;

use std::path::Path;
use std::process::Command;

fn readme() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../README.md")).unwrap()
}

/// The `ridehold ...` lines of the README's `sh` blocks.
fn commands() -> Vec<String> {
    let mut out = Vec::new();
    let mut in_sh = false;
    for line in readme().lines() {
        if line.starts_with("```") {
            in_sh = line == "```sh";
            continue;
        }
        if in_sh && line.starts_with("ridehold ") {
            // drop the trailing comment
            let cmd = match line.find("  #") {
                Some(i) => line[..i].trim_end(),
                None => line,
            };
            out.push(cmd.to_string());
        }
    }
    out
}

#[test]
fn every_readme_command_runs_as_written() {
    let cmds = commands();
    assert!(cmds.len() >= 10, "{cmds:?}");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = std::env::temp_dir().join(format!("ridehold-readme-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bin = env!("CARGO_BIN_EXE_ridehold");
    for cmd in cmds {
        // the README's relative paths are from the repository root; every redirection goes
        // to a scratch folder (none may write into the repository)
        // so do the files that a flag writes (`--plot FILE`, `-o FILE`)
        let writers = ["> ", "--plot ", "-o "];
        let mut shell = cmd.replacen("ridehold ", &format!("{bin} "), 1);
        for w in writers {
            shell = shell.replace(w, &format!("{w}{}/", dir.display()));
        }
        // the names it writes, to be found in the scratch folder afterwards
        let targets: Vec<&str> = writers
            .iter()
            .flat_map(|w| cmd.split(w).skip(1))
            .filter_map(|rest| rest.split_whitespace().next())
            .collect();
        let out = Command::new("sh")
            .arg("-c")
            .arg(&shell)
            .current_dir(&root)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{cmd}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        for t in targets {
            assert!(
                dir.join(t).is_file(),
                "{cmd}: {t} not in the scratch folder"
            );
        }
    }
}

/// The printed example of `optimise` in the README is what the binary prints.
#[test]
fn the_readme_outputs_are_current() {
    let text = readme();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    for (args, first) in [
        (
            vec!["eval", "examples/vehicles/table-5-2-pitch.toml"],
            "half-car-pitch on ISO 8608 class B",
        ),
        (
            vec![
                "optimise",
                "examples/vehicles/table-5-2-pitch.toml",
                "--objective",
                "road-holding",
            ],
            "road-holding optimum of half-car-pitch",
        ),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_ridehold"))
            .args(&args)
            .current_dir(&root)
            .output()
            .unwrap();
        let printed = String::from_utf8(out.stdout).unwrap();
        assert!(printed.starts_with(first));
        assert!(
            text.contains(printed.trim_end()),
            "README shows a stale output of {args:?}; now:\n{printed}"
        );
    }
}
