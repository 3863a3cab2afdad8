//! `exoloop study` and `exoloop run`: the paper's study, and one scenario.

use crate::common::{CliError, CliResult, write_table, write_text};
use exo_sim::scenario::Scenario;
use exo_sim::study::run_study;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};

/// Arguments of `exoloop study`.
#[derive(clap::Args, Debug)]
pub struct StudyCmd {
    /// Output folder.
    #[arg(long, default_value = "results/study")]
    out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// Optional JSON with `simulation_wall_s` (the 12 simulations only).
    #[arg(long)]
    stats: Option<PathBuf>,
    /// Control step, s (the paper's 1/120 by default).
    #[arg(long = "control-step", default_value_t = 1.0 / 120.0)]
    control_step: f64,
}

/// Arguments of `exoloop run`.
#[derive(clap::Args, Debug)]
pub struct RunCmd {
    /// Scenario file (TOML; see examples/).
    scenario: PathBuf,
    /// Output folder.
    #[arg(long, default_value = "results/run")]
    out: PathBuf,
}

fn make_dir(dir: &Path) -> CliResult<()> {
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::Input(format!("--out {}: cannot create the folder: {e}", dir.display())))
}

/// Runs `exoloop study`.
pub fn run_study_cmd(cmd: StudyCmd) -> CliResult<()> {
    if !(cmd.control_step > 0.0 && cmd.control_step <= 0.1) {
        return Err(CliError::Input(format!("--control-step: expected 0 < h <= 0.1 s, found {}", cmd.control_step)));
    }
    let model = exo_msk::Model::from_document(&exo_msk::model::arm26_document())?;
    let bar = ProgressBar::new(12);
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} simulations {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let results = run_study(&model, cmd.control_step, cmd.jobs, |k| {
        bar.set_message(k.file_stem());
        bar.inc(1);
    })
    .map_err(|e| CliError::Simulation(e.to_string()))?;
    bar.finish_and_clear();
    make_dir(&cmd.out)?;
    let files =
        exo_report::write_study(&results, &cmd.out).map_err(|e| CliError::Simulation(format!("report: {e}")))?;
    if let Some(p) = &cmd.stats {
        let json = serde_json::json!({ "simulation_wall_s": results.simulation_wall_s, "jobs": results.jobs });
        write_text(p, &format!("{}\n", serde_json::to_string_pretty(&json).unwrap_or_default()))?;
    }
    eprintln!(
        "exoloop: 12 simulations in {:.3} s on {} thread(s); {} files in {}",
        results.simulation_wall_s,
        results.jobs,
        files.len(),
        cmd.out.display()
    );
    for row in results.summary() {
        eprintln!(
            "  {:<5} {:>3} kg  {:<22} reduction {:>7.2} %  (paper {})",
            row.speed.as_str(),
            row.load_kg,
            row.measure.column(),
            row.reduction_percent,
            row.paper_reduction_percent.map_or("-".to_string(), |p| format!("{p} %"))
        );
    }
    Ok(())
}

/// Runs `exoloop run`.
pub fn run_scenario_cmd(cmd: RunCmd) -> CliResult<()> {
    let scenario = Scenario::read(&cmd.scenario).map_err(|e| CliError::Input(e.to_string()))?;
    let base = cmd.scenario.parent().map(Path::to_path_buf).unwrap_or_default();
    let file = cmd.scenario.display().to_string();
    let mut lp = scenario.build(&base, None, &file).map_err(|e| CliError::Input(e.to_string()))?;
    let rec = lp.run().map_err(|e| CliError::Simulation(e.to_string()))?;
    make_dir(&cmd.out)?;
    let rows: Vec<Vec<f64>> =
        (0..rec.columns.first().map_or(0, |c| c.len())).map(|i| rec.columns.iter().map(|c| c[i]).collect()).collect();
    let csv = cmd.out.join(format!("{}.csv", scenario.name));
    let sto = cmd.out.join(format!("{}.sto", scenario.name));
    if scenario.output.wants("csv") {
        write_table(&csv, &scenario.name, &rec.names, &rows)?;
    }
    if scenario.output.wants("sto") {
        write_table(&sto, &scenario.name, &rec.names, &rows)?;
    }
    let json = serde_json::json!({
        "tracking_rms_rad": rec.tracking_rms_rad, "tracking_max_rad": rec.tracking_max_rad,
        "infeasible_steps": rec.infeasible_steps, "wall_s": rec.wall_s, "rhs_evaluations": rec.rhs_evaluations,
    });
    if scenario.output.wants("json") {
        let text = format!("{}\n", serde_json::to_string_pretty(&json).unwrap_or_default());
        write_text(&cmd.out.join(format!("{}.json", scenario.name)), &text)?;
    }
    eprintln!(
        "exoloop: {} in {:.3} s: tracking RMS {:.3} mrad, {} infeasible steps; outputs in {}",
        scenario.name,
        rec.wall_s,
        rec.tracking_rms_rad * 1e3,
        rec.infeasible_steps,
        cmd.out.display()
    );
    Ok(())
}
