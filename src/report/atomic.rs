//! Atomic writes: a temporary file beside the target, then a rename, so an interrupted run
//! never leaves a file that looks complete.

use std::io::Write;
use std::path::Path;

use crate::error::{Error, Result};

pub fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    let mut f = std::fs::File::create(&tmp).map_err(|e| Error::file(tmp.display(), e))?;
    f.write_all(bytes)
        .map_err(|e| Error::file(tmp.display(), e))?;
    f.sync_all().map_err(|e| Error::file(tmp.display(), e))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::file(path.display(), e))
}

pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    let text = serde_json::to_string_pretty(value).map_err(|e| Error::file(path.display(), e))?;
    write(path, format!("{text}\n").as_bytes())
}

/// Creates the output folder (and parents).
pub fn ensure_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::file(dir.display(), e))
}
