//! What every command shares: loading and adjusting the model, reading tables, writing outputs.

use exo_msk::ids::{BodyId, CoordinateId};
use exo_msk::model::Model;
use exo_osim::{Diagnostic, ReadOptions, Severity, Table};
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

/// Errors of the command-line tool; each names the file, element or argument at fault.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// An OpenSim or table file could not be read or written.
    #[error(transparent)]
    Osim(#[from] exo_osim::OsimError),
    /// The model could not be compiled.
    #[error(transparent)]
    Model(#[from] exo_msk::model::ModelError),
    /// A bad argument or input value.
    #[error("{0}")]
    Input(String),
    /// A simulation failed.
    #[error("{0}")]
    Simulation(String),
}

/// Result of a command.
pub type CliResult<T> = Result<T, CliError>;

/// Model selection and adjustments shared by the simulation commands.
#[derive(clap::Args, Debug, Clone)]
pub struct ModelArgs {
    /// An .osim file (OpenSim 2.x-4.x) or `builtin:arm26`.
    #[arg(long, default_value = "builtin:arm26")]
    pub model: String,
    /// Treat unsupported model components as errors instead of warnings.
    #[arg(long)]
    pub strict: bool,
}

/// Locks and loads (for commands that simulate).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct AdjustArgs {
    /// Lock a coordinate, optionally at a value (rad or m): `--lock r_shoulder_elev[=0]`.
    #[arg(long = "lock", value_name = "COORD[=VALUE]")]
    pub lock: Vec<String>,
    /// Fix a point mass to a body: `--point-mass BODY:KG:X,Y,Z` (location in the body frame, m).
    #[arg(long = "point-mass", value_name = "BODY:KG:X,Y,Z")]
    pub point_mass: Vec<String>,
}

/// Loads the model named by `args` and reports unsupported components on stderr.
pub fn load_model(args: &ModelArgs) -> CliResult<Model> {
    let doc = if args.model == "builtin:arm26" {
        exo_msk::model::builtin::arm26_document()
    } else if let Some(rest) = args.model.strip_prefix("builtin:") {
        return Err(CliError::Input(format!("unknown built-in model `{rest}` (available: builtin:arm26)")));
    } else {
        exo_osim::read_model(Path::new(&args.model), &ReadOptions { strict: args.strict })?
    };
    report_diagnostics(&doc.diagnostics);
    Ok(Model::from_document(&doc)?)
}

/// Prints the reader's warnings (unsupported components it skipped) on stderr.
pub fn report_diagnostics(diags: &[Diagnostic]) {
    let warnings: Vec<&Diagnostic> = diags.iter().filter(|d| d.severity == Severity::Warning).collect();
    if !warnings.is_empty() {
        eprintln!("exoloop: warning: {} model component(s) not supported and ignored:", warnings.len());
        for d in warnings {
            eprintln!("  {d}");
        }
    }
}

/// The coordinate called `name`, or an error listing the model's coordinates.
pub fn coordinate(model: &Model, name: &str, what: &str) -> CliResult<CoordinateId> {
    model.names.coordinate(name).ok_or_else(|| {
        CliError::Input(format!(
            "{what}: the model has no coordinate `{name}` (it has: {})",
            model.names.coordinates.join(", ")
        ))
    })
}

fn number(s: &str, what: &str) -> CliResult<f64> {
    let v: f64 = s.trim().parse().map_err(|_| CliError::Input(format!("{what}: expected a number, found `{s}`")))?;
    if !v.is_finite() {
        return Err(CliError::Input(format!("{what}: expected a finite number, found `{s}`")));
    }
    Ok(v)
}

/// Parses `COORD=VALUE` (the value required if `need_value`).
pub fn coord_value(model: &Model, spec: &str, flag: &str, need_value: bool) -> CliResult<(CoordinateId, Option<f64>)> {
    let (name, value) = match spec.split_once('=') {
        Some((n, v)) => (n, Some(number(v, &format!("{flag} {spec}"))?)),
        None if need_value => {
            return Err(CliError::Input(format!("{flag} {spec}: expected COORD=VALUE")));
        }
        None => (spec, None),
    };
    Ok((coordinate(model, name, &format!("{flag} {spec}"))?, value))
}

/// Applies `--lock` and `--point-mass` to the model.
pub fn adjust_model(model: &mut Model, adj: &AdjustArgs) -> CliResult<()> {
    for spec in &adj.lock {
        let (c, v) = coord_value(model, spec, "--lock", false)?;
        model.lock_coordinate(c, v);
    }
    for spec in &adj.point_mass {
        let (body, mass, p) = parse_point_mass(model, spec)?;
        model.add_point_mass(body, mass, p);
    }
    Ok(())
}

fn parse_point_mass(model: &Model, spec: &str) -> CliResult<(BodyId, f64, Vector3<f64>)> {
    let what = format!("--point-mass {spec}");
    let parts: Vec<&str> = spec.split(':').collect();
    if parts.len() != 3 {
        return Err(CliError::Input(format!("{what}: expected BODY:KG:X,Y,Z")));
    }
    let body = model.names.body(parts[0]).ok_or_else(|| {
        CliError::Input(format!(
            "{what}: the model has no body `{}` (it has: {})",
            parts[0],
            model.names.bodies.join(", ")
        ))
    })?;
    if body == BodyId::GROUND {
        return Err(CliError::Input(format!("{what}: a point mass on ground has no effect; name a moving body")));
    }
    let mass = number(parts[1], &what)?;
    if mass < 0.0 {
        return Err(CliError::Input(format!("{what}: the mass must be >= 0 kg, found {mass}")));
    }
    let xyz: Vec<&str> = parts[2].split(',').collect();
    if xyz.len() != 3 {
        return Err(CliError::Input(format!("{what}: expected the location as X,Y,Z, found `{}`", parts[2])));
    }
    let p = Vector3::new(number(xyz[0], &what)?, number(xyz[1], &what)?, number(xyz[2], &what)?);
    Ok((body, mass, p))
}

/// Reads a CSV/.sto/.mot table.
pub fn read_table(path: &Path) -> CliResult<Table> {
    Ok(exo_osim::read_table(path)?)
}

/// Output format by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutFormat {
    /// Comma-separated values.
    Csv,
    /// OpenSim Storage.
    Sto,
}

/// The output format of `path` (`.sto` or `.mot` -> Storage, else CSV).
pub fn out_format(path: &Path) -> OutFormat {
    match path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()) {
        Some(e) if e == "sto" || e == "mot" => OutFormat::Sto,
        _ => OutFormat::Csv,
    }
}

/// Writes a table atomically, CSV or .sto by extension.
pub fn write_table(path: &Path, title: &str, labels: &[String], rows: &[Vec<f64>]) -> CliResult<()> {
    match out_format(path) {
        OutFormat::Csv => exo_osim::write_csv(path, labels, rows)?,
        OutFormat::Sto => exo_osim::write_sto(path, title, labels, rows, false)?,
    }
    Ok(())
}

/// Writes text atomically.
pub fn write_text(path: &Path, text: &str) -> CliResult<()> {
    exo_osim::write_text_atomic(path, text)?;
    Ok(())
}

/// An output path must name a file in an existing folder.
pub fn check_out(path: &Path) -> CliResult<PathBuf> {
    if path.as_os_str().is_empty() || path.is_dir() {
        return Err(CliError::Input(format!("--out {}: expected a file name", path.display())));
    }
    Ok(path.to_path_buf())
}
