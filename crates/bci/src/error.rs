//! The single error type of `exo-bci`. Every variant names what is at fault: the file and the
//! header field, channel or event; or the setting (by its command-line flag name) with what was
//! expected and what was found.

use std::path::PathBuf;

/// Errors of reading EEG files and of the BCI pipeline.
#[derive(Debug, thiserror::Error)]
pub enum BciError {
    /// The file could not be read.
    #[error("{path}: cannot read: {source}", path = path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The file's content does not follow its format: names the field, channel or event.
    #[error("{path}: {message}", path = path.display())]
    Format {
        /// The file (or `<memory>`).
        path: PathBuf,
        /// What is wrong, naming the header field, channel or event, expected vs found.
        message: String,
    },
    /// A setting is out of its range or inconsistent with the data; names the setting.
    #[error("{setting}: {message}")]
    Setting {
        /// The setting's name (its command-line flag, e.g. `--band`).
        setting: String,
        /// Expected vs found.
        message: String,
    },
    /// The data do not allow the computation (e.g. a singular covariance); says which stage.
    #[error("{stage}: {message}")]
    Data {
        /// The pipeline stage (`CSP`, `LDA`, `epochs`, ...).
        stage: &'static str,
        /// What went wrong.
        message: String,
    },
}

impl BciError {
    /// A [`BciError::Setting`] for `setting`.
    pub fn setting(setting: impl Into<String>, message: impl Into<String>) -> Self {
        BciError::Setting { setting: setting.into(), message: message.into() }
    }
    /// A [`BciError::Data`] for `stage`.
    pub fn data(stage: &'static str, message: impl Into<String>) -> Self {
        BciError::Data { stage, message: message.into() }
    }
}

/// Result of this crate.
pub type BciResult<T> = Result<T, BciError>;
