//! `report.html`: one self-contained page (inline CSS, figures as base64 PNG, no network).

use std::fmt::Write as _;

use exo_sim::study::{GroupKey, PeakRow, ReductionRow, StudyResults, level_text};

use crate::ReportError;
use crate::figures::FigureFile;
use crate::format::{fixed, html_escape as esc, opt_fixed, paper, sig};
use crate::tables::{
    factor_header, measure_title, peak_has_reference, peak_titles, peaks_filter_text, peaks_unit, reduction_matrix,
    study_settings, unit_suffix,
};

const CSS: &str = r#"
:root { --ink:#1e2227; --muted:#5b6470; --line:#dde1e6; --band:#f5f7f9; --accent:#0072b2; --grey:#555; }
* { box-sizing: border-box; }
body { margin:0; font-family: "DejaVu Sans", "Segoe UI", Helvetica, Arial, sans-serif; color:var(--ink);
       background:#fff; line-height:1.5; font-size:16px; }
header { background:linear-gradient(180deg,#0b3954 0%,#0f4c6e 100%); color:#fff; padding:34px 0 28px; }
header h1 { margin:0 0 6px; font-size:30px; font-weight:700; letter-spacing:0.2px; }
header p { margin:0; color:#d6e6f0; font-size:16px; }
main, .wrap { max-width:1180px; margin:0 auto; padding:0 28px; }
section { margin:36px 0; }
h2 { font-size:22px; margin:0 0 12px; padding-bottom:6px; border-bottom:2px solid var(--line); }
h3 { font-size:17px; margin:22px 0 8px; }
p, li { max-width:75ch; }
.kpis { display:grid; grid-template-columns:repeat(auto-fit,minmax(200px,1fr)); gap:14px; margin-top:22px; }
.kpi { background:var(--band); border:1px solid var(--line); border-radius:8px; padding:14px 16px; }
.kpi .v { font-size:24px; font-weight:700; font-variant-numeric:tabular-nums; }
.kpi .k { color:var(--muted); font-size:14px; }
table { border-collapse:collapse; width:100%; margin:8px 0 6px; font-size:14.5px; }
th, td { padding:6px 10px; border-bottom:1px solid var(--line); text-align:left; }
th { background:var(--band); font-weight:600; }
td.n, th.n { text-align:right; font-variant-numeric:tabular-nums; white-space:nowrap; }
td.ours { font-weight:700; color:var(--accent); }
td.paper { color:var(--muted); }
tbody tr:hover { background:#fafbfc; }
th.group { text-align:center; border-left:1px solid var(--line); }
td.sep, th.sep { border-left:1px solid var(--line); }
.note { color:var(--muted); font-size:14px; }
.figs { max-width:1560px; margin:0 auto; padding:0 20px; }
figure { margin:22px 0 38px; }
figure img { width:100%; height:auto; border:1px solid var(--line); border-radius:6px; display:block; }
figcaption { color:var(--muted); font-size:14.5px; margin-top:8px; max-width:none; }
figcaption b { color:var(--ink); }
code { background:var(--band); padding:1px 5px; border-radius:4px; font-size:14px; }
ol li, ul li { margin:4px 0; }
footer { border-top:1px solid var(--line); margin-top:40px; padding:18px 0 40px; color:var(--muted); font-size:13.5px; }
"#;

fn num_cell(s: &str, class: &str) -> String {
    format!("<td class=\"n {class}\">{}</td>", esc(s))
}

fn is_numeric_factor(results: &StudyResults, f: &str) -> bool {
    results.factor(f).and_then(|x| x.unit.as_ref()).is_some()
}

fn group_head(results: &StudyResults, group: Option<&GroupKey>) -> String {
    let mut h = String::new();
    for (f, _) in group.map(|g| g.as_slice()).unwrap_or(&[]) {
        let class = if is_numeric_factor(results, f) { " class=\"n\"" } else { "" };
        let _ = write!(h, "<th{class}>{}</th>", esc(&factor_header(results, f)));
    }
    h
}

fn group_row(results: &StudyResults, group: &GroupKey) -> String {
    let mut h = String::new();
    for (f, v) in group {
        if is_numeric_factor(results, f) {
            h.push_str(&num_cell(&level_text(v), ""));
        } else {
            let _ = write!(h, "<td>{}</td>", esc(&level_text(v)));
        }
    }
    h
}

fn rms_table(results: &StudyResults, rows: &[ReductionRow], with_ref: bool, h: &mut String) {
    let Some(c) = &results.spec.comparison else { return };
    let label = c.reference.as_ref().map(|r| r.label.clone()).filter(|_| with_ref);
    let _ = writeln!(
        h,
        "<table><thead><tr>{}<th>measure</th><th class=\"n\">{} RMS</th><th class=\"n\">{} RMS</th>\
         <th class=\"n\">reduction %</th>{}</tr></thead><tbody>",
        group_head(results, rows.first().map(|r| &r.group)),
        esc(&c.baseline),
        esc(&c.treatment),
        label.as_ref().map_or_else(String::new, |l| format!("<th class=\"n\">{} %</th>", esc(l)))
    );
    for r in rows {
        let _ = writeln!(
            h,
            "<tr>{}<td>{}{}</td>{}{}{}{}</tr>",
            group_row(results, &r.group),
            esc(&r.measure),
            esc(&unit_suffix(results, &r.measure)),
            num_cell(&sig(r.baseline_rms, 4), ""),
            num_cell(&sig(r.treatment_rms, 4), ""),
            num_cell(&fixed(r.reduction_percent, 1), "ours"),
            if label.is_some() { num_cell(&paper(r.reference_percent), "paper") } else { String::new() },
        );
    }
    h.push_str("</tbody></table>\n");
}

/// Builds the page. Reads each figure's PNG to embed it.
pub fn report_html(
    results: &StudyResults,
    summary: &[ReductionRow],
    peaks: &[PeakRow],
    figures: &[FigureFile],
) -> Result<String, ReportError> {
    let spec = &results.spec;
    let title = if spec.title.is_empty() { spec.name.clone() } else { spec.title.clone() };
    let mut h = String::with_capacity(1 << 20);
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    h.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    let _ = write!(h, "<title>exoloop study: {}</title>\n<style>", esc(&title));
    h.push_str(CSS);
    h.push_str("</style>\n</head>\n<body>\n");

    // header and key numbers
    let _ = writeln!(
        h,
        "<header><div class=\"wrap\"><h1>{}</h1><p>{}</p></div></header>\n<main>\n",
        esc(&title),
        esc(&spec.subtitle)
    );
    let worst_rms = results.runs.iter().map(|r| r.result.summary.tracking_rms_rad()).fold(0.0_f64, f64::max);
    let factors: Vec<String> = spec.factors.iter().map(|f| f.title.clone().unwrap_or_else(|| f.name.clone())).collect();
    let _ = write!(
        h,
        "<div class=\"kpis\">\
         <div class=\"kpi\"><div class=\"v\">{}</div><div class=\"k\">simulations{}</div></div>\
         <div class=\"kpi\"><div class=\"v\">{} s</div><div class=\"k\">wall time of the simulations ({} thread{})</div></div>\
         <div class=\"kpi\"><div class=\"v\">{} ms</div><div class=\"k\">control step h</div></div>\
         <div class=\"kpi\"><div class=\"v\">{} mrad</div><div class=\"k\">worst tracking RMS error</div></div>\
         <div class=\"kpi\"><div class=\"v\">{}</div><div class=\"k\">infeasible static-optimisation steps (of {} samples)</div></div>\
         </div>",
        results.runs.len(),
        if factors.is_empty() { String::new() } else { format!(" ({})", esc(&factors.join(" × "))) },
        sig(results.simulation_wall_s, 3),
        results.jobs.max(1),
        if results.jobs > 1 { "s" } else { "" },
        sig(results.control_step_s() * 1e3, 4),
        fixed(worst_rms * 1e3, 3),
        results.total_infeasible_steps(),
        results.total_samples()
    );

    // the reduction table with the reference beside it
    if let Some(c) = &spec.comparison {
        let label = c.reference.as_ref().map(|r| r.label.clone());
        let m = reduction_matrix(results, summary);
        let _ = writeln!(
            h,
            "<section><h2>RMS reduction, {} vs {}{}</h2>",
            esc(&c.treatment),
            esc(&c.baseline),
            label.as_ref().map_or_else(String::new, |l| format!(": ours vs the {}", esc(l)))
        );
        let _ = writeln!(
            h,
            "<p>Reduction = 100 (RMS<sub>{b}</sub> − RMS<sub>{t}</sub>) / RMS<sub>{b}</sub>, \
             RMS over the control-step samples of the motion. <b>Ours</b> in blue{}.</p>",
            label.as_ref().map_or_else(String::new, |l| format!(", the {}'s values in grey", esc(l))),
            b = esc(&c.baseline),
            t = esc(&c.treatment)
        );
        h.push_str("<table><thead><tr><th rowspan=\"2\">measure</th>");
        for f in &m.row_factors {
            let _ = write!(h, "<th rowspan=\"2\">{}</th>", esc(&factor_header(results, f)));
        }
        let per = if label.is_some() { 2 } else { 1 };
        let col_titles: Vec<String> = match &m.column_factor {
            Some(f) => m.column_levels.iter().map(|l| results.level_title(f, l)).collect(),
            None => vec![String::new()],
        };
        for t in &col_titles {
            let _ = write!(h, "<th class=\"group\" colspan=\"{per}\">{}</th>", esc(t));
        }
        h.push_str("</tr><tr>");
        for _ in &col_titles {
            h.push_str("<th class=\"n sep\">ours %</th>");
            if let Some(l) = &label {
                let _ = write!(h, "<th class=\"n\">{} %</th>", esc(l));
            }
        }
        h.push_str("</tr></thead><tbody>\n");
        for row in &m.rows {
            let _ = write!(h, "<tr><td>{}</td>", esc(&measure_title(results, &row.measure)));
            for l in &row.row_levels {
                let _ = write!(h, "<td>{}</td>", esc(l));
            }
            for (o, p) in &row.cells {
                h.push_str(&num_cell(&opt_fixed(*o, 1), "ours sep"));
                if label.is_some() {
                    h.push_str(&num_cell(&paper(*p), "paper"));
                }
            }
            h.push_str("</tr>\n");
        }
        h.push_str("</tbody></table>\n");
        h.push_str("<h3>RMS values behind the reductions</h3>\n");
        rms_table(results, summary, true, &mut h);
        let extra = results.extra_summary();
        if !extra.is_empty() {
            let what = label.as_ref().map_or_else(|| "the main table".to_string(), |l| format!("the {l}'s table"));
            let _ = writeln!(h, "<h3>Additional measures (not in {})</h3>", esc(&what));
            rms_table(results, &extra, false, &mut h);
        }
        if let Some(n) = &spec.notes {
            let _ = write!(h, "<h3>{}</h3>\n<ul>", esc(&n.title));
            for d in &n.items {
                let _ = write!(h, "<li>{}</li>", esc(d));
            }
            h.push_str("</ul>\n");
            if let Some(f) = &n.footer {
                let _ = write!(h, "<p class=\"note\">{}</p>", esc(f));
            }
        }
        h.push_str("</section>\n");
    }

    // peaks
    if let Some(p) = &spec.peaks {
        let label = p.reference.as_ref().map(|r| r.label.clone());
        let unit = peaks_unit(results).map_or_else(String::new, |u| format!(" ({u})"));
        let _ = writeln!(h, "<section><h2>Peak values over the {} runs</h2>", esc(&peaks_filter_text(results)));
        h.push_str("<p>Peaks are max |·| over each run.</p>\n");
        let _ = write!(h, "<table><thead><tr>{}", group_head(results, peaks.first().map(|r| &r.group)));
        for (i, t) in peak_titles(results).iter().enumerate() {
            let _ = write!(h, "<th class=\"n sep\">{}, ours{}</th>", esc(t), esc(&unit));
            if label.is_some() && peak_has_reference(peaks, i) {
                let _ = write!(h, "<th class=\"n\">{}{}</th>", esc(label.as_deref().unwrap_or("")), esc(&unit));
            }
        }
        h.push_str("</tr></thead><tbody>\n");
        for r in peaks {
            let _ = write!(h, "<tr>{}", group_row(results, &r.group));
            for (i, v) in r.values.iter().enumerate() {
                h.push_str(&num_cell(&fixed(*v, 1), "ours sep"));
                if label.is_some() && peak_has_reference(peaks, i) {
                    h.push_str(&num_cell(&opt_fixed(r.reference[i], 0), "paper"));
                }
            }
            h.push_str("</tr>\n");
        }
        h.push_str("</tbody></table></section>\n");
    }

    // runs
    h.push_str("<section><h2>Runs: tracking, feasibility, timing</h2>\n");
    h.push_str("<table><thead><tr><th>condition</th><th class=\"n\">samples</th><th class=\"n\">tracking RMS (mrad)</th>\
         <th class=\"n\">tracking max (mrad)</th><th class=\"n\">infeasible SO steps</th><th class=\"n\">saturated excitations</th>\
         <th class=\"n\">metabolic energy (J)</th><th class=\"n\">wall time (ms)</th></tr></thead><tbody>\n");
    for r in &results.runs {
        let s = &r.result.summary;
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td>{}{}{}{}{}{}{}</tr>",
            esc(&r.spec.name),
            num_cell(&r.result.n_samples().to_string(), ""),
            num_cell(&fixed(s.tracking_rms_rad() * 1e3, 3), ""),
            num_cell(&fixed(s.tracking_max_rad() * 1e3, 3), ""),
            num_cell(&s.infeasible_steps.to_string(), ""),
            num_cell(&s.saturated_excitations.to_string(), ""),
            num_cell(&opt_fixed(r.result.integral("metabolic_rate"), 2), ""),
            num_cell(&fixed(s.wall_s * 1e3, 2), ""),
        );
    }
    let _ = writeln!(
        h,
        "</tbody></table>\n<p class=\"note\">Total wall time of the {} simulations: {} s \
         (simulations only; writing and plotting excluded).</p></section>",
        results.runs.len(),
        sig(results.simulation_wall_s, 4)
    );

    // figures get a wider column than the text: they are 1600 px wide
    if !figures.is_empty() {
        h.push_str("</main>\n<div class=\"figs\"><section><h2>Figures</h2>\n");
        for f in figures {
            let bytes = std::fs::read(&f.png).map_err(|e| ReportError::Io {
                path: f.png.clone(),
                action: "reading",
                source: e,
            })?;
            let svg_name = f.svg.file_name().and_then(|s| s.to_str()).unwrap_or("");
            let _ = writeln!(
                h,
                "<figure id=\"{}\"><img alt=\"{}\" src=\"data:image/png;base64,{}\">\
                 <figcaption><b>{}.</b> {} <span class=\"note\">(vector version: <code>{}</code>)</span></figcaption></figure>",
                esc(&f.stem),
                esc(&f.title),
                crate::base64::encode(&bytes),
                esc(&f.title),
                esc(&f.caption),
                esc(svg_name),
            );
        }
        h.push_str("</section></div>\n<main>\n");
    }

    // method, from the runs' scenarios
    h.push_str(&crate::describe::method_html(results));
    let settings = study_settings(results);
    if !settings.is_empty() {
        h.push_str("<h3>Settings of this run</h3>\n<table><tbody>");
        for (k, v) in &settings {
            let _ = write!(h, "<tr><th>{}</th><td>{}</td></tr>", esc(k), esc(v));
        }
        h.push_str("</tbody></table>\n");
    }
    h.push_str("</section>\n");

    if !spec.references.is_empty() {
        h.push_str("<section><h2>References</h2>\n<ul class=\"note\">");
        for r in &spec.references {
            let _ = write!(h, "<li>{}</li>", esc(r));
        }
        h.push_str("</ul></section>\n");
    }
    h.push_str(
        "</main>\n<footer><div class=\"wrap\">Generated by exoloop (exo-report). Self-contained page: \
         no scripts, no external resources.</div></footer>\n</body>\n</html>\n",
    );
    Ok(h)
}
