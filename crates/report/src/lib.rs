//! Writers and readable reports (CSV, .sto, figures, HTML) from the results of the paper's study
//! (Sambhav et al. 2022, Front. Robot. AI 9:768841, doi:10.3389/frobt.2022.768841).
//!
//! [`write_study`] writes, atomically (`<file>.tmp` then rename), into one directory:
//! - per condition `<stem>.csv` and `<stem>.sto` (OpenSim Storage, version=1), every column of
//!   [`exo_sim::results::ConditionResult`];
//! - `summary.csv`, `peaks.csv`, `summary.md` (the paper's table beside ours);
//! - figures `fig3_reference`, `fig4_activations_fast`, `fig4_activations_slow`,
//!   `fig5_moment_metabolics`, `fig6_activation_rms`, `fig7_forces`, each as `.png` and `.svg`;
//! - `report.html`: one self-contained page (figures embedded as base64 PNG, no network).
//!
//! Fonts: DejaVu Sans from the `dejavu` crate, registered with plotters' `ab_glyph` renderer; no
//! system font library is used.

mod base64;
mod figures;
mod format;
mod html;
mod tables;

use std::path::{Path, PathBuf};

use exo_sim::results::StudyResults;

pub use base64::encode as base64_encode;
pub use figures::{FIGURES, FigureFile, render_figures};
pub use html::report_html;
pub use tables::{peaks_csv, summary_csv, summary_markdown, write_condition_tables};

/// Errors of writing a report.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A table or text file could not be written.
    #[error(transparent)]
    Osim(#[from] exo_osim::OsimError),
    /// A condition's columns are malformed.
    #[error("invalid results: {0}")]
    Results(#[from] exo_sim::results::ResultsError),
    /// Any other file-system failure.
    #[error("{path}: I/O error while {action}: {source}", path = path.display())]
    Io {
        /// The file or directory concerned.
        path: PathBuf,
        /// What was being done (`"creating directory"`, `"renaming"`, `"reading"`).
        action: &'static str,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// Drawing a figure failed.
    #[error("figure {figure}: drawing failed: {message}")]
    Plot {
        /// Figure file stem.
        figure: String,
        /// The backend's message.
        message: String,
    },
    /// The embedded font could not be registered.
    #[error("font registration failed: expected a valid TrueType font for '{0}'")]
    Font(&'static str),
    /// Nothing to report.
    #[error("expected at least one condition in the study results, found none")]
    Empty,
}

/// Write every output of the study into `out_dir` (created if needed) and return the paths
/// written, in order: per-condition `.csv`/`.sto`, `summary.csv`, `peaks.csv`, `summary.md`,
/// figures (`.png`, `.svg`), `report.html`.
pub fn write_study(results: &StudyResults, out_dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    if results.conditions.is_empty() {
        return Err(ReportError::Empty);
    }
    for c in &results.conditions {
        c.validate()?;
    }
    std::fs::create_dir_all(out_dir).map_err(|e| ReportError::Io {
        path: out_dir.to_path_buf(),
        action: "creating directory",
        source: e,
    })?;
    let mut written = Vec::new();
    for c in &results.conditions {
        written.extend(write_condition_tables(c, out_dir)?);
    }
    let summary = results.summary();
    let peaks = results.peaks();
    let p = out_dir.join("summary.csv");
    exo_osim::write_text_atomic(&p, &summary_csv(&summary))?;
    written.push(p);
    let p = out_dir.join("peaks.csv");
    exo_osim::write_text_atomic(&p, &peaks_csv(&peaks))?;
    written.push(p);
    let p = out_dir.join("summary.md");
    exo_osim::write_text_atomic(&p, &summary_markdown(results, &summary, &peaks))?;
    written.push(p);
    let figs = render_figures(results, out_dir)?;
    for f in &figs {
        written.push(f.png.clone());
        written.push(f.svg.clone());
    }
    let p = out_dir.join("report.html");
    exo_osim::write_text_atomic(&p, &report_html(results, &summary, &peaks, &figs)?)?;
    written.push(p);
    Ok(written)
}
