//! `figures/fig11_geometry_3d.png`: the formation in 3-D through the tanker's turn. Left, the
//! tanker's track in I with the formation drawn at a few instants, magnified; right, the
//! receiver's position relative to the tanker (B_T) with both aircraft to scale at the same
//! instants. The chart's axes are the viewers' ([`crate::scene::axes`]): up is -z.

use super::columns::PaperRecord;
use super::measures::RunMeasures;
use crate::scene::axes::{rotate, viewer_rotation, viewer_vector};
use crate::scene::Outline;
use anyhow::Result;
use refuel_plots::geometry3d::{side_by_side, Panel3d, Path3d};
use std::path::{Path, PathBuf};

/// The figure's file name.
pub const FILE: &str = "fig11_geometry_3d.png";
/// Instants drawn through the turn.
pub const INSTANTS: usize = 4;
/// Magnification of the formation on the track panel.
pub const MAGNIFY: f64 = 60.0;

/// A point of the viewer axes (x, y left, z up) as the chart's (x, y up, z): (x, z, y), the
/// chart's y being its vertical.
fn chart([x, y, z]: [f64; 3]) -> [f64; 3] {
    [x, z, y]
}

/// A world point (NED) as the track panel's (east, up, north): so the panel reads as a map.
fn map([n, e, d]: [f64; 3]) -> [f64; 3] {
    [e, -d, n]
}

/// The outline's edges placed by `place` (body viewer axes -> chart axes).
fn placed(
    o: &Outline,
    colour: usize,
    place: impl Fn([f64; 3]) -> [f64; 3],
) -> Vec<(usize, [[f64; 3]; 2])> {
    o.edges()
        .into_iter()
        .map(|[a, b]| (colour, [place(a), place(b)]))
        .collect()
}

fn cube(points: impl Iterator<Item = [f64; 3]>) -> ([f64; 3], f64) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for i in 0..3 {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    }
    let centre = std::array::from_fn(|i| 0.5 * (lo[i] + hi[i]));
    let span = (0..3).map(|i| hi[i] - lo[i]).fold(1.0, f64::max) * 1.1;
    (centre, span)
}

/// Writes fig11 of the run whose record is in `record_dir` into `dir`.
pub fn write(record_dir: &Path, m: &RunMeasures, label: &str, dir: &Path) -> Result<PathBuf> {
    let r = PaperRecord::read(record_dir)?;
    let n = r.n;
    let turn = m.turns_steps().unwrap_or(0..n);
    let turn = turn.start.min(n.saturating_sub(1))..turn.end.min(n);
    let tri = |c: &super::columns::Columns, name: &str| -> Result<[Vec<f64>; 3]> {
        Ok([
            c.map(&format!("{name}_0"), n, |v| v)?,
            c.map(&format!("{name}_1"), n, |v| v)?,
            c.map(&format!("{name}_2"), n, |v| v)?,
        ])
    };
    let (pos, eul) = (tri(&r.ts, "pos_i_m")?, tri(&r.ts, "euler_bt_i_rad")?);
    let (xi, rel) = (tri(&r.rs, "xi_bt_m")?, tri(&r.rs, "euler_br_bt_rad")?);
    let at = |v: &[Vec<f64>; 3], i: usize| [v[0][i], v[1][i], v[2][i]];
    let (tanker, receiver) = (Outline::tanker()?, Outline::receiver()?);
    let last = turn.end.saturating_sub(1).max(turn.start);
    let instants: Vec<usize> = (0..INSTANTS)
        .map(|j| turn.start + (last - turn.start) * j / (INSTANTS - 1).max(1))
        .collect();

    // Right: B_T, both aircraft to scale.
    let mut rel_edges = placed(&tanker, 0, |p| chart(viewer_vector(p)));
    for &i in &instants {
        let q = viewer_rotation(at(&rel, i));
        let o = viewer_vector(at(&xi, i));
        rel_edges.extend(placed(&receiver, 1, |p| {
            let v = rotate(q, viewer_vector(p));
            chart([o[0] + v[0], o[1] + v[1], o[2] + v[2]])
        }));
    }
    // Paths thinned to about 150 points (a step is far below a pixel; plotters draws a
    // thick polyline of many short segments ragged).
    let every = (turn.len() / 150).max(1);
    let rel_path: Vec<[f64; 3]> = turn
        .clone()
        .step_by(every)
        .map(|i| chart(viewer_vector(at(&xi, i))))
        .collect();
    let (centre, span) = cube(rel_edges.iter().flat_map(|(_, e)| e.iter().copied()));
    let relative = Panel3d {
        title: format!("receiver relative to the tanker (B_T), to scale, {INSTANTS} instants"),
        axis_labels: ["x_T fwd (m)".into(), "-z_T (m)".into(), "-y_T (m)".into()],
        centre,
        span,
        paths: vec![Path3d {
            label: "receiver c.g. through the turn".into(),
            points: rel_path,
            colour: 1,
        }],
        edges: rel_edges,
    };

    // Left: the track in I, the formation magnified at the instants.
    let track: Vec<[f64; 3]> = turn
        .clone()
        .step_by(every)
        .map(|i| map(at(&pos, i)))
        .collect();
    let mut world_edges = Vec::new();
    for &i in &instants {
        let (p, e) = (at(&pos, i), at(&eul, i));
        let q_t = viewer_rotation(e);
        // A viewer-axes vector of B_T in I's viewer axes, magnified, placed at the tanker.
        let put = move |v: [f64; 3]| {
            let w = rotate(q_t, v);
            let ned = [w[0], -w[1], -w[2]];
            map(std::array::from_fn(|k| p[k] + MAGNIFY * ned[k]))
        };
        world_edges.extend(placed(&tanker, 0, |b| put(viewer_vector(b))));
        let (q_r, o) = (viewer_rotation(at(&rel, i)), viewer_vector(at(&xi, i)));
        world_edges.extend(placed(&receiver, 1, |b| {
            let v = rotate(q_r, viewer_vector(b));
            put(std::array::from_fn(|k| o[k] + v[k]))
        }));
    }
    let (centre, span) = cube(
        track
            .iter()
            .copied()
            .chain(world_edges.iter().flat_map(|(_, e)| e.iter().copied())),
    );
    let world = Panel3d {
        title: format!("tanker track through the turn (I), formation x{MAGNIFY:.0}"),
        axis_labels: ["east (m)".into(), "altitude (m)".into(), "north (m)".into()],
        centre,
        span,
        paths: vec![Path3d {
            label: "tanker c.g.".into(),
            points: track,
            colour: 0,
        }],
        edges: world_edges,
    };
    std::fs::create_dir_all(dir)?;
    let path = dir.join(FILE);
    let t = |i: usize| r.rf.col("t").map(|c| c[i]).unwrap_or(f64::NAN);
    let when: Vec<String> = instants.iter().map(|&i| format!("{:.0}", t(i))).collect();
    side_by_side(
        &path,
        &format!(
            "Fig. 11: the formation in 3-D through the turn ({label}), at t = {} s",
            when.join(", ")
        ),
        &[world, relative],
        1400,
        700,
    )?;
    Ok(path)
}
