//! CSV output through the `csv` crate's writer, so that every file quotes
//! and escapes its text fields by one rule (RFC 4180: a field is quoted only
//! when it needs to be, and a quote inside is doubled).
//!
//! Numbers are written in their shortest form that reads back exactly
//! ([`num`]); a missing number is an empty field ([`opt`]).

use super::atomic::{partial_path, AtomicFile, WriteError, WriteStage};
use std::path::{Path, PathBuf};

/// A CSV file written atomically: its records go to `<path>.partial`, which
/// [`CsvFile::commit`] syncs and renames into place.
pub struct CsvFile {
    path: PathBuf,
    writer: csv::Writer<AtomicFile>,
}

impl CsvFile {
    /// Creates `<path>.partial` and writes the header.
    pub fn create<I, T>(path: &Path, header: I) -> Result<CsvFile, WriteError>
    where
        I: IntoIterator<Item = T>,
        T: AsRef<[u8]>,
    {
        let mut file = CsvFile {
            path: path.to_owned(),
            writer: builder().from_writer(AtomicFile::create(path)?),
        };
        // The header is part of creating the file.
        file.record(header).map_err(|e| WriteError {
            stage: WriteStage::Create,
            ..e
        })?;
        Ok(file)
    }

    /// Appends one record.
    pub fn record<I, T>(&mut self, fields: I) -> Result<(), WriteError>
    where
        I: IntoIterator<Item = T>,
        T: AsRef<[u8]>,
    {
        self.writer
            .write_record(fields)
            .map_err(|e| write_error(&self.path, e))
    }

    /// Flushes, syncs and renames the file into place; should that fail,
    /// the partial file is removed (no CSV of this kind is resumed).
    pub fn commit(self) -> Result<(), WriteError> {
        let CsvFile { path, writer } = self;
        let done = match writer.into_inner() {
            Ok(file) => file.commit(),
            Err(e) => Err(WriteError {
                path: path.clone(),
                stage: WriteStage::Commit,
                source: std::io::Error::new(e.error().kind(), e.error().to_string()),
            }),
        };
        if done.is_err() {
            let _ = std::fs::remove_file(partial_path(&path));
        }
        done
    }
}

/// One record as a line of text without its line end, quoted as
/// [`CsvFile`] quotes it: for output streamed line by line.
pub fn line<I, T>(fields: I) -> String
where
    I: IntoIterator<Item = T>,
    T: AsRef<[u8]>,
{
    let mut w = builder().from_writer(Vec::new());
    // Writing to memory cannot fail, and every field is UTF-8 text.
    let _ = w.write_record(fields);
    let bytes = w.into_inner().unwrap_or_default();
    let mut text = String::from_utf8_lossy(&bytes).into_owned();
    if text.ends_with('\n') {
        text.pop();
    }
    text
}

/// A number in its shortest form that reads back to the same `f64`.
pub fn num(x: f64) -> String {
    format!("{x:?}")
}

/// A number, or an empty field for none.
pub fn opt(x: Option<f64>) -> String {
    x.map_or_else(String::new, num)
}

/// The one writer configuration: `\n` line ends, quoting only when needed.
fn builder() -> csv::WriterBuilder {
    let mut b = csv::WriterBuilder::new();
    b.terminator(csv::Terminator::Any(b'\n'))
        .quote_style(csv::QuoteStyle::Necessary);
    b
}

fn write_error(path: &Path, e: csv::Error) -> WriteError {
    // The writer's other kinds (UTF-8, field counts, serialisation) are
    // defects of ours; csv::Error says them as sentences.
    let text = e.to_string();
    let source = match e.into_kind() {
        csv::ErrorKind::Io(io) => io,
        _ => std::io::Error::other(text),
    };
    WriteError {
        path: path.to_owned(),
        stage: WriteStage::Write,
        source,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RFC 4180 quoting, checked against the rule itself: only fields with
    /// a comma, a quote or a line break are quoted, and quotes are doubled.
    #[test]
    fn quotes_only_what_needs_it() {
        assert_eq!(line(["a", "1.5", ""]), "a,1.5,");
        assert_eq!(line(["x, y", "say \"no\""]), "\"x, y\",\"say \"\"no\"\"\"");
        assert_eq!(num(0.1), "0.1");
        assert_eq!(num(1e-12), "1e-12");
        assert_eq!(opt(None), "");
    }

    /// A rename that fails (a folder appeared under the name) leaves no
    /// partial file behind.
    #[test]
    fn a_failed_commit_leaves_nothing() {
        let dir =
            std::env::temp_dir().join(format!("slipsearch-csv-commit-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("x.csv");
        let mut file = CsvFile::create(&path, ["a"]).unwrap();
        file.record(["1"]).unwrap();
        std::fs::create_dir(&path).unwrap();
        let e = file.commit().unwrap_err();
        assert_eq!(e.stage, WriteStage::Commit);
        assert!(!partial_path(&path).exists() && path.is_dir());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
