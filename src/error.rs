//! The library's error type: every message names the field and the value.

use std::fmt::Display;

/// New variants may come: match with a `_` arm.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    #[error("invalid {field} = {value}: {reason}")]
    Invalid {
        field: String,
        value: String,
        reason: String,
    },
    #[error("{path}: {message}")]
    File { path: String, message: String },
    #[error("no GPU adapter: {0}")]
    NoAdapter(String),
    #[error("GPU: {0}")]
    Gpu(String),
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The state left its physical bounds; the run is refused, not reported.
    #[error(
        "the rod's state diverged at t = {at_s:.4} s (non-finite, or the wall penetrated past {} yields): {cause}",
        crate::observe::DIVERGENCE_YIELD_MULTIPLE
    )]
    Diverged { at_s: f64, cause: String },
    /// A run refused after it ran (its rods diverged): the message says what it left and
    /// what would accept it.
    #[error("{0}")]
    Refused(String),
    /// The run's observer asked it to stop; nothing it left is marked complete.
    #[error("cancelled: stopped, no result written")]
    Cancelled,
}

impl Error {
    pub fn invalid(field: &str, value: impl Display, reason: &str) -> Self {
        Error::Invalid {
            field: field.to_string(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }
    pub fn file(path: impl Display, message: impl Display) -> Self {
        Error::File {
            path: path.to_string(),
            message: message.to_string(),
        }
    }
}

pub type Result<T, E = Error> = std::result::Result<T, E>;

/// A TOML error's first line with the line and column it points at (1-based), where it has
/// a place.
pub fn located(text: &str, e: &toml::de::Error) -> String {
    let message = e.message().lines().next().unwrap_or("malformed TOML");
    match e.span() {
        Some(span) => {
            let (line, column) = line_column(text, span.start);
            format!("line {line}, column {column}: {message}")
        }
        None => message.to_string(),
    }
}

/// The 1-based line and column (in characters) of byte `offset` of `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut end = offset.min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let before = &text[..end];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}
