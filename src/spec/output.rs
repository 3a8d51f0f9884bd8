//! Writing files: each atomically (a temporary file in the same directory, synced, then
//! renamed over the target), and sets of files that are written as one.

use std::path::Path;

/// Write `bytes` to `path` atomically: a temporary file in the same directory (created
/// if missing), synced, then renamed over the target. A reader sees the old file or the
/// new one, never part of either.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let name = path
        .file_name()
        .map_or("out".into(), |n| n.to_string_lossy().into_owned());
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Several files written as one: each atomically, and on the first failure the files this
/// set created are removed again (files it replaced keep their new content), so that a
/// full disk leaves no partial report behind.
#[derive(Debug, Default)]
pub struct FileSet {
    created: Vec<std::path::PathBuf>,
}

impl FileSet {
    pub fn write(&mut self, path: &Path, bytes: &[u8]) -> std::io::Result<()> {
        let existed = path.exists();
        match write_atomic(path, bytes) {
            Ok(()) => {
                if !existed {
                    self.created.push(path.to_path_buf());
                }
                Ok(())
            }
            Err(e) => {
                self.rollback();
                Err(e)
            }
        }
    }

    /// Remove every file this set created.
    pub fn rollback(&mut self) {
        for p in self.created.drain(..) {
            let _ = std::fs::remove_file(p);
        }
    }
}
