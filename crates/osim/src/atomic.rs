//! Atomic file output: write `<path>.tmp` in the same directory, then rename over `path`.
//! On any error (or if the writer is dropped unfinished) the temporary file is removed, so a
//! half-written file never appears under the final name.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::OsimError;

/// `<path>.tmp` (same directory, so the rename is atomic on one file system).
pub(crate) fn tmp_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_os_string();
    s.push(".tmp");
    PathBuf::from(s)
}

/// A file being written under `<path>.tmp`; [`AtomicFile::commit`] renames it to `path`.
pub(crate) struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    out: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Create (truncate) `<path>.tmp`.
    pub(crate) fn create(path: &Path) -> Result<Self, OsimError> {
        let tmp = tmp_path(path);
        let f = File::create(&tmp).map_err(|e| OsimError::Io { path: tmp.clone(), action: "creating", source: e })?;
        Ok(AtomicFile { path: path.to_path_buf(), tmp, out: Some(BufWriter::new(f)) })
    }

    /// The final destination.
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    /// Write bytes, mapping I/O errors to [`OsimError::Io`].
    pub(crate) fn write_all(&mut self, bytes: &[u8]) -> Result<(), OsimError> {
        let tmp = &self.tmp;
        match self.out.as_mut() {
            Some(w) => {
                w.write_all(bytes).map_err(|e| OsimError::Io { path: tmp.clone(), action: "writing", source: e })
            }
            None => Err(OsimError::Write { path: self.path.clone(), message: "writer already finished".into() }),
        }
    }

    /// Mutable access to the underlying buffered file (for seeking).
    pub(crate) fn inner(&mut self) -> Option<&mut BufWriter<File>> {
        self.out.as_mut()
    }

    /// Temporary path (for error messages).
    pub(crate) fn tmp(&self) -> &Path {
        &self.tmp
    }

    /// Flush, sync and rename to the final path.
    pub(crate) fn commit(mut self) -> Result<(), OsimError> {
        let w = self
            .out
            .take()
            .ok_or_else(|| OsimError::Write { path: self.path.clone(), message: "writer already finished".into() })?;
        let f = w.into_inner().map_err(|e| OsimError::Io {
            path: self.tmp.clone(),
            action: "flushing",
            source: e.into_error(),
        })?;
        f.sync_all().map_err(|e| OsimError::Io { path: self.tmp.clone(), action: "syncing", source: e })?;
        drop(f);
        std::fs::rename(&self.tmp, &self.path).map_err(|e| OsimError::Io {
            path: self.path.clone(),
            action: "renaming",
            source: e,
        })?;
        Ok(())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        // still open or a failed rename: never leave the temporary behind
        self.out.take();
        if self.tmp.exists() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Write `text` to `path` atomically (`<path>.tmp` then rename).
pub fn write_text_atomic(path: &Path, text: &str) -> Result<(), OsimError> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(text.as_bytes())?;
    f.commit()
}
