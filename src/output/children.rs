//! The child processes mclab starts (the `mclab` subcommands an experiment runs, a user's
//! program behind a pipe), ended with mclab when it is interrupted.
//!
//! A signal sent to one process (`kill -TERM PID`) reaches that process only, not its
//! children; a report interrupted that way would otherwise leave its `mclab render`
//! children running, writing into a folder that is being removed. Every child started
//! here is registered from its start (inside [`interrupt::while_running`], so the signal
//! thread sees it or it is never started) until it has exited, and [`end_all`] sends it
//! SIGTERM (SIGKILL after [`GRACE`]). A registered child has not been reaped — the
//! registry forgets it before `wait` collects it — so its process id cannot belong to
//! another process when the signal is sent.

use super::interrupt;
use rustix::process::{Pid, Signal, WaitId, WaitIdOptions};
use std::io::{self, Read};
use std::process::{Child, Command, Output, Stdio};
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

/// A registered child: its process id, and whether it leads a process group that is
/// ended as a whole.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Registered {
    pid: i32,
    group: bool,
}

static CHILDREN: Mutex<Vec<Registered>> = Mutex::new(Vec::new());

fn children() -> MutexGuard<'static, Vec<Registered>> {
    CHILDREN.lock().unwrap_or_else(|e| e.into_inner())
}

/// How long [`end_all`] waits after SIGTERM before it sends SIGKILL.
pub const GRACE: Duration = Duration::from_secs(2);

/// A child known to the registry until this guard is dropped (drop it after the child has
/// exited and before it is reaped).
#[derive(Debug)]
pub struct Guard(Registered);

impl Drop for Guard {
    fn drop(&mut self) {
        let mut list = children();
        if let Some(i) = list.iter().position(|r| *r == self.0) {
            list.swap_remove(i);
        }
    }
}

/// Starts `cmd` unless the process has been interrupted, and registers it; `group` says
/// the child leads its own process group (`CommandExt::process_group(0)`), which is then
/// ended as a whole.
pub fn spawn(cmd: &mut Command, group: bool) -> io::Result<(Child, Guard)> {
    interrupt::while_running(|| {
        let child = cmd.spawn()?;
        let pid = child.id() as i32;
        let r = Registered { pid, group };
        children().push(r);
        Ok((child, Guard(r)))
    })
}

/// `Command::output` for a registered child: runs `cmd` with stdin closed, collects its
/// stdout and stderr, and waits for it to exit.
pub fn output(cmd: &mut Command) -> io::Result<Output> {
    cmd.stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let (mut child, guard) = spawn(cmd, false)?;
    let err_pipe = child.stderr.take();
    let err_reader = std::thread::spawn(move || {
        let mut bytes = Vec::new();
        if let Some(mut e) = err_pipe {
            let _ = e.read_to_end(&mut bytes);
        }
        bytes
    });
    let mut stdout = Vec::new();
    let read = match child.stdout.take() {
        Some(mut o) => o.read_to_end(&mut stdout).map(|_| ()),
        None => Ok(()),
    };
    let stderr = err_reader.join().unwrap_or_default();
    wait_unreaped(&child);
    drop(guard);
    let status = child.wait()?;
    read?;
    Ok(Output {
        status,
        stdout,
        stderr,
    })
}

/// Waits until `child` has exited, leaving it to be reaped (`waitid` with `WNOWAIT`).
pub fn wait_unreaped(child: &Child) {
    let pid = Pid::from_child(child);
    loop {
        match rustix::process::waitid(
            WaitId::Pid(pid),
            WaitIdOptions::EXITED | WaitIdOptions::NOWAIT,
        ) {
            Err(rustix::io::Errno::INTR) => continue,
            _ => return,
        }
    }
}

/// Sends `sig` to a registered child (its group, if it leads one). Errors (the child
/// has just exited) are ignored.
fn signal(r: Registered, sig: Signal) {
    let Some(pid) = Pid::from_raw(r.pid) else {
        return;
    };
    let _ = if r.group {
        rustix::process::kill_process_group(pid, sig)
    } else {
        rustix::process::kill_process(pid, sig)
    };
}

/// Ends every registered child: SIGTERM, then SIGKILL for those still registered after
/// [`GRACE`] (an `mclab` child removes its own temporaries on SIGTERM).
pub fn end_all() {
    let list = children().clone();
    end(&list);
}

/// Ends the children of `list` (see [`end_all`]).
fn end(list: &[Registered]) {
    let still = |list: &[Registered]| -> Vec<Registered> {
        let now = children();
        list.iter().copied().filter(|r| now.contains(r)).collect()
    };
    for r in list {
        signal(*r, Signal::TERM);
    }
    let start = Instant::now();
    while start.elapsed() < GRACE {
        if still(list).is_empty() {
            return;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    // Still registered means not yet reaped, so the pid is still this child's.
    let now = children();
    for r in list.iter().filter(|r| now.contains(r)) {
        signal(*r, Signal::KILL);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn output_collects_both_streams_and_forgets_the_child() {
        let out =
            output(Command::new("sh").args(["-c", "echo out; echo err >&2; exit 3"])).unwrap();
        assert_eq!(out.stdout, b"out\n");
        assert_eq!(out.stderr, b"err\n");
        assert_eq!(out.status.code(), Some(3));
    }

    #[test]
    fn a_registered_child_is_ended_by_end_all() {
        let (mut child, guard) = spawn(Command::new("sleep").arg("30"), false).unwrap();
        let me = guard.0;
        assert!(children().contains(&me));
        let start = Instant::now();
        std::thread::spawn(move || end(&[me]));
        wait_unreaped(&child);
        drop(guard);
        let status = child.wait().unwrap();
        use std::os::unix::process::ExitStatusExt;
        assert_eq!(status.signal(), Some(15));
        assert!(start.elapsed() < GRACE, "{:?}", start.elapsed());
        assert!(!children().contains(&me));
    }

    #[test]
    fn a_child_that_ignores_sigterm_is_killed_after_the_grace() {
        let script = "trap '' TERM; while :; do sleep 0.1; done";
        let (mut child, guard) = spawn(Command::new("sh").args(["-c", script]), false).unwrap();
        let me = guard.0;
        std::thread::sleep(Duration::from_millis(200));
        std::thread::spawn(move || end(&[me]));
        wait_unreaped(&child);
        drop(guard);
        use std::os::unix::process::ExitStatusExt;
        assert_eq!(child.wait().unwrap().signal(), Some(9));
    }
}
