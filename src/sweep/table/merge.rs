//! Shards' tables into one run's: every manifest and part checked, then streamed in index
//! order.

use std::path::Path;

use crate::error::{Error, Result};
use crate::progress::Observer;
use crate::sweep::plan::SweepPlan;
use crate::sweep::table::manifest::{Manifest, MANIFEST, PART};
use crate::sweep::table::parquet::{TableReader, TableWriter};
use crate::sweep::table::InstanceTable;

/// Reads shard folders, checks each manifest and part (checksum, fingerprint, every field),
/// that they belong to one sweep and cover it, then streams the parts in index order into
/// `out/instances.parquet`, checking every row's index and group: returns the sweep.
pub fn merge_shards(
    dirs: &[std::path::PathBuf],
    out: &Path,
    observer: &dyn Observer,
) -> Result<SweepPlan> {
    let dirs_given = dirs.len();
    let mut shards: Vec<(Manifest, &std::path::PathBuf)> = vec![];
    let mut plan = None;
    for d in dirs {
        // A shard that failed or is still running has a folder but no manifest (it is written
        // last, atomically): it counts as missing, named below by its index.
        if !d.join(MANIFEST).exists() && d.is_dir() {
            observer.say(&format!(
                "{}: no {MANIFEST} (a failed or unfinished shard)",
                d.display()
            ));
            continue;
        }
        let m = Manifest::read(d)?;
        let p = m.validate(d)?;
        plan.get_or_insert(p);
        shards.push((m, d));
    }
    let Some(plan) = plan else {
        return Err(Error::invalid(
            "merge",
            format!("{} folders", dirs_given),
            &format!("no finished shard among them (each needs a {MANIFEST})"),
        ));
    };
    let fp = plan.fingerprint.clone();
    for (m, d) in &shards {
        if m.fingerprint != fp {
            return Err(Error::invalid(
                "fingerprint",
                &m.fingerprint,
                &format!(
                    "{} is from a different sweep file or seed (expected {fp})",
                    d.display()
                ),
            ));
        }
    }
    let count = shards[0].0.shard.count;
    let mut have = vec![false; count as usize];
    for (m, d) in &shards {
        if m.shard.count != count {
            return Err(Error::invalid(
                "shard",
                format!("{}/{}", m.shard.index, m.shard.count),
                &format!(
                    "{} was cut into {} shards, the others into {count} (a shard left from another submission?)",
                    d.display(),
                    m.shard.count
                ),
            ));
        }
        if std::mem::replace(&mut have[m.shard.index as usize], true) {
            return Err(Error::invalid(
                "shard",
                format!("{}/{count}", m.shard.index),
                &format!("given twice ({})", d.display()),
            ));
        }
    }
    let missing: Vec<String> = (0..count)
        .filter(|&i| !have[i as usize])
        .map(|i| i.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(Error::invalid(
            "shards",
            format!("{}/{count}", missing.join(",")),
            "missing: rerun these shards, then merge again",
        ));
    }
    shards.sort_by_key(|(m, _)| m.shard.index);
    let table = InstanceTable::new(&plan);
    let mut w = TableWriter::create(&out.join(PART), &table)?;
    for (m, d) in &shards {
        let path = d.join(PART);
        let reader = TableReader::open(&path, &table)?;
        let refuse = |why: String| Error::file(path.display(), format!("refused: {why}"));
        if reader.num_rows() != m.rows {
            return Err(refuse(format!(
                "{} rows where its manifest says {}",
                reader.num_rows(),
                m.rows
            )));
        }
        let mut next = m.first as i64;
        for g in 0..reader.row_groups() {
            let rows = reader.read(g, None)?;
            for (&index, &group) in rows.indices().iter().zip(rows.columns[1].ints()) {
                if index != next {
                    return Err(refuse(format!(
                        "row of instance {index} where {next} belongs"
                    )));
                }
                if group != plan.group_of(index as u32) as i64 {
                    return Err(refuse(format!(
                        "instance {index}: group = {group} (it is {})",
                        plan.group_of(index as u32)
                    )));
                }
                next += 1;
            }
            w.append(rows)?;
        }
        crate::memory::release_freed_memory();
    }
    w.finish()?;
    crate::memory::release_freed_memory();
    Ok(plan)
}
