//! Tables: per-run `.csv`/`.sto`/`.json` (one writer for `run` and the study), `summary.csv`,
//! `peaks.csv` and `summary.md`, all laid out from the study's spec and the probes' columns.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use exo_osim::format_number;
use exo_sim::results::RunResult;
use exo_sim::scenario::OutputFormat;
use exo_sim::study::{GroupKey, PeakRow, ReductionRow, StudyResults, level_text};

use crate::ReportError;
use crate::format::{fixed, opt_fixed, paper, sig};

/// Writes one run's files into `out_dir`: `<name>.csv` (CSV), `<name>.sto` (OpenSim Storage
/// version=1, `inDegrees=no`, title = name) and `<name>.json` (the run summary), as `formats`
/// asks; returns the paths written.
pub fn write_run(result: &RunResult, out_dir: &Path, formats: &[OutputFormat]) -> Result<Vec<PathBuf>, ReportError> {
    let labels = result.column_names();
    let rows = result.rows();
    let mut written = Vec::new();
    for f in formats {
        let path = match f {
            OutputFormat::Csv => {
                let p = out_dir.join(format!("{}.csv", result.name));
                exo_osim::write_csv(&p, &labels, &rows)?;
                p
            }
            OutputFormat::Sto => {
                let p = out_dir.join(format!("{}.sto", result.name));
                exo_osim::write_sto(&p, &result.name, &labels, &rows, false)?;
                p
            }
            OutputFormat::Json => {
                let p = out_dir.join(format!("{}.json", result.name));
                exo_osim::write_text_atomic(&p, &run_json(result))?;
                p
            }
        };
        written.push(path);
    }
    Ok(written)
}

fn json_number(v: f64) -> String {
    if v.is_finite() { format_number(v) } else { "null".into() }
}

/// The run summary as JSON: tracking error per tracked coordinate, step statuses, timing.
pub fn run_json(result: &RunResult) -> String {
    let s = &result.summary;
    let mut j = String::from("{\n");
    let _ = writeln!(j, "  \"name\": \"{}\",", result.name.replace('"', "\\\""));
    let _ = writeln!(j, "  \"samples\": {},", s.samples);
    let _ = writeln!(j, "  \"tracking_rms_rad\": {},", json_number(s.tracking_rms_rad()));
    let _ = writeln!(j, "  \"tracking_max_rad\": {},", json_number(s.tracking_max_rad()));
    j.push_str("  \"tracking\": [");
    for (i, t) in s.tracking.iter().enumerate() {
        let _ = write!(
            j,
            "{}{{\"coordinate\": \"{}\", \"rms\": {}, \"max\": {}}}",
            if i > 0 { ", " } else { "" },
            t.coordinate,
            json_number(t.rms),
            json_number(t.max)
        );
    }
    j.push_str("],\n");
    let _ = writeln!(j, "  \"infeasible_steps\": {},", s.infeasible_steps);
    let _ = writeln!(j, "  \"max_iteration_steps\": {},", s.max_iteration_steps);
    let _ = writeln!(j, "  \"saturated_excitations\": {},", s.saturated_excitations);
    let _ = writeln!(j, "  \"device_limited_steps\": {},", s.device_limited_steps);
    let _ = writeln!(j, "  \"worst_kkt_relative\": {},", json_number(s.worst_kkt));
    let _ = writeln!(j, "  \"wall_s\": {},", json_number(s.wall_s));
    let _ = writeln!(j, "  \"rhs_evaluations\": {}", s.rhs_evaluations);
    j.push_str("}\n");
    j
}

/// The group's factors, in order (the factors of the comparison's groups, from the first row).
fn group_factors(rows_groups: &[&GroupKey]) -> Vec<String> {
    rows_groups.first().map_or_else(Vec::new, |g| g.iter().map(|(k, _)| k.clone()).collect())
}

fn group_cells(g: &GroupKey) -> Vec<String> {
    g.iter().map(|(_, v)| level_text(v)).collect()
}

/// `summary.csv` text: the group's factors, `measure`, `<baseline>_rms`, `<treatment>_rms`,
/// `reduction_percent` and `<label>_reduction_percent` for a reference (numbers in shortest
/// round-trip form; an absent reference value is an empty cell).
pub fn summary_csv(results: &StudyResults, rows: &[ReductionRow]) -> String {
    let Some(c) = &results.spec.comparison else { return String::new() };
    let groups: Vec<&GroupKey> = rows.iter().map(|r| &r.group).collect();
    let mut head = group_factors(&groups);
    head.push("measure".into());
    head.push(format!("{}_rms", c.baseline));
    head.push(format!("{}_rms", c.treatment));
    head.push("reduction_percent".into());
    if let Some(r) = &c.reference {
        head.push(format!("{}_reduction_percent", r.label));
    }
    let mut s = head.join(",");
    s.push('\n');
    for r in rows {
        let mut cells = group_cells(&r.group);
        cells.push(r.measure.clone());
        cells.push(format_number(r.baseline_rms));
        cells.push(format_number(r.treatment_rms));
        cells.push(format_number(r.reduction_percent));
        if c.reference.is_some() {
            cells.push(r.reference_percent.map(format_number).unwrap_or_default());
        }
        s.push_str(&cells.join(","));
        s.push('\n');
    }
    s
}

/// `peaks.csv` text: the group's factors, then one column per measure.
pub fn peaks_csv(results: &StudyResults, rows: &[PeakRow]) -> String {
    let Some(p) = &results.spec.peaks else { return String::new() };
    let groups: Vec<&GroupKey> = rows.iter().map(|r| &r.group).collect();
    let mut head = group_factors(&groups);
    head.extend(p.measures.iter().map(|m| m.column.clone().unwrap_or_else(|| format!("{}_peak", m.probe))));
    let mut s = head.join(",");
    s.push('\n');
    for r in rows {
        let mut cells = group_cells(&r.group);
        cells.extend(r.values.iter().map(|v| format_number(*v)));
        s.push_str(&cells.join(","));
        s.push('\n');
    }
    s
}

/// One line of the ours-vs-reference matrix: a measure at the levels of the row factors, (ours,
/// reference) per level of the column factor.
pub(crate) struct MatrixRow {
    pub measure: String,
    pub row_levels: Vec<String>,
    pub cells: Vec<(Option<f64>, Option<f64>)>,
}

/// The reduction table laid out like the paper's: rows measure × (levels of every group factor
/// but the last), columns the levels of the last group factor.
pub(crate) struct Matrix {
    pub row_factors: Vec<String>,
    pub column_factor: Option<String>,
    pub column_levels: Vec<toml::Value>,
    pub rows: Vec<MatrixRow>,
}

pub(crate) fn reduction_matrix(results: &StudyResults, summary: &[ReductionRow]) -> Matrix {
    let groups: Vec<&GroupKey> = summary.iter().map(|r| &r.group).collect();
    let factors = group_factors(&groups);
    let (row_factors, column_factor) = match factors.split_last() {
        Some((last, rest)) => (rest.to_vec(), Some(last.clone())),
        None => (Vec::new(), None),
    };
    let column_levels: Vec<toml::Value> = column_factor.as_ref().map_or_else(Vec::new, |f| results.levels(f));
    let measures = results.spec.comparison.as_ref().map_or_else(Vec::new, |c| c.measures.clone());
    let mut rows: Vec<MatrixRow> = Vec::new();
    for m in &measures {
        // distinct row keys in order
        let mut keys: Vec<Vec<String>> = Vec::new();
        for r in summary.iter().filter(|r| &r.measure == m) {
            let k: Vec<String> = r.group.iter().take(row_factors.len()).map(|(_, v)| level_text(v)).collect();
            if !keys.contains(&k) {
                keys.push(k);
            }
        }
        for k in keys {
            let cells = if column_levels.is_empty() {
                let r = summary.iter().find(|r| &r.measure == m);
                vec![(r.map(|r| r.reduction_percent), r.and_then(|r| r.reference_percent))]
            } else {
                column_levels
                    .iter()
                    .map(|lvl| {
                        let r = summary.iter().find(|r| {
                            &r.measure == m
                                && r.group
                                    .iter()
                                    .take(row_factors.len())
                                    .map(|(_, v)| level_text(v))
                                    .collect::<Vec<_>>()
                                    == k
                                && r.group.last().is_some_and(|(_, v)| exo_sim::study::level_eq(v, lvl))
                        });
                        (r.map(|r| r.reduction_percent), r.and_then(|r| r.reference_percent))
                    })
                    .collect()
            };
            rows.push(MatrixRow { measure: m.clone(), row_levels: k, cells });
        }
    }
    Matrix { row_factors, column_factor, column_levels, rows }
}

/// The title of a measure (its probe's), from the first run that has it.
pub(crate) fn measure_title(results: &StudyResults, measure: &str) -> String {
    results.runs.iter().find_map(|r| r.result.title(measure)).unwrap_or(measure).to_string()
}

/// Unit suffix in parentheses, or nothing for dimensionless measures.
pub(crate) fn unit_suffix(results: &StudyResults, measure: &str) -> String {
    match results.runs.iter().find_map(|r| r.result.unit(measure)) {
        Some(u) if !u.is_empty() && u != "code" && u != "count" => format!(" ({u})"),
        _ => String::new(),
    }
}

/// A factor's header: its title with the unit, e.g. `load (kg)`.
pub(crate) fn factor_header(results: &StudyResults, factor: &str) -> String {
    match results.factor(factor) {
        Some(f) => {
            let t = f.title.clone().unwrap_or_else(|| f.name.clone());
            match &f.unit {
                Some(u) => format!("{t} ({u})"),
                None => t,
            }
        }
        None => factor.to_string(),
    }
}

/// The shared unit of the peak measures, if they all have the same one.
pub(crate) fn peaks_unit(results: &StudyResults) -> Option<String> {
    let p = results.spec.peaks.as_ref()?;
    let units: Vec<&str> =
        p.measures.iter().filter_map(|m| results.runs.iter().find_map(|r| r.result.unit(&m.probe))).collect();
    let first = *units.first()?;
    (units.iter().all(|u| *u == first) && !first.is_empty()).then(|| first.to_string())
}

/// Peak measure titles, in order.
pub(crate) fn peak_titles(results: &StudyResults) -> Vec<String> {
    results.spec.peaks.as_ref().map_or_else(Vec::new, |p| {
        p.measures.iter().map(|m| m.title.clone().unwrap_or_else(|| measure_title(results, &m.probe))).collect()
    })
}

/// Which peak measures have reference values.
pub(crate) fn peak_has_reference(rows: &[PeakRow], i: usize) -> bool {
    rows.iter().any(|r| r.reference.get(i).copied().flatten().is_some())
}

/// The level text of the filter of the peak table, e.g. `assisted`.
pub(crate) fn peaks_filter_text(results: &StudyResults) -> String {
    results
        .spec
        .peaks
        .as_ref()
        .map_or_else(String::new, |p| p.filter.values().map(level_text).collect::<Vec<_>>().join(", "))
}

/// Settings of the study's runs as (name, value) pairs, from the scenarios (a setting that
/// differs between conditions lists its distinct values).
pub fn study_settings(results: &StudyResults) -> Vec<(String, String)> {
    let mut keys: Vec<String> = Vec::new();
    let mut values: Vec<Vec<String>> = Vec::new();
    for r in &results.runs {
        for (k, v) in crate::describe::scenario_settings(&r.scenario) {
            match keys.iter().position(|x| *x == k) {
                Some(i) => {
                    if !values[i].contains(&v) {
                        values[i].push(v);
                    }
                }
                None => {
                    keys.push(k);
                    values.push(vec![v]);
                }
            }
        }
    }
    let mut out: Vec<(String, String)> = keys.into_iter().zip(values).map(|(k, v)| (k, v.join("; "))).collect();
    let factors: Vec<String> =
        results.spec.factors.iter().map(|f| f.title.clone().unwrap_or_else(|| f.name.clone())).collect();
    if !factors.is_empty() {
        out.push(("conditions".into(), format!("{} ({} runs)", factors.join(" × "), results.runs.len())));
    }
    out
}

/// `summary.md`: the reduction table with the reference beside it, the RMS values, the peaks,
/// tracking error, infeasible steps, timing, notes and settings.
pub fn summary_markdown(results: &StudyResults, summary: &[ReductionRow], peaks: &[PeakRow]) -> String {
    let mut s = String::new();
    let h_ms = results.control_step_s() * 1e3;
    let _ = writeln!(
        s,
        "# exoloop study: {}\n",
        if results.spec.title.is_empty() { &results.spec.name } else { &results.spec.title }
    );
    if !results.spec.subtitle.is_empty() {
        let _ = writeln!(s, "{}\n", results.spec.subtitle);
    }
    let _ = writeln!(
        s,
        "{} simulations, control step h = {} ms, simulated in {} s of wall-clock time \
         ({} worker thread{}; simulations only, no output or plotting). Infeasible static-optimisation \
         steps: {} of {} samples.\n",
        results.runs.len(),
        sig(h_ms, 4),
        sig(results.simulation_wall_s, 3),
        results.jobs.max(1),
        if results.jobs > 1 { "s" } else { "" },
        results.total_infeasible_steps(),
        results.total_samples(),
    );
    if let Some(c) = &results.spec.comparison {
        let label = c.reference.as_ref().map(|r| r.label.clone());
        let m = reduction_matrix(results, summary);
        let _ = writeln!(
            s,
            "## RMS reduction, {} vs {}{} (%)\n",
            c.treatment,
            c.baseline,
            label.as_ref().map_or_else(String::new, |l| format!(": ours vs the {l}"))
        );
        let mut head = String::from("| measure |");
        let mut rule = String::from("|---|");
        for f in &m.row_factors {
            let _ = write!(head, " {} |", factor_header(results, f));
            rule.push_str("---|");
        }
        let col_titles: Vec<String> = match &m.column_factor {
            Some(f) => m.column_levels.iter().map(|l| results.level_title(f, l)).collect(),
            None => vec![String::new()],
        };
        for t in &col_titles {
            let sep = if t.is_empty() { "" } else { " " };
            let _ = write!(head, " {t}{sep}ours |");
            rule.push_str("---:|");
            if let Some(l) = &label {
                let _ = write!(head, " {t}{sep}{l} |");
                rule.push_str("---:|");
            }
        }
        let _ = writeln!(s, "{head}\n{rule}");
        for row in &m.rows {
            let _ = write!(s, "| {} |", measure_title(results, &row.measure));
            for l in &row.row_levels {
                let _ = write!(s, " {l} |");
            }
            for (o, p) in &row.cells {
                let _ = write!(s, " {} |", opt_fixed(*o, 1));
                if label.is_some() {
                    let _ = write!(s, " {} |", paper(*p));
                }
            }
            s.push('\n');
        }
        let rms_table = |s: &mut String, rows: &[ReductionRow], with_ref: bool| {
            let groups: Vec<&GroupKey> = rows.iter().map(|r| &r.group).collect();
            let factors = group_factors(&groups);
            let mut head = String::from("|");
            let mut rule = String::from("|");
            for f in &factors {
                let _ = write!(head, " {} |", factor_header(results, f));
                rule.push_str(if results.factor(f).and_then(|x| x.unit.as_ref()).is_some() { "---:|" } else { "---|" });
            }
            let _ = write!(head, " measure | {} RMS | {} RMS | reduction % |", c.baseline, c.treatment);
            rule.push_str("---|---:|---:|---:|");
            if with_ref {
                if let Some(l) = &label {
                    let _ = write!(head, " {l} % |");
                    rule.push_str("---:|");
                }
            }
            let _ = writeln!(s, "{head}\n{rule}");
            for r in rows {
                let mut line = String::from("|");
                for (_, v) in &r.group {
                    let _ = write!(line, " {} |", level_text(v));
                }
                let _ = write!(
                    line,
                    " {}{} | {} | {} | {} |",
                    r.measure,
                    unit_suffix(results, &r.measure),
                    sig(r.baseline_rms, 4),
                    sig(r.treatment_rms, 4),
                    fixed(r.reduction_percent, 1)
                );
                if with_ref && label.is_some() {
                    let _ = write!(line, " {} |", paper(r.reference_percent));
                }
                let _ = writeln!(s, "{line}");
            }
        };
        let _ = writeln!(s, "\n## RMS values over the samples\n");
        rms_table(&mut s, summary, true);
        let extra = results.extra_summary();
        if !extra.is_empty() {
            let what = label.as_ref().map_or_else(|| "the main table".to_string(), |l| format!("the {l}'s table"));
            let _ = writeln!(s, "\n## Additional measures (not in {what})\n");
            rms_table(&mut s, &extra, false);
        }
    }
    if let Some(p) = &results.spec.peaks {
        let label = p.reference.as_ref().map(|r| r.label.clone());
        let unit = peaks_unit(results).map_or_else(String::new, |u| format!(" ({u})"));
        let _ = writeln!(s, "\n## Peak values over the {} runs{unit}\n", peaks_filter_text(results));
        let groups: Vec<&GroupKey> = peaks.iter().map(|r| &r.group).collect();
        let factors = group_factors(&groups);
        let titles = peak_titles(results);
        let mut head = String::from("|");
        let mut rule = String::from("|");
        for f in &factors {
            let _ = write!(head, " {} |", factor_header(results, f));
            rule.push_str(if results.factor(f).and_then(|x| x.unit.as_ref()).is_some() { "---:|" } else { "---|" });
        }
        for (i, t) in titles.iter().enumerate() {
            let with_ref = label.is_some() && peak_has_reference(peaks, i);
            if with_ref {
                let _ = write!(head, " {t}, ours | {t}, {} |", label.as_deref().unwrap_or(""));
                rule.push_str("---:|---:|");
            } else {
                let _ = write!(head, " {t} |");
                rule.push_str("---:|");
            }
        }
        let _ = writeln!(s, "{head}\n{rule}");
        for r in peaks {
            let mut line = String::from("|");
            for (_, v) in &r.group {
                let _ = write!(line, " {} |", level_text(v));
            }
            for (i, v) in r.values.iter().enumerate() {
                let _ = write!(line, " {} |", fixed(*v, 1));
                if label.is_some() && peak_has_reference(peaks, i) {
                    let _ = write!(line, " {} |", opt_fixed(r.reference[i], 0));
                }
            }
            let _ = writeln!(s, "{line}");
        }
    }
    let _ = writeln!(s, "\n## Runs: tracking error, infeasible steps, timing\n");
    let _ = writeln!(
        s,
        "| condition | samples | tracking RMS (mrad) | tracking max (mrad) | infeasible SO steps | metabolic energy (J) | wall time (ms) |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|");
    for r in &results.runs {
        let sm = &r.result.summary;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            r.spec.name,
            r.result.n_samples(),
            fixed(sm.tracking_rms_rad() * 1e3, 3),
            fixed(sm.tracking_max_rad() * 1e3, 3),
            sm.infeasible_steps,
            opt_fixed(r.result.integral("metabolic_rate"), 2),
            fixed(sm.wall_s * 1e3, 2)
        );
    }
    let _ =
        writeln!(s, "\nTotal: {} s for the simulations (h = {} ms).", sig(results.simulation_wall_s, 4), sig(h_ms, 4));
    if let Some(n) = &results.spec.notes {
        let _ = writeln!(s, "\n## {}\n", n.title);
        for d in &n.items {
            let _ = writeln!(s, "- {d}");
        }
        if let Some(f) = &n.footer {
            let _ = writeln!(s, "\n{f}");
        }
    }
    let settings = study_settings(results);
    if !settings.is_empty() {
        let _ = writeln!(s, "\n## Settings\n");
        let _ = writeln!(s, "| setting | value |\n|---|---|");
        for (k, v) in &settings {
            let _ = writeln!(s, "| {} | {} |", k.replace('|', "\\|"), v.replace('|', "\\|"));
        }
    }
    s
}
