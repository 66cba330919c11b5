//! Safe output files: never overwrite without being asked, never leave half a
//! file, never replace something that is not a regular file.
//!
//! # Rules of [`write_new_file`]
//! | the output path is… | without `force` | with `force` |
//! | --- | --- | --- |
//! | absent | written | written |
//! | a regular file | refused ([`Error::Exists`]) | replaced (temp file + rename) |
//! | a symlink to a regular file | refused ([`Error::Exists`]) | the file it points to is replaced; the link stays a link |
//! | a dangling symlink | refused | refused |
//! | a directory, FIFO, socket or device (or a link to one) | refused | refused |
//!
//! A file is written to a temporary `.NAME.tmp-PID-N` next to its target and
//! renamed onto it once complete. Temporaries in progress are listed in a
//! process-wide registry so that a signal handler can remove them
//! ([`remove_temporaries`]); the binary installs one for SIGINT and SIGTERM.

use crate::{Error, Result};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// Temporary files and directories in progress (removed on a signal).
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn registry() -> MutexGuard<'static, Vec<PathBuf>> {
    // A panic while holding the lock leaves a list that is still valid.
    TEMPORARIES
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Runs `create` (which makes the file or directory `tmp`) with the registry
/// locked and records `tmp`, so that a signal cannot slip between the two.
pub(crate) fn register_temporary<T>(tmp: &Path, create: impl FnOnce() -> Result<T>) -> Result<T> {
    let mut list = registry();
    let made = create()?;
    list.push(tmp.to_path_buf());
    Ok(made)
}

/// Forgets `tmp` (it was renamed into place or removed), optionally running
/// `finish` (the rename) with the registry locked first.
pub(crate) fn unregister_temporary<T>(tmp: &Path, finish: impl FnOnce() -> T) -> T {
    let mut list = registry();
    let out = finish();
    list.retain(|p| p != tmp);
    out
}

/// Creates the temporary directory `tmp` and records it like a temporary
/// file: [`remove_temporaries`] removes it with its contents. Call
/// [`finish_temporary_dir`] once it has been renamed or removed.
///
/// # Errors
/// [`Error::Io`] naming `target` (the user's path) when it cannot be created.
pub fn create_temporary_dir(tmp: &Path, target: &Path) -> Result<()> {
    register_temporary(tmp, || {
        std::fs::create_dir(tmp).map_err(|e| create_error(target, e))
    })
}

/// Runs `finish` (rename `tmp` into place, or remove it) and forgets `tmp`,
/// atomically with respect to [`remove_temporaries`].
pub fn finish_temporary_dir<T>(tmp: &Path, finish: impl FnOnce() -> T) -> T {
    unregister_temporary(tmp, finish)
}

/// Removes every temporary file and directory in progress and keeps the
/// registry locked, so none is created or renamed into place afterwards: call
/// it from a signal handler right before the process exits. Returns how many
/// were removed.
pub fn remove_temporaries() -> usize {
    let list = registry();
    let mut removed = 0;
    for p in list.iter() {
        let ok = match std::fs::symlink_metadata(p) {
            Ok(m) if m.is_dir() => std::fs::remove_dir_all(p).is_ok(),
            Ok(_) => std::fs::remove_file(p).is_ok(),
            Err(_) => false,
        };
        removed += usize::from(ok);
    }
    // Hold the lock until the process exits.
    std::mem::forget(list);
    removed
}

/// The error for a file that cannot be created at `target`, naming the
/// user's path (not the temporary's) and the missing folder.
fn create_error(target: &Path, e: std::io::Error) -> Error {
    if e.kind() == std::io::ErrorKind::NotFound {
        if let Some(dir) = target.parent().filter(|d| !d.as_os_str().is_empty()) {
            if !dir.exists() {
                return Error::io(
                    target,
                    std::io::Error::new(
                        e.kind(),
                        format!("the folder {} does not exist", dir.display()),
                    ),
                );
            }
        }
    }
    Error::io(target, e)
}

/// What a path is, for the rules in the module docs.
fn describe(m: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = m.file_type();
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if m.is_dir() {
        "a directory"
    } else {
        "not a regular file"
    }
}

fn refuse(path: &Path, why: String) -> Error {
    Error::io(
        path,
        std::io::Error::new(std::io::ErrorKind::InvalidInput, why),
    )
}

/// Where a write to `path` must go (the module docs' rules): the path
/// itself, or the regular file a symlink points to.
///
/// # Errors
/// [`Error::Exists`] for an existing file without `force`; [`Error::Io`]
/// naming `path` for a dangling link or a target that is not a regular file.
pub fn output_target(path: &Path, force: bool) -> Result<PathBuf> {
    let meta = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(path.to_path_buf()),
        Err(e) => return Err(Error::io(path, e)),
    };
    if meta.file_type().is_symlink() {
        let resolved = match std::fs::canonicalize(path) {
            Ok(r) => r,
            Err(_) => {
                return Err(refuse(
                    path,
                    "a dangling symbolic link: brdfkit does not create the file it names                      (remove the link or give another path)"
                        .into(),
                ))
            }
        };
        let target_meta = std::fs::metadata(&resolved).map_err(|e| Error::io(path, e))?;
        if !target_meta.is_file() {
            return Err(refuse(
                path,
                format!(
                    "a symbolic link to {} ({}): only regular files are written",
                    resolved.display(),
                    describe(&target_meta)
                ),
            ));
        }
        if !force {
            return Err(Error::Exists(path.to_path_buf()));
        }
        return Ok(resolved);
    }
    if !meta.is_file() {
        return Err(refuse(
            path,
            format!(
                "{}: only regular files are written (nothing was changed)",
                describe(&meta)
            ),
        ));
    }
    if !force {
        return Err(Error::Exists(path.to_path_buf()));
    }
    Ok(path.to_path_buf())
}

/// Writes a file through `write`, by the rules in the module docs: refuses an
/// existing `path` unless `force` and anything that is not a regular file,
/// writes to a temporary file next to the target and renames it over the
/// target only once `write` succeeded, so an interrupted write never leaves a
/// partial file behind and a failed one leaves the old file untouched.
///
/// # Errors
/// [`Error::Exists`] when the file exists and `force` is false; [`Error::Io`]
/// naming `path` on any I/O failure or a refused target; whatever `write`
/// returns.
pub fn write_new_file<F>(path: &Path, force: bool, write: F) -> Result<()>
where
    F: FnOnce(&mut BufWriter<File>) -> Result<()>,
{
    let target = output_target(path, force)?;
    let tmp = temp_path(&target);
    let file = register_temporary(&tmp, || {
        File::create_new(&tmp).map_err(|e| create_error(path, e))
    })?;
    let result = (|| {
        let mut w = BufWriter::new(file);
        write(&mut w)?;
        w.flush().map_err(|e| Error::io(path, e))?;
        let file = w
            .into_inner()
            .map_err(|e| Error::io(path, e.into_error()))?;
        file.sync_all().map_err(|e| Error::io(path, e))?;
        // Checked again: something may have appeared at `path` meanwhile.
        if output_target(path, force)? != target {
            return Err(Error::Exists(path.to_path_buf()));
        }
        unregister_temporary(&tmp, || std::fs::rename(&tmp, &target))
            .map_err(|e| Error::io(path, e))
    })();
    if result.is_err() {
        unregister_temporary(&tmp, || {
            let _ = std::fs::remove_file(&tmp);
        });
    }
    result
}

/// Writes `bytes` to `path` with the guarantees of [`write_new_file`].
pub fn write_new_bytes(path: &Path, force: bool, bytes: &[u8]) -> Result<()> {
    write_new_file(path, force, |w| {
        w.write_all(bytes).map_err(|e| Error::io(path, e))
    })
}

/// A temporary name next to `path`: `.NAME.tmp-PID-N`.
#[must_use]
pub fn temp_path(path: &Path) -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = format!(".{name}.tmp-{}-{n}", std::process::id());
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.join(tmp),
        _ => PathBuf::from(tmp),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_existing_file_unless_forced() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_new_bytes(&p, false, b"one").unwrap();
        let e = write_new_bytes(&p, false, b"two").unwrap_err();
        assert!(matches!(e, Error::Exists(_)));
        assert_eq!(std::fs::read(&p).unwrap(), b"one");
        write_new_bytes(&p, true, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
    }

    #[cfg(unix)]
    fn mkfifo(p: &Path) {
        let st = std::process::Command::new("mkfifo")
            .arg(p)
            .status()
            .unwrap();
        assert!(st.success());
    }

    #[cfg(unix)]
    #[test]
    fn fifo_is_refused_even_with_force() {
        use std::os::unix::fs::FileTypeExt;
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("pipe");
        mkfifo(&p);
        for force in [false, true] {
            let e = write_new_bytes(&p, force, b"x").unwrap_err().to_string();
            assert!(e.contains("pipe") && e.contains("FIFO"), "{e}");
            assert!(std::fs::symlink_metadata(&p).unwrap().file_type().is_fifo());
        }
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[cfg(unix)]
    #[test]
    fn symlinks() {
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real.txt");
        std::fs::write(&real, b"old").unwrap();
        let link = dir.path().join("link.txt");
        std::os::unix::fs::symlink(&real, &link).unwrap();
        assert!(matches!(
            write_new_bytes(&link, false, b"new").unwrap_err(),
            Error::Exists(_)
        ));
        write_new_bytes(&link, true, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read(&real).unwrap(), b"new");
        // A dangling link is refused, with or without force, and stays dangling.
        let dangling = dir.path().join("dangling");
        std::os::unix::fs::symlink(dir.path().join("nowhere"), &dangling).unwrap();
        for force in [false, true] {
            let e = write_new_bytes(&dangling, force, b"x")
                .unwrap_err()
                .to_string();
            assert!(e.contains("dangling"), "{e}");
            assert!(!dir.path().join("nowhere").exists());
        }
        // A link to a directory is refused.
        let dlink = dir.path().join("dlink");
        std::os::unix::fs::symlink(dir.path(), &dlink).unwrap();
        assert!(write_new_bytes(&dlink, true, b"x").is_err());
        assert!(dlink.is_dir());
    }

    #[test]
    fn missing_folder_names_the_users_path() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("nodir").join("x.csv");
        let e = write_new_bytes(&p, false, b"x").unwrap_err().to_string();
        assert!(
            e.contains("nodir/x.csv") && e.contains("does not exist"),
            "{e}"
        );
        assert!(!e.contains(".tmp-"), "{e}");
    }

    #[test]
    fn temporaries_are_registered_while_writing() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("r.txt");
        write_new_file(&p, false, |w| {
            let tmp = registry()
                .iter()
                .find(|t| t.starts_with(dir.path()))
                .cloned();
            let tmp = tmp.expect("the temporary is registered");
            assert!(tmp.exists());
            w.write_all(b"ok").map_err(|e| Error::io(&p, e))
        })
        .unwrap();
        assert!(!registry().iter().any(|t| t.starts_with(dir.path())));
    }

    #[test]
    fn failed_write_leaves_no_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("b.txt");
        let r = write_new_file(&p, false, |w| {
            w.write_all(b"partial").unwrap();
            Err(Error::Data("interrupted".into()))
        });
        assert!(r.is_err());
        assert!(!p.exists());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
