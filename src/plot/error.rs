//! [`PlotError`]: why a figure could not be made.

use crate::ErrorClass;
use std::path::{Path, PathBuf};

/// Why a figure could not be made. Every variant names the output path.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The extension is not `svg` or `png`.
    #[error(
        "cannot plot to {}: unsupported format {}; use .svg or .png",
        path.display(),
        match extension { Some(e) => format!("`.{e}`"), None => "(no extension)".to_string() }
    )]
    Format {
        path: PathBuf,
        /// The extension found, if any.
        extension: Option<String>,
    },
    /// Writing or renaming the file failed.
    #[error("cannot write plot {}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The embedded font could not be parsed (a build defect).
    #[error("cannot plot to {}: the embedded font DejaVuSans.ttf is invalid", path.display())]
    Font { path: PathBuf },
    /// plotters refused to draw.
    #[error("cannot plot to {}: drawing failed: {message}", path.display())]
    Draw { path: PathBuf, message: String },
    /// The PNG encoder failed.
    #[error("cannot plot to {}: PNG encoding failed: {message}", path.display())]
    Encode { path: PathBuf, message: String },
    /// An orbit figure needs at least one sample.
    #[error("cannot plot to {}: no samples", path.display())]
    NoSamples { path: PathBuf },
    /// A value to plot is NaN or infinite.
    #[error(
        "cannot plot to {}: {field}{} is not finite ({value:?})",
        path.display(),
        match index { Some(i) => format!(" of sample {i}"), None => String::new() }
    )]
    NonFinite {
        path: PathBuf,
        /// The sample, report or parameter field.
        field: &'static str,
        /// Index of the sample, `None` for a report or parameter field.
        index: Option<usize>,
        value: f64,
    },
}

/// A format or a file the caller named that cannot be written is input;
/// a figure that cannot be drawn or encoded, or values that cannot be
/// plotted, are not.
impl ErrorClass for PlotError {
    fn is_input(&self) -> bool {
        match self {
            PlotError::Format { .. } | PlotError::Io { .. } => true,
            PlotError::Font { .. }
            | PlotError::Draw { .. }
            | PlotError::Encode { .. }
            | PlotError::NoSamples { .. }
            | PlotError::NonFinite { .. } => false,
        }
    }
}

/// [`PlotError::NonFinite`] for the first of `fields` (name, value) that is
/// NaN or infinite; `index` is the sample they belong to, if any.
pub(super) fn check_finite(
    path: &Path,
    index: Option<usize>,
    fields: &[(&'static str, f64)],
) -> Result<(), PlotError> {
    match fields.iter().find(|(_, v)| !v.is_finite()) {
        Some(&(field, value)) => Err(PlotError::NonFinite {
            path: path.to_owned(),
            field,
            index,
            value,
        }),
        None => Ok(()),
    }
}
