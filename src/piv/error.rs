//! One-line reader errors naming the file, line and token (spec piv.md 2.10).

/// A reader or conversion error; `Display` is one line (spec piv.md 2.10).
#[derive(Debug, thiserror::Error)]
pub enum PivError {
    /// The file could not be read.
    #[error("{file}: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    /// A problem at a given line (1-based).
    #[error("{file}:{line}: {msg}")]
    Line {
        file: String,
        line: usize,
        msg: String,
    },
    /// A problem with the file as a whole (grid, format, calibration).
    #[error("{file}: {msg}")]
    File { file: String, msg: String },
}

impl PivError {
    /// Error at `line` of `file` (spec piv.md 2.10).
    pub fn line(file: &str, line: usize, msg: impl Into<String>) -> Self {
        Self::Line {
            file: file.to_string(),
            line,
            msg: msg.into(),
        }
    }

    /// Error about `file` as a whole (spec piv.md 2.10).
    pub fn file(file: &str, msg: impl Into<String>) -> Self {
        Self::File {
            file: file.to_string(),
            msg: msg.into(),
        }
    }
}
