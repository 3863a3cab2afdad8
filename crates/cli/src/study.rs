//! `exoloop study` and `exoloop run`: a study (the paper's by default, or a study file), and one
//! scenario.

use crate::common::{CliError, CliResult, report_diagnostics, write_text};
use exo_sim::scenario::Scenario;
use exo_sim::study::{Study, run_study};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};

/// Arguments of `exoloop study`.
#[derive(clap::Args, Debug)]
pub struct StudyCmd {
    /// A study file (TOML: a base scenario, conditions as overrides, tables and figures); default:
    /// the paper's study (Sambhav et al. 2022), embedded.
    study: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "results/study")]
    out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// Optional JSON with `simulation_wall_s` (the simulations only) and `jobs`.
    #[arg(long)]
    stats: Option<PathBuf>,
    /// Control step of every condition, s (overrides the study's `loop.control_step_s`).
    #[arg(long = "control-step", allow_negative_numbers = true)]
    control_step: Option<f64>,
}

/// Arguments of `exoloop run`.
#[derive(clap::Args, Debug)]
pub struct RunCmd {
    /// Scenario file (TOML; see examples/).
    scenario: PathBuf,
    /// Output folder.
    #[arg(long, default_value = "results/run")]
    out: PathBuf,
    /// Print the resolved scenario (every default filled in) as TOML on stdout and exit; running
    /// that file gives the same outputs.
    #[arg(long = "print-resolved")]
    print_resolved: bool,
}

fn make_dir(dir: &Path) -> CliResult<()> {
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::Input(format!("--out {}: cannot create the folder: {e}", dir.display())))
}

/// Runs `exoloop study`.
pub fn run_study_cmd(cmd: StudyCmd) -> CliResult<()> {
    let mut study = match &cmd.study {
        Some(p) => Study::read(p),
        None => Study::paper(),
    }
    .map_err(|e| CliError::Input(e.to_string()))?;
    if let Some(h) = cmd.control_step {
        let settings = exo_sim::LoopSettings { control_step_s: h, ..Default::default() };
        if let Err((_, message)) = settings.validate() {
            return Err(CliError::Input(format!("--control-step {h}: {message}")));
        }
        study
            .set_everywhere("loop.control_step_s", toml::Value::Float(h))
            .map_err(|e| CliError::Input(e.to_string()))?;
    }
    let n = study.scenarios.len();
    let bar = ProgressBar::new(n as u64);
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} simulations {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let results = run_study(&study, cmd.jobs, |name| {
        bar.set_message(name.to_string());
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
        "exoloop: {} simulations in {:.3} s on {} thread(s); {} files in {}",
        results.runs.len(),
        results.simulation_wall_s,
        results.jobs,
        files.len(),
        cmd.out.display()
    );
    let label = results.spec.comparison.as_ref().and_then(|c| c.reference.as_ref()).map(|r| r.label.clone());
    for row in results.summary() {
        let group: Vec<String> = row.group.iter().map(|(f, v)| results.level_title(f, v)).collect();
        eprintln!(
            "  {:<14} {:<22} reduction {:>7.2} %{}",
            group.join(", "),
            row.measure,
            row.reduction_percent,
            match (&label, row.reference_percent) {
                (Some(l), Some(p)) => format!("  ({l} {p} %)"),
                _ => String::new(),
            }
        );
    }
    Ok(())
}

/// Runs `exoloop run`.
pub fn run_scenario_cmd(cmd: RunCmd) -> CliResult<()> {
    let scenario = Scenario::read(&cmd.scenario).map_err(|e| CliError::Input(e.to_string()))?;
    let base = cmd.scenario.parent().map(Path::to_path_buf).unwrap_or_default();
    let file = cmd.scenario.display().to_string();
    let doc = exo_sim::scenario::load_document(&scenario.model.source, &base)
        .map_err(|message| CliError::Input(format!("{file}: key `model.source`: {message}")))?;
    report_diagnostics(&doc.diagnostics);
    let model = exo_msk::Model::from_document(&doc)?;
    if cmd.print_resolved {
        let resolved = scenario.resolve(&base, Some(&model), &file).map_err(|e| CliError::Input(e.to_string()))?;
        print!("{}", resolved.to_toml());
        return Ok(());
    }
    let mut lp = scenario.build(&base, Some(model), &file).map_err(|e| CliError::Input(e.to_string()))?;
    let result = lp.run().map_err(|e| CliError::Simulation(format!("{file}: {e}")))?;
    make_dir(&cmd.out)?;
    exo_report::write_run(&result, &cmd.out, &scenario.output.formats)
        .map_err(|e| CliError::Simulation(format!("writing the outputs: {e}")))?;
    let s = &result.summary;
    eprintln!(
        "exoloop: {} in {:.3} s: tracking RMS {:.3} mrad, {} infeasible steps, {} saturated excitations; outputs in {}",
        scenario.name,
        s.wall_s,
        s.tracking_rms_rad() * 1e3,
        s.infeasible_steps,
        s.saturated_excitations,
        cmd.out.display()
    );
    Ok(())
}
