//! An output folder that describes exactly one run: every file of the run is written into a
//! staging folder beside it, which replaces the old folder only once the run's files are all
//! written ([`OutputDir::commit`]). A run killed or failing part-way (a full disk) leaves the
//! old folder as it was; a finished run leaves only its own files (no plots of an older run
//! next to a `--no-plots` run's trajectory).
//!
//! Commands that write a run folder (simulate; the replay and study writers add their files
//! the same way) create one [`OutputDir`] before the simulation — so an unwritable place is
//! found before any work — write each file with [`OutputDir::write`] (or into
//! [`OutputDir::staging`] and then [`OutputDir::add`]), and list [`OutputDir::files`] in the
//! summary.

use super::atomic::clear_stale;
use super::WriteError;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Why an output folder cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum OutputDirError {
    #[error("cannot write the output folder {}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(
        "the output folder {} is not a run folder: it holds {names}, which no run wrote; \
         choose another `--out` or remove them",
        path.display()
    )]
    Foreign { path: PathBuf, names: String },
}

/// File names a run folder may hold besides the files its summary lists: the outputs of
/// earlier versions, which listed nothing.
fn is_run_output(name: &str) -> bool {
    name == "trajectory.csv"
        || name == "summary.json"
        || name == "replay.html"
        || name.ends_with(".png")
        || name.ends_with(".svg")
        || name.ends_with(".csv")
        || name.ends_with(".parquet")
        || name.ends_with(".mp4")
        || name.ends_with(".webm")
        || (name.starts_with('.') && name.contains(".tmp-"))
}

/// A run's output folder, staged until [`commit`](OutputDir::commit).
#[derive(Debug)]
pub struct OutputDir {
    target: PathBuf,
    staging: tempfile::TempDir,
    files: Vec<String>,
}

impl OutputDir {
    /// Prepares to write the folder `target`: creates its parent, checks that a folder already
    /// there is an earlier run's (or empty) — never someone's other files — and creates the
    /// staging folder `.NAME.staging-PID-XXXXXX` beside it. Staging folders of killed runs are
    /// removed. Call it before the simulation: an unwritable place fails here.
    pub fn create(target: &Path) -> Result<OutputDir, OutputDirError> {
        let io = |path: &Path| {
            let path = path.to_owned();
            move |source| OutputDirError::Io { path, source }
        };
        let name = target
            .file_name()
            .filter(|n| !n.is_empty() && *n != "." && *n != "..")
            .ok_or_else(|| OutputDirError::Io {
                path: target.to_owned(),
                source: std::io::Error::new(
                    std::io::ErrorKind::InvalidInput,
                    "the output folder must end in a folder name",
                ),
            })?
            .to_string_lossy()
            .into_owned();
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent).map_err(|e| {
            // "File exists" from a file where a folder of the path should be: say which.
            let file = parent
                .ancestors()
                .find(|a| std::fs::metadata(a).is_ok_and(|m| !m.is_dir()));
            match file {
                Some(file) => OutputDirError::Io {
                    path: file.to_owned(),
                    source: std::io::Error::new(
                        std::io::ErrorKind::AlreadyExists,
                        "it is a file, not a folder, so it cannot hold the output folder",
                    ),
                },
                None => io(&parent)(e),
            }
        })?;
        match std::fs::symlink_metadata(target) {
            Ok(meta) if meta.is_dir() => check_run_folder(target)?,
            Ok(_) => {
                return Err(OutputDirError::Io {
                    path: target.to_owned(),
                    source: std::io::Error::new(
                        std::io::ErrorKind::AlreadyExists,
                        "it exists and is not a folder",
                    ),
                })
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(io(target)(e)),
        }
        clear_stale(&parent, &format!(".{name}.staging-"));
        clear_stale(&parent, &format!(".{name}.old-"));
        let staging = tempfile::Builder::new()
            .prefix(&format!(".{name}.staging-{}-", std::process::id()))
            .tempdir_in(&parent)
            .map_err(io(&parent))?;
        Ok(OutputDir {
            target: target.to_owned(),
            staging,
            files: Vec::new(),
        })
    }

    /// The folder the run's files end up in.
    pub fn path(&self) -> &Path {
        &self.target
    }

    /// The staging folder, for writers that take a folder; [`add`](Self::add) what they write.
    pub fn staging(&self) -> &Path {
        self.staging.path()
    }

    /// Writes the file `name` (a plain file name) of the run, whole or not at all, and
    /// returns the path it will have once committed.
    pub fn write(
        &mut self,
        name: &str,
        write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
    ) -> Result<PathBuf, WriteError> {
        super::write_atomic(&self.staging.path().join(name), write).map_err(|e| WriteError {
            path: self.target.join(name),
            source: e.source,
        })?;
        self.add(name);
        Ok(self.target.join(name))
    }

    /// Records a file written directly into [`staging`](Self::staging), by its name or its
    /// path there; returns the path it will have once committed.
    pub fn add(&mut self, name: impl AsRef<Path>) -> PathBuf {
        let name = name.as_ref();
        let name = name
            .strip_prefix(self.staging.path())
            .unwrap_or(name)
            .to_string_lossy()
            .into_owned();
        if !self.files.contains(&name) {
            self.files.push(name.clone());
        }
        self.target.join(name)
    }

    /// The run's files so far, by name, in the order written (what summary.json lists).
    pub fn files(&self) -> &[String] {
        &self.files
    }

    /// Puts the staged folder in the place of the old one (renames within the parent: the
    /// old folder, if any, is set aside, the staging folder renamed into place, and the old
    /// one removed). Returns the folder's path.
    pub fn commit(self) -> Result<PathBuf, OutputDirError> {
        let OutputDir {
            target, staging, ..
        } = self;
        let io = |source| OutputDirError::Io {
            path: target.clone(),
            source,
        };
        let parent = staging
            .path()
            .parent()
            .expect("the staging folder was made in a parent")
            .to_owned();
        let name = target
            .file_name()
            .expect("checked in create")
            .to_string_lossy();
        let staged = staging.keep();
        let old = match std::fs::symlink_metadata(&target) {
            Ok(_) => {
                let old = tempfile::Builder::new()
                    .prefix(&format!(".{name}.old-{}-", std::process::id()))
                    .tempdir_in(&parent)
                    .map_err(io)?
                    .keep();
                if let Err(e) = std::fs::rename(&target, &old) {
                    let _ = std::fs::remove_dir(&old);
                    let _ = std::fs::remove_dir_all(&staged);
                    return Err(io(e));
                }
                Some(old)
            }
            Err(_) => None,
        };
        if let Err(e) = std::fs::rename(&staged, &target) {
            if let Some(old) = &old {
                let _ = std::fs::rename(old, &target);
            }
            let _ = std::fs::remove_dir_all(&staged);
            return Err(io(e));
        }
        if let Some(old) = old {
            let _ = std::fs::remove_dir_all(old);
        }
        Ok(target)
    }
}

/// An existing folder may be replaced if it is empty or a run folder: what it holds is listed
/// in its summary.json's `files`, or (older runs, which listed nothing) looks like run output.
fn check_run_folder(dir: &Path) -> Result<(), OutputDirError> {
    let listed: Vec<String> = std::fs::read(dir.join("summary.json"))
        .ok()
        .and_then(|bytes| serde_json::from_slice::<serde_json::Value>(&bytes).ok())
        .and_then(|v| {
            v.get("files")?.as_array().map(|files| {
                files
                    .iter()
                    .filter_map(|f| f.as_str().map(str::to_owned))
                    .collect()
            })
        })
        .unwrap_or_default();
    let entries = std::fs::read_dir(dir).map_err(|source| OutputDirError::Io {
        path: dir.to_owned(),
        source,
    })?;
    let mut foreign: Vec<String> = entries
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| !listed.contains(n) && !is_run_output(n))
        .collect();
    if foreign.is_empty() {
        return Ok(());
    }
    foreign.sort();
    let more = foreign.len().saturating_sub(5);
    foreign.truncate(5);
    let mut names = foreign
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ");
    if more > 0 {
        names.push_str(&format!(" and {more} more"));
    }
    Err(OutputDirError::Foreign {
        path: dir.to_owned(),
        names,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::atomic::tests::names;

    #[test]
    fn a_committed_folder_holds_only_the_new_runs_files() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("run");
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("energy.png"), "old plot").unwrap();
        std::fs::write(target.join("summary.json"), "{}").unwrap();
        let mut out = OutputDir::create(&target).unwrap();
        out.write("summary.json", |w| w.write_all(b"{\"new\": 1}"))
            .unwrap();
        assert_eq!(
            std::fs::read_to_string(target.join("summary.json")).unwrap(),
            "{}",
            "nothing changes before the commit"
        );
        assert_eq!(out.files(), ["summary.json"]);
        out.commit().unwrap();
        assert_eq!(names(&target), ["summary.json"]);
        assert_eq!(names(root.path()), ["run"], "no staging or old folder left");
    }

    #[test]
    fn an_abandoned_run_leaves_the_old_folder() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("run");
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("trajectory.csv"), "old").unwrap();
        {
            let mut out = OutputDir::create(&target).unwrap();
            out.write("trajectory.csv", |w| w.write_all(b"new"))
                .unwrap();
        }
        assert_eq!(names(root.path()), ["run"]);
        assert_eq!(
            std::fs::read_to_string(target.join("trajectory.csv")).unwrap(),
            "old"
        );
    }

    #[test]
    fn a_folder_of_other_files_is_not_replaced() {
        let root = tempfile::tempdir().unwrap();
        std::fs::write(root.path().join("thesis.tex"), "precious").unwrap();
        let err = OutputDir::create(root.path()).unwrap_err();
        assert!(err.to_string().contains("`thesis.tex`"), "{err}");
    }
}
