//! SVG plots for the report folder, drawn with plotters: the true against the estimated track
//! (as the thesis's Appendix A figures), errors, depth and roll against time, and the
//! difference between implementations on a log scale with its tolerance.
//!
//! Every plot has its legend in a panel of its own beside the data, units on both axes, GPS
//! fix records marked on tracks and surfaced periods shaded on time plots; a port is drawn
//! dashed over its solid reference twin. The canvas is 1200 × 800 px: plotters' SVG backend
//! writes integer pixel coordinates, so that is the resolution (0.4 ft on a 500-ft track).

use std::path::Path;

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::io::mission::FIX_PERIOD_GAP_S;

mod decimate;
pub use decimate::decimated;

/// How a line is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineStyle {
    Solid,
    /// A port over its reference twin: dashed, so that the twin underneath shows.
    Dashed,
}

/// One named line.
pub struct Series<'a> {
    pub name: &'a str,
    pub points: Vec<(f64, f64)>,
}

/// A plot: its lines (with styles), and what to mark.
pub struct Plot<'a> {
    pub title: String,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub series: Vec<(Series<'a>, LineStyle)>,
    pub equal_axes: bool,
    pub log_y: bool,
    /// Points marked with a small circle (GPS fix records on a track).
    pub markers: Vec<(f64, f64)>,
    pub markers_label: &'a str,
    /// x ranges shaded (surfaced periods on a time axis).
    pub spans: Vec<(f64, f64)>,
    /// Lines come in pairs that share a colour (a difference and its tolerance).
    pub paired: bool,
    /// Mark the first line's start (a square) and its direction (arrowheads along it).
    pub start_and_direction: bool,
    /// Said under the legend (e.g. which lines lie on their twins).
    pub note: String,
}

impl<'a> Plot<'a> {
    /// A plot of lines on linear axes, nothing marked or shaded.
    pub fn new(
        title: String,
        x_label: &'a str,
        y_label: &'a str,
        series: Vec<(Series<'a>, LineStyle)>,
    ) -> Self {
        Plot {
            title,
            x_label,
            y_label,
            series,
            equal_axes: false,
            log_y: false,
            markers: vec![],
            markers_label: "",
            spans: vec![],
            paired: false,
            start_and_direction: false,
            note: String::new(),
        }
    }

    fn colour(&self, k: usize) -> RGBColor {
        COLOURS[if self.paired { k / 2 } else { k } % COLOURS.len()]
    }
}

const COLOURS: [RGBColor; 8] = [
    BLACK,
    RED,
    BLUE,
    RGBColor(0, 140, 0),
    MAGENTA,
    RGBColor(0, 150, 160),
    RGBColor(200, 120, 0),
    RGBColor(120, 120, 120),
];
const SIZE: (u32, u32) = (1200, 800);
/// Tick labels and axis names: plotters writes 0.81 of the size asked, so 18 draws at 14.5 px
/// on the 1200-px canvas, 11 px or more wherever the plot is shown at least 910 px wide
/// (`tests/it/reproduce.rs` measures it in a browser).
const TICK_FONT: (&str, u32) = ("sans-serif", 18);
const AXIS_FONT: (&str, u32) = ("sans-serif", 19);
const LEGEND_WIDTH: u32 = 280;
/// The chart's margin and label areas (`axes`), and the height its 18-px caption takes (27 px:
/// plotters' own gap included, measured by `a_track_plot_draws_a_square_track_square`).
const MARGIN: u32 = 12;
const X_LABEL_AREA: u32 = 45;
const Y_LABEL_AREA: u32 = 80;
const CAPTION_HEIGHT: u32 = 27;

fn err(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::anyhow!("plot: {e}")
}

/// A plot's error writing its file (a full disk) names the file.
fn unwritten(path: &Path, e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::anyhow!("cannot write the plot {}: {e}", path.display())
}

/// Draws into an SVG of `size` held in memory, then writes it to `path`: plotters' own file
/// output drops the error of a write it buffered (a small plot on a full disk was an empty
/// file and a success).
fn svg_file(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend, Shift>) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        draw(&root)?;
        root.present().map_err(err)?;
    }
    std::fs::write(path, svg).map_err(|e| unwritten(path, e))
}

/// The largest magnitude a plot draws (and, on a log axis, the inverse of the smallest): far
/// beyond any navigation quantity, and far enough from the largest double that an axis's
/// padding and its ticks stay finite (plotters does not end on an infinite range). A point
/// beyond it — a run that blew up — is left out and counted in the legend.
pub const PLOTTABLE: f64 = 1e100;

/// Whether a point can be drawn on the plot's axes.
fn plottable(plot: &Plot, (a, b): (f64, f64)) -> bool {
    let within = |v: f64| v.abs() <= PLOTTABLE;
    within(a) && within(b) && (!plot.log_y || b >= 1.0 / PLOTTABLE)
}

/// How many points of the plot's lines cannot be drawn.
fn unplottable(plot: &Plot) -> usize {
    let points = plot.series.iter().flat_map(|(s, _)| &s.points).chain(&plot.markers);
    points.filter(|p| !plottable(plot, **p)).count()
}

fn bounds(plot: &Plot) -> ((f64, f64), (f64, f64)) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    for (s, _) in &plot.series {
        for &(a, b) in &s.points {
            if plottable(plot, (a, b)) {
                x = (x.0.min(a), x.1.max(a));
                y = (y.0.min(b), y.1.max(b));
            }
        }
    }
    let pad = |r: (f64, f64), log: bool| {
        if !r.0.is_finite() {
            return if log { (1e-12, 1.0) } else { (0.0, 1.0) };
        }
        if log {
            return (r.0 / 2.0, r.1 * 2.0);
        }
        // A flat line (a car's depth, 0 throughout) gets an axis of its own size, not one
        // of 10⁻¹² whose ticks all read alike.
        let d = if r.1 > r.0 { (r.1 - r.0) * 0.05 } else { r.0.abs().max(1.0) * 0.05 };
        (r.0 - d, r.1 + d)
    };
    (pad(x, false), pad(y, plot.log_y))
}

/// Draws the plot into an SVG file.
pub fn draw(path: &Path, plot: &Plot) -> anyhow::Result<()> {
    let ((mut x0, mut x1), (mut y0, mut y1)) = bounds(plot);
    if plot.equal_axes {
        // Equal feet per pixel on both axes: the plotting area is not square.
        let w = (SIZE.0 - LEGEND_WIDTH - 2 * MARGIN - Y_LABEL_AREA) as f64;
        let h = (SIZE.1 - 2 * MARGIN - X_LABEL_AREA - CAPTION_HEIGHT) as f64;
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        let scale = ((x1 - x0) / w).max((y1 - y0) / h);
        (x0, x1, y0, y1) = (
            cx - scale * w / 2.0,
            cx + scale * w / 2.0,
            cy - scale * h / 2.0,
            cy + scale * h / 2.0,
        );
    }
    svg_file(path, SIZE, |root| {
        root.fill(&WHITE).map_err(err)?;
        let (area, legend) = root.split_horizontally(SIZE.0 - LEGEND_WIDTH);
        if plot.log_y {
            chart(&area, plot, x0..x1, (y0..y1).log_scale())?;
        } else {
            chart(&area, plot, x0..x1, y0..y1)?;
        }
        draw_legend(&legend, plot)?;
        Ok(())
    })
}

fn chart<'a, Y>(
    area: &DrawingArea<SVGBackend<'a>, Shift>,
    plot: &Plot,
    x: std::ops::Range<f64>,
    y: Y,
) -> anyhow::Result<()>
where
    Y: AsRangedCoord<Value = f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let log = |v: &f64| format!("{v:.0e}");
    let plain = |v: &f64| tick_label(*v);
    let y_format: &dyn Fn(&f64) -> String = if plot.log_y { &log } else { &plain };
    let labels = Axes { title: &plot.title, x_label: plot.x_label, y_label: plot.y_label };
    let mut chart = axes(area, &labels, x, y, &plain, y_format, None)?;
    let y = (chart.y_range().start, chart.y_range().end);
    shade(&mut chart, &plot.spans, y)?;
    for (k, (s, style)) in plot.series.iter().enumerate() {
        let colour = plot.colour(k).stroke_width(2);
        let points: Vec<(f64, f64)> =
            s.points.iter().copied().filter(|p| plottable(plot, *p)).collect();
        // Two pixels a bin: the envelope drawn is exact to the 2 px of a 2-px stroke.
        let points = decimated(points, (SIZE.0 - LEGEND_WIDTH) as usize / 2);
        match style {
            LineStyle::Solid => chart.draw_series(LineSeries::new(points, colour)).map(|_| ()),
            LineStyle::Dashed => {
                chart.draw_series(DashedLineSeries::new(points, 6, 5, colour)).map(|_| ())
            }
        }
        .map_err(err)?;
    }
    let marker = |&p| Circle::new(p, 6, RGBColor(0, 90, 200).stroke_width(2));
    let markers = plot.markers.iter().filter(|p| plottable(plot, **p));
    chart.draw_series(markers.map(marker)).map_err(err)?;
    match plot.series.first() {
        Some((first, _)) if plot.start_and_direction => {
            let feet_per_px = (chart.x_range().end - chart.x_range().start)
                / f64::from(SIZE.0 - LEGEND_WIDTH - 100);
            start_and_direction(&mut chart, &first.points, feet_per_px)
        }
        _ => Ok(()),
    }
}

/// A track's start (a filled square) and its direction (arrowheads along it).
fn start_and_direction<Y: Ranged<ValueType = f64>>(
    chart: &mut Chart<'_, '_, RangedCoordf64, Y>,
    points: &[(f64, f64)],
    feet_per_px: f64,
) -> anyhow::Result<()> {
    let points: Vec<(f64, f64)> =
        points.iter().copied().filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
    if let Some(&(x, y)) = points.first() {
        let h = 6.0 * feet_per_px;
        let square = Rectangle::new([(x - h, y - h), (x + h, y + h)], BLACK.filled());
        chart.draw_series(std::iter::once(square)).map_err(err)?;
    }
    let arrows = arrowheads(&points, 5, 14.0 * feet_per_px);
    chart.draw_series(arrows.into_iter().map(|a| Polygon::new(a, BLACK.filled()))).map_err(err)?;
    Ok(())
}

/// An SVG chart with its coordinates.
type Chart<'a, 'b, X, Y> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<X, Y>>;

/// A plot's title and axis names.
struct Axes<'l> {
    title: &'l str,
    x_label: &'l str,
    y_label: &'l str,
}

/// The chart every plot draws on: caption, label areas, tick and axis fonts, no grid.
fn axes<'a, 'b, X, Y>(
    area: &'a DrawingArea<SVGBackend<'b>, Shift>,
    labels: &Axes,
    x: X,
    y: Y,
    x_format: &dyn Fn(&f64) -> String,
    y_format: &dyn Fn(&f64) -> String,
    x_ticks: Option<usize>,
) -> anyhow::Result<Chart<'a, 'b, X::CoordDescType, Y::CoordDescType>>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let mut chart = ChartBuilder::on(area)
        .caption(labels.title, ("sans-serif", 18))
        .margin(MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(x, y)
        .map_err(err)?;
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(labels.x_label)
        .y_desc(labels.y_label)
        .x_label_formatter(x_format)
        .y_label_formatter(y_format)
        .label_style(TICK_FONT)
        .axis_desc_style(AXIS_FONT)
        .light_line_style(WHITE.mix(0.0));
    if let Some(n) = x_ticks {
        mesh.x_labels(n);
    }
    mesh.draw().map_err(err)?;
    Ok(chart)
}

/// The surfaced periods, shaded over the whole height `(y0, y1)`.
fn shade<Y: Ranged<ValueType = f64>>(
    chart: &mut Chart<'_, '_, RangedCoordf64, Y>,
    spans: &[(f64, f64)],
    (y0, y1): (f64, f64),
) -> anyhow::Result<()> {
    let fill = RGBColor(120, 170, 255).mix(0.18).filled();
    let rectangles = spans.iter().map(|&(a, b)| Rectangle::new([(a, y0), (b, y1)], fill));
    chart.draw_series(rectangles).map_err(err)?;
    Ok(())
}

/// `count` arrowheads of length `size` along a line at even shares of its length, each
/// pointing the way the line goes (data coordinates, equal scales).
pub fn arrowheads(points: &[(f64, f64)], count: usize, size: f64) -> Vec<Vec<(f64, f64)>> {
    let lengths: Vec<f64> =
        points.windows(2).map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1)).collect();
    let total: f64 = lengths.iter().sum();
    if total <= 0.0 || !total.is_finite() {
        return vec![];
    }
    let mut out = vec![];
    let (mut walked, mut k) = (0.0, 0);
    for (i, l) in lengths.iter().enumerate() {
        while k < count && walked + l >= total * (k as f64 + 0.5) / count as f64 {
            if *l > 0.0 {
                let (a, b) = (points[i], points[i + 1]);
                let u = ((b.0 - a.0) / l, (b.1 - a.1) / l);
                let f = (total * (k as f64 + 0.5) / count as f64 - walked) / l;
                let tip = (a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1));
                let back = (tip.0 - size * u.0, tip.1 - size * u.1);
                let w = size * 0.45;
                out.push(vec![
                    tip,
                    (back.0 - w * u.1, back.1 + w * u.0),
                    (back.0 + w * u.1, back.1 - w * u.0),
                ]);
            }
            k += 1;
        }
        walked += l;
    }
    out
}

/// The legend, beside the data.
/// An axis tick's text: six significant digits, trailing zeros dropped (a tick at 0.4 computed
/// as 0.39999999999999994 reads 0.4).
pub fn tick_label(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v == 0.0 { "0".into() } else { format!("{v}") };
    }
    if v.abs() >= 1e9 {
        // Beyond a navigation scale: six significant digits as a power of ten.
        let text = format!("{v:.5e}");
        let (mantissa, exponent) = text.split_once('e').expect("an exponent");
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        return format!("{mantissa}e{exponent}");
    }
    let decimals = (5 - v.abs().log10().floor() as i32).clamp(0, 12) as usize;
    let text = format!("{v:.decimals$}");
    let text =
        if text.contains('.') { text.trim_end_matches('0').trim_end_matches('.') } else { &text };
    if text == "-0" {
        "0".into()
    } else {
        text.to_string()
    }
}

fn draw_legend(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    plot: &Plot,
) -> anyhow::Result<()> {
    let font = ("sans-serif", 15).into_font();
    let mut y = 60;
    for (k, (s, style)) in plot.series.iter().enumerate() {
        let colour = plot.colour(k);
        let line = [(10, y), (50, y)];
        match style {
            LineStyle::Solid => {
                area.draw(&PathElement::new(line, colour.stroke_width(2))).map_err(err)?
            }
            LineStyle::Dashed => area
                .draw(&PathElement::new(vec![(10, y), (22, y)], colour.stroke_width(2)))
                .and_then(|_| {
                    area.draw(&PathElement::new(vec![(30, y), (42, y)], colour.stroke_width(2)))
                })
                .map_err(err)?,
        }
        area.draw(&Text::new(s.name.to_string(), (58, y - 8), font.clone())).map_err(err)?;
        y += 24;
    }
    if !plot.markers.is_empty() {
        area.draw(&Circle::new((30, y), 6, RGBColor(0, 90, 200).stroke_width(2))).map_err(err)?;
        area.draw(&Text::new(plot.markers_label.to_string(), (58, y - 8), font.clone()))
            .map_err(err)?;
        y += 24;
    }
    if !plot.spans.is_empty() {
        area.draw(&Rectangle::new(
            [(10, y - 7), (50, y + 7)],
            RGBColor(120, 170, 255).mix(0.18).filled(),
        ))
        .map_err(err)?;
        area.draw(&Text::new("periods of GPS fixes".to_string(), (58, y - 8), font.clone()))
            .map_err(err)?;
        y += 24;
    }
    if plot.start_and_direction {
        area.draw(&Rectangle::new([(24, y - 6), (36, y + 6)], BLACK.filled())).map_err(err)?;
        area.draw(&Text::new("start; arrows: direction".to_string(), (58, y - 8), font.clone()))
            .map_err(err)?;
        y += 24;
    }
    let hidden = unplottable(plot);
    let said = if hidden == 0 {
        plot.note.clone()
    } else {
        format!(
            "{} {hidden} points beyond ±{PLOTTABLE:e} (or not finite) are not drawn.",
            plot.note
        )
    };
    for line in wrap(&said, 30) {
        y += 20;
        area.draw(&Text::new(line, (10, y - 8), font.clone())).map_err(err)?;
    }
    Ok(())
}

/// `text` in lines of at most about `width` characters, broken at spaces.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = vec![];
    for word in text.split_whitespace() {
        match lines.last_mut() {
            Some(line) if line.chars().count() + 1 + word.chars().count() <= width => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

/// A plain plot of solid lines (the Appendix A figures).
pub fn line_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    equal_axes: bool,
) -> anyhow::Result<()> {
    let series = series
        .iter()
        .map(|s| (Series { name: s.name, points: s.points.clone() }, LineStyle::Solid))
        .collect();
    draw(path, &Plot { equal_axes, ..Plot::new(title.to_string(), x_label, y_label, series) })
}

/// A quantity over many runs along one x axis: its median and a band between two quantiles.
pub struct Band<'a> {
    pub name: &'a str,
    /// (x, low, median, high), x increasing.
    pub points: Vec<(f64, f64, f64, f64)>,
}

/// Bands (shaded) with their medians (lines) against x, the surfaced `spans` shaded apart.
pub fn band_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    bands: &[Band],
    spans: Vec<(f64, f64)>,
) -> anyhow::Result<()> {
    let finite = |p: &&(f64, f64, f64, f64)| {
        p.0.is_finite() && p.1.is_finite() && p.2.is_finite() && p.3.is_finite()
    };
    // The bounds come from the outline series; only the medians are drawn as lines.
    let outline: Vec<(Series, LineStyle)> = bands
        .iter()
        .map(|b| {
            (
                Series {
                    name: b.name,
                    points: b
                        .points
                        .iter()
                        .filter(finite)
                        .flat_map(|p| [(p.0, p.1), (p.0, p.3)])
                        .collect(),
                },
                LineStyle::Solid,
            )
        })
        .collect();
    let plot = Plot { spans, ..Plot::new(title.to_string(), x_label, y_label, outline) };
    let ((x0, x1), (y0, y1)) = bounds(&plot);
    svg_file(path, SIZE, |root| {
        root.fill(&WHITE).map_err(err)?;
        let (area, legend) = root.split_horizontally(SIZE.0 - LEGEND_WIDTH);
        let plain = |v: &f64| tick_label(*v);
        let labels = Axes { title, x_label, y_label };
        let mut chart = axes(&area, &labels, x0..x1, y0..y1, &plain, &plain, None)?;
        shade(&mut chart, &plot.spans, (y0, y1))?;
        let columns = (SIZE.0 - LEGEND_WIDTH) as usize / 2;
        for (k, band) in bands.iter().enumerate() {
            let colour = plot.colour(k);
            let points: Vec<(f64, f64, f64, f64)> =
                band.points.iter().filter(finite).copied().collect();
            let (low, high) = band_envelope(&points, columns);
            let outline: Vec<(f64, f64)> = low.into_iter().chain(high.into_iter().rev()).collect();
            chart
                .draw_series(std::iter::once(Polygon::new(outline, colour.mix(0.2).filled())))
                .map_err(err)?;
            let median = decimated(points.iter().map(|p| (p.0, p.2)).collect(), columns);
            chart.draw_series(LineSeries::new(median, colour.stroke_width(2))).map_err(err)?;
        }
        draw_legend(&legend, &plot)?;
        Ok(())
    })
}

/// A polyline of (x, y) points.
pub type Line = Vec<(f64, f64)>;

/// A dot plot: one row per labelled run, a dot per value (coloured by its place: surfacing 1,
/// 2, 3, … as the legend above the rows says), the label above each row.
pub fn dot_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    rows: &[(String, Vec<f64>)],
    legend: &str,
) -> anyhow::Result<()> {
    let hi =
        rows.iter().flat_map(|r| &r.1).filter(|v| v.is_finite()).fold(0.0_f64, |a, v| a.max(*v));
    let (lo, hi) = (0.0, hi + 0.08 * hi.max(1.0));
    let n = rows.len().max(1);
    svg_file(path, (SIZE.0, 150 + 50 * n as u32), |root| {
        root.fill(&WHITE).map_err(err)?;
        let plain = |v: &f64| tick_label(*v);
        let none = |_: &f64| String::new();
        let labels = Axes { title, x_label, y_label: "" };
        let mut chart = axes(root, &labels, lo..hi, -0.5..n as f64 + 0.5, &plain, &none, None)?;
        let font = ("sans-serif", 16).into_font();
        let top = n as f64 + 0.1;
        chart
            .draw_series(std::iter::once(Text::new(
                legend.to_string(),
                (lo + 0.01 * (hi - lo), top),
                font.clone(),
            )))
            .map_err(err)?;
        for (k, (label, values)) in rows.iter().enumerate() {
            let y = (n - 1 - k) as f64;
            chart
                .draw_series(std::iter::once(Text::new(
                    label.clone(),
                    (lo + 0.01 * (hi - lo), y + 0.55),
                    font.clone(),
                )))
                .map_err(err)?;
            for (j, v) in values.iter().enumerate().filter(|(_, v)| v.is_finite()) {
                chart
                    .draw_series(std::iter::once(Circle::new(
                        (*v, y),
                        6,
                        COLOURS[(j + 1) % COLOURS.len()].filled(),
                    )))
                    .map_err(err)?;
            }
        }
        Ok(())
    })
}

/// A band's lower and upper edges at about two points a pixel column: each bin of records
/// keeps the lowest low and the highest high across its whole span, so no peak is cut.
pub fn band_envelope(points: &[(f64, f64, f64, f64)], columns: usize) -> (Line, Line) {
    let every = points.len().div_ceil(2 * columns.max(1)).max(1);
    let (mut low, mut high) = (vec![], vec![]);
    for bin in points.chunks(every) {
        let (first, last) = (bin[0].0, bin[bin.len() - 1].0);
        let lowest = bin.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let highest = bin.iter().map(|p| p.3).fold(f64::NEG_INFINITY, f64::max);
        low.extend([(first, lowest), (last, lowest)]);
        high.extend([(first, highest), (last, highest)]);
    }
    (low, high)
}

/// Box plots side by side, one per labelled group of values: the box from the 25 % to the 75 %
/// quantile with the median across it, whiskers to the 5 % and 95 % (nearest rank).
pub fn box_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    groups: &[(String, Vec<f64>)],
) -> anyhow::Result<()> {
    let q = |v: &[f64], p: f64| crate::judge::compare::quantile(v, p).unwrap_or(f64::NAN);
    let stats: Vec<[f64; 5]> = groups
        .iter()
        .map(|(_, v)| [q(v, 0.05), q(v, 0.25), q(v, 0.5), q(v, 0.75), q(v, 0.95)])
        .collect();
    let (lo, hi) = stats
        .iter()
        .flatten()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    let (lo, hi) =
        if lo.is_finite() { (lo.min(0.0), hi + 0.05 * (hi - lo).max(1.0)) } else { (0.0, 1.0) };
    svg_file(path, SIZE, |root| {
        root.fill(&WHITE).map_err(err)?;
        let n = groups.len().max(1) as f64;
        let name = |x: &f64| {
            let k = x.round();
            if (x - k).abs() < 1e-6 && k >= 0.0 {
                groups.get(k as usize).map(|g| g.0.clone()).unwrap_or_default()
            } else {
                String::new()
            }
        };
        let plain = |v: &f64| tick_label(*v);
        let labels = Axes { title, x_label, y_label };
        let ticks = Some(groups.len() * 2 + 1);
        let mut chart = axes(root, &labels, -0.5..n - 0.5, lo..hi, &name, &plain, ticks)?;
        for (k, [p5, p25, p50, p75, p95]) in stats.iter().copied().enumerate() {
            if !p50.is_finite() {
                continue;
            }
            let (x, w) = (k as f64, 0.3);
            let colour = COLOURS[2];
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x - w, p25), (x + w, p75)],
                    colour.mix(0.2).filled(),
                )))
                .map_err(err)?;
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x - w, p25), (x + w, p75)],
                    colour.stroke_width(2),
                )))
                .map_err(err)?;
            for segment in [
                vec![(x - w, p50), (x + w, p50)],
                vec![(x, p75), (x, p95)],
                vec![(x, p25), (x, p5)],
                vec![(x - w / 2.0, p95), (x + w / 2.0, p95)],
                vec![(x - w / 2.0, p5), (x + w / 2.0, p5)],
            ] {
                chart
                    .draw_series(std::iter::once(PathElement::new(segment, BLACK.stroke_width(2))))
                    .map_err(err)?;
            }
        }
        Ok(())
    })
}

/// One row of a forest plot: a paired difference's median and 95 % CI, and the band ± `band`
/// inside which it is not perceptible.
pub struct ForestRow<'a> {
    pub label: &'a str,
    pub median: f64,
    pub low: f64,
    pub high: f64,
    pub band: f64,
}

/// A forest plot: each row's CI as a line with its median as a dot, over its perceptible band
/// (shaded) and the zero line; the label above each row. A verdict on "perceptible" reads
/// directly off it: a CI wholly outside its band, wholly inside, or across the edge.
pub fn forest_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    rows: &[ForestRow],
) -> anyhow::Result<()> {
    let finite = |v: f64| v.is_finite().then_some(v);
    let (lo, hi) = rows
        .iter()
        .flat_map(|r| [finite(r.low), finite(r.high), finite(-r.band), finite(r.band)])
        .flatten()
        .fold((0.0_f64, 0.0_f64), |(a, b), v| (a.min(v), b.max(v)));
    let pad = 0.08 * (hi - lo).max(1.0);
    let (lo, hi) = (lo - pad, hi + pad);
    let n = rows.len().max(1);
    let height = 130 + 56 * n as u32;
    svg_file(path, (SIZE.0, height), |root| {
        root.fill(&WHITE).map_err(err)?;
        let plain = |v: &f64| tick_label(*v);
        let none = |_: &f64| String::new();
        let labels = Axes { title, x_label, y_label: "" };
        let mut chart = axes(root, &labels, lo..hi, -0.5..n as f64 - 0.25, &plain, &none, None)?;
        let zero =
            PathElement::new(vec![(0.0, -0.5), (0.0, n as f64 - 0.25)], BLACK.stroke_width(1));
        chart.draw_series(std::iter::once(zero)).map_err(err)?;
        let font = ("sans-serif", 16).into_font();
        for (k, r) in rows.iter().enumerate() {
            let y = (n - 1 - k) as f64;
            let band = Rectangle::new(
                [(-r.band, y - 0.18), (r.band, y + 0.18)],
                COLOURS[0].mix(0.18).filled(),
            );
            chart.draw_series(std::iter::once(band)).map_err(err)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    r.label.to_string(),
                    (lo + 0.01 * (hi - lo), y + 0.6),
                    font.clone(),
                )))
                .map_err(err)?;
            if let (Some(low), Some(high), Some(median)) =
                (finite(r.low), finite(r.high), finite(r.median))
            {
                let ci = PathElement::new(vec![(low, y), (high, y)], BLACK.stroke_width(3));
                chart.draw_series(std::iter::once(ci)).map_err(err)?;
                chart
                    .draw_series(std::iter::once(Circle::new((median, y), 6, COLOURS[1].filled())))
                    .map_err(err)?;
            }
        }
        Ok(())
    })
}

/// The surfaced periods of a mission: the spans of consecutive fixes (at most
/// [`FIX_PERIOD_GAP_S`] apart).
pub fn surfaced_spans(fixes: &[f64]) -> Vec<(f64, f64)> {
    let mut spans: Vec<(f64, f64)> = vec![];
    for &t in fixes {
        match spans.last_mut() {
            Some(last) if t - last.1 <= FIX_PERIOD_GAP_S => last.1 = t,
            _ => spans.push((t, t)),
        }
    }
    spans
}

#[cfg(test)]
mod tests;
