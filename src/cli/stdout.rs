//! Standard output of the subcommands, and what happens when it cannot be written.
//!
//! - **A closed pipe** (`mclab list --json | head -c 10`): the reader wants no more, as
//!   with `ls | head`. The rest of the output is dropped quietly and the command ends with
//!   the exit code it would have had (0, or 1 for a failed verdict); nothing is printed on
//!   stderr. Rust ignores SIGPIPE, so the write returns `EPIPE` ([`io::ErrorKind::BrokenPipe`])
//!   instead of killing the process, which lets files being written still be completed or
//!   removed.
//! - **Any other write error** (`> /dev/full`: `ENOSPC`; an I/O error): one line on stderr,
//!   `mclab: stdout: cannot write (…)`, exit 2 — never a panic, and never exit 1, which
//!   is the verdict's.
//!
//! `outln!` (defined in `cli/mod.rs`, for the subcommand files) is `println!` with that
//! behaviour; it returns from the enclosing function with the error.

use super::CliError;
use std::io::{self, Write};
use std::sync::atomic::{AtomicBool, Ordering};

static CLOSED: AtomicBool = AtomicBool::new(false);

/// Whether the reader of stdout has gone (a write failed with a closed pipe).
pub fn closed() -> bool {
    CLOSED.load(Ordering::Relaxed)
}

/// What a write to stdout ended with: a closed pipe is success (and closes stdout for the
/// rest of the run), any other error is exit 2 with one line.
pub fn outcome(result: io::Result<()>) -> Result<(), CliError> {
    match result {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => {
            CLOSED.store(true, Ordering::Relaxed);
            Ok(())
        }
        Err(e) => Err(CliError::Runtime(format!("stdout: cannot write ({e})"))),
    }
}

/// Writes `text` and a line break to stdout and flushes it (see the module doc).
pub fn line(text: std::fmt::Arguments<'_>) -> Result<(), CliError> {
    if closed() {
        return Ok(());
    }
    let mut out = io::stdout().lock();
    outcome(writeln!(out, "{text}").and_then(|()| out.flush()))
}

/// Writes `bytes` to stdout through `write` (a buffered writer), then flushes (see the
/// module doc).
pub fn with<F>(write: F) -> Result<(), CliError>
where
    F: FnOnce(&mut dyn Write) -> io::Result<()>,
{
    if closed() {
        return Ok(());
    }
    let mut out = io::BufWriter::new(io::stdout().lock());
    let result = write(&mut out).and_then(|()| out.flush());
    outcome(result)
}

/// Writes one line to stderr, ignoring failure (stderr is where failures are told; when it
/// cannot be written there is nowhere else, and a panic would only change the exit code).
pub fn error_line(text: &str) {
    let _ = writeln!(io::stderr().lock(), "{text}");
}
