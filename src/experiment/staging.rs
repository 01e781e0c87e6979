//! Whole-or-nothing output folders: build in a sibling temporary folder, then swap it into
//! place by rename, so an interrupted or failed run never leaves output that looks
//! complete, and never loses what was there unless it is a previous output.
//!
//! The temporary folder is `DIR`'s sibling `.NAME.tmp-PID-HOST`
//! ([`crate::output::temps`]: removed on SIGINT/SIGTERM, swept when stale). On success, a
//! previous `DIR` and the new folder trade places in one atomic step (Linux
//! `renameat2(RENAME_EXCHANGE)`), and the previous output, now at the temporary's name,
//! is removed: a process killed at any moment leaves `DIR` either the previous output or
//! the new one, whole. Where the filesystem cannot exchange (`EINVAL`, `ENOSYS`), the
//! previous `DIR` is renamed to `.NAME.old-PID`, the new one renamed to `DIR`, and the old
//! one removed; between those two renames there is no `DIR` at all — never a half one. A
//! [`Staging`] dropped without [`Staging::commit`] (an error, a panic) removes its
//! folder.
//!
//! What `DIR` may be: nothing (it is created), an empty folder, or a previous output of
//! mclab — a folder holding `results.csv` (`mclab run`, `mclab merge`) or `index.html`
//! (`mclab report`). Anything else is refused before any work and again at the swap: a
//! file, a device or another kind of file (`--out f` where `f` is a file), and a folder of
//! other things (`--out ~/Documents`, or the folder holding a merge's own parts), which
//! the swap would otherwise delete. A symbolic link is followed: the folder it points to
//! is replaced and the link stays.
//!
//! # Example
//!
//! ```
//! use mclab::experiment::staging::Staging;
//! let base = std::env::temp_dir().join(format!("mclab-doc-staging-{}", std::process::id()));
//! let dest = base.join("out");
//! let s = Staging::new(&dest).unwrap();
//! std::fs::write(s.path().join("results.csv"), "a\n1\n").unwrap();
//! s.commit().unwrap();
//! assert!(dest.join("results.csv").exists());
//! std::fs::remove_dir_all(&base).unwrap();
//! ```

use crate::output::Temp;
use crate::output::{interrupt, temps};
use std::io;
use std::path::{Path, PathBuf};

/// The files whose presence marks a folder as a previous mclab output, which a new output
/// may replace.
pub const OUTPUT_MARKERS: [&str; 2] = ["results.csv", "index.html"];

/// A folder being built for `dest`.
#[derive(Debug)]
pub struct Staging {
    tmp: Temp,
    dest: PathBuf,
}

fn name_of(dest: &Path) -> io::Result<()> {
    match dest.file_name() {
        Some(_) => Ok(()),
        None => Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{}: not a folder name", dest.display()),
        )),
    }
}

/// Checks that `dest` (links followed) may be replaced by an output folder (see the module
/// doc); the error says what it is.
pub fn check_replaceable(dest: &Path) -> io::Result<()> {
    let refuse = |what: &str| {
        Err(io::Error::other(format!(
            "{what}: remove it or choose another --out"
        )))
    };
    match crate::output::Existing::of(dest)? {
        crate::output::Existing::Missing => Ok(()),
        crate::output::Existing::Folder => {
            let mut entries = std::fs::read_dir(dest)?;
            if entries.next().is_none() || OUTPUT_MARKERS.iter().any(|m| dest.join(m).is_file()) {
                Ok(())
            } else {
                refuse("a folder that is not an mclab output (no results.csv or index.html)")
            }
        }
        crate::output::Existing::File => refuse("a file, not a folder"),
        _ => refuse("a device or special file, not a folder"),
    }
}

impl Staging {
    /// Creates the empty temporary sibling of `dest` (and `dest`'s parent if missing), after
    /// checking that `dest` may be replaced ([`check_replaceable`]).
    pub fn new(dest: &Path) -> io::Result<Staging> {
        name_of(dest)?;
        let dest = crate::output::resolve(dest)?;
        name_of(&dest)?;
        if let Some(parent) = dest.parent()
            && !parent.as_os_str().is_empty()
        {
            interrupt::create_dir_all(parent)?;
            temps::sweep_stale(parent);
        }
        check_replaceable(&dest)?;
        let tmp = Temp::register(temps::sibling(&dest, "tmp"));
        interrupt::while_running(|| std::fs::create_dir(tmp.path()))?;
        Ok(Staging { tmp, dest })
    }

    /// The folder to write into.
    pub fn path(&self) -> &Path {
        self.tmp.path()
    }

    /// Swaps the built folder into place (checking again that `dest` may be replaced). The
    /// swap runs whole inside [`interrupt::while_running`]: a signal arriving during it waits,
    /// so `dest` is never left missing with the previous version set aside.
    pub fn commit(self) -> io::Result<()> {
        interrupt::while_running(|| self.swap())
    }

    fn swap(self) -> io::Result<()> {
        check_replaceable(&self.dest)?;
        if std::fs::symlink_metadata(&self.dest).is_ok() && exchange(self.tmp.path(), &self.dest)? {
            // The temporary's name now holds the previous output: dropping it removes it.
            return Ok(());
        }
        let name = self.dest.file_name().unwrap_or_default().to_string_lossy();
        let old = self
            .dest
            .with_file_name(format!(".{name}.old-{}", std::process::id()));
        if old.exists() {
            std::fs::remove_dir_all(&old)?;
        }
        let had_old = self.dest.exists();
        if had_old {
            std::fs::rename(&self.dest, &old)?;
        }
        if let Err(e) = std::fs::rename(self.tmp.path(), &self.dest) {
            if had_old {
                let _ = std::fs::rename(&old, &self.dest);
            }
            return Err(e);
        }
        self.tmp.keep();
        if had_old {
            std::fs::remove_dir_all(&old)?;
        }
        Ok(())
    }
}

/// Exchanges the folders `a` and `b` atomically (both must exist): `false`, nothing done,
/// where the filesystem or kernel cannot (`EINVAL`, `ENOSYS`).
fn exchange(a: &Path, b: &Path) -> io::Result<bool> {
    use rustix::fs::{CWD, RenameFlags, renameat_with};
    use rustix::io::Errno;
    match renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE) {
        Ok(()) => Ok(true),
        Err(Errno::INVAL | Errno::NOSYS) => Ok(false),
        Err(e) => Err(e.into()),
    }
}

/// Writes `contents` to `path` atomically ([`crate::output::write_atomic`]).
pub fn write_atomic(path: &Path, contents: &[u8]) -> io::Result<()> {
    crate::output::write_atomic(path, contents)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base(tag: &str) -> PathBuf {
        let b = std::env::temp_dir().join(format!("mclab-staging-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&b);
        std::fs::create_dir_all(&b).unwrap();
        b
    }

    #[test]
    fn a_dropped_staging_leaves_the_previous_output() {
        let b = base("drop");
        let dest = b.join("out");
        std::fs::create_dir(&dest).unwrap();
        std::fs::write(dest.join("results.csv"), "complete").unwrap();
        {
            let s = Staging::new(&dest).unwrap();
            std::fs::write(s.path().join("half.txt"), "half").unwrap();
            // dropped: a failure mid-run
        }
        assert!(dest.join("results.csv").exists());
        assert!(!dest.join("half.txt").exists());
        let leftovers: Vec<_> = std::fs::read_dir(&b).unwrap().collect();
        assert_eq!(leftovers.len(), 1, "only the old output remains");
        std::fs::remove_dir_all(&b).unwrap();
    }

    #[test]
    fn commit_replaces_the_previous_output_whole() {
        let b = base("commit");
        let dest = b.join("out");
        std::fs::create_dir(&dest).unwrap();
        std::fs::write(dest.join("results.csv"), "x").unwrap();
        let s = Staging::new(&dest).unwrap();
        std::fs::write(s.path().join("new.txt"), "y").unwrap();
        s.commit().unwrap();
        assert!(dest.join("new.txt").exists() && !dest.join("results.csv").exists());
        assert_eq!(std::fs::read_dir(&b).unwrap().count(), 1);
        std::fs::remove_dir_all(&b).unwrap();
    }

    /// A file, a device twin and a folder of other things named as the output folder are
    /// refused before anything is built, and stay as they were; a link to a previous output
    /// is followed.
    #[test]
    fn what_is_not_a_previous_output_is_never_replaced() {
        let b = base("refuse");
        let file = b.join("f");
        std::fs::write(&file, "hi\n").unwrap();
        let e = Staging::new(&file).unwrap_err().to_string();
        assert!(e.contains("a file, not a folder"), "{e}");
        assert_eq!(std::fs::read(&file).unwrap(), b"hi\n");
        let docs = b.join("docs");
        std::fs::create_dir(&docs).unwrap();
        std::fs::write(docs.join("thesis.tex"), "years").unwrap();
        let e = Staging::new(&docs).unwrap_err().to_string();
        assert!(e.contains("not an mclab output"), "{e}");
        assert!(docs.join("thesis.tex").exists());
        let real = b.join("real");
        std::fs::create_dir(&real).unwrap();
        std::fs::write(real.join("results.csv"), "old").unwrap();
        let link = b.join("link");
        std::os::unix::fs::symlink("real", &link).unwrap();
        let s = Staging::new(&link).unwrap();
        std::fs::write(s.path().join("results.csv"), "new").unwrap();
        s.commit().unwrap();
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read(real.join("results.csv")).unwrap(), b"new");
        assert_eq!(
            std::fs::read_dir(&b).unwrap().count(),
            4,
            "no temporaries left"
        );
        std::fs::remove_dir_all(&b).unwrap();
    }
}
