//! Output that appears whole or not at all, and that never destroys what it was not asked
//! to replace.
//!
//! What `path` names decides how it is written ([`Existing`]):
//! - nothing, or a regular file: the bytes go to a temporary sibling
//!   ([`temps::sibling`], `.NAME.partial-PID-HOST`), are flushed to disk and renamed onto
//!   `path`, so a reader sees the previous file or the complete new one, never a half;
//! - a symbolic link: it is followed (to its final target, even a dangling one) and the
//!   target is written as above; the link itself stays;
//! - a character device, a FIFO or a socket (`/dev/null`, `/dev/stdout`, a named pipe):
//!   the bytes are written into it directly, never replacing it (atomicity has no meaning
//!   there);
//! - a folder (or a block device): refused with an error, nothing written.
//!
//! [`write_group`] writes several files (an image, its PNG, its variance image) so that all
//! appear or none does: every target is checked and every temporary written before the
//! first rename, and a rename that fails puts the previous versions back.
//!
//! Temporaries are registered in [`temps`], so an interrupted process removes them and the
//! next writer in the folder sweeps what a killed one left.

pub mod children;
pub mod interrupt;
pub mod temps;

use std::fs;
use std::io::{self, Write};
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};

pub use temps::Temp;

/// What an output path names before it is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Existing {
    /// Nothing (a new file is created).
    Missing,
    /// A regular file (replaced whole by rename).
    File,
    /// A folder: refused.
    Folder,
    /// A block device: refused (writing a disk image by mistake is not recoverable).
    Block,
    /// A character device, FIFO or socket: written into, never replaced.
    Stream,
}

impl Existing {
    /// What `path` names, following symbolic links.
    pub fn of(path: &Path) -> io::Result<Existing> {
        match fs::metadata(path) {
            Ok(m) => {
                let t = m.file_type();
                Ok(if t.is_dir() {
                    Existing::Folder
                } else if t.is_file() {
                    Existing::File
                } else if t.is_block_device() {
                    Existing::Block
                } else {
                    Existing::Stream
                })
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(Existing::Missing),
            Err(e) => Err(e),
        }
    }
}

/// `path` with its symbolic links followed to the final target (at most 40 links, as the
/// kernel allows). A dangling link resolves to the missing target, which is then created.
pub fn resolve(path: &Path) -> io::Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let target = fs::read_link(&p)?;
                p = match p.parent() {
                    Some(dir) if target.is_relative() => dir.join(target),
                    _ => target,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(io::Error::other(format!(
        "{}: too many levels of symbolic links",
        path.display()
    )))
}

/// The error for a target that cannot be a file.
fn not_a_file(kind: Existing) -> io::Error {
    let what = match kind {
        Existing::Folder => "a folder",
        _ => "a block device",
    };
    io::Error::other(format!("{what}, not a file: nothing written"))
}

/// A temporary sibling of `path` (same folder, so the final rename is atomic):
/// `.NAME.partial-PID-HOST` ([`temps::sibling`]).
pub fn temp_sibling(path: &Path) -> PathBuf {
    temps::sibling(path, "partial")
}

/// One file of a [`write_group`], resolved and checked.
struct Planned {
    target: PathBuf,
    kind: Existing,
}

fn plan(path: &Path) -> io::Result<Planned> {
    let target = resolve(path)?;
    let kind = Existing::of(&target)?;
    if matches!(kind, Existing::Folder | Existing::Block) {
        return Err(not_a_file(kind));
    }
    Ok(Planned { target, kind })
}

/// Writes `bytes` into a registered temporary sibling of `target` and flushes it to disk.
fn write_temp<F>(target: &Path, write: F) -> io::Result<Temp>
where
    F: FnOnce(&mut io::BufWriter<fs::File>) -> io::Result<()>,
{
    if let Some(dir) = target.parent() {
        temps::sweep_stale(dir);
    }
    let tmp = Temp::register(temp_sibling(target));
    let mut w = io::BufWriter::new(fs::File::create(tmp.path())?);
    write(&mut w)?;
    let f = w.into_inner().map_err(|e| e.into_error())?;
    f.sync_all()?;
    Ok(tmp)
}

/// Writes into an existing stream (device, FIFO) without creating or truncating it.
fn write_stream<F>(target: &Path, write: F) -> io::Result<()>
where
    F: FnOnce(&mut io::BufWriter<fs::File>) -> io::Result<()>,
{
    let f = fs::OpenOptions::new().write(true).open(target)?;
    let mut w = io::BufWriter::new(f);
    write(&mut w)?;
    w.flush()
}

/// Writes `bytes` to `path` atomically (see the module doc for what `path` may name).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_group(&[(path, bytes)])
}

/// Writes through `write` into a temporary file, renamed to `path` only if `write`
/// succeeds (a stream `path` is written directly; a folder is refused).
pub fn write_atomic_with<F>(path: &Path, write: F) -> io::Result<()>
where
    F: FnOnce(&mut io::BufWriter<fs::File>) -> io::Result<()>,
{
    let p = plan(path)?;
    if p.kind == Existing::Stream {
        return write_stream(&p.target, write);
    }
    let tmp = write_temp(&p.target, write)?;
    fs::rename(tmp.path(), &p.target)?;
    tmp.keep();
    Ok(())
}

/// Writes every `(path, bytes)` so that all appear or none does (see the module doc):
/// targets are resolved and checked first (a folder among them: nothing is written), then
/// every regular file's temporary is written, then the streams, then the renames; if a
/// rename fails, the files already renamed are put back as they were.
pub fn write_group(files: &[(&Path, &[u8])]) -> io::Result<()> {
    let planned: Vec<Planned> = files
        .iter()
        .map(|(p, _)| {
            plan(p).map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", p.display())))
        })
        .collect::<io::Result<_>>()?;
    for (i, a) in planned.iter().enumerate() {
        if planned[..i].iter().any(|b| b.target == a.target) && a.kind != Existing::Stream {
            return Err(io::Error::other(format!(
                "{} is named twice among the outputs",
                a.target.display()
            )));
        }
    }
    let mut temps = Vec::new();
    for (p, (_, bytes)) in planned.iter().zip(files) {
        if p.kind != Existing::Stream {
            temps.push((p, write_temp(&p.target, |w| w.write_all(bytes))?));
        }
    }
    for (p, (_, bytes)) in planned.iter().zip(files) {
        if p.kind == Existing::Stream {
            write_stream(&p.target, |w| w.write_all(bytes))?;
        }
    }
    // The previous version of each replaced file, kept as a hard link until all renames
    // succeeded (a filesystem without hard links renames without this safety net).
    let mut kept: Vec<Option<Temp>> = Vec::new();
    for (p, _) in &temps {
        let keep = Temp::register(temps::sibling(&p.target, "keep"));
        let linked = p.kind == Existing::File && fs::hard_link(&p.target, keep.path()).is_ok();
        kept.push(linked.then_some(keep));
    }
    for k in 0..temps.len() {
        let (p, tmp) = &temps[k];
        if let Err(e) = fs::rename(tmp.path(), &p.target) {
            for j in 0..k {
                let target = &temps[j].0.target;
                match &kept[j] {
                    Some(old) => {
                        let _ = fs::rename(old.path(), target);
                    }
                    None if temps[j].0.kind == Existing::Missing => {
                        let _ = fs::remove_file(target);
                    }
                    None => {}
                }
            }
            return Err(e);
        }
    }
    for (_, tmp) in temps {
        tmp.keep();
    }
    drop(kept);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("mclab-output-{tag}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn atomic_write_leaves_no_partial_file_on_error() {
        let dir = scratch("partial");
        let path = dir.join("a.csv");
        write_atomic(&path, b"x\n").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"x\n");
        let err = write_atomic_with(&path, |w| {
            w.write_all(b"half")?;
            Err(io::Error::other("interrupted"))
        });
        assert!(err.is_err());
        assert_eq!(
            fs::read(&path).unwrap(),
            b"x\n",
            "the previous complete file stays"
        );
        assert!(!temp_sibling(&path).exists());
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
        fs::remove_dir_all(&dir).unwrap();
    }

    /// A symlink is written through (the link stays, its target gets the bytes); a folder
    /// is refused and left as it was.
    #[test]
    fn links_are_followed_and_folders_refused() {
        let dir = scratch("kinds");
        let target = dir.join("target.csv");
        fs::write(&target, "old").unwrap();
        let link = dir.join("link.csv");
        std::os::unix::fs::symlink("target.csv", &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(
            fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(fs::read(&target).unwrap(), b"new");
        let dangling = dir.join("dangling.csv");
        std::os::unix::fs::symlink("made.csv", &dangling).unwrap();
        write_atomic(&dangling, b"made").unwrap();
        assert_eq!(fs::read(dir.join("made.csv")).unwrap(), b"made");
        let folder = dir.join("folder.csv");
        fs::create_dir(&folder).unwrap();
        fs::write(folder.join("inside"), "kept").unwrap();
        let e = write_atomic(&folder, b"x").unwrap_err().to_string();
        assert!(e.contains("a folder, not a file"), "{e}");
        assert_eq!(fs::read(folder.join("inside")).unwrap(), b"kept");
        fs::remove_dir_all(&dir).unwrap();
    }

    /// A group with a folder among its targets writes none of its files.
    #[test]
    fn a_group_appears_whole_or_not_at_all() {
        let dir = scratch("group");
        let (a, b, c) = (
            dir.join("a.pfm"),
            dir.join("a.png"),
            dir.join("a.variance.pfm"),
        );
        fs::write(&a, "old a").unwrap();
        fs::create_dir(&c).unwrap();
        let e = write_group(&[(&a, b"new a"), (&b, b"new b"), (&c, b"new c")]);
        assert!(e.is_err());
        assert_eq!(fs::read(&a).unwrap(), b"old a");
        assert!(!b.exists() && c.is_dir());
        assert_eq!(
            fs::read_dir(&dir).unwrap().count(),
            2,
            "no temporaries left"
        );
        fs::remove_dir(&c).unwrap();
        write_group(&[(&a, b"new a"), (&b, b"new b"), (&c, b"new c")]).unwrap();
        assert_eq!(fs::read(&c).unwrap(), b"new c");
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 3);
        fs::remove_dir_all(&dir).unwrap();
    }
}
