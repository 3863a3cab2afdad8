//! OpenSim files (.osim models 2.x-4.x, .sto/.mot storage, CSV tables) to typed documents; no physics.
//!
//! - [`read_model`] / [`parse_model`]: `.osim` -> [`ModelDocument`] (names kept as strings, every
//!   default filled in, legacy 2.x/3.x forms converted as OpenSim 4.x does on load).
//! - [`read_table`], [`write_csv`], [`write_sto`], [`TableWriter`]: storage and CSV tables, with
//!   atomic writes (`<path>.tmp` then rename).
//! - [`write_text_atomic`]: atomic text output (JSON etc.).
//!
//! What this crate does not do: physics, name resolution to typed ids, axis normalisation
//! (that is `exo-msk`'s compile step).

mod atomic;
mod diagnostics;
mod document;
mod error;
mod read;
mod storage;

pub use atomic::write_text_atomic;
pub use diagnostics::{Diagnostic, Severity};
pub use document::*;
pub use error::OsimError;
pub use read::{ReadOptions, parse_model, parse_quadrant, parse_wrap_method, read_model};
pub use storage::{Table, TableFormat, TableWriter, format_number, read_table, write_csv, write_sto};

use std::path::PathBuf;

/// The project's shared data directory (`models/`, `reference/`, `spec/`), for tests; prints nothing.
///
/// `$EXOLOOP_SHARED` if set, else `<workspace root>/../shared` (workspace root = two levels above
/// this crate's manifest directory). Returned only if the directory exists.
pub fn shared_dir() -> Option<PathBuf> {
    let p = match std::env::var_os("EXOLOOP_SHARED") {
        Some(v) if !v.is_empty() => PathBuf::from(v),
        _ => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..").join("..").join("..").join("shared"),
    };
    if p.is_dir() { Some(std::fs::canonicalize(&p).unwrap_or(p)) } else { None }
}
