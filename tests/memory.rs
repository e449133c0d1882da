//! A sweep's peak memory does not grow with its rods: the same sweep at 10⁴ and 10⁵ rods
//! (default chunks of 16 384), its peak resident set from getrusage. The in-memory table this
//! replaced grew 5.6 KB a rod: 10× the rods gave 5× the peak. (Not timed; its own test binary,
//! so no other child process counts.)

mod common;

use common::{assert_ok, auger};

/// The largest peak resident set (KB) of any child waited for so far.
fn children_peak_kb() -> i64 {
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: getrusage writes into the struct it is given.
    let rc = unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut usage) };
    assert_eq!(rc, 0);
    usage.ru_maxrss
}

#[test]
fn peak_memory_is_flat_in_the_number_of_rods() {
    let dir = tempfile::tempdir().unwrap();
    let mut peaks = vec![];
    // Smaller run first: the children's maximum after the larger one is then its own.
    for rods in [5000u32, 50_000] {
        let file = dir.path().join(format!("m{rods}.toml"));
        std::fs::write(
            &file,
            format!(
                "[sweep]\ninstances = {rods}\nseed = 2\n[overrides]\nduration_s = 0.02\nsettle_s = 0.01\n\
                 [random.clearance_m]\ndist = \"uniform\"\nlow = 0.045\nhigh = 0.055\n\
                 [grid]\nhardness_f = [4.65, 2.7]\n"
            ),
        )
        .unwrap();
        let o = auger()
            .args(["sweep", file.to_str().unwrap(), "--backend", "cpu", "--out"])
            .arg(dir.path().join(format!("o{rods}")))
            .output()
            .unwrap();
        assert_ok(&o);
        peaks.push(children_peak_kb());
    }
    let ratio = peaks[1] as f64 / peaks[0] as f64;
    println!(
        "peak resident set: {} KB at 10 000 rods, {} KB at 100 000 rods ({ratio:.2}x)",
        peaks[0], peaks[1]
    );
    assert!(ratio < 1.5, "peak memory grew {ratio:.2}x for 10x the rods");
}
