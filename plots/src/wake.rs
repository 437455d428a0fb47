//! Wake maps for `refuel wake --map`: a colour map of one velocity component on a y-z
//! plane behind the tanker (with a colour bar and markers), and the lateral sweep of the
//! effective wind and its rotational terms (the paper's Fig. 8 story).

use crate::chart::{self, Panel, Series};
use anyhow::{ensure, Context, Result};
use plotters::prelude::*;
use std::path::Path;

/// A scalar field sampled on a regular y-z grid.
#[derive(Debug, Clone, Copy)]
pub struct PlaneField<'a> {
    /// Lateral coordinates (increasing), m.
    pub y_m: &'a [f64],
    /// Vertical coordinates (increasing, z down), m.
    pub z_m: &'a [f64],
    /// Values, row-major by z: `values[iz * y_m.len() + iy]`.
    pub values: &'a [f64],
}

/// A labelled marker on the plane (e.g. a vortex core or the contact position).
#[derive(Debug, Clone)]
pub struct Marker {
    /// Lateral position, m.
    pub y_m: f64,
    /// Vertical position (z down), m.
    pub z_m: f64,
    /// Legend text.
    pub label: String,
    /// Filled circle (true) or cross (false).
    pub filled: bool,
}

/// Diverging blue-white-red colour for `t` in [-1, 1].
#[must_use]
pub fn diverging(t: f64) -> RGBColor {
    let t = t.clamp(-1.0, 1.0);
    let (lo, hi) = ((33.0, 102.0, 172.0), (178.0, 24.0, 43.0));
    let mix = |a: f64, s: f64| (255.0 + (a - 255.0) * s).round() as u8;
    if t < 0.0 {
        RGBColor(mix(lo.0, -t), mix(lo.1, -t), mix(lo.2, -t))
    } else {
        RGBColor(mix(hi.0, t), mix(hi.1, t), mix(hi.2, t))
    }
}

/// Draws `field` as a colour map (z down the page, y across, seen from behind the tanker)
/// with a symmetric colour bar labelled `unit_label`, into a PNG at `path`. The colour
/// scale spans +-`limit` (default: the largest magnitude); values beyond it saturate.
///
/// # Errors
/// If the grid is inconsistent or the file cannot be written.
pub fn plane_map(
    path: &Path,
    title: &str,
    field: &PlaneField<'_>,
    unit_label: &str,
    markers: &[Marker],
    limit: Option<f64>,
) -> Result<()> {
    let (ny, nz) = (field.y_m.len(), field.z_m.len());
    ensure!(
        ny >= 2 && nz >= 2,
        "plane_map needs at least 2 x 2 grid points"
    );
    ensure!(
        field.values.len() == ny * nz,
        "plane_map: {} values for a {ny} x {nz} grid",
        field.values.len()
    );
    let vmax = field
        .values
        .iter()
        .filter(|v| v.is_finite())
        .fold(0.0_f64, |a, v| a.max(v.abs()))
        .max(1e-9);
    let vmax = limit.filter(|l| *l > 0.0).unwrap_or(vmax);
    let root = BitMapBackend::new(path, (960, 640)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 22))?;
    let (main, bar) = root.split_horizontally(840);
    let (y0, y1) = (field.y_m[0], field.y_m[ny - 1]);
    let (z0, z1) = (field.z_m[0], field.z_m[nz - 1]);
    let mut chart = ChartBuilder::on(&main)
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(y0..y1, z1..z0)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("y, lateral in B_T (m, + starboard)")
        .y_desc("z in B_T (m, + down)")
        .label_style(("sans-serif", 14))
        .draw()?;
    // Cell edges halfway between samples.
    let edge = |c: &[f64], i: usize, up: bool| -> f64 {
        let n = c.len();
        match (up, i) {
            (false, 0) => c[0],
            (true, i) if i == n - 1 => c[n - 1],
            (false, i) => 0.5 * (c[i - 1] + c[i]),
            (true, i) => 0.5 * (c[i] + c[i + 1]),
        }
    };
    chart.draw_series(
        (0..nz)
            .flat_map(|iz| (0..ny).map(move |iy| (iy, iz)))
            .map(|(iy, iz)| {
                let v = field.values[iz * ny + iy];
                let c = if v.is_finite() {
                    diverging(v / vmax)
                } else {
                    RGBColor(128, 128, 128)
                };
                Rectangle::new(
                    [
                        (edge(field.y_m, iy, false), edge(field.z_m, iz, false)),
                        (edge(field.y_m, iy, true), edge(field.z_m, iz, true)),
                    ],
                    c.filled(),
                )
            }),
    )?;
    // Markers; a marker with an empty label gets no legend entry.
    for m in markers {
        let p = (m.y_m, m.z_m);
        if m.filled {
            let a = chart.draw_series(std::iter::once(Circle::new(p, 5, BLACK.filled())))?;
            if !m.label.is_empty() {
                a.label(m.label.clone())
                    .legend(|(x, y)| Circle::new((x + 8, y), 5, BLACK.filled()));
            }
        } else {
            let a = chart.draw_series(std::iter::once(Cross::new(p, 7, BLACK.stroke_width(3))))?;
            if !m.label.is_empty() {
                a.label(m.label.clone())
                    .legend(|(x, y)| Cross::new((x + 8, y), 6, BLACK.stroke_width(3)));
            }
        }
    }
    if markers.iter().any(|m| !m.label.is_empty()) {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()?;
    }
    // Colour bar.
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(12)
        .margin_bottom(52)
        .margin_right(8)
        .y_label_area_size(70)
        .caption(unit_label, ("sans-serif", 14))
        .build_cartesian_2d(0.0..1.0, -vmax..vmax)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .label_style(("sans-serif", 13))
        .draw()?;
    let steps = 100;
    cb.draw_series((0..steps).map(|i| {
        let a = -vmax + 2.0 * vmax * i as f64 / steps as f64;
        let b = -vmax + 2.0 * vmax * (i + 1) as f64 / steps as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            diverging(0.5 * (a + b) / vmax).filled(),
        )
    }))?;
    root.present()
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

/// The effective wind along a lateral sweep: one panel with (Wx, Wy, Wz) in m/s, one with
/// (Pw, Qw, Rw) in rad/s, against the lateral position over the tanker span `y_over_b`.
///
/// # Errors
/// If the lengths differ or the file cannot be written.
pub fn lateral_sweep<'a>(
    path: &Path,
    title: &str,
    y_over_b: &'a [f64],
    w_mps: [&'a [f64]; 3],
    pqr_radps: [&'a [f64]; 3],
) -> Result<()> {
    let n = y_over_b.len();
    ensure!(
        w_mps.iter().chain(pqr_radps.iter()).all(|s| s.len() == n),
        "lateral_sweep: every series needs {n} values"
    );
    let line = |label: &str, y: &'a [f64]| series(label, y_over_b, y);
    let panels = [
        Panel {
            title: "effective wind W in B_R".into(),
            x_label: "lateral position y / b_T (-)".into(),
            y_label: "W (m/s; Wz > 0 downwash)".into(),
            series: vec![
                line("Wx", w_mps[0]),
                line("Wy", w_mps[1]),
                line("Wz", w_mps[2]),
            ],
            marks: Vec::new(),
        },
        Panel {
            title: "rotational wind terms".into(),
            x_label: "lateral position y / b_T (-)".into(),
            y_label: "(rad/s)".into(),
            series: vec![
                line("Pw", pqr_radps[0]),
                line("Qw", pqr_radps[1]),
                line("Rw", pqr_radps[2]),
            ],
            marks: Vec::new(),
        },
    ];
    chart::stacked(path, title, &panels, 960, 340)
}

/// A solid line.
fn series<'a>(label: &str, x: &'a [f64], y: &'a [f64]) -> Series<'a> {
    Series {
        label: label.to_owned(),
        x,
        y,
        dashed: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn png_size(path: &Path) -> (u32, u32) {
        let bytes = std::fs::read(path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
        let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
        (w, h)
    }

    #[test]
    fn the_colour_map_is_white_at_zero_and_saturates_symmetrically() {
        assert_eq!(diverging(0.0), RGBColor(255, 255, 255));
        assert_eq!(diverging(1.0), RGBColor(178, 24, 43));
        assert_eq!(diverging(-1.0), RGBColor(33, 102, 172));
        assert_eq!(diverging(7.0), diverging(1.0));
    }

    #[test]
    fn maps_and_sweeps_write_pngs_and_reject_bad_grids() {
        let dir = std::env::temp_dir().join(format!("refuel-plots-wake-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let y: Vec<f64> = (0..30).map(|i| -15.0 + i as f64).collect();
        let z: Vec<f64> = (0..20).map(|i| -5.0 + i as f64).collect();
        let values: Vec<f64> = z
            .iter()
            .flat_map(|zz| y.iter().map(move |yy| yy * zz))
            .collect();
        let field = PlaneField {
            y_m: &y,
            z_m: &z,
            values: &values,
        };
        let m = [Marker {
            y_m: 0.0,
            z_m: 6.46,
            label: "contact".into(),
            filled: false,
        }];
        let path = dir.join("map.png");
        plane_map(&path, "test", &field, "w (m/s)", &m, Some(10.0)).unwrap();
        assert_eq!(png_size(&path), (960, 640));
        let bad = PlaneField {
            values: &values[1..],
            ..field
        };
        assert!(plane_map(&dir.join("bad.png"), "bad", &bad, "w", &[], None).is_err());
        let s: Vec<f64> = (0..50).map(|i| i as f64 / 50.0).collect();
        let path = dir.join("sweep.png");
        lateral_sweep(&path, "t", &s, [&s, &s, &s], [&s, &s, &s]).unwrap();
        assert_eq!(png_size(&path), (960, 720));
        assert!(lateral_sweep(&path, "t", &s, [&s, &s, &s[1..]], [&s, &s, &s]).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
