//! The scene's Foxglove messages (the `foxglove` crate's types of Foxglove's published
//! `.proto` schemas), built from one step's states. Poses and points are in the viewer axes
//! ([`super::axes`]).

use super::axes::{viewer_rotation, viewer_vector};
use super::outline::Outline;
use foxglove::messages::{
    line_primitive, Color, CylinderPrimitive, FrameTransform, LinePrimitive, Point3, Pose,
    Quaternion, SceneEntity, SceneUpdate, SpherePrimitive, Timestamp, TriangleListPrimitive,
    Vector3,
};
use refuel_models::motion::TankerMotion;
use refuel_wake::params::LiftingSurface;
use refuel_wake::{Wake, WakeParams};

/// The root frame: the paper's I (NED) turned to north, west, up.
pub const WORLD: &str = "world";
/// B_T turned to x forward, y left, z up.
pub const TANKER: &str = "tanker";
/// B_R turned to x forward, y left, z up.
pub const RECEIVER: &str = "receiver";
/// The boom's contact point, with the axes of [`TANKER`].
pub const CONTACT: &str = "contact";
/// Length of the trailing filaments as drawn, m (they are semi-infinite in the model).
pub const TRAIL_DRAWN_M: f64 = 400.0;

/// The protobuf timestamp of `t_ns`.
#[must_use]
pub fn timestamp(t_ns: u64) -> Timestamp {
    Timestamp::new((t_ns / 1_000_000_000) as u32, (t_ns % 1_000_000_000) as u32)
}

/// The transform of `child` in `parent` at `t_ns`: its origin `translation` (viewer axes of
/// `parent`, m) and orientation `rotation` (x, y, z, w).
#[must_use]
pub fn transform(
    t_ns: u64,
    parent: &str,
    child: &str,
    translation: [f64; 3],
    rotation: [f64; 4],
) -> FrameTransform {
    let [x, y, z] = translation;
    let [qx, qy, qz, qw] = rotation;
    FrameTransform {
        timestamp: Some(timestamp(t_ns)),
        parent_frame_id: parent.to_string(),
        child_frame_id: child.to_string(),
        translation: Some(Vector3 { x, y, z }),
        rotation: Some(Quaternion {
            x: qx,
            y: qy,
            z: qz,
            w: qw,
        }),
    }
}

/// The three transforms of one step: `world -> tanker` from the tanker's position in I and
/// Euler angles relative to I, `tanker -> receiver` from xi (B_T) and the receiver's Euler
/// angles relative to B_T (Eqs. 5-8's relative state), `tanker -> contact` from the contact
/// point (B_T).
#[must_use]
pub fn step_transforms(
    t_ns: u64,
    tanker_pos_i_m: [f64; 3],
    tanker_euler_rad: [f64; 3],
    xi_bt_m: [f64; 3],
    receiver_euler_rad: [f64; 3],
    contact_bt_m: [f64; 3],
) -> [FrameTransform; 3] {
    let identity = [0.0, 0.0, 0.0, 1.0];
    [
        transform(
            t_ns,
            WORLD,
            TANKER,
            viewer_vector(tanker_pos_i_m),
            viewer_rotation(tanker_euler_rad),
        ),
        transform(
            t_ns,
            TANKER,
            RECEIVER,
            viewer_vector(xi_bt_m),
            viewer_rotation(receiver_euler_rad),
        ),
        transform(t_ns, TANKER, CONTACT, viewer_vector(contact_bt_m), identity),
    ]
}

fn point(p: [f64; 3]) -> Point3 {
    let [x, y, z] = viewer_vector(p);
    Point3 { x, y, z }
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Option<Color> {
    Some(Color { r, g, b, a })
}

fn pose(position: [f64; 3], q_xyzw: [f64; 4]) -> Option<Pose> {
    let [x, y, z] = position;
    let [qx, qy, qz, qw] = q_xyzw;
    Some(Pose {
        position: Some(Vector3 { x, y, z }),
        orientation: Some(Quaternion {
            x: qx,
            y: qy,
            z: qz,
            w: qw,
        }),
    })
}

/// One aircraft as a scene entity in its own frame: the fuselage a cylinder along x (the
/// cylinder's axis is its z: turned 90 deg about y), the panels as triangles (both windings,
/// so they show from above and below).
#[must_use]
pub fn aircraft_entity(o: &Outline, t_ns: u64, rgba: [f64; 4]) -> SceneEntity {
    let [r, g, b, a] = rgba;
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let centre = [o.nose_x_m - 0.5 * o.length_m, 0.0, 0.0];
    let fuselage = CylinderPrimitive {
        pose: pose(centre, [0.0, h, 0.0, h]),
        size: Some(Vector3 {
            x: o.diameter_m,
            y: o.diameter_m,
            z: o.length_m,
        }),
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: color(r, g, b, a),
    };
    let points = o
        .panels
        .iter()
        .flat_map(|p| [0, 1, 2, 0, 2, 3, 0, 2, 1, 0, 3, 2].map(|i| point(p[i])))
        .collect();
    SceneEntity {
        timestamp: Some(timestamp(t_ns)),
        frame_id: o.name.to_string(),
        id: o.name.to_string(),
        frame_locked: true,
        cylinders: vec![fuselage],
        triangles: vec![TriangleListPrimitive {
            pose: pose([0.0; 3], [0.0, 0.0, 0.0, 1.0]),
            points,
            color: color(r, g, b, a),
            ..Default::default()
        }],
        ..Default::default()
    }
}

/// Both aircraft and the contact point (a sphere of the boom's connect radius).
#[must_use]
pub fn aircraft_update(
    tanker: &Outline,
    receiver: &Outline,
    connect_radius_m: f64,
    t_ns: u64,
) -> SceneUpdate {
    let d = 2.0 * connect_radius_m;
    let contact = SceneEntity {
        timestamp: Some(timestamp(t_ns)),
        frame_id: CONTACT.to_string(),
        id: CONTACT.to_string(),
        frame_locked: true,
        spheres: vec![SpherePrimitive {
            pose: pose([0.0; 3], [0.0, 0.0, 0.0, 1.0]),
            size: Some(Vector3 { x: d, y: d, z: d }),
            color: color(0.1, 0.8, 0.2, 0.6),
        }],
        ..Default::default()
    };
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![
            aircraft_entity(tanker, t_ns, [0.62, 0.65, 0.70, 1.0]),
            aircraft_entity(receiver, t_ns, [0.95, 0.55, 0.15, 1.0]),
            contact,
        ],
    }
}

/// One surface's filaments in B_T: the bound vortex (port tip, apex, starboard tip) and the
/// two trailing filaments along `e`, drawn [`TRAIL_DRAWN_M`] long.
fn filaments(s: &LiftingSurface, e: [f64; 3], rgba: [f64; 4]) -> [LinePrimitive; 2] {
    let stb = s.starboard_tip_bt_m();
    let port = [stb[0], -stb[1], stb[2]];
    let end = |p: [f64; 3]| -> [f64; 3] { std::array::from_fn(|i| p[i] + TRAIL_DRAWN_M * e[i]) };
    let [r, g, b, a] = rgba;
    let line = |kind: line_primitive::Type, pts: Vec<[f64; 3]>| LinePrimitive {
        r#type: kind as i32,
        pose: pose([0.0; 3], [0.0, 0.0, 0.0, 1.0]),
        thickness: 2.0,
        scale_invariant: true,
        points: pts.into_iter().map(point).collect(),
        color: color(r, g, b, a),
        ..Default::default()
    };
    [
        line(
            line_primitive::Type::LineStrip,
            vec![port, s.apex_bt_m(), stb],
        ),
        line(
            line_primitive::Type::LineList,
            vec![stb, end(stb), port, end(port)],
        ),
    ]
}

/// The wake's filaments at one step (in the tanker's frame): wing and tail horseshoes, the
/// trailing filaments along the tanker's air-relative velocity (`Wake::trailing_direction_bt`
/// of its alpha and beta), as the wake model places them.
#[must_use]
pub fn wake_update(wake: &WakeParams, alpha_rad: f64, beta_rad: f64, t_ns: u64) -> SceneUpdate {
    let motion = TankerMotion {
        alpha_rad,
        beta_rad,
        ..TankerMotion::default()
    };
    let e = Wake::trailing_direction_bt(&motion);
    let mut lines = Vec::new();
    lines.extend(filaments(&wake.wing, e, [0.2, 0.45, 1.0, 0.9]));
    lines.extend(filaments(&wake.tail, e, [0.55, 0.3, 0.9, 0.9]));
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![SceneEntity {
            timestamp: Some(timestamp(t_ns)),
            frame_id: TANKER.to_string(),
            id: "wake".to_string(),
            frame_locked: true,
            lines,
            ..Default::default()
        }],
    }
}
