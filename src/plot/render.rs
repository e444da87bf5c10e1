//! Rendering a figure: the output [`Format`], the embedded font, the SVG
//! and PNG backends and the atomic write of the result.

use super::chart::FAMILY;
use super::error::PlotError;
use crate::io::AtomicFile;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::io::Write;
use std::path::Path;
use std::sync::OnceLock;

/// The embedded font (DejaVu Sans 2.37, Debian `fonts-dejavu-core`).
static FONT: &[u8] = include_bytes!("../../data/DejaVuSans.ttf");

/// An output format, chosen by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `.svg`: an SVG document.
    Svg,
    /// `.png`: an 8-bit RGB PNG.
    Png,
}

impl Format {
    /// The format for `path`'s extension (case-insensitive), or
    /// [`PlotError::Format`].
    pub fn from_path(path: &Path) -> Result<Format, PlotError> {
        let ext = path.extension().map(|e| e.to_string_lossy().into_owned());
        match ext.as_deref().map(str::to_ascii_lowercase).as_deref() {
            Some("svg") => Ok(Format::Svg),
            Some("png") => Ok(Format::Png),
            _ => Err(PlotError::Format {
                path: path.to_owned(),
                extension: ext,
            }),
        }
    }
}

/// plotters' error for a backend.
pub(super) type DrawError<DB> = DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>;

/// A figure that draws itself on any backend.
pub(super) trait Figure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError<DB>>;
}

/// Registers the embedded font once; whether it parsed.
fn ensure_font() -> bool {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    *REGISTERED
        .get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok())
}

/// Renders `figure` (`size` in pixels; SVG user units) in memory in the
/// format of `path` and writes it atomically.
pub(super) fn render<F: Figure>(
    figure: &F,
    size: (u32, u32),
    path: &Path,
) -> Result<(), PlotError> {
    let format = Format::from_path(path)?;
    if !ensure_font() {
        return Err(PlotError::Font {
            path: path.to_owned(),
        });
    }
    let draw_err = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.to_owned(),
        message: e.to_string(),
    };
    let bytes = match format {
        Format::Svg => {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
                figure.draw(&root).map_err(|e| draw_err(&e))?;
                root.present().map_err(|e| draw_err(&e))?;
            }
            svg.into_bytes()
        }
        Format::Png => {
            let (w, h) = (size.0 as usize, size.1 as usize);
            let mut rgb = vec![0u8; w * h * 3];
            {
                let backend = BitMapBackend::<plotters::backend::RGBPixel>::with_buffer_and_format(
                    &mut rgb, size,
                )
                .map_err(|e| draw_err(&e))?;
                let root = backend.into_drawing_area();
                figure.draw(&root).map_err(|e| draw_err(&e))?;
                root.present().map_err(|e| draw_err(&e))?;
            }
            encode_png(&rgb, size).map_err(|e| PlotError::Encode {
                path: path.to_owned(),
                message: e.to_string(),
            })?
        }
    };
    write(path, &bytes)
}

/// An 8-bit RGB PNG of `rgb` (row-major, 3 bytes a pixel).
fn encode_png(rgb: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>, png::EncodingError> {
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, w, h);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(rgb)?;
        writer.finish()?;
    }
    Ok(out)
}

/// Writes `bytes` through an [`AtomicFile`] (`<path>.partial`, synced and
/// renamed onto `path`). On any failure the partial file is removed and the
/// error names `path`.
fn write(path: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    let io = |source| PlotError::Io {
        path: path.to_owned(),
        source,
    };
    let mut file = AtomicFile::create(path).map_err(|e| io(e.source))?;
    // Dropped uncommitted on a failed write, the file removes its partial.
    file.write_all(bytes).map_err(io)?;
    file.commit().map_err(|e| {
        // A failed sync or rename leaves the partial file: best effort, as
        // it may be gone already.
        let _ = std::fs::remove_file(crate::io::atomic::partial_path(path));
        io(e.source)
    })
}
