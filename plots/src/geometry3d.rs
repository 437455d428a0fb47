//! A 3-D figure (plotters' 3-D chart): panels side by side, each a cube of equal axis spans
//! (so shapes keep their proportions), with paths (a track) and edges (aircraft outlines).
//! Points are given in the chart's axes: x and z horizontal, y up.

use crate::chart::palette;
use anyhow::Result;
use plotters::prelude::*;
use std::path::Path;

/// A path through the cube.
#[derive(Debug, Clone)]
pub struct Path3d {
    /// Legend label.
    pub label: String,
    /// Points (x, y up, z).
    pub points: Vec<[f64; 3]>,
    /// Palette colour index.
    pub colour: usize,
}

/// One 3-D panel.
#[derive(Debug, Clone)]
pub struct Panel3d {
    /// Panel title.
    pub title: String,
    /// Axis labels (x, y up, z) with units.
    pub axis_labels: [String; 3],
    /// Centre of the cube.
    pub centre: [f64; 3],
    /// Edge length of the cube (the same on every axis).
    pub span: f64,
    /// Tracks.
    pub paths: Vec<Path3d>,
    /// Outline edges (palette colour index, two points), drawn thin.
    pub edges: Vec<(usize, [[f64; 3]; 2])>,
}

/// Draws `panels` side by side into a PNG at `path` (`width` x `height` pixels).
pub fn side_by_side(
    path: &Path,
    title: &str,
    panels: &[Panel3d],
    width: u32,
    height: u32,
) -> Result<()> {
    let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 22))?;
    let areas = root.split_evenly((1, panels.len().max(1)));
    for (p, area) in panels.iter().zip(areas.iter()) {
        let h = 0.5 * p.span;
        let r = |i: usize| (p.centre[i] - h)..(p.centre[i] + h);
        let mut chart = ChartBuilder::on(area)
            .caption(&p.title, ("sans-serif", 16))
            .margin(10)
            .build_cartesian_3d(r(0), r(1), r(2))?;
        chart.with_projection(|mut pb| {
            pb.yaw = 0.6;
            pb.pitch = 0.35;
            pb.scale = 0.85;
            pb.into_matrix()
        });
        chart
            .configure_axes()
            .light_grid_style(BLACK.mix(0.08))
            .max_light_lines(3)
            .x_labels(5)
            .y_labels(5)
            .z_labels(5)
            .x_formatter(&|v| format!("{v:.0}"))
            .y_formatter(&|v| format!("{v:.0}"))
            .z_formatter(&|v| format!("{v:.0}"))
            .draw()?;
        for (c, [a, b]) in &p.edges {
            chart.draw_series(LineSeries::new(
                [(a[0], a[1], a[2]), (b[0], b[1], b[2])],
                palette(*c).stroke_width(1),
            ))?;
        }
        for t in &p.paths {
            let colour = palette(t.colour);
            chart
                .draw_series(LineSeries::new(
                    t.points.iter().map(|q| (q[0], q[1], q[2])),
                    colour.stroke_width(2),
                ))?
                .label(t.label.clone())
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 18, y)], colour.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .position(SeriesLabelPosition::UpperLeft)
            .draw()?;
        // Axis names in the panel's lower corner (plotters' 3-D axes carry no titles).
        let names = format!(
            "x: {}   y (up): {}   z: {}",
            p.axis_labels[0], p.axis_labels[1], p.axis_labels[2]
        );
        let (_, hgt) = area.dim_in_pixel();
        area.draw_text(
            &names,
            &("sans-serif", 14).into_font().color(&BLACK),
            (10, hgt as i32 - 22),
        )?;
    }
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A panel with a path and an edge renders to a PNG of the asked size.
    #[test]
    fn writes_a_png_of_the_asked_size() {
        let dir = std::env::temp_dir().join(format!("refuel-plots-3d-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("f.png");
        let panel = Panel3d {
            title: "t".into(),
            axis_labels: ["a (m)".into(), "b (m)".into(), "c (m)".into()],
            centre: [0.0; 3],
            span: 2.0,
            paths: vec![Path3d {
                label: "p".into(),
                points: vec![[0.0, 0.0, 0.0], [0.5, 0.5, 0.5]],
                colour: 0,
            }],
            edges: vec![(1, [[-0.5, 0.0, 0.0], [0.5, 0.0, 0.0]])],
        };
        side_by_side(&path, "3-D", &[panel.clone(), panel], 800, 400).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        // IHDR width and height, big-endian.
        assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), 800);
        assert_eq!(u32::from_be_bytes(bytes[20..24].try_into().unwrap()), 400);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
