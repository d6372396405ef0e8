//! Errors a user can cause, each naming what was wrong where.

use std::path::PathBuf;

/// A problem with a config file or command-line input: names the source (file or `command
/// line`), the key, the value if there was one, and what is wrong with it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{source_name}: {}{reason}", key_value(.key, .value))]
pub struct InputError {
    /// The file, or "command line".
    pub source_name: String,
    /// Dotted key (`model.rho`) or flag (`--rho`); empty when the whole input is at fault.
    pub key: String,
    pub value: Option<String>,
    pub reason: String,
}

fn key_value(key: &str, value: &Option<String>) -> String {
    match (key.is_empty(), value) {
        (true, _) => String::new(),
        (false, Some(v)) => format!("key `{key}` = {v}: "),
        (false, None) => format!("key `{key}`: "),
    }
}

impl InputError {
    pub fn new(
        source_name: impl Into<String>,
        key: impl Into<String>,
        value: Option<String>,
        reason: impl Into<String>,
    ) -> Self {
        let key = key.into();
        let reason = reason.into();
        Self {
            source_name: source_name.into(),
            value: if key.is_empty() { None } else { value },
            key,
            reason,
        }
    }

    pub fn file(path: &std::path::Path) -> String {
        PathBuf::from(path).display().to_string()
    }
}

/// Anything that stops a run.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    Input(#[from] InputError),
    #[error("{0}")]
    Unavailable(String),
    #[error("{context}: {source}")]
    Io {
        context: String,
        #[source]
        source: std::io::Error,
    },
}

impl Error {
    /// An I/O error with what was being done.
    pub fn io(context: impl Into<String>, source: std::io::Error) -> Self {
        Error::Io {
            context: context.into(),
            source,
        }
    }
}
