//! EDF, EDF+ (with annotations) and BDF (24-bit) files (spec §2).
//!
//! References: B. Kemp et al., "A simple format for exchange of digitized polygraphic recordings",
//! Electroencephalogr. Clin. Neurophysiol. 82:391 (1992), doi:10.1016/0013-4694(92)90009-7; B. Kemp &
//! J. Olivan, "European data format 'plus' (EDF+)", Clin. Neurophysiol. 114:1755 (2003),
//! doi:10.1016/S1388-2457(03)00123-8. Annotation signals (`EDF Annotations`, `BDF Annotations`)
//! are not listed as channels: their TALs become [`Event`]s. EDF+D records are concatenated as if
//! contiguous (record onsets are not used to place samples).

use crate::error::{BciError, BciResult};
use crate::recording::{ChannelInfo, Event, Recording, trim_field};
use std::path::Path;

fn ascii<'a>(b: &'a [u8], off: usize, len: usize, field: &str, path: &Path) -> BciResult<&'a [u8]> {
    b.get(off..off + len).ok_or_else(|| BciError::Format {
        path: path.to_path_buf(),
        message: format!("{field}: expected {len} bytes at byte {off}, but the file has only {} bytes", b.len()),
    })
}

fn number(b: &[u8], off: usize, len: usize, field: &str, path: &Path) -> BciResult<f64> {
    let s = trim_field(ascii(b, off, len, field, path)?);
    s.trim().parse::<f64>().map_err(|_| BciError::Format {
        path: path.to_path_buf(),
        message: format!("{field} (bytes {off}-{}): expected a number, found `{}`", off + len - 1, s.trim()),
    })
}

/// The event code of an EDF+ annotation text: `0xHHHH` or a decimal integer in 0..=65535.
pub fn code_of_text(text: &str) -> Option<u16> {
    let t = text.trim();
    if let Some(h) = t.strip_prefix("0x").or_else(|| t.strip_prefix("0X")) {
        if !h.is_empty() && h.len() <= 4 {
            return u16::from_str_radix(h, 16).ok();
        }
        return None;
    }
    if !t.is_empty() && t.bytes().all(|c| c.is_ascii_digit()) { t.parse().ok() } else { None }
}

/// Parses an EDF, EDF+ or BDF file held in `bytes` (`path` names it in messages).
pub fn parse_edf(bytes: &[u8], path: &Path) -> BciResult<Recording> {
    let fmt_err = |message: String| BciError::Format { path: path.to_path_buf(), message };
    let bdf = bytes.starts_with(b"\xffBIOSEMI");
    let reserved = trim_field(ascii(bytes, 192, 44, "reserved (bytes 192-235)", path)?);
    let plus = ["EDF+C", "EDF+D", "BDF+C", "BDF+D"].iter().find(|p| reserved.starts_with(**p));
    let format = match (plus, bdf) {
        (Some(p), _) => (*p).to_string(),
        (None, true) => "BDF".to_string(),
        (None, false) => "EDF".to_string(),
    };
    let header_bytes = number(bytes, 184, 8, "header bytes", path)?;
    let n_records = number(bytes, 236, 8, "number of data records", path)?;
    let record_s = number(bytes, 244, 8, "duration of a data record", path)?;
    let ns = number(bytes, 252, 4, "number of signals", path)?;
    if ns < 1.0 || ns.fract() != 0.0 {
        return Err(fmt_err(format!("number of signals (bytes 252-255): expected a positive integer, found {ns}")));
    }
    let ns = ns as usize;
    if header_bytes != (256 * (ns + 1)) as f64 {
        return Err(fmt_err(format!(
            "header bytes (bytes 184-191): expected 256·(1 + {ns} signals) = {}, found {header_bytes}",
            256 * (ns + 1)
        )));
    }
    let header_bytes = 256 * (ns + 1);
    let sizes = [16usize, 80, 8, 8, 8, 8, 8, 80, 8, 32];
    let field_at = |f: usize, c: usize| 256 + ns * sizes[..f].iter().sum::<usize>() + c * sizes[f];
    let sample_bytes = if bdf { 3 } else { 2 };
    struct Sig {
        info: ChannelInfo,
        spr: usize,
        annotations: bool,
    }
    let mut sigs = Vec::with_capacity(ns);
    for c in 0..ns {
        let label = trim_field(ascii(bytes, field_at(0, c), 16, "signal label", path)?);
        let name = |field: &str| format!("signal {} (`{label}`): {field}", c + 1);
        let unit = trim_field(ascii(bytes, field_at(2, c), 8, &name("physical dimension"), path)?).trim().to_string();
        let physical_min = number(bytes, field_at(3, c), 8, &name("physical minimum"), path)?;
        let physical_max = number(bytes, field_at(4, c), 8, &name("physical maximum"), path)?;
        let digital_min = number(bytes, field_at(5, c), 8, &name("digital minimum"), path)?;
        let digital_max = number(bytes, field_at(6, c), 8, &name("digital maximum"), path)?;
        let spr = number(bytes, field_at(8, c), 8, &name("number of samples in each data record"), path)?;
        if spr < 0.0 || spr.fract() != 0.0 {
            return Err(fmt_err(format!("{}: expected an integer ≥ 0, found {spr}", name("samples per record"))));
        }
        let annotations = label == "EDF Annotations" || label == "BDF Annotations";
        if !annotations {
            if digital_max == digital_min {
                return Err(fmt_err(format!(
                    "{}: expected digital maximum ≠ digital minimum, found both {digital_min}",
                    name("scaling")
                )));
            }
            if physical_max == physical_min {
                return Err(fmt_err(format!(
                    "{}: expected physical maximum ≠ physical minimum, found both {physical_min}",
                    name("scaling")
                )));
            }
        }
        let rate_hz = if record_s > 0.0 { spr / record_s } else { 0.0 };
        sigs.push(Sig {
            info: ChannelInfo { label, unit, rate_hz, physical_min, physical_max, digital_min, digital_max },
            spr: spr as usize,
            annotations,
        });
    }
    let record_bytes: usize = sigs.iter().map(|s| s.spr * sample_bytes).sum();
    if record_bytes == 0 {
        return Err(fmt_err("data records: every signal has 0 samples per record".into()));
    }
    let n_records = if n_records == -1.0 {
        bytes.len().saturating_sub(header_bytes) / record_bytes
    } else if n_records >= 0.0 && n_records.fract() == 0.0 {
        n_records as usize
    } else {
        return Err(fmt_err(format!(
            "number of data records (bytes 236-243): expected an integer ≥ 0 or −1, found {n_records}"
        )));
    };
    if header_bytes + n_records * record_bytes > bytes.len() {
        return Err(fmt_err(format!(
            "data records: the header gives {n_records} records of {record_bytes} bytes from byte {header_bytes}, but the file has only {} bytes",
            bytes.len()
        )));
    }
    if record_s <= 0.0 && sigs.iter().any(|s| !s.annotations) {
        return Err(fmt_err(format!(
            "duration of a data record (bytes 244-251): expected a positive duration, found {record_s}"
        )));
    }
    let mut data: Vec<Vec<f64>> = sigs.iter().map(|s| Vec::with_capacity(s.spr * n_records)).collect();
    let scal: Vec<(f64, f64)> = sigs.iter().map(|s| s.info.scaling()).collect();
    let mut events = Vec::new();
    let mut off = header_bytes;
    for rec in 0..n_records {
        let mut first_tal_of_record = true;
        for (c, s) in sigs.iter().enumerate() {
            let chunk = &bytes[off..off + s.spr * sample_bytes];
            off += s.spr * sample_bytes;
            if s.annotations {
                parse_tals(chunk, &mut first_tal_of_record, &mut events).map_err(|m| {
                    fmt_err(format!("signal {} (`{}`), data record {}: {m}", c + 1, s.info.label, rec + 1))
                })?;
                continue;
            }
            let (cal, o) = scal[c];
            let d = &mut data[c];
            if bdf {
                for b in chunk.chunks_exact(3) {
                    let v = i32::from_le_bytes([0, b[0], b[1], b[2]]) >> 8;
                    d.push(v as f64 * cal + o);
                }
            } else {
                for b in chunk.chunks_exact(2) {
                    d.push(i16::from_le_bytes([b[0], b[1]]) as f64 * cal + o);
                }
            }
        }
    }
    let mut channels = Vec::new();
    let mut signal_data = Vec::new();
    for (s, d) in sigs.into_iter().zip(data) {
        if !s.annotations {
            channels.push(s.info);
            signal_data.push(d);
        }
    }
    Ok(Recording {
        source: path.to_path_buf(),
        format,
        duration_s: n_records as f64 * record_s,
        channels,
        data: signal_data,
        events,
    })
}

/// The TALs `+onset[\x15duration]\x14text\x14…\x00` of one record's annotation bytes. The first
/// TAL of a record is the time-keeping one: its first (empty) text is not an event.
fn parse_tals(chunk: &[u8], first: &mut bool, events: &mut Vec<Event>) -> Result<(), String> {
    for tal in chunk.split(|&b| b == 0).filter(|t| !t.is_empty()) {
        let mut parts = tal.split(|&b| b == 0x14);
        let head = parts.next().unwrap_or(&[]);
        let head = std::str::from_utf8(head).map_err(|_| "a TAL onset is not ASCII".to_string())?;
        let (onset, duration) = match head.split_once('\x15') {
            Some((o, d)) => (o, Some(d)),
            None => (head, None),
        };
        let onset_s: f64 = onset
            .parse()
            .ok()
            .filter(|_| onset.starts_with(['+', '-']))
            .ok_or_else(|| format!("TAL onset: expected `+seconds` or `-seconds`, found `{onset}`"))?;
        let duration_s = match duration {
            Some(d) => d.parse::<f64>().map_err(|_| format!("TAL duration: expected seconds, found `{d}`"))?,
            None => 0.0,
        };
        let mut texts: Vec<&[u8]> = parts.collect();
        if texts.last().is_some_and(|t| t.is_empty()) {
            texts.pop();
        }
        for (k, t) in texts.iter().enumerate() {
            if *first && k == 0 && t.is_empty() {
                continue;
            }
            if t.is_empty() {
                continue;
            }
            let text = String::from_utf8_lossy(t).to_string();
            events.push(Event { onset_s, duration_s, code: code_of_text(&text), text: Some(text) });
        }
        *first = false;
    }
    Ok(())
}
