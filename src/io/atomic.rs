//! One atomic writer for every output file: the text goes to
//! `<path>.partial`, which is flushed, synced and renamed into place on
//! commit, so no half-written file ever appears under the final name.

use crate::ErrorClass;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A file that cannot be created, written, synced or renamed.
#[derive(Debug, thiserror::Error)]
#[error("cannot write `{}`: {source}", path.display())]
pub struct WriteError {
    /// The file concerned.
    pub path: PathBuf,
    /// The step that failed.
    pub stage: WriteStage,
    /// What the operating system said.
    #[source]
    pub source: std::io::Error,
}

/// The step of writing a file that failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WriteStage {
    /// Creating (or reopening) it, before anything is written: the place
    /// cannot be written.
    Create,
    /// Writing to it.
    Write,
    /// Flushing, syncing or renaming it into place.
    Commit,
}

/// Bad input when the file cannot be created (a place the caller named);
/// a failed run when writing or committing fails later.
impl ErrorClass for WriteError {
    fn is_input(&self) -> bool {
        self.stage == WriteStage::Create
    }
}

/// A file written under `<path>.partial` and renamed into place on
/// [`AtomicFile::commit`]; dropped uncommitted, it removes the partial file.
pub struct AtomicFile {
    path: PathBuf,
    partial: PathBuf,
    out: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Creates `<path>.partial` (fails at once if the place is unwritable).
    pub fn create(path: &Path) -> Result<AtomicFile, WriteError> {
        let partial = partial_path(path);
        let file = File::create(&partial).map_err(|source| WriteError {
            path: path.to_owned(),
            stage: WriteStage::Create,
            source,
        })?;
        Ok(AtomicFile {
            path: path.to_owned(),
            partial,
            out: Some(BufWriter::new(file)),
        })
    }

    /// Reopens `<path>.partial` left by an interrupted run, cut to its
    /// first `keep` bytes, for appending.
    pub fn reopen(path: &Path, keep: u64) -> Result<AtomicFile, WriteError> {
        let partial = partial_path(path);
        let io = |source| WriteError {
            path: partial.clone(),
            stage: WriteStage::Create,
            source,
        };
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(&partial)
            .map_err(io)?;
        file.set_len(keep).map_err(io)?;
        Ok(AtomicFile {
            path: path.to_owned(),
            partial,
            out: Some(BufWriter::new(file)),
        })
    }

    /// Flushes what was written so far to the partial file.
    pub fn flush(&mut self) -> Result<(), WriteError> {
        match self.out.as_mut() {
            Some(w) => w.flush().map_err(|source| WriteError {
                path: self.partial.clone(),
                stage: WriteStage::Write,
                source,
            }),
            None => Ok(()),
        }
    }

    /// Leaves the partial file in place when dropped (an interrupted run
    /// that can be resumed).
    pub fn keep_partial(mut self) -> Result<(), WriteError> {
        self.flush()?;
        self.out = None;
        Ok(())
    }

    /// Appends one line.
    pub fn line(&mut self, text: &str) -> Result<(), WriteError> {
        let io = |source| WriteError {
            path: self.partial.clone(),
            stage: WriteStage::Write,
            source,
        };
        match self.out.as_mut() {
            Some(w) => w
                .write_all(text.as_bytes())
                .and_then(|()| w.write_all(b"\n"))
                .map_err(io),
            None => Ok(()),
        }
    }

    /// Flushes, syncs and renames the file into place.
    pub fn commit(mut self) -> Result<(), WriteError> {
        let io = |path: &Path, source| WriteError {
            path: path.to_owned(),
            stage: WriteStage::Commit,
            source,
        };
        if let Some(w) = self.out.take() {
            let file = w
                .into_inner()
                .map_err(|e| io(&self.partial, e.into_error()))?;
            file.sync_all().map_err(|e| io(&self.partial, e))?;
        }
        std::fs::rename(&self.partial, &self.path).map_err(|e| io(&self.path, e))
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.out.is_some() {
            self.out = None;
            let _ = std::fs::remove_file(&self.partial);
        }
    }
}

/// `<out>.partial`.
pub fn partial_path(out: &Path) -> PathBuf {
    let mut p = out.as_os_str().to_owned();
    p.push(".partial");
    PathBuf::from(p)
}

/// Bytes written through [`Write`] go to the partial file, as [`AtomicFile::line`]'s do.
impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self.out.as_mut() {
            Some(w) => w.write(buf),
            None => Ok(buf.len()),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match self.out.as_mut() {
            Some(w) => w.flush(),
            None => Ok(()),
        }
    }
}
