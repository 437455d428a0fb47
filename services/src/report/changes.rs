//! What changed live during a run (issue 16): every swap, shadow, promotion, restart and
//! refused candidate, read back from the run's `manifest.json` (its `events`, the `epochs`
//! with their parameters, and the scenario's `roles`), with the parameters that changed and
//! the command jump at the step the new process took over; and which receiver-controller
//! configuration was live when, read from the record.

use super::columns::Columns;
use anyhow::{Context, Result};
use refuel_receiver::design::Allocation;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// One role event of the run.
#[derive(Debug, Clone, PartialEq)]
pub struct RoleChange {
    /// `swap`, `restart`, `refused`, `shadow`, `shadow-ended` or `promote`.
    pub kind: String,
    /// The role.
    pub role: String,
    /// The topic the role writes (from the manifest), if known.
    pub topic: Option<String>,
    /// The step boundary: the new process runs this step first.
    pub step: u64,
    /// Virtual time of that step, s (t = k dt).
    pub t_s: f64,
    /// Epoch and pid bound before.
    pub old: (u32, u64),
    /// Epoch and pid of the new process.
    pub new: (u32, u64),
    /// The parameters that differ, `key old -> new` (empty: none).
    pub changed: Vec<String>,
    /// The event's reason (the refusal message, what died, the request).
    pub reason: String,
    /// The command jump at the step on the role's active inputs, if the role writes
    /// commands and the new process drives them from that step.
    pub jump: Option<CommandJump>,
}

/// The largest change of a command between the step before an event and the step of it.
#[derive(Debug, Clone, PartialEq)]
pub struct CommandJump {
    /// The largest deflection jump: (input name, |u(k) - u(k-1)| in deg).
    pub deflection_deg: (String, f64),
    /// The throttle jump |u(k) - u(k-1)| (fraction of full throttle).
    pub throttle: f64,
    /// The largest jump of a deflection the new controller holds at its trim (an allocation
    /// case's held inputs), deg; None if it moves every input.
    pub held_deg: Option<(String, f64)>,
}

impl RoleChange {
    /// True if the role is bound to the new process from the event's step on.
    #[must_use]
    pub fn binds(&self) -> bool {
        matches!(self.kind.as_str(), "swap" | "restart" | "promote")
    }

    /// `key old -> new, ...`, or what else distinguishes the two processes.
    #[must_use]
    pub fn from_to(&self) -> String {
        if !self.changed.is_empty() {
            return self.changed.join(", ");
        }
        match self.kind.as_str() {
            "restart" => "same parameters (restarted after a crash)".into(),
            "shadow-ended" => "the shadow ended".into(),
            _ => "same parameters".into(),
        }
    }

    /// The jump column of the summary's table.
    #[must_use]
    pub fn jump_text(&self) -> String {
        match (&self.jump, self.kind.as_str()) {
            (Some(j), _) => format!(
                "{} {:.4} deg, throttle {:.5}{}",
                j.deflection_deg.0,
                j.deflection_deg.1,
                j.throttle,
                j.held_deg.as_ref().map_or(String::new(), |(n, d)| format!(
                    " (held at trim from this step: {n} {d:.4} deg)"
                ))
            ),
            (None, "shadow") => "none: a shadow's commands are not applied (`shadow/`)".into(),
            (None, "refused") => "none: the old process kept the role".into(),
            (None, "shadow-ended") => "none".into(),
            (None, _) => "-".into(),
        }
    }

    /// One line for the console: `receiver-control promote at 65.4 s (allocation 1 -> 3)`.
    #[must_use]
    pub fn console(&self) -> String {
        let jump = self.jump.as_ref().map_or(String::new(), |j| {
            format!(
                ", jump {} {:.4} deg",
                j.deflection_deg.0, j.deflection_deg.1
            )
        });
        format!(
            "{} {} at {:.2} s ({}{jump})",
            self.role,
            self.kind,
            self.t_s,
            self.from_to()
        )
    }
}

/// A JSON value as written in a scenario (`3`, `"tanker-motion"`, `[1.0, 2.0]`).
fn show(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// The parameters of `to` that differ from `from` (dotted keys for tables), `key a -> b`.
fn diff(prefix: &str, from: &serde_json::Value, to: &serde_json::Value, out: &mut Vec<String>) {
    use serde_json::Value;
    match (from, to) {
        (Value::Object(a), Value::Object(b)) => {
            let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
            for k in keys {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                match (a.get(k), b.get(k)) {
                    (Some(x), Some(y)) => diff(&key, x, y, out),
                    (Some(x), None) => out.push(format!("{key} {} -> (default)", show(x))),
                    (None, Some(y)) => out.push(format!("{key} (default) -> {}", show(y))),
                    (None, None) => {}
                }
            }
        }
        (a, b) if a != b => out.push(format!("{prefix} {} -> {}", show(a), show(b))),
        _ => {}
    }
}

/// What serves a role in one epoch: its parameters and its foreign command or binary.
#[derive(Debug, Clone, Default)]
struct Served {
    params: serde_json::Value,
    exec: serde_json::Value,
    exe: serde_json::Value,
}

/// The command columns of the topics whose role is a controller: the deflections (rad) with
/// their names, and the throttle column.
fn command_columns(topic: &str) -> Option<(Vec<(&'static str, &'static str)>, &'static str)> {
    match topic {
        "receiver-control" => Some((
            vec![
                ("deflection_cmd_rad_0", "elevon"),
                ("deflection_cmd_rad_1", "pitch flap"),
                ("deflection_cmd_rad_2", "clamshell"),
                ("deflection_cmd_rad_3", "delta_y"),
                ("deflection_cmd_rad_4", "delta_z"),
            ],
            "throttle_cmd",
        )),
        "tanker-control" => Some((
            vec![
                ("aileron_rad", "aileron"),
                ("elevator_rad", "elevator"),
                ("rudder_rad", "rudder"),
            ],
            "throttle",
        )),
        _ => None,
    }
}

/// The jump of the commands of `topic` at step `k` (row k against row k - 1), over the
/// inputs the controller of row k may move (for the receiver: its allocation's active ones).
fn jump_at(record_dir: &Path, topic: &str, k: usize) -> Result<Option<CommandJump>> {
    let Some((deflections, throttle)) = command_columns(topic) else {
        return Ok(None);
    };
    let c = Columns::read(record_dir, topic)?;
    if k == 0 || k >= c.len() {
        return Ok(None);
    }
    let active: Vec<usize> = match c.col("allocation") {
        Ok(a) => Allocation::from_number(a[k] as u8)
            .map(|case| case.active_inputs().to_vec())
            .unwrap_or_else(|_| (0..deflections.len()).collect()),
        Err(_) => (0..deflections.len()).collect(),
    };
    let mut best = (String::from("none"), 0.0f64);
    let mut held: Option<(String, f64)> = None;
    for (i, (col, name)) in deflections.iter().enumerate() {
        let v = c.col(col)?;
        let d = (v[k] - v[k - 1]).abs().to_degrees();
        if !active.contains(&i) {
            if held.as_ref().is_none_or(|h| d > h.1) {
                held = Some(((*name).to_string(), d));
            }
            continue;
        }
        if d > best.1 || best.0 == "none" {
            best = ((*name).to_string(), d);
        }
    }
    let t = c.col(throttle)?;
    Ok(Some(CommandJump {
        deflection_deg: best,
        throttle: (t[k] - t[k - 1]).abs(),
        held_deg: held,
    }))
}

/// The role events of the run in `dir` (from `manifest.json`; none if it has no manifest
/// or no events), oldest first, with the parameter changes and command jumps.
pub fn role_changes(dir: &Path, dt_s: f64) -> Result<Vec<RoleChange>> {
    let path = dir.join("manifest.json");
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok(Vec::new());
    };
    let m: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
    let empty = Vec::new();
    let events = m["events"].as_array().unwrap_or(&empty);
    if events.is_empty() {
        return Ok(Vec::new());
    }
    // (role, epoch) -> what served it; epoch 0 is the scenario's.
    let mut served: BTreeMap<(String, u64), Served> = BTreeMap::new();
    if let Some(roles) = m["roles"].as_object() {
        for (role, r) in roles {
            served.insert(
                (role.clone(), 0),
                Served {
                    params: r["params"].clone(),
                    exec: r["exec"].clone(),
                    exe: serde_json::Value::Null,
                },
            );
        }
    }
    for e in m["epochs"].as_array().unwrap_or(&empty) {
        let (Some(role), Some(epoch)) = (e["role"].as_str(), e["epoch"].as_u64()) else {
            continue;
        };
        served.insert(
            (role.to_string(), epoch),
            Served {
                params: e["params"].clone(),
                exec: e["exec"].clone(),
                exe: e["exe"].clone(),
            },
        );
    }
    let topic_of: BTreeMap<String, String> = m["topics"]
        .as_array()
        .unwrap_or(&empty)
        .iter()
        .filter_map(|t| {
            Some((
                t["writer"].as_str()?.to_string(),
                t["name"].as_str()?.to_string(),
            ))
        })
        .collect();
    let record = dir.join("record");
    let mut out = Vec::new();
    for e in events {
        let role = e["role"].as_str().unwrap_or("?").to_string();
        let kind = e["kind"].as_str().unwrap_or("?").to_string();
        let step = e["step"].as_u64().unwrap_or(0);
        let old = (
            e["old_epoch"].as_u64().unwrap_or(0),
            e["old_pid"].as_u64().unwrap_or(0),
        );
        let new = (
            e["new_epoch"].as_u64().unwrap_or(0),
            e["new_pid"].as_u64().unwrap_or(0),
        );
        let mut changed = Vec::new();
        let a = served
            .get(&(role.clone(), old.0))
            .cloned()
            .unwrap_or_default();
        if let Some(b) = served.get(&(role.clone(), new.0)) {
            diff("", &a.params, &b.params, &mut changed);
            if a.exec != b.exec {
                let cmd = |v: &serde_json::Value| {
                    v.as_array().map_or("the Rust service".to_string(), |a| {
                        format!("`{}`", a.iter().map(show).collect::<Vec<_>>().join(" "))
                    })
                };
                changed.push(format!("exec {} -> {}", cmd(&a.exec), cmd(&b.exec)));
            }
            if !b.exe.is_null() && a.exe != b.exe {
                changed.push(format!("binary -> {}", show(&b.exe)));
            }
        }
        let binds = matches!(kind.as_str(), "swap" | "restart" | "promote");
        let jump = match (binds, topic_of.get(&role)) {
            (true, Some(topic)) => jump_at(&record, topic, step as usize)?,
            _ => None,
        };
        out.push(RoleChange {
            topic: topic_of.get(&role).cloned(),
            kind,
            role,
            step,
            t_s: step as f64 * dt_s,
            old: (u32::try_from(old.0).unwrap_or(u32::MAX), old.1),
            new: (u32::try_from(new.0).unwrap_or(u32::MAX), new.1),
            changed,
            reason: e["reason"].as_str().unwrap_or("").to_string(),
            jump,
        });
    }
    Ok(out)
}

/// The receiver controller's configuration over one stretch of the run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConfigSegment {
    /// First step of the stretch.
    pub from_step: usize,
    /// Allocation case (the record's `allocation` column).
    pub allocation: u32,
    /// Feedforward mode (0 none, 1 tanker-motion), where the record says.
    pub feedforward: Option<u32>,
    /// Other parameters a live change set (`key value`, from the run's events), in effect
    /// over the stretch.
    pub other: BTreeMap<String, String>,
}

/// The name of a feedforward mode number as the record writes it.
#[must_use]
pub fn feedforward_name(code: u32) -> &'static str {
    match code {
        0 => "none",
        1 => "tanker-motion",
        _ => "unknown",
    }
}

/// Which receiver-controller configuration was live when: one segment per change of the
/// record's `allocation` (and `feedforward`) columns, the first from step 0.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConfigTimeline {
    /// The segments, in order.
    pub segments: Vec<ConfigSegment>,
    /// Step length, s (for the times).
    dt_bits: u64,
}

impl ConfigTimeline {
    /// From the `receiver-control` columns of a record (`n` rows).
    pub fn from_record(rc: &Columns, n: usize, dt_s: f64) -> Result<Self> {
        let alloc = rc.col("allocation")?;
        let ff = rc.col("feedforward").ok();
        let mut segments: Vec<ConfigSegment> = Vec::new();
        for k in 0..n.min(alloc.len()) {
            let seg = ConfigSegment {
                from_step: k,
                allocation: alloc[k] as u32,
                feedforward: ff.map(|f| f[k] as u32),
                other: BTreeMap::new(),
            };
            match segments.last() {
                Some(s) if s.allocation == seg.allocation && s.feedforward == seg.feedforward => {}
                _ => segments.push(seg),
            }
        }
        Ok(Self {
            segments,
            dt_bits: dt_s.to_bits(),
        })
    }

    fn dt_s(&self) -> f64 {
        f64::from_bits(self.dt_bits)
    }

    /// Adds the parameters other than the allocation and the feedforward (which the record
    /// carries) that the run's live changes of the receiver controller set: a stretch starts
    /// at each such change, and every stretch from it on carries the new value.
    #[must_use]
    pub fn with_changes(mut self, changes: &[RoleChange]) -> Self {
        for c in changes {
            if !c.binds() || c.topic.as_deref() != Some("receiver-control") {
                continue;
            }
            let set: Vec<(String, String)> = c
                .changed
                .iter()
                .filter_map(|item| {
                    let (key, rest) = item.split_once(' ')?;
                    let (_, new) = rest.rsplit_once(" -> ")?;
                    (key != "allocation" && key != "feedforward")
                        .then(|| (key.to_string(), new.to_string()))
                })
                .collect();
            if set.is_empty() {
                continue;
            }
            let k = usize::try_from(c.step).unwrap_or(usize::MAX);
            let Some(i) = self.segments.iter().rposition(|s| s.from_step <= k) else {
                continue;
            };
            if self.segments[i].from_step != k {
                let mut split = self.segments[i].clone();
                split.from_step = k;
                self.segments.insert(i + 1, split);
            }
            for seg in self.segments.iter_mut().filter(|s| s.from_step >= k) {
                for (key, v) in &set {
                    seg.other.insert(key.clone(), v.clone());
                }
            }
        }
        self
    }

    /// True if the configuration changed during the run.
    #[must_use]
    pub fn changed(&self) -> bool {
        self.segments.len() > 1
    }

    /// The first segment's allocation case.
    #[must_use]
    pub fn first_allocation(&self) -> u32 {
        self.segments.first().map_or(0, |s| s.allocation)
    }

    /// The segment live at step `k`.
    #[must_use]
    pub fn at(&self, k: usize) -> Option<&ConfigSegment> {
        self.segments.iter().rev().find(|s| s.from_step <= k)
    }

    /// E.g. `allocation 1 until 250.30 s, then 3` or `allocation 1, feedforward none until
    /// 230.00 s, then feedforward tanker-motion` (a feedforward other than none is always
    /// named; none only when it changes).
    #[must_use]
    pub fn describe(&self) -> String {
        let mut s = String::new();
        let named_ff = self
            .segments
            .iter()
            .any(|seg| seg.feedforward.is_some_and(|f| f != 0));
        for (i, seg) in self.segments.iter().enumerate() {
            let mut parts = Vec::new();
            let prev = i.checked_sub(1).map(|j| self.segments[j].clone());
            let prev = prev.as_ref();
            match prev {
                Some(p) if p.allocation == seg.allocation => {}
                _ => parts.push(format!("allocation {}", seg.allocation)),
            }
            if let Some(f) = seg.feedforward {
                let show = match prev {
                    None => named_ff,
                    Some(p) => p.feedforward != seg.feedforward,
                };
                if show {
                    parts.push(format!("feedforward {}", feedforward_name(f)));
                }
            }
            for (key, v) in &seg.other {
                if prev.as_ref().is_none_or(|p| p.other.get(key) != Some(v)) {
                    parts.push(format!("{key} {v}"));
                }
            }
            // A change of the allocation alone reads "then 3".
            if let (Some(p), [only]) = (&prev, parts.as_mut_slice()) {
                if p.allocation != seg.allocation {
                    *only = seg.allocation.to_string();
                }
            }
            if i > 0 {
                let _ = write!(
                    s,
                    " until {:.2} s, then ",
                    seg.from_step as f64 * self.dt_s()
                );
            }
            s.push_str(&parts.join(", "));
        }
        s
    }

    /// The segments overlapping steps `range`, as `allocation 3 (250.30 .. 378.30 s)`.
    #[must_use]
    pub fn within(&self, range: std::ops::Range<usize>) -> Vec<String> {
        let dt = self.dt_s();
        let mut out = Vec::new();
        for (i, seg) in self.segments.iter().enumerate() {
            let end = self.segments.get(i + 1).map_or(usize::MAX, |s| s.from_step);
            let (a, b) = (seg.from_step.max(range.start), end.min(range.end));
            if a >= b {
                continue;
            }
            let mut ff = seg.feedforward.map_or(String::new(), |f| {
                format!(", feedforward {}", feedforward_name(f))
            });
            for (key, v) in &seg.other {
                let _ = write!(ff, ", {key} {v}");
            }
            out.push(format!(
                "allocation {}{ff} ({:.2} .. {:.2} s)",
                seg.allocation,
                a as f64 * dt,
                (b - 1) as f64 * dt
            ));
        }
        out
    }
}

/// The summary's section on live changes (empty text without any).
#[must_use]
pub fn section(changes: &[RoleChange]) -> String {
    if changes.is_empty() {
        return String::new();
    }
    let mut s = String::from("## Live changes\n\n");
    let _ = writeln!(
        s,
        "Every swap, shadow, promotion, restart and refused candidate of the run (`manifest.json` `events`), with the parameters that changed (the process bound before against the new one) and the command jump at that step: the largest |u(k) - u(k-1)| over the inputs the new controller moves (the inputs its allocation case holds go to their trim at that step, named in brackets).\n"
    );
    let _ = writeln!(
        s,
        "| time (s) | step | role | kind | from -> to | epoch (pid) | command jump at that step |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for c in changes {
        let _ = writeln!(
            s,
            "| {:.2} | {} | {} | {} | {} | {} ({}) -> {} ({}) | {} |",
            c.t_s,
            c.step,
            c.role,
            c.kind,
            c.from_to(),
            c.old.0,
            c.old.1,
            c.new.0,
            c.new.1,
            c.jump_text()
        );
    }
    for c in changes.iter().filter(|c| c.kind == "refused") {
        let _ = writeln!(s, "\nRefused at {:.2} s: {}", c.t_s, c.reason);
    }
    s.push('\n');
    s
}

/// Vertical marks for the time-series figures: (time, label) of every change that binds or
/// starts a shadow.
#[must_use]
pub fn marks(changes: &[RoleChange]) -> Vec<(f64, String)> {
    changes
        .iter()
        .filter(|c| c.binds() || c.kind == "shadow")
        .map(|c| {
            let what = if c.changed.is_empty() {
                String::new()
            } else {
                format!(": {}", c.changed.join(", "))
            };
            (c.t_s, format!("{} {}{what}", c.role, c.kind))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameter_differences_name_key_old_and_new() {
        let a = serde_json::json!({"allocation": 1, "schedule": "envelope", "x": {"y": 2}});
        let b = serde_json::json!({"allocation": 3, "feedforward": "tanker-motion", "x": {"y": 2}});
        let mut out = Vec::new();
        diff("", &a, &b, &mut out);
        assert_eq!(
            out,
            [
                "allocation 1 -> 3",
                "feedforward (default) -> tanker-motion",
                "schedule envelope -> (default)"
            ]
        );
    }

    #[test]
    fn timeline_describes_each_change_once() {
        let dt = 0.01;
        let seg = |k, a, f| ConfigSegment {
            from_step: k,
            allocation: a,
            feedforward: f,
            other: BTreeMap::new(),
        };
        let t = ConfigTimeline {
            segments: vec![seg(0, 1, None), seg(25030, 3, None)],
            dt_bits: f64::to_bits(dt),
        };
        assert_eq!(t.describe(), "allocation 1 until 250.30 s, then 3");
        assert_eq!(
            t.within(20000..30000),
            [
                "allocation 1 (200.00 .. 250.29 s)",
                "allocation 3 (250.30 .. 299.99 s)"
            ]
        );
        let f = ConfigTimeline {
            segments: vec![seg(0, 1, Some(0)), seg(23000, 1, Some(1))],
            dt_bits: f64::to_bits(dt),
        };
        assert_eq!(
            f.describe(),
            "allocation 1, feedforward none until 230.00 s, then feedforward tanker-motion"
        );
        let plain = ConfigTimeline {
            segments: vec![seg(0, 2, Some(0))],
            dt_bits: f64::to_bits(dt),
        };
        assert_eq!(plain.describe(), "allocation 2");
        assert!(!plain.changed());
        let change = RoleChange {
            kind: "swap".into(),
            role: "receiver-control".into(),
            topic: Some("receiver-control".into()),
            step: 21943,
            t_s: 219.43,
            old: (0, 1),
            new: (1, 2),
            changed: vec!["schedule_signal (default) -> tanker-command".into()],
            reason: String::new(),
            jump: None,
        };
        let s = plain.with_changes(&[change]);
        assert_eq!(
            s.describe(),
            "allocation 2 until 219.43 s, then schedule_signal tanker-command"
        );
        assert_eq!(
            s.within(21000..22000),
            [
                "allocation 2, feedforward none (210.00 .. 219.42 s)",
                "allocation 2, feedforward none, schedule_signal tanker-command (219.43 .. 219.99 s)"
            ]
        );
    }
}
