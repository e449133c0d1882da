//! A run owns its output folder: it takes a lock (two runs into one `--out` refuse rather than
//! mix their files), checks the folder is writable before computing anything, and removes the
//! outputs an earlier run left there, so nothing in it can pass for this run's result until
//! this run writes it.

use std::fs::File;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::output::atomic;

/// The lock file every run holds in its output folder.
pub const LOCK_NAME: &str = ".auger.lock";

/// Names auger writes into an output folder (a `*` matches any run of characters). Only these
/// are removed at the start of a run: anything else a user keeps there stays.
pub const OUTPUT_NAMES: &[&str] = &[
    "results.json",
    "instances.csv",
    "instances.parquet",
    "shard.json",
    "manifest.json",
    "summary.json",
    "timeseries.csv",
    "trails.svg",
    "radius_depth.svg",
    "radius_depth_group*.svg",
    "exceedance.svg",
    "peak_axial_velocity.svg",
    "sensitivity.json",
    "spacing.json",
    "stopping.json",
    "round.json",
    "spacing.svg",
    "sensitivity.csv",
    "sensitivity_*.svg",
    "drill.json",
    "drill.md",
    "depth_per_stabilizer.svg",
    "bracket.json",
    "bracket.md",
    "report.json",
    "report.md",
    "report.html",
    "radius_depth_f*.svg",
    "axial_velocity_f*.svg",
    "field_depth_per_stabilizer.svg",
    "spacing_exceedance.svg",
    ".*.tmp",
];

/// Whether `name` is one of the names auger writes into an output folder.
pub fn is_output_name(name: &str) -> bool {
    OUTPUT_NAMES.iter().any(|pat| matches(pat, name))
}

fn matches(pattern: &str, name: &str) -> bool {
    match pattern.split_once('*') {
        None => pattern == name,
        Some((head, tail)) => {
            name.len() >= head.len() + tail.len() && name.starts_with(head) && name.ends_with(tail)
        }
    }
}

/// A claimed output folder; the lock is held while this value lives.
#[derive(Debug)]
pub struct OutDir {
    pub path: PathBuf,
    _lock: File,
}

impl OutDir {
    /// Creates `dir`, takes its lock, proves it writable and removes earlier outputs of the
    /// names in `OUTPUT_NAMES`.
    pub fn claim(dir: &Path) -> Result<Self> {
        atomic::ensure_dir(dir)?;
        let lock_path = dir.join(LOCK_NAME);
        let lock = File::options()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock_path)
            .map_err(|e| Error::file(dir.display(), format!("not writable: {e}")))?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(Error::file(
                    dir.display(),
                    "another auger run is writing into this folder (choose another --out or wait)",
                ))
            }
            Err(std::fs::TryLockError::Error(e)) => {
                return Err(Error::file(dir.display(), format!("cannot lock: {e}")))
            }
        }
        let probe = dir.join(format!(".auger-probe-{}", std::process::id()));
        std::fs::write(&probe, b"")
            .and_then(|_| std::fs::remove_file(&probe))
            .map_err(|e| Error::file(dir.display(), format!("not writable: {e}")))?;
        let entries = std::fs::read_dir(dir).map_err(|e| Error::file(dir.display(), e))?;
        for entry in entries.flatten() {
            let name = entry.file_name();
            let Some(name) = name.to_str() else { continue };
            let ours = OUTPUT_NAMES.iter().any(|pat| matches(pat, name));
            if ours && entry.file_type().is_ok_and(|t| t.is_file()) {
                std::fs::remove_file(entry.path())
                    .map_err(|e| Error::file(entry.path().display(), e))?;
            }
        }
        Ok(OutDir {
            path: dir.to_path_buf(),
            _lock: lock,
        })
    }

    pub fn join(&self, name: &str) -> PathBuf {
        self.path.join(name)
    }
}

/// A run that writes one file (`auger calibrate --out FILE`) owns it as a run owns a folder:
/// before computing, the folder is made and proven writable and an earlier file at `path` is
/// removed, so an interrupted run leaves no earlier result that looks like this one's.
pub fn claim_file(path: &Path) -> Result<()> {
    if path.is_dir() {
        return Err(Error::file(path.display(), "is a folder; give a file name"));
    }
    let dir = match path.parent().filter(|d| !d.as_os_str().is_empty()) {
        Some(d) => d,
        None => Path::new("."),
    };
    atomic::ensure_dir(dir)?;
    let probe = dir.join(format!(".auger-probe-{}", std::process::id()));
    std::fs::write(&probe, b"")
        .and_then(|_| std::fs::remove_file(&probe))
        .map_err(|e| Error::file(dir.display(), format!("not writable: {e}")))?;
    match std::fs::remove_file(path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(Error::file(path.display(), e)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_match_whole_names() {
        assert!(matches(
            "radius_depth_group*.svg",
            "radius_depth_group14.svg"
        ));
        assert!(!matches("radius_depth_group*.svg", "radius_depth.svg"));
        assert!(matches(".*.tmp", ".results.json.12-0.tmp"));
        assert!(!matches("results.json", "results.json.bak"));
    }

    #[test]
    fn a_second_claim_is_refused_and_old_outputs_go() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("results.json"), "{}").unwrap();
        std::fs::write(dir.path().join("radius_depth_group9.svg"), "").unwrap();
        std::fs::write(dir.path().join("notes.txt"), "mine").unwrap();
        let held = OutDir::claim(dir.path()).unwrap();
        assert!(!dir.path().join("results.json").exists());
        assert!(!dir.path().join("radius_depth_group9.svg").exists());
        assert!(dir.path().join("notes.txt").exists());
        let e = OutDir::claim(dir.path()).unwrap_err().to_string();
        assert!(e.contains("another auger run"), "{e}");
        drop(held);
        OutDir::claim(dir.path()).unwrap();
    }
}
