//! Stacked line charts: the building block of every time-history figure.

use anyhow::{Context, Result};
use plotters::prelude::*;
use std::path::Path;

/// One line of a panel.
#[derive(Debug, Clone)]
pub struct Series<'a> {
    /// Legend label.
    pub label: String,
    /// Abscissae.
    pub x: &'a [f64],
    /// Ordinates (same length as `x`).
    pub y: &'a [f64],
    /// Dashed (e.g. a command) instead of solid.
    pub dashed: bool,
}

/// One panel (a set of axes) of a figure.
#[derive(Debug, Clone)]
pub struct Panel<'a> {
    /// Panel title.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series<'a>>,
    /// Vertical marks (x, label): a live change of the run, drawn as a labelled dashed line
    /// where it falls inside the panel's x range.
    pub marks: Vec<(f64, String)>,
}

/// Colour of line `i` (a fixed palette, so figures are reproducible).
#[must_use]
pub fn palette(i: usize) -> RGBColor {
    const P: [RGBColor; 6] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
        RGBColor(255, 127, 14),
        RGBColor(23, 190, 207),
    ];
    P[i % P.len()]
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-6 * (1.0 + lo.abs().max(hi.abs())));
    (lo - pad, hi + pad)
}

/// Draw `panels` stacked vertically into a PNG at `path` (`width` x `height_per_panel * n` pixels).
pub fn stacked(
    path: &Path,
    title: &str,
    panels: &[Panel<'_>],
    width: u32,
    height_per_panel: u32,
) -> Result<()> {
    let height = height_per_panel * panels.len().max(1) as u32 + 40;
    let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 22))?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    for (panel, area) in panels.iter().zip(areas.iter()) {
        let (x0, x1) = range(panel.series.iter().flat_map(|s| s.x.iter().copied()));
        let (y0, y1) = range(panel.series.iter().flat_map(|s| s.y.iter().copied()));
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(34)
            .y_label_area_size(64)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc(&panel.x_label)
            .y_desc(&panel.y_label)
            .label_style(("sans-serif", 13))
            .draw()?;
        for (i, s) in panel.series.iter().enumerate() {
            let color = palette(i);
            let pts = s.x.iter().copied().zip(s.y.iter().copied());
            let style = ShapeStyle::from(&color).stroke_width(2);
            let drawn = if s.dashed {
                chart.draw_series(DashedLineSeries::new(pts, 6, 4, style))?
            } else {
                chart.draw_series(LineSeries::new(pts, style))?
            };
            drawn.label(s.label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
            });
        }
        let mark_color = RGBColor(90, 90, 90);
        for (i, (x, label)) in panel.marks.iter().enumerate() {
            if !(x0..=x1).contains(x) {
                continue;
            }
            let style = ShapeStyle::from(&mark_color).stroke_width(1);
            chart.draw_series(DashedLineSeries::new([(*x, y0), (*x, y1)], 5, 4, style))?;
            // Labels stagger down the panel so that marks close in time stay readable.
            let y_text = y1 - (y1 - y0) * (0.04 + 0.09 * (i % 4) as f64);
            chart.draw_series(std::iter::once(Text::new(
                format!(" {label}"),
                (*x, y_text),
                ("sans-serif", 12).into_font().color(&mark_color),
            )))?;
        }
        if panel.series.iter().any(|s| !s.label.is_empty()) {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 13))
                .draw()?;
        }
    }
    root.present()
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stacked_writes_a_png_of_the_requested_size() {
        let dir = std::env::temp_dir().join(format!("refuel-plots-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.png");
        let x: Vec<f64> = (0..100).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = x.iter().map(|t| t.sin()).collect();
        let panels = [Panel {
            title: "sine".into(),
            x_label: "t (s)".into(),
            y_label: "y (-)".into(),
            series: vec![Series {
                label: "sin".into(),
                x: &x,
                y: &y,
                dashed: false,
            }],
            marks: vec![(4.2, "swap".into()), (50.0, "outside".into())],
        }];
        stacked(&path, "test", &panels, 640, 240).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        // IHDR width/height, big-endian at offsets 16 and 20.
        let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
        let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
        assert_eq!((w, h), (640, 280));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn range_pads_and_survives_constant_and_empty_data() {
        let (a, b) = range([1.0, 1.0].into_iter());
        assert!(a < 1.0 && b > 1.0);
        assert_eq!(range(std::iter::empty()), (-1.0, 1.0));
        let (a, b) = range([0.0, 10.0, f64::NAN].into_iter());
        assert!((a + 0.5).abs() < 1e-12 && (b - 10.5).abs() < 1e-12);
    }
}
