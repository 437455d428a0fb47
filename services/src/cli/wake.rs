//! `refuel wake`: the tanker's wake at a point, or maps of it.
//!
//! `refuel wake --at X,Y,Z [--json]` prints the induced velocity at (X, Y, Z) in B_T (m,
//! x forward, y starboard, z down; m/s) and the effective wind W, Pw, Qw, Rw for a
//! receiver there at zero relative attitude. `refuel wake --map [--out DIR]` writes PNG
//! maps: downwash and sidewash on the y-z plane at the contact distance, and W and the
//! rotational terms along the lateral sweep at contact height (the paper's Fig. 8 story).
//!
//! The tanker is the KC-135R of `data/aircraft/kc135r.toml` trimmed straight and level at
//! 200 m/s and 7010 m (the paper's refuelling condition), with the wake at full strength
//! (after the switch-on ramp). The receiver's span line is its swept wing line
//! (`data/aircraft/ice.toml` `[geometry]`), or straight through its c.g. with `--through-cg`.

use anyhow::{ensure, Context};
use refuel_plots::wake::{lateral_sweep, plane_map, Marker, PlaneField};
use refuel_wake::nalgebra::Vector3;
use refuel_wake::{Wake, WakeParams};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The paper's contact position in B_T, m (Sec. V: (-25.33, 0, 6.46)).
const CONTACT_BT_M: [f64; 3] = [-25.33, 0.0, 6.46];

/// Arguments of `refuel wake`.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("what").required(true).multiple(true).args(["at", "map"])))]
pub struct WakeArgs {
    /// Evaluate at this point in B_T, metres: `X,Y,Z` (x forward, y starboard, z down).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_point, allow_hyphen_values = true)]
    pub at: Option<[f64; 3]>,
    /// Print the `--at` result as one JSON object.
    #[arg(long, requires = "at")]
    pub json: bool,
    /// Render the PNG maps.
    #[arg(long)]
    pub map: bool,
    /// Directory for the maps.
    #[arg(long, default_value = "out/wake")]
    pub out: PathBuf,
    /// Wake parameter file (default: the built-in `data/wake.toml`).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Average on a span line straight through the receiver's c.g. instead of its swept
    /// wing line (`[geometry]` of data/aircraft/ice.toml).
    #[arg(long)]
    pub through_cg: bool,
}

/// Parses `X,Y,Z` (three comma-separated numbers, metres).
fn parse_point(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "expected X,Y,Z (three numbers in metres), got `{s}`"
        ));
    }
    let mut p = [0.0; 3];
    for (v, part) in p.iter_mut().zip(&parts) {
        *v = part
            .parse::<f64>()
            .map_err(|e| format!("`{part}` in `{s}` is not a number: {e}"))?;
        if !v.is_finite() {
            return Err(format!("`{part}` in `{s}` is not finite"));
        }
    }
    Ok(p)
}

/// The `--at` report, serialised in the issue's key order:
/// `{"point":[x,y,z],"induced":[u,v,w],"W":[..],"P":..,"Q":..,"R":..}`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct AtReport {
    /// The point in B_T, m.
    pub point: [f64; 3],
    /// Induced velocity at the point in B_T, m/s.
    pub induced: [f64; 3],
    /// Effective wind W in B_R for a receiver there at zero relative attitude, m/s.
    #[serde(rename = "W")]
    pub w: [f64; 3],
    /// Rolling wind term Pw, rad/s.
    #[serde(rename = "P")]
    pub p: f64,
    /// Pitching wind term Qw, rad/s.
    #[serde(rename = "Q")]
    pub q: f64,
    /// Yawing wind term Rw, rad/s.
    #[serde(rename = "R")]
    pub r: f64,
}

/// The tanker's motion at its straight-level trim at 200 m/s, 7010 m (lift and tail load
/// from the trimmed model, so the circulation is the one the simulation starts with).
pub fn trimmed_tanker() -> refuel_models::motion::TankerMotion {
    let params = refuel_tanker::params::TankerParams::kc135r();
    let cond = refuel_tanker::trim::TrimCondition {
        airspeed_mps: 200.0,
        altitude_m: 7010.0,
        yaw_rate_radps: 0.0,
    };
    let t = refuel_tanker::trim::trim(&params, &cond)
        .expect("the shipped KC-135R trims at the paper's condition (tested in refuel-tanker)");
    refuel_tanker::plant::motion(&params, &t.state, &t.input)
}

/// Evaluates the wake at `point_bt_m` for the trimmed tanker, at full strength.
pub fn at_report(params: &WakeParams, point_bt_m: [f64; 3]) -> AtReport {
    let motion = trimmed_tanker();
    let t = params.switch.full_on_time_s();
    let mut wake = Wake::new(*params);
    let induced = wake.induced_velocity_bt(&motion, &point_bt_m, t);
    let xi = Vector3::from(point_bt_m);
    let e = wake.effective_wind(&motion, &xi, &Vector3::zeros(), t);
    AtReport {
        point: point_bt_m,
        induced,
        w: e.w_br_mps,
        p: e.pqr_w_radps[0],
        q: e.pqr_w_radps[1],
        r: e.pqr_w_radps[2],
    }
}

/// Writes the three maps into `out` and returns their paths.
pub fn write_maps(params: &WakeParams, out: &Path) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let motion = trimmed_tanker();
    let t = params.switch.full_on_time_s();
    let mut wake = Wake::new(*params);
    let b = params.wing.span_m;
    let [x_c, _, z_c] = CONTACT_BT_M;

    // y-z plane at the contact distance, 0.5 m cells.
    let y: Vec<f64> = (0..=160).map(|i| -40.0 + 0.5 * f64::from(i)).collect();
    let z: Vec<f64> = (0..=70).map(|i| -10.0 + 0.5 * f64::from(i)).collect();
    let (mut v_side, mut w_down) = (Vec::with_capacity(y.len() * z.len()), Vec::new());
    for zz in &z {
        for yy in &y {
            let v = wake.induced_velocity_bt(&motion, &[x_c, *yy, *zz], t);
            v_side.push(v[1]);
            w_down.push(v[2]);
        }
    }
    // Where the trailing filaments cross the plane.
    let h = wake.horseshoes_bt(&motion, t, &CONTACT_BT_M);
    let tr = &h.trailing;
    let mut markers: Vec<Marker> = (0..4)
        .map(|f| {
            let s = (x_c - tr.ax[f]) / tr.ex[f];
            Marker {
                y_m: tr.ay[f] + s * tr.ey[f],
                z_m: tr.az[f] + s * tr.ez[f],
                label: if f < 2 { "wing vortex" } else { "tail vortex" }.into(),
                filled: true,
            }
        })
        .collect();
    // One legend entry per kind.
    markers[1].label.clear();
    markers[3].label.clear();
    markers.push(Marker {
        y_m: 0.0,
        z_m: z_c,
        label: "contact (-25.33, 0, 6.46) m".into(),
        filled: false,
    });
    let limit = Some(8.0);
    let mut paths = Vec::new();
    for (name, values, title, unit) in [
        (
            "wake_downwash_yz.png",
            &w_down,
            "Downwash w (B_T z) on the y-z plane at x = -25.33 m (colours clipped at 8 m/s)",
            "w (m/s), + down",
        ),
        (
            "wake_sidewash_yz.png",
            &v_side,
            "Sidewash v (B_T y) on the y-z plane at x = -25.33 m (colours clipped at 8 m/s)",
            "v (m/s), + stbd",
        ),
    ] {
        let path = out.join(name);
        let f = PlaneField {
            y_m: &y,
            z_m: &z,
            values,
        };
        plane_map(&path, title, &f, unit, &markers, limit)?;
        paths.push(path);
    }

    // Lateral sweep at contact height, from the centreline to past the observation position.
    let s: Vec<f64> = (0..=320).map(|i| 1.6 * f64::from(i) / 320.0).collect();
    let (mut w3, mut r3) = ([vec![], vec![], vec![]], [vec![], vec![], vec![]]);
    for yb in &s {
        let e = wake.effective_wind(
            &motion,
            &Vector3::new(x_c, yb * b, z_c),
            &Vector3::zeros(),
            t,
        );
        for k in 0..3 {
            w3[k].push(e.w_br_mps[k]);
            r3[k].push(e.pqr_w_radps[k]);
        }
    }
    let path = out.join("wake_lateral_sweep.png");
    lateral_sweep(
        &path,
        "Effective wind on the receiver along the lateral sweep at x = -25.33 m, z = 6.46 m",
        &s,
        [&w3[0], &w3[1], &w3[2]],
        [&r3[0], &r3[1], &r3[2]],
    )?;
    paths.push(path);
    Ok(paths)
}

/// The wake parameters of `file` (default: the built-in `data/wake.toml`) with the
/// receiver's span line on its swept wing line from `data/aircraft/ice.toml`, or through
/// its c.g. (`through_cg`).
pub fn wake_params(file: Option<&Path>, through_cg: bool) -> anyhow::Result<WakeParams> {
    let mut params = match file {
        Some(p) => WakeParams::from_file(p)?,
        None => WakeParams::project_default(),
    };
    if !through_cg {
        params.receiver.wing = crate::physics::vortex::receiver_wing_line(
            &refuel_receiver::params::ReceiverParams::load_default()?,
        );
    }
    Ok(params)
}

/// Runs `refuel wake`.
pub fn run(args: WakeArgs) -> anyhow::Result<ExitCode> {
    let params = wake_params(args.params.as_deref(), args.through_cg)?;
    ensure!(
        args.at.is_some() || args.map,
        "refuel wake: give --at X,Y,Z or --map"
    );
    if let Some(p) = args.at {
        let r = at_report(&params, p);
        if args.json {
            println!("{}", serde_json::to_string(&r)?);
        } else {
            let f3 = |v: [f64; 3]| format!("{:9.4} {:9.4} {:9.4}", v[0], v[1], v[2]);
            println!("point     (B_T, m)      {}", f3(r.point));
            println!("induced   (B_T, m/s)    {}", f3(r.induced));
            println!("W         (B_R, m/s)    {}", f3(r.w));
            println!("P Q R     (B_R, rad/s)  {}", f3([r.p, r.q, r.r]));
        }
    }
    if args.map {
        for p in write_maps(&params, &args.out)? {
            println!("wrote {}", p.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_parse_and_bad_points_say_why() {
        assert_eq!(parse_point("-25.33, 0,6.46"), Ok([-25.33, 0.0, 6.46]));
        assert!(parse_point("1,2").unwrap_err().contains("X,Y,Z"));
        assert!(parse_point("1,x,3").unwrap_err().contains("`x`"));
        assert!(parse_point("1,inf,3").unwrap_err().contains("not finite"));
    }

    #[test]
    fn the_json_report_has_the_issue_keys_in_order_and_the_contact_downwash() {
        let p = WakeParams::project_default();
        let r = at_report(&p, CONTACT_BT_M);
        let text = serde_json::to_string(&r).unwrap();
        let order: Vec<usize> = [
            "\"point\"",
            "\"induced\"",
            "\"W\"",
            "\"P\"",
            "\"Q\"",
            "\"R\"",
        ]
        .iter()
        .map(|k| {
            text.find(k)
                .unwrap_or_else(|| panic!("{k} missing in {text}"))
        })
        .collect();
        assert!(order.windows(2).all(|w| w[0] < w[1]), "key order: {text}");
        assert_eq!(r.point, CONTACT_BT_M);
        assert!(
            (3.5..6.5).contains(&r.w[2]) && (3.5..6.5).contains(&r.induced[2]),
            "{text}"
        );
        assert!(
            r.q < 0.0 && r.p.abs() < 1e-12 && r.w[1].abs() < 1e-12,
            "{text}"
        );
    }

    #[test]
    fn maps_are_written_as_pngs() {
        let dir = std::env::temp_dir().join(format!("refuel-wake-maps-{}", std::process::id()));
        let paths = write_maps(&WakeParams::project_default(), &dir).unwrap();
        assert_eq!(paths.len(), 3);
        for p in &paths {
            let bytes = std::fs::read(p).unwrap();
            assert_eq!(&bytes[1..4], b"PNG", "{}", p.display());
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
