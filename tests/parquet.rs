//! `instances.parquet` read by pyarrow (an independent reader) holds the rows and values of
//! `instances.csv`: diverged rows' empty observables as nulls, a drawn hardness as its own
//! column, several row groups for a larger table.

mod common;

use common::{assert_ok, python_reference, sweep_text};

fn compare(test: &str, dir: &std::path::Path) -> Option<serde_json::Value> {
    let v = python_reference(test, "parquet_rows.py", &[dir.to_str().unwrap()])?;
    assert_eq!(v["rows"], v["csv_rows"]);
    assert_eq!(v["columns"], v["csv_columns"]);
    assert_eq!(v["mismatches"], serde_json::json!([]), "{v}");
    assert_eq!(v["compression"], "SNAPPY");
    Some(v)
}

#[test]
fn pyarrow_reads_the_csvs_rows_with_nulls_for_diverged_instances() {
    let dir = tempfile::tempdir().unwrap();
    // The second wall stiffness makes every rod diverge; allowed, so the tables are written.
    let text = "[sweep]\ninstances = 3\nseed = 4\nallow_coarse_dt = true\nallow_diverged = true\n\
                [overrides]\nduration_s = 1.2\nsettle_s = 0.2\n\
                [grid]\nwall_stiffness_per_hardness_n_per_m = [4.0e6, 1.0e10]\n\
                [random.hardness_f]\ndist = \"uniform\"\nlow = 2.5\nhigh = 4.5\n";
    let (o, out) = sweep_text(dir.path(), "diverged", text, &["--csv"]);
    assert_ok(&o);
    let test = "pyarrow_reads_the_csvs_rows_with_nulls_for_diverged_instances";
    let Some(v) = compare(test, &out) else {
        return;
    };
    assert_eq!(v["rows"], 6);
    let columns = v["columns"].as_array().unwrap();
    assert_eq!(
        columns.iter().filter(|c| *c == "hardness_f").count(),
        1,
        "{columns:?}"
    );
}

#[test]
fn a_larger_table_is_streamed_in_row_groups_under_half_a_kilobyte_a_rod() {
    let dir = tempfile::tempdir().unwrap();
    let rods = common::SHORT_RODS.replace(
        "duration_s = 0.6\nsettle_s = 0.2",
        "duration_s = 0.06\nsettle_s = 0.02",
    );
    let text =
        format!("[sweep]\ninstances = 2100\nseed = 1\n{rods}[grid]\nhardness_f = [4.65, 2.7]\n");
    let (o, out) = sweep_text(dir.path(), "large", &text, &["--csv"]);
    assert_ok(&o);
    let bytes = std::fs::metadata(out.join("instances.parquet"))
        .unwrap()
        .len();
    let per_rod = bytes as f64 / 4200.0;
    let csv = std::fs::metadata(out.join("instances.csv")).unwrap().len();
    println!(
        "instances.parquet: {bytes} bytes, {per_rod:.0} per rod; instances.csv: {:.0} per rod",
        csv as f64 / 4200.0
    );
    assert!(per_rod < 512.0);
    let Some(v) = compare("a_larger_table_is_streamed_in_row_groups", &out) else {
        return;
    };
    assert_eq!(v["rows"], 4200);
    assert_eq!(v["row_groups"], 2, "4096 rows per row group");
}
