//! `exoloop`: closed-loop simulation of a human wearing an assistive device, with OpenSim-grade
//! physics. See the README for the commands; every command exits non-zero with a message that
//! names the file, element or column at fault, and leaves no half-written output.

mod analyze;
mod bci;
mod common;
mod eeg;
mod forward;
mod geometry;
mod inverse_dynamics;
mod model_cmd;
mod static_optimization;
mod study;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// exoloop: OpenSim models in, closed-loop human + exosuit simulations out, in milliseconds.
#[derive(Parser, Debug)]
#[command(name = "exoloop", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Describe a model: bodies, joints, coordinates, muscles, wrap objects.
    Model(model_cmd::ModelCmd),
    /// Muscle path lengths and moment arms at given poses.
    Geometry(geometry::GeometryCmd),
    /// Forward dynamics under given excitations.
    Forward(forward::ForwardCmd),
    /// Generalised forces that reproduce a motion (OpenSim's Inverse Dynamics tool).
    InverseDynamics(inverse_dynamics::InverseDynamicsCmd),
    /// Muscle activations that reproduce a motion (OpenSim's Static Optimization).
    StaticOptimization(static_optimization::StaticOptimizationCmd),
    /// Metabolics and joint reactions along a states file (OpenSim's Analyze tool).
    Analyze(analyze::AnalyzeCmd),
    /// The paper's 12 closed-loop simulations (Sambhav et al. 2022), with a report.
    Study(study::StudyCmd),
    /// One closed-loop simulation described by a scenario file.
    Run(study::RunCmd),
    /// EEG files (GDF, EDF/EDF+, BDF): header, channels, events; export to CSV.
    Eeg(eeg::EegCmd),
    /// Brain-computer interface: ERD/ERS, cross-validated CSP + LDA, the online detector.
    Bci(bci::BciCmd),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Model(c) => model_cmd::run(c),
        Command::Geometry(c) => geometry::run(c),
        Command::Forward(c) => forward::run(c),
        Command::InverseDynamics(c) => inverse_dynamics::run(c),
        Command::StaticOptimization(c) => static_optimization::run(c),
        Command::Analyze(c) => analyze::run(c),
        Command::Study(c) => study::run_study_cmd(c),
        Command::Run(c) => study::run_scenario_cmd(c),
        Command::Eeg(c) => eeg::run(c),
        Command::Bci(c) => bci::run(c),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("exoloop: error: {e}");
            ExitCode::FAILURE
        }
    }
}
