//! Errors of reading problem descriptions: every message names the file, the key and the reason.

use crate::model::ModelError;
use crate::solve::SupportError;
use std::path::PathBuf;
use thiserror::Error;

/// A problem description that cannot be read or is inconsistent.
#[derive(Debug, Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// File.
        path: PathBuf,
        /// OS error.
        source: std::io::Error,
    },
    /// Malformed or mistyped JSON (the message has line, column and key).
    #[error("{path}: invalid JSON model: {message}")]
    Json {
        /// File.
        path: PathBuf,
        /// serde_json's message.
        message: String,
    },
    /// Malformed or mistyped TOML (the message has line, column and key).
    #[error("{path}: invalid problem file: {message}")]
    Toml {
        /// File.
        path: PathBuf,
        /// toml's message.
        message: String,
    },
    /// A value out of range, with the key that holds it.
    #[error("{key}: {reason}")]
    Invalid {
        /// Dotted key path, e.g. `bars[3].k`.
        key: String,
        /// Why.
        reason: String,
    },
    /// A value out of its range; the message names the key, the value and the range.
    #[error("{0}")]
    OutOfRange(String),
    /// Bad friction input of the gait model `friction`.
    #[error(transparent)]
    Friction(#[from] crate::robot::FrictionSpecError),
    /// The model built from the description is malformed.
    #[error("invalid model: {0}")]
    Model(#[from] ModelError),
    /// A support is malformed.
    #[error("{key}: {source}")]
    Support {
        /// Key of the support.
        key: String,
        /// Reason.
        source: SupportError,
    },
}

impl SceneError {
    /// An `Invalid` error.
    pub fn invalid(key: impl Into<String>, reason: impl Into<String>) -> Self {
        SceneError::Invalid { key: key.into(), reason: reason.into() }
    }
}
