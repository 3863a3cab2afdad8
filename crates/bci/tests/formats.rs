//! The other file layouts the readers accept, built byte by byte from the spec (bci.md §1.6, §2)
//! out of MI128's samples and events: GDF 1.x, a GDF 2.x event table in mode 3, EDF+ with
//! annotations (also read by MNE-Python when its venv is present), BDF; and malformed files.

use exo_bci::{Recording, parse_recording, read_recording};
use std::path::{Path, PathBuf};
use std::process::Command;

fn mi128_path() -> Option<PathBuf> {
    Some(exo_osim::shared_or_skip(module_path!())?.join("data/eeg/MI128.gdf"))
}

fn pad(s: &str, n: usize) -> Vec<u8> {
    let mut b = s.as_bytes().to_vec();
    b.resize(n, b' ');
    b
}

/// MI128 rewritten as GDF 1.25: the same int8 records; the 1.x headers and event table.
fn as_gdf1(bytes: &[u8], rec: &Recording) -> Vec<u8> {
    let ns = 6usize;
    let mut h = vec![0u8; 256 * (ns + 1)];
    h[..8].copy_from_slice(b"GDF 1.25");
    h[8..88].copy_from_slice(&pad("X X X", 80));
    h[168..184].copy_from_slice(b"2000010112000000");
    h[184..192].copy_from_slice(&((256 * (ns + 1)) as i64).to_le_bytes());
    h[236..244].copy_from_slice(&49673i64.to_le_bytes());
    h[244..248].copy_from_slice(&1u32.to_le_bytes());
    h[248..252].copy_from_slice(&128u32.to_le_bytes());
    h[252..256].copy_from_slice(&(ns as u32).to_le_bytes());
    let sizes = [16usize, 80, 8, 8, 8, 8, 8, 80, 4, 4, 32];
    let at = |f: usize, c: usize| 256 + ns * sizes[..f].iter().sum::<usize>() + c * sizes[f];
    for (c, ch) in rec.channels.iter().enumerate() {
        h[at(0, c)..at(0, c) + 16].copy_from_slice(&pad(&ch.label, 16));
        h[at(2, c)..at(2, c) + 8].copy_from_slice(&pad("uV", 8));
        h[at(3, c)..at(3, c) + 8].copy_from_slice(&ch.physical_min.to_le_bytes());
        h[at(4, c)..at(4, c) + 8].copy_from_slice(&ch.physical_max.to_le_bytes());
        h[at(5, c)..at(5, c) + 8].copy_from_slice(&(ch.digital_min as i64).to_le_bytes());
        h[at(6, c)..at(6, c) + 8].copy_from_slice(&(ch.digital_max as i64).to_le_bytes());
        h[at(8, c)..at(8, c) + 4].copy_from_slice(&1u32.to_le_bytes());
        h[at(9, c)..at(9, c) + 4].copy_from_slice(&1u32.to_le_bytes());
    }
    let data = &bytes[256 * 7..256 * 7 + 49673 * 6];
    let ev = &bytes[256 * 7 + 49673 * 6..];
    let n = u32::from_le_bytes([ev[1], ev[2], ev[3], 0]);
    let mut out = h;
    out.extend_from_slice(data);
    // 1.x event header: mode u8, rate u24, count u32
    out.push(1);
    out.extend_from_slice(&128u32.to_le_bytes()[..3]);
    out.extend_from_slice(&n.to_le_bytes());
    out.extend_from_slice(&ev[8..]);
    out
}

#[test]
fn gdf1_layout_reads_as_the_gdf2_original() {
    let Some(p) = mi128_path() else { return };
    let bytes = std::fs::read(&p).unwrap();
    let rec = read_recording(&p).unwrap();
    let g1 = parse_recording(&as_gdf1(&bytes, &rec), Path::new("mi128-gdf1.gdf")).unwrap();
    assert_eq!(g1.format, "GDF 1.25");
    assert_eq!(g1.duration_s, rec.duration_s);
    assert_eq!(g1.data, rec.data);
    assert_eq!(g1.events, rec.events);
    assert_eq!(g1.channels[0].unit, "uV");
    assert_eq!(g1.channels[0].label, "eeg:C3");
}

#[test]
fn mode_3_event_table_durations_take_precedence() {
    let Some(p) = mi128_path() else { return };
    let mut bytes = std::fs::read(&p).unwrap();
    let e = 256 * 7 + 49673 * 6;
    let n = 280usize;
    bytes[e] = 3;
    // channels (0) then durations: 64 samples for every entry
    bytes.extend(std::iter::repeat_n(0u8, 2 * n));
    for _ in 0..n {
        bytes.extend_from_slice(&64u32.to_le_bytes());
    }
    let r = parse_recording(&bytes, Path::new("mode3.gdf")).unwrap();
    assert!(r.events.iter().all(|e| e.duration_s == 0.5));
    // a zero table duration falls back to the pairing rule
    let last = bytes.len() - 4 * n;
    bytes[last + 4 * 3..last + 4 * 3 + 4].copy_from_slice(&0u32.to_le_bytes());
    let r = parse_recording(&bytes, Path::new("mode3.gdf")).unwrap();
    assert_eq!(r.events[3].code, Some(774));
    assert_eq!(r.events[3].duration_s, 4.5);
}

#[test]
fn malformed_gdf_is_an_error_naming_the_field() {
    let Some(p) = mi128_path() else { return };
    let bytes = std::fs::read(&p).unwrap();
    let check = |b: &[u8], needle: &str| {
        let e = parse_recording(b, Path::new("bad.gdf")).unwrap_err().to_string();
        assert!(e.starts_with("bad.gdf: ") && e.contains(needle), "{e}");
    };
    // data type 255+n (bit field) on channel 2: field 13 of the 2.x channel header
    let mut b = bytes.clone();
    let type_at = 256 + 6 * (16 + 80 + 6 + 2 + 8 * 4 + 68 + 4 * 4) + 4;
    b[type_at..type_at + 4].copy_from_slice(&260u32.to_le_bytes());
    check(&b, "channel 2 (`eeg:Cz`): data type");
    // digital_max = digital_min on channel 1
    let mut b = bytes.clone();
    let dmax_at = 256 + 6 * (16 + 80 + 6 + 2 + 8 * 3);
    b[dmax_at..dmax_at + 8].copy_from_slice(&(-128.0f64).to_le_bytes());
    check(&b, "channel 1 (`eeg:C3`): scaling");
    // event table mode 2
    let mut b = bytes.clone();
    b[256 * 7 + 49673 * 6] = 2;
    check(&b, "event table mode");
    // event table cut short
    check(&bytes[..bytes.len() - 10], ": code: expected 2 bytes");
    // not an EEG file
    check(b"hello world, this is not a GDF file at all", "version field");
    check(&bytes[..200], "number of channels (byte 252): expected 2 bytes");
}

struct EdfSignal {
    label: String,
    unit: String,
    pmin: f64,
    pmax: f64,
    dmin: i32,
    dmax: i32,
    spr: usize,
}

/// An EDF+ (or BDF when `bdf`) file: `signals` with their per-record samples, plus an
/// `EDF Annotations` signal of `ann_bytes` bytes per record holding `tals[r]`.
fn edf_file(
    bdf: bool,
    record_s: f64,
    signals: &[EdfSignal],
    samples: &[Vec<i32>],
    tals: &[Vec<u8>],
    ann_bytes: usize,
) -> Vec<u8> {
    let ns = signals.len() + 1;
    let n_rec = tals.len();
    let mut h = Vec::new();
    if bdf {
        h.push(0xff);
        h.extend_from_slice(b"BIOSEMI");
    } else {
        h.extend(pad("0", 8));
    }
    h.extend(pad("X X X X", 80));
    h.extend(pad("Startdate X X X X", 80));
    h.extend(pad("01.01.00", 8));
    h.extend(pad("00.00.00", 8));
    h.extend(pad(&(256 * (ns + 1)).to_string(), 8));
    h.extend(pad(if bdf { "BDF+C" } else { "EDF+C" }, 44));
    h.extend(pad(&n_rec.to_string(), 8));
    h.extend(pad(&record_s.to_string(), 8));
    h.extend(pad(&ns.to_string(), 4));
    let sb = if bdf { 3 } else { 2 };
    let ann_spr = ann_bytes / sb;
    let ann_label = if bdf { "BDF Annotations" } else { "EDF Annotations" };
    let field = |f: &dyn Fn(&EdfSignal) -> String, ann: &str, n: usize, h: &mut Vec<u8>| {
        for s in signals {
            h.extend(pad(&f(s), n));
        }
        h.extend(pad(ann, n));
    };
    field(&|s| s.label.clone(), ann_label, 16, &mut h);
    field(&|_| String::new(), "", 80, &mut h);
    field(&|s| s.unit.clone(), "", 8, &mut h);
    field(&|s| s.pmin.to_string(), "-1", 8, &mut h);
    field(&|s| s.pmax.to_string(), "1", 8, &mut h);
    field(&|s| s.dmin.to_string(), if bdf { "-8388608" } else { "-32768" }, 8, &mut h);
    field(&|s| s.dmax.to_string(), if bdf { "8388607" } else { "32767" }, 8, &mut h);
    field(&|_| String::new(), "", 80, &mut h);
    field(&|s| s.spr.to_string(), &ann_spr.to_string(), 8, &mut h);
    field(&|_| String::new(), "", 32, &mut h);
    assert_eq!(h.len(), 256 * (ns + 1));
    for r in 0..n_rec {
        for (s, x) in signals.iter().zip(samples) {
            for v in &x[r * s.spr..(r + 1) * s.spr] {
                if bdf {
                    h.extend_from_slice(&v.to_le_bytes()[..3]);
                } else {
                    h.extend_from_slice(&(*v as i16).to_le_bytes());
                }
            }
        }
        let mut a = tals[r].clone();
        assert!(a.len() <= ann_spr * sb);
        a.resize(ann_spr * sb, 0);
        h.extend(a);
    }
    h
}

/// MI128's EEG channels and cue events as an EDF+ file of 1-s records (128 samples): the int8
/// digital values kept, scaled by each channel's physical range.
fn mi128_as_edf(rec: &Recording, bytes: &[u8], bdf: bool) -> (Vec<u8>, usize) {
    let n_rec = 49673 / 128;
    let n = n_rec * 128;
    let signals: Vec<EdfSignal> = rec.channels[..3]
        .iter()
        .map(|c| EdfSignal {
            label: c.label.clone(),
            unit: "uV".into(),
            pmin: c.physical_min,
            pmax: c.physical_max,
            dmin: c.digital_min as i32,
            dmax: c.digital_max as i32,
            spr: 128,
        })
        .collect();
    let samples: Vec<Vec<i32>> =
        (0..3).map(|c| (0..n).map(|i| bytes[256 * 7 + i * 6 + c] as i8 as i32).collect()).collect();
    let mut tals = Vec::new();
    for r in 0..n_rec {
        let mut t = format!("+{r}\x14\x14\x00").into_bytes();
        for e in rec.events.iter().filter(|e| e.onset_s >= r as f64 && e.onset_s < (r + 1) as f64) {
            let code = e.code.unwrap();
            if code == 774 || code == 780 {
                t.extend(format!("+{}\x15{}\x14{}\x14\x00", e.onset_s, e.duration_s, code).into_bytes());
            } else if code == 0x0311 {
                t.extend(format!("+{}\x14beep\x14\x00", e.onset_s).into_bytes());
            }
        }
        tals.push(t);
    }
    (edf_file(bdf, 1.0, &signals, &samples, &tals, 240), n)
}

#[test]
fn edf_plus_and_bdf_read_samples_scaling_and_annotations() {
    let Some(p) = mi128_path() else { return };
    let bytes = std::fs::read(&p).unwrap();
    let rec = read_recording(&p).unwrap();
    for bdf in [false, true] {
        let (file, n) = mi128_as_edf(&rec, &bytes, bdf);
        let r = parse_recording(&file, Path::new("mi128.edf")).unwrap();
        assert_eq!(r.format, if bdf { "BDF+C" } else { "EDF+C" });
        assert_eq!(r.channels.len(), 3, "the annotation signal is not a channel");
        assert_eq!(r.duration_s, (n / 128) as f64);
        for c in 0..3 {
            let ch = &r.channels[c];
            assert_eq!(ch.rate_hz, 128.0);
            assert_eq!(ch.unit, "uV");
            // the header holds the physical range as 8 characters: the scaling of those numbers
            let text = |v: f64| v.to_string()[..8.min(v.to_string().len())].parse::<f64>().unwrap();
            let (pmin, pmax) = (text(rec.channels[c].physical_min), text(rec.channels[c].physical_max));
            assert_eq!((ch.physical_min, ch.physical_max), (pmin, pmax));
            let cal = (pmax - pmin) / (ch.digital_max - ch.digital_min);
            let off = pmin - ch.digital_min * cal;
            let bad = (0..n).find(|&i| r.data[c][i] != (bytes[256 * 7 + i * 6 + c] as i8 as f64) * cal + off);
            assert_eq!(bad, None, "channel {c}: first differing sample");
        }
        let cues: Vec<_> = r.events.iter().filter(|e| e.code.is_some()).collect();
        let want: Vec<_> =
            rec.events.iter().filter(|e| matches!(e.code, Some(774 | 780)) && e.onset_s < (n / 128) as f64).collect();
        assert_eq!(cues.len(), want.len());
        for (a, b) in cues.iter().zip(&want) {
            assert_eq!((a.onset_s, a.duration_s, a.code), (b.onset_s, b.duration_s, b.code));
        }
        let beeps = r.events.iter().filter(|e| e.text.as_deref() == Some("beep")).count();
        assert_eq!(beeps, 40);
        assert!(
            r.events
                .iter()
                .filter(|e| e.text.as_deref() == Some("beep"))
                .all(|e| e.code.is_none() && e.duration_s == 0.0)
        );
        // the decoder runs on it as on the GDF
        let s = exo_bci::evaluate::DecoderSettings {
            classes: vec![774, 780],
            band_hz: (8.0, 30.0),
            order: 4,
            window_s: (0.5, 2.5),
            csp_components: 3,
            shrinkage: exo_bci::lda::Shrinkage::None,
            channels: None,
        };
        let ev = exo_bci::evaluate::evaluate(&r, &s, 5).unwrap();
        assert_eq!(ev.trials.len(), 40);
    }
}

/// MNE-Python (when its venv is present) reads our EDF+ file as we do: samples to 1e-6 and
/// every annotation's onset, duration and text.
#[test]
fn mne_reads_the_edf_plus_file_as_we_do() {
    let Some(p) = mi128_path() else { return };
    let venv = std::env::var_os("EXOLOOP_BCI_VENV")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache/exoloop-bci-venv")))
        .unwrap_or_default();
    let py = venv.join("bin/python");
    if !Command::new(&py).args(["-c", "import mne"]).output().is_ok_and(|o| o.status.success()) {
        exo_osim::skip_or_fail(module_path!(), "the MNE venv is missing (run .ci/setup.d/bci.sh)");
        return;
    }
    let bytes = std::fs::read(&p).unwrap();
    let rec = read_recording(&p).unwrap();
    let (file, _) = mi128_as_edf(&rec, &bytes, false);
    let d = std::env::temp_dir().join(format!("exo-bci-edf-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let edf = d.join("mi128.edf");
    std::fs::write(&edf, &file).unwrap();
    let script = "import sys, json, mne, numpy as np\n\
        mne.set_log_level('ERROR')\n\
        r = mne.io.read_raw_edf(sys.argv[1], preload=True)\n\
        np.ascontiguousarray(r.get_data(), dtype='<f8').tofile(sys.argv[2] + '/data.f64')\n\
        a = r.annotations\n\
        json.dump({'ch': r.ch_names, 'onset': a.onset.tolist(), 'duration': a.duration.tolist(), 'text': list(a.description)}, open(sys.argv[2] + '/ann.json', 'w'))\n";
    let out = Command::new(&py).args(["-c", script]).arg(&edf).arg(&d).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let ours = read_recording(&edf).unwrap();
    let data: Vec<f64> = std::fs::read(d.join("data.f64"))
        .unwrap()
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
        .collect();
    let n = ours.data[0].len();
    let mut max = 0.0f64;
    for c in 0..3 {
        for i in 0..n {
            // MNE returns volts for a `uV` unit: ×1e-6
            max = max.max((ours.data[c][i] - data[c * n + i] * 1e6).abs());
        }
    }
    eprintln!("EDF+: max |ours - MNE| = {max:e} uV");
    assert!(max <= 1e-6);
    let ann: serde_json::Value = serde_json::from_slice(&std::fs::read(d.join("ann.json")).unwrap()).unwrap();
    let onsets = ann["onset"].as_array().unwrap();
    assert_eq!(onsets.len(), ours.events.len());
    for (i, e) in ours.events.iter().enumerate() {
        assert!((e.onset_s - onsets[i].as_f64().unwrap()).abs() < 1e-6, "annotation {i}");
        assert_eq!(e.duration_s, ann["duration"][i].as_f64().unwrap());
        assert_eq!(e.text.as_deref(), ann["text"][i].as_str());
    }
}
