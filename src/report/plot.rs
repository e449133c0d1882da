//! SVG plots (plotters' SVG backend, no fonts needed beyond its default).

use std::path::Path;

use plotters::prelude::*;

use crate::analysis::fit::ExpFit;
use crate::error::{Error, Result};

/// plotters' errors (and the key's) as this crate's, naming the plot's file.
trait Drawn<T> {
    fn drawn(self, path: &Path) -> Result<T>;
}

impl<T, E: std::fmt::Display> Drawn<T> for std::result::Result<T, E> {
    fn drawn(self, path: &Path) -> Result<T> {
        self.map_err(|e| Error::file(path.display(), e.to_string()))
    }
}

/// Draws into a white SVG of `size` pixels and writes it to `path` atomically.
fn svg_file(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend, plotters::coord::Shift>) -> Result<()>,
) -> Result<()> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).drawn(path)?;
        draw(&root)?;
        root.present().drawn(path)?;
    }
    crate::output::atomic::write(path, svg.as_bytes())
}

/// The largest magnitude an axis may reach: plotters' tick search steps through a range in
/// decades and never ends on a non-finite or zero-width one, so every axis passes `span`.
const AXIS_LIMIT: f64 = 1e12;

/// `lo..hi` when it is an axis plotters can tick: finite, within `AXIS_LIMIT`, and wider than
/// rounding; None otherwise (the caller draws `nothing_to_draw` instead).
fn span(lo: f64, hi: f64) -> Option<std::ops::Range<f64>> {
    let finite = lo.is_finite() && hi.is_finite();
    let bounded = lo.abs() <= AXIS_LIMIT && hi.abs() <= AXIS_LIMIT;
    let wide = hi - lo > 1e-9 * lo.abs().max(hi.abs()).max(1e-300);
    (finite && bounded && wide).then_some(lo..hi)
}

/// An empty chart whose caption says why nothing is drawn (no finite values, or a range no
/// axis can hold), so a degenerate result still gives a file that says so.
fn nothing_to_draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    path: &Path,
) -> Result<()> {
    let text = ("sans-serif", 14).into_font().color(&BLACK);
    area.draw(&Text::new(title.to_string(), (12, 12), text.clone()))
        .drawn(path)?;
    area.draw(&Text::new(
        "nothing to draw: the values are not finite or span no range".to_string(),
        (12, 40),
        text,
    ))
    .drawn(path)?;
    Ok(())
}

/// Tick labels of a categorical x axis with category k at x = k: its name there, nothing at
/// the ticks plotters puts in between.
fn category_label(names: &[String]) -> impl Fn(&f64) -> String + '_ {
    move |v| {
        let k = v.round();
        if (v - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < names.len() {
            names[k as usize].clone()
        } else {
            String::new()
        }
    }
}

/// A chart whose x axis is categories at 0, 1, … (ticks and labels only there).
struct CategoryAxes<'a> {
    title: &'a str,
    names: &'a [String],
    y: std::ops::Range<f64>,
    x_desc: &'a str,
    y_desc: &'a str,
}

type Chart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

impl CategoryAxes<'_> {
    fn chart<'a, 'b>(
        &self,
        area: &'a DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
        path: &Path,
    ) -> Result<Option<Chart<'a, 'b>>> {
        let n = self.names.len().max(1) as f64;
        let Some(y) = span(self.y.start, self.y.end) else {
            nothing_to_draw(area, self.title, path)?;
            return Ok(None);
        };
        let mut chart = ChartBuilder::on(area)
            .caption(self.title, ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(52)
            .build_cartesian_2d(-0.5..n - 0.5, y)
            .drawn(path)?;
        // Ticks only at the categories (plotters picks its own key points on an f64 axis).
        let label_of = category_label(self.names);
        chart
            .configure_mesh()
            .x_labels(self.names.len() * 2 + 1)
            .x_label_formatter(&label_of)
            .disable_x_mesh()
            .x_desc(self.x_desc)
            .y_desc(self.y_desc)
            .draw()
            .drawn(path)?;
        Ok(Some(chart))
    }
}

/// How a key entry is drawn.
#[derive(Clone, Copy)]
enum Mark {
    Line,
    Dot,
    Band,
    Whisker,
}

/// The key: one row per entry in a strip below the chart, so it never covers the data.
fn draw_key<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    entries: &[(String, RGBAColor, Mark)],
) -> std::result::Result<(), String> {
    let text = ("sans-serif", 12).into_font().color(&BLACK);
    for (k, (label, color, mark)) in entries.iter().enumerate() {
        let (x, y) = (60, 8 + 18 * k as i32);
        let c = *color;
        let r = match mark {
            Mark::Line => area.draw(&PathElement::new(
                vec![(x, y + 6), (x + 20, y + 6)],
                c.stroke_width(2),
            )),
            Mark::Dot => area.draw(&Circle::new((x + 10, y + 6), 4, c.filled())),
            Mark::Band => area.draw(&Rectangle::new([(x, y + 1), (x + 20, y + 11)], c.filled())),
            Mark::Whisker => area
                .draw(&PathElement::new(vec![(x + 10, y), (x + 10, y + 12)], c))
                .and_then(|_| area.draw(&PathElement::new(vec![(x + 6, y), (x + 14, y)], c)))
                .and_then(|_| {
                    area.draw(&PathElement::new(
                        vec![(x + 6, y + 12), (x + 14, y + 12)],
                        c,
                    ))
                }),
        };
        r.map_err(|e| e.to_string())?;
        area.draw(&Text::new(label.clone(), (x + 28, y), text.clone()))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The chart's area and the key strip under it, sized for `rows` entries.
fn with_key<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    rows: usize,
) -> (
    DrawingArea<DB, plotters::coord::Shift>,
    DrawingArea<DB, plotters::coord::Shift>,
) {
    let height = root.dim_in_pixel().1 as i32;
    root.split_vertically(height - 12 - 18 * rows as i32)
}

/// The measure points' trails on the x–z cross-section (like the paper's Fig. 6), in mm from
/// the hole's axis, each panel zoomed on its trail, with the hole wall (radius `wall_mm`)
/// where it falls in view and the trail's smallest gap to it in the caption.
pub fn trails(
    path: &Path,
    labels: &[String],
    trails: &[Vec<(f64, f64)>],
    wall_mm: f64,
) -> Result<()> {
    let n = trails.len().max(1);
    svg_file(path, (330 * n as u32, 380), |root| {
        let root = root
            .titled(
                &format!(
                    "blue: trail after settling, x and z from the hole axis (mm); grey: hole wall, r = {wall_mm:.1} mm"
                ),
                ("sans-serif", 14),
            )
            .drawn(path)?;
        let panels = root.split_evenly((1, n));
        for ((panel, trail), label) in panels.iter().zip(trails).zip(labels) {
            let (mut x0, mut x1, mut z0, mut z1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
            for &(x, z) in trail {
                (x0, x1, z0, z1) = (x0.min(x), x1.max(x), z0.min(z), z1.max(z));
            }
            if trail.is_empty() {
                (x0, x1, z0, z1) = (-wall_mm, wall_mm, -wall_mm, wall_mm);
            }
            // A square view (equal scales, so the trail's shape is true), at least 1 mm wide.
            let half = ((x1 - x0).max(z1 - z0) * 0.6).max(0.5);
            let (cx, cz) = ((x0 + x1) / 2.0, (z0 + z1) / 2.0);
            let gap = trail
                .iter()
                .map(|(x, z)| wall_mm - x.hypot(*z))
                .fold(f64::INFINITY, f64::min);
            let (Some(xr), Some(zr)) = (span(cx - half, cx + half), span(cz - half, cz + half))
            else {
                nothing_to_draw(panel, label, path)?;
                continue;
            };
            let mut chart = ChartBuilder::on(panel)
                .caption(
                    format!("{label}, smallest gap {gap:.2} mm"),
                    ("sans-serif", 13),
                )
                .margin(10)
                .x_label_area_size(30)
                .y_label_area_size(52)
                .build_cartesian_2d(xr, zr)
                .drawn(path)?;
            chart
                .configure_mesh()
                .x_labels(4)
                .y_labels(5)
                .x_label_formatter(&|v| format!("{v:.1}"))
                .y_label_formatter(&|v| format!("{v:.1}"))
                .x_desc("x (mm)")
                .y_desc("z (mm)")
                .draw()
                .drawn(path)?;
            chart
                .draw_series(LineSeries::new(trail.iter().copied(), BLUE.stroke_width(1)))
                .drawn(path)?;
            // The wall: only the arcs inside the view (plotters does not clip lines).
            let inside = |x: f64, z: f64| (x - cx).abs() <= half && (z - cz).abs() <= half;
            let circle: Vec<(f64, f64)> = (0..=4000)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / 4000.0;
                    (wall_mm * a.cos(), wall_mm * a.sin())
                })
                .collect();
            for arc in circle
                .split(|&(x, z)| !inside(x, z))
                .filter(|a| a.len() > 1)
            {
                chart
                    .draw_series(LineSeries::new(
                        arc.iter().copied(),
                        BLACK.mix(0.5).stroke_width(2),
                    ))
                    .drawn(path)?;
            }
        }
        Ok(())
    })
}

/// Maximum radius against depth with the exponential fit, and an optional P5–P95 band;
/// `dots` says what the dots are, for the key.
pub fn radius_depth(
    path: &Path,
    title: &str,
    depth_m: &[f64],
    (dots, radius_mm): (&str, &[f64]),
    band: Option<(&[f64], &[f64])>,
    fit: Option<&ExpFit>,
) -> Result<()> {
    let band_color = BLUE.mix(0.2);
    let mut key = vec![(dots.to_string(), BLUE.to_rgba(), Mark::Dot)];
    if band.is_some() {
        key.push((
            "P5–P95 band of the rods' max radius (mm)".into(),
            band_color,
            Mark::Band,
        ));
    }
    if let Some(f) = fit {
        key.push((
            format!(
                "fit r = {:.3} mm · exp({:.4}/m · d), R² = {:.3}",
                f.a_mm, f.b_per_m, f.r2
            ),
            RED.to_rgba(),
            Mark::Line,
        ));
    }
    svg_file(path, (560, 400 + 18 * key.len() as u32), |root| {
        let (plot_area, key_area) = with_key(root, key.len());
        let x_max = depth_m.iter().fold(1.0, |a: f64, &b| a.max(b)) * 1.1;
        // The fit's whole drawn range fits under the top: never clipped into a plateau.
        let fit_top = fit.map_or(0.0, |f| f.a_mm.max(f.a_mm * (f.b_per_m * x_max).exp()));
        let top = radius_mm
            .iter()
            .chain(band.map(|b| b.1).unwrap_or(&[]))
            .filter(|v| v.is_finite())
            .fold(1e-3f64.max(fit_top), |a: f64, &b| a.max(b))
            * 1.15;
        let (Some(xr), Some(yr)) = (span(0.0, x_max), span(0.0, top)) else {
            return nothing_to_draw(&plot_area, title, path);
        };
        let mut chart = ChartBuilder::on(&plot_area)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(32)
            .y_label_area_size(48)
            .build_cartesian_2d(xr, yr)
            .drawn(path)?;
        chart
            .configure_mesh()
            .x_desc("distance from drive d (m)")
            .y_desc("max radius (mm)")
            .draw()
            .drawn(path)?;
        if let Some((lo, hi)) = band {
            let poly: Vec<(f64, f64)> = depth_m
                .iter()
                .zip(hi)
                .map(|(&d, &h)| (d, h))
                .chain(depth_m.iter().zip(lo).rev().map(|(&d, &l)| (d, l)))
                .filter(|(_, v)| v.is_finite())
                .collect();
            chart
                .draw_series(std::iter::once(Polygon::new(poly, band_color.filled())))
                .drawn(path)?;
        }
        chart
            .draw_series(
                depth_m
                    .iter()
                    .zip(radius_mm)
                    .filter(|(_, r)| r.is_finite())
                    .map(|(&d, &r)| Circle::new((d, r), 4, BLUE.filled())),
            )
            .drawn(path)?;
        if let Some(f) = fit {
            let curve = (0..=100).map(|k| {
                let d = x_max * k as f64 / 100.0;
                (d, f.a_mm * (f.b_per_m * d).exp())
            });
            chart
                .draw_series(LineSeries::new(curve, RED.stroke_width(2)))
                .drawn(path)?;
        }
        draw_key(&key_area, &key).drawn(path)?;
        Ok(())
    })
}

/// One curve of an exceedance plot: per spacing level (None: no stabilizers) the probability
/// and its 95 % interval.
pub struct ExceedanceSeries {
    pub label: String,
    pub levels: Vec<(Option<f64>, f64, [f64; 2])>,
}

/// Exceedance probability against stabilizer spacing: the spacings as categories in order,
/// "none" as its own category at the right, not joined to the others by a line (it is not a
/// spacing); markers with the Wilson 95 % interval as whiskers.
pub fn exceedance(
    path: &Path,
    title: &str,
    radius_limit_mm: f64,
    target: Option<f64>,
    series: &[ExceedanceSeries],
) -> Result<()> {
    let mut spacings: Vec<f64> = series
        .iter()
        .flat_map(|s| s.levels.iter().filter_map(|l| l.0))
        .collect();
    spacings.sort_by(f64::total_cmp);
    spacings.dedup();
    let has_none = series
        .iter()
        .any(|s| s.levels.iter().any(|l| l.0.is_none()));
    let mut names: Vec<String> = spacings.iter().map(|s| format!("{s} m")).collect();
    if has_none {
        names.push("none".into());
    }
    let position = |s: Option<f64>| match s {
        Some(v) => spacings.iter().position(|&w| w == v).unwrap_or(0) as f64,
        None => spacings.len() as f64,
    };
    let mut key: Vec<(String, RGBAColor, Mark)> = series
        .iter()
        .enumerate()
        .map(|(k, s)| {
            (
                format!("{}: fraction of rods exceeding", s.label),
                Palette99::pick(k).to_rgba(),
                Mark::Dot,
            )
        })
        .collect();
    key.push((
        "whiskers: Wilson interval; \"none\" (no stabilizers) stands apart".into(),
        BLACK.to_rgba(),
        Mark::Whisker,
    ));
    if let Some(t) = target {
        key.push((
            format!("dashed: the target probability {t}"),
            BLACK.to_rgba(),
            Mark::Line,
        ));
    }
    let n = names.len().max(1) as f64;
    svg_file(path, (620, 400 + 18 * key.len() as u32), |root| {
        let (plot_area, key_area) = with_key(root, key.len());
        let y_desc = format!("P(max radius > {radius_limit_mm} mm)");
        let axes = CategoryAxes {
            title,
            names: &names,
            y: 0.0..1.05,
            x_desc: "stabilizer spacing",
            y_desc: &y_desc,
        };
        let Some(mut chart) = axes.chart(&plot_area, path)? else {
            return Ok(());
        };
        let m = series.len() as f64;
        for (k, s) in series.iter().enumerate() {
            let color = Palette99::pick(k).to_rgba();
            // Side by side within a category, so that the curves' whiskers do not overlap.
            let dx = if m > 1.0 {
                0.3 * (k as f64 / (m - 1.0) - 0.5)
            } else {
                0.0
            };
            let at = |l: &(Option<f64>, f64, [f64; 2])| position(l.0) + dx;
            let spaced: Vec<(f64, f64)> = s
                .levels
                .iter()
                .filter(|l| l.0.is_some())
                .map(|l| (at(l), l.1))
                .collect();
            chart
                .draw_series(LineSeries::new(spaced, color.stroke_width(2)))
                .drawn(path)?;
            chart
                .draw_series(s.levels.iter().map(|l| {
                    ErrorBar::new_vertical(at(l), l.2[0], l.1, l.2[1], color.stroke_width(1), 8)
                }))
                .drawn(path)?;
            chart
                .draw_series(
                    s.levels
                        .iter()
                        .map(|l| Circle::new((at(l), l.1), 4, color.filled())),
                )
                .drawn(path)?;
        }
        if let Some(t) = target {
            chart
                .draw_series(DashedLineSeries::new(
                    [(-0.5, t), (n - 0.5, t)],
                    6,
                    4,
                    BLACK.stroke_width(1),
                ))
                .drawn(path)?;
        }
        draw_key(&key_area, &key).drawn(path)?;
        Ok(())
    })
}

/// Sobol' indices of one output as bars: per factor S1 and ST side by side with their
/// intervals as whiskers, the factors sorted by ST (largest first).
pub fn sensitivity_bars(
    path: &Path,
    title: &str,
    confidence: f64,
    bars: &mut [(
        String,
        crate::analysis::sobol::Estimate,
        crate::analysis::sobol::Estimate,
    )],
) -> Result<()> {
    bars.sort_by(|a, b| b.2.value.total_cmp(&a.2.value));
    let s1_color = BLUE.mix(0.6);
    let st_color = RED.mix(0.6);
    let key = vec![
        (
            "S1: first-order index (the factor alone)".to_string(),
            s1_color,
            Mark::Band,
        ),
        (
            "ST: total index (with all its interactions)".to_string(),
            st_color,
            Mark::Band,
        ),
        (
            format!("whiskers: {:.0} % bootstrap interval", 100.0 * confidence),
            BLACK.to_rgba(),
            Mark::Whisker,
        ),
    ];
    let finite = |v: f64| if v.is_finite() { v } else { 0.0 };
    let lo = bars
        .iter()
        .flat_map(|(_, a, b)| [a.ci[0], b.ci[0], a.value, b.value])
        .map(finite)
        .fold(0.0f64, f64::min);
    let hi = bars
        .iter()
        .flat_map(|(_, a, b)| [a.ci[1], b.ci[1], a.value, b.value])
        .map(finite)
        .fold(1.0f64, f64::max);
    let names: Vec<String> = bars.iter().map(|b| b.0.clone()).collect();
    // Room for the longest factor name under each pair of bars (about 6 px a character).
    let longest = names.iter().map(|n| n.chars().count()).max().unwrap_or(0) as u32;
    let width = (160 + (6 * longest + 12).max(90) * bars.len() as u32).max(560);
    svg_file(path, (width, 420 + 18 * key.len() as u32), |root| {
        let (plot_area, key_area) = with_key(root, key.len());
        let axes = CategoryAxes {
            title,
            names: &names,
            y: lo - 0.05..hi + 0.05,
            x_desc: "factor (sorted by ST)",
            y_desc: "share of the output's variance",
        };
        let Some(mut chart) = axes.chart(&plot_area, path)? else {
            return Ok(());
        };
        for (k, (_, s1, st)) in bars.iter().enumerate() {
            let x = k as f64;
            for (e, dx, color) in [(s1, -0.2, s1_color), (st, 0.2, st_color)] {
                if !e.value.is_finite() {
                    continue;
                }
                let (a, b) = (x + dx - 0.17, x + dx + 0.17);
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(a, 0.0), (b, e.value)],
                        color.filled(),
                    )))
                    .drawn(path)?;
                if e.ci.iter().all(|v| v.is_finite()) {
                    chart
                        .draw_series(std::iter::once(ErrorBar::new_vertical(
                            x + dx,
                            e.ci[0],
                            e.value,
                            e.ci[1],
                            BLACK.stroke_width(1),
                            8,
                        )))
                        .drawn(path)?;
                }
            }
        }
        draw_key(&key_area, &key).drawn(path)?;
        Ok(())
    })
}

/// A line chart of several named series over a shared x, the names (with units) in the key.
pub fn lines(
    path: &Path,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[(String, Vec<(f64, f64)>)],
) -> Result<()> {
    let key: Vec<(String, RGBAColor, Mark)> = series
        .iter()
        .enumerate()
        .map(|(k, (name, _))| (name.clone(), Palette99::pick(k).to_rgba(), Mark::Line))
        .collect();
    svg_file(path, (560, 400 + 18 * key.len() as u32), |root| {
        let (plot_area, key_area) = with_key(root, key.len());
        let pts = series.iter().flat_map(|s| s.1.iter());
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, 0.0f64, 1e-9f64);
        for &(x, y) in pts.filter(|(x, y)| x.is_finite() && y.is_finite()) {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if x0 >= x1 {
            x0 -= 1.0;
            x1 += 1.0;
        }
        let (Some(xr), Some(yr)) = (span(x0, x1), span(y0 * 1.1, y1 * 1.1)) else {
            return nothing_to_draw(&plot_area, title, path);
        };
        let mut chart = ChartBuilder::on(&plot_area)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(32)
            .y_label_area_size(52)
            .build_cartesian_2d(xr, yr)
            .drawn(path)?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc(y_desc)
            .draw()
            .drawn(path)?;
        for (k, (_, pts)) in series.iter().enumerate() {
            let color = Palette99::pick(k).to_rgba();
            chart
                .draw_series(LineSeries::new(
                    pts.iter()
                        .copied()
                        .filter(|(x, y)| x.is_finite() && y.is_finite()),
                    color.stroke_width(2),
                ))
                .drawn(path)?;
        }
        draw_key(&key_area, &key).drawn(path)?;
        Ok(())
    })
}

/// Counts in equal bins over a range, filled value by value (a table's column streamed).
#[derive(Clone, Debug, PartialEq)]
pub struct Binned {
    pub lo: f64,
    pub hi: f64,
    pub counts: Vec<usize>,
}

impl Binned {
    /// Bins over `range` (the values' least and greatest; None, or one value: 0..1).
    pub fn new(range: Option<(f64, f64)>, bins: usize) -> Self {
        let (lo, hi) = match range {
            Some((lo, hi)) if lo < hi && span(lo, hi).is_some() => (lo, hi),
            _ => (0.0, 1.0),
        };
        Binned {
            lo,
            hi,
            counts: vec![0; bins.max(1)],
        }
    }

    pub fn add(&mut self, v: f64) {
        let bins = self.counts.len();
        let w = (self.hi - self.lo) / bins as f64;
        let k = (((v - self.lo) / w) as usize).min(bins - 1);
        self.counts[k] += 1;
    }
}

/// A histogram of binned counts.
pub fn histogram(path: &Path, title: &str, x_desc: &str, binned: &Binned) -> Result<()> {
    svg_file(path, (560, 380), |root| {
        let (lo, hi, counts) = (binned.lo, binned.hi, &binned.counts);
        let w = (hi - lo) / counts.len() as f64;
        let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64;
        let Some(xr) = span(lo, hi) else {
            return nothing_to_draw(root, title, path);
        };
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(32)
            .y_label_area_size(48)
            .build_cartesian_2d(xr, 0.0..top * 1.1)
            .drawn(path)?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc("instances")
            .draw()
            .drawn(path)?;
        chart
            .draw_series(counts.iter().enumerate().map(|(k, &c)| {
                let x0 = lo + k as f64 * w;
                Rectangle::new([(x0, 0.0), (x0 + w, c as f64)], BLUE.mix(0.6).filled())
            }))
            .drawn(path)?;
        Ok(())
    })
}

/// The drill-ahead trade-off: mean reachable depth (with its 95 % interval) against spacing,
/// no stabilizers' depth as a level line, and the depth each stabilizer buys.
pub fn depth_tradeoff(
    path: &Path,
    rows: &[crate::drill::economy::Tradeoff],
    none_depth_m: f64,
) -> Result<()> {
    let at = |f: &dyn Fn(&crate::drill::economy::Tradeoff) -> f64| -> Vec<(f64, f64)> {
        rows.iter().map(|t| (t.spacing_m, f(t))).collect()
    };
    lines(
        path,
        "drill-ahead: reachable depth and what each stabilizer buys",
        "stabilizer spacing (m)",
        "m",
        &[
            (
                "mean depth where the holes leave the seam (m)".into(),
                at(&|t| t.depth_m.mean),
            ),
            (
                "its 95 % interval, lower (m)".into(),
                at(&|t| t.depth_m.ci95[0]),
            ),
            (
                "its 95 % interval, upper (m)".into(),
                at(&|t| t.depth_m.ci95[1]),
            ),
            (
                format!("no stabilizers: {none_depth_m:.1} m"),
                at(&|_| none_depth_m),
            ),
            (
                "depth gained over none per stabilizer (m)".into(),
                at(&|t| t.gain_per_stabilizer_m),
            ),
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pixel points of every polyline drawn in `color` (SVG `#RRGGBB`).
    fn polylines(svg: &str, color: &str) -> Vec<Vec<(f64, f64)>> {
        svg.lines()
            .filter(|l| l.starts_with("<polyline") && l.contains(&format!("stroke=\"{color}\"")))
            .map(|l| {
                let pts = l
                    .split("points=\"")
                    .nth(1)
                    .unwrap()
                    .split('"')
                    .next()
                    .unwrap();
                pts.split_whitespace()
                    .map(|p| {
                        let (x, y) = p.split_once(',').unwrap();
                        (x.parse().unwrap(), y.parse().unwrap())
                    })
                    .collect()
            })
            .collect()
    }

    /// The texts written (plotters puts each on the line after its `<text>` tag).
    fn texts(svg: &str) -> Vec<String> {
        let lines: Vec<&str> = svg.lines().collect();
        lines
            .windows(2)
            .filter(|w| w[0].starts_with("<text"))
            .map(|w| w[1].trim().to_string())
            .collect()
    }

    fn hex(c: RGBAColor) -> String {
        format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
    }

    #[test]
    fn exceedance_draws_none_as_its_own_category_not_joined_by_the_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("e.svg");
        let series = [ExceedanceSeries {
            label: "f = 3.7".into(),
            levels: vec![
                (Some(4.0), 0.1, [0.02, 0.4]),
                (Some(8.0), 0.5, [0.2, 0.8]),
                (None, 0.9, [0.6, 0.98]),
            ],
        }];
        exceedance(&path, "t", 25.0, None, &series).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        let color = hex(Palette99::pick(0).to_rgba());
        let lines = polylines(&svg, &color);
        // Whiskers are <line>s; the curve is the one polyline in the series' colour.
        assert_eq!(lines.len(), 1, "one curve: {lines:?}");
        assert_eq!(
            lines[0].len(),
            2,
            "the curve joins 4 m and 8 m only, not none"
        );
        // Three filled markers, in category order left to right, and one in the key.
        let markers: Vec<f64> = svg
            .lines()
            .filter(|l| l.starts_with("<circle") && l.contains(&format!("fill=\"{color}\"")))
            .map(|l| {
                l.split("cx=\"")
                    .nth(1)
                    .unwrap()
                    .split('"')
                    .next()
                    .unwrap()
                    .parse()
                    .unwrap()
            })
            .collect();
        assert_eq!(markers.len(), 4, "{markers:?}");
        assert!(
            markers[0] < markers[1] && markers[1] < markers[2],
            "{markers:?}"
        );
        for label in ["4 m", "8 m", "none"] {
            assert!(
                texts(&svg).iter().any(|t| t == label),
                "category label {label}"
            );
        }
        // Whiskers: a vertical stroke per level spanning its interval.
        let attr = |l: &str, name: &str| -> f64 {
            let v = l.split(&format!(" {name}=\"")).nth(1).unwrap();
            v.split('"').next().unwrap().parse().unwrap()
        };
        let vertical = svg
            .lines()
            .filter(|l| l.starts_with("<line") && l.contains(&format!("stroke=\"{color}\"")))
            .filter(|l| {
                attr(l, "x1") == attr(l, "x2") && (attr(l, "y1") - attr(l, "y2")).abs() > 10.0
            })
            .count();
        assert_eq!(vertical, 3, "one whisker per level");
    }

    #[test]
    fn the_fit_is_drawn_whole_not_clipped_into_a_plateau() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.svg");
        // The fit climbs well past the largest dot by the plot's right edge.
        let fit = ExpFit {
            a_mm: 1.0,
            b_per_m: 0.2,
            r2: 0.9,
            b_ci95: None,
        };
        let d = [4.0, 8.0, 12.0, 16.0, 20.0];
        let r = [2.0, 5.0, 11.0, 24.0, 54.0];
        radius_depth(&path, "t", &d, ("dots", &r), None, Some(&fit)).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        let curve = polylines(&svg, "#FF0000")
            .into_iter()
            .max_by_key(|l| l.len())
            .unwrap();
        let tail = &curve[curve.len() - 10..];
        assert!(
            tail.windows(2).all(|w| w[1].1 < w[0].1),
            "the fit still rises at the right edge: {tail:?}"
        );
    }

    #[test]
    fn trails_show_the_wall_near_the_trail_and_the_gap_to_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.svg");
        // A trail 1 mm inside a 50 mm wall, at the bottom of the hole.
        let trail: Vec<(f64, f64)> = (0..50)
            .map(|k| (k as f64 * 0.1 - 2.5, -49.0 + 0.2 * (k as f64 * 0.3).sin()))
            .collect();
        let trail_gap: Vec<f64> = trail.iter().map(|(x, z)| 50.0 - x.hypot(*z)).collect();
        trails(&path, &["p1".into()], &[trail], 50.0).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        let gap = trail_gap.iter().fold(f64::INFINITY, |a, &b| a.min(b));
        let caption = format!("p1, smallest gap {gap:.2} mm");
        assert!(
            texts(&svg).contains(&caption),
            "caption with the gap: {:?}",
            texts(&svg)
        );
        let wall = polylines(&svg, "#000000")
            .into_iter()
            .filter(|l| l.len() > 10)
            .count();
        assert!(wall >= 1, "the wall arc is drawn");
    }

    /// Runs `draw` on its own thread and fails (instead of hanging the suite) if it has not
    /// returned within a minute: plotters' tick search never ends on a degenerate axis.
    fn returns(what: &str, draw: impl FnOnce() -> Result<()> + Send + 'static) {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || tx.send(draw()).ok());
        match rx.recv_timeout(std::time::Duration::from_secs(60)) {
            Ok(r) => r.unwrap_or_else(|e| panic!("{what}: {e}")),
            Err(_) => panic!("{what}: the plot did not return (an axis it cannot tick)"),
        }
    }

    #[test]
    fn non_finite_or_degenerate_values_give_a_captioned_empty_chart_not_a_hang() {
        let dir = tempfile::tempdir().unwrap();
        let cases: [(&str, Vec<(f64, f64)>); 5] = [
            ("nan", vec![(f64::NAN, f64::NAN), (2.0, f64::NAN)]),
            ("inf", vec![(1.0, f64::INFINITY), (2.0, 3.0)]),
            ("huge", vec![(1.0, 1e300), (2.0, -1e300)]),
            ("one x", vec![(4.0, 1.0), (4.0, 1.0)]),
            ("empty", vec![]),
        ];
        for (name, pts) in cases {
            let path = dir.path().join(format!("{name}.svg"));
            let p = path.clone();
            returns(name, move || {
                lines(&p, name, "x", "y", &[("series".into(), pts)])
            });
            let svg = std::fs::read_to_string(&path).unwrap();
            let drawn = texts(&svg);
            // A single x value widens to a range and still draws, as do the finite points of a
            // series with an infinite one; the rest say why nothing is drawn.
            if name == "one x" || name == "inf" {
                assert!(
                    !drawn.iter().any(|t| t.starts_with("nothing to draw")),
                    "{name}"
                );
            } else {
                assert!(
                    drawn.iter().any(|t| t.starts_with("nothing to draw")),
                    "{name}: {drawn:?}"
                );
            }
        }
        let path = dir.path().join("tradeoff.svg");
        returns("trade-off with no finite depth", move || {
            depth_tradeoff(&path, &[], f64::NAN)
        });
        let path = dir.path().join("hist.svg");
        returns("histogram of infinite values", move || {
            let mut b = Binned::new(Some((f64::NEG_INFINITY, f64::INFINITY)), 10);
            b.add(1.0);
            histogram(&path, "h", "x", &b)
        });
    }
}
