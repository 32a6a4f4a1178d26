//! `cargo xtask reproduce [--check]`: regenerates every result of the thesis that ridehold
//! computes into `docs/results/`, from the library crates only (no numerics here).
//!
//! With `--check` it writes into a temporary folder and fails on any difference from what is
//! committed, so CI catches stale results.

mod beyond;
mod chapter5;
mod figures;
mod full_car;
mod heat_map;
mod iso;
mod maps;
mod plot;
mod report;
mod vehicles;

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};

/// One generated file: its name under `docs/results/` and its contents.
pub struct Artifact {
    /// File name.
    pub name: String,
    /// Contents: text, or a PNG's bytes.
    pub contents: Vec<u8>,
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("reproduce") => {
            let check = match args.get(1).map(String::as_str) {
                None => false,
                Some("--check") => true,
                Some(other) => {
                    bail!("unknown option {other:?}; usage: cargo xtask reproduce [--check]")
                }
            };
            reproduce(check)
        }
        _ => bail!("usage: cargo xtask reproduce [--check]"),
    }
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Every SVG of `artifacts` rendered to PNG ([`ridehold_plot::png`]), named alike.
fn pngs(artifacts: &[Artifact]) -> Result<Vec<Artifact>> {
    artifacts
        .iter()
        .filter(|a| a.name.ends_with(".svg"))
        .map(|a| {
            let svg = std::str::from_utf8(&a.contents).context("an SVG in UTF-8")?;
            Ok(Artifact {
                name: a.name.replace(".svg", ".png"),
                contents: ridehold_plot::png(svg)
                    .map_err(|e| anyhow::anyhow!("{}: {}", a.name, e.0))?,
            })
        })
        .collect()
}

fn reproduce(check: bool) -> Result<()> {
    let start = Instant::now();
    println!("reproduce: speed sweeps and optima shared by several results");
    let shared = vehicles::Shared::compute().context("while computing the shared studies")?;
    println!("reproduce: maps and speed studies");
    let (maps, notes) = maps::all(&shared).context("while drawing the maps")?;
    let (figures, facts) = figures::all(&shared).context("while drawing the figures")?;
    let mut artifacts = report::all(&maps::report(&notes), &shared, &facts)?;
    artifacts.extend(figures);
    artifacts.extend(maps);
    println!("reproduce: beyond the thesis");
    artifacts.extend(beyond::all().context("while computing the results beyond the thesis")?);
    println!("reproduce: every figure as a PNG too");
    artifacts.extend(pngs(&artifacts)?);
    let results = root().join("docs/results");
    if check {
        let tmp = std::env::temp_dir().join(format!("ridehold-reproduce-{}", std::process::id()));
        std::fs::create_dir_all(&tmp)?;
        let mut stale = Vec::new();
        // the PNGs are renders of the SVGs checked here (rendered above, so every figure is
        // shown to render), not committed: docs/results/*.png is ignored by git
        for a in artifacts.iter().filter(|a| !a.name.ends_with(".png")) {
            std::fs::write(tmp.join(&a.name), &a.contents)?;
            let committed = std::fs::read(results.join(&a.name)).unwrap_or_default();
            if committed != a.contents {
                stale.push(a.name.clone());
            }
        }
        if !stale.is_empty() {
            bail!(
                "docs/results is stale ({}); regenerated copies are in {}; run `cargo xtask reproduce` and commit",
                stale.join(", "),
                tmp.display()
            );
        }
        let pngs = artifacts
            .iter()
            .filter(|a| a.name.ends_with(".png"))
            .count();
        println!(
            "reproduce --check: {} files up to date, {pngs} figures rendered to PNG ({:.2} s)",
            artifacts.len() - pngs,
            start.elapsed().as_secs_f64()
        );
    } else {
        std::fs::create_dir_all(&results).context("creating docs/results")?;
        for (i, a) in artifacts.iter().enumerate() {
            std::fs::write(results.join(&a.name), &a.contents)
                .with_context(|| format!("writing {}", a.name))?;
            println!("[{}/{}] docs/results/{}", i + 1, artifacts.len(), a.name);
        }
        println!(
            "reproduce: wrote {} files in {:.2} s",
            artifacts.len(),
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
