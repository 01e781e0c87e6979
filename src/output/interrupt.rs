//! Whether the process has been interrupted by a signal, and the gate that keeps steps
//! which create things (folders, child processes, a folder swap) from running once it has.
//!
//! The steps run inside [`while_running`], under the read side of one lock; the signal
//! thread of [`super::temps`] takes the write side to mark the process as interrupted
//! ([`close`]), so it waits for a step that has started, and every step after that is
//! refused with [`io::ErrorKind::Interrupted`]. A folder swap is therefore never cut in
//! half, a child process is either registered for ending or never started, and a
//! temporary folder that the signal thread removes is not created again.

use std::io;
use std::path::Path;
use std::sync::RwLock;
use std::sync::atomic::{AtomicBool, Ordering};

/// Held for reading by [`while_running`], for writing by the signal thread.
static GATE: RwLock<()> = RwLock::new(());

/// Set (under the write side of [`GATE`]) once a signal has been received.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Runs `step` unless the process has been interrupted, in which case it is not run and
/// the result is an [`io::ErrorKind::Interrupted`] error. The signal thread waits for a
/// step that has started to finish before it cleans up, so a step is never cut in half
/// (a folder swap is done whole) and nothing it creates escapes the clean-up.
pub fn while_running<T>(step: impl FnOnce() -> io::Result<T>) -> io::Result<T> {
    let _open = GATE.read().unwrap_or_else(|e| e.into_inner());
    if INTERRUPTED.load(Ordering::SeqCst) {
        return Err(io::Error::new(
            io::ErrorKind::Interrupted,
            "interrupted by a signal",
        ));
    }
    step()
}

/// `std::fs::create_dir_all` inside [`while_running`]: after a signal it creates nothing,
/// so a temporary folder the signal thread removed is not brought back.
pub fn create_dir_all(path: &Path) -> io::Result<()> {
    while_running(|| std::fs::create_dir_all(path))
}

/// `std::fs::write` inside [`while_running`]: after a signal it writes nothing, so a file
/// written by a thread of the run into a temporary folder cannot land there after the
/// signal thread began removing it.
pub fn write(path: &Path, contents: impl AsRef<[u8]>) -> io::Result<()> {
    while_running(|| std::fs::write(path, contents))
}

/// Whether a signal has been received (the signal thread is ending the process).
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// Waits for the signal thread to end the process by its signal: called by a thread that
/// finds the process interrupted, so that an error caused by the clean-up (a removed
/// folder) is not reported as the run's result and the exit status stays the signal's.
pub fn wait_for_signal_end() -> ! {
    loop {
        std::thread::park();
    }
}

/// Marks the process as interrupted, waiting for the steps in [`while_running`] to end.
pub(super) fn close() {
    let _closed = GATE.write().unwrap_or_else(|e| e.into_inner());
    INTERRUPTED.store(true, Ordering::SeqCst);
}
