//! Atomic output: everything is written to a temporary sibling first and renamed into place only
//! when complete, so a failed or interrupted run never leaves a partial file or directory.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

/// The temporary sibling used while `path` is being written: `.NAME.tmp-PID` in the same
/// directory (same file system, so the final rename is atomic).
pub fn temp_sibling(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = format!(".{name}.tmp-{}", std::process::id());
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.join(tmp),
        _ => PathBuf::from(tmp),
    }
}

/// A path being written; removed on drop unless [`TempPath::commit`] renamed it into place.
#[derive(Debug)]
pub struct TempPath {
    tmp: PathBuf,
    dest: PathBuf,
    done: bool,
}

impl TempPath {
    /// Reserves the temporary sibling of `dest` (nothing is created yet).
    pub fn new(dest: &Path) -> TempPath {
        TempPath {
            tmp: temp_sibling(dest),
            dest: dest.to_path_buf(),
            done: false,
        }
    }

    /// Where to write now.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// Renames the finished file over `dest`.
    pub fn commit(mut self) -> io::Result<()> {
        fs::rename(&self.tmp, &self.dest)?;
        self.done = true;
        Ok(())
    }
}

impl Drop for TempPath {
    fn drop(&mut self) {
        if !self.done {
            // Best effort: the temporary may not exist yet.
            let _ = fs::remove_file(&self.tmp);
            let _ = fs::remove_dir_all(&self.tmp);
        }
    }
}

/// Writes `bytes` to `path` atomically.
pub fn write_file(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let t = TempPath::new(path);
    fs::write(t.path(), bytes)?;
    t.commit()
}

/// A directory being filled; on [`TempDir::commit`] it replaces `dest`.
///
/// `dest` may not exist, may be empty, or may hold only files this program writes there
/// (`is_ours` decides, by file name): such a directory is replaced as a whole (moved aside, the
/// new one renamed in, the old one removed). A directory holding anything else is refused, so a
/// user's files are never deleted.
#[derive(Debug)]
pub struct TempDir {
    tmp: TempPath,
}

impl TempDir {
    /// Creates the temporary sibling directory of `dest`.
    pub fn create(dest: &Path) -> io::Result<TempDir> {
        let tmp = TempPath::new(dest);
        let _ = fs::remove_dir_all(tmp.path());
        fs::create_dir_all(tmp.path())?;
        Ok(TempDir { tmp })
    }

    /// The directory to write into now.
    pub fn path(&self) -> &Path {
        self.tmp.path()
    }

    /// Puts the finished directory at `dest`.
    pub fn commit(self, is_ours: impl Fn(&str) -> bool) -> io::Result<()> {
        let dest = self.tmp.dest.clone();
        if !replaceable(&dest, &is_ours)? {
            return self.tmp.commit();
        }
        let old = temp_sibling(&dest.with_file_name(format!(
            "{}.old",
            dest.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
        )));
        fs::rename(&dest, &old)?;
        if let Err(e) = fs::rename(self.tmp.path(), &dest) {
            let _ = fs::rename(&old, &dest);
            return Err(e);
        }
        let mut tmp = self.tmp;
        tmp.done = true;
        let _ = fs::remove_dir_all(&old);
        Ok(())
    }
}

/// Whether `dest` may be replaced by a directory this program writes: `Ok(false)` when it does
/// not exist, `Ok(true)` when it is a directory holding only files `is_ours` accepts, an error
/// otherwise (so a command can refuse before doing any work).
pub fn replaceable(dest: &Path, is_ours: &dyn Fn(&str) -> bool) -> io::Result<bool> {
    match fs::metadata(dest) {
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(false),
        Err(e) => return Err(e),
        Ok(m) if !m.is_dir() => {
            return Err(io::Error::new(
                io::ErrorKind::AlreadyExists,
                "exists and is not a directory",
            ));
        }
        Ok(_) => {}
    }
    for entry in fs::read_dir(dest)? {
        let entry = entry?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if !is_ours(&name) || !entry.file_type()?.is_file() {
            return Err(io::Error::new(
                io::ErrorKind::AlreadyExists,
                format!(
                    "directory already holds '{name}', which this command did not write; choose an empty or new directory"
                ),
            ));
        }
    }
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("visema-play-atomic-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn file_appears_whole_and_no_temp_is_left() {
        let d = scratch("file");
        let p = d.join("a.txt");
        write_file(&p, b"one").unwrap();
        write_file(&p, b"two").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"two");
        assert_eq!(fs::read_dir(&d).unwrap().count(), 1);
    }

    #[test]
    fn dropped_temp_leaves_nothing() {
        let d = scratch("drop");
        let p = d.join("b.bin");
        {
            let t = TempPath::new(&p);
            fs::write(t.path(), b"partial").unwrap();
        }
        assert_eq!(fs::read_dir(&d).unwrap().count(), 0);
    }

    #[test]
    fn dir_replaces_our_files_but_not_foreign_ones() {
        let d = scratch("dir");
        let dest = d.join("frames");
        let t = TempDir::create(&dest).unwrap();
        fs::write(t.path().join("frame_00000.png"), b"x").unwrap();
        t.commit(|n| n.starts_with("frame_")).unwrap();
        let t = TempDir::create(&dest).unwrap();
        fs::write(t.path().join("frame_00001.png"), b"y").unwrap();
        t.commit(|n| n.starts_with("frame_")).unwrap();
        let names: Vec<_> = fs::read_dir(&dest)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("frame_00001.png")]);
        fs::write(dest.join("notes.txt"), b"mine").unwrap();
        let t = TempDir::create(&dest).unwrap();
        assert!(t.commit(|n| n.starts_with("frame_")).is_err());
        assert!(dest.join("notes.txt").exists());
        // Nothing but the destination is left beside it.
        assert_eq!(fs::read_dir(&d).unwrap().count(), 1);
    }
}
