//! Figures in the spirit of the paper's Figures 3-7, drawn with plotters to PNG (1600 x 1000 px)
//! and SVG from the same description.
//!
//! Conventions in every figure: unassisted runs dark grey, assisted runs blue; loads by line style
//! (0 kg solid, 2 kg dashed, 5 kg dotted); one legend strip under the title, never over the data.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use exo_sim::results::{ConditionResult, Speed, StudyResults, format_load_kg};

use crate::ReportError;

/// Figure size in pixels (PNG and SVG canvas).
const SIZE: (u32, u32) = (1600, 1000);

/// The figures written by [`render_figures`]: (file stem, title).
pub const FIGURES: [(&str, &str); 6] = [
    ("fig3_reference", "Reference trajectories and tracking error"),
    ("fig4_activations_fast", "Muscle activations, fast flexion"),
    ("fig4_activations_slow", "Muscle activations, slow flexion"),
    ("fig5_moment_metabolics", "Muscle joint moment and metabolic rate"),
    ("fig6_activation_rms", "RMS muscle activations"),
    ("fig7_forces", "Joint reaction force and strap interaction forces"),
];

/// One rendered figure.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureFile {
    /// File stem, e.g. `fig3_reference`.
    pub stem: String,
    /// Title drawn on the figure.
    pub title: String,
    /// Caption for the HTML page (what is shown, how to read it).
    pub caption: String,
    /// The PNG file.
    pub png: PathBuf,
    /// The SVG file.
    pub svg: PathBuf,
}

// colours: Okabe-Ito palette (colour-blind safe) plus a dark grey
const UNASSISTED: RGBColor = RGBColor(85, 85, 85);
const ASSISTED: RGBColor = RGBColor(0, 114, 178);
const FAST: RGBColor = RGBColor(213, 94, 0);
const SLOW: RGBColor = RGBColor(0, 158, 115);
const NORMAL: RGBColor = RGBColor(204, 121, 167);
const SHEAR: RGBColor = RGBColor(230, 159, 0);
const INK: RGBColor = RGBColor(30, 30, 30);
const MUTED: RGBColor = RGBColor(90, 90, 90);
const GRID_LIGHT: RGBColor = RGBColor(238, 238, 238);
const GRID_BOLD: RGBColor = RGBColor(210, 210, 210);

const FONT: &str = "sans-serif";

/// Line dash patterns (pixel lengths of dash and gap).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Dash {
    Solid,
    Dashed,
    Dotted,
    Long,
}

impl Dash {
    fn for_index(i: usize) -> Dash {
        [Dash::Solid, Dash::Dashed, Dash::Dotted, Dash::Long][i % 4]
    }
    fn pattern(self) -> Option<(i32, i32)> {
        match self {
            Dash::Solid => None,
            Dash::Dashed => Some((14, 8)),
            Dash::Dotted => Some((3, 5)),
            Dash::Long => Some((26, 8)),
        }
    }
}

struct Line {
    x: Vec<f64>,
    y: Vec<f64>,
    color: RGBColor,
    dash: Dash,
    width: u32,
}

struct LinePanel {
    title: String,
    x_label: String,
    y_label: String,
    lines: Vec<Line>,
    x_range: (f64, f64),
    y_range: (f64, f64),
    zero_line: bool,
}

struct BarSeries {
    color: RGBColor,
    values: Vec<f64>,
}

struct BarPanel {
    title: String,
    y_label: String,
    categories: Vec<String>,
    /// Series drawn side by side inside each category; `None` leaves a gap.
    series: Vec<Option<BarSeries>>,
    y_max: f64,
}

enum Swatch {
    Line(RGBColor, Dash),
    Bar(RGBColor),
}

struct LegendEntry {
    label: String,
    swatch: Swatch,
}

enum Cell {
    Line(LinePanel),
    Bar(BarPanel),
    Stack(Vec<LinePanel>),
    Legend(String, Vec<LegendEntry>),
}

struct Row {
    weights: Vec<f64>,
    cells: Vec<Cell>,
}

struct Figure {
    title: String,
    subtitle: String,
    legend: Vec<LegendEntry>,
    rows: Vec<Row>,
}

static FONTS: OnceLock<bool> = OnceLock::new();

/// Register DejaVu Sans (regular and bold) as plotters' `sans-serif` family, once.
fn register_fonts() -> Result<(), ReportError> {
    let ok = *FONTS.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok()
            && plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold()).is_ok()
    });
    if ok { Ok(()) } else { Err(ReportError::Font("DejaVu Sans")) }
}

fn font(size: f64) -> TextStyle<'static> {
    TextStyle::from(FontDesc::new(FontFamily::SansSerif, size, FontStyle::Normal)).color(&INK)
}

fn bold(size: f64) -> TextStyle<'static> {
    TextStyle::from(FontDesc::new(FontFamily::SansSerif, size, FontStyle::Bold)).color(&INK)
}

/// Tick label: at most 4 decimals, trailing zeros trimmed, no `-0`.
fn tick(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    if s == "-0" { "0".into() } else { s.replace('-', "\u{2212}") }
}

/// Finite (min, max) over the y values of some lines.
fn y_extent<'a>(lines: impl IntoIterator<Item = &'a Line>) -> Option<(f64, f64)> {
    let mut ext: Option<(f64, f64)> = None;
    for l in lines {
        for v in l.y.iter().filter(|v| v.is_finite()) {
            ext = Some(ext.map_or((*v, *v), |(a, b)| (a.min(*v), b.max(*v))));
        }
    }
    ext
}

/// Padded axis range; `include_zero` extends it to 0.
fn padded(ext: Option<(f64, f64)>, include_zero: bool) -> (f64, f64) {
    let (mut lo, mut hi) = ext.unwrap_or((0.0, 1.0));
    if include_zero {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    if hi - lo < 1e-12 {
        let d = if hi.abs() > 1e-12 { hi.abs() * 0.1 } else { 1.0 };
        lo -= d;
        hi += d;
    }
    let pad = 0.06 * (hi - lo);
    let lo2 = if include_zero && lo >= 0.0 { 0.0 } else { lo - pad };
    (lo2, hi + pad)
}

/// Give every panel of a set the same y range (union of their data).
fn share_y(panels: &mut [&mut LinePanel], include_zero: bool) {
    let ext = y_extent(panels.iter().flat_map(|p| p.lines.iter()));
    let r = padded(ext, include_zero);
    for p in panels.iter_mut() {
        p.y_range = r;
    }
}

fn x_extent(lines: &[Line]) -> (f64, f64) {
    let mut hi = f64::NEG_INFINITY;
    let mut lo = f64::INFINITY;
    for l in lines {
        for v in l.x.iter().filter(|v| v.is_finite()) {
            hi = hi.max(*v);
            lo = lo.min(*v);
        }
    }
    if hi > lo { (lo, hi) } else { (0.0, 1.0) }
}

fn new_panel(title: String, x_label: &str, y_label: &str, lines: Vec<Line>, include_zero: bool) -> LinePanel {
    let x_range = x_extent(&lines);
    let y_range = padded(y_extent(lines.iter()), include_zero);
    LinePanel { title, x_label: x_label.into(), y_label: y_label.into(), lines, x_range, y_range, zero_line: false }
}

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Split an area into columns with these relative widths.
fn split_cols<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, weights: &[f64]) -> Vec<DrawingArea<DB, Shift>> {
    let total: f64 = weights.iter().sum::<f64>().max(1e-9);
    let w = area.dim_in_pixel().0 as f64;
    let mut out = Vec::new();
    let mut rest = area.clone();
    for (i, wt) in weights.iter().enumerate() {
        if i + 1 == weights.len() {
            out.push(rest.clone());
            break;
        }
        let (a, b) = rest.split_horizontally((w * wt / total).round() as i32);
        out.push(a);
        rest = b;
    }
    out
}

/// Scale a pixel length by the render scale `k` (2 for the supersampled PNG, 1 for SVG).
fn z(k: f64, v: f64) -> i32 {
    (v * k).round() as i32
}

fn line_style(color: RGBColor, width: f64, k: f64) -> ShapeStyle {
    ShapeStyle { color: color.to_rgba(), filled: false, stroke_width: z(k, width).max(1) as u32 }
}

fn draw_path<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pts: Vec<(i32, i32)>,
    color: RGBColor,
    width: f64,
    dash: Dash,
    k: f64,
) -> Result<(), String> {
    let style = line_style(color, width, k);
    match dash.pattern() {
        None => area.draw(&PathElement::new(pts, style)).map_err(err),
        Some((d, g)) => area.draw(&DashedPathElement::new(pts, z(k, d as f64), z(k, g as f64), style)).map_err(err),
    }
}

fn mesh_label_sizes(k: f64) -> (TextStyle<'static>, TextStyle<'static>) {
    (font(20.0 * k), font(19.0 * k))
}

/// Panel title centred over the plotting region; returns the area left for the chart.
fn panel_title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    left: f64,
    right: f64,
    k: f64,
) -> Result<DrawingArea<DB, Shift>, String> {
    let (w, _) = area.dim_in_pixel();
    let (top, rest) = area.split_vertically(z(k, 36.0));
    let cx = (z(k, left) + (w as i32 - z(k, right))) / 2;
    top.draw(&Text::new(title.to_string(), (cx, z(k, 20.0)), bold(22.0 * k).pos(Pos::new(HPos::Center, VPos::Center))))
        .map_err(err)?;
    Ok(rest)
}

const Y_LABEL_AREA: f64 = 96.0;

fn draw_line_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &LinePanel, k: f64) -> Result<(), String> {
    let (x0, x1) = p.x_range;
    let (y0, y1) = p.y_range;
    let area = &panel_title(area, &p.title, 8.0 + Y_LABEL_AREA, 26.0, k)?;
    let mut chart = ChartBuilder::on(area)
        .margin_top(z(k, 12.0))
        .margin_bottom(z(k, 6.0))
        .margin_left(z(k, 8.0))
        .margin_right(z(k, 26.0))
        .x_label_area_size(z(k, 64.0))
        .y_label_area_size(z(k, Y_LABEL_AREA))
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    let xf = |v: &f64| tick(*v);
    let yf = |v: &f64| tick(*v);
    let (desc, labels) = mesh_label_sizes(k);
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .axis_desc_style(desc)
        .label_style(labels)
        .x_labels(7)
        .y_labels(6)
        .max_light_lines(1)
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .light_line_style(line_style(GRID_LIGHT, 1.0, k))
        .bold_line_style(line_style(GRID_BOLD, 1.0, k))
        .axis_style(line_style(MUTED, 1.0, k))
        .set_all_tick_mark_size(z(k, 5.0))
        .draw()
        .map_err(err)?;
    if p.zero_line && y0 < 0.0 && y1 > 0.0 {
        chart
            .draw_series(std::iter::once(PathElement::new(vec![(x0, 0.0), (x1, 0.0)], line_style(MUTED, 1.0, k))))
            .map_err(err)?;
    }
    for l in &p.lines {
        // a non-finite sample breaks the line rather than joining across it
        let mut segs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for (x, y) in l.x.iter().zip(&l.y) {
            if x.is_finite() && y.is_finite() {
                if let Some(s) = segs.last_mut() {
                    s.push((*x, y.clamp(y0 - (y1 - y0), y1 + (y1 - y0))));
                }
            } else if segs.last().is_some_and(|s| !s.is_empty()) {
                segs.push(Vec::new());
            }
        }
        for s in segs.into_iter().filter(|s| s.len() > 1) {
            // dots carry less ink than dashes: draw them a little heavier
            let w = l.width as f64 + if l.dash == Dash::Dotted { 0.8 } else { 0.0 };
            let style = line_style(l.color, w, k);
            match l.dash.pattern() {
                None => chart.draw_series(std::iter::once(PathElement::new(s, style))).map_err(err)?,
                Some((d, g)) => chart
                    .draw_series(std::iter::once(DashedPathElement::new(s, z(k, d as f64), z(k, g as f64), style)))
                    .map_err(err)?,
            };
        }
    }
    if p.lines.is_empty() {
        let (w, h) = area.dim_in_pixel();
        area.draw(&Text::new(
            "no data",
            (w as i32 / 2, h as i32 / 2),
            font(20.0 * k).pos(Pos::new(HPos::Center, VPos::Center)),
        ))
        .map_err(err)?;
    }
    Ok(())
}

fn draw_bar_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &BarPanel, k: f64) -> Result<(), String> {
    let n = p.categories.len().max(1) as f64;
    let area = &panel_title(area, &p.title, 8.0 + Y_LABEL_AREA, 20.0, k)?;
    let mut chart = ChartBuilder::on(area)
        .margin_top(z(k, 12.0))
        .margin_bottom(z(k, 6.0))
        .margin_left(z(k, 8.0))
        .margin_right(z(k, 20.0))
        .x_label_area_size(z(k, 48.0))
        .y_label_area_size(z(k, Y_LABEL_AREA))
        .build_cartesian_2d(-0.5..(n - 0.5), 0.0..p.y_max)
        .map_err(err)?;
    let yf = |v: &f64| tick(*v);
    let (desc, labels) = mesh_label_sizes(k);
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .x_label_formatter(&|_| String::new())
        .y_desc(p.y_label.as_str())
        .axis_desc_style(desc)
        .label_style(labels)
        .y_labels(6)
        .max_light_lines(0)
        .y_label_formatter(&yf)
        .bold_line_style(line_style(GRID_BOLD, 1.0, k))
        .axis_style(line_style(MUTED, 1.0, k))
        .set_all_tick_mark_size(z(k, 5.0))
        .draw()
        .map_err(err)?;
    // bars: the series side by side over 80 % of each category's width
    let ns = p.series.len().max(1) as f64;
    let bw = 0.8 / ns;
    for (si, s) in p.series.iter().enumerate() {
        let Some(s) = s else { continue };
        let rects = s.values.iter().enumerate().filter(|(_, v)| v.is_finite()).map(|(ci, v)| {
            let left = ci as f64 - 0.4 + si as f64 * bw;
            Rectangle::new([(left + 0.06 * bw, 0.0), (left + 0.94 * bw, v.min(p.y_max))], s.color.filled())
        });
        chart.draw_series(rects).map_err(err)?;
    }
    // category names centred under each group, in the label area
    let base = area.get_base_pixel();
    for (ci, name) in p.categories.iter().enumerate() {
        let (px, py) = chart.backend_coord(&(ci as f64, 0.0));
        area.draw(&Text::new(
            name.clone(),
            (px - base.0, py - base.1 + z(k, 10.0)),
            font(19.0 * k).pos(Pos::new(HPos::Center, VPos::Top)),
        ))
        .map_err(err)?;
    }
    Ok(())
}

/// Room a swatch takes in unscaled px (labels start after it, so they line up).
fn swatch_width(s: &Swatch) -> f64 {
    match s {
        Swatch::Line(..) => 60.0,
        Swatch::Bar(_) => 24.0,
    }
}

/// Drawn length of a line swatch: a whole number of dash periods ending on a dash, at most 60 px.
fn swatch_line_len(d: Dash) -> f64 {
    match d.pattern() {
        None => 60.0,
        Some((a, g)) => {
            let period = (a + g) as f64;
            ((60.0 - a as f64) / period).floor().max(0.0) * period + a as f64
        }
    }
}

fn draw_swatch<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &Swatch,
    x: i32,
    y: i32,
    k: f64,
) -> Result<(), String> {
    match s {
        Swatch::Line(c, d) => draw_path(area, vec![(x, y), (x + z(k, swatch_line_len(*d)), y)], *c, 4.0, *d, k),
        Swatch::Bar(c) => {
            area.draw(&Rectangle::new([(x, y - z(k, 9.0)), (x + z(k, 24.0), y + z(k, 9.0))], c.filled())).map_err(err)
        }
    }
}

const LEGEND_LINE: f64 = 34.0;
const LEGEND_GAP: f64 = 34.0;

/// Horizontal legend, centred, wrapped onto as many lines as needed; returns the height used.
fn legend_height<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, entries: &[LegendEntry], k: f64) -> i32 {
    legend_lines(area, entries, k).len() as i32 * z(k, LEGEND_LINE)
}

fn legend_lines<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
    k: f64,
) -> Vec<Vec<(usize, i32)>> {
    let max_w = area.dim_in_pixel().0 as i32 - z(k, 60.0);
    let style = font(19.0 * k);
    let widths: Vec<i32> = entries
        .iter()
        .map(|e| {
            let tw = area
                .estimate_text_size(&e.label, &style)
                .map(|s| s.0 as i32)
                .unwrap_or(z(k, 10.0) * e.label.len() as i32);
            z(k, swatch_width(&e.swatch) + 10.0) + tw + z(k, LEGEND_GAP)
        })
        .collect();
    let greedy = |limit: i32| -> Vec<Vec<(usize, i32)>> {
        let mut lines: Vec<Vec<(usize, i32)>> = vec![Vec::new()];
        let mut used = 0;
        for (i, w) in widths.iter().enumerate() {
            if used + w > limit && used > 0 {
                lines.push(Vec::new());
                used = 0;
            }
            if let Some(l) = lines.last_mut() {
                l.push((i, *w));
            }
            used += w;
        }
        lines
    };
    // the fewest lines that fit, then balanced: the narrowest limit giving that many lines
    let mut lines = greedy(max_w);
    let n_lines = lines.len();
    if n_lines > 1 {
        let total: i32 = widths.iter().sum();
        let mut limit = total / n_lines as i32;
        while limit < max_w {
            let l = greedy(limit);
            if l.len() <= n_lines {
                lines = l;
                break;
            }
            limit += z(k, 10.0);
        }
    }
    lines.retain(|l| !l.is_empty());
    lines
}

fn draw_legend_strip<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
    k: f64,
) -> Result<(), String> {
    let width = area.dim_in_pixel().0 as i32;
    for (li, line) in legend_lines(area, entries, k).iter().enumerate() {
        let total: i32 = line.iter().map(|(_, w)| w).sum::<i32>() - z(k, LEGEND_GAP);
        let mut x = (width - total) / 2;
        let y = z(k, LEGEND_LINE / 2.0) + li as i32 * z(k, LEGEND_LINE);
        for (i, w) in line {
            let e = &entries[*i];
            draw_swatch(area, &e.swatch, x, y, k)?;
            area.draw(&Text::new(
                e.label.clone(),
                (x + z(k, swatch_width(&e.swatch) + 10.0), y),
                font(19.0 * k).pos(Pos::new(HPos::Left, VPos::Center)),
            ))
            .map_err(err)?;
            x += w;
        }
    }
    Ok(())
}

/// Vertical legend in a cell (heading, then one entry a line, vertically centred).
fn draw_legend_cell<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    heading: &str,
    entries: &[LegendEntry],
    k: f64,
) -> Result<(), String> {
    let (_, h) = area.dim_in_pixel();
    let n = entries.len() as i32 + 1;
    let step = z(k, LEGEND_LINE);
    let x = z(k, 14.0);
    let mut y = h as i32 / 2 - n * step / 2;
    area.draw(&Text::new(heading.to_string(), (x, y), bold(18.0 * k).pos(Pos::new(HPos::Left, VPos::Center))))
        .map_err(err)?;
    for e in entries {
        y += step;
        draw_swatch(area, &e.swatch, x, y, k)?;
        area.draw(&Text::new(
            e.label.clone(),
            (x + z(k, swatch_width(&e.swatch) + 10.0), y),
            font(18.0 * k).pos(Pos::new(HPos::Left, VPos::Center)),
        ))
        .map_err(err)?;
    }
    Ok(())
}

fn draw_figure<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, fig: &Figure, k: f64) -> Result<(), String> {
    root.fill(&WHITE).map_err(err)?;
    let (w, _) = root.dim_in_pixel();
    root.draw(&Text::new(
        fig.title.clone(),
        (w as i32 / 2, z(k, 14.0)),
        bold(30.0 * k).pos(Pos::new(HPos::Center, VPos::Top)),
    ))
    .map_err(err)?;
    let mut top = z(k, 56.0);
    if !fig.subtitle.is_empty() {
        root.draw(&Text::new(
            fig.subtitle.clone(),
            (w as i32 / 2, top),
            font(19.0 * k).color(&MUTED).pos(Pos::new(HPos::Center, VPos::Top)),
        ))
        .map_err(err)?;
        top += z(k, 30.0);
    }
    let (_, rest) = root.split_vertically(top);
    let lh = legend_height(&rest, &fig.legend, k);
    let (leg, body) = rest.split_vertically(lh + z(k, 6.0));
    draw_legend_strip(&leg, &fig.legend, k)?;
    let body = body.margin(z(k, 4.0), z(k, 10.0), z(k, 10.0), z(k, 10.0));
    let rows = body.split_evenly((fig.rows.len().max(1), 1));
    for (row, area) in fig.rows.iter().zip(rows.iter()) {
        let cells = split_cols(area, &row.weights);
        for (cell, a) in row.cells.iter().zip(cells.iter()) {
            match cell {
                Cell::Line(p) => draw_line_panel(a, p, k)?,
                Cell::Bar(p) => draw_bar_panel(a, p, k)?,
                Cell::Stack(ps) => {
                    let parts = a.split_evenly((ps.len().max(1), 1));
                    for (p, pa) in ps.iter().zip(parts.iter()) {
                        draw_line_panel(pa, p, k)?;
                    }
                }
                Cell::Legend(h, e) => draw_legend_cell(a, h, e, k)?,
            }
        }
    }
    Ok(())
}

// ---------- data selection ----------

const FLEXORS: [&str; 3] = ["BIClong", "BICshort", "BRA"];

fn speed_title(s: Speed) -> String {
    format!("{} (T = {} s)", s.as_str(), s.duration_s())
}

fn assist_color(assisted: bool) -> RGBColor {
    if assisted { ASSISTED } else { UNASSISTED }
}

fn load_index(loads: &[f64], l: f64) -> usize {
    loads.iter().position(|x| (x - l).abs() < 1e-9).unwrap_or(0)
}

fn col(c: &ConditionResult, name: &str) -> Vec<f64> {
    c.column(name).map(|v| v.to_vec()).unwrap_or_default()
}

fn line(c: &ConditionResult, y: Vec<f64>, color: RGBColor, dash: Dash, width: u32) -> Line {
    Line { x: c.time_s().to_vec(), y, color, dash, width }
}

fn assistance_entries() -> Vec<LegendEntry> {
    vec![
        LegendEntry { label: "unassisted".into(), swatch: Swatch::Line(UNASSISTED, Dash::Solid) },
        LegendEntry { label: "assisted (gravity compensation)".into(), swatch: Swatch::Line(ASSISTED, Dash::Solid) },
    ]
}

fn load_entries(loads: &[f64]) -> Vec<LegendEntry> {
    loads
        .iter()
        .enumerate()
        .map(|(i, l)| LegendEntry {
            label: format!("{} kg load", format_load_kg(*l)),
            swatch: Swatch::Line(INK, Dash::for_index(i)),
        })
        .collect()
}

fn muscles(r: &StudyResults) -> (Vec<String>, Vec<String>) {
    let names = r.conditions.first().map(|c| c.muscle_names.clone()).unwrap_or_default();
    let (f, e): (Vec<String>, Vec<String>) = names.into_iter().partition(|m| FLEXORS.contains(&m.as_str()));
    (f, e)
}

fn subtitle(r: &StudyResults, extra: &str) -> String {
    let h = if r.control_step_s > 0.0 { format!("h = {:.2} ms", r.control_step_s * 1e3) } else { String::new() };
    let mut parts = vec!["arm26, elbow flexion 0 → 1.57 rad (minimum jerk)".to_string()];
    if !h.is_empty() {
        parts.push(h);
    }
    if !extra.is_empty() {
        parts.push(extra.to_string());
    }
    parts.join("  ·  ")
}

fn fig3(r: &StudyResults) -> Figure {
    let loads = r.loads_kg();
    let mut ref_lines = Vec::new();
    for s in r.speeds() {
        let c = r.find(s, 0.0, false).or_else(|| r.conditions.iter().find(|c| c.key.speed == s));
        if let Some(c) = c {
            ref_lines.push(line(c, col(c, "q_ref"), if s == Speed::Fast { FAST } else { SLOW }, Dash::Solid, 4));
        }
    }
    let mut left =
        new_panel("Reference elbow angle q_ref(t)".into(), "time (s)", "elbow flexion angle (rad)", ref_lines, true);
    left.y_range = (0.0, left.y_range.1.max(1.7));
    let mut stack = Vec::new();
    for s in r.speeds() {
        let mut lines = Vec::new();
        for c in r.conditions.iter().filter(|c| c.key.speed == s) {
            let (q, qr) = (col(c, "r_elbow_flex"), col(c, "q_ref"));
            let e: Vec<f64> = q.iter().zip(&qr).map(|(q, qr)| (q - qr) * 1e3).collect();
            lines.push(line(c, e, assist_color(c.key.assisted), Dash::for_index(load_index(&loads, c.key.load_kg)), 3));
        }
        let mut p =
            new_panel(format!("Tracking error, {}", speed_title(s)), "time (s)", "q − q_ref (mrad)", lines, true);
        p.zero_line = true;
        stack.push(p);
    }
    let mut legend = vec![
        LegendEntry { label: "fast reference (T = 1 s)".into(), swatch: Swatch::Line(FAST, Dash::Solid) },
        LegendEntry { label: "slow reference (T = 2 s)".into(), swatch: Swatch::Line(SLOW, Dash::Solid) },
    ];
    legend.extend(assistance_entries());
    legend.extend(load_entries(&loads));
    Figure {
        title: "Figure 3 — Reference trajectories and tracking error".into(),
        subtitle: subtitle(r, "q(t) = 1.57 (10 s³ − 15 s⁴ + 6 s⁵), s = t/T"),
        legend,
        rows: vec![Row { weights: vec![0.52, 0.48], cells: vec![Cell::Line(left), Cell::Stack(stack)] }],
    }
}

fn fig4(r: &StudyResults, speed: Speed) -> Figure {
    let loads = r.loads_kg();
    let (flex, ext) = muscles(r);
    let mut rows = Vec::new();
    for (group, names) in [("flexors", &flex), ("extensors (triceps)", &ext)] {
        if names.is_empty() {
            continue;
        }
        let mut panels: Vec<LinePanel> = Vec::new();
        for l in &loads {
            let mut lines = Vec::new();
            for assisted in [false, true] {
                if let Some(c) = r.find(speed, *l, assisted) {
                    for (mi, m) in names.iter().enumerate() {
                        let y = c.activation(m).map(|v| v.to_vec()).unwrap_or_default();
                        lines.push(line(c, y, assist_color(assisted), Dash::for_index(mi), 3));
                    }
                }
            }
            panels.push(new_panel(
                format!("{} kg load — {}", format_load_kg(*l), group),
                "time (s)",
                "activation (0–1)",
                lines,
                true,
            ));
        }
        {
            let mut refs: Vec<&mut LinePanel> = panels.iter_mut().collect();
            share_y(&mut refs, true);
        }
        let entries = names
            .iter()
            .enumerate()
            .map(|(i, m)| LegendEntry { label: m.clone(), swatch: Swatch::Line(INK, Dash::for_index(i)) })
            .collect();
        let mut weights = vec![1.0; panels.len()];
        weights.push(0.42);
        let mut cells: Vec<Cell> = panels.into_iter().map(Cell::Line).collect();
        cells.push(Cell::Legend("muscle".into(), entries));
        rows.push(Row { weights, cells });
    }
    Figure {
        title: format!("Figure 4 — Muscle activations, {} flexion: unassisted vs assisted", speed_title(speed)),
        subtitle: subtitle(r, "line style = muscle (legend at right of each row)"),
        legend: assistance_entries(),
        rows,
    }
}

fn fig5(r: &StudyResults) -> Figure {
    let loads = r.loads_kg();
    let mut moment = Vec::new();
    let mut metab = Vec::new();
    for s in r.speeds() {
        let (mut lm, mut le) = (Vec::new(), Vec::new());
        for c in r.conditions.iter().filter(|c| c.key.speed == s) {
            let d = Dash::for_index(load_index(&loads, c.key.load_kg));
            lm.push(line(c, col(c, "muscle_moment"), assist_color(c.key.assisted), d, 3));
            le.push(line(c, col(c, "metabolic_rate"), assist_color(c.key.assisted), d, 3));
        }
        let mut p = new_panel(
            format!("Muscle joint moment τ_ID − A, {}", speed_title(s)),
            "time (s)",
            "elbow moment (N·m)",
            lm,
            true,
        );
        p.zero_line = true;
        moment.push(p);
        metab.push(new_panel(
            format!("Metabolic rate (Umberger 2010, basal incl.), {}", speed_title(s)),
            "time (s)",
            "metabolic rate (W)",
            le,
            true,
        ));
    }
    for set in [&mut moment, &mut metab] {
        let mut refs: Vec<&mut LinePanel> = set.iter_mut().collect();
        share_y(&mut refs, true);
    }
    let mut legend = assistance_entries();
    legend.extend(load_entries(&loads));
    let n = moment.len();
    Figure {
        title: "Figure 5 — Muscle joint moment and metabolic rate".into(),
        subtitle: subtitle(r, ""),
        legend,
        rows: vec![
            Row { weights: vec![1.0; n], cells: moment.into_iter().map(Cell::Line).collect() },
            Row { weights: vec![1.0; n], cells: metab.into_iter().map(Cell::Line).collect() },
        ],
    }
}

/// Lighter tint of a colour (t = 0 unchanged, 1 = white).
fn tint(c: RGBColor, t: f64) -> RGBColor {
    let f = |v: u8| (v as f64 + (255.0 - v as f64) * t).round() as u8;
    RGBColor(f(c.0), f(c.1), f(c.2))
}

/// Shade for load index i of n: lightest for the smallest load, the full colour for the largest.
fn load_shade(c: RGBColor, i: usize, n: usize) -> RGBColor {
    if n <= 1 { c } else { tint(c, 0.6 * (1.0 - i as f64 / (n - 1) as f64)) }
}

fn fig6(r: &StudyResults) -> Figure {
    let loads = r.loads_kg();
    let (flex, ext) = muscles(r);
    let mut rows = Vec::new();
    for s in r.speeds() {
        let mut cells = Vec::new();
        let mut weights = Vec::new();
        let mut panels = Vec::new();
        let flex_cats: Vec<String> = flex.iter().cloned().chain(std::iter::once("flexor mean".to_string())).collect();
        for (title, cats) in [("flexors", flex_cats), ("extensors (triceps)", ext.clone())] {
            if cats.is_empty() {
                continue;
            }
            let mut series = Vec::new();
            let mut ymax: f64 = 0.0;
            for (li, l) in loads.iter().enumerate() {
                for assisted in [false, true] {
                    let values: Vec<f64> = cats
                        .iter()
                        .map(|m| {
                            r.find(s, *l, assisted)
                                .and_then(|c| {
                                    if m == "flexor mean" {
                                        c.rms("flexor_activation")
                                    } else {
                                        c.rms(&format!("{m}_activation"))
                                    }
                                })
                                .unwrap_or(f64::NAN)
                        })
                        .collect();
                    ymax = values.iter().filter(|v| v.is_finite()).fold(ymax, |a, b| a.max(*b));
                    series.push(Some(BarSeries { color: load_shade(assist_color(assisted), li, loads.len()), values }));
                }
                if li + 1 < loads.len() {
                    series.push(None);
                }
            }
            weights.push(cats.len() as f64 + 1.0);
            panels.push(BarPanel {
                title: format!("{}, {}", title, speed_title(s)),
                y_label: "RMS activation (0–1)".into(),
                categories: cats,
                series,
                y_max: if ymax > 0.0 { ymax * 1.08 } else { 1.0 },
            });
        }
        cells.extend(panels.into_iter().map(Cell::Bar));
        rows.push(Row { weights, cells });
    }
    let mut legend = Vec::new();
    for assisted in [false, true] {
        for (li, l) in loads.iter().enumerate() {
            legend.push(LegendEntry {
                label: format!("{} {} kg", if assisted { "assisted" } else { "unassisted" }, format_load_kg(*l)),
                swatch: Swatch::Bar(load_shade(assist_color(assisted), li, loads.len())),
            });
        }
    }
    Figure {
        title: "Figure 6 — RMS muscle activation over the motion: unassisted vs assisted".into(),
        subtitle: subtitle(r, "bars in pairs per load: grey unassisted, blue assisted; darker = heavier load"),
        legend,
        rows,
    }
}

fn fig7(r: &StudyResults) -> Figure {
    let loads = r.loads_kg();
    let mut jrf = Vec::new();
    let mut strap = Vec::new();
    for s in r.speeds() {
        let mut lj = Vec::new();
        let mut ls = Vec::new();
        for c in r.conditions.iter().filter(|c| c.key.speed == s) {
            let d = Dash::for_index(load_index(&loads, c.key.load_kg));
            lj.push(line(c, col(c, "joint_reaction_force"), assist_color(c.key.assisted), d, 3));
            if c.key.assisted {
                ls.push(line(c, col(c, "strap_normal_force"), NORMAL, d, 3));
                ls.push(line(c, col(c, "strap_shear_force"), SHEAR, d, 3));
            }
        }
        jrf.push(new_panel(
            format!("Elbow joint reaction force, {}", speed_title(s)),
            "time (s)",
            "|F_joint| on forearm (N)",
            lj,
            true,
        ));
        let mut p = new_panel(
            format!("Forearm strap force (assisted), {}", speed_title(s)),
            "time (s)",
            "force in forearm frame (N)",
            ls,
            true,
        );
        p.zero_line = true;
        strap.push(p);
    }
    for set in [&mut jrf, &mut strap] {
        let mut refs: Vec<&mut LinePanel> = set.iter_mut().collect();
        share_y(&mut refs, true);
    }
    let mut legend = assistance_entries();
    legend.push(LegendEntry { label: "strap normal (x)".into(), swatch: Swatch::Line(NORMAL, Dash::Solid) });
    legend.push(LegendEntry { label: "strap shear (y)".into(), swatch: Swatch::Line(SHEAR, Dash::Solid) });
    legend.extend(load_entries(&loads));
    let n = jrf.len();
    Figure {
        title: "Figure 7 — Joint reaction force and strap interaction forces".into(),
        subtitle: subtitle(r, "strap force = sum of cable forces on the forearm anchors"),
        legend,
        rows: vec![
            Row { weights: vec![1.0; n], cells: jrf.into_iter().map(Cell::Line).collect() },
            Row { weights: vec![1.0; n], cells: strap.into_iter().map(Cell::Line).collect() },
        ],
    }
}

fn caption(stem: &str) -> &'static str {
    match stem {
        "fig3_reference" => {
            "Left: the minimum-jerk reference elbow angle for the fast (T = 1 s) and slow (T = 2 s) flexion \
             (the paper's Figure 3). Right: tracking error q − q_ref of the closed loop in each condition, in mrad."
        }
        "fig4_activations_fast" | "fig4_activations_slow" => {
            "Achieved muscle activations, unassisted (grey) and assisted (blue), one column per hand load; \
             flexors (BIClong, BICshort, BRA) on top, triceps below (the paper's Figure 4)."
        }
        "fig5_moment_metabolics" => {
            "Top: the muscle joint moment τ_m = τ_ID − A the muscles must produce; bottom: the whole-model \
             metabolic rate (Umberger 2010, basal included); unassisted grey, assisted blue, loads by line style \
             (the paper's Figure 5)."
        }
        "fig6_activation_rms" => {
            "RMS of each muscle's activation over the motion, unassisted (grey) and assisted (blue), \
             darker bars for heavier loads; flexors and the flexor mean left, triceps right on its own scale \
             (the paper's Figure 6)."
        }
        "fig7_forces" => {
            "Top: magnitude of the elbow joint reaction force on the forearm; bottom: the forearm strap's \
             normal (perpendicular to the forearm) and shear (along it) force in the assisted runs \
             (the paper's Figure 7)."
        }
        _ => "",
    }
}

fn build(r: &StudyResults, stem: &str) -> Figure {
    match stem {
        "fig3_reference" => fig3(r),
        "fig4_activations_fast" => fig4(r, Speed::Fast),
        "fig4_activations_slow" => fig4(r, Speed::Slow),
        "fig5_moment_metabolics" => fig5(r),
        "fig6_activation_rms" => fig6(r),
        _ => fig7(r),
    }
}

fn tmp_with_ext(path: &Path, ext: &str) -> PathBuf {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("figure");
    path.with_file_name(format!(".{stem}.tmp.{ext}"))
}

/// Supersampling factor of the PNG: drawn at this scale, then box-filtered down (anti-aliasing;
/// plotters' bitmap backend draws aliased lines).
const SUPERSAMPLE: u32 = 2;

/// Box-filter an RGB buffer of (w f, h f) pixels down by the integer factor f.
fn downsample(src: &[u8], (w, h): (u32, u32), f: u32) -> Vec<u8> {
    let (w, h, f) = (w as usize, h as usize, f as usize);
    let sw = w * f;
    let mut out = vec![0u8; w * h * 3];
    let n = (f * f) as u32;
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let mut acc = 0u32;
                for dy in 0..f {
                    let row = (y * f + dy) * sw;
                    for dx in 0..f {
                        acc += u32::from(src[(row + x * f + dx) * 3 + c]);
                    }
                }
                out[(y * w + x) * 3 + c] = ((acc + n / 2) / n) as u8;
            }
        }
    }
    out
}

/// Draw one figure to `<stem>.png` (rendered to a temporary PNG, then renamed) and `<stem>.svg`.
fn render_one(r: &StudyResults, stem: &str, out_dir: &Path) -> Result<FigureFile, ReportError> {
    let fig = build(r, stem);
    let plot_err = |message: String| ReportError::Plot { figure: stem.to_string(), message };
    let png = out_dir.join(format!("{stem}.png"));
    let tmp = tmp_with_ext(&png, "png");
    let big = (SIZE.0 * SUPERSAMPLE, SIZE.1 * SUPERSAMPLE);
    let mut buf = vec![255u8; (big.0 * big.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, big).into_drawing_area();
        draw_figure(&root, &fig, SUPERSAMPLE as f64).map_err(plot_err)?;
        root.present().map_err(|e| plot_err(e.to_string()))?;
    }
    let small = downsample(&buf, SIZE, SUPERSAMPLE);
    let res = (|| -> Result<(), String> {
        let mut backend = BitMapBackend::new(&tmp, SIZE);
        backend.blit_bitmap((0, 0), SIZE, &small).map_err(err)?;
        backend.present().map_err(err)
    })();
    if let Err(m) = res {
        let _ = std::fs::remove_file(&tmp);
        return Err(plot_err(m));
    }
    std::fs::rename(&tmp, &png).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        ReportError::Io { path: png.clone(), action: "renaming", source: e }
    })?;
    let mut svg_text = String::new();
    {
        let root = SVGBackend::with_string(&mut svg_text, SIZE).into_drawing_area();
        draw_figure(&root, &fig, 1.0).map_err(plot_err)?;
        root.present().map_err(|e| plot_err(e.to_string()))?;
    }
    let svg = out_dir.join(format!("{stem}.svg"));
    exo_osim::write_text_atomic(&svg, &svg_text)?;
    Ok(FigureFile { stem: stem.to_string(), title: fig.title, caption: caption(stem).to_string(), png, svg })
}

/// Draw all figures of [`FIGURES`] into `out_dir` as PNG and SVG.
pub fn render_figures(results: &StudyResults, out_dir: &Path) -> Result<Vec<FigureFile>, ReportError> {
    register_fonts()?;
    FIGURES.iter().map(|(stem, _)| render_one(results, stem, out_dir)).collect()
}
