//! `report.html` of a complete `reproduce`: every claim's verdict, every number beside the
//! paper's, the figures.

use std::path::Path;

use crate::error::Result;
use crate::report::html::{self, num, Page, Table};

/// The page of a complete `reproduce` in `dir`, before `report.json`.
pub fn page(dir: &Path, r: &crate::reproduce::Report) -> Result<Page> {
    let mut page = Page {
        title: "auger reproduce: the paper's results, calibrated and predicted".into(),
        subtitle: "\"Coupling vibration analysis of auger drilling system\": §3's cases and §4's field experiment".into(),
        rerun: html::rerun_command(),
        ..Default::default()
    };
    for c in &r.claims {
        let bracketed = c
            .verdict
            .as_deref()
            .map_or(String::new(), |v| format!(", bracketed: {v}"));
        page.verdict.push(format!(
            "{}{bracketed}: {}: {} ({})",
            c.outcome.name(),
            c.claim,
            crate::reproduce::claims::listed(&c.differences, 3, &c.unit, "; "),
            c.evidence
        ));
    }
    page.verdict.push(format!(
        "§3 ran the {} bit law; {}",
        r.section3.bit_law.name(),
        r.section3.better_fit
    ));
    page.tables.push(Table {
        caption: "Every number compared with the paper".into(),
        header: vec![
            "quantity".into(),
            "paper".into(),
            "auger".into(),
            "relative error".into(),
            "role".into(),
        ],
        rows: r
            .rows
            .iter()
            .map(|row| {
                vec![
                    row.quantity.clone(),
                    format!("{}", row.paper),
                    row.auger.map_or("n/a".into(), |a| num(a, 3)),
                    row.relative_error
                        .map_or("n/a".into(), |e| format!("{} %", num(100.0 * e, 1))),
                    row.role.to_string(),
                ]
            })
            .collect(),
    });
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| crate::Error::file(dir.display(), e))?
        .flatten()
        .filter_map(|e| e.file_name().to_str().map(str::to_string))
        .filter(|n| n.ends_with(".svg"))
        .collect();
    names.sort();
    let captions: Vec<(String, String)> = names
        .iter()
        .map(|n| (n.clone(), n.trim_end_matches(".svg").replace('_', " ")))
        .collect();
    let refs: Vec<(&str, &str)> = captions
        .iter()
        .map(|(a, b)| (a.as_str(), b.as_str()))
        .collect();
    page.add_figures(dir, &refs)?;
    page.ran = vec![
        ("version".into(), html::version()),
        ("backend".into(), r.backend.clone()),
        ("wall time".into(), format!("{:.1} s", r.wall_s)),
        (
            "calibrated".into(),
            format!(
                "§3: specific_energy_ratio {} ({} law); field: specific_energy_ratio {:.4}, steerability {:.5}, cylinder area {:.3e} m²",
                r.section3
                    .presets
                    .iter()
                    .map(|p| format!("{:.4} ({})", p.specific_energy_ratio, p.preset))
                    .collect::<Vec<_>>()
                    .join(", "),
                r.section3.bit_law.name(),
                r.calibration.specific_energy_ratio,
                r.calibration.field_steerability,
                r.calibration.field_cylinder_area_m2
            ),
        ),
    ];
    page.add_files(dir, &["report.json", "report.html"])?;
    page.completion =
        "report.json is written after this page: its presence marks the reproduction complete."
            .into();
    Ok(page)
}
