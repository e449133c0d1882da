//! `manifest.json`: what a finished run or shard leaves beside its `instances.parquet` so that
//! `auger merge` can trust it: the sweep (its file and fingerprint), the shard and its instance
//! range, the row count, and the part's size and SHA-256. Written last: a folder without it
//! holds no finished shard.

use std::io::Read;
use std::path::Path;

use serde::{Deserialize, Serialize};
use sha2::Digest;

use crate::error::{Error, Result};
use crate::sweep::plan::{Shard, SweepPlan};
use crate::sweep::schema::SweepFile;

pub const MANIFEST: &str = "manifest.json";
pub const PART: &str = "instances.parquet";

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Manifest {
    pub fingerprint: String,
    /// The sweep file itself, so a merge rebuilds the plan without it.
    pub sweep: SweepFile,
    pub shard: Shard,
    pub total_instances: u32,
    pub first: u32,
    pub end: u32,
    pub rows: u64,
    /// The part's file name, beside the manifest.
    pub part: String,
    pub part_bytes: u64,
    pub part_sha256: String,
}

/// SHA-256 of a file, streamed.
pub fn sha256_file(path: &Path) -> Result<String> {
    let mut f = std::fs::File::open(path).map_err(|e| Error::file(path.display(), e))?;
    let mut hash = sha2::Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = f
            .read(&mut buf)
            .map_err(|e| Error::file(path.display(), e))?;
        if n == 0 {
            break;
        }
        hash.update(&buf[..n]);
    }
    Ok(hash.finalize().iter().map(|b| format!("{b:02x}")).collect())
}

impl Manifest {
    /// The manifest of the part `dir/instances.parquet`, as written.
    pub fn of_part(
        plan: &SweepPlan,
        shard: Shard,
        range: std::ops::Range<u32>,
        dir: &Path,
    ) -> Result<Self> {
        let path = dir.join(PART);
        let bytes = std::fs::metadata(&path)
            .map_err(|e| Error::file(path.display(), e))?
            .len();
        Ok(Manifest {
            fingerprint: plan.fingerprint.clone(),
            sweep: plan.file.clone(),
            shard,
            total_instances: plan.total_instances(),
            first: range.start,
            end: range.end,
            rows: (range.end - range.start) as u64,
            part: PART.into(),
            part_bytes: bytes,
            part_sha256: sha256_file(&path)?,
        })
    }

    /// Writes the manifest of shard `shard`'s part `dir/instances.parquet` (0/1: a whole run's).
    pub fn write(plan: &SweepPlan, shard: Shard, dir: &Path) -> Result<()> {
        let m = Manifest::of_part(plan, shard, shard.range(plan.total_instances()), dir)?;
        crate::output::atomic::write_json(&dir.join(MANIFEST), &m)
    }

    /// Reads `dir/manifest.json`.
    pub fn read(dir: &Path) -> Result<Self> {
        let path = dir.join(MANIFEST);
        let text = std::fs::read_to_string(&path).map_err(|e| Error::file(path.display(), e))?;
        serde_json::from_str(&text)
            .map_err(|e| Error::file(path.display(), format!("refused: not a manifest: {e}")))
    }

    /// Every field checked against the sweep it names, and the part against its size and
    /// checksum; the error names the file and the problem.
    pub fn validate(&self, dir: &Path) -> Result<SweepPlan> {
        let path = dir.join(MANIFEST);
        let refuse = |why: String| Error::file(path.display(), format!("refused: {why}"));
        let plan =
            SweepPlan::new(self.sweep.clone()).map_err(|e| refuse(format!("its sweep: {e}")))?;
        if plan.fingerprint != self.fingerprint {
            return Err(refuse(format!(
                "its fingerprint {} is not its sweep's {}",
                self.fingerprint, plan.fingerprint
            )));
        }
        let total = plan.total_instances();
        if self.total_instances != total {
            return Err(refuse(format!(
                "total_instances = {} but its sweep has {total}",
                self.total_instances
            )));
        }
        if self.shard.count == 0 || self.shard.index >= self.shard.count {
            return Err(refuse(format!(
                "shard = {}/{} is not i/n with i < n",
                self.shard.index, self.shard.count
            )));
        }
        let range = self.shard.range(total);
        if (self.first, self.end) != (range.start, range.end) {
            return Err(refuse(format!(
                "instances {}..{} but shard {}/{} holds {}..{}",
                self.first, self.end, self.shard.index, self.shard.count, range.start, range.end
            )));
        }
        if self.rows != range.len() as u64 {
            return Err(refuse(format!(
                "{} rows for {} instances",
                self.rows,
                range.len()
            )));
        }
        if self.part != PART {
            return Err(refuse(format!("part = {:?}, expected {PART:?}", self.part)));
        }
        let part = dir.join(PART);
        let bytes = std::fs::metadata(&part)
            .map_err(|e| Error::file(part.display(), e))?
            .len();
        let refuse_part = |why: String| Error::file(part.display(), format!("refused: {why}"));
        if bytes != self.part_bytes {
            return Err(refuse_part(format!(
                "{bytes} bytes where its manifest says {} (truncated or replaced)",
                self.part_bytes
            )));
        }
        if sha256_file(&part)? != self.part_sha256 {
            return Err(refuse_part(
                "its content changed after it was written (checksum mismatch)".into(),
            ));
        }
        Ok(plan)
    }
}
