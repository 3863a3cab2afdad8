//! The single error type of `exo-osim`.
//!
//! Every variant that comes from a document names the file, the 1-based line and the
//! element path (e.g. `/OpenSimDocument/Model/ForceSet/objects/Thelen2003Muscle[@name='TRIlong']/max_isometric_force`),
//! so the `Display` text alone lets a user find the offending spot.

use std::path::PathBuf;

use crate::diagnostics::Diagnostic;

/// Errors of reading or writing OpenSim files (models, storage tables, CSV).
#[derive(Debug, thiserror::Error)]
pub enum OsimError {
    /// The file does not exist.
    #[error("{path}: file not found ({source})", path = path.display())]
    FileNotFound {
        /// The path that was asked for.
        path: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },

    /// Any other I/O failure while reading or writing `path`.
    #[error("{path}: I/O error while {action}: {source}", path = path.display())]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// What was being done (`"reading"`, `"writing"`, `"renaming"`).
        action: &'static str,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },

    /// The text is not well-formed XML.
    #[error("{file}:{line}:{column}: malformed XML: {message}")]
    Xml {
        /// File path (or `"<string>"` source name).
        file: String,
        /// 1-based line of the error.
        line: u32,
        /// 1-based column of the error.
        column: u32,
        /// The parser's message.
        message: String,
    },

    /// A value is missing or cannot be parsed as what the element requires.
    #[error("{file}:{line}: {element}: expected {expected}, found {found}")]
    BadValue {
        /// File path or source name.
        file: String,
        /// 1-based line of the element (of its parent if the element is missing).
        line: u32,
        /// Element path inside the document.
        element: String,
        /// What the reader expected.
        expected: String,
        /// What it found (quoted text, or `"nothing"`).
        found: String,
    },

    /// A physical parameter is NaN, infinite, negative or otherwise outside its bounds.
    #[error("{file}:{line}: {element}: non-physical value: expected {expected}, found {found}")]
    NonPhysical {
        /// File path or source name.
        file: String,
        /// 1-based line of the element.
        line: u32,
        /// Element path inside the document.
        element: String,
        /// The admissible range, e.g. `"a finite number > 0 (s)"`.
        expected: String,
        /// The value found.
        found: String,
    },

    /// A socket or name refers to a body, frame, coordinate or wrap object that does not exist.
    #[error("{file}:{line}: {element}: unknown {kind} '{name}'{hint}")]
    UnknownReference {
        /// File path or source name.
        file: String,
        /// 1-based line of the referencing element.
        line: u32,
        /// Element path of the referencing element.
        element: String,
        /// `"body"`, `"frame"`, `"coordinate"`, `"wrap object"`, ...
        kind: &'static str,
        /// The name or path that could not be resolved.
        name: String,
        /// Extra hint (starts with `"; "` when non-empty), e.g. the known names.
        hint: String,
    },

    /// The document uses a feature this reader cannot represent without changing its physics.
    #[error("{file}:{line}: {element}: unsupported: {what}")]
    Unsupported {
        /// File path or source name.
        file: String,
        /// 1-based line.
        line: u32,
        /// Element path.
        element: String,
        /// What is unsupported and why.
        what: String,
    },

    /// A warning promoted to an error by `ReadOptions { strict: true }`.
    #[error("{file}:{}: {}: {} (warning promoted to error by strict mode)",
        .diagnostic.line, .diagnostic.element_path, .diagnostic.message)]
    Strict {
        /// File path or source name.
        file: String,
        /// The first warning found.
        diagnostic: Diagnostic,
    },

    /// A storage (.sto/.mot) or CSV table is malformed.
    #[error("{file}:{line}{col}: {message}", col = column.map(|c| format!(":{c}")).unwrap_or_default())]
    Table {
        /// File path.
        file: String,
        /// 1-based line (0 if the problem is the whole file, e.g. empty).
        line: u32,
        /// 1-based column (cell index for CSV / storage rows), if known.
        column: Option<u32>,
        /// What was expected and what was found.
        message: String,
    },

    /// Writing a table or text failed for a reason other than I/O (e.g. a row of the wrong width).
    #[error("{path}: cannot write: {message}", path = path.display())]
    Write {
        /// The destination path.
        path: PathBuf,
        /// What was wrong.
        message: String,
    },
}

impl OsimError {
    /// The 1-based line the error refers to, if any.
    pub fn line(&self) -> Option<u32> {
        match self {
            OsimError::Xml { line, .. }
            | OsimError::BadValue { line, .. }
            | OsimError::NonPhysical { line, .. }
            | OsimError::UnknownReference { line, .. }
            | OsimError::Unsupported { line, .. }
            | OsimError::Table { line, .. } => Some(*line),
            OsimError::Strict { diagnostic, .. } => Some(diagnostic.line),
            _ => None,
        }
    }
}
