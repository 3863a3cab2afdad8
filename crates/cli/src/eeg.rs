//! `exoloop eeg info` and `exoloop eeg export`: what an EEG file (GDF 1.x/2.x, EDF/EDF+, BDF)
//! holds, and its samples and events as CSV (spec bci.md §11).

use crate::common::{CliError, CliResult, check_out, write_text};
use exo_bci::Recording;
use exo_osim::format_number;
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Arguments of `exoloop eeg`.
#[derive(clap::Args, Debug)]
pub struct EegCmd {
    #[command(subcommand)]
    command: EegSub,
}

#[derive(clap::Subcommand, Debug)]
enum EegSub {
    /// Header, channels and events of an EEG file.
    Info(InfoCmd),
    /// Samples (physical values) and events of an EEG file as CSV.
    Export(ExportCmd),
}

/// Arguments of `exoloop eeg info`.
#[derive(clap::Args, Debug)]
struct InfoCmd {
    /// The EEG file (GDF, EDF, EDF+ or BDF).
    file: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

/// Arguments of `exoloop eeg export`.
#[derive(clap::Args, Debug)]
struct ExportCmd {
    /// The EEG file (GDF, EDF, EDF+ or BDF).
    file: PathBuf,
    /// Samples: `time` and one column per channel (physical values, file order).
    #[arg(long)]
    out: PathBuf,
    /// Events: onset_s, duration_s, code (table order).
    #[arg(long)]
    events: Option<PathBuf>,
}

/// A `BciError` as a command error (its text names the file, field or flag).
pub(crate) fn bci_err(e: exo_bci::BciError) -> CliError {
    CliError::Input(e.to_string())
}

/// Reads an EEG file.
pub(crate) fn read(path: &Path) -> CliResult<Recording> {
    exo_bci::read_recording(path).map_err(bci_err)
}

/// Runs `exoloop eeg ...`.
pub fn run(cmd: EegCmd) -> CliResult<()> {
    match cmd.command {
        EegSub::Info(c) => info(c),
        EegSub::Export(c) => export(c),
    }
}

/// The `info` JSON object of a recording.
pub fn info_json(r: &Recording) -> serde_json::Value {
    let channels: Vec<_> = r
        .channels
        .iter()
        .map(|c| {
            json!({"label": c.label, "unit": c.unit, "rate_hz": c.rate_hz, "physical_min": c.physical_min,
                   "physical_max": c.physical_max, "digital_min": c.digital_min, "digital_max": c.digital_max})
        })
        .collect();
    let events: Vec<_> = r
        .events
        .iter()
        .map(|e| {
            let mut v = json!({"onset_s": e.onset_s, "duration_s": e.duration_s, "code": e.code});
            if let Some(t) = &e.text {
                v["text"] = json!(t);
            }
            v
        })
        .collect();
    json!({"format": r.format, "duration_s": r.duration_s, "channels": channels, "events": events})
}

fn info(c: InfoCmd) -> CliResult<()> {
    let r = read(&c.file)?;
    if c.json {
        print_out(&(serde_json::to_string_pretty(&info_json(&r)).unwrap_or_default() + "\n"));
        return Ok(());
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: {}, {} s, {} channels, {} events",
        c.file.display(),
        r.format,
        r.duration_s,
        r.channels.len(),
        r.events.len()
    );
    let _ = writeln!(s, "channels:");
    for (i, ch) in r.channels.iter().enumerate() {
        let _ = writeln!(
            s,
            "  {:>2} {:<16} {:>8} Hz  unit `{}`  physical [{}, {}]  digital [{}, {}]  {} samples",
            i + 1,
            ch.label,
            ch.rate_hz,
            ch.unit,
            ch.physical_min,
            ch.physical_max,
            ch.digital_min,
            ch.digital_max,
            r.data[i].len()
        );
    }
    let mut counts: Vec<(Option<u16>, usize, f64)> = Vec::new();
    for e in &r.events {
        match counts.iter_mut().find(|(c, _, _)| *c == e.code) {
            Some(x) => x.1 += 1,
            None => counts.push((e.code, 1, e.duration_s)),
        }
    }
    let _ = writeln!(s, "event codes (count, first duration):");
    for (code, n, d) in counts {
        let name = code.map_or("(text)".to_string(), exo_bci::epochs::code_name);
        let _ = writeln!(s, "  {name} {:>6}: {n:>4} x, {d} s", code.map_or(String::new(), |c| c.to_string()));
    }
    print_out(&s);
    Ok(())
}

/// Prints to stdout; a closed pipe (`| head`) is not an error.
fn print_out(s: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(s.as_bytes());
}

fn export(c: ExportCmd) -> CliResult<()> {
    let out = check_out(&c.out)?;
    let events_out = c.events.as_deref().map(check_out).transpose()?;
    let r = read(&c.file)?;
    let all: Vec<usize> = (0..r.channels.len()).collect();
    let fs = r.common_rate_hz(&all).map_err(bci_err)?;
    let n = r.data.iter().map(Vec::len).min().unwrap_or(0);
    let mut labels = vec!["time".to_string()];
    labels.extend(r.channels.iter().map(|c| c.label.clone()));
    let mut w = exo_osim::TableWriter::create(&out, exo_osim::TableFormat::Csv, &labels)?;
    let mut row = vec![0.0; labels.len()];
    for i in 0..n {
        row[0] = i as f64 / fs;
        for (k, d) in r.data.iter().enumerate() {
            row[k + 1] = d[i];
        }
        w.push_row(&row)?;
    }
    w.finish()?;
    if let Some(ep) = events_out {
        let texts = r.events.iter().any(|e| e.text.is_some());
        let mut s = String::from(if texts { "onset_s,duration_s,code,text\n" } else { "onset_s,duration_s,code\n" });
        for e in &r.events {
            let _ = write!(
                s,
                "{},{},{}",
                format_number(e.onset_s),
                format_number(e.duration_s),
                e.code.map_or(String::new(), |c| c.to_string())
            );
            if texts {
                let t = e.text.as_deref().unwrap_or("");
                let _ = write!(s, ",\"{}\"", t.replace('"', "\"\""));
            }
            s.push('\n');
        }
        if let Err(e) = write_text(&ep, &s) {
            let _ = std::fs::remove_file(&out);
            return Err(e);
        }
    }
    Ok(())
}
