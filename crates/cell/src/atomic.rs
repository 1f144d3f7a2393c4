//! The one atomic file writer: the bytes go to a temp file in the target's folder, are synced
//! to disk, and the temp file is renamed (or, without overwriting, hard-linked) into place, so
//! that no reader, and no crash, ever sees a half-written file. Sweep points, plans, datasets,
//! model bundles, figures and every file the CLI writes go through it.

use std::io::Write;
use std::path::{Path, PathBuf};

/// A write that failed, with the path it failed on (the temp file's folder, the temp file or
/// the target).
#[derive(Debug)]
pub struct WriteError {
    /// The path the failing operation worked on.
    pub path: PathBuf,
    /// What the operating system said.
    pub source: std::io::Error,
}

impl std::fmt::Display for WriteError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.source)
    }
}

/// The message already holds the source's, so it names no source of its own (an error chain
/// printed in full then says "No space left on device" once).
impl std::error::Error for WriteError {}

fn failed(path: &Path, source: std::io::Error) -> WriteError {
    WriteError {
        path: path.to_path_buf(),
        source,
    }
}

/// A file on its way to `path`: written through [`Pending::file`] (or by whoever opens
/// [`Pending::temp_path`]), it replaces the target only at [`Pending::commit`]; dropped
/// uncommitted, it leaves nothing behind. [`write`] is this with the bytes at hand; a stream
/// (a dump, a figure an encoder writes by name) uses it directly.
#[derive(Debug)]
pub struct Pending {
    tmp: tempfile::NamedTempFile,
    path: PathBuf,
    overwrite: bool,
}

impl Pending {
    /// Opens the temp file `.NAME.XXXXXX.tmp` beside `path`. With `overwrite = false` the commit
    /// never replaces an existing file (`AlreadyExists`).
    pub fn create(path: &Path, overwrite: bool) -> Result<Self, WriteError> {
        Self::with_suffix(path, overwrite, ".tmp")
    }

    /// As [`Pending::create`], the temp file's name ending in `suffix` (an encoder that picks
    /// the format by extension needs e.g. `.png`).
    pub fn with_suffix(path: &Path, overwrite: bool, suffix: &str) -> Result<Self, WriteError> {
        let parent = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let name = path
            .file_name()
            .map_or_else(|| "out".to_string(), |n| n.to_string_lossy().to_string());
        let tmp = tempfile::Builder::new()
            .prefix(&format!(".{name}."))
            .suffix(suffix)
            .tempfile_in(parent)
            .map_err(|e| failed(parent, e))?;
        Ok(Self {
            tmp,
            path: path.to_path_buf(),
            overwrite,
        })
    }

    /// The target.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The temp file's path (for a writer that opens a file by name).
    pub fn temp_path(&self) -> &Path {
        self.tmp.path()
    }

    /// The temp file, to write to.
    pub fn file(&mut self) -> &mut std::fs::File {
        self.tmp.as_file_mut()
    }

    /// A second handle on the temp file (sharing its offset), for a writer that owns its file.
    pub fn handle(&self) -> std::io::Result<std::fs::File> {
        self.tmp.as_file().try_clone()
    }

    /// Writes all of `bytes` to the temp file; an error names the target.
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<(), WriteError> {
        let path = self.path.clone();
        self.file().write_all(bytes).map_err(|e| failed(&path, e))
    }

    /// Syncs the temp file to disk, makes it readable as any other output (tempfile creates
    /// 0600) and puts it in place of the target.
    pub fn commit(self) -> Result<(), WriteError> {
        let Self {
            tmp,
            path,
            overwrite,
        } = self;
        tmp.as_file().sync_all().map_err(|e| failed(&path, e))?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            tmp.as_file()
                .set_permissions(std::fs::Permissions::from_mode(0o644))
                .map_err(|e| failed(tmp.path(), e))?;
        }
        if overwrite {
            tmp.persist(&path).map_err(|e| failed(&path, e.error))?;
        } else {
            tmp.persist_noclobber(&path)
                .map_err(|e| failed(&path, e.error))?;
        }
        Ok(())
    }
}

/// Writes `bytes` to `path` through a synced temp file in the same folder. With
/// `overwrite = false` an existing file is never replaced (`AlreadyExists`).
pub fn write(path: &Path, bytes: &[u8], overwrite: bool) -> Result<(), WriteError> {
    let mut pending = Pending::create(path, overwrite)?;
    pending.write_all(bytes)?;
    pending.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_replaces_and_keeps() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.csv");
        write(&path, b"a,b\n", true).unwrap();
        write(&path, b"c,d\n", true).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"c,d\n");
        let e = write(&path, b"e,f\n", false).unwrap_err();
        assert_eq!(e.source.kind(), std::io::ErrorKind::AlreadyExists);
        assert_eq!(std::fs::read(&path).unwrap(), b"c,d\n");
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(left.len(), 1, "no temp file is left behind");
    }

    #[test]
    fn an_error_names_the_path_once() {
        let e = write(Path::new("/nonexistent-folder/x.json"), b"x", true).unwrap_err();
        let msg = e.to_string();
        assert!(msg.starts_with("/nonexistent-folder"), "{msg}");
        assert!(std::error::Error::source(&e).is_none());
    }
}
