//! The two aircraft as simple shapes to scale, in their body axes (x forward, y right, z down,
//! origin at the c.g., m): a fuselage (a cylinder along x) and flat panels (wings, tails, fin).
//!
//! The span, quarter-chord sweep, dihedral, wing area and the surfaces' places are the
//! physics' own numbers (`data/aircraft/kc135r.toml`, `data/aircraft/ice.toml`,
//! `data/wake.toml`: the wake's horseshoes lie on these quarter-chord lines); length, fuselage
//! width, tapers and the tanker's fin come from `data/aircraft/outline.toml`.

use anyhow::{Context, Result};
use refuel_receiver::params::ReceiverParams;
use refuel_tanker::params::TankerParams;
use refuel_wake::params::LiftingSurface;
use refuel_wake::WakeParams;
use serde::Deserialize;

/// `data/aircraft/outline.toml`, embedded.
pub const OUTLINE_TOML: &str = include_str!("../../../data/aircraft/outline.toml");

/// A flat four-cornered panel: root leading edge, tip leading edge, tip trailing edge, root
/// trailing edge (body axes, m).
pub type Panel = [[f64; 3]; 4];

/// One aircraft's shapes.
#[derive(Debug, Clone, PartialEq)]
pub struct Outline {
    /// Name (the scene entity's id).
    pub name: &'static str,
    /// Nose station ahead of the c.g., m.
    pub nose_x_m: f64,
    /// Fuselage length, m.
    pub length_m: f64,
    /// Fuselage diameter, m.
    pub diameter_m: f64,
    /// Wings, tails and fin.
    pub panels: Vec<Panel>,
    /// Span, m (for the figure's scale and the tests).
    pub span_m: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TankerOutline {
    length_m: f64,
    nose_ahead_of_cg_m: f64,
    fuselage_diameter_m: f64,
    wing_taper: f64,
    tail_taper: f64,
    tail_root_chord_m: f64,
    fin_height_m: f64,
    fin_root_chord_m: f64,
    fin_taper: f64,
    fin_sweep_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ReceiverOutline {
    nose_ahead_of_cg_m: f64,
    fuselage_diameter_m: f64,
    wing_taper: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct OutlineFile {
    kc135r: TankerOutline,
    ice: ReceiverOutline,
}

/// A trapezoidal surface's two panels (starboard, port) from its root quarter-chord point
/// `apex`, span, quarter-chord sweep, dihedral and root and tip chords.
fn surface(
    apex: [f64; 3],
    span_m: f64,
    sweep_deg: f64,
    dihedral_deg: f64,
    c_root: f64,
    c_tip: f64,
) -> [Panel; 2] {
    let s = 0.5 * span_m;
    let tip = [
        apex[0] - s * sweep_deg.to_radians().tan(),
        s,
        apex[2] - s * dihedral_deg.to_radians().tan(),
    ];
    let stb = panel(apex, tip, c_root, c_tip);
    let port = stb.map(|[x, y, z]| [x, -y, z]);
    [stb, port]
}

/// The panel between the quarter-chord points `root` and `tip` of chords `c_root`, `c_tip`.
fn panel(root: [f64; 3], tip: [f64; 3], c_root: f64, c_tip: f64) -> Panel {
    let at = |p: [f64; 3], dx: f64| [p[0] + dx, p[1], p[2]];
    [
        at(root, 0.25 * c_root),
        at(tip, 0.25 * c_tip),
        at(tip, -0.75 * c_tip),
        at(root, -0.75 * c_root),
    ]
}

/// Root chord of a trapezoidal wing of area `s`, span `b` and taper `t`: `2 S / (b (1 + t))`.
fn root_chord(area_m2: f64, span_m: f64, taper: f64) -> f64 {
    2.0 * area_m2 / (span_m * (1.0 + taper))
}

fn outline_file() -> Result<OutlineFile> {
    toml::from_str(OUTLINE_TOML).context("data/aircraft/outline.toml")
}

/// The wing's place on the horseshoe's line: the surface's root quarter-chord point.
fn apex(s: &LiftingSurface) -> [f64; 3] {
    s.apex_bt_m()
}

impl Outline {
    /// The KC-135R tanker from the project's data files.
    pub fn tanker() -> Result<Self> {
        let o = outline_file()?.kc135r;
        let g = TankerParams::kc135r().geometry;
        let wake = WakeParams::project_default();
        let (w, t) = (&wake.wing, &wake.tail);
        let c_root = root_chord(g.wing_area_m2, g.span_m, o.wing_taper);
        let mut panels = Vec::new();
        panels.extend(surface(
            apex(w),
            g.span_m,
            w.sweep_deg,
            w.dihedral_deg,
            c_root,
            c_root * o.wing_taper,
        ));
        let tc = o.tail_root_chord_m;
        panels.extend(surface(
            apex(t),
            t.span_m,
            t.sweep_deg,
            t.dihedral_deg,
            tc,
            tc * o.tail_taper,
        ));
        // The fin: its root quarter chord on the top of the fuselage above the tail's.
        let r = 0.5 * o.fuselage_diameter_m;
        let fin_root = [apex(t)[0], 0.0, -r];
        let h = o.fin_height_m;
        let fin_tip = [
            fin_root[0] - h * o.fin_sweep_deg.to_radians().tan(),
            0.0,
            -r - h,
        ];
        panels.push(panel(
            fin_root,
            fin_tip,
            o.fin_root_chord_m,
            o.fin_root_chord_m * o.fin_taper,
        ));
        Ok(Self {
            name: "tanker",
            nose_x_m: o.nose_ahead_of_cg_m,
            length_m: o.length_m,
            diameter_m: o.fuselage_diameter_m,
            panels,
            span_m: g.span_m,
        })
    }

    /// The ICE receiver (tailless: a swept wing and a centre body) from the project's data files.
    pub fn receiver() -> Result<Self> {
        let o = outline_file()?.ice;
        let p = ReceiverParams::load_default().context("data/aircraft/ice.toml")?;
        let g = &p.geometry;
        let line = crate::physics::vortex::receiver_wing_line(&p);
        let root = line.point_m(0.0, g.span_m);
        let c_root = root_chord(g.wing_area_m2, g.span_m, o.wing_taper);
        let panels = surface(
            root,
            g.span_m,
            g.wing_sweep_deg,
            g.wing_dihedral_deg,
            c_root,
            c_root * o.wing_taper,
        )
        .to_vec();
        Ok(Self {
            name: "receiver",
            nose_x_m: o.nose_ahead_of_cg_m,
            length_m: WakeParams::project_default().receiver.fuselage_length_m,
            diameter_m: o.fuselage_diameter_m,
            panels,
            span_m: g.span_m,
        })
    }

    /// Every edge of the outline (the fuselage as its axis and the panels' borders), body
    /// axes: what the figure draws.
    #[must_use]
    pub fn edges(&self) -> Vec<[[f64; 3]; 2]> {
        let mut e = vec![[
            [self.nose_x_m, 0.0, 0.0],
            [self.nose_x_m - self.length_m, 0.0, 0.0],
        ]];
        for p in &self.panels {
            for i in 0..4 {
                e.push([p[i], p[(i + 1) % 4]]);
            }
        }
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Drawn to the data's scale: the wing panels reach the data files' semi-span, the tanker's
    /// fuselage has the fact sheet's length, the wing area is the data's (trapezoid of the
    /// taper), and the panels' quarter-chord line is swept as the data says.
    #[test]
    fn the_outlines_have_the_data_files_span_length_area_and_sweep() {
        let t = Outline::tanker().unwrap();
        assert_eq!(t.span_m, 39.88);
        assert_eq!(t.length_m, 41.53);
        let area = |p: &Panel| {
            0.5 * ((p[0][0] - p[3][0]) + (p[1][0] - p[2][0])) * (p[1][1] - p[0][1]).abs()
        };
        assert!((t.panels[0][1][1] - 0.5 * 39.88).abs() < 1e-12);
        assert!(
            (2.0 * area(&t.panels[0]) - 226.0).abs() < 1e-9,
            "{}",
            area(&t.panels[0])
        );
        // Quarter-chord sweep 35 deg (data/wake.toml [wing]).
        let qc = |p: &Panel, i: usize, j: usize| [0.75 * p[i][0] + 0.25 * p[j][0], p[i][1]];
        let (a, b) = (qc(&t.panels[0], 0, 3), qc(&t.panels[0], 1, 2));
        let sweep = ((a[0] - b[0]) / (b[1] - a[1])).atan().to_degrees();
        assert!((sweep - 35.0).abs() < 1e-9, "{sweep}");
        // The fin stands up (-z).
        assert!(t.panels[4][1][2] < -7.0);
        let r = Outline::receiver().unwrap();
        assert_eq!((r.span_m, r.length_m, r.panels.len()), (11.4, 11.0, 2));
        assert!((2.0 * area(&r.panels[0]) - 75.1).abs() < 1e-9);
        let (a, b) = (qc(&r.panels[0], 0, 3), qc(&r.panels[0], 1, 2));
        let sweep = ((a[0] - b[0]) / (b[1] - a[1])).atan().to_degrees();
        assert!((sweep - 59.1).abs() < 1e-9, "{sweep}");
        assert_eq!(r.edges().len(), 1 + 4 * 2);
    }
}
