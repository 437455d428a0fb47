//! `[topics.<name>]`: topics declared in the scenario (see [`crate::base::topic::declared`]).
//!
//! ```toml
//! [topics.vdp]
//! type = "vdp::State/v1"        # optional: default `declared::Vdp/v1`
//! doc = "Van der Pol oscillator state"
//! fields = [ { name = "x0", unit = "1" }, { name = "x1", unit = "1", doc = "derivative of x0" },
//!            { name = "n", kind = "u64" } ]   # kind: f64 (default), i64, u64, u32, bool, [f64; N]
//! ```

use crate::base::topic::declared::{declare, default_type_base, DeclareError, FieldDecl};
use crate::base::topic::generate::TopicInfo;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::ops::Range;
use toml::Spanned;

/// `[topics.<name>]` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TopicSection {
    /// Type base `<namespace>::<Name>/v<N>` (default from the topic name).
    #[serde(rename = "type")]
    pub type_base: Option<Spanned<String>>,
    /// One-line description.
    pub doc: Option<String>,
    /// The fields after the stamp, in order.
    pub fields: Spanned<Vec<Spanned<FieldSection>>>,
}

/// One entry of `fields`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldSection {
    /// Field name.
    pub name: Spanned<String>,
    /// Kind (default `f64`).
    pub kind: Option<Spanned<String>>,
    /// Unit (default `1`).
    pub unit: Option<String>,
    /// Meaning.
    pub doc: Option<String>,
}

/// A refused declaration: the span, dotted key and message of the scenario error.
pub type Refusal = (Option<Range<usize>>, String, String);

/// The tables of every declared topic, by topic name.
///
/// # Errors
/// The first declaration refused, with its span and key.
pub fn declared_topics(
    topics: &BTreeMap<String, TopicSection>,
) -> Result<BTreeMap<String, TopicInfo>, Refusal> {
    let mut out = BTreeMap::new();
    for (name, t) in topics {
        let key = format!("topics.{name}");
        let base = t
            .type_base
            .as_ref()
            .map_or_else(|| default_type_base(name), |b| b.get_ref().clone());
        let decls: Vec<FieldDecl<'_>> = t
            .fields
            .get_ref()
            .iter()
            .map(|f| {
                let f = f.get_ref();
                FieldDecl {
                    name: f.name.get_ref(),
                    kind: f.kind.as_ref().map_or("", |k| k.get_ref().as_str()),
                    unit: f.unit.as_deref().unwrap_or("1"),
                    doc: f.doc.as_deref().unwrap_or(""),
                }
            })
            .collect();
        let info = declare(&base, t.doc.as_deref().unwrap_or(""), &decls).map_err(|e| {
            let (span, key) = match &e {
                DeclareError::TypeName(_) => (
                    t.type_base.as_ref().map(Spanned::span),
                    format!("{key}.type"),
                ),
                DeclareError::NoFields => (Some(t.fields.span()), format!("{key}.fields")),
                DeclareError::Field { index, key: k, .. } => {
                    let f = t.fields.get_ref()[*index].get_ref();
                    let span = match *k {
                        "kind" => f.kind.as_ref().map_or_else(|| f.name.span(), Spanned::span),
                        _ => f.name.span(),
                    };
                    (Some(span), format!("{key}.fields[{index}].{k}"))
                }
            };
            (span, key, e.to_string())
        })?;
        out.insert(name.clone(), info);
    }
    Ok(out)
}
