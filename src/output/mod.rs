//! Writing results: files appear whole (written to a temporary file, then renamed), CSV
//! tables, and plots (SVG and PNG).

mod legend;
pub mod plot;
pub mod png;
pub mod raster;
mod rich;
pub mod surface;
pub mod table;
pub mod view3d;

use std::io::Write;
use std::path::{Path, PathBuf};

/// Why a plot could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("cannot create {}: {source}", .path.display())]
    /// The plot's directory could not be made.
    Dir {
        /// The directory.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The drawing backend failed (its message).
    #[error("cannot draw a plot: {0}")]
    Draw(String),
}

impl PlotError {
    /// The directory a plot goes into, created.
    pub(crate) fn create_parent(base: &Path) -> Result<(), PlotError> {
        match base.parent() {
            Some(dir) => std::fs::create_dir_all(dir).map_err(|source| PlotError::Dir {
                path: dir.to_path_buf(),
                source,
            }),
            None => Ok(()),
        }
    }
}

/// `base` with `.ext` appended (not `with_extension`, which would cut a name such as
/// `rho_0.1` at its dot).
pub fn with_suffix(base: &Path, ext: &str) -> std::path::PathBuf {
    let mut p = base.as_os_str().to_owned();
    p.push(format!(".{ext}"));
    p.into()
}

/// Write `bytes` to `path` atomically: a temporary file in the same directory, then a rename,
/// so an interrupted run never leaves a half-written file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

/// A CSV table built in memory.
#[derive(Clone, Debug, Default)]
pub struct Csv {
    text: String,
}

impl Csv {
    /// A table with these column names.
    pub fn new(header: &[&str]) -> Self {
        Self {
            text: header.join(",") + "\n",
        }
    }

    /// Append a row of already formatted fields (quoted if they contain a comma).
    pub fn row(&mut self, fields: &[String]) {
        let quoted: Vec<String> = fields
            .iter()
            .map(|f| {
                if f.contains(',') || f.contains('"') {
                    format!("\"{}\"", f.replace('"', "\"\""))
                } else {
                    f.clone()
                }
            })
            .collect();
        self.text.push_str(&quoted.join(","));
        self.text.push('\n');
    }

    /// Write it atomically to `path`.
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        write_atomic(path, self.text.as_bytes())
    }
}

/// Significant digits of every number converted or printed for reading: beyond 12 a unit
/// conversion's rounding (≈ 1e-15) shows (0.02 mN/m entered would read back as
/// 0.019999999999992624), and no discretisation here is that accurate.
pub const SIGNIFICANT_DIGITS: usize = 12;

/// `v` rounded to [`SIGNIFICANT_DIGITS`] significant digits (non-finite values unchanged).
pub fn significant(v: f64) -> f64 {
    match v.is_finite() {
        true => format!("{v:.*e}", SIGNIFICANT_DIGITS - 1)
            .parse()
            .unwrap_or(v),
        false => v,
    }
}

/// `v` for reading: rounded to [`SIGNIFICANT_DIGITS`] and in its shortest form (`0.1`,
/// `4`, `1e-300`; never hundreds of digits).
pub fn short(v: f64) -> String {
    let r = significant(v);
    match r.abs() >= 1e-4 && r.abs() < 1e15 || r == 0.0 {
        true => format!("{r}"),
        false => format!("{r:e}"),
    }
}

/// A number for a label on a plot: as it prints, with a true minus sign (−, not a hyphen).
pub fn signed(v: f64) -> String {
    v.to_string().replace('-', "−")
}

/// A number for a CSV field: the shortest form that reads back as the same number (with an
/// exponent for very small and very large magnitudes), empty when absent or not finite.
pub fn num(v: Option<f64>) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:?}"),
        _ => String::new(),
    }
}
