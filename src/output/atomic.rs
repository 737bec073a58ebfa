//! Files written whole or not at all, and the clearing of what killed writers left behind.

use super::WriteError;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes a file whole or not at all: `write` fills an [`AtomicFile`], which is then
/// committed.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    let mut file = AtomicFile::create(path)?;
    write(&mut file).map_err(|source| WriteError {
        path: path.to_owned(),
        source,
    })?;
    file.commit()
}

/// A file written whole or not at all: a temporary file `.NAME.tmp-PID-XXXXXX` in the same
/// directory ([`tempfile::NamedTempFile`]) that [`AtomicFile::commit`] syncs and then persists
/// (renames) over `path`; a rename within one directory is atomic on POSIX. Readers never see
/// a half-written file; dropped uncommitted (an error, a stop), the temporary is removed and
/// the old file is left in place. Temporaries of writers that were killed are removed first
/// ([`clear_stale`]). For a file written in one go, [`write_atomic`]; this type is for files
/// written over a long time (a study's results, as its runs finish).
#[derive(Debug)]
pub struct AtomicFile {
    path: PathBuf,
    out: std::io::BufWriter<tempfile::NamedTempFile>,
}

impl AtomicFile {
    /// Starts writing `path`.
    pub fn create(path: &Path) -> Result<AtomicFile, WriteError> {
        let error = |source| WriteError {
            path: path.to_owned(),
            source,
        };
        let dir = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let name = path.file_name().ok_or_else(|| {
            error(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "not a file name",
            ))
        })?;
        let prefix = format!(".{}.tmp-", name.to_string_lossy());
        clear_stale(dir, &prefix);
        let own_prefix = format!("{prefix}{}-", std::process::id());
        let mut builder = tempfile::Builder::new();
        builder.prefix(&own_prefix);
        // An output file as any other the user makes (0666 less the umask), not tempfile's
        // private 0600.
        #[cfg(unix)]
        builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
        let file = builder.tempfile_in(dir).map_err(error)?;
        Ok(AtomicFile {
            path: path.to_owned(),
            out: std::io::BufWriter::new(file),
        })
    }

    /// Syncs the file and puts it in place of `path`.
    pub fn commit(self) -> Result<(), WriteError> {
        let AtomicFile { path, out } = self;
        let result = (|| {
            let file = out.into_inner().map_err(|e| e.into_error())?;
            file.as_file().sync_all()?;
            // On failure the temporary is dropped, which removes it.
            file.persist(&path).map_err(|e| e.error)?;
            Ok(())
        })();
        result.map_err(|source| WriteError { path, source })
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.out.write(buf)
    }

    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        self.out.write_all(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}

/// Removes the entries of `dir` named `PREFIX<PID>…` whose process is no longer running
/// (a writer killed part-way), files or folders. Entries of live processes, and everything
/// when liveness cannot be told (no `/proc`), are left alone. Best effort: errors are ignored.
pub fn clear_stale(dir: &Path, prefix: &str) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(rest) = name.to_str().and_then(|n| n.strip_prefix(prefix)) else {
            continue;
        };
        let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
        let Ok(pid) = digits.parse::<u32>() else {
            continue;
        };
        if pid == std::process::id() || process_alive(pid) != Some(false) {
            continue;
        }
        let path = entry.path();
        let _ = match entry.file_type() {
            Ok(t) if t.is_dir() => std::fs::remove_dir_all(&path),
            _ => std::fs::remove_file(&path),
        };
    }
}

/// Whether process `pid` is running, where that can be told (Linux's `/proc`).
fn process_alive(pid: u32) -> Option<bool> {
    let proc = Path::new("/proc");
    if !proc.join("self").exists() {
        return None;
    }
    Some(proc.join(pid.to_string()).exists())
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// The names in `dir`, sorted (also used by the output folder's tests).
    pub(in crate::output) fn names(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn writes_whole_files_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        write_atomic(&path, |w| w.write_all(b"first")).unwrap();
        let failed = write_atomic(&path, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("disk full"))
        });
        assert!(failed.is_err());
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "first",
            "old file kept"
        );
        assert_eq!(names(dir.path()), ["a.txt"], "no temporary left behind");
    }

    #[test]
    fn an_uncommitted_file_leaves_the_old_one_and_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        write_atomic(&path, |w| w.write_all(b"first")).unwrap();
        let mut file = AtomicFile::create(&path).unwrap();
        file.write_all(b"half").unwrap();
        assert_eq!(names(dir.path()).len(), 2, "the temporary beside the file");
        drop(file);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "first");
        assert_eq!(names(dir.path()), ["a.txt"]);
        let mut file = AtomicFile::create(&path).unwrap();
        file.write_all(b"second").unwrap();
        file.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "second");
        assert_eq!(names(dir.path()), ["a.txt"]);
    }

    #[test]
    fn temporaries_of_dead_writers_are_cleared() {
        if process_alive(1).is_none() {
            return tumbleweed_testkit::skip("temporaries_of_dead_writers_are_cleared", "no /proc");
        }
        let dir = tempfile::tempdir().unwrap();
        // A PID far above any pid_max is never running; PID 1 always is.
        std::fs::write(dir.path().join(".a.txt.tmp-4294967295"), "old style").unwrap();
        std::fs::write(dir.path().join(".a.txt.tmp-4294967294-abc"), "killed").unwrap();
        std::fs::write(dir.path().join(".a.txt.tmp-1-abc"), "live").unwrap();
        std::fs::write(dir.path().join(".b.txt.tmp-4294967295"), "other file").unwrap();
        write_atomic(&dir.path().join("a.txt"), |w| w.write_all(b"new")).unwrap();
        assert_eq!(
            names(dir.path()),
            [".a.txt.tmp-1-abc", ".b.txt.tmp-4294967295", "a.txt"]
        );
    }
}
