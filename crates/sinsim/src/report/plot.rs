//! Figures (PNG), drawn with plotters and an embedded DejaVu Sans font so that no system fonts are needed.

use super::{ReportError, Result};
use plotters::prelude::*;
use std::path::Path;

/// Registers the embedded font as "sans-serif" (once per process).
#[cfg(not(target_arch = "wasm32"))]
fn register_font() {
    static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is embedded and valid; a failure here would be a build problem.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// A figure that could not be drawn into `path` (a staged `.partial.` name is shown as the final one),
/// in words: the operating system's message where the backend wraps one (a full disk), not a chain of
/// debug structures.
pub(crate) fn figure_error(path: &Path, e: &dyn std::fmt::Debug) -> ReportError {
    let shown = match path.file_name().and_then(|n| n.to_str()) {
        Some(n) if n.starts_with(".partial.") => path.with_file_name(&n[".partial.".len()..]),
        _ => path.to_path_buf(),
    };
    let debug = format!("{e:?}");
    // plotters keeps the io::Error's text as `error: "…"` deep inside its error types.
    let reason = debug
        .split_once("error: \"")
        .and_then(|(_, rest)| rest.split_once('"'))
        .map(|(m, _)| m.to_string())
        .unwrap_or(debug);
    ReportError::Write(format!("drawing {}: {reason}", shown.display()))
}

/// Line colours for up to three series (x, y, z).
pub const AXIS_COLOURS: [RGBColor; 3] = [
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(31, 119, 180),
];

/// Colours of panels with more series than axes: the axis colours, then orange, purple, brown.
const MORE_COLOURS: [RGBColor; 6] = [
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// One log-log panel: a title, axis labels and named series of (x, y) points.
pub struct LogLogPanel<'a> {
    /// Panel title.
    pub title: &'a str,
    /// X-axis label.
    pub x_label: &'a str,
    /// Y-axis label.
    pub y_label: &'a str,
    /// (name, points); non-positive points are skipped.
    pub series: Vec<(String, Vec<(f64, f64)>)>,
}

fn range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| *v > 0.0 && v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    (lo <= hi).then(|| {
        // Whole decades around the data.
        (
            10f64.powf(lo.log10().floor()),
            10f64.powf(hi.log10().ceil().max(lo.log10().floor() + 1.0)),
        )
    })
}

/// Draws the panels side by side into a PNG of `width`×`height` pixels.
pub fn loglog_png(path: &Path, panels: &[LogLogPanel], width: u32, height: u32) -> Result<()> {
    let root = png_area(path, (width, height))?;
    root.fill(&WHITE).map_err(|e| figure_error(path, &e))?;
    let areas = root.split_evenly((1, panels.len()));
    for (area, p) in areas.iter().zip(panels) {
        let xs = p.series.iter().flat_map(|(_, pts)| pts.iter().map(|q| q.0));
        let ys = p.series.iter().flat_map(|(_, pts)| pts.iter().map(|q| q.1));
        let (Some((x0, x1)), Some((y0, y1))) = (range(xs), range(ys)) else {
            continue;
        };
        let mut chart = ChartBuilder::on(area)
            .caption(p.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
            .map_err(|e| figure_error(path, &e))?;
        chart
            .configure_mesh()
            .x_desc(p.x_label)
            .y_desc(p.y_label)
            .x_label_formatter(&|v| format!("{v:e}"))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .draw()
            .map_err(|e| figure_error(path, &e))?;
        for (i, (name, pts)) in p.series.iter().enumerate() {
            let colour = AXIS_COLOURS[i % AXIS_COLOURS.len()];
            let pts: Vec<(f64, f64)> = pts
                .iter()
                .copied()
                .filter(|q| q.0 > 0.0 && q.1 > 0.0)
                .collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
                .map_err(|e| figure_error(path, &e))?
                .label(name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(2))
                });
            chart
                .draw_series(pts.iter().map(|&q| Circle::new(q, 2, colour.filled())))
                .map_err(|e| figure_error(path, &e))?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .draw()
            .map_err(|e| figure_error(path, &e))?;
    }
    root.present().map_err(|e| figure_error(path, &e))?;
    Ok(())
}

/// One panel with linear axes: named series of (x, y) points, optional vertical marker lines (segment
/// boundaries), optional equal scales (maps).
pub struct Panel {
    /// Panel title.
    pub title: String,
    /// X-axis label.
    pub x_label: String,
    /// Y-axis label.
    pub y_label: String,
    /// (name, points).
    pub series: Vec<(String, Vec<(f64, f64)>)>,
    /// X positions of thin vertical lines.
    pub markers: Vec<f64>,
    /// Points drawn as dots in the first series' colour (e.g. segment boundaries on a map).
    pub dots: Vec<(f64, f64)>,
    /// Same scale on both axes.
    pub equal_axes: bool,
    /// X intervals shaded light grey behind the curves (GNSS outages).
    pub shaded: Vec<(f64, f64)>,
}

impl Panel {
    /// A panel of line series and nothing else (no markers, dots or shading, free axes).
    pub fn lines(
        title: &str,
        x_label: &str,
        y_label: &str,
        series: Vec<(String, Vec<(f64, f64)>)>,
    ) -> Self {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series,
            markers: Vec::new(),
            dots: Vec::new(),
            equal_axes: false,
            shaded: Vec::new(),
        }
    }
}

fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return (0.0, 1.0);
    }
    let size = lo.abs().max(hi.abs());
    // A series constant to rounding (a height held at 380 m, an error that is exactly 0) gets an axis
    // of ±1 % around it (±1 at zero), so that its ticks are distinct numbers.
    if hi - lo <= 1e-9 * size {
        let pad = if size > 0.0 { 0.01 * size } else { 1.0 };
        return (lo - pad, hi + pad);
    }
    let pad = (hi - lo) * 0.05;
    (lo - pad, hi + pad)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    p: &Panel,
    path: &Path,
) -> Result<()> {
    let err = |e: &dyn std::fmt::Debug| figure_error(path, e);
    let pts = || {
        p.series
            .iter()
            .flat_map(|(_, s)| s.iter())
            .chain(p.dots.iter())
    };
    let (mut x0, mut x1) = span(pts().map(|q| q.0));
    let (mut y0, mut y1) = span(pts().map(|q| q.1));
    let legend = p.series.len() > 1 || !p.series.first().is_some_and(|s| s.0.is_empty());
    if legend && !p.equal_axes {
        // Headroom above the curves for the legend in the upper left, so it covers none of them.
        y1 += 0.08 * (y1 - y0) * (p.series.len() as f64 + 1.0);
    }
    if p.equal_axes {
        let (w, h) = area.dim_in_pixel();
        let (dx, dy) = (x1 - x0, y1 - y0);
        let per_px = (dx / w as f64).max(dy / h as f64);
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        (x0, x1) = (cx - 0.5 * per_px * w as f64, cx + 0.5 * per_px * w as f64);
        (y0, y1) = (cy - 0.5 * per_px * h as f64, cy + 0.5 * per_px * h as f64);
    }
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(75)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .y_label_formatter(&|v| {
            // A tick at zero computed as ±1e-17: show it as 0.
            let v = &if v.abs() < 1e-9 * y0.abs().max(y1.abs()) {
                0.0
            } else {
                *v
            };
            if v.abs() >= 1e5 || (v.abs() < 1e-3 && *v != 0.0) {
                format!("{v:.1e}")
            } else {
                // Round away the binary noise of tick positions (0.1 + 0.2 …).
                format!("{}", (v * 1e6).round() / 1e6)
            }
        })
        .x_label_formatter(&|v| format!("{}", (v * 1e6).round() / 1e6))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(|e| err(&e))?;
    let shade = RGBColor(225, 225, 225);
    for (a, b) in &p.shaded {
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(a.max(x0), y0), (b.min(x1), y1)],
                shade.filled(),
            )))
            .map_err(|e| err(&e))?;
    }
    let grey = RGBColor(190, 190, 190);
    for m in &p.markers {
        chart
            .draw_series(LineSeries::new(
                vec![(*m, y0), (*m, y1)],
                grey.stroke_width(1),
            ))
            .map_err(|e| err(&e))?;
    }
    for (i, (name, s)) in p.series.iter().enumerate() {
        let colour = if p.series.len() > AXIS_COLOURS.len() {
            MORE_COLOURS[i % MORE_COLOURS.len()]
        } else {
            AXIS_COLOURS[i % AXIS_COLOURS.len()]
        };
        // Width 1: plotters' bitmap backend draws spikes at near-vertical steps of thicker lines. A
        // non-finite point breaks the line (a ±3σ pair is two lines of one name, not one closed
        // outline joined at the ends); the name is labelled once.
        let mut labelled = false;
        for piece in s
            .split(|q| !(q.0.is_finite() && q.1.is_finite()))
            .filter(|piece| !piece.is_empty())
        {
            let drawn = chart
                .draw_series(LineSeries::new(
                    piece.iter().copied(),
                    colour.stroke_width(1),
                ))
                .map_err(|e| err(&e))?;
            if !labelled {
                drawn.label(name.as_str()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], colour.stroke_width(2))
                });
                labelled = true;
            }
        }
    }
    if !p.dots.is_empty() {
        chart
            .draw_series(p.dots.iter().map(|&q| Circle::new(q, 3, BLACK.filled())))
            .map_err(|e| err(&e))?;
    }
    if legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| err(&e))?;
    }
    Ok(())
}

fn draw_all<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    panels: &[Panel],
    rows: usize,
    path: &Path,
) -> Result<()> {
    let err = |e: &dyn std::fmt::Debug| figure_error(path, e);
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root
        .titled(title, ("sans-serif", 24))
        .map_err(|e| err(&e))?;
    let cols = panels.len().div_ceil(rows);
    for (area, p) in root.split_evenly((rows, cols)).iter().zip(panels) {
        draw_panel(area, p, path)?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// Draws `panels` in `rows` rows into `stem`.png and `stem`.svg (paths given already staged).
pub fn figure(
    png: &Path,
    svg: &Path,
    title: &str,
    panels: &[Panel],
    rows: usize,
    size: (u32, u32),
) -> Result<()> {
    draw_all(png_area(png, size)?, title, panels, rows, png)?;
    draw_all(
        SVGBackend::new(svg, size).into_drawing_area(),
        title,
        panels,
        rows,
        svg,
    )?;
    Ok(())
}

/// A PNG file to draw on, with the bundled font registered.
#[cfg(not(target_arch = "wasm32"))]
fn png_area(
    path: &Path,
    size: (u32, u32),
) -> Result<DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>> {
    register_font();
    Ok(BitMapBackend::new(path, size).into_drawing_area())
}

/// In a browser there is no file to draw a PNG into (the page draws its own plots): the report's
/// figures are refused with the reason.
#[cfg(target_arch = "wasm32")]
fn png_area(
    path: &Path,
    _size: (u32, u32),
) -> Result<DrawingArea<SVGBackend<'_>, plotters::coord::Shift>> {
    Err(ReportError::Write(format!(
        "{}: PNG figures are not drawn in a browser",
        path.display()
    )))
}
