//! A result file written piece by piece and still whole or not at all: the pieces go to a
//! temporary file beside the target through a buffer, renamed over the target only when the
//! writer commits (as [`super::write_atomic`] does for a file written at once). A writer dropped
//! before it commits (an error on the way) removes its temporary file, and the target stays as
//! it was. A target that is not a regular file (`/dev/null`, a pipe) is written in place.

use std::fs::File;
use std::io::{BufWriter, Write as _};
use std::path::{Path, PathBuf};

use crate::{Error, Result};

/// A file being written atomically, piece by piece.
#[derive(Debug)]
pub struct StreamedFile {
    path: PathBuf,
    temp: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl StreamedFile {
    /// Starts writing `path`: creates the temporary file beside it. Errors: the folder cannot
    /// be written (with the system's reason).
    pub fn create(path: &Path) -> Result<Self> {
        if super::atomic::written_in_place(path) {
            let file = std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(|e| Error::io(path, e))?;
            return Ok(Self {
                path: path.to_path_buf(),
                temp: path.to_path_buf(),
                writer: Some(BufWriter::with_capacity(1 << 16, file)),
            });
        }
        let temp = super::atomic::temporary_beside(path)?;
        let file = File::create(&temp).map_err(|e| Error::io(path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            temp,
            writer: Some(BufWriter::with_capacity(1 << 16, file)),
        })
    }

    /// Appends `text`.
    pub fn write(&mut self, text: &str) -> Result<()> {
        match &mut self.writer {
            Some(w) => w.write_all(text.as_bytes()).map_err(|e| Error::io(&self.path, e)),
            None => Err(Error::invalid("the file was already committed")),
        }
    }

    /// Finishes the file: flushes it and renames it over the target.
    pub fn commit(mut self) -> Result<()> {
        let written = match self.writer.take() {
            Some(w) => w.into_inner().map_err(|e| e.into_error()).and_then(|file| {
                drop(file);
                if self.in_place() {
                    Ok(())
                } else {
                    std::fs::rename(&self.temp, &self.path)
                }
            }),
            None => Ok(()),
        };
        written.map_err(|e| {
            if !self.in_place() {
                let _ = std::fs::remove_file(&self.temp);
            }
            Error::io(&self.path, e)
        })
    }

    /// Written in place (a device or a pipe), not through a temporary file.
    fn in_place(&self) -> bool {
        self.temp == self.path
    }
}

impl Drop for StreamedFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() && !self.in_place() {
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_appears_whole_on_commit_and_not_at_all_when_dropped() {
        let dir = std::env::temp_dir().join(format!("myoinverse-streamed-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("out.csv");
        let mut file = StreamedFile::create(&path).unwrap();
        file.write("a,b\n").unwrap();
        file.write("1,2\n").unwrap();
        assert!(!path.exists(), "the target exists before the commit");
        file.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "a,b\n1,2\n");
        let mut dropped = StreamedFile::create(&path).unwrap();
        dropped.write("partial").unwrap();
        drop(dropped);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "a,b\n1,2\n");
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(left.len(), 1, "a temporary file stayed: {left:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
