//! Safe output files: never overwrite without being asked, never leave half a file.

use crate::{Error, Result};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Writes a file through `write`: refuses an existing `path` unless `force`,
/// writes to a temporary file in the same folder and renames it over `path`
/// only once `write` succeeded, so an interrupted write never leaves a partial
/// file behind and a failed one leaves the old file untouched.
///
/// # Errors
/// [`Error::Exists`] when the file exists and `force` is false; [`Error::Io`]
/// on any I/O failure; whatever `write` returns.
pub fn write_new_file<F>(path: &Path, force: bool, write: F) -> Result<()>
where
    F: FnOnce(&mut BufWriter<File>) -> Result<()>,
{
    if !force && path.exists() {
        return Err(Error::Exists(path.to_path_buf()));
    }
    let tmp = temp_path(path);
    let result = (|| {
        let file = File::create(&tmp).map_err(|e| Error::io(&tmp, e))?;
        let mut w = BufWriter::new(file);
        write(&mut w)?;
        w.flush().map_err(|e| Error::io(&tmp, e))?;
        let file = w
            .into_inner()
            .map_err(|e| Error::io(&tmp, e.into_error()))?;
        file.sync_all().map_err(|e| Error::io(&tmp, e))?;
        if !force && path.exists() {
            return Err(Error::Exists(path.to_path_buf()));
        }
        std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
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
