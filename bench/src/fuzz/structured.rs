//! Structured generation: a real file parsed into a TOML tree, then edited as a tree (a value
//! set to a generated one, a key removed, added or renamed, roles added and rewired, stages
//! reordered) and written back. Every input parses as TOML, so it reaches the validators.

use proptest::prelude::*;
use proptest::sample::Index;
use toml::{Table, Value};

/// Names the generator draws keys, roles, services and topics from (the seed's own are added).
#[derive(Debug, Clone, Default)]
pub struct Pools {
    /// Key names (every key of the seeds, and some no schema has).
    pub keys: Vec<String>,
    /// Strings for string values: service, role and topic names, wait strategies, unicode.
    pub strings: Vec<String>,
}

impl Pools {
    /// Pools from the seeds' keys and strings, plus `extra` strings (registry names).
    #[must_use]
    pub fn from_seeds(seeds: &[String], extra: &[&str]) -> Self {
        let mut keys = vec![
            "x".to_string(),
            String::new(),
            "✈".to_string(),
            "scheduler".to_string(),
            "recorder".to_string(),
        ];
        let mut strings: Vec<String> = [
            "",
            "spin",
            "block",
            "hybrid",
            "futex",
            "stop",
            "restart",
            "scheduler",
            "recorder",
            "ü✈\u{202e}名",
            "a/b/../../c",
            "/",
            "nope",
        ]
        .iter()
        .map(|s| (*s).to_string())
        .collect();
        strings.extend(extra.iter().map(|s| (*s).to_string()));
        for seed in seeds {
            if let Ok(t) = seed.parse::<Table>() {
                collect(&Value::Table(t), &mut keys, &mut strings);
            }
        }
        keys.sort();
        keys.dedup();
        strings.sort();
        strings.dedup();
        Self { keys, strings }
    }
}

fn collect(v: &Value, keys: &mut Vec<String>, strings: &mut Vec<String>) {
    match v {
        Value::Table(t) => {
            for (k, v) in t {
                keys.push(k.clone());
                collect(v, keys, strings);
            }
        }
        Value::Array(a) => a.iter().for_each(|v| collect(v, keys, strings)),
        Value::String(s) => strings.push(s.clone()),
        _ => {}
    }
}

/// A generated value; strings and keys index the [`Pools`].
#[derive(Debug, Clone)]
pub enum Gen {
    /// Any float, NaN, infinities and subnormals included.
    Float(f64),
    /// A float of the magnitude data files hold.
    Plain(f64),
    /// Any integer.
    Int(i64),
    /// A small integer (counts, CPUs, cases).
    Small(i64),
    /// A boolean.
    Bool(bool),
    /// A string of the pool.
    Str(Index),
    /// An array of values.
    Array(Vec<Gen>),
    /// A table of pool keys.
    Table(Vec<(Index, Gen)>),
}

/// Any generated value, nested at most two levels.
pub fn gen_value() -> impl Strategy<Value = Gen> {
    let leaf = prop_oneof![
        3 => any::<f64>().prop_map(Gen::Float),
        3 => (-1e4..1e4f64).prop_map(Gen::Plain),
        1 => any::<i64>().prop_map(Gen::Int),
        2 => (-3i64..10).prop_map(Gen::Small),
        1 => any::<bool>().prop_map(Gen::Bool),
        3 => any::<Index>().prop_map(Gen::Str),
    ];
    leaf.prop_recursive(2, 12, 4, |inner| {
        prop_oneof![
            proptest::collection::vec(inner.clone(), 0..4).prop_map(Gen::Array),
            proptest::collection::vec((any::<Index>(), inner), 0..4).prop_map(Gen::Table),
        ]
    })
}

impl Gen {
    fn to_value(&self, pools: &Pools) -> Value {
        match self {
            Self::Float(f) | Self::Plain(f) => Value::Float(*f),
            Self::Int(i) | Self::Small(i) => Value::Integer(*i),
            Self::Bool(b) => Value::Boolean(*b),
            Self::Str(i) => Value::String(pick(&pools.strings, i)),
            Self::Array(a) => Value::Array(a.iter().map(|g| g.to_value(pools)).collect()),
            Self::Table(t) => Value::Table(
                t.iter()
                    .map(|(k, g)| (pick(&pools.keys, k), g.to_value(pools)))
                    .collect(),
            ),
        }
    }
}

fn pick(pool: &[String], i: &Index) -> String {
    if pool.is_empty() {
        String::new()
    } else {
        i.get(pool).clone()
    }
}

/// One edit of the tree.
#[derive(Debug, Clone)]
pub enum Edit {
    /// Set a node (leaf or table) to a generated value.
    Set {
        /// Which node, of all nodes in document order.
        at: Index,
        /// The value.
        value: Gen,
    },
    /// Set a float leaf to a generated float (the numbers data files are made of).
    SetFloat {
        /// Which float leaf.
        at: Index,
        /// The value.
        value: f64,
    },
    /// Remove a node.
    Remove {
        /// Which.
        at: Index,
    },
    /// Add a pool key with a generated value to a table.
    Add {
        /// Which table.
        table: Index,
        /// Key.
        key: Index,
        /// Value.
        value: Gen,
    },
    /// Rename a key (a role, a section, a field) to a pool key.
    Rename {
        /// Which node.
        at: Index,
        /// New name.
        key: Index,
    },
    /// Copy a table entry under another pool key of the same table (a new role).
    Copy {
        /// Which node.
        at: Index,
        /// New name.
        key: Index,
    },
    /// Replace `schedule.stages` by stages of the document's role names.
    Restage {
        /// Stages of role indices.
        stages: Vec<Vec<Index>>,
    },
    /// Give a role other topics to read and write (strings of the pool).
    Rewire {
        /// Which role.
        role: Index,
        /// Topics read.
        reads: Vec<Index>,
        /// Topic written.
        writes: Index,
    },
}

/// Any edit.
pub fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        4 => (any::<Index>(), gen_value()).prop_map(|(at, value)| Edit::Set { at, value }),
        6 => (any::<Index>(), prop_oneof![any::<f64>(), -1e6..1e6f64, Just(-0.0), Just(f64::NAN), Just(1e308)])
            .prop_map(|(at, value)| Edit::SetFloat { at, value }),
        2 => any::<Index>().prop_map(|at| Edit::Remove { at }),
        2 => (any::<Index>(), any::<Index>(), gen_value())
            .prop_map(|(table, key, value)| Edit::Add { table, key, value }),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(at, key)| Edit::Rename { at, key }),
        2 => (any::<Index>(), any::<Index>()).prop_map(|(at, key)| Edit::Copy { at, key }),
        2 => proptest::collection::vec(proptest::collection::vec(any::<Index>(), 0..4), 0..5)
            .prop_map(|stages| Edit::Restage { stages }),
        2 => (any::<Index>(), proptest::collection::vec(any::<Index>(), 0..4), any::<Index>())
            .prop_map(|(role, reads, writes)| Edit::Rewire { role, reads, writes }),
    ]
}

/// Paths of every node (document order, parents first).
fn paths(v: &Value, prefix: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    match v {
        Value::Table(t) => {
            for (k, v) in t {
                prefix.push(Seg::Key(k.clone()));
                out.push(prefix.clone());
                paths(v, prefix, out);
                prefix.pop();
            }
        }
        Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                prefix.push(Seg::Item(i));
                out.push(prefix.clone());
                paths(v, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Seg {
    Key(String),
    Item(usize),
}

fn node_mut<'a>(v: &'a mut Value, path: &[Seg]) -> Option<&'a mut Value> {
    let mut cur = v;
    for seg in path {
        cur = match (cur, seg) {
            (Value::Table(t), Seg::Key(k)) => t.get_mut(k)?,
            (Value::Array(a), Seg::Item(i)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(cur)
}

fn all_paths(doc: &Value) -> Vec<Vec<Seg>> {
    let mut out = Vec::new();
    paths(doc, &mut Vec::new(), &mut out);
    out
}

fn role_names(doc: &Value) -> Vec<String> {
    doc.get("roles")
        .and_then(Value::as_table)
        .map(|t| t.keys().cloned().collect())
        .unwrap_or_default()
}

impl Edit {
    fn apply(&self, doc: &mut Value, pools: &Pools) {
        let nodes = all_paths(doc);
        let node = |i: &Index| (!nodes.is_empty()).then(|| i.get(&nodes).clone());
        match self {
            Self::Set { at, value } => {
                if let Some(p) = node(at) {
                    if let Some(n) = node_mut(doc, &p) {
                        *n = value.to_value(pools);
                    }
                }
            }
            Self::SetFloat { at, value } => {
                let floats: Vec<&Vec<Seg>> = nodes
                    .iter()
                    .filter(|p| {
                        matches!(node_ref(doc, p), Some(Value::Float(_) | Value::Integer(_)))
                    })
                    .collect();
                if !floats.is_empty() {
                    let p = at.get(&floats).to_vec();
                    if let Some(n) = node_mut(doc, &p) {
                        *n = Value::Float(*value);
                    }
                }
            }
            Self::Remove { at } => {
                if let Some(mut p) = node(at) {
                    let last = p.pop();
                    match (node_mut(doc, &p), last) {
                        (Some(Value::Table(t)), Some(Seg::Key(k))) => {
                            t.remove(&k);
                        }
                        (Some(Value::Array(a)), Some(Seg::Item(i))) if i < a.len() => {
                            a.remove(i);
                        }
                        _ => {}
                    }
                }
            }
            Self::Add { table, key, value } => {
                let mut tables: Vec<Vec<Seg>> = vec![Vec::new()];
                tables.extend(
                    nodes
                        .iter()
                        .filter(|p| matches!(node_ref(doc, p), Some(Value::Table(_))))
                        .cloned(),
                );
                let p = table.get(&tables).clone();
                let k = pick(&pools.keys, key);
                let v = value.to_value(pools);
                if let Some(Value::Table(t)) = node_mut(doc, &p) {
                    t.insert(k, v);
                }
            }
            Self::Rename { at, key } | Self::Copy { at, key } => {
                let copy = matches!(self, Self::Copy { .. });
                if let Some(mut p) = node(at) {
                    if let (Some(Seg::Key(old)), k) = (p.pop(), pick(&pools.keys, key)) {
                        let k = if copy && k == old {
                            format!("{k}-copy")
                        } else {
                            k
                        };
                        if let Some(Value::Table(t)) = node_mut(doc, &p) {
                            let v = if copy {
                                t.get(&old).cloned()
                            } else {
                                t.remove(&old)
                            };
                            if let Some(v) = v {
                                t.insert(k, v);
                            }
                        }
                    }
                }
            }
            Self::Restage { stages } => {
                let roles = role_names(doc);
                let mut names = roles.clone();
                names.push("ghost".to_string());
                let stages: Vec<Value> = stages
                    .iter()
                    .map(|s| {
                        Value::Array(
                            s.iter()
                                .map(|i| Value::String(i.get(&names).clone()))
                                .collect(),
                        )
                    })
                    .collect();
                if let Some(Value::Table(t)) = node_mut(doc, &[Seg::Key("schedule".into())]) {
                    t.insert("stages".into(), Value::Array(stages));
                }
            }
            Self::Rewire {
                role,
                reads,
                writes,
            } => {
                let roles = role_names(doc);
                if roles.is_empty() {
                    return;
                }
                // Topics: those the document writes, and the pool's strings.
                let mut topics: Vec<String> = roles
                    .iter()
                    .filter_map(|r| {
                        doc.get("roles")?
                            .get(r)?
                            .get("writes")?
                            .as_str()
                            .map(str::to_string)
                    })
                    .collect();
                topics.push("ghost-topic".into());
                topics.extend(pools.strings.iter().take(4).cloned());
                let r = role.get(&roles).clone();
                let path = [Seg::Key("roles".into()), Seg::Key(r)];
                if let Some(Value::Table(t)) = node_mut(doc, &path) {
                    t.insert(
                        "reads".into(),
                        Value::Array(
                            reads
                                .iter()
                                .map(|i| Value::String(i.get(&topics).clone()))
                                .collect(),
                        ),
                    );
                    t.insert("writes".into(), Value::String(writes.get(&topics).clone()));
                }
            }
        }
    }
}

fn node_ref<'a>(v: &'a Value, path: &[Seg]) -> Option<&'a Value> {
    let mut cur = v;
    for seg in path {
        cur = match (cur, seg) {
            (Value::Table(t), Seg::Key(k)) => t.get(k)?,
            (Value::Array(a), Seg::Item(i)) => a.get(*i)?,
            _ => return None,
        };
    }
    Some(cur)
}

/// `seed` parsed, edited by `edits` in order and written back as TOML (`None` if the seed
/// does not parse or the edited tree cannot be written, e.g. a key path TOML cannot spell).
#[must_use]
pub fn generated(seed: &str, edits: &[Edit], pools: &Pools) -> Option<Vec<u8>> {
    let mut doc = Value::Table(seed.parse::<Table>().ok()?);
    for e in edits {
        e.apply(&mut doc, pools);
    }
    toml::to_string(&doc).ok().map(String::into_bytes)
}
