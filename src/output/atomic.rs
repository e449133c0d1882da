//! Atomic writes: a temporary file beside the target, then a rename, so an interrupted run
//! never leaves a file that looks complete. Temporary names are unique per process and write
//! (two runs never share one), and the ones in flight are known so that a signal handler can
//! remove them (`remove_in_flight`).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

use crate::error::{Error, Result};

static COUNTER: AtomicU64 = AtomicU64::new(0);
static IN_FLIGHT: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// `.NAME.PID-K.tmp` beside `path`: hidden, unique, and never mistaken for an output.
fn temporary_name(path: &Path) -> PathBuf {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let k = COUNTER.fetch_add(1, Ordering::Relaxed);
    path.with_file_name(format!(".{name}.{}-{k}.tmp", std::process::id()))
}

pub fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = temporary_name(path);
    IN_FLIGHT.lock().expect("in-flight list").push(tmp.clone());
    let result = (|| {
        let mut f = std::fs::File::create(&tmp).map_err(|e| Error::file(tmp.display(), e))?;
        f.write_all(bytes)
            .map_err(|e| Error::file(tmp.display(), e))?;
        f.sync_all().map_err(|e| Error::file(tmp.display(), e))?;
        std::fs::rename(&tmp, path).map_err(|e| Error::file(path.display(), e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    IN_FLIGHT
        .lock()
        .expect("in-flight list")
        .retain(|p| p != &tmp);
    result
}

/// A file written in pieces (a streamed table) under its temporary name, renamed onto `dest` by
/// `commit`; dropped uncommitted (an error, a panic), the temporary file is removed.
pub struct Pending {
    pub tmp: PathBuf,
    dest: PathBuf,
    committed: bool,
}

impl Pending {
    /// Creates the temporary file for `dest` and registers it as in flight.
    pub fn begin(dest: &Path) -> Result<(Self, std::fs::File)> {
        let tmp = temporary_name(dest);
        IN_FLIGHT.lock().expect("in-flight list").push(tmp.clone());
        let pending = Pending {
            tmp: tmp.clone(),
            dest: dest.to_path_buf(),
            committed: false,
        };
        let file = std::fs::File::create(&tmp).map_err(|e| Error::file(tmp.display(), e))?;
        Ok((pending, file))
    }

    /// Renames the finished file onto its destination.
    pub fn commit(mut self) -> Result<()> {
        std::fs::rename(&self.tmp, &self.dest).map_err(|e| Error::file(self.dest.display(), e))?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for Pending {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.tmp);
        }
        IN_FLIGHT
            .lock()
            .expect("in-flight list")
            .retain(|p| p != &self.tmp);
    }
}

pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    let text = serde_json::to_string_pretty(value).map_err(|e| Error::file(path.display(), e))?;
    write(path, format!("{text}\n").as_bytes())
}

/// Removes every temporary file still being written (called when a signal stops the run).
pub fn remove_in_flight() {
    if let Ok(list) = IN_FLIGHT.try_lock() {
        for p in list.iter() {
            let _ = std::fs::remove_file(p);
        }
    }
}

/// Creates the output folder (and parents).
pub fn ensure_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::file(dir.display(), e))
}
