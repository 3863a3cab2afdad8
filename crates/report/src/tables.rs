//! Tables: per-condition `.csv`/`.sto`, `summary.csv`, `peaks.csv` and `summary.md`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use exo_osim::format_number;
use exo_sim::results::{
    ConditionResult, Measure, PeakRow, Speed, StudyResults, SummaryRow, format_load_kg, paper_strap_peaks_n,
};

use crate::ReportError;
use crate::format::{fixed, opt_fixed, paper, sig};

/// Header of `summary.csv`.
pub(crate) const SUMMARY_HEADER: &str =
    "speed,load_kg,measure,unassisted_rms,assisted_rms,reduction_percent,paper_reduction_percent";
/// Header of `peaks.csv`.
pub(crate) const PEAKS_HEADER: &str = "speed,load_kg,strap_normal_peak_n,strap_shear_peak_n,flexor_tension_peak_n";

/// Write `<stem>.csv` and `<stem>.sto` (OpenSim Storage version=1, `inDegrees=no`, title = stem)
/// for one condition; returns both paths.
pub fn write_condition_tables(c: &ConditionResult, out_dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    c.validate()?;
    let stem = c.key.file_stem();
    let labels = c.column_names();
    let rows = c.rows();
    let csv = out_dir.join(format!("{stem}.csv"));
    exo_osim::write_csv(&csv, &labels, &rows)?;
    let sto = out_dir.join(format!("{stem}.sto"));
    exo_osim::write_sto(&sto, &stem, &labels, &rows, false)?;
    Ok(vec![csv, sto])
}

/// `summary.csv` text: header then one line per [`SummaryRow`] (numbers in shortest round-trip
/// form; an absent paper value is an empty cell).
pub fn summary_csv(rows: &[SummaryRow]) -> String {
    let mut s = String::from(SUMMARY_HEADER);
    s.push('\n');
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{}",
            r.speed.as_str(),
            format_load_kg(r.load_kg),
            r.measure.column(),
            format_number(r.unassisted_rms),
            format_number(r.assisted_rms),
            format_number(r.reduction_percent),
            r.paper_reduction_percent.map(format_number).unwrap_or_default()
        );
    }
    s
}

/// `peaks.csv` text: header then one line per assisted run.
pub fn peaks_csv(rows: &[PeakRow]) -> String {
    let mut s = String::from(PEAKS_HEADER);
    s.push('\n');
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{},{},{}",
            r.speed.as_str(),
            format_load_kg(r.load_kg),
            format_number(r.strap_normal_peak_n),
            format_number(r.strap_shear_peak_n),
            format_number(r.flexor_tension_peak_n)
        );
    }
    s
}

/// One line of the ours-vs-paper matrix: a measure at a speed, (ours, paper) per load.
pub(crate) struct MatrixRow {
    pub measure: Measure,
    pub speed: Speed,
    pub cells: Vec<(Option<f64>, Option<f64>)>,
}

/// The reduction table laid out like the paper's: rows measure x speed, columns loads.
pub(crate) fn reduction_matrix(summary: &[SummaryRow], loads: &[f64]) -> Vec<MatrixRow> {
    let mut out = Vec::new();
    for measure in Measure::ALL {
        for speed in Speed::ALL {
            let cells: Vec<(Option<f64>, Option<f64>)> = loads
                .iter()
                .map(|l| {
                    let r = summary
                        .iter()
                        .find(|r| r.measure == measure && r.speed == speed && (r.load_kg - l).abs() < 1e-9);
                    (r.map(|r| r.reduction_percent), measure.paper_reduction_percent(speed, *l))
                })
                .collect();
            if cells.iter().any(|(o, _)| o.is_some()) {
                out.push(MatrixRow { measure, speed, cells });
            }
        }
    }
    out
}

/// Loads (kg) that appear in the summary, ascending.
pub(crate) fn summary_loads(summary: &[SummaryRow]) -> Vec<f64> {
    let mut v: Vec<f64> = Vec::new();
    for r in summary {
        if !v.iter().any(|l| (l - r.load_kg).abs() < 1e-9) {
            v.push(r.load_kg);
        }
    }
    v.sort_by(|a, b| a.total_cmp(b));
    v
}

/// Unit suffix in parentheses, or nothing for dimensionless measures.
pub(crate) fn unit_suffix(m: Measure) -> String {
    if m.unit().is_empty() { String::new() } else { format!(" ({})", m.unit()) }
}

/// The known causes of difference from the paper (paper-platform §5), one sentence each.
pub(crate) const KNOWN_DIFFERENCES: [&str; 3] = [
    "A gravity compensator cannot cancel the inertial moment, which is large at T = 1 s, so the fast \
     reductions of muscle moment and activation are smaller than a pure-gravity task would give.",
    "The metabolic rate includes the basal term (1.2 W/kg x whole model mass, load included), which \
     assistance cannot lower; it dilutes the metabolic reduction.",
    "The paper's normal/shear ratio implies a flatter cable angle than Table 1's anchors give, so with \
     Table 1's anchors the strap normal force is expected to be larger relative to the shear force than in the paper.",
];

/// `summary.md`: the paper's reduction table with ours beside it, the RMS values, peak strap forces,
/// tracking error, infeasible steps and timing.
pub fn summary_markdown(results: &StudyResults, summary: &[SummaryRow], peaks: &[PeakRow]) -> String {
    let mut s = String::new();
    let loads = summary_loads(summary);
    let _ = writeln!(s, "# exoloop study: closed-loop elbow exosuit (Sambhav et al. 2022)\n");
    let _ = writeln!(
        s,
        "{} simulations, control step h = {} ms, simulated in {} s of wall-clock time \
         ({} worker thread{}; simulations only, no output or plotting). Infeasible static-optimisation \
         steps: {} of {} samples.\n",
        results.conditions.len(),
        sig(results.control_step_s * 1e3, 4),
        sig(results.simulation_wall_s, 3),
        results.jobs.max(1),
        if results.jobs > 1 { "s" } else { "" },
        results.total_infeasible_steps(),
        results.total_samples(),
    );

    let _ = writeln!(s, "## RMS reduction with assistance, ours vs the paper (%)\n");
    let mut head = String::from("| measure | speed |");
    let mut rule = String::from("|---|---|");
    for l in &loads {
        let _ = write!(head, " {} kg ours | {} kg paper |", format_load_kg(*l), format_load_kg(*l));
        rule.push_str("---:|---:|");
    }
    let _ = writeln!(s, "{head}\n{rule}");
    for row in reduction_matrix(summary, &loads) {
        let _ = write!(s, "| {} | {} |", row.measure.title(), row.speed);
        for (o, p) in &row.cells {
            let _ = write!(s, " {} | {} |", opt_fixed(*o, 1), paper(*p));
        }
        s.push('\n');
    }

    let _ = writeln!(s, "\n## RMS values over the samples\n");
    let _ = writeln!(s, "| speed | load (kg) | measure | unassisted RMS | assisted RMS | reduction % | paper % |");
    let _ = writeln!(s, "|---|---:|---|---:|---:|---:|---:|");
    for r in summary {
        let _ = writeln!(
            s,
            "| {} | {} | {}{} | {} | {} | {} | {} |",
            r.speed,
            format_load_kg(r.load_kg),
            r.measure.column(),
            unit_suffix(r.measure),
            sig(r.unassisted_rms, 4),
            sig(r.assisted_rms, 4),
            fixed(r.reduction_percent, 1),
            paper(r.paper_reduction_percent)
        );
    }

    let extra = results.extra_summary();
    if !extra.is_empty() {
        let _ = writeln!(s, "\n## Additional measures (not in the paper's table)\n");
        let _ = writeln!(s, "| speed | load (kg) | measure | unassisted RMS | assisted RMS | reduction % |");
        let _ = writeln!(s, "|---|---:|---|---:|---:|---:|");
        for r in &extra {
            let _ = writeln!(
                s,
                "| {} | {} | {}{} | {} | {} | {} |",
                r.speed,
                format_load_kg(r.load_kg),
                r.measure.column(),
                unit_suffix(r.measure),
                sig(r.unassisted_rms, 4),
                sig(r.assisted_rms, 4),
                fixed(r.reduction_percent, 1)
            );
        }
    }

    let _ = writeln!(s, "\n## Peak forces over the assisted motion (N)\n");
    let _ = writeln!(
        s,
        "| speed | load (kg) | strap normal, ours | strap normal, paper | strap shear, ours | strap shear, paper | flexor cable tension |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|");
    for p in peaks {
        let paper_pk = paper_strap_peaks_n(p.load_kg);
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            p.speed,
            format_load_kg(p.load_kg),
            fixed(p.strap_normal_peak_n, 1),
            opt_fixed(paper_pk.map(|x| x.0), 0),
            fixed(p.strap_shear_peak_n, 1),
            opt_fixed(paper_pk.map(|x| x.1), 0),
            fixed(p.flexor_tension_peak_n, 1)
        );
    }

    let _ = writeln!(s, "\n## Runs: tracking error, infeasible steps, timing\n");
    let _ = writeln!(
        s,
        "| condition | samples | tracking RMS (mrad) | tracking max (mrad) | infeasible SO steps | metabolic energy (J) | wall time (ms) |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|");
    for c in &results.conditions {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            c.key.file_stem(),
            c.n_samples(),
            fixed(c.tracking_rms_rad * 1e3, 3),
            fixed(c.tracking_max_rad * 1e3, 3),
            c.infeasible_steps,
            opt_fixed(c.metabolic_energy_j(), 2),
            fixed(c.wall_s * 1e3, 2)
        );
    }
    let _ = writeln!(
        s,
        "\nTotal: {} s for the simulations (h = {} ms).",
        sig(results.simulation_wall_s, 4),
        sig(results.control_step_s * 1e3, 4)
    );

    let _ = writeln!(s, "\n## Known causes of difference from the paper\n");
    for d in KNOWN_DIFFERENCES {
        let _ = writeln!(s, "- {d}");
    }
    let _ = writeln!(s, "\nThe model was not tuned toward the paper's numbers.");

    if !results.settings.is_empty() {
        let _ = writeln!(s, "\n## Settings\n");
        let _ = writeln!(s, "| setting | value |\n|---|---|");
        for (k, v) in &results.settings {
            let _ = writeln!(s, "| {} | {} |", k.replace('|', "\\|"), v.replace('|', "\\|"));
        }
    }
    s
}
