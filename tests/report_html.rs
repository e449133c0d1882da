//! `report.html`, the page a run's user forwards: every number equals the run's JSON, values
//! from the user's files are escaped, nothing points outside the folder, and (in a real
//! browser, Debian's chromium-headless-shell) the tables and every figure render. The browser
//! test skips with the reason printed where no browser is installed, and fails instead with
//! AUGER_REQUIRE_BROWSER=1 (set by .ci/run); its screenshot is kept in target/.

mod common;

use std::path::Path;

use common::{assert_ok, auger};

/// A small sweep with a spacing study, in a file whose name and comment are hostile HTML.
fn hostile_sweep(dir: &Path) -> std::path::PathBuf {
    let text = "# </pre><script>alert('x')</script>\n[sweep]\ninstances = 6\nseed = 5\n\
                [overrides]\nduration_s = 0.6\nsettle_s = 0.2\n\
                [grid]\nstabilizer_spacing_m = [4.0, \"none\"]\n\
                [spacing_study]\nradius_limit_mm = 20.0\ntarget_probability = 0.2\n";
    let file = dir.join("<b>evil&.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.join("out");
    let o = auger()
        .args(["sweep", "--backend", "cpu", "--out"])
        .arg(&out)
        .arg(&file)
        .output()
        .unwrap();
    assert_ok(&o);
    out
}

/// The text of every `<td>` in order.
fn cells(html: &str) -> Vec<String> {
    html.split("<td>")
        .skip(1)
        .map(|c| c.split("</td>").next().unwrap().to_string())
        .collect()
}

#[test]
fn every_number_is_the_jsons_and_nothing_leaves_the_folder() {
    let dir = tempfile::tempdir().unwrap();
    let out = hostile_sweep(dir.path());
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let res: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("results.json")).unwrap()).unwrap();
    let td = cells(&html);
    // Each group's mean ± SE at each point, rounded as the console rounds it.
    for g in res["groups"].as_array().unwrap() {
        let r = &g["max_radius_mm"];
        for k in 0..r["mean"].as_array().unwrap().len() {
            let want = format!(
                "{:.1} ± {:.2}",
                r["mean"][k].as_f64().unwrap(),
                r["mean_se"][k].as_f64().unwrap()
            );
            assert!(td.contains(&want), "{want} not in the page's cells");
        }
    }
    for s in res["spacing_study"].as_array().unwrap() {
        for (p, ci) in s["exceedance_probability"]
            .as_array()
            .unwrap()
            .iter()
            .zip(s["exceedance_ci95"].as_array().unwrap())
        {
            let p = format!("{:.3}", p.as_f64().unwrap());
            let ci = format!(
                "[{:.3}, {:.3}]",
                ci[0].as_f64().unwrap(),
                ci[1].as_f64().unwrap()
            );
            assert!(td.contains(&p) && td.contains(&ci), "{p} {ci}");
        }
        let verdict = format!("recommended {}", s["recommendation"].as_str().unwrap());
        assert!(html.contains(&verdict), "{verdict}");
    }
    // The user's text is escaped: no script, the file name's tags shown as text.
    assert!(!html.contains("<script"), "a script got through");
    assert!(!html.contains("<b>evil"), "the file name's tag got through");
    assert!(
        html.contains("&lt;b&gt;evil&amp;"),
        "the file name is shown, escaped"
    );
    // Self-contained: no network, every link a file beside it, every figure inlined. (An
    // SVG's xmlns names its namespace; it fetches nothing.)
    let bare = html.replace("xmlns=\"http://www.w3.org/2000/svg\"", "");
    for bad in ["http://", "https://", "src=", "<link", "<script"] {
        assert!(!bare.contains(bad), "{bad} in the page");
    }
    for href in html.split("href=\"").skip(1) {
        let target = href.split('"').next().unwrap();
        assert!(
            !target.contains('/') && out.join(target).is_file(),
            "link {target} leaves the folder or is missing"
        );
    }
    let svgs = std::fs::read_dir(&out)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_str()
                .unwrap()
                .ends_with(".svg")
        })
        .count();
    assert_eq!(
        html.matches("<svg").count(),
        svgs,
        "every figure inlined once"
    );
    // The files table: each listed file's checksum is the file's.
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("manifest.json")).unwrap()).unwrap();
    let sha = auger::sweep::table::manifest::sha256_file(&out.join("instances.parquet")).unwrap();
    assert!(html.contains(&sha), "the table's checksum is listed");
    assert!(manifest.to_string().contains(&sha));
}

#[test]
fn optimize_spacing_and_drill_ahead_write_their_page_with_the_verdict_first() {
    let dir = tempfile::tempdir().unwrap();
    let (o, out) = common::command_on_text(
        "optimize-spacing",
        dir.path(),
        "opt",
        &common::optimize_small(),
        &[],
    );
    assert_ok(&o);
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let spacing: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("spacing.json")).unwrap()).unwrap();
    let rec = spacing["grid_points"][0]["recommendation"]
        .as_str()
        .unwrap();
    let verdict_at = html.find("<h2>Verdict</h2>").unwrap();
    let rec_at = html
        .find(&format!("recommended {rec}"))
        .expect("the recommendation");
    assert!(rec_at > verdict_at && rec_at < html.find("<h2>Results</h2>").unwrap());
    let cal = dir.path().join("cal.json");
    let mut c = common::quick_calibration();
    c["field_duration_s"] = 0.6.into();
    std::fs::write(&cal, c.to_string()).unwrap();
    let drill = dir.path().join("drill");
    let o = auger()
        .args([
            "drill-ahead",
            "--backend",
            "cpu",
            "--holes",
            "2",
            "--max-sections",
            "3",
        ])
        .args(["--spacings", "4", "--calibration"])
        .arg(&cal)
        .arg("--out")
        .arg(&drill)
        .output()
        .unwrap();
    assert_ok(&o);
    let html = std::fs::read_to_string(drill.join("report.html")).unwrap();
    let md = std::fs::read_to_string(drill.join("drill.md")).unwrap();
    assert!(html.contains("This rests on 4 censored holes"), "{html}");
    assert!(md.contains("This rests on 4 censored holes"));
    assert!(html.contains("≥ 4.5"), "censored depth marked in the page");
}

#[test]
fn a_real_browser_renders_the_tables_and_every_figure() {
    let browser = ["chromium-headless-shell", "chromium"]
        .into_iter()
        .find(|b| {
            std::process::Command::new(b)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        });
    let Some(browser) = browser else {
        if std::env::var("AUGER_REQUIRE_BROWSER").as_deref() == Ok("1") {
            panic!(
                "AUGER_REQUIRE_BROWSER=1 but no chromium-headless-shell or chromium is installed"
            );
        }
        eprintln!("skipping: no chromium-headless-shell (set AUGER_REQUIRE_BROWSER=1 to make this a failure)");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let out = hostile_sweep(dir.path());
    let page = format!("file://{}", out.join("report.html").display());
    let run = |extra: &[&str]| {
        let profile = tempfile::tempdir().unwrap();
        let o = std::process::Command::new(browser)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
            ])
            .arg(format!("--user-data-dir={}", profile.path().display()))
            .args(extra)
            .arg(&page)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        o
    };
    let dom = String::from_utf8(run(&["--dump-dom"]).stdout).unwrap();
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert_eq!(
        dom.matches("<table").count(),
        html.matches("<table").count()
    );
    assert!(dom.matches("<table").count() >= 3, "the tables rendered");
    assert_eq!(
        dom.matches("<svg").count(),
        html.matches("<svg").count(),
        "every figure"
    );
    assert!(!dom.contains("<script"), "no script in the rendered page");
    let shot = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-screenshot.png");
    run(&[
        &format!("--screenshot={}", shot.display()),
        "--window-size=1280,3000",
    ]);
    let png = std::fs::read(&shot).unwrap();
    assert!(
        png.len() > 10_000 && png.starts_with(b"\x89PNG"),
        "a screenshot of the page"
    );
    eprintln!("screenshot: {}", shot.display());
}

#[test]
fn the_runs_warnings_are_on_its_page() {
    let dir = tempfile::tempdir().unwrap();
    let text = "[sweep]\ninstances = 2\n[overrides]\nduration_s = 0.6\nsettle_s = 0.2\nwall_friction = 0.9\n";
    let (o, out) = common::sweep_text(dir.path(), "odd", text, &[]);
    assert_ok(&o);
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let warnings = html
        .split("<h2>Warnings</h2>")
        .nth(1)
        .expect("a warnings section");
    assert!(
        warnings.contains("wall_friction = 0.9 is outside the plausible range"),
        "{warnings}"
    );
}
