//! Drawing primitives of the report's figures: panels of lines or bars, legends, layout, fonts
//! (plotters; DejaVu Sans registered as `sans-serif`). No data selection here: `build.rs` turns a
//! study's figure specs into [`Figure`]s.

use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::ReportError;

/// Figure size in pixels (PNG and SVG canvas).
pub(crate) const SIZE: (u32, u32) = (1600, 1000);

// colours: Okabe-Ito palette (colour-blind safe) plus a dark grey
pub(crate) const UNASSISTED: RGBColor = RGBColor(85, 85, 85);
pub(crate) const ASSISTED: RGBColor = RGBColor(0, 114, 178);
pub(crate) const FAST: RGBColor = RGBColor(213, 94, 0);
pub(crate) const SLOW: RGBColor = RGBColor(0, 158, 115);
pub(crate) const NORMAL: RGBColor = RGBColor(204, 121, 167);
pub(crate) const SHEAR: RGBColor = RGBColor(230, 159, 0);
pub(crate) const INK: RGBColor = RGBColor(30, 30, 30);
pub(crate) const MUTED: RGBColor = RGBColor(90, 90, 90);
pub(crate) const GRID_LIGHT: RGBColor = RGBColor(238, 238, 238);
pub(crate) const GRID_BOLD: RGBColor = RGBColor(210, 210, 210);

pub(crate) const FONT: &str = "sans-serif";

/// Line dash patterns (pixel lengths of dash and gap).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Dash {
    Solid,
    Dashed,
    Dotted,
    Long,
}

impl Dash {
    pub(crate) fn for_index(i: usize) -> Dash {
        [Dash::Solid, Dash::Dashed, Dash::Dotted, Dash::Long][i % 4]
    }
    pub(crate) fn pattern(self) -> Option<(i32, i32)> {
        match self {
            Dash::Solid => None,
            Dash::Dashed => Some((14, 8)),
            Dash::Dotted => Some((3, 5)),
            Dash::Long => Some((26, 8)),
        }
    }
}

pub(crate) struct Line {
    pub(crate) x: Vec<f64>,
    pub(crate) y: Vec<f64>,
    pub(crate) color: RGBColor,
    pub(crate) dash: Dash,
    pub(crate) width: u32,
}

pub(crate) struct LinePanel {
    pub(crate) title: String,
    pub(crate) x_label: String,
    pub(crate) y_label: String,
    pub(crate) lines: Vec<Line>,
    pub(crate) x_range: (f64, f64),
    pub(crate) y_range: (f64, f64),
    pub(crate) zero_line: bool,
}

pub(crate) struct BarSeries {
    pub(crate) color: RGBColor,
    pub(crate) values: Vec<f64>,
}

pub(crate) struct BarPanel {
    pub(crate) title: String,
    pub(crate) y_label: String,
    pub(crate) categories: Vec<String>,
    /// Series drawn side by side inside each category; `None` leaves a gap.
    pub(crate) series: Vec<Option<BarSeries>>,
    pub(crate) y_max: f64,
}

pub(crate) enum Swatch {
    Line(RGBColor, Dash),
    Bar(RGBColor),
}

pub(crate) struct LegendEntry {
    pub(crate) label: String,
    pub(crate) swatch: Swatch,
}

pub(crate) enum Cell {
    Line(LinePanel),
    Bar(BarPanel),
    Stack(Vec<LinePanel>),
    Legend(String, Vec<LegendEntry>),
}

pub(crate) struct Row {
    pub(crate) weights: Vec<f64>,
    pub(crate) cells: Vec<Cell>,
}

pub(crate) struct Figure {
    pub(crate) title: String,
    pub(crate) subtitle: String,
    pub(crate) legend: Vec<LegendEntry>,
    pub(crate) rows: Vec<Row>,
}

pub(crate) static FONTS: OnceLock<bool> = OnceLock::new();

/// Register DejaVu Sans (regular and bold) as plotters' `sans-serif` family, once.
pub(crate) fn register_fonts() -> Result<(), ReportError> {
    let ok = *FONTS.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok()
            && plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold()).is_ok()
    });
    if ok { Ok(()) } else { Err(ReportError::Font("DejaVu Sans")) }
}

pub(crate) fn font(size: f64) -> TextStyle<'static> {
    TextStyle::from(FontDesc::new(FontFamily::SansSerif, size, FontStyle::Normal)).color(&INK)
}

pub(crate) fn bold(size: f64) -> TextStyle<'static> {
    TextStyle::from(FontDesc::new(FontFamily::SansSerif, size, FontStyle::Bold)).color(&INK)
}

/// Tick label: at most 4 decimals, trailing zeros trimmed, no `-0`.
pub(crate) fn tick(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    if s == "-0" { "0".into() } else { s.replace('-', "\u{2212}") }
}

/// Finite (min, max) over the y values of some lines.
pub(crate) fn y_extent<'a>(lines: impl IntoIterator<Item = &'a Line>) -> Option<(f64, f64)> {
    let mut ext: Option<(f64, f64)> = None;
    for l in lines {
        for v in l.y.iter().filter(|v| v.is_finite()) {
            ext = Some(ext.map_or((*v, *v), |(a, b)| (a.min(*v), b.max(*v))));
        }
    }
    ext
}

/// Padded axis range; `include_zero` extends it to 0.
pub(crate) fn padded(ext: Option<(f64, f64)>, include_zero: bool) -> (f64, f64) {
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
pub(crate) fn share_y(panels: &mut [&mut LinePanel], include_zero: bool) {
    let ext = y_extent(panels.iter().flat_map(|p| p.lines.iter()));
    let r = padded(ext, include_zero);
    for p in panels.iter_mut() {
        p.y_range = r;
    }
}

pub(crate) fn x_extent(lines: &[Line]) -> (f64, f64) {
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

pub(crate) fn new_panel(
    title: String,
    x_label: &str,
    y_label: &str,
    lines: Vec<Line>,
    include_zero: bool,
) -> LinePanel {
    let x_range = x_extent(&lines);
    let y_range = padded(y_extent(lines.iter()), include_zero);
    LinePanel { title, x_label: x_label.into(), y_label: y_label.into(), lines, x_range, y_range, zero_line: false }
}

pub(crate) fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Split an area into columns with these relative widths.
pub(crate) fn split_cols<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    weights: &[f64],
) -> Vec<DrawingArea<DB, Shift>> {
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
pub(crate) fn z(k: f64, v: f64) -> i32 {
    (v * k).round() as i32
}

pub(crate) fn line_style(color: RGBColor, width: f64, k: f64) -> ShapeStyle {
    ShapeStyle { color: color.to_rgba(), filled: false, stroke_width: z(k, width).max(1) as u32 }
}

pub(crate) fn draw_path<DB: DrawingBackend>(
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

pub(crate) fn mesh_label_sizes(k: f64) -> (TextStyle<'static>, TextStyle<'static>) {
    (font(20.0 * k), font(19.0 * k))
}

/// Panel title centred over the plotting region; returns the area left for the chart.
pub(crate) fn panel_title<DB: DrawingBackend>(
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

pub(crate) const Y_LABEL_AREA: f64 = 96.0;

pub(crate) fn draw_line_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &LinePanel,
    k: f64,
) -> Result<(), String> {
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

pub(crate) fn draw_bar_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &BarPanel,
    k: f64,
) -> Result<(), String> {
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
pub(crate) fn swatch_width(s: &Swatch) -> f64 {
    match s {
        Swatch::Line(..) => 60.0,
        Swatch::Bar(_) => 24.0,
    }
}

/// Drawn length of a line swatch: a whole number of dash periods ending on a dash, at most 60 px.
pub(crate) fn swatch_line_len(d: Dash) -> f64 {
    match d.pattern() {
        None => 60.0,
        Some((a, g)) => {
            let period = (a + g) as f64;
            ((60.0 - a as f64) / period).floor().max(0.0) * period + a as f64
        }
    }
}

pub(crate) fn draw_swatch<DB: DrawingBackend>(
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

pub(crate) const LEGEND_LINE: f64 = 34.0;
pub(crate) const LEGEND_GAP: f64 = 34.0;

/// Horizontal legend, centred, wrapped onto as many lines as needed; returns the height used.
pub(crate) fn legend_height<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, entries: &[LegendEntry], k: f64) -> i32 {
    legend_lines(area, entries, k).len() as i32 * z(k, LEGEND_LINE)
}

pub(crate) fn legend_lines<DB: DrawingBackend>(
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

pub(crate) fn draw_legend_strip<DB: DrawingBackend>(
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
pub(crate) fn draw_legend_cell<DB: DrawingBackend>(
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

pub(crate) fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Figure,
    k: f64,
) -> Result<(), String> {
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
