//! Adds the scene channels to a finished record: `record/run.mcap` is written again (to a
//! temporary file, then renamed over it) with every channel, message, metadata record and
//! attachment it had, and the scene's channels ([`super`]) interleaved by log time, each scene
//! message of step k after the record's messages of step k. The same record gives the same
//! bytes; the record's own topics read back unchanged (their CSV export is the same).

use super::messages::{aircraft_update, step_transforms, wake_update};
use super::outline::Outline;
use anyhow::{bail, Context, Result};
use foxglove::messages::{FrameTransform, SceneUpdate};
use foxglove::Encode;
use lockstep::record::mcap::{McapOptions, McapWriter};
use lockstep::record::{log_time_ns, record_path, RecordFile};
use lockstep::step::recorder::{CHUNK_SIZE, ZSTD_LEVEL};
use refuel_receiver::params::ReceiverParams;
use refuel_receiver::reference::ReferenceParams;
use refuel_wake::WakeParams;
use std::io::Write;
use std::path::Path;

/// The scene's channels: topic and schema (as [`super`] lists them).
pub const SCENE_TOPICS: [&str; 5] = [
    "/tf/tanker",
    "/tf/receiver",
    "/tf/contact",
    "/scene/aircraft",
    "/scene/wake",
];
/// Period of the wake's scene updates, s.
pub const WAKE_PERIOD_S: f64 = 0.1;

/// One scene message: log time, scene channel (index in [`SCENE_TOPICS`]), step, payload.
type SceneMessage = (u64, usize, u32, Vec<u8>);

fn encoded<T: Encode>(m: &T) -> Vec<u8> {
    let mut buf = Vec::with_capacity(m.encoded_len().unwrap_or(256));
    m.encode(&mut buf).expect("a Vec grows to any message");
    buf
}

/// The contact point of the run's reference (its scenario's `roles.reference.params.receiver.
/// contact_bt_m`, else the default of `data/aircraft/ice.toml`).
fn contact_point(scenario: Option<&str>) -> Result<[f64; 3]> {
    let default = ReferenceParams::default().contact_bt_m;
    let Some(text) = scenario else {
        return Ok(default);
    };
    let v: toml::Value = toml::from_str(text).context("the record's scenario.toml")?;
    let Some(c) = v
        .get("roles")
        .and_then(|r| r.get("reference"))
        .and_then(|r| r.get("params"))
        .and_then(|p| p.get("receiver"))
        .and_then(|r| r.get("contact_bt_m"))
    else {
        return Ok(default);
    };
    let xs: Vec<f64> = c
        .as_array()
        .map(|a| a.iter().filter_map(toml::Value::as_float).collect())
        .unwrap_or_default();
    xs.try_into().map_err(|_| {
        anyhow::anyhow!("the record's scenario: `contact_bt_m` = {c} is not three numbers")
    })
}

/// The scene messages of the record `rec`, in log-time order; `None` when the record has no
/// `tanker-state` and `receiver-state` topics (not a run of the two aircraft).
fn scene_messages(rec: &RecordFile) -> Result<Option<Vec<SceneMessage>>> {
    let topics = ["tanker-state", "receiver-state"];
    if topics.iter().any(|t| rec.channel(t).is_err()) {
        return Ok(None);
    }
    let dt_s = rec.dt_s()?;
    let cols = rec.columns_of(&topics)?;
    let (ts, rs) = (&cols[0], &cols[1]);
    let col = |c: &lockstep::record::Columns, name: &str| -> Result<Vec<f64>> {
        let i = c
            .names
            .iter()
            .position(|n| n == name)
            .with_context(|| format!("the record has no column `{name}`"))?;
        Ok(c.data[i].clone())
    };
    let tri = |c: &lockstep::record::Columns, name: &str| -> Result<[Vec<f64>; 3]> {
        Ok([
            col(c, &format!("{name}_0"))?,
            col(c, &format!("{name}_1"))?,
            col(c, &format!("{name}_2"))?,
        ])
    };
    let (t_step, pos, euler) = (
        col(ts, "step")?,
        tri(ts, "pos_i_m")?,
        tri(ts, "euler_bt_i_rad")?,
    );
    let (alpha, beta) = (col(ts, "alpha_rad")?, col(ts, "beta_rad")?);
    let (r_step, xi, rel) = (
        col(rs, "step")?,
        tri(rs, "xi_bt_m")?,
        tri(rs, "euler_br_bt_rad")?,
    );
    let contact = contact_point(rec.scenario())?;
    let (tanker, receiver) = (Outline::tanker()?, Outline::receiver()?);
    let connect_radius_m = ReceiverParams::load_default()?.fuel.connect_radius_m;
    let wake = WakeParams::project_default();
    let wake_every = ((WAKE_PERIOD_S / dt_s).round() as u64).max(1);
    let n = t_step.len().min(r_step.len());
    let mut out: Vec<SceneMessage> = Vec::with_capacity(3 * n + n / wake_every as usize + 2);
    let at = |v: &[Vec<f64>; 3], i: usize| [v[0][i], v[1][i], v[2][i]];
    for i in 0..n {
        if t_step[i] != r_step[i] {
            bail!(
                "tanker-state row {i} is step {}, receiver-state's is {}",
                t_step[i],
                r_step[i]
            );
        }
        let k = t_step[i] as u64;
        let t = log_time_ns(k, dt_s);
        let tf: [FrameTransform; 3] = step_transforms(
            t,
            at(&pos, i),
            at(&euler, i),
            at(&xi, i),
            at(&rel, i),
            contact,
        );
        for (c, m) in tf.iter().enumerate() {
            out.push((t, c, k as u32, encoded(m)));
        }
        if k == 0 {
            let u: SceneUpdate = aircraft_update(&tanker, &receiver, connect_radius_m, t);
            out.push((t, 3, 0, encoded(&u)));
        }
        if k.is_multiple_of(wake_every) {
            out.push((
                t,
                4,
                k as u32,
                encoded(&wake_update(&wake, alpha[i], beta[i], t)),
            ));
        }
    }
    Ok(Some(out))
}

/// The schema (name, encoding, FileDescriptorSet) of scene channel `c`.
fn scene_schema(c: usize) -> foxglove::Schema {
    let schema = if c < 3 {
        FrameTransform::get_schema()
    } else {
        SceneUpdate::get_schema()
    };
    schema.expect("Foxglove's schemas are known")
}

/// Rewrites the record of the run in `run_dir` with the scene channels added; returns the
/// number of scene messages written, or `None` for a record without the two aircraft's
/// states (left as it is). A record that has scene channels already gets them anew.
pub fn add_scene_to_record(run_dir: &Path) -> Result<Option<usize>> {
    let path = record_path(run_dir);
    let rec = RecordFile::open(&path)?;
    let Some(scene) = scene_messages(&rec)? else {
        return Ok(None);
    };
    drop(rec);
    let bytes = std::fs::read(&path).with_context(|| format!("reading {}", path.display()))?;
    let mcap_err = |e: mcap::McapError| anyhow::anyhow!("{}: {e}", path.display());
    let tmp = path.with_extension("mcap.scene");
    let file =
        std::fs::File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
    let mut profile = String::new();
    let mut library = String::new();
    let mut schemas = std::collections::BTreeMap::new();
    let mut head: Vec<mcap::records::Record<'_>> = Vec::new();
    for r in mcap::read::LinearReader::new(&bytes).map_err(mcap_err)? {
        match r.map_err(mcap_err)? {
            mcap::records::Record::Header(h) => (profile, library) = (h.profile, h.library),
            mcap::records::Record::DataEnd(_) => break,
            mcap::records::Record::Schema { header, data } => {
                schemas.insert(header.id, (header, data));
            }
            r @ (mcap::records::Record::Channel(_)
            | mcap::records::Record::Metadata(_)
            | mcap::records::Record::Attachment { .. }) => head.push(r),
            _ => {}
        }
    }
    let max_original = mcap::MessageStream::new(&bytes)
        .map_err(mcap_err)?
        .map(|m| m.map(|m| m.data.len()))
        .try_fold(0, |a, l| l.map(|l| a.max(l)))
        .map_err(mcap_err)?;
    let max_scene = scene.iter().map(|m| m.3.len()).max().unwrap_or(0);
    let opts = McapOptions {
        chunk_size: CHUNK_SIZE,
        zstd_level: ZSTD_LEVEL,
        max_message: max_original.max(max_scene),
        expected_bytes: 3 * bytes.len() as u64,
    };
    let write_err = |e: std::io::Error| anyhow::anyhow!("writing {}: {e}", tmp.display());
    let mut w = McapWriter::new(
        std::io::BufWriter::with_capacity(1 << 16, file),
        &profile,
        &library,
        opts,
    )
    .map_err(write_err)?;
    // Metadata and attachments first (as the recorder writes them), then the record's own
    // schemas and channels (scene channels of an earlier pass left out), then the scene's.
    let mut ids = std::collections::BTreeMap::new();
    let mut schema_ids = std::collections::BTreeMap::new();
    for r in &head {
        match r {
            mcap::records::Record::Metadata(m) => {
                let e: Vec<(&str, &str)> = m
                    .metadata
                    .iter()
                    .map(|(k, v)| (k.as_str(), v.as_str()))
                    .collect();
                w.add_metadata(&m.name, &e).map_err(write_err)?;
            }
            mcap::records::Record::Attachment { header, data, .. } => {
                w.add_attachment(&header.name, &header.media_type, data)
                    .map_err(write_err)?;
            }
            _ => {}
        }
    }
    for r in &head {
        let mcap::records::Record::Channel(c) = r else {
            continue;
        };
        if SCENE_TOPICS.contains(&c.topic.as_str()) {
            continue;
        }
        let (sh, data) = schemas
            .get(&c.schema_id)
            .with_context(|| format!("{}: channel `{}` has no schema", path.display(), c.topic))?;
        let sid = match schema_ids.get(&c.schema_id) {
            Some(&s) => s,
            None => {
                let s = w
                    .add_schema(&sh.name, &sh.encoding, data)
                    .map_err(write_err)?;
                schema_ids.insert(c.schema_id, s);
                s
            }
        };
        let meta: Vec<(&str, &str)> = c
            .metadata
            .iter()
            .map(|(k, v)| (k.as_str(), v.as_str()))
            .collect();
        let id = w
            .add_channel(sid, &c.topic, &c.message_encoding, &meta, 64)
            .map_err(write_err)?;
        ids.insert(c.id, id);
    }
    let mut scene_ids = Vec::new();
    let mut scene_schema_ids: Vec<(String, u16)> = Vec::new();
    for (c, topic) in SCENE_TOPICS.iter().enumerate() {
        let s = scene_schema(c);
        let sid = match scene_schema_ids.iter().find(|(n, _)| *n == s.name) {
            Some((_, id)) => *id,
            None => {
                let id = w
                    .add_schema(&s.name, &s.encoding, &s.data)
                    .map_err(write_err)?;
                scene_schema_ids.push((s.name.clone(), id));
                id
            }
        };
        scene_ids.push(
            w.add_channel(sid, topic, "protobuf", &[], 128)
                .map_err(write_err)?,
        );
    }
    let mut next = scene.iter().peekable();
    let put = |w: &mut McapWriter<_>, ch: u16, seq: u32, t: u64, data: &[u8]| -> Result<()> {
        w.begin_message(ch, seq, t, t, data.len())
            .copy_from_slice(data);
        w.commit_message().map_err(write_err)
    };
    for m in mcap::MessageStream::new(&bytes).map_err(mcap_err)? {
        let m = m.map_err(mcap_err)?;
        let Some(&ch) = ids.get(&m.channel.id) else {
            continue;
        };
        while let Some((t, c, k, data)) = next.next_if(|s| s.0 < m.log_time) {
            put(&mut w, scene_ids[*c], *k, *t, data)?;
        }
        w.begin_message(ch, m.sequence, m.log_time, m.publish_time, m.data.len())
            .copy_from_slice(&m.data);
        w.commit_message().map_err(write_err)?;
    }
    for (t, c, k, data) in next {
        put(&mut w, scene_ids[*c], *k, *t, data)?;
    }
    w.finish().map_err(write_err)?;
    w.get_mut().flush().map_err(write_err)?;
    drop(w);
    std::fs::rename(&tmp, &path)
        .with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))?;
    Ok(Some(scene.len()))
}
