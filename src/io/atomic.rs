//! Result files are written whole or not at all: to a temporary file in the target's folder,
//! then renamed over the target (atomic on one file system), so an interrupted or failed write
//! never leaves a truncated file that looks complete, and an existing file is replaced silently.
//! A target that exists and is not a regular file (`/dev/null`, `/dev/stdout`, a named pipe) is
//! written in place instead: renamed over, it would be replaced by a regular file.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use crate::{Error, Result};

/// Writes `bytes` to `path` atomically: a temporary `.<name>.<pid>.<n>.tmp` beside it, written
/// whole, then renamed over `path`. On any failure the temporary file is removed and `path` is
/// left as it was (absent, or its previous content). Atomic against a run that fails or is
/// killed; not synced to the disk (an fsync per file cost 6 ms here, three times a solve of
/// arm26): durability across a power cut is left to the file system, as most tools do.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    if written_in_place(path) {
        return std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .and_then(|mut file| file.write_all(bytes))
            .map_err(|e| Error::io(path, e));
    }
    let temp = temporary_beside(path)?;
    let written = (|| {
        let mut file = std::fs::File::create(&temp)?;
        file.write_all(bytes)?;
        drop(file);
        std::fs::rename(&temp, path)
    })();
    written.map_err(|e| {
        let _ = std::fs::remove_file(&temp);
        Error::io(path, e)
    })
}

/// Writes `path` atomically through `write`, which creates a file at the temporary path it is
/// given (with `path`'s extension kept last, for writers that choose the format by it, such as
/// an image encoder): renamed over `path` when `write` succeeds, removed when it fails.
pub fn write_through_temporary(path: &Path, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    if written_in_place(path) {
        return write(path);
    }
    let mut temp = temporary_beside(path)?.into_os_string();
    if let Some(extension) = path.extension() {
        temp.push(".");
        temp.push(extension);
    }
    let temp = PathBuf::from(temp);
    // open it first, so that a bad folder is an I/O error with the system's reason
    let written = std::fs::File::create(&temp)
        .map_err(|e| Error::io(path, e))
        .and_then(|_| write(&temp))
        .and_then(|()| std::fs::rename(&temp, path).map_err(|e| Error::io(path, e)));
    if written.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    written
}

/// Whether `path` exists and is not a regular file (a device such as `/dev/null`, a named
/// pipe): such a target is written in place, never renamed over (a rename would put a regular
/// file where the device was, for every later user of it).
pub(crate) fn written_in_place(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir())
}

/// A fresh temporary name in `path`'s folder (the same file system, so the rename is atomic).
pub(crate) fn temporary_beside(path: &Path) -> Result<PathBuf> {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let name = path.file_name().ok_or_else(|| {
        Error::io(
            path,
            std::io::Error::new(std::io::ErrorKind::InvalidInput, "the output path names no file"),
        )
    })?;
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let temp_name = format!(".{}.{}.{n}.tmp", name.to_string_lossy(), std::process::id());
    Ok(path.with_file_name(temp_name))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `-o /dev/null` once replaced the device by a regular file (the rename of the temporary
    /// file over it, run as root): a device is written in place, by each of the three writers.
    #[cfg(unix)]
    #[test]
    fn a_device_is_written_in_place_and_stays_a_device() {
        use std::os::unix::fs::FileTypeExt as _;
        let null = Path::new("/dev/null");
        if !std::fs::metadata(null).is_ok_and(|m| m.file_type().is_char_device()) {
            return; // no /dev/null to check against here
        }
        assert!(written_in_place(null));
        write_atomic(null, b"discarded\n").unwrap();
        write_through_temporary(null, |p| std::fs::write(p, b"discarded\n").map_err(|e| Error::io(p, e))).unwrap();
        let mut streamed = crate::io::StreamedFile::create(null).unwrap();
        streamed.write("discarded\n").unwrap();
        streamed.commit().unwrap();
        assert!(std::fs::metadata(null).unwrap().file_type().is_char_device());
        let regular = std::env::temp_dir().join(format!("myoinverse-in-place-{}", std::process::id()));
        std::fs::write(&regular, b"x").unwrap();
        assert!(!written_in_place(&regular) && !written_in_place(&regular.with_extension("absent")));
        std::fs::remove_file(&regular).unwrap();
    }

    #[test]
    fn a_file_is_replaced_whole_and_no_temporary_file_stays() {
        let dir = std::env::temp_dir().join(format!("myoinverse-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.csv");
        write_atomic(&path, b"old\n").unwrap();
        write_atomic(&path, b"new\n").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new\n");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, [std::ffi::OsString::from("a.csv")]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
