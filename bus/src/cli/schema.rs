//! `schema c|python [--scenario S]`: the application's samples for clients outside Rust, as
//! the C header or the Python ctypes module the bus generates from the field tables
//! ([`crate::base::topic::generate`]). With a scenario, its topic names map to the types
//! (`SERVICES` in Python, `<NS>_SERVICE_*` in C), as a participant of that scenario needs,
//! and the topics it declares (`[topics]`) are among the types.

use crate::app::App;
use crate::base::topic::generate::{c_header, python_module, TopicInfo};
use crate::scenario::{Overrides, Scenario};
use anyhow::Context;
use std::path::PathBuf;
use std::process::ExitCode;

/// Which generated file.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum Language {
    /// A C header (structs, type names, layout asserts).
    C,
    /// A Python module of ctypes Structures (with `type_name()` for iceoryx2's bindings).
    Python,
}

/// Arguments of `schema`.
#[derive(Debug, clap::Args)]
pub struct SchemaArgs {
    /// The language.
    #[arg(value_enum)]
    pub language: Language,
    /// A scenario whose topic names map to the types (default: the types only).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Write to this file (default: standard output).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Prints (or writes) the generated file.
pub fn run(app: &App, args: &SchemaArgs) -> anyhow::Result<ExitCode> {
    let mut topics: Vec<TopicInfo> = app.registry.topic_types().iter().map(|t| t.info).collect();
    let scenario = args
        .scenario
        .as_ref()
        .map(|p| Scenario::load(p, &app.registry, Overrides::default()))
        .transpose()?;
    // The scenario's declared topics too, once each (one may be a compiled type).
    for info in scenario.iter().flat_map(|s| s.declared_topics.values()) {
        if !topics.iter().any(|t| t.type_name == info.type_name) {
            topics.push(*info);
        }
    }
    let services: Vec<(&str, &str)> = scenario
        .iter()
        .flat_map(|s| &s.topics)
        .filter_map(|t| {
            let info = topics.iter().find(|i| i.type_name == t.type_name)?;
            Some((t.name.as_str(), info.struct_name))
        })
        .collect();
    let ns = app.namespace.as_str();
    let text = match args.language {
        Language::C => c_header(ns, &topics, &services),
        Language::Python => python_module(ns, &topics, &services),
    };
    match &args.out {
        Some(path) => {
            std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?
        }
        None => print!("{text}"),
    }
    Ok(ExitCode::SUCCESS)
}
