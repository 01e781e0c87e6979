//! [`ChildProcess`]: a program behind a pipe, spoken to one request at a time, that can
//! neither hang mclab nor outlive it.
//!
//! The child runs as `sh -c CMD` in a process group of its own. A writer thread feeds its
//! stdin (a child that stops reading blocks that thread, not mclab), a reader thread turns
//! its stdout into lines on a channel that mclab reads with a deadline (`recv_timeout`), and
//! a third thread keeps its last line of stderr for error messages. Dropping the value
//! closes stdin, kills the whole process group (so `sh`'s own children go too) and reaps
//! the child.

use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Command, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, channel};
use std::sync::{Arc, Mutex};
use std::thread;
use std::time::{Duration, Instant};

/// The longest line of the child's output read (longer lines are an error, not a memory
/// hazard).
pub const MAX_LINE: usize = 1 << 16;

/// What went wrong talking to the child (each renders as one line; the caller appends the
/// child's last stderr line).
#[derive(Debug, Clone, PartialEq)]
pub enum ChildError {
    /// `sh` could not be started.
    Spawn(String),
    /// The child closed its stdout (exited) before answering in full.
    Exited {
        /// Lines of the answer received before.
        received: usize,
        /// Lines expected.
        expected: usize,
    },
    /// No complete answer within the timeout.
    Timeout {
        /// The timeout, seconds.
        seconds: f64,
        /// Lines of the answer received before.
        received: usize,
        /// Lines expected.
        expected: usize,
    },
    /// A line longer than [`MAX_LINE`] bytes.
    LineTooLong,
    /// A line before any request was made, or after an answer was complete.
    ExtraLine(String),
}

impl std::fmt::Display for ChildError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ChildError::Spawn(e) => write!(f, "cannot start the child through sh -c ({e})"),
            ChildError::Exited { received, expected } => write!(
                f,
                "the child exited (closed its stdout) after {received} of {expected} answer lines"
            ),
            ChildError::Timeout {
                seconds,
                received,
                expected,
            } => write!(
                f,
                "the child did not answer within --timeout {seconds} s ({received} of {expected} lines)"
            ),
            ChildError::LineTooLong => {
                write!(f, "the child printed a line longer than {MAX_LINE} bytes")
            }
            ChildError::ExtraLine(s) => {
                let s: String = s.chars().filter(|c| !c.is_control()).take(80).collect();
                write!(f, "the child printed more lines than asked for ('{s}')")
            }
        }
    }
}

/// The longest [`ChildProcess::finish`] waits for the child to close its stdout.
pub const FINISH_WAIT: Duration = Duration::from_secs(2);

enum Line {
    Text(String),
    TooLong,
}

/// A running child with line-oriented, deadline-bounded I/O.
pub struct ChildProcess {
    child: std::process::Child,
    to_stdin: Option<Sender<Vec<u8>>>,
    lines: Receiver<Line>,
    last_stderr: Arc<Mutex<String>>,
    timeout: Duration,
    /// The child's entry in mclab's registry of children (ended on SIGINT/SIGTERM).
    registered: Option<crate::output::children::Guard>,
}

impl ChildProcess {
    /// Starts `sh -c cmd`; each request's answer must complete within `timeout`.
    pub fn spawn(cmd: &str, timeout: Duration) -> Result<ChildProcess, ChildError> {
        let mut command = Command::new("sh");
        command
            .arg("-c")
            .arg(cmd)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        #[cfg(unix)]
        {
            use std::os::unix::process::CommandExt;
            command.process_group(0);
        }
        let (mut child, guard) = crate::output::children::spawn(&mut command, true)
            .map_err(|e| ChildError::Spawn(e.to_string()))?;
        let mut stdin = child.stdin.take().expect("piped stdin");
        let stdout = child.stdout.take().expect("piped stdout");
        let stderr = child.stderr.take().expect("piped stderr");
        let (to_stdin, payloads) = channel::<Vec<u8>>();
        thread::spawn(move || {
            for p in payloads {
                if stdin.write_all(&p).and_then(|_| stdin.flush()).is_err() {
                    break;
                }
            }
            // Dropping stdin here closes the child's input.
        });
        let (send_line, lines) = channel::<Line>();
        thread::spawn(move || read_lines(stdout, send_line));
        let last_stderr = Arc::new(Mutex::new(String::new()));
        let keep = Arc::clone(&last_stderr);
        thread::spawn(move || {
            let mut r = BufReader::new(stderr);
            let mut buf = Vec::new();
            loop {
                buf.clear();
                match r.by_ref().take(MAX_LINE as u64).read_until(b'\n', &mut buf) {
                    Ok(0) | Err(_) => break,
                    Ok(_) => {
                        let line = String::from_utf8_lossy(&buf).trim().to_string();
                        if !line.is_empty() {
                            *keep.lock().unwrap_or_else(|e| e.into_inner()) = line;
                        }
                    }
                }
            }
        });
        Ok(ChildProcess {
            child,
            to_stdin: Some(to_stdin),
            lines,
            last_stderr,
            timeout,
            registered: Some(guard),
        })
    }

    /// The child's last non-empty line of stderr so far (empty if none).
    pub fn last_stderr(&self) -> String {
        // The stderr thread may still be reading what the child wrote just before it
        // failed: give it a moment.
        thread::sleep(Duration::from_millis(50));
        self.last_stderr
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }

    /// Sends `payload` and collects `expected` lines of answer within the timeout. A line
    /// already waiting (left over from an earlier answer with too many lines) is an error.
    pub fn request(
        &mut self,
        payload: Vec<u8>,
        expected: usize,
    ) -> Result<Vec<String>, ChildError> {
        if let Ok(Line::Text(s)) = self.lines.try_recv() {
            return Err(ChildError::ExtraLine(s));
        }
        if let Some(tx) = &self.to_stdin {
            // A closed channel means the writer saw the child stop reading; the answer's
            // absence reports it.
            let _ = tx.send(payload);
        }
        let deadline = Instant::now() + self.timeout;
        let mut out = Vec::with_capacity(expected);
        while out.len() < expected {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(Line::Text(s)) => out.push(s),
                Ok(Line::TooLong) => return Err(ChildError::LineTooLong),
                Err(RecvTimeoutError::Timeout) => {
                    return Err(ChildError::Timeout {
                        seconds: self.timeout.as_secs_f64(),
                        received: out.len(),
                        expected,
                    });
                }
                Err(RecvTimeoutError::Disconnected) => {
                    return Err(ChildError::Exited {
                        received: out.len(),
                        expected,
                    });
                }
            }
        }
        Ok(out)
    }

    /// Closes the child's stdin and waits (up to the timeout, at most [`FINISH_WAIT`]) for
    /// its stdout to close: `Ok(lines)` with any lines it printed after its last answer. A
    /// child still running then is not an error (its answers are all in); dropping the
    /// value kills it.
    pub fn finish(&mut self) -> Result<Vec<String>, ChildError> {
        self.to_stdin = None;
        let deadline = Instant::now() + self.timeout.min(FINISH_WAIT);
        let mut extra = Vec::new();
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(Line::Text(s)) => extra.push(s),
                Ok(Line::TooLong) => return Err(ChildError::LineTooLong),
                Err(RecvTimeoutError::Disconnected | RecvTimeoutError::Timeout) => {
                    return Ok(extra);
                }
            }
        }
    }
}

impl Drop for ChildProcess {
    fn drop(&mut self) {
        self.to_stdin = None;
        // The child leads its own process group (`process_group(0)`: pgid = its pid), so
        // killing the group ends it and every process it started (`sh -c CMD` runs CMD as
        // a grandchild). The child is not yet reaped, so the group id is still its own.
        let pid = rustix::process::Pid::from_child(&self.child);
        let _ = rustix::process::kill_process_group(pid, rustix::process::Signal::KILL);
        let _ = self.child.kill();
        crate::output::children::wait_unreaped(&self.child);
        self.registered = None;
        let _ = self.child.wait();
    }
}

/// Reads `stdout` into lines (without the line end, lossily decoded) until EOF.
fn read_lines(stdout: impl Read, send: Sender<Line>) {
    let mut r = BufReader::with_capacity(1 << 16, stdout);
    let mut buf = Vec::new();
    loop {
        buf.clear();
        match r
            .by_ref()
            .take(MAX_LINE as u64 + 1)
            .read_until(b'\n', &mut buf)
        {
            Ok(0) | Err(_) => return,
            Ok(_) => {
                if buf.len() > MAX_LINE && buf.last() != Some(&b'\n') {
                    let _ = send.send(Line::TooLong);
                    return;
                }
                while matches!(buf.last(), Some(b'\n' | b'\r')) {
                    buf.pop();
                }
                // Valid UTF-8 (what children print) is checked by the fast validator;
                // anything else is decoded lossily, which gives the same string for it.
                let line = match std::str::from_utf8(&buf) {
                    Ok(s) => s.to_owned(),
                    Err(_) => String::from_utf8_lossy(&buf).into_owned(),
                };
                if send.send(Line::Text(line)).is_err() {
                    return;
                }
            }
        }
    }
}
