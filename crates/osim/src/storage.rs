//! Storage tables: OpenSim `.sto`/`.mot` files and plain CSV (osim-format.md §6).
//!
//! Reading keeps the values as written (degrees stay degrees; [`Table::in_degrees`] says so).
//! Writing is atomic (`<path>.tmp` then rename) and uses the shortest round-trip number format.

use std::io::{Seek, SeekFrom, Write};
use std::path::Path;

use crate::atomic::AtomicFile;
use crate::error::OsimError;

/// A table of numbers with column labels.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Title (`name` key or bare first header line of a storage file; file stem for CSV).
    pub name: String,
    /// Column labels (first is usually `time`).
    pub labels: Vec<String>,
    /// Rows, each as long as `labels`.
    pub rows: Vec<Vec<f64>>,
    /// True if angular columns are in degrees (`inDegrees=yes`, "Angles are in degrees.", or a
    /// `.mot` without `version`).
    pub in_degrees: bool,
    /// The file the table was read from.
    pub source: String,
}

impl Table {
    /// Index of the column with this label.
    pub fn column(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label)
    }

    /// The values of one column, if it exists.
    pub fn column_values(&self, label: &str) -> Option<Vec<f64>> {
        let k = self.column(label)?;
        Some(self.rows.iter().map(|r| r[k]).collect())
    }
}

fn read_text(path: &Path) -> Result<String, OsimError> {
    std::fs::read_to_string(path).map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            OsimError::FileNotFound { path: path.to_path_buf(), source: e }
        } else {
            OsimError::Io { path: path.to_path_buf(), action: "reading", source: e }
        }
    })
}

/// Read a `.sto`/`.mot` storage file or a `.csv` table (chosen by extension; anything but
/// `.csv` is read as storage).
pub fn read_table(path: &Path) -> Result<Table, OsimError> {
    let text = read_text(path)?;
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let file = path.display().to_string();
    if ext == "csv" {
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("").to_string();
        parse_csv(&text, &file, stem)
    } else {
        parse_storage(&text, &file, ext == "mot")
    }
}

fn table_err(file: &str, line: usize, column: Option<usize>, message: String) -> OsimError {
    OsimError::Table { file: file.to_string(), line: line as u32, column: column.map(|c| c as u32), message }
}

fn parse_cell(file: &str, line: usize, col: usize, label: &str, cell: &str) -> Result<f64, OsimError> {
    let c = cell.trim();
    c.parse::<f64>()
        .map_err(|_| table_err(file, line, Some(col), format!("column '{label}': expected a number, found '{c}'")))
}

/// Parse storage text (`is_mot`: the file has a `.mot` extension).
pub(crate) fn parse_storage(text: &str, file: &str, is_mot: bool) -> Result<Table, OsimError> {
    let mut name = String::new();
    let mut n_rows: Option<usize> = None;
    let mut n_cols: Option<usize> = None;
    let mut version = 0i64;
    let mut in_degrees: Option<bool> = None;
    let mut degrees_sentence = false;
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let mut found_end = false;
    for (ln, raw) in lines.by_ref() {
        let l = raw.trim();
        if l == "endheader" {
            found_end = true;
            break;
        }
        if l == "Angles are in degrees." {
            degrees_sentence = true;
            continue;
        }
        let split = l.find(['=', ' ', '\t']);
        let (key, value) = match split {
            Some(k) => (&l[..k], l[k + 1..].trim()),
            None => (l, ""),
        };
        let int = |v: &str| -> Result<usize, OsimError> {
            v.trim().parse::<usize>().map_err(|_| {
                table_err(file, ln, None, format!("header '{key}': expected a non-negative integer, found '{v}'"))
            })
        };
        match key {
            "name" => name = value.to_string(),
            "nRows" | "nr" | "datarows" => n_rows = Some(int(value)?),
            "nColumns" | "nc" | "datacolumns" => n_cols = Some(int(value)?),
            "version" => {
                version = value.parse::<i64>().map_err(|_| {
                    table_err(file, ln, None, format!("header 'version': expected an integer, found '{value}'"))
                })?
            }
            "inDegrees" => in_degrees = Some(matches!(value.to_ascii_lowercase().as_str(), "yes" | "y")),
            _ if ln == 1 && name.is_empty() => name = l.to_string(),
            _ => {}
        }
    }
    if !found_end {
        return Err(table_err(
            file,
            0,
            None,
            "expected a line 'endheader' ending the header, found end of file".into(),
        ));
    }
    // labels: first non-blank line after endheader
    let mut label_line = None;
    for (ln, raw) in lines.by_ref() {
        if !raw.trim().is_empty() {
            label_line = Some((ln, raw));
            break;
        }
    }
    let Some((lab_ln, lab_raw)) = label_line else {
        return Err(table_err(
            file,
            0,
            None,
            "expected a line of column labels after 'endheader', found end of file".into(),
        ));
    };
    let mut labels: Vec<String> = lab_raw.split('\t').map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect();
    if labels.len() <= 1 {
        labels = lab_raw.split_whitespace().map(|s| s.to_string()).collect();
    }
    if let Some(nc) = n_cols {
        if nc != labels.len() {
            return Err(table_err(
                file,
                lab_ln,
                None,
                format!("header says nColumns={nc} but the label line has {} labels", labels.len()),
            ));
        }
    }
    let mut rows = Vec::new();
    for (ln, raw) in lines {
        if raw.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = raw.split_whitespace().collect();
        if cells.len() != labels.len() {
            return Err(table_err(
                file,
                ln,
                Some(cells.len().min(labels.len()) + 1),
                format!("expected {} values (one per label), found {}", labels.len(), cells.len()),
            ));
        }
        let mut row = Vec::with_capacity(cells.len());
        for (k, c) in cells.iter().enumerate() {
            row.push(parse_cell(file, ln, k + 1, &labels[k], c)?);
        }
        rows.push(row);
    }
    if let Some(nr) = n_rows {
        if nr != rows.len() {
            return Err(table_err(
                file,
                0,
                None,
                format!("header says nRows={nr} but the file has {} data rows (truncated?)", rows.len()),
            ));
        }
    }
    let in_degrees = degrees_sentence || in_degrees.unwrap_or(version == 0 && is_mot);
    Ok(Table { name, labels, rows, in_degrees, source: file.to_string() })
}

/// Parse CSV text: a header row of labels, then rows of numbers.
pub(crate) fn parse_csv(text: &str, file: &str, name: String) -> Result<Table, OsimError> {
    let mut rdr =
        csv::ReaderBuilder::new().has_headers(true).flexible(true).trim(csv::Trim::All).from_reader(text.as_bytes());
    let csv_err = |e: csv::Error| {
        let line = e.position().map(|p| p.line() as usize).unwrap_or(0);
        table_err(file, line, None, format!("malformed CSV: {e}"))
    };
    let labels: Vec<String> = rdr.headers().map_err(csv_err)?.iter().map(|s| s.to_string()).collect();
    if labels.is_empty() || labels.iter().all(|l| l.is_empty()) {
        return Err(table_err(file, 1, None, "expected a header row of column labels, found nothing".into()));
    }
    let mut rows = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(csv_err)?;
        let ln = rec.position().map(|p| p.line() as usize).unwrap_or(0);
        if rec.len() == 1 && rec.get(0).is_some_and(|s| s.is_empty()) {
            continue;
        }
        if rec.len() != labels.len() {
            return Err(table_err(
                file,
                ln,
                Some(rec.len().min(labels.len()) + 1),
                format!("expected {} cells (one per label), found {}", labels.len(), rec.len()),
            ));
        }
        let mut row = Vec::with_capacity(rec.len());
        for (k, c) in rec.iter().enumerate() {
            row.push(parse_cell(file, ln, k + 1, &labels[k], c)?);
        }
        rows.push(row);
    }
    Ok(Table { name, labels, rows, in_degrees: false, source: file.to_string() })
}

/// Shortest text that parses back to exactly `v` (plain notation for 1e-5 <= |v| < 1e16,
/// exponent notation otherwise; `NaN`, `inf`, `-inf` for non-finite values).
pub fn format_number(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-5..1e16).contains(&a) { format!("{v}") } else { format!("{v:e}") }
}

/// Output format of a [`TableWriter`].
#[derive(Debug, Clone, PartialEq)]
pub enum TableFormat {
    /// Comma-separated: one label row, then numbers.
    Csv,
    /// Legacy OpenSim Storage (version=1): title, `version=1`, `nRows`, `nColumns` (including
    /// time), `inDegrees`, `endheader`, tab-separated labels and rows.
    Sto {
        /// First header line.
        title: String,
        /// Written as `inDegrees=yes|no`.
        in_degrees: bool,
    },
}

/// Width reserved for the row count of a streamed `.sto` header.
const NROWS_FIELD: usize = 20;

/// Streaming table writer: rows are written one by one to `<path>.tmp`; [`TableWriter::finish`]
/// completes the header and renames the file to `path`. Dropping it unfinished removes the
/// temporary file, so an interrupted run never leaves a half-written table.
pub struct TableWriter {
    file: AtomicFile,
    format: TableFormat,
    width: usize,
    n_rows: usize,
    /// Byte offset of the reserved `nRows` field (storage format).
    nrows_at: Option<u64>,
    line: String,
}

impl TableWriter {
    /// Start writing a table with these labels (for `.sto`, the first label should be `time`).
    pub fn create<S: AsRef<str>>(path: &Path, format: TableFormat, labels: &[S]) -> Result<Self, OsimError> {
        Self::create_inner(path, format, labels, None)
    }

    fn create_inner<S: AsRef<str>>(
        path: &Path,
        format: TableFormat,
        labels: &[S],
        known_rows: Option<usize>,
    ) -> Result<Self, OsimError> {
        if labels.is_empty() {
            return Err(OsimError::Write {
                path: path.to_path_buf(),
                message: "expected at least one column label, found none".into(),
            });
        }
        for l in labels {
            let l = l.as_ref();
            let bad = match format {
                TableFormat::Csv => l.contains(['\n', '\r']),
                TableFormat::Sto { .. } => l.contains(['\t', '\n', '\r']) || l.trim().is_empty(),
            };
            if bad {
                return Err(OsimError::Write {
                    path: path.to_path_buf(),
                    message: format!("invalid column label {l:?} for this format"),
                });
            }
        }
        let mut file = AtomicFile::create(path)?;
        let mut nrows_at = None;
        match &format {
            TableFormat::Csv => {
                let line = labels.iter().map(|l| csv_field(l.as_ref())).collect::<Vec<_>>().join(",");
                file.write_all(line.as_bytes())?;
                file.write_all(b"\n")?;
            }
            TableFormat::Sto { title, in_degrees } => {
                let title = title.replace(['\n', '\r'], " ");
                let mut head = format!("{title}\nversion=1\nnRows=");
                match known_rows {
                    Some(n) => head.push_str(&format!("{n}\n")),
                    None => {
                        nrows_at = Some(head.len() as u64);
                        head.push_str(&" ".repeat(NROWS_FIELD));
                        head.push('\n');
                    }
                }
                head.push_str(&format!(
                    "nColumns={}\ninDegrees={}\nendheader\n",
                    labels.len(),
                    if *in_degrees { "yes" } else { "no" }
                ));
                let lab: Vec<&str> = labels.iter().map(|l| l.as_ref()).collect();
                head.push_str(&lab.join("\t"));
                head.push('\n');
                file.write_all(head.as_bytes())?;
            }
        }
        Ok(TableWriter { file, format, width: labels.len(), n_rows: 0, nrows_at, line: String::new() })
    }

    /// Append one row (must have one value per label).
    pub fn push_row(&mut self, row: &[f64]) -> Result<(), OsimError> {
        if row.len() != self.width {
            return Err(OsimError::Write {
                path: self.file.path().to_path_buf(),
                message: format!(
                    "row {}: expected {} values (one per label), found {}",
                    self.n_rows + 1,
                    self.width,
                    row.len()
                ),
            });
        }
        let sep = match self.format {
            TableFormat::Csv => ',',
            TableFormat::Sto { .. } => '\t',
        };
        self.line.clear();
        for (k, v) in row.iter().enumerate() {
            if k > 0 {
                self.line.push(sep);
            }
            self.line.push_str(&format_number(*v));
        }
        self.line.push('\n');
        let line = std::mem::take(&mut self.line);
        let r = self.file.write_all(line.as_bytes());
        self.line = line;
        r?;
        self.n_rows += 1;
        Ok(())
    }

    /// Number of rows written so far.
    pub fn rows_written(&self) -> usize {
        self.n_rows
    }

    /// Complete the header (row count) and rename the file into place.
    pub fn finish(mut self) -> Result<(), OsimError> {
        if let Some(at) = self.nrows_at {
            let count = format!("{:<width$}", self.n_rows, width = NROWS_FIELD);
            let tmp = self.file.tmp().to_path_buf();
            let io = |e: std::io::Error| OsimError::Io { path: tmp.clone(), action: "writing", source: e };
            let w = self
                .file
                .inner()
                .ok_or_else(|| OsimError::Write { path: tmp.clone(), message: "writer already finished".into() })?;
            w.flush().map_err(io)?;
            w.seek(SeekFrom::Start(at)).map_err(io)?;
            w.write_all(count.as_bytes()).map_err(io)?;
            w.flush().map_err(io)?;
        }
        self.file.commit()
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"']) || s.starts_with(' ') || s.ends_with(' ') {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Write a CSV table atomically.
pub fn write_csv<S: AsRef<str>, R: AsRef<[f64]>>(path: &Path, labels: &[S], rows: &[R]) -> Result<(), OsimError> {
    let mut w = TableWriter::create_inner(path, TableFormat::Csv, labels, Some(rows.len()))?;
    for r in rows {
        w.push_row(r.as_ref())?;
    }
    w.finish()
}

/// Write a legacy Storage (version=1) `.sto` file atomically; `labels` include `time` first.
pub fn write_sto<S: AsRef<str>, R: AsRef<[f64]>>(
    path: &Path,
    title: &str,
    labels: &[S],
    rows: &[R],
    in_degrees: bool,
) -> Result<(), OsimError> {
    let fmt = TableFormat::Sto { title: title.to_string(), in_degrees };
    let mut w = TableWriter::create_inner(path, fmt, labels, Some(rows.len()))?;
    for r in rows {
        w.push_row(r.as_ref())?;
    }
    w.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip() {
        for v in [0.0, -0.0, 1.0, 0.1, 1.0 / 3.0, 9.8066, 1e-7, -2.5e-300, 6.02e23, 1e15, f64::MAX, f64::MIN_POSITIVE] {
            let s = format_number(v);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
        }
        assert!(format_number(f64::NAN).parse::<f64>().unwrap().is_nan());
        assert_eq!(format_number(f64::NEG_INFINITY).parse::<f64>().unwrap(), f64::NEG_INFINITY);
    }
}
