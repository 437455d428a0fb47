//! The run a verb works on, spelled the same in every verb: `--run RUN`, by default the
//! newest run directory (one with a `manifest.json`) under `runs/`.

use anyhow::Context;
use std::path::PathBuf;

/// `--run RUN` of the verbs that look at a run (`status`, `top`, `logs`, `topic`, `swap`,
/// `export`, `replay`).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct RunDir {
    /// Run directory (default: the newest under `runs/` with a manifest.json).
    #[arg(long = "run", value_name = "RUN")]
    pub run: Option<PathBuf>,
}

impl RunDir {
    /// The run directory given, or the newest under `runs/`.
    pub fn resolve(&self) -> anyhow::Result<PathBuf> {
        match &self.run {
            Some(d) => Ok(d.clone()),
            None => newest_run(),
        }
    }
}

/// The newest run directory (with a manifest) under `runs/`.
pub fn newest_run() -> anyhow::Result<PathBuf> {
    std::fs::read_dir("runs")
        .context("no --run given and no runs/ here")?
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.join("manifest.json").exists())
        .max()
        .context("no --run given and no run with a manifest.json under runs/")
}

/// The process group of `role` in a run's manifest (its `groups`), if it is in one.
#[must_use]
pub fn group_of(manifest: &serde_json::Value, role: &str) -> Option<String> {
    manifest["groups"]
        .as_object()?
        .iter()
        .find_map(|(group, members)| {
            members
                .as_array()?
                .iter()
                .any(|m| m.as_str() == Some(role))
                .then(|| group.clone())
        })
}

/// The entry of topic type `type_name` in a run: the application's registry's, or a topic the
/// run's scenario declares (`<run>/pinned/scenario.toml`, the scenario as the run started;
/// the manifest's scenario path until it is pinned).
///
/// # Errors
/// Neither knows the type (the message says why, the scenario's error included).
pub fn topic_entry(
    app: &crate::app::App,
    run: &std::path::Path,
    type_name: &str,
) -> anyhow::Result<crate::app::registry::TopicEntry> {
    if let Some(entry) = app.registry.topic_type(type_name) {
        return Ok(*entry);
    }
    let mut pinned = run
        .join(crate::launcher::pinned::PINNED_DIR)
        .join("scenario.toml");
    if !pinned.exists() {
        // Not pinned yet (the launcher copies it beside the start): the scenario it started.
        let manifest: serde_json::Value = std::fs::read_to_string(run.join("manifest.json"))
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .unwrap_or_default();
        if let Some(p) = manifest["scenario"]["path"].as_str() {
            pinned = PathBuf::from(p);
        }
    }
    let scenario = crate::scenario::Scenario::load(
        &pinned,
        &app.registry,
        crate::scenario::Overrides::default(),
    )
    .map_err(|e| anyhow::anyhow!("type {type_name}: this binary's registry does not know it, and the run's scenario cannot be read: {e}"))?;
    scenario
        .declared_topics
        .values()
        .find(|t| t.type_name == type_name)
        .map(|t| crate::app::registry::TopicEntry::declared(*t))
        .with_context(|| format!("type {type_name}: this binary's registry does not know it and the run's scenario ({}) does not declare it", pinned.display()))
}
