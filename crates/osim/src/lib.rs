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
mod force_docs;
mod read;
mod storage;

pub use atomic::write_text_atomic;
pub use diagnostics::{Diagnostic, Severity};
pub use document::*;
pub use error::OsimError;
pub use force_docs::*;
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

/// The shared data directory for a test that needs it: `Some(dir)` when present; when absent,
/// prints `SKIPPED: <what>: ../shared not found` to stderr and returns `None`, or panics when
/// `EXOLOOP_REQUIRE_SHARED=1` (CI sets it, so a test that needs ../shared can never pass vacuously).
pub fn shared_or_skip(what: &str) -> Option<PathBuf> {
    let d = shared_dir();
    if d.is_none() {
        skip_or_fail(what, "../shared not found (set EXOLOOP_SHARED)");
    }
    d
}

/// Reports a test that cannot run for want of `reason`: `SKIPPED: <what>: <reason>` on stderr, or
/// a panic when `EXOLOOP_REQUIRE_SHARED=1` (the environment CI promises has everything).
pub fn skip_or_fail(what: &str, reason: &str) {
    if std::env::var_os("EXOLOOP_REQUIRE_SHARED").is_some_and(|v| v == "1") {
        panic!("{what}: {reason}, and EXOLOOP_REQUIRE_SHARED=1 requires it");
    }
    eprintln!("SKIPPED: {what}: {reason}");
}
