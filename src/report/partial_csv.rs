//! A benchmark's runs written as they finish, so that an interrupted sweep (a killed batch job,
//! Ctrl-C, a full disk) keeps every run it completed.

use std::fs::File;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{Context, Result};

/// A CSV file that rows are appended to, from any thread, one whole row per write.
pub struct PartialCsv {
    path: PathBuf,
    file: Mutex<File>,
    /// The first write error, reported by [`PartialCsv::check`].
    error: Mutex<Option<std::io::Error>>,
}

impl PartialCsv {
    /// Create (or truncate) `path` and write `header`. Fails at once if the file cannot be
    /// written, before any run is spent.
    pub fn create(path: &Path, header: &str) -> Result<Self> {
        let mut file =
            File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
        file.write_all(header.as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))?;
        Ok(Self {
            path: path.to_path_buf(),
            file: Mutex::new(file),
            error: Mutex::new(None),
        })
    }

    /// Append one row (which ends in a newline). A failed write is kept for
    /// [`PartialCsv::check`] and makes [`PartialCsv::failed`] true.
    pub fn append(&self, row: &str) {
        let written = self
            .file
            .lock()
            .expect("no panic holding it")
            .write_all(row.as_bytes());
        if let Err(e) = written {
            self.error
                .lock()
                .expect("no panic holding it")
                .get_or_insert(e);
        }
    }

    /// Whether a write has failed (the callers then stop starting runs).
    pub fn failed(&self) -> bool {
        self.error.lock().expect("no panic holding it").is_some()
    }

    /// The first write error, naming the file.
    pub fn check(&self) -> Result<()> {
        match self.error.lock().expect("no panic holding it").take() {
            Some(e) => Err(e).with_context(|| format!("cannot write {}", self.path.display())),
            None => Ok(()),
        }
    }

    /// Delete the file, once the complete results are written elsewhere.
    pub fn remove(self) -> Result<()> {
        drop(self.file);
        std::fs::remove_file(&self.path)
            .with_context(|| format!("cannot remove {}", self.path.display()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_from_several_threads_arrive_whole_and_remove_deletes_the_file() {
        let dir = std::env::temp_dir().join(format!("mammoth-partial-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("runs.partial.csv");
        let csv = PartialCsv::create(&path, "a,b\n").unwrap();
        std::thread::scope(|s| {
            for t in 0..4 {
                let csv = &csv;
                s.spawn(move || {
                    for i in 0..250 {
                        csv.append(&format!("{t},{i}\n"));
                    }
                });
            }
        });
        csv.check().unwrap();
        assert!(!csv.failed());
        let text = std::fs::read_to_string(&path).unwrap();
        let mut rows: Vec<&str> = text.lines().collect();
        assert_eq!(rows.remove(0), "a,b");
        rows.sort_unstable();
        let mut expected: Vec<String> = (0..4)
            .flat_map(|t| (0..250).map(move |i| format!("{t},{i}")))
            .collect();
        expected.sort_unstable();
        assert_eq!(rows, expected);
        csv.remove().unwrap();
        assert!(!path.exists());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_failed_write_is_reported_with_the_file_name() {
        // /dev/full accepts the open and fails every write with ENOSPC.
        let full = Path::new("/dev/full");
        if std::fs::metadata(full).is_err() {
            return;
        }
        assert!(PartialCsv::create(full, "a,b\n").is_err());
        // With nothing to write at creation, the first row fails.
        let csv = PartialCsv::create(full, "").unwrap();
        csv.append("1,2\n");
        assert!(csv.failed());
        let e = csv.check().expect_err("the write failed");
        assert!(format!("{e:#}").contains("/dev/full"), "{e:#}");
    }

    #[test]
    fn a_directory_that_does_not_exist_fails_before_any_run() {
        let path = std::env::temp_dir().join("mammoth-no-such-dir/x/runs.partial.csv");
        let e = PartialCsv::create(&path, "a\n")
            .err()
            .expect("cannot create");
        assert!(format!("{e:#}").contains("mammoth-no-such-dir"), "{e:#}");
    }
}
