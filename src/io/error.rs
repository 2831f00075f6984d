//! The one error type of the `io` module: every writer and reader returns `Result<_, IoError>`
//! and none of them panics on user input.

use std::path::{Path, PathBuf};

use plotters::drawing::DrawingAreaErrorKind;
use thiserror::Error;

/// What can go wrong when writing or reading result files (VTK, CSV, JSON, plots).
#[derive(Debug, Error)]
pub enum IoError {
    /// The file system refused a read or write.
    #[error("cannot access `{}`: {source}", .path.display())]
    Io {
        /// File that was being read or written.
        path: PathBuf,
        /// Underlying operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// Serializing a value to JSON (or parsing a JSON string) failed.
    #[error("JSON error: {0}")]
    Json(#[from] serde_json::Error),
    /// Parsing a JSON file failed.
    #[error("JSON error in `{}`: {source}", .path.display())]
    JsonFile {
        /// File that was being parsed.
        path: PathBuf,
        /// Underlying parser error (with line and column).
        #[source]
        source: serde_json::Error,
    },
    /// The plotting library failed to lay out, draw or encode a figure.
    #[error("plot drawing failed: {0}")]
    Plot(String),
    /// The file name does not end in an extension the writer knows.
    #[error("unsupported file extension of `{}`: expected {expected}", .path.display())]
    UnsupportedExtension {
        /// Offending output path.
        path: PathBuf,
        /// The accepted extensions, e.g. `.png or .svg`.
        expected: &'static str,
    },
    /// An array does not have the number of entries it must have.
    #[error("{array}: expected {expected} entries, found {found}")]
    LengthMismatch {
        /// Which array (e.g. `point vectors "mode_1"` or `CSV row 3`).
        array: String,
        /// Required number of entries.
        expected: usize,
        /// Number of entries given.
        found: usize,
    },
    /// A connectivity entry refers to a point that does not exist.
    #[error("{array}[{entry}]: point index {index} is out of range for {len} points")]
    IndexOutOfRange {
        /// Which connectivity array (`lines` or `triangles`).
        array: String,
        /// Position of the offending cell in that array.
        entry: usize,
        /// The out-of-range point index.
        index: usize,
        /// Number of points in the mesh.
        len: usize,
    },
    /// A value that must be finite is NaN or infinite.
    #[error("{array}[{entry}]: value {} is not finite", crate::check::short(*.value))]
    NonFinite {
        /// Which array holds the value.
        array: String,
        /// Position of the offending entry in that array.
        entry: usize,
        /// The offending value.
        value: f64,
    },
    /// A name (data array, column) cannot be written in the target format.
    #[error("invalid name {name:?}: {reason}")]
    InvalidName {
        /// The rejected name.
        name: String,
        /// Why it was rejected.
        reason: &'static str,
    },
    /// A plot was asked for but there is nothing drawable in the data.
    #[error("nothing to plot: {0}")]
    NoData(String),
    /// Any other invalid argument (plot size, title, unsupported option combination, ...).
    #[error("invalid input: {0}")]
    InvalidInput(String),
}

impl IoError {
    /// Wrap an operating-system error together with the path it concerns.
    pub fn io(path: impl AsRef<Path>, source: std::io::Error) -> Self {
        IoError::Io { path: path.as_ref().to_path_buf(), source }
    }
}

/// Plot-drawing errors keep only their message: the backend error type is generic.
impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for IoError {
    fn from(err: DrawingAreaErrorKind<E>) -> Self {
        IoError::Plot(err.to_string())
    }
}

/// Checks that `e` is the file system's "not found" for `path`: the structured fields (path,
/// error kind) and the whole message around the operating system's text.
#[cfg(test)]
pub(crate) fn assert_not_found(e: &IoError, path: &std::path::Path) {
    let IoError::Io { path: p, source } = e else { panic!("expected IoError::Io, got {e:?}") };
    assert_eq!(p, path);
    assert_eq!(source.kind(), std::io::ErrorKind::NotFound, "{source}");
    assert_eq!(e.to_string(), format!("cannot access `{}`: {source}", path.display()));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_the_offender() {
        let e = IoError::io("/no/such/dir/x.csv", std::io::Error::other("denied"));
        assert_eq!(e.to_string(), "cannot access `/no/such/dir/x.csv`: denied");
        let e = IoError::UnsupportedExtension { path: "a.jpg".into(), expected: ".png or .svg" };
        assert_eq!(e.to_string(), "unsupported file extension of `a.jpg`: expected .png or .svg");
        let e: IoError = DrawingAreaErrorKind::<std::io::Error>::LayoutError.into();
        assert_eq!(e.to_string(), "plot drawing failed: Bad layout");
    }
}
