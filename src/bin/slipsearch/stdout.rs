//! Writing to standard output, quietly stopping when its reader has gone.

use crate::failure::Failure;

/// Writes `text` to standard output without panicking when it is closed or
/// full.
pub(crate) fn emit(text: &str) -> Result<(), Failure> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::BrokenPipe => Failure::BrokenPipe,
            _ => Failure::Solve(format!("cannot write to standard output: {e}")),
        })
}

/// Writes `value` to standard output as pretty-printed JSON and a newline.
pub(crate) fn print_json<T: serde::Serialize>(value: &T) -> Result<(), Failure> {
    let text = serde_json::to_string_pretty(value)
        .map_err(|e| Failure::Solve(format!("cannot write JSON: {e}")))?;
    emit(&text)?;
    emit("\n")
}
