//! From a study's figure specs ([`exo_sim::study::FigureSpec`]) and its runs to [`Figure`]s: which
//! runs, which columns, which colours and line styles. Colours follow the level order of the
//! `color` factor (the first level dark grey, the second blue: unassisted and assisted in the
//! paper's study), line styles the level order of the `style` factor.

use plotters::style::RGBColor;

use exo_sim::study::{ConditionRun, FigureSpec, MuscleSet, Plot, StudyResults, level_eq};

use super::draw::{
    ASSISTED, BarPanel, BarSeries, Cell, Dash, FAST, Figure, INK, LegendEntry, Line, LinePanel, NORMAL, Row, SHEAR,
    SLOW, Swatch, UNASSISTED, new_panel, share_y,
};

/// Colours of the `color` factor's levels, in order.
const LEVEL_COLORS: [RGBColor; 6] = [UNASSISTED, ASSISTED, FAST, SLOW, RGBColor(86, 180, 233), RGBColor(204, 121, 167)];
/// Colours of the reference lines of the tracking figure, by panel level.
const REFERENCE_COLORS: [RGBColor; 4] = [FAST, SLOW, ASSISTED, RGBColor(86, 180, 233)];
/// Colours of the columns of a time-series row with several columns.
const COLUMN_COLORS: [RGBColor; 4] = [NORMAL, SHEAR, FAST, SLOW];

fn pick(palette: &[RGBColor], i: usize) -> RGBColor {
    palette[i % palette.len()]
}

fn col(r: &ConditionRun, name: &str) -> Vec<f64> {
    r.result.column(name).map(|v| v.to_vec()).unwrap_or_default()
}

fn line(r: &ConditionRun, y: Vec<f64>, color: RGBColor, dash: Dash, width: u32) -> Line {
    Line { x: r.result.time_s().to_vec(), y, color, dash, width }
}

fn index_of(levels: &[toml::Value], v: Option<&toml::Value>) -> usize {
    v.and_then(|v| levels.iter().position(|l| level_eq(l, v))).unwrap_or(0)
}

fn has_level(r: &ConditionRun, factor: &str, level: &toml::Value) -> bool {
    r.level(factor).is_some_and(|l| level_eq(l, level))
}

/// `template` with `{level}` (the level with its unit), `{duration_s}` (the first matching run's
/// duration) and the extra pairs replaced.
fn fill(r: &StudyResults, template: &str, factor: &str, level: &toml::Value, extra: &[(&str, &str)]) -> String {
    let duration = r
        .runs
        .iter()
        .find(|c| has_level(c, factor, level))
        .and_then(|c| c.result.time_s().last().copied())
        .map_or_else(String::new, |t| format!("{t}"));
    let mut s = template.replace("{level}", &r.level_title(factor, level)).replace("{duration_s}", &duration);
    for (k, v) in extra {
        s = s.replace(&format!("{{{k}}}"), v);
    }
    s
}

fn subtitle(r: &StudyResults, extra: &str) -> String {
    let mut parts = Vec::new();
    if !r.spec.description.is_empty() {
        parts.push(r.spec.description.clone());
    }
    let h = r.control_step_s();
    if h > 0.0 {
        parts.push(format!("h = {:.2} ms", h * 1e3));
    }
    if !extra.is_empty() {
        parts.push(extra.to_string());
    }
    parts.join("  ·  ")
}

fn color_entries(r: &StudyResults, factor: &str, labels: &[String]) -> Vec<LegendEntry> {
    r.levels(factor)
        .iter()
        .enumerate()
        .map(|(i, l)| LegendEntry {
            label: labels.get(i).cloned().unwrap_or_else(|| r.level_title(factor, l)),
            swatch: Swatch::Line(pick(&LEVEL_COLORS, i), Dash::Solid),
        })
        .collect()
}

fn style_entries(r: &StudyResults, factor: &str, template: &str) -> Vec<LegendEntry> {
    r.levels(factor)
        .iter()
        .enumerate()
        .map(|(i, l)| LegendEntry {
            label: fill(r, template, factor, l, &[]),
            swatch: Swatch::Line(INK, Dash::for_index(i)),
        })
        .collect()
}

/// The muscles of the runs (from their excitation columns), in model order.
fn all_muscles(r: &StudyResults) -> Vec<String> {
    r.runs
        .first()
        .map(|c| {
            c.result.column_names().iter().filter_map(|n| n.strip_suffix("_excitation")).map(str::to_string).collect()
        })
        .unwrap_or_default()
}

/// The muscles of each set, in model order; `others` takes every muscle not in another set.
fn muscle_sets(r: &StudyResults, sets: &[MuscleSet]) -> Vec<Vec<String>> {
    let all = all_muscles(r);
    let groups = r.runs.first().and_then(|c| c.scenario.group.clone()).unwrap_or_default();
    let explicit: Vec<Option<Vec<String>>> = sets
        .iter()
        .map(|s| {
            if let Some(m) = &s.muscles {
                Some(m.clone())
            } else {
                s.group
                    .as_ref()
                    .map(|g| groups.iter().find(|x| &x.name == g).map(|x| x.muscles.clone()).unwrap_or_default())
            }
        })
        .collect();
    let taken: Vec<String> = explicit.iter().flatten().flatten().cloned().collect();
    explicit
        .into_iter()
        .zip(sets)
        .map(|(e, s)| match e {
            Some(m) => all.iter().filter(|x| m.contains(x)).cloned().collect(),
            None if s.others => all.iter().filter(|x| !taken.contains(x)).cloned().collect(),
            None => Vec::new(),
        })
        .collect()
}

/// Lighter tint of a colour (t = 0 unchanged, 1 = white).
fn tint(c: RGBColor, t: f64) -> RGBColor {
    let f = |v: u8| (v as f64 + (255.0 - v as f64) * t).round() as u8;
    RGBColor(f(c.0), f(c.1), f(c.2))
}

/// Shade for level i of n: lightest for the first, the full colour for the last.
fn shade(c: RGBColor, i: usize, n: usize) -> RGBColor {
    if n <= 1 { c } else { tint(c, 0.6 * (1.0 - i as f64 / (n - 1) as f64)) }
}

/// Builds the figure a spec describes.
pub(crate) fn build(r: &StudyResults, fig: &FigureSpec) -> Figure {
    match &fig.plot {
        Plot::Tracking {
            panels,
            color,
            style,
            panel_title,
            color_labels,
            style_label,
            reference_label,
            reference_title,
            reference_y_label,
            reference_y_max,
            error_title,
            error_y_label,
        } => {
            let (colors, styles, levels) = (r.levels(color), r.levels(style), r.levels(panels));
            let coordinate = r
                .runs
                .first()
                .and_then(|c| c.result.summary.tracking.first().map(|t| t.coordinate.clone()))
                .unwrap_or_default();
            let mut ref_lines = Vec::new();
            for (i, l) in levels.iter().enumerate() {
                if let Some(c) = r.runs.iter().find(|c| has_level(c, panels, l)) {
                    ref_lines.push(line(c, col(c, "q_ref"), pick(&REFERENCE_COLORS, i), Dash::Solid, 4));
                }
            }
            let mut left = new_panel(reference_title.clone(), "time (s)", reference_y_label, ref_lines, true);
            if let Some(m) = reference_y_max {
                left.y_range = (left.y_range.0, left.y_range.1.max(*m));
            }
            let mut stack = Vec::new();
            for l in &levels {
                let mut lines = Vec::new();
                for c in r.runs.iter().filter(|c| has_level(c, panels, l)) {
                    let (q, qr) = (col(c, &coordinate), col(c, "q_ref"));
                    let e: Vec<f64> = q.iter().zip(&qr).map(|(q, qr)| (q - qr) * 1e3).collect();
                    let ci = index_of(&colors, c.level(color));
                    let si = index_of(&styles, c.level(style));
                    lines.push(line(c, e, pick(&LEVEL_COLORS, ci), Dash::for_index(si), 3));
                }
                let title = error_title.replace("{panel}", &fill(r, panel_title, panels, l, &[]));
                let mut p = new_panel(title, "time (s)", error_y_label, lines, true);
                p.zero_line = true;
                stack.push(p);
            }
            let mut legend: Vec<LegendEntry> = levels
                .iter()
                .enumerate()
                .map(|(i, l)| LegendEntry {
                    label: fill(r, reference_label, panels, l, &[]),
                    swatch: Swatch::Line(pick(&REFERENCE_COLORS, i), Dash::Solid),
                })
                .collect();
            legend.extend(color_entries(r, color, color_labels));
            legend.extend(style_entries(r, style, style_label));
            Figure {
                title: fig.title.clone(),
                subtitle: subtitle(r, &fig.subtitle),
                legend,
                rows: vec![Row { weights: vec![0.52, 0.48], cells: vec![Cell::Line(left), Cell::Stack(stack)] }],
            }
        }
        Plot::Activations { filter, panels, color, rows: sets, color_labels, panel_title } => {
            let colors = r.levels(color);
            let levels: Vec<toml::Value> = {
                let mut out: Vec<toml::Value> = Vec::new();
                for c in r.select(filter) {
                    if let Some(l) = c.level(panels) {
                        if !out.iter().any(|o| level_eq(o, l)) {
                            out.push(l.clone());
                        }
                    }
                }
                out
            };
            let mut rows = Vec::new();
            for (set, names) in sets.iter().zip(muscle_sets(r, sets)) {
                if names.is_empty() {
                    continue;
                }
                let mut cells_panels: Vec<LinePanel> = Vec::new();
                for l in &levels {
                    let mut lines = Vec::new();
                    for (ci, cl) in colors.iter().enumerate() {
                        if let Some(c) = r.select(filter).find(|c| has_level(c, panels, l) && has_level(c, color, cl)) {
                            for (mi, m) in names.iter().enumerate() {
                                let y = col(c, &format!("{m}_activation"));
                                lines.push(line(c, y, pick(&LEVEL_COLORS, ci), Dash::for_index(mi), 3));
                            }
                        }
                    }
                    let title = fill(r, panel_title, panels, l, &[("row", &set.title)]);
                    cells_panels.push(new_panel(title, "time (s)", "activation (0–1)", lines, true));
                }
                {
                    let mut refs: Vec<&mut LinePanel> = cells_panels.iter_mut().collect();
                    share_y(&mut refs, true);
                }
                let entries = names
                    .iter()
                    .enumerate()
                    .map(|(i, m)| LegendEntry { label: m.clone(), swatch: Swatch::Line(INK, Dash::for_index(i)) })
                    .collect();
                let mut weights = vec![1.0; cells_panels.len()];
                weights.push(0.42);
                let mut cells: Vec<Cell> = cells_panels.into_iter().map(Cell::Line).collect();
                cells.push(Cell::Legend("muscle".into(), entries));
                rows.push(Row { weights, cells });
            }
            Figure {
                title: fig.title.clone(),
                subtitle: subtitle(r, &fig.subtitle),
                legend: color_entries(r, color, color_labels),
                rows,
            }
        }
        Plot::TimeSeries { panels, color, style, rows: series, panel_title, color_labels, style_label } => {
            let (colors, styles, levels) = (r.levels(color), r.levels(style), r.levels(panels));
            let mut rows = Vec::new();
            let mut column_entries = Vec::new();
            for row in series {
                let mut ps: Vec<LinePanel> = Vec::new();
                for l in &levels {
                    let mut lines = Vec::new();
                    for c in r.runs.iter().filter(|c| has_level(c, panels, l) && c.matches(&row.filter)) {
                        let si = index_of(&styles, c.level(style));
                        for (k, name) in row.columns.iter().enumerate() {
                            let colr = if row.columns.len() > 1 {
                                pick(&COLUMN_COLORS, k)
                            } else {
                                pick(&LEVEL_COLORS, index_of(&colors, c.level(color)))
                            };
                            lines.push(line(c, col(c, name), colr, Dash::for_index(si), 3));
                        }
                    }
                    let title = row.title.replace("{panel}", &fill(r, panel_title, panels, l, &[]));
                    let mut p = new_panel(title, "time (s)", &row.y_label, lines, true);
                    p.zero_line = row.zero_line;
                    ps.push(p);
                }
                {
                    let mut refs: Vec<&mut LinePanel> = ps.iter_mut().collect();
                    share_y(&mut refs, true);
                }
                if row.columns.len() > 1 {
                    for (k, name) in row.columns.iter().enumerate() {
                        column_entries.push(LegendEntry {
                            label: row.labels.get(k).cloned().unwrap_or_else(|| name.clone()),
                            swatch: Swatch::Line(pick(&COLUMN_COLORS, k), Dash::Solid),
                        });
                    }
                }
                let n = ps.len();
                rows.push(Row { weights: vec![1.0; n], cells: ps.into_iter().map(Cell::Line).collect() });
            }
            let mut legend = color_entries(r, color, color_labels);
            legend.extend(column_entries);
            legend.extend(style_entries(r, style, style_label));
            Figure { title: fig.title.clone(), subtitle: subtitle(r, &fig.subtitle), legend, rows }
        }
        Plot::RmsBars { rows: row_factor, color, shade: shade_factor, panels, panel_title, row_title, y_label } => {
            let (colors, shades, levels) = (r.levels(color), r.levels(shade_factor), r.levels(row_factor));
            let sets = muscle_sets(r, panels);
            let mut rows = Vec::new();
            for l in &levels {
                let mut weights = Vec::new();
                let mut cells = Vec::new();
                let level_title = fill(r, row_title, row_factor, l, &[]);
                for (set, names) in panels.iter().zip(&sets) {
                    let mut cats: Vec<String> = names.clone();
                    if let (Some(_), Some(label)) = (&set.mean_column, &set.mean_label) {
                        cats.push(label.clone());
                    }
                    if cats.is_empty() {
                        continue;
                    }
                    let mut series = Vec::new();
                    let mut ymax: f64 = 0.0;
                    for (li, sl) in shades.iter().enumerate() {
                        for (ci, cl) in colors.iter().enumerate() {
                            let run = r.runs.iter().find(|c| {
                                has_level(c, row_factor, l) && has_level(c, shade_factor, sl) && has_level(c, color, cl)
                            });
                            let values: Vec<f64> = cats
                                .iter()
                                .enumerate()
                                .map(|(k, m)| {
                                    run.and_then(|c| {
                                        if k >= names.len() {
                                            set.mean_column.as_ref().and_then(|mc| c.result.rms(mc))
                                        } else {
                                            c.result.rms(&format!("{m}_activation"))
                                        }
                                    })
                                    .unwrap_or(f64::NAN)
                                })
                                .collect();
                            ymax = values.iter().filter(|v| v.is_finite()).fold(ymax, |a, b| a.max(*b));
                            series.push(Some(BarSeries {
                                color: shade(pick(&LEVEL_COLORS, ci), li, shades.len()),
                                values,
                            }));
                        }
                        if li + 1 < shades.len() {
                            series.push(None);
                        }
                    }
                    weights.push(cats.len() as f64 + 1.0);
                    cells.push(Cell::Bar(BarPanel {
                        title: panel_title.replace("{row}", &set.title).replace("{level}", &level_title),
                        y_label: y_label.clone(),
                        categories: cats,
                        series,
                        y_max: if ymax > 0.0 { ymax * 1.08 } else { 1.0 },
                    }));
                }
                rows.push(Row { weights, cells });
            }
            let mut legend = Vec::new();
            for (ci, cl) in colors.iter().enumerate() {
                for (li, sl) in shades.iter().enumerate() {
                    legend.push(LegendEntry {
                        label: format!("{} {}", r.level_title(color, cl), r.level_title(shade_factor, sl)),
                        swatch: Swatch::Bar(shade(pick(&LEVEL_COLORS, ci), li, shades.len())),
                    });
                }
            }
            Figure { title: fig.title.clone(), subtitle: subtitle(r, &fig.subtitle), legend, rows }
        }
    }
}
