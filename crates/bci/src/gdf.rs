//! GDF (Schlögl's General Data Format for biosignals), versions 1.x and 2.x: fixed header,
//! field-major channel header, data records and the event table (spec §1).
//!
//! Reference: A. Schlögl, "GDF - A general dataformat for biosignals", arXiv:cs/0608052 (2006),
//! and the GDF 2.x layout of spec §1.1-§1.5. Header layout: version ≥ 1.90 uses the 2.x fixed and
//! channel headers; the event table uses the 2.x header (count u24, rate f32) from version 1.94 on,
//! the 1.x header (rate u24, count u32) before. Bit-field data types (255+n, 511+n) are rejected.

use crate::error::{BciError, BciResult};
use crate::recording::{ChannelInfo, Event, Recording, trim_field};
use std::path::Path;

/// Little-endian field reader that names the field when the file is too short.
struct Bytes<'a> {
    b: &'a [u8],
    path: &'a Path,
}

impl<'a> Bytes<'a> {
    fn slice(&self, off: usize, len: usize, field: &str) -> BciResult<&'a [u8]> {
        off.checked_add(len).and_then(|end| self.b.get(off..end)).ok_or_else(|| BciError::Format {
            path: self.path.to_path_buf(),
            message: format!(
                "{field}: expected {len} bytes at byte {off}, but the file has only {} bytes",
                self.b.len()
            ),
        })
    }
    fn arr<const N: usize>(&self, off: usize, field: &str) -> BciResult<[u8; N]> {
        let s = self.slice(off, N, field)?;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        Ok(a)
    }
    fn u8(&self, off: usize, field: &str) -> BciResult<u8> {
        Ok(self.arr::<1>(off, field)?[0])
    }
    fn u16(&self, off: usize, field: &str) -> BciResult<u16> {
        Ok(u16::from_le_bytes(self.arr(off, field)?))
    }
    fn u24(&self, off: usize, field: &str) -> BciResult<u32> {
        let a = self.arr::<3>(off, field)?;
        Ok(u32::from_le_bytes([a[0], a[1], a[2], 0]))
    }
    fn u32(&self, off: usize, field: &str) -> BciResult<u32> {
        Ok(u32::from_le_bytes(self.arr(off, field)?))
    }
    fn i64(&self, off: usize, field: &str) -> BciResult<i64> {
        Ok(i64::from_le_bytes(self.arr(off, field)?))
    }
    fn f32(&self, off: usize, field: &str) -> BciResult<f32> {
        Ok(f32::from_le_bytes(self.arr(off, field)?))
    }
    fn f64(&self, off: usize, field: &str) -> BciResult<f64> {
        Ok(f64::from_le_bytes(self.arr(off, field)?))
    }
}

/// Storage types of GDF samples (the data-type codes 1-8, 16, 17).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SampleType {
    /// Code 1.
    I8,
    /// Code 2.
    U8,
    /// Code 3.
    I16,
    /// Code 4.
    U16,
    /// Code 5.
    I32,
    /// Code 6.
    U32,
    /// Code 7.
    I64,
    /// Code 8.
    U64,
    /// Code 16.
    F32,
    /// Code 17.
    F64,
}

impl SampleType {
    /// The type of a GDF data-type code, if supported.
    pub fn from_code(code: u32) -> Option<Self> {
        Some(match code {
            1 => Self::I8,
            2 => Self::U8,
            3 => Self::I16,
            4 => Self::U16,
            5 => Self::I32,
            6 => Self::U32,
            7 => Self::I64,
            8 => Self::U64,
            16 => Self::F32,
            17 => Self::F64,
            _ => return None,
        })
    }
    /// Bytes per sample.
    pub fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::I64 | Self::U64 | Self::F64 => 8,
        }
    }
}

/// Unit text of a GDF 2.x physical-dimension code (base unit `code & 0xFFE0`, decimal prefix
/// `code & 0x1F`), or `None` for 0 (no unit given) and codes this reader does not know.
pub fn unit_of_code(code: u16) -> Option<String> {
    const PREFIX: [(u16, &str); 21] = [
        (0, ""),
        (1, "da"),
        (2, "h"),
        (3, "k"),
        (4, "M"),
        (5, "G"),
        (6, "T"),
        (7, "P"),
        (8, "E"),
        (9, "Z"),
        (10, "Y"),
        (16, "d"),
        (17, "c"),
        (18, "m"),
        (19, "u"),
        (20, "n"),
        (21, "p"),
        (22, "f"),
        (23, "a"),
        (24, "z"),
        (25, "y"),
    ];
    if code == 512 {
        return Some(String::new());
    }
    let prefix = PREFIX.iter().find(|(k, _)| *k == code & 0x1F)?.1;
    match code & 0xFFE0 {
        4256 => Some(format!("{prefix}V")),
        _ => None,
    }
}

/// The physical samples of one channel: `spr` samples of `ty` at byte `ch_off` of every record.
fn decode_channel(
    records: &[u8],
    record_bytes: usize,
    ch_off: usize,
    spr: usize,
    ty: SampleType,
    cal: f64,
    off: f64,
) -> Vec<f64> {
    fn run<const N: usize>(
        records: &[u8],
        record_bytes: usize,
        ch_off: usize,
        spr: usize,
        cal: f64,
        off: f64,
        f: impl Fn([u8; N]) -> f64,
    ) -> Vec<f64> {
        let mut d = Vec::with_capacity(records.len() / record_bytes * spr);
        for rec in records.chunks_exact(record_bytes) {
            for b in rec[ch_off..ch_off + spr * N].chunks_exact(N) {
                let mut a = [0u8; N];
                a.copy_from_slice(b);
                d.push(f(a) * cal + off);
            }
        }
        d
    }
    let (r, rb, co, s) = (records, record_bytes, ch_off, spr);
    match ty {
        SampleType::I8 => run::<1>(r, rb, co, s, cal, off, |a| a[0] as i8 as f64),
        SampleType::U8 => run::<1>(r, rb, co, s, cal, off, |a| a[0] as f64),
        SampleType::I16 => run::<2>(r, rb, co, s, cal, off, |a| i16::from_le_bytes(a) as f64),
        SampleType::U16 => run::<2>(r, rb, co, s, cal, off, |a| u16::from_le_bytes(a) as f64),
        SampleType::I32 => run::<4>(r, rb, co, s, cal, off, |a| i32::from_le_bytes(a) as f64),
        SampleType::U32 => run::<4>(r, rb, co, s, cal, off, |a| u32::from_le_bytes(a) as f64),
        SampleType::I64 => run::<8>(r, rb, co, s, cal, off, |a| i64::from_le_bytes(a) as f64),
        SampleType::U64 => run::<8>(r, rb, co, s, cal, off, |a| u64::from_le_bytes(a) as f64),
        SampleType::F32 => run::<4>(r, rb, co, s, cal, off, |a| f32::from_le_bytes(a) as f64),
        SampleType::F64 => run::<8>(r, rb, co, s, cal, off, f64::from_le_bytes),
    }
}

/// Parses a GDF 1.x or 2.x file held in `bytes` (`path` names it in messages).
pub fn parse_gdf(bytes: &[u8], path: &Path) -> BciResult<Recording> {
    let r = Bytes { b: bytes, path };
    let fmt_err = |message: String| BciError::Format { path: path.to_path_buf(), message };
    let format = trim_field(r.slice(0, 8, "version (bytes 0-7)")?);
    let version: f64 = format
        .strip_prefix("GDF")
        .map(str::trim)
        .and_then(|v| v.parse().ok())
        .ok_or_else(|| fmt_err(format!("version (bytes 0-7): expected `GDF x.xx`, found `{format}`")))?;
    let v2 = version >= 1.90;

    // fixed header
    let (header_bytes, n_records, num, den, ns) = if v2 {
        let h = r.u16(184, "header length (byte 184)")? as usize;
        let ns = r.u16(252, "number of channels (byte 252)")? as usize;
        (
            h * 256,
            r.i64(236, "number of records (byte 236)")?,
            r.u32(244, "record duration")?,
            r.u32(248, "record duration")?,
            ns,
        )
    } else {
        let h = r.i64(184, "header length (byte 184)")?;
        let ns = r.u32(252, "number of channels (byte 252)")? as usize;
        let h = usize::try_from(h)
            .map_err(|_| fmt_err(format!("header length (byte 184): expected a byte count ≥ 256, found {h}")))?;
        (
            h,
            r.i64(236, "number of records (byte 236)")?,
            r.u32(244, "record duration")?,
            r.u32(248, "record duration")?,
            ns,
        )
    };
    if ns == 0 {
        return Err(fmt_err("number of channels (byte 252): expected at least 1, found 0".into()));
    }
    if header_bytes < 256 * (ns + 1) {
        return Err(fmt_err(format!(
            "header length (byte 184): {header_bytes} bytes is shorter than the fixed and channel headers of {ns} channels ({} bytes)",
            256 * (ns + 1)
        )));
    }
    if num == 0 || den == 0 {
        return Err(fmt_err(format!(
            "record duration (bytes 244-251): expected a positive fraction num/den seconds, found {num}/{den}"
        )));
    }

    // channel header, field-major: offset of field f for channel c = 256 + ns·(sizes before f) + c·size(f)
    let sizes: &[usize] = if v2 {
        &[16, 80, 6, 2, 8, 8, 8, 8, 68, 4, 4, 4, 4, 4, 12, 20]
    } else {
        &[16, 80, 8, 8, 8, 8, 8, 80, 4, 4, 32]
    };
    let field_at = |f: usize, c: usize| 256 + ns * sizes[..f].iter().sum::<usize>() + c * sizes[f];
    let (i_pmin, i_pmax, i_dmin, i_dmax, i_spr, i_type) = if v2 { (4, 5, 6, 7, 12, 13) } else { (3, 4, 5, 6, 8, 9) };
    let mut channels = Vec::with_capacity(ns);
    let mut spr = Vec::with_capacity(ns);
    let mut types = Vec::with_capacity(ns);
    for c in 0..ns {
        let label = trim_field(r.slice(field_at(0, c), 16, "channel label")?);
        let name = |field: &str| format!("channel {} (`{label}`): {field}", c + 1);
        let unit = if v2 {
            let code = r.u16(field_at(3, c), &name("physical dimension code"))?;
            match code {
                0 => trim_field(r.slice(field_at(2, c), 6, &name("physical dimension"))?).trim().to_string(),
                _ => unit_of_code(code).unwrap_or_else(|| {
                    trim_field(r.slice(field_at(2, c), 6, "physical dimension").unwrap_or(&[])).trim().to_string()
                }),
            }
        } else {
            trim_field(r.slice(field_at(2, c), 8, &name("physical dimension"))?).trim().to_string()
        };
        let physical_min = r.f64(field_at(i_pmin, c), &name("physical_min"))?;
        let physical_max = r.f64(field_at(i_pmax, c), &name("physical_max"))?;
        let (digital_min, digital_max) = if v2 {
            (r.f64(field_at(i_dmin, c), &name("digital_min"))?, r.f64(field_at(i_dmax, c), &name("digital_max"))?)
        } else {
            (
                r.i64(field_at(i_dmin, c), &name("digital_min"))? as f64,
                r.i64(field_at(i_dmax, c), &name("digital_max"))? as f64,
            )
        };
        let s = r.u32(field_at(i_spr, c), &name("samples per record"))? as usize;
        let type_code = r.u32(field_at(i_type, c), &name("data type"))?;
        let ty = SampleType::from_code(type_code).ok_or_else(|| {
            fmt_err(format!(
                "{}: expected one of 1-8, 16, 17 (int8 ... float64), found {type_code}{}",
                name("data type"),
                if type_code > 255 { " (bit-field types are not supported)" } else { "" }
            ))
        })?;
        if !(digital_max - digital_min).is_finite() || digital_max == digital_min {
            return Err(fmt_err(format!(
                "{}: expected digital_max ≠ digital_min (both finite), found digital_min = {digital_min}, digital_max = {digital_max}",
                name("scaling")
            )));
        }
        if physical_max == physical_min || !(physical_max - physical_min).is_finite() {
            return Err(fmt_err(format!(
                "{}: expected physical_max ≠ physical_min (both finite), found physical_min = {physical_min}, physical_max = {physical_max}",
                name("scaling")
            )));
        }
        let rate_hz = (s as f64 * den as f64) / num as f64;
        channels.push(ChannelInfo { label, unit, rate_hz, physical_min, physical_max, digital_min, digital_max });
        spr.push(s);
        types.push(ty);
    }

    // data records
    let record_bytes: usize = spr.iter().zip(&types).map(|(&s, t)| s * t.size()).sum();
    if record_bytes == 0 {
        return Err(fmt_err("data records: every channel has 0 samples per record".into()));
    }
    let available = bytes.len().saturating_sub(header_bytes);
    let (n_records, has_events) = if n_records == -1 {
        (available / record_bytes, false)
    } else {
        let n = usize::try_from(n_records).map_err(|_| {
            fmt_err(format!("number of records (byte 236): expected a count ≥ 0 or −1 (unknown), found {n_records}"))
        })?;
        (n, true)
    };
    let data_end = n_records.checked_mul(record_bytes).and_then(|d| d.checked_add(header_bytes));
    let data_end = match data_end {
        Some(e) if e <= bytes.len() => e,
        _ => {
            return Err(fmt_err(format!(
                "data records: the header gives {n_records} records of {record_bytes} bytes from byte {header_bytes}, but the file has only {} bytes",
                bytes.len()
            )));
        }
    };
    // decode channel by channel (the type match hoisted out of the sample loop)
    let mut data: Vec<Vec<f64>> = Vec::with_capacity(ns);
    let mut ch_off = 0;
    for c in 0..ns {
        let (cal, o) = channels[c].scaling();
        let rec = &bytes[header_bytes..data_end];
        let d = decode_channel(rec, record_bytes, ch_off, spr[c], types[c], cal, o);
        ch_off += spr[c] * types[c].size();
        data.push(d);
    }
    let duration_s = (n_records as f64 * num as f64) / den as f64;

    // event table
    let events = if has_events && data_end < bytes.len() {
        read_events(&r, data_end, version, channels[0].rate_hz)?
    } else {
        Vec::new()
    };
    Ok(Recording { source: path.to_path_buf(), format, duration_s, channels, data, events })
}

/// The event table at byte `e` (spec §1.4), with durations by the rule of §1.5.
fn read_events(r: &Bytes<'_>, e: usize, version: f64, data_rate_hz: f64) -> BciResult<Vec<Event>> {
    let mode = r.u8(e, "event table mode")?;
    if mode != 1 && mode != 3 {
        return Err(BciError::Format {
            path: r.path.to_path_buf(),
            message: format!("event table mode (byte {e}): expected 1 or 3, found {mode}"),
        });
    }
    let (n, fs_ev) = if version >= 1.94 {
        (r.u24(e + 1, "number of events")? as usize, r.f32(e + 4, "event sample rate")? as f64)
    } else {
        (r.u32(e + 4, "number of events")? as usize, r.u24(e + 1, "event sample rate")? as f64)
    };
    let fs_ev = if fs_ev.is_finite() && fs_ev > 0.0 { fs_ev } else { data_rate_hz };
    let p0 = e + 8;
    let c0 = p0 + 4 * n;
    let mut pos = Vec::with_capacity(n);
    let mut code = Vec::with_capacity(n);
    for i in 0..n {
        pos.push(r.u32(p0 + 4 * i, &format!("event {}: position", i + 1))?);
    }
    for i in 0..n {
        code.push(r.u16(c0 + 2 * i, &format!("event {}: code", i + 1))?);
    }
    let mut table_duration = vec![0u32; n];
    if mode == 3 {
        let d0 = c0 + 2 * n + 2 * n;
        for (i, d) in table_duration.iter_mut().enumerate() {
            *d = r.u32(d0 + 4 * i, &format!("event {}: duration", i + 1))?;
        }
    }
    // pairing (§1.5): an end marker 0x8000|c closes the earliest still-open start of code c at or before it
    let mut paired = vec![0.0f64; n];
    let mut open: Vec<usize> = Vec::new();
    for i in 0..n {
        if code[i] & 0x8000 == 0 {
            open.push(i);
        } else {
            let c = code[i] & 0x7FFF;
            if let Some(k) = open.iter().position(|&j| code[j] == c && pos[j] <= pos[i]) {
                let j = open.remove(k);
                paired[j] = (pos[i] as f64 - pos[j] as f64) / fs_ev;
            }
        }
    }
    Ok((0..n)
        .map(|i| {
            let duration_s = if table_duration[i] > 0 {
                table_duration[i] as f64 / fs_ev
            } else if code[i] & 0x8000 == 0 {
                paired[i]
            } else {
                0.0
            };
            Event { onset_s: (pos[i] as f64 - 1.0) / fs_ev, duration_s, code: Some(code[i]), text: None }
        })
        .collect())
}
