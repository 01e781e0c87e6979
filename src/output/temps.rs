//! mclab's temporary files and folders: their names, their removal when a run is interrupted
//! (SIGINT, SIGTERM, SIGHUP), and the sweep of those a killed run left behind.
//!
//! **Names.** A temporary for `DIR/NAME` is the hidden sibling `DIR/.NAME.TAG-PID-HOST`:
//! `TAG` is `partial` (a file being written), `tmp` (a folder being built) or `keep` (a
//! link to a file's previous version while a group of files is renamed into place), `PID`
//! the writing process and `HOST` its host name (letters, digits, `-` and `.` only). The
//! host is part of the name because part files and output folders live on filesystems
//! that several hosts share (docs/distributed.md): a process id says nothing about a
//! process on another host.
//!
//! **Interrupted runs.** Every temporary is registered here while it exists
//! ([`Temp`]); [`clean_up_on_signals`] starts a thread (the `signal-hook` crate's
//! iterator, which runs no code inside the signal handler) that, on SIGINT, SIGTERM or
//! SIGHUP, removes every registered temporary and then lets the signal take its default
//! action, so the process still ends by that signal (exit status `128 + signal` in a
//! shell). SIGKILL cannot be caught; its leftovers are swept.
//!
//! **No writes after the signal.** Other threads keep running while the signal thread
//! cleans up, and a folder they create would bring a removed temporary back. So the
//! signal thread first marks the process as interrupted ([`interrupt`]: the steps that
//! create folders, start child processes or swap a result into place refuse from then
//! on), then ends the child processes ([`super::children`]) and only then removes the
//! temporaries, retrying a removal that a file created at that moment made fail.
//!
//! **Sweep.** [`sweep_stale`] removes, in one folder, the temporaries of this naming whose
//! host is this host and whose process no longer exists (`kill(pid, 0)` fails with
//! `ESRCH`). A temporary of a live process, of another host or of another naming is never
//! touched, and neither is a `.NAME.old-PID` folder (between the two renames of a folder
//! swap it is the only copy of the previous output). Writers sweep the folder they write
//! into before they create their own temporary.

use super::interrupt;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, Once};

/// The tags of temporaries this module names and sweeps.
const TAGS: [&str; 3] = ["partial", "tmp", "keep"];

static REGISTERED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn registered() -> MutexGuard<'static, Vec<PathBuf>> {
    REGISTERED.lock().unwrap_or_else(|e| e.into_inner())
}

/// This host's name as it appears in temporary names: letters, digits, `-` and `.`
/// (anything else becomes `_`); `localhost` when the name cannot be read.
pub fn host() -> String {
    static HOST: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    HOST.get_or_init(|| {
        // Linux publishes the host name (the kernel's `uname` node name) here.
        let raw = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap_or_default();
        let name: String = raw
            .trim()
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '-' || c == '.' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        if name.is_empty() {
            "localhost".to_string()
        } else {
            name
        }
    })
    .clone()
}

/// The temporary sibling of `path` with tag `tag` (`partial`, `tmp` or `keep`) of this
/// process: `DIR/.NAME.TAG-PID-HOST`.
pub fn sibling(path: &Path, tag: &str) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{tag}-{}-{}", std::process::id(), host()))
}

/// The process id and host of a temporary's file name of this naming, if it is one.
pub fn owner(file_name: &str) -> Option<(u32, &str)> {
    let rest = file_name.strip_prefix('.')?;
    TAGS.iter().find_map(|tag| {
        let pat = format!(".{tag}-");
        let at = rest.rfind(&pat)?;
        if at == 0 {
            return None;
        }
        let (pid, host) = rest[at + pat.len()..].split_once('-')?;
        if pid.is_empty() || !pid.bytes().all(|b| b.is_ascii_digit()) || host.is_empty() {
            return None;
        }
        Some((pid.parse().ok()?, host))
    })
}

/// Whether process `pid` exists on this host: Linux lists every live process (zombies
/// included, until reaped) as a folder `/proc/PID`.
pub fn alive(pid: u32) -> bool {
    pid > 0 && Path::new("/proc").join(pid.to_string()).exists()
}

/// Removes the stale temporaries in `dir` (see the module doc): this naming, this host, a
/// dead process. Errors are ignored: the sweep is housekeeping, never a reason to fail.
pub fn sweep_stale(dir: &Path) {
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let me = std::process::id();
    let here = host();
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some((pid, h)) = name.to_str().and_then(owner) else {
            continue;
        };
        if h != here || pid == me || alive(pid) {
            continue;
        }
        remove(&entry.path());
    }
}

fn remove(path: &Path) {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => {
            let _ = std::fs::remove_dir_all(path);
        }
        Ok(_) => {
            let _ = std::fs::remove_file(path);
        }
        Err(_) => {}
    }
}

/// A registered temporary: removed (file or folder) when dropped unless
/// [`Temp::keep`] was called, and by the signal thread if the process is interrupted.
#[derive(Debug)]
pub struct Temp {
    path: PathBuf,
    armed: bool,
}

impl Temp {
    /// Registers `path` (before it is created, so an interruption between creating and
    /// registering cannot leave it behind).
    pub fn register(path: PathBuf) -> Temp {
        registered().push(path.clone());
        Temp { path, armed: true }
    }

    /// The temporary's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Unregisters without removing: the temporary has been renamed into place.
    pub fn keep(mut self) {
        self.armed = false;
        unregister(&self.path);
    }
}

fn unregister(path: &Path) {
    let mut list = registered();
    if let Some(i) = list.iter().rposition(|p| p == path) {
        list.swap_remove(i);
    }
}

impl Drop for Temp {
    fn drop(&mut self) {
        if self.armed {
            remove(&self.path);
            unregister(&self.path);
        }
    }
}

/// Removes every registered temporary (what the signal thread does before the process
/// ends). A folder whose removal fails because a running thread created a file in it at
/// that moment is removed again, up to [`REMOVE_TRIES`] times 10 ms apart.
pub fn remove_all() {
    let list = std::mem::take(&mut *registered());
    for p in &list {
        for _ in 0..REMOVE_TRIES {
            remove(p);
            if std::fs::symlink_metadata(p).is_err() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
    }
}

/// How many times [`remove_all`] tries to remove one temporary.
const REMOVE_TRIES: usize = 200;

/// Starts, once per process, the thread that removes the registered temporaries on
/// SIGINT, SIGTERM or SIGHUP and then ends the process by that signal. Without it (a
/// library user's program) signals keep their usual effect and leftovers are swept by
/// the next writer.
pub fn clean_up_on_signals() {
    static START: Once = Once::new();
    START.call_once(|| {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
            return;
        };
        let _ = std::thread::Builder::new()
            .name("mclab-signals".to_string())
            .spawn(move || {
                if let Some(sig) = signals.forever().next() {
                    interrupt::close();
                    super::children::end_all();
                    remove_all();
                    let _ = signal_hook::low_level::emulate_default_handler(sig);
                    std::process::exit(128 + sig);
                }
            });
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back_to_their_owner() {
        let p = sibling(Path::new("d/a.b-c.csv"), "partial");
        let name = p.file_name().unwrap().to_str().unwrap().to_string();
        assert_eq!(owner(&name), Some((std::process::id(), host().as_str())));
        assert_eq!(owner(".x.tmp-12-h-1.lan"), Some((12, "h-1.lan")));
        for other in [
            "x.partial-1-h",
            ".x.partial-1",
            ".x.old-5-h",
            ".x.tmp--h",
            ".tmp-3-h",
        ] {
            assert_eq!(owner(other), None, "{other}");
        }
    }

    #[test]
    fn the_sweep_removes_only_dead_processes_temporaries_of_this_host() {
        let dir = std::env::temp_dir().join(format!("mclab-temps-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        // A pid above the kernel's pid_max (2^22) never exists.
        let dead = 4_194_999;
        let h = host();
        let stale = dir.join(format!(".a.csv.partial-{dead}-{h}"));
        let stale_dir = dir.join(format!(".out.tmp-{dead}-{h}"));
        let live = dir.join(format!(".b.csv.partial-{}-{h}", std::process::id()));
        let foreign = dir.join(format!(".c.csv.partial-{dead}-another-host"));
        let old = dir.join(format!(".out.old-{dead}"));
        let mine = dir.join("data.csv");
        for f in [&stale, &live, &foreign, &mine] {
            std::fs::write(f, "x").unwrap();
        }
        std::fs::create_dir_all(stale_dir.join("inner")).unwrap();
        std::fs::create_dir_all(&old).unwrap();
        sweep_stale(&dir);
        assert!(!stale.exists() && !stale_dir.exists());
        assert!(live.exists() && foreign.exists() && old.exists() && mine.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
