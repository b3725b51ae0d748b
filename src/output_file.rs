//! Writing an output file (a recording, JSON metrics, the URDF) so that a failure never leaves a
//! half-written file, and so that `-`, a pipe or a device (`/dev/stdout`) works too.

use std::io::Write as _;
use std::path::Path;

/// Write `bytes` to `path`: `-` is standard output; a path that is a pipe, a terminal or another
/// non-regular file (`/dev/stdout`, a named pipe) is written in place; anything else goes through
/// a temporary file beside it and a rename, so that the old file stays whole until the new one
/// is. The temporary's name is this process's and this call's own, so that processes writing the
/// same file at once (the shards of a sweep writing its manifest) each replace it whole.
pub fn write(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    if path.as_os_str() == "-" {
        let mut out = std::io::stdout().lock();
        out.write_all(bytes)?;
        return out.flush();
    }
    // `metadata` follows symlinks, so /dev/stdout is judged by what it points at.
    if std::fs::metadata(path).is_ok_and(|m| !m.is_file()) {
        return std::fs::OpenOptions::new()
            .write(true)
            .open(path)?
            .write_all(bytes);
    }
    static WRITES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = WRITES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(path.file_name().unwrap_or_default());
    tmp_name.push(format!(".{}-{n}.tmp~", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_regular_file_is_replaced_whole_and_no_temporary_is_left() {
        let dir = std::env::temp_dir().join(format!("mammoth-output-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("out.json");
        std::fs::write(&path, "old").unwrap();
        write(&path, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["out.json"]);
    }

    #[test]
    fn writers_of_one_file_at_once_each_replace_it_whole() {
        // The shards of a sweep all write its manifest as they start.
        let dir = std::env::temp_dir().join(format!("mammoth-output-many-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("sweep.json");
        std::thread::scope(|s| {
            for t in 0..8 {
                let path = &path;
                s.spawn(move || {
                    for i in 0..50 {
                        write(path, format!("writer {t} write {i}").as_bytes()).unwrap();
                    }
                });
            }
        });
        assert!(
            std::fs::read_to_string(&path)
                .unwrap()
                .starts_with("writer ")
        );
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["sweep.json"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_device_is_written_in_place_not_replaced() {
        // /dev/null stands for /dev/stdout and pipes: renaming over it would replace the device.
        let null = Path::new("/dev/null");
        if std::fs::metadata(null).is_ok() {
            write(null, b"discarded").unwrap();
            assert!(!std::fs::metadata(null).unwrap().is_file());
        }
    }

    #[test]
    fn a_missing_directory_is_an_error() {
        let path = Path::new("/nonexistent-mammoth-dir/out.json");
        assert!(write(path, b"x").is_err());
    }
}
