//! `auger merge` refuses a tampered or corrupt shard by name.

mod common;

use common::{assert_ok, auger, failure_text};

#[test]
fn merge_refuses_a_tampered_or_corrupt_shard_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("sweep.toml");
    std::fs::copy("sweeps/smoke.toml", &file).unwrap();
    for i in 0..2 {
        let o = auger()
            .args(["sweep", file.to_str().unwrap(), "--backend", "cpu"])
            .args(["--shard", &format!("{i}/2"), "--out"])
            .arg(dir.path().join(format!("shard-{i}")))
            .output()
            .unwrap();
        assert_ok(&o);
    }
    let part = dir.path().join("shard-1/instances.parquet");
    let manifest = dir.path().join("shard-1/manifest.json");
    let (good_part, good_manifest) = (
        std::fs::read(&part).unwrap(),
        std::fs::read_to_string(&manifest).unwrap(),
    );
    let restore = || {
        std::fs::write(&part, &good_part).unwrap();
        std::fs::write(&manifest, &good_manifest).unwrap();
    };
    let merge = |tag: &str| {
        auger()
            .args(["merge"])
            .arg(dir.path().join("shard-0"))
            .arg(dir.path().join("shard-1"))
            .arg("--out")
            .arg(dir.path().join(format!("merged-{tag}")))
            .output()
            .unwrap()
    };
    let refused = |tag: &str, expected: &str| {
        let o = merge(tag);
        let err = failure_text(&o);
        assert!(err.contains(expected), "{tag}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{tag}: one line: {err}");
        assert!(!dir
            .path()
            .join(format!("merged-{tag}/results.json"))
            .exists());
        restore();
    };
    // One byte of the part changed.
    let mut edited = good_part.clone();
    let middle = edited.len() / 2;
    edited[middle] ^= 0x40;
    std::fs::write(&part, &edited).unwrap();
    refused(
        "edited",
        "shard-1/instances.parquet: refused: its content changed",
    );
    // The part truncated, as by a full disk.
    std::fs::write(&part, &good_part[..good_part.len() - 100]).unwrap();
    refused("truncated", "shard-1/instances.parquet: refused:");
    // The manifest cut short.
    std::fs::write(&manifest, &good_manifest[..good_manifest.len() / 2]).unwrap();
    refused("manifest", "shard-1/manifest.json: refused: not a manifest");
    // An out-of-range shard index.
    let mut m: serde_json::Value = serde_json::from_str(&good_manifest).unwrap();
    m["shard"]["index"] = serde_json::json!(7);
    std::fs::write(&manifest, m.to_string()).unwrap();
    refused("index", "shard = 7/2");
    // Shard 0's part passed off as shard 1's, its manifest's size and checksum made to match:
    // the rows' indices give it away.
    let other = dir.path().join("shard-0/instances.parquet");
    std::fs::copy(&other, &part).unwrap();
    let mut m: serde_json::Value = serde_json::from_str(&good_manifest).unwrap();
    m["part_bytes"] = serde_json::json!(std::fs::metadata(&part).unwrap().len());
    m["part_sha256"] =
        serde_json::json!(auger::sweep::table::manifest::sha256_file(&part).unwrap());
    std::fs::write(&manifest, m.to_string()).unwrap();
    refused("swapped", "shard-1/instances.parquet: refused:");
    assert_ok(&merge("good"));
    // Into a shard's own folder: refused before anything of it is removed.
    let o = auger()
        .args(["merge"])
        .arg(dir.path().join("shard-0"))
        .arg(dir.path().join("shard-1"))
        .arg("--out")
        .arg(dir.path().join("shard-1"))
        .output()
        .unwrap();
    let err = failure_text(&o);
    assert!(
        err.contains("invalid --out") && err.contains("being merged"),
        "{err}"
    );
    assert_eq!(std::fs::read(&part).unwrap(), good_part);
}
