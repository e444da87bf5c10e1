//! Reading input files with a bound: every file the tool reads goes
//! through [`open`] or [`read_to_string`] with the [`InputKind`] it is,
//! and is refused, with an [`std::io::Error`] that says the limit, when it
//! holds more than its kind may:
//!
//! | kind | at most | longest line |
//! |---|---|---|
//! | gain table CSV (also a shard, a partial table) | 1 GiB | 1 MiB |
//! | sidecar JSON, a table run's journal | 1 GiB | — |
//! | parameter TOML | 1 MiB | — |
//! | step log CSV | 256 MiB | 1 MiB |
//!
//! A table of the largest grid made without `--force` (a million cells,
//! about 250 bytes a row) is a quarter of its limit; a parameter file is a
//! few kilobytes. A regular file larger than its limit is refused before a
//! byte is read (so a sparse file of any size is refused at once); a pipe
//! is read through `Read::take(limit + 1)`, so one that never ends stops
//! at the limit, and a line longer than its kind's longest (e.g. a stream
//! of zeros with no newline) is refused as soon as it is. Files that are
//! neither regular files nor pipes — directories, devices such as
//! `/dev/zero` or a terminal, sockets — are refused before reading.
//!
//! The error's kind is [`std::io::ErrorKind::FileTooLarge`] for a file over
//! its limit and [`std::io::ErrorKind::InvalidInput`] for one that is not a
//! file; its message is a phrase that follows "cannot read FILE: ".

use std::io::{self, Read};
use std::path::Path;

/// One mebibyte.
const MIB: u64 = 1 << 20;

/// What an input file is, which sets the most it may hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputKind {
    /// A gain table's CSV (a table, a share of one, a partial run).
    GainTable,
    /// A table's JSON sidecar.
    Sidecar,
    /// A table run's journal (JSON lines).
    Journal,
    /// A parameter file (TOML).
    Params,
    /// A step log (CSV) for `identify`.
    StepLog,
    /// A robustness map's CSV (a partial basin run, resumed).
    Basin,
    /// A table writer's lock file (its holder's process id and output).
    Lock,
}

impl InputKind {
    /// The most bytes a file of this kind may hold.
    pub const fn max_bytes(self) -> u64 {
        match self {
            InputKind::GainTable | InputKind::Sidecar | InputKind::Journal | InputKind::Basin => {
                1024 * MIB
            }
            InputKind::Params => MIB,
            InputKind::Lock => 64 * 1024,
            InputKind::StepLog => 256 * MIB,
        }
    }

    /// The longest line (bytes, without its newline) a file of this kind
    /// may hold, if its lines are bounded.
    pub const fn max_line(self) -> Option<u64> {
        match self {
            InputKind::GainTable | InputKind::StepLog | InputKind::Basin => Some(MIB),
            InputKind::Sidecar | InputKind::Journal | InputKind::Params | InputKind::Lock => None,
        }
    }

    /// The kind in words, as a message names it.
    pub const fn name(self) -> &'static str {
        match self {
            InputKind::GainTable => "a gain table",
            InputKind::Sidecar => "a sidecar",
            InputKind::Journal => "a journal",
            InputKind::Params => "a parameter file",
            InputKind::Lock => "a lock file",
            InputKind::StepLog => "a step log",
            InputKind::Basin => "a basin",
        }
    }
}

/// A size in the units a message gives it in (`1 GiB`, `256 MiB`,
/// `1 MiB`, or bytes).
fn size(bytes: u64) -> String {
    if bytes >= 1024 * MIB && bytes.is_multiple_of(1024 * MIB) {
        format!("{} GiB", bytes / (1024 * MIB))
    } else if bytes >= MIB && bytes.is_multiple_of(MIB) {
        format!("{} MiB", bytes / MIB)
    } else {
        format!("{bytes} bytes")
    }
}

/// The error of a file over its kind's limit.
fn too_large(kind: InputKind) -> io::Error {
    io::Error::new(
        io::ErrorKind::FileTooLarge,
        format!(
            "it holds more than {}, the most {} may hold",
            size(kind.max_bytes()),
            kind.name()
        ),
    )
}

/// The error of a line over its kind's longest.
fn line_too_long(kind: InputKind, line: u64) -> io::Error {
    let max = kind.max_line().unwrap_or(u64::MAX);
    io::Error::new(
        io::ErrorKind::FileTooLarge,
        format!(
            "line {line} is longer than {}, the longest a line of {} may be",
            size(max),
            kind.name()
        ),
    )
}

/// A reader of one input file that fails, instead of reading on, past its
/// kind's limits.
#[derive(Debug)]
pub struct Bounded<R> {
    inner: io::Take<R>,
    kind: InputKind,
    /// Bytes read so far.
    read: u64,
    /// 1-based number of the line being read.
    line: u64,
    /// Bytes of the current line so far.
    line_len: u64,
}

impl<R: Read> Bounded<R> {
    /// `inner` read as a file of `kind`.
    pub fn new(inner: R, kind: InputKind) -> Bounded<R> {
        Bounded {
            inner: inner.take(kind.max_bytes() + 1),
            kind,
            read: 0,
            line: 1,
            line_len: 0,
        }
    }
}

impl<R: Read> Read for Bounded<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.read += n as u64;
        if self.read > self.kind.max_bytes() {
            return Err(too_large(self.kind));
        }
        if let Some(max) = self.kind.max_line() {
            for &b in &buf[..n] {
                if b == b'\n' {
                    self.line += 1;
                    self.line_len = 0;
                } else {
                    self.line_len += 1;
                    if self.line_len > max {
                        return Err(line_too_long(self.kind, self.line));
                    }
                }
            }
        }
        Ok(n)
    }
}

/// Opens `path` as an input of `kind`: refused if it is not a regular file
/// or a pipe, or is a regular file larger than the kind's limit; read
/// through a [`Bounded`] reader otherwise.
pub fn open(path: &Path, kind: InputKind) -> io::Result<Bounded<std::fs::File>> {
    let file = std::fs::File::open(path)?;
    let meta = file.metadata()?;
    let ty = meta.file_type();
    if ty.is_file() {
        if meta.len() > kind.max_bytes() {
            return Err(too_large(kind));
        }
    } else if !is_pipe(&ty) {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "it is {}, not a file: give the path of {}",
                not_a_file(&ty),
                kind.name()
            ),
        ));
    }
    Ok(Bounded::new(file, kind))
}

/// Reads the whole of `path`, an input of `kind` ([`open`]), as UTF-8 text.
pub fn read_to_string(path: &Path, kind: InputKind) -> io::Result<String> {
    let mut text = String::new();
    open(path, kind)?.read_to_string(&mut text)?;
    Ok(text)
}

/// Reads the whole of `path`, an input of `kind` ([`open`]), as bytes.
pub fn read(path: &Path, kind: InputKind) -> io::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    open(path, kind)?.read_to_end(&mut bytes)?;
    Ok(bytes)
}

#[cfg(unix)]
fn is_pipe(ty: &std::fs::FileType) -> bool {
    use std::os::unix::fs::FileTypeExt;
    ty.is_fifo()
}

#[cfg(not(unix))]
fn is_pipe(_: &std::fs::FileType) -> bool {
    false
}

/// What a file that is not a regular file or a pipe is, in words.
fn not_a_file(ty: &std::fs::FileType) -> &'static str {
    if ty.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if ty.is_char_device() {
            return "a character device";
        }
        if ty.is_block_device() {
            return "a block device";
        }
        if ty.is_socket() {
            return "a socket";
        }
    }
    "not a regular file"
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read_all(bytes: &[u8], kind: InputKind) -> io::Result<Vec<u8>> {
        let mut out = Vec::new();
        Bounded::new(bytes, kind).read_to_end(&mut out)?;
        Ok(out)
    }

    #[test]
    fn a_reader_stops_one_byte_past_the_limit_and_names_it() {
        let limit = InputKind::Params.max_bytes() as usize;
        let ok = vec![b'\n'; limit];
        assert_eq!(read_all(&ok, InputKind::Params).unwrap().len(), limit);
        let over = vec![b'\n'; limit + 1];
        let e = read_all(&over, InputKind::Params).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::FileTooLarge);
        assert_eq!(
            e.to_string(),
            "it holds more than 1 MiB, the most a parameter file may hold"
        );
        // An endless stream is read only to the limit.
        let mut endless = Bounded::new(io::repeat(b'\n'), InputKind::Params);
        let e = io::copy(&mut endless, &mut io::sink()).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::FileTooLarge);
    }

    #[test]
    fn a_line_longer_than_its_kind_allows_is_refused_by_number() {
        let max = InputKind::StepLog.max_line().unwrap() as usize;
        let mut text = b"xd_k,u_k,xd_next\n".to_vec();
        text.extend(std::iter::repeat_n(b'0', max));
        text.push(b'\n');
        assert!(read_all(&text, InputKind::StepLog).is_ok());
        text.extend(std::iter::repeat_n(b'0', max + 1));
        let e = read_all(&text, InputKind::StepLog).unwrap_err();
        assert_eq!(
            e.to_string(),
            "line 3 is longer than 1 MiB, the longest a line of a step log may be"
        );
        // Zeros without end stop at the first line's limit.
        let mut zeros = Bounded::new(io::repeat(0), InputKind::GainTable);
        let e = io::copy(&mut zeros, &mut io::sink()).unwrap_err();
        assert!(
            e.to_string().starts_with("line 1 is longer than 1 MiB"),
            "{e}"
        );
    }

    #[test]
    fn sizes_read_in_their_unit() {
        assert_eq!(size(1024 * MIB), "1 GiB");
        assert_eq!(size(256 * MIB), "256 MiB");
        assert_eq!(size(1000), "1000 bytes");
    }

    #[cfg(unix)]
    #[test]
    fn devices_and_directories_are_refused_before_reading() {
        let e = open(Path::new("/dev/zero"), InputKind::GainTable).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
        assert_eq!(
            e.to_string(),
            "it is a character device, not a file: give the path of a gain table"
        );
        let e = read_to_string(&std::env::temp_dir(), InputKind::Params).unwrap_err();
        assert!(e.to_string().starts_with("it is a directory"), "{e}");
    }
}
