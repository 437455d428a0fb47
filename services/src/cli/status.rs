//! `refuel status [RUN_DIR]`: prints the manifest of a run (default: the newest under `runs/`).

use anyhow::Context;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `refuel status`.
#[derive(Debug, clap::Args)]
pub struct StatusArgs {
    /// Run directory (default: the newest under `runs/`).
    pub run_dir: Option<PathBuf>,
}

/// Prints the manifest.
pub fn run(args: &StatusArgs) -> anyhow::Result<ExitCode> {
    let dir = match &args.run_dir {
        Some(d) => d.clone(),
        None => std::fs::read_dir("runs")
            .context("no run directory given and no runs/ here")?
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.join("manifest.json").exists())
            .max()
            .context("no run with a manifest.json under runs/")?,
    };
    let path = dir.join("manifest.json");
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let m: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
    println!("run       {}", dir.display());
    println!(
        "scenario  {}",
        m["scenario"]["name"].as_str().unwrap_or("?")
    );
    println!(
        "mode      {}  wait {}",
        m["mode"].as_str().unwrap_or("?"),
        m["wait"].as_str().unwrap_or("?")
    );
    println!("steps     {}  dt {} s", m["n_steps"], m["dt_s"]);
    println!("result    {}", m["result"].as_str().unwrap_or("?"));
    Ok(ExitCode::SUCCESS)
}
