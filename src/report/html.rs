//! `report.html`: one self-contained page per complete run (no JavaScript, no network, inline
//! CSS, the run's SVG figures inlined), the verdict first, then warnings, tables, figures, what
//! ran and the files beside it with their checksums. Rendered by minijinja, which escapes every
//! value; only the run's own SVGs go in unescaped, after `clean_svg`.

use std::path::Path;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::output::atomic;

const TEMPLATE: &str = include_str!("templates/report.html");

/// A table: caption, header and rows of text (numbers rounded as on the console).
#[derive(Clone, Debug, Default, Serialize)]
pub struct Table {
    pub caption: String,
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Figure {
    pub file: String,
    pub caption: String,
    pub svg: String,
}

#[derive(Clone, Debug, Serialize)]
pub struct FileEntry {
    pub name: String,
    pub bytes: u64,
    pub sha256: String,
}

/// Everything a page shows.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Page {
    pub title: String,
    pub subtitle: String,
    /// What was decided, in words with its numbers, first.
    pub verdict: Vec<String>,
    pub warnings: Vec<String>,
    pub tables: Vec<Table>,
    pub figures: Vec<Figure>,
    /// (what, value) of the run: fingerprint, seed, version, backend and device, wall time.
    pub ran: Vec<(String, String)>,
    pub rerun: String,
    /// The input file verbatim (a sweep file, a calibration) and its name.
    pub input_name: String,
    pub input_text: String,
    pub files: Vec<FileEntry>,
    /// What the page cannot list (the completion marker written after it).
    pub completion: String,
}

impl Page {
    /// The figures `names` in `dir` (those present), each with its caption.
    pub fn add_figures(&mut self, dir: &Path, names: &[(&str, &str)]) -> Result<()> {
        for &(file, caption) in names {
            let path = dir.join(file);
            if let Ok(text) = std::fs::read_to_string(&path) {
                self.figures.push(Figure {
                    file: file.to_string(),
                    caption: caption.to_string(),
                    svg: clean_svg(&text).map_err(|e| Error::file(path.display(), e))?,
                });
            }
        }
        Ok(())
    }

    /// Every regular file of `dir` auger wrote (its output names), with size and SHA-256,
    /// except those in `skip`.
    pub fn add_files(&mut self, dir: &Path, skip: &[&str]) -> Result<()> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .map_err(|e| Error::file(dir.display(), e))?
            .flatten()
            .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
            .filter_map(|e| e.file_name().to_str().map(str::to_string))
            .filter(|n| crate::output::outdir::is_output_name(n) && !n.starts_with('.'))
            .filter(|n| !skip.contains(&n.as_str()))
            .collect();
        names.sort();
        for name in names {
            let path = dir.join(&name);
            let bytes = std::fs::metadata(&path)
                .map_err(|e| Error::file(path.display(), e))?
                .len();
            self.files.push(FileEntry {
                sha256: crate::sweep::table::manifest::sha256_file(&path)?,
                name,
                bytes,
            });
        }
        Ok(())
    }
}

/// The SVG a run wrote, ready to inline: from its `<svg` on (no XML prolog), refused if it
/// holds anything that could run or fetch (a script, an event handler, a link out).
pub fn clean_svg(text: &str) -> std::result::Result<String, String> {
    let start = text.find("<svg").ok_or("not an SVG")?;
    let svg = &text[start..];
    let lower = svg.to_ascii_lowercase();
    for bad in [
        "<script",
        "javascript:",
        " onload",
        " onclick",
        "href=\"http",
        "<foreignobject",
    ] {
        if lower.contains(bad) {
            return Err(format!("the figure holds {bad:?}: not inlined"));
        }
    }
    Ok(svg.to_string())
}

/// The command line that reran this run, each argument shell-quoted where it needs it.
pub fn rerun_command() -> String {
    std::env::args()
        .enumerate()
        .map(|(k, a)| {
            let a = if k == 0 { "auger".to_string() } else { a };
            let plain = !a.is_empty()
                && a.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "-_./=,:+@%".contains(c));
            if plain {
                a
            } else {
                format!("'{}'", a.replace('\'', "'\\''"))
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The page as HTML.
pub fn render(page: &Page) -> Result<String> {
    let mut env = minijinja::Environment::new();
    env.add_template("report.html", TEMPLATE)
        .map_err(|e| Error::file("report.html template", e))?;
    let t = env
        .get_template("report.html")
        .map_err(|e| Error::file("report.html template", e))?;
    t.render(minijinja::context! { page => minijinja::value::Serde(page) })
        .map_err(|e| Error::file("report.html", e))
}

/// Writes `dir/report.html` atomically.
pub fn write(dir: &Path, page: &Page) -> Result<()> {
    atomic::write(&dir.join("report.html"), render(page)?.as_bytes())
}

/// A number rounded to `digits` decimals; "n/a" where it is not finite (never a NaN as 0).
pub fn num(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "n/a".into()
    }
}

/// The version and build of this auger, for "what ran".
pub fn version() -> String {
    format!("auger {}", env!("CARGO_PKG_VERSION"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_escaped_and_only_clean_svgs_go_in_whole() {
        let page = Page {
            title: "<script>alert(1)</script>".into(),
            verdict: vec!["a & b".into()],
            input_text: "name = \"</pre><img src=x onerror=alert(1)>\"".into(),
            input_name: "x.toml".into(),
            figures: vec![Figure {
                file: "f.svg".into(),
                caption: "<b>".into(),
                svg: clean_svg("<?xml version=\"1.0\"?>\n<svg><text>ok</text></svg>").unwrap(),
            }],
            ..Default::default()
        };
        let html = render(&page).unwrap();
        assert!(!html.contains("<script>"), "{html}");
        assert!(html.contains("&lt;script&gt;alert(1)&lt;"), "{html}");
        assert!(!html.contains("<img"), "{html}");
        assert!(html.contains("a &amp; b"));
        assert!(html.contains("<svg><text>ok</text></svg>"));
        assert!(!html.contains("<?xml"));
        assert!(clean_svg("<svg><script>x</script></svg>").is_err());
        assert!(clean_svg("<svg onload=\"x\"></svg>").is_err());
    }

    #[test]
    fn missing_numbers_are_not_zero() {
        assert_eq!(num(f64::NAN, 2), "n/a");
        assert_eq!(num(1.23456, 2), "1.23");
    }
}
