//! Writers and readable reports (CSV, .sto, JSON, figures, HTML) from the loop's results: one
//! writer for a run ([`write_run`], used by `exoloop run` and by the study for each condition) and
//! the study report ([`write_study`]), laid out from the study's spec (its tables and figures) and
//! the probes' columns, so any study gets its own report; the paper's (Sambhav et al. 2022, Front.
//! Robot. AI 9:768841, doi:10.3389/frobt.2022.768841) is one.
//!
//! [`write_study`] writes, atomically (`<file>.tmp` then rename), into one directory:
//! - per condition the files its scenario's `[output] formats` ask for (`<name>.csv`, `.sto`, `.json`);
//! - `summary.csv` (the comparison's reductions), `peaks.csv`, `summary.md`;
//! - every figure of the spec as `.png` and `.svg`;
//! - `report.html`: one self-contained page (figures embedded as base64 PNG, no network).
//!
//! Fonts: DejaVu Sans from the `dejavu` crate, registered with plotters' `ab_glyph` renderer; no
//! system font library is used.

mod base64;
pub mod bci;
mod describe;
mod figures;
mod format;
mod html;
mod tables;

use std::path::{Path, PathBuf};

use exo_sim::study::StudyResults;

pub use base64::encode as base64_encode;
pub use figures::{FigureFile, render_figures};
pub use html::report_html;
pub use tables::{peaks_csv, run_json, study_settings, summary_csv, summary_markdown, write_run};

/// Errors of writing a report.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A table or text file could not be written.
    #[error(transparent)]
    Osim(#[from] exo_osim::OsimError),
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

/// Writes every output of the study into `out_dir` (created if needed) and returns the paths
/// written, in order: per-condition files, `summary.csv`, `peaks.csv`, `summary.md`, figures
/// (`.png`, `.svg`), `report.html`.
pub fn write_study(results: &StudyResults, out_dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    if results.runs.is_empty() {
        return Err(ReportError::Empty);
    }
    std::fs::create_dir_all(out_dir).map_err(|e| ReportError::Io {
        path: out_dir.to_path_buf(),
        action: "creating directory",
        source: e,
    })?;
    let mut written = Vec::new();
    for r in &results.runs {
        written.extend(write_run(&r.result, out_dir, &r.scenario.output.formats)?);
    }
    let summary = results.summary();
    let peaks = results.peaks();
    if results.spec.comparison.is_some() {
        let p = out_dir.join("summary.csv");
        exo_osim::write_text_atomic(&p, &summary_csv(results, &summary))?;
        written.push(p);
    }
    if results.spec.peaks.is_some() {
        let p = out_dir.join("peaks.csv");
        exo_osim::write_text_atomic(&p, &peaks_csv(results, &peaks))?;
        written.push(p);
    }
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
