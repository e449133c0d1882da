//! SVG plots (plotters' SVG backend, no fonts needed beyond its default).

use std::path::Path;

use plotters::prelude::*;

use crate::analysis::fit::ExpFit;
use crate::error::{Error, Result};

fn plot_err(path: &Path) -> impl Fn(String) -> Error + '_ {
    move |e| Error::file(path.display(), e)
}

/// The measure points' trails on the x–z cross-section (like the paper's Fig. 6), in mm about
/// each point's static position.
pub fn trails(path: &Path, labels: &[String], trails: &[Vec<(f64, f64)>]) -> Result<()> {
    let mut svg = String::new();
    {
        let n = trails.len().max(1);
        let root = SVGBackend::with_string(&mut svg, (300 * n as u32, 320)).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| plot_err(path)(e.to_string()))?;
        let panels = root.split_evenly((1, n));
        for ((panel, trail), label) in panels.iter().zip(trails).zip(labels) {
            let lim = trail
                .iter()
                .map(|(x, z)| x.abs().max(z.abs()))
                .fold(1e-3, f64::max)
                * 1.1;
            let mut chart = ChartBuilder::on(panel)
                .caption(label, ("sans-serif", 14))
                .margin(8)
                .x_label_area_size(28)
                .y_label_area_size(36)
                .build_cartesian_2d(-lim..lim, -lim..lim)
                .map_err(|e| plot_err(path)(e.to_string()))?;
            chart
                .configure_mesh()
                .x_desc("x (mm)")
                .y_desc("z (mm)")
                .draw()
                .map_err(|e| plot_err(path)(e.to_string()))?;
            chart
                .draw_series(LineSeries::new(trail.iter().copied(), BLUE.stroke_width(1)))
                .map_err(|e| plot_err(path)(e.to_string()))?;
        }
        root.present().map_err(|e| plot_err(path)(e.to_string()))?;
    }
    crate::report::atomic::write(path, svg.as_bytes())
}

/// Maximum radius against depth with the exponential fit, and an optional P5–P95 band.
pub fn radius_depth(
    path: &Path,
    title: &str,
    depth_m: &[f64],
    radius_mm: &[f64],
    band: Option<(&[f64], &[f64])>,
    fit: Option<&ExpFit>,
) -> Result<()> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (560, 380)).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| plot_err(path)(e.to_string()))?;
        let top = radius_mm
            .iter()
            .chain(band.map(|b| b.1).unwrap_or(&[]))
            .fold(1e-3, |a: f64, &b| a.max(b))
            * 1.15;
        let x_max = depth_m.iter().fold(1.0, |a: f64, &b| a.max(b)) * 1.1;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(32)
            .y_label_area_size(48)
            .build_cartesian_2d(0.0..x_max, 0.0..top)
            .map_err(|e| plot_err(path)(e.to_string()))?;
        chart
            .configure_mesh()
            .x_desc("distance from drive (m)")
            .y_desc("max radius (mm)")
            .draw()
            .map_err(|e| plot_err(path)(e.to_string()))?;
        if let Some((lo, hi)) = band {
            let poly: Vec<(f64, f64)> = depth_m
                .iter()
                .zip(hi)
                .map(|(&d, &h)| (d, h))
                .chain(depth_m.iter().zip(lo).rev().map(|(&d, &l)| (d, l)))
                .collect();
            chart
                .draw_series(std::iter::once(Polygon::new(poly, BLUE.mix(0.15).filled())))
                .map_err(|e| plot_err(path)(e.to_string()))?;
        }
        chart
            .draw_series(
                depth_m
                    .iter()
                    .zip(radius_mm)
                    .map(|(&d, &r)| Circle::new((d, r), 4, BLUE.filled())),
            )
            .map_err(|e| plot_err(path)(e.to_string()))?;
        if let Some(f) = fit {
            let curve = (0..=100).map(|k| {
                let d = x_max * k as f64 / 100.0;
                (d, (f.a_mm * (f.b_per_m * d).exp()).min(top))
            });
            chart
                .draw_series(LineSeries::new(curve, RED.stroke_width(2)))
                .map_err(|e| plot_err(path)(e.to_string()))?
                .label(format!("{:.3}·exp({:.4}·d)", f.a_mm, f.b_per_m));
            chart
                .configure_series_labels()
                .background_style(WHITE)
                .draw()
                .map_err(|e| plot_err(path)(e.to_string()))?;
        }
        root.present().map_err(|e| plot_err(path)(e.to_string()))?;
    }
    crate::report::atomic::write(path, svg.as_bytes())
}

/// A line chart of several named series over a shared x (exceedance vs spacing, and so on).
pub fn lines(
    path: &Path,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[(String, Vec<(f64, f64)>)],
) -> Result<()> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (560, 380)).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| plot_err(path)(e.to_string()))?;
        let pts = series.iter().flat_map(|s| s.1.iter());
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, 0.0f64, 1e-9f64);
        for &(x, y) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if x0 >= x1 {
            x0 -= 1.0;
            x1 += 1.0;
        }
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(32)
            .y_label_area_size(48)
            .build_cartesian_2d(x0..x1, y0 * 1.1..y1 * 1.1)
            .map_err(|e| plot_err(path)(e.to_string()))?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc(y_desc)
            .draw()
            .map_err(|e| plot_err(path)(e.to_string()))?;
        for (k, (name, pts)) in series.iter().enumerate() {
            let color = Palette99::pick(k).to_rgba();
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(2)))
                .map_err(|e| plot_err(path)(e.to_string()))?
                .label(name.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE)
            .border_style(BLACK)
            .draw()
            .map_err(|e| plot_err(path)(e.to_string()))?;
        root.present().map_err(|e| plot_err(path)(e.to_string()))?;
    }
    crate::report::atomic::write(path, svg.as_bytes())
}

/// A histogram of `values` in `bins` bins.
pub fn histogram(
    path: &Path,
    title: &str,
    x_desc: &str,
    values: &[f64],
    bins: usize,
) -> Result<()> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (560, 380)).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| plot_err(path)(e.to_string()))?;
        let lo = values.iter().copied().fold(f64::MAX, f64::min);
        let hi = values.iter().copied().fold(f64::MIN, f64::max);
        let (lo, hi) = if values.is_empty() || lo >= hi {
            (0.0, 1.0)
        } else {
            (lo, hi)
        };
        let w = (hi - lo) / bins as f64;
        let mut counts = vec![0usize; bins];
        for &v in values {
            let k = (((v - lo) / w) as usize).min(bins - 1);
            counts[k] += 1;
        }
        let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(32)
            .y_label_area_size(48)
            .build_cartesian_2d(lo..hi, 0.0..top * 1.1)
            .map_err(|e| plot_err(path)(e.to_string()))?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc("instances")
            .draw()
            .map_err(|e| plot_err(path)(e.to_string()))?;
        chart
            .draw_series(counts.iter().enumerate().map(|(k, &c)| {
                let x0 = lo + k as f64 * w;
                Rectangle::new([(x0, 0.0), (x0 + w, c as f64)], BLUE.mix(0.6).filled())
            }))
            .map_err(|e| plot_err(path)(e.to_string()))?;
        root.present().map_err(|e| plot_err(path)(e.to_string()))?;
    }
    crate::report::atomic::write(path, svg.as_bytes())
}
