//! `report.html`: one self-contained page (inline CSS, figures as base64 PNG, no network).

use std::fmt::Write as _;

use exo_sim::results::{PeakRow, StudyResults, SummaryRow, format_load_kg, paper_strap_peaks_n};

use crate::ReportError;
use crate::figures::FigureFile;
use crate::format::{fixed, html_escape as esc, opt_fixed, paper, sig};
use crate::tables::{KNOWN_DIFFERENCES, reduction_matrix, summary_loads, unit_suffix};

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

/// Build the page. Reads each figure's PNG to embed it.
pub fn report_html(
    results: &StudyResults,
    summary: &[SummaryRow],
    peaks: &[PeakRow],
    figures: &[FigureFile],
) -> Result<String, ReportError> {
    let loads = summary_loads(summary);
    let mut h = String::with_capacity(1 << 20);
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    h.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    h.push_str("<title>exoloop study: closed-loop elbow exosuit</title>\n<style>");
    h.push_str(CSS);
    h.push_str("</style>\n</head>\n<body>\n");

    // header and key numbers
    let _ = writeln!(
        h,
        "<header><div class=\"wrap\"><h1>Closed-loop elbow exosuit study</h1>\
         <p>exoloop reproduction of Sambhav et al. (2022), <i>An Integrated Dynamic Closed Loop Simulation \
         Platform for Elbow Flexion Augmentation Using an Upper Limb Exosuit Model</i>, Front. Robot. AI 9:768841.</p>\
         </div></header>\n<main>\n"
    );
    let worst_rms = results.conditions.iter().map(|c| c.tracking_rms_rad).fold(0.0_f64, f64::max);
    let _ = write!(
        h,
        "<div class=\"kpis\">\
         <div class=\"kpi\"><div class=\"v\">{}</div><div class=\"k\">simulations (speed × load × assistance)</div></div>\
         <div class=\"kpi\"><div class=\"v\">{} s</div><div class=\"k\">wall time of the simulations ({} thread{})</div></div>\
         <div class=\"kpi\"><div class=\"v\">{} ms</div><div class=\"k\">control step h</div></div>\
         <div class=\"kpi\"><div class=\"v\">{} mrad</div><div class=\"k\">worst tracking RMS error</div></div>\
         <div class=\"kpi\"><div class=\"v\">{}</div><div class=\"k\">infeasible static-optimisation steps (of {} samples)</div></div>\
         </div>",
        results.conditions.len(),
        sig(results.simulation_wall_s, 3),
        results.jobs.max(1),
        if results.jobs > 1 { "s" } else { "" },
        sig(results.control_step_s * 1e3, 4),
        fixed(worst_rms * 1e3, 3),
        results.total_infeasible_steps(),
        results.total_samples()
    );

    // the paper's table with ours beside it
    h.push_str("<section><h2>RMS reduction with assistance: ours vs the paper</h2>\n");
    h.push_str(
        "<p>Reduction = 100 (RMS<sub>unassisted</sub> − RMS<sub>assisted</sub>) / RMS<sub>unassisted</sub>, \
         RMS over the control-step samples of the motion. <b>Ours</b> in blue, the paper's values in grey.</p>\n",
    );
    h.push_str("<table><thead><tr><th rowspan=\"2\">measure</th><th rowspan=\"2\">speed</th>");
    for l in &loads {
        let _ = write!(h, "<th class=\"group\" colspan=\"2\">{} kg</th>", esc(&format_load_kg(*l)));
    }
    h.push_str("</tr><tr>");
    for _ in &loads {
        h.push_str("<th class=\"n sep\">ours %</th><th class=\"n\">paper %</th>");
    }
    h.push_str("</tr></thead><tbody>\n");
    for row in reduction_matrix(summary, &loads) {
        let _ = write!(h, "<tr><td>{}</td><td>{}</td>", esc(row.measure.title()), row.speed);
        for (o, p) in &row.cells {
            h.push_str(&num_cell(&opt_fixed(*o, 1), "ours sep"));
            h.push_str(&num_cell(&paper(*p), "paper"));
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</tbody></table>\n");

    h.push_str("<h3>RMS values behind the reductions</h3>\n<table><thead><tr><th>speed</th><th class=\"n\">load (kg)</th><th>measure</th>\
         <th class=\"n\">unassisted RMS</th><th class=\"n\">assisted RMS</th><th class=\"n\">reduction %</th><th class=\"n\">paper %</th></tr></thead><tbody>\n");
    for r in summary {
        let _ = writeln!(
            h,
            "<tr><td>{}</td>{}<td>{}{}</td>{}{}{}{}</tr>",
            r.speed,
            num_cell(&format_load_kg(r.load_kg), ""),
            esc(r.measure.column()),
            esc(&unit_suffix(r.measure)),
            num_cell(&sig(r.unassisted_rms, 4), ""),
            num_cell(&sig(r.assisted_rms, 4), ""),
            num_cell(&fixed(r.reduction_percent, 1), "ours"),
            num_cell(&paper(r.paper_reduction_percent), "paper"),
        );
    }
    h.push_str("</tbody></table>\n");
    let extra = results.extra_summary();
    if !extra.is_empty() {
        h.push_str("<h3>Additional measures (not in the paper's table)</h3>\n<table><thead><tr><th>speed</th>\
             <th class=\"n\">load (kg)</th><th>measure</th><th class=\"n\">unassisted RMS</th><th class=\"n\">assisted RMS</th>\
             <th class=\"n\">reduction %</th></tr></thead><tbody>\n");
        for r in &extra {
            let _ = writeln!(
                h,
                "<tr><td>{}</td>{}<td>{}{}</td>{}{}{}</tr>",
                r.speed,
                num_cell(&format_load_kg(r.load_kg), ""),
                esc(r.measure.column()),
                esc(&unit_suffix(r.measure)),
                num_cell(&sig(r.unassisted_rms, 4), ""),
                num_cell(&sig(r.assisted_rms, 4), ""),
                num_cell(&fixed(r.reduction_percent, 1), "ours"),
            );
        }
        h.push_str("</tbody></table>\n");
    }
    h.push_str("<h3>Known causes of difference</h3>\n<ul>");
    for d in KNOWN_DIFFERENCES {
        let _ = write!(h, "<li>{}</li>", esc(d));
    }
    h.push_str("</ul>\n<p class=\"note\">Nothing was tuned toward the paper's numbers.</p></section>\n");

    // peaks
    h.push_str("<section><h2>Peak forces over the assisted motion</h2>\n");
    h.push_str(
        "<p>Forearm strap force = sum of the cable forces on the forearm anchors, in the forearm frame: \
         normal = perpendicular to the forearm (x), shear = along it (y); peaks are max |·|.</p>\n",
    );
    h.push_str(
        "<table><thead><tr><th>speed</th><th class=\"n\">load (kg)</th>\
         <th class=\"n sep\">strap normal, ours (N)</th><th class=\"n\">paper (N)</th>\
         <th class=\"n sep\">strap shear, ours (N)</th><th class=\"n\">paper (N)</th>\
         <th class=\"n sep\">flexor cable tension (N)</th></tr></thead><tbody>\n",
    );
    for p in peaks {
        let paper_pk = paper_strap_peaks_n(p.load_kg);
        let _ = writeln!(
            h,
            "<tr><td>{}</td>{}{}{}{}{}{}</tr>",
            p.speed,
            num_cell(&format_load_kg(p.load_kg), ""),
            num_cell(&fixed(p.strap_normal_peak_n, 1), "ours sep"),
            num_cell(&opt_fixed(paper_pk.map(|x| x.0), 0), "paper"),
            num_cell(&fixed(p.strap_shear_peak_n, 1), "ours sep"),
            num_cell(&opt_fixed(paper_pk.map(|x| x.1), 0), "paper"),
            num_cell(&fixed(p.flexor_tension_peak_n, 1), "sep"),
        );
    }
    h.push_str("</tbody></table></section>\n");

    // runs
    h.push_str("<section><h2>Runs: tracking, feasibility, timing</h2>\n");
    h.push_str("<table><thead><tr><th>condition</th><th class=\"n\">samples</th><th class=\"n\">tracking RMS (mrad)</th>\
         <th class=\"n\">tracking max (mrad)</th><th class=\"n\">infeasible SO steps</th><th class=\"n\">metabolic energy (J)</th>\
         <th class=\"n\">wall time (ms)</th></tr></thead><tbody>\n");
    for c in &results.conditions {
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td>{}{}{}{}{}{}</tr>",
            esc(&c.key.file_stem()),
            num_cell(&c.n_samples().to_string(), ""),
            num_cell(&fixed(c.tracking_rms_rad * 1e3, 3), ""),
            num_cell(&fixed(c.tracking_max_rad * 1e3, 3), ""),
            num_cell(&c.infeasible_steps.to_string(), ""),
            num_cell(&opt_fixed(c.metabolic_energy_j(), 2), ""),
            num_cell(&fixed(c.wall_s * 1e3, 2), ""),
        );
    }
    let _ = writeln!(
        h,
        "</tbody></table>\n<p class=\"note\">Total wall time of the {} simulations: {} s \
         (simulations only; writing and plotting excluded).</p></section>",
        results.conditions.len(),
        sig(results.simulation_wall_s, 4)
    );

    // figures
    // figures get a wider column than the text: they are 1600 px wide
    h.push_str("</main>\n<div class=\"figs\"><section><h2>Figures</h2>\n");
    for f in figures {
        let bytes =
            std::fs::read(&f.png).map_err(|e| ReportError::Io { path: f.png.clone(), action: "reading", source: e })?;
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

    // method
    let step_ms = sig(results.control_step_s * 1e3, 4);
    let _ = write!(
        h,
        "<section><h2>Method</h2>\n\
<p><b>Model.</b> arm26 (OpenSim's two-degree-of-freedom arm after Holzbaur et al. 2005) with the shoulder locked at 0 rad, \
so the humerus hangs vertically and the elbow flexion <code>r_elbow_flex</code> is the only free coordinate; six Thelen (2003) \
Hill-type muscles with elastic tendons (BIClong, BICshort, BRA, TRIlong, TRIlat, TRImed). A point mass of 0, 2 or 5 kg is fixed \
to the hand 0.35 m from the elbow.</p>\n\
<p><b>Task.</b> A minimum-jerk elbow flexion from 0 to 1.57 rad in T = 1 s (fast) or 2 s (slow), sampled every \
h = {step_ms} ms; twelve simulations: two speeds × three loads × unassisted / assisted.</p>\n\
<p><b>The loop</b>, repeated every control step from the measured state (q, q̇) of the plant:</p>\n<ol>\
<li>desired acceleration q̈<sub>des</sub> = q̈<sub>ref</sub> + k<sub>p</sub>(q<sub>ref</sub> − q) + k<sub>v</sub>(q̇<sub>ref</sub> − q̇), \
k<sub>p</sub> = 900 s⁻², k<sub>v</sub> = 60 s⁻¹ (the paper's eq. 2);</li>\
<li>inverse dynamics with muscles and cables inactive: τ<sub>ID</sub> = M(q) q̈<sub>des</sub> − G(q) − C(q, q̇), load included (eq. 1);</li>\
<li>the exosuit's gravity-compensation controller τ<sub>a</sub> = (m g l<sub>c</sub> + M g l<sub>l</sub>) sin θ (eq. 9, m = 1.53 kg, \
l<sub>c</sub> = 0.18 m, l<sub>l</sub> = 0.35 m: the controller's own estimates) and the actuator module turning τ<sub>a</sub> into the \
flexor or extensor cable tension T = τ<sub>a</sub>/r (eqs. 10–13); the cables are straight two-point path actuators between an arm \
strap and a forearm strap (Table 1 anchors), giving the device moment A = T<sub>1</sub> r<sub>1</sub> − T<sub>2</sub> r<sub>2</sub>;</li>\
<li>static optimisation of the muscle moment τ<sub>m</sub> = τ<sub>ID</sub> − A: minimise Σ a<sub>i</sub>² subject to \
Σ r<sub>i</sub> F<sub>0,i</sub> (a<sub>i</sub> f<sub>L</sub> f<sub>V</sub> + f<sub>P</sub>) cos α<sub>i</sub> = τ<sub>m</sub> and \
0.01 ≤ a<sub>i</sub> ≤ 1 at the current fibre state (eqs. 3–6); an out-of-reach target saturates and is counted as infeasible;</li>\
<li>activation-dynamics inversion: the excitation held over the step that carries each activation exactly to its target \
(Thelen 2003 first-order dynamics, eqs. 7–8);</li>\
<li>forward dynamics of the full musculoskeletal model with the excitations and cable tensions held over the step \
(Runge–Kutta–Merson, accuracy 10⁻⁸), integrating the angle, speed, activations and fibre lengths;</li>\
<li>analyses at each sample: elbow joint reaction force on the forearm, forearm strap normal and shear force, and the \
Umberger (2010) metabolic rate (activation/maintenance, shortening and work terms, basal 1.2 W/kg of the whole model mass).</li>\
</ol>\n\
<p>The loop follows the paper's MATLAB–OpenSim platform, itself a computed-muscle-control scheme (Thelen, Anderson &amp; Delp 2003), \
re-implemented in Rust with the physics of OpenSim 4.6 (Delp et al. 2007; Seth et al. 2018).</p>\n"
    );
    if !results.settings.is_empty() {
        h.push_str("<h3>Settings of this run</h3>\n<table><tbody>");
        for (k, v) in &results.settings {
            let _ = write!(h, "<tr><th>{}</th><td>{}</td></tr>", esc(k), esc(v));
        }
        h.push_str("</tbody></table>\n");
    }
    h.push_str("</section>\n");

    // references
    h.push_str(
        "<section><h2>References</h2>\n<ul class=\"note\">\
<li>Sambhav R, Jena S, Chatterjee A, Bhasin S, Santapuri S, Kumar L, Muthukrishnan SP, Roy S (2022). An Integrated Dynamic \
Closed Loop Simulation Platform for Elbow Flexion Augmentation Using an Upper Limb Exosuit Model. Front. Robot. AI 9:768841. \
doi:10.3389/frobt.2022.768841</li>\
<li>Delp SL, Anderson FC, Arnold AS, et al. (2007). OpenSim: open-source software to create and analyze dynamic simulations of \
movement. IEEE Trans. Biomed. Eng. 54:1940–1950. doi:10.1109/TBME.2007.901024</li>\
<li>Seth A, Hicks JL, Uchida TK, et al. (2018). OpenSim: simulating musculoskeletal dynamics and neuromuscular control to study \
human and animal movement. PLoS Comput. Biol. 14:e1006223. doi:10.1371/journal.pcbi.1006223</li>\
<li>Holzbaur KRS, Murray WM, Delp SL (2005). A model of the upper extremity for simulating musculoskeletal surgery and analyzing \
neuromuscular control. Ann. Biomed. Eng. 33:829–840. doi:10.1007/s10439-005-3320-7</li>\
<li>Thelen DG (2003). Adjustment of muscle mechanics model parameters to simulate dynamic contractions in older adults. \
J. Biomech. Eng. 125:70–77. doi:10.1115/1.1531112</li>\
<li>Thelen DG, Anderson FC, Delp SL (2003). Generating dynamic simulations of movement using computed muscle control. \
J. Biomech. 36:321–328. doi:10.1016/S0021-9290(02)00432-3</li>\
<li>Umberger BR, Gerritsen KGM, Martin PE (2003). A model of human muscle energy expenditure. Comput. Methods Biomech. \
Biomed. Eng. 6:99–111.</li>\
<li>Umberger BR (2010). Stance and swing phase costs in human walking. J. R. Soc. Interface 7:1329–1340.</li>\
</ul></section>\n",
    );
    h.push_str(
        "</main>\n<footer><div class=\"wrap\">Generated by exoloop (exo-report). Self-contained page: \
         no scripts, no external resources.</div></footer>\n</body>\n</html>\n",
    );
    Ok(h)
}
