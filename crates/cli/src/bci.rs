//! `exoloop bci erd`, `exoloop bci evaluate` and `exoloop bci online` (spec bci.md §6.2, §9,
//! §10, §11): ERD/ERS time courses, the cross-validated CSP + LDA decoder, and the causal online
//! intention detector.

use crate::common::{CliError, CliResult, check_out, write_text};
use crate::eeg::{bci_err, read};
use exo_bci::epochs::parse_code;
use exo_bci::erd::{ErdSettings, erd_time_course};
use exo_bci::evaluate::{DecoderSettings, evaluate};
use exo_bci::lda::Shrinkage;
use exo_bci::online::{DecoderModel, DetectorSettings, detect};
use exo_osim::format_number;
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Arguments of `exoloop bci`.
#[derive(clap::Args, Debug)]
pub struct BciCmd {
    #[command(subcommand)]
    command: BciSub,
}

#[derive(clap::Subcommand, Debug)]
enum BciSub {
    /// ERD/ERS time courses per class and channel (band power relative to a baseline, %).
    Erd(ErdCmd),
    /// Cross-validated CSP + LDA decoding of cued trials.
    Evaluate(EvaluateCmd),
    /// The causal online intention detector, sample by sample.
    Online(OnlineCmd),
    /// The BCI report of a `kind = "bci"` scenario: ERD maps, the decoder's cross-validated
    /// accuracy, detection latencies, and the loop run with the suit on and off.
    Report(ReportCmd),
}

/// Arguments of `exoloop bci report`.
#[derive(clap::Args, Debug)]
struct ReportCmd {
    /// A scenario whose `[reference]` has `kind = "bci"` (e.g. examples/bci_mi128.toml).
    #[arg(long)]
    scenario: PathBuf,
    /// Output folder: the two runs, figures, bci_summary.json and .md.
    #[arg(long, default_value = "results/bci")]
    out: PathBuf,
    /// Folds of the cross-validated evaluation.
    #[arg(long, default_value_t = 5)]
    folds: usize,
    /// Run the loop for this long only, s (default: the whole recording).
    #[arg(long)]
    duration: Option<f64>,
}

/// `A,B`: two numbers.
fn pair(s: &str) -> Result<(f64, f64), String> {
    let v: Vec<&str> = s.split(',').collect();
    let num = |t: &str| t.trim().parse::<f64>().map_err(|_| format!("expected two numbers A,B, found `{s}`"));
    match v.as_slice() {
        [a, b] => Ok((num(a)?, num(b)?)),
        _ => Err(format!("expected two numbers A,B, found `{s}`")),
    }
}

/// `C1,C2[,…]`: event codes (`0x0306` or `774`).
fn codes(s: &str) -> Result<Vec<u16>, String> {
    s.split(',')
        .map(|t| parse_code(t).ok_or_else(|| format!("expected event codes like 0x0306 or 774, found `{}`", t.trim())))
        .collect()
}

/// `L1,L2,…`: channel labels.
fn labels(s: &str) -> Result<Vec<String>, String> {
    Ok(s.split(',').map(|t| t.to_string()).collect())
}

/// The flags every decoder command shares.
#[derive(clap::Args, Debug, Clone)]
struct DecoderArgs {
    /// Class event codes, e.g. `0x0306,0x030C` or `774,780`.
    #[arg(long, value_parser = codes, value_name = "A,B")]
    classes: ::std::vec::Vec<u16>,
    /// Band-pass edges, Hz.
    #[arg(long, value_parser = pair, value_name = "LO,HI")]
    band: (f64, f64),
    /// Butterworth order N (the filter has order 2N).
    #[arg(long, default_value_t = 4)]
    order: usize,
    /// Epoch window after the cue, s (half-open).
    #[arg(long, value_parser = pair, allow_hyphen_values = true, value_name = "W0,W1")]
    window: (f64, f64),
    /// CSP components K.
    #[arg(long)]
    csp: usize,
    /// LDA covariance shrinkage.
    #[arg(long, default_value = "none", value_name = "auto|none")]
    shrinkage: Shrinkage,
    /// Channel labels (default: those starting with `eeg`, else all).
    #[arg(long, value_parser = labels, value_name = "L1,L2,...")]
    channels: Option<::std::vec::Vec<String>>,
}

impl DecoderArgs {
    fn settings(&self) -> DecoderSettings {
        DecoderSettings {
            classes: self.classes.clone(),
            band_hz: self.band,
            order: self.order,
            window_s: self.window,
            csp_components: self.csp,
            shrinkage: self.shrinkage,
            channels: self.channels.clone(),
        }
    }
}

/// Arguments of `exoloop bci erd`.
#[derive(clap::Args, Debug)]
struct ErdCmd {
    /// The EEG file.
    #[arg(long)]
    eeg: PathBuf,
    /// Class event codes, in output order.
    #[arg(long, value_parser = codes, value_name = "A,B,...")]
    classes: ::std::vec::Vec<u16>,
    /// Band-pass edges, Hz.
    #[arg(long, value_parser = pair, value_name = "LO,HI")]
    band: (f64, f64),
    /// Baseline window relative to the cue, s.
    #[arg(long, value_parser = pair, allow_hyphen_values = true, value_name = "B0,B1")]
    baseline: (f64, f64),
    /// Butterworth order N.
    #[arg(long, default_value_t = 4)]
    order: usize,
    /// Output span relative to the cue, s (default: B0 to the shortest cue duration).
    #[arg(long, value_parser = pair, allow_hyphen_values = true, value_name = "T0,T1")]
    span: Option<(f64, f64)>,
    /// Channel labels (default: those starting with `eeg`, else all).
    #[arg(long, value_parser = labels, value_name = "L1,L2,...")]
    channels: Option<::std::vec::Vec<String>>,
    /// Output CSV: time_s and one column per class and channel.
    #[arg(long)]
    out: PathBuf,
}

/// Arguments of `exoloop bci evaluate`.
#[derive(clap::Args, Debug)]
struct EvaluateCmd {
    /// The EEG file.
    #[arg(long)]
    eeg: PathBuf,
    #[command(flatten)]
    decoder: DecoderArgs,
    /// Folds F (trial i in fold i mod F).
    #[arg(long)]
    folds: usize,
    /// Output folder: trials.csv, features.csv, summary.json.
    #[arg(long)]
    out: PathBuf,
}

/// Arguments of `exoloop bci online`.
#[derive(clap::Args, Debug)]
struct OnlineCmd {
    /// The EEG streamed to the detector.
    #[arg(long)]
    eeg: PathBuf,
    /// The recording the decoder is fitted on (default: --eeg).
    #[arg(long)]
    train: Option<PathBuf>,
    /// Fit on the training file's samples before this time, s (default: all).
    #[arg(long = "train-until", value_name = "T_TR")]
    train_until: Option<f64>,
    #[command(flatten)]
    decoder: DecoderArgs,
    /// Update interval, s.
    #[arg(long, default_value_t = 0.125)]
    hop: f64,
    /// Baseline length, s.
    #[arg(long = "baseline-len", default_value_t = 3.0)]
    baseline_len: f64,
    /// ERD threshold, % (negative = a power drop).
    #[arg(long, default_value_t = -30.0, allow_hyphen_values = true)]
    threshold: f64,
    /// Minimum time between detections, s.
    #[arg(long, default_value_t = 6.0)]
    refractory: f64,
    /// Stop streaming at this time, s (default: the end).
    #[arg(long = "stop-s", value_name = "T")]
    stop_s: Option<f64>,
    /// Output CSV: detected_s, class, decision, erd_pct.
    #[arg(long)]
    out: PathBuf,
}

/// Runs `exoloop bci ...`.
pub fn run(cmd: BciCmd) -> CliResult<()> {
    match cmd.command {
        BciSub::Erd(c) => erd(c),
        BciSub::Evaluate(c) => evaluate_cmd(c),
        BciSub::Online(c) => online(c),
        BciSub::Report(c) => report(c),
    }
}

fn erd(c: ErdCmd) -> CliResult<()> {
    let out = check_out(&c.out)?;
    let r = read(&c.eeg)?;
    let s = ErdSettings {
        classes: c.classes,
        band_hz: c.band,
        order: c.order,
        baseline_s: c.baseline,
        span_s: c.span,
        channels: c.channels,
    };
    let e = erd_time_course(&r, &s).map_err(bci_err)?;
    let mut labels = vec!["time_s".to_string()];
    labels.extend(e.columns.iter().map(|c| c.name()));
    let rows: Vec<Vec<f64>> = (0..e.time_s.len())
        .map(|i| std::iter::once(e.time_s[i]).chain(e.columns.iter().map(|c| c.erd_pct[i])).collect())
        .collect();
    exo_osim::write_csv(&out, &labels, &rows)?;
    Ok(())
}

fn evaluate_cmd(c: EvaluateCmd) -> CliResult<()> {
    if c.out.is_file() {
        return Err(CliError::Input(format!("--out {}: expected a folder, found a file", c.out.display())));
    }
    let r = read(&c.eeg)?;
    let ev = evaluate(&r, &c.decoder.settings(), c.folds).map_err(bci_err)?;
    let mut trials = String::from("trial,cue_s,code,fold,predicted,decision\n");
    let k = c.decoder.csp;
    let mut features = String::from("trial");
    for j in 1..=k {
        let _ = write!(features, ",csp{j}");
    }
    features.push('\n');
    for t in &ev.trials {
        let _ = writeln!(
            trials,
            "{},{},{},{},{},{}",
            t.trial,
            format_number(t.cue_s),
            t.code,
            t.fold,
            t.predicted,
            format_number(t.decision)
        );
        let _ = write!(features, "{}", t.trial);
        for f in &t.features {
            let _ = write!(features, ",{}", format_number(*f));
        }
        features.push('\n');
    }
    let summary = json!({
        "accuracy": ev.accuracy,
        "kappa": ev.kappa,
        "folds": ev.folds,
        "chance_upper_95": ev.chance_upper_95,
        "n_trials": ev.trials.len(),
        "classes": ev.classes,
        "confusion": ev.confusion,
    });
    let summary = serde_json::to_string_pretty(&summary).unwrap_or_default() + "\n";
    std::fs::create_dir_all(&c.out)
        .map_err(|e| CliError::Input(format!("--out {}: cannot create the folder: {e}", c.out.display())))?;
    write_all(&[
        (c.out.join("trials.csv"), trials),
        (c.out.join("features.csv"), features),
        (c.out.join("summary.json"), summary),
    ])?;
    eprintln!(
        "accuracy {} ({} of {}), kappa {}, chance bound {}",
        ev.accuracy,
        ev.trials.iter().filter(|t| t.predicted == t.code).count(),
        ev.trials.len(),
        ev.kappa.map_or("null".to_string(), |k| format!("{k:.3}")),
        ev.chance_upper_95
    );
    Ok(())
}

/// Writes every file or none: on a failure the files already written are removed.
fn write_all(files: &[(PathBuf, String)]) -> CliResult<()> {
    for (i, (p, s)) in files.iter().enumerate() {
        if let Err(e) = write_text(p, s) {
            for (q, _) in &files[..i] {
                let _ = std::fs::remove_file(q);
            }
            return Err(e);
        }
    }
    Ok(())
}

fn online(c: OnlineCmd) -> CliResult<()> {
    let out = check_out(&c.out)?;
    let eeg = read(&c.eeg)?;
    let train = match &c.train {
        Some(p) if p.as_path() != Path::new(&c.eeg) => Some(read(p)?),
        _ => None,
    };
    let model =
        DecoderModel::fit(train.as_ref().unwrap_or(&eeg), &c.decoder.settings(), c.train_until).map_err(bci_err)?;
    let settings = DetectorSettings {
        hop_s: c.hop,
        baseline_len_s: c.baseline_len,
        threshold_pct: c.threshold,
        refractory_s: c.refractory,
    };
    let det = detect(&model, settings, &eeg, c.stop_s).map_err(bci_err)?;
    let mut s = String::from("detected_s,class,decision,erd_pct\n");
    for d in &det {
        let _ = writeln!(
            s,
            "{},{},{},{}",
            format_number(d.detected_s),
            d.class,
            format_number(d.decision),
            format_number(d.erd_pct)
        );
    }
    write_text(&out, &s)?;
    eprintln!("{} detections (decoder fitted on {} trials)", det.len(), model.n_train_trials);
    Ok(())
}

fn report(c: ReportCmd) -> CliResult<()> {
    use exo_sim::scenario::{Motion, Scenario};
    let file = c.scenario.display().to_string();
    let scenario = Scenario::read(&c.scenario).map_err(|e| CliError::Input(e.to_string()))?;
    let base = c.scenario.parent().map(Path::to_path_buf).unwrap_or_default();
    let (coordinate, spec) = scenario
        .reference
        .iter()
        .find_map(|t| match &t.motion {
            Motion::Bci(b) => Some((t.coordinate.clone(), b.clone())),
            _ => None,
        })
        .ok_or_else(|| CliError::Input(format!("{file}: no [reference] with kind = \"bci\"")))?;
    if let Some(d) = c.duration {
        if !(d > 0.0 && d.is_finite()) {
            return Err(CliError::Input(format!("--duration: expected a time > 0 s, found {d}")));
        }
    }
    let key = |e: exo_bci::BciError| CliError::Input(format!("{file}: reference: {e}"));
    let eeg_path = if spec.file.is_absolute() { spec.file.clone() } else { base.join(&spec.file) };
    let rec = read(&eeg_path)?;
    let settings = spec.decoder_settings().map_err(key)?;
    eprintln!("exoloop: cross-validating the decoder ({} folds) ...", c.folds);
    let evaluation = evaluate(&rec, &settings, c.folds).map_err(bci_err)?;
    let bands: Vec<(f64, f64)> = (0..12).map(|i| (6.0 + 2.0 * i as f64, 8.0 + 2.0 * i as f64)).collect();
    let erd = exo_bci::erd::erd_map(
        &rec,
        &ErdSettings {
            classes: evaluation.classes.to_vec(),
            band_hz: bands[0],
            order: spec.order,
            baseline_s: (-1.5, -0.5),
            span_s: None,
            channels: spec.channels.clone(),
        },
        &bands,
    )
    .map_err(bci_err)?;
    let mut generator = spec.build(&base).map_err(key)?;
    let end = c.duration.unwrap_or(generator.duration_s()).min(generator.duration_s());
    generator.sample(end);
    let cues: Vec<exo_bci::intention::Cue> = generator.cues().to_vec();
    let cue_pairs: Vec<(f64, u16)> = cues.iter().map(|q| (q.onset_s, q.code)).collect();
    let detections = exo_bci::online::match_cues(generator.detections(), &cue_pairs, 6.5);
    let doc = exo_sim::scenario::load_document(&scenario.model.source, &base)
        .map_err(|message| CliError::Input(format!("{file}: key `model.source`: {message}")))?;
    let model = exo_msk::Model::from_document(&doc)?;
    let mut runs = Vec::new();
    for (label, enabled) in [("assisted", true), ("unassisted", false)] {
        let mut s = scenario.clone();
        s.suit.enabled = enabled;
        s.name = format!("{}_{label}", scenario.name.trim_end_matches("_assisted"));
        if c.duration.is_some() {
            s.loop_.duration_s = Some(end);
        }
        eprintln!("exoloop: running the loop, suit {} ({end} s of EEG) ...", if enabled { "on" } else { "off" });
        let mut lp = s.build(&base, Some(model.clone()), &file).map_err(|e| CliError::Input(e.to_string()))?;
        let r = lp.run().map_err(|e| CliError::Simulation(format!("{file}: {e}")))?;
        runs.push((label.to_string(), r));
    }
    std::fs::create_dir_all(&c.out)
        .map_err(|e| CliError::Input(format!("--out {}: cannot create the folder: {e}", c.out.display())))?;
    for (_, r) in &runs {
        exo_report::write_run(
            r,
            &c.out,
            &[exo_sim::scenario::OutputFormat::Csv, exo_sim::scenario::OutputFormat::Json],
        )
        .map_err(|e| CliError::Simulation(format!("writing the outputs: {e}")))?;
    }
    let description = format!(
        "EEG {} ({} channels at {} Hz, {} cues); decoder {}-{} Hz Butterworth order {}, window [{}, {}) s, CSP {} + LDA (shrinkage {:?}); online detector hop {} s, baseline {} s, threshold {} %, refractory {} s; targets {}; scenario {}.",
        eeg_path.display(),
        rec.channels.len(),
        rec.channels.first().map_or(0.0, |c| c.rate_hz),
        cues.len(),
        spec.band_hz[0],
        spec.band_hz[1],
        spec.order,
        spec.window_s[0],
        spec.window_s[1],
        spec.csp_components,
        spec.shrinkage,
        spec.hop_s,
        spec.baseline_len_s,
        spec.threshold_pct,
        spec.refractory_s,
        spec.targets.iter().map(|(k, v)| format!("{k} → {v} rad")).collect::<Vec<_>>().join(", "),
        file
    );
    let report = exo_report::bci::BciReport { description, erd, evaluation, detections, cues, runs, coordinate };
    exo_report::bci::write_bci_report(&report, &c.out).map_err(|e| CliError::Simulation(format!("report: {e}")))?;
    print!("{}", exo_report::bci::bci_summary_markdown(&report));
    eprintln!("exoloop: BCI report in {}", c.out.display());
    Ok(())
}
