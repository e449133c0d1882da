//! §4's field experiment as a model: the rod grows section by section (1.5 m). At each length L
//! the feed cylinder must push the bit's weight W₀ and the wall's axial friction along the rod
//! (the holes are horizontal, so gravity has no axial part), the friction from simulations of
//! that rod (several randomised instances per length and spacing, its time mean). The force is
//! smoothed over length by a quadratic least-squares fit F(L) = F₀ + b·L + c·L². The drilling
//! pressure is F/A over the feed cylinder's area A; drilling stops at the first section where its
//! increment over the first section, (F(L) − F(1.5 m))/A, reaches the limit. The limit is group
//! 4's increment (7 MPa) and A is fitted so that group 4 stops at 27 m (`calibrate.rs`); the
//! depths of groups 1–3 are predictions. By construction every group stops at about the limit's
//! increment, so the model cannot give Table 3's different increments: see docs/VALIDATION.md.

use serde::Serialize;

use crate::backend::Engine;
use crate::error::Result;
use crate::model::bit::CuttingLaw;
use crate::model::instance::InstanceParams;
use crate::reproduce::{every_ten_seconds, paper, Log};
use crate::setup::Tables;
use crate::Params;

/// How the field runs are sized.
#[derive(Clone, Debug, Serialize)]
pub struct FieldModel {
    /// Rod lengths simulated: sections 1..=max_sections.
    pub max_sections: u32,
    /// Randomised instances per (length, spacing).
    pub instances: u32,
    pub duration_s: f64,
    pub settle_s: f64,
    pub seed: u64,
}

/// One length of one spacing: the mean forces the cylinder pushes against.
#[derive(Clone, Debug, Serialize)]
pub struct LengthPoint {
    pub length_m: f64,
    pub friction_n: f64,
    pub friction_se_n: f64,
    pub bit_n: f64,
    pub force_n: f64,
}

/// One spacing's force curve and its quadratic fit.
#[derive(Clone, Debug, Serialize)]
pub struct FieldCurve {
    pub spacing_m: Option<f64>,
    pub points: Vec<LengthPoint>,
    /// F(L) = coef[0] + coef[1]·L + coef[2]·L² (N).
    pub coef: [f64; 3],
}

impl FieldCurve {
    pub fn force(&self, length_m: f64) -> f64 {
        let [a, b, c] = self.coef;
        a + b * length_m + c * length_m * length_m
    }

    /// The force's increase from the first section to `length_m` (N), on the fitted curve.
    pub fn increase(&self, length_m: f64) -> f64 {
        self.force(length_m) - self.force(paper::FIELD_SECTION_M)
    }

    /// The first whole section at which the increase reaches `limit_n`, or None within `max_m`.
    pub fn stop_depth(&self, limit_n: f64, max_m: f64) -> Option<f64> {
        let s = paper::FIELD_SECTION_M;
        (2..)
            .map(|k| k as f64 * s)
            .take_while(|&l| l <= max_m + 1e-9)
            .find(|&l| self.increase(l) >= limit_n)
    }
}

/// The rod of length `length_m` in the field's conditions, with cells of about the paper's
/// length (48.2 m / 40) and one measure point at mid-length.
pub fn field_params(length_m: f64, specific_energy_ratio: f64, m: &FieldModel) -> Result<Params> {
    let mut p = Params::paper();
    let cell = p.length_m / p.cells as f64;
    p.length_m = length_m;
    p.cells = ((length_m / cell).round() as u32).clamp(4, 128);
    p.measure_points_m = vec![0.5 * length_m];
    p.hardness_f = paper::FIELD_HARDNESS;
    // The holes are horizontal, along the strike of the 8° seam (auger mining): the rod's axis is
    // level, so the dip puts no weight along it and does not enter the model.
    p.incline_deg = 0.0;
    p.specific_energy_ratio = specific_energy_ratio;
    p.duration_s = m.duration_s;
    p.settle_s = m.settle_s;
    p.validate()?;
    Ok(p)
}

/// Least-squares quadratic through (x, y).
fn quadratic_fit(x: &[f64], y: &[f64]) -> [f64; 3] {
    // Normal equations of [1, x, x²], solved by Cramer's rule (3×3, well scaled for x ≤ 60 m).
    let mut s = [0.0f64; 5];
    let mut t = [0.0f64; 3];
    for (&xi, &yi) in x.iter().zip(y) {
        let mut p = 1.0;
        for k in 0..5 {
            s[k] += p;
            if k < 3 {
                t[k] += p * yi;
            }
            p *= xi;
        }
    }
    let m = [[s[0], s[1], s[2]], [s[1], s[2], s[3]], [s[2], s[3], s[4]]];
    let det = |a: [[f64; 3]; 3]| {
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    };
    let d = det(m);
    let mut out = [0.0; 3];
    for (j, o) in out.iter_mut().enumerate() {
        let mut mj = m;
        for (i, row) in mj.iter_mut().enumerate() {
            row[j] = t[i];
        }
        *o = det(mj) / d;
    }
    out
}

impl FieldModel {
    pub fn max_length_m(&self) -> f64 {
        self.max_sections as f64 * paper::FIELD_SECTION_M
    }

    /// The force curves of the four field groups (spacings 4, 6, 8 m and none), in that order.
    pub fn curves(
        &self,
        engine: &Engine,
        specific_energy_ratio: f64,
        log: &Log,
    ) -> Result<Vec<FieldCurve>> {
        let spacings = paper::FIELD_SPACINGS_M;
        // Lengths are independent: on the CPU they run side by side (each is one small batch).
        let finished = std::sync::atomic::AtomicU32::new(0);
        let progress = every_ten_seconds(log, "field rod lengths", self.max_sections as u64);
        let per_length = |k: u32| -> Result<Vec<LengthPoint>> {
            let length = k as f64 * paper::FIELD_SECTION_M;
            let p = field_params(length, specific_energy_ratio, self)?;
            let tables = Tables::<f32>::new(&p);
            let mut params = vec![];
            for (g, s) in spacings.iter().enumerate() {
                let mut q = p.clone();
                q.stabilizer_spacing_m = *s;
                q.validate()?;
                for i in 0..self.instances {
                    let index = k * 1000 + g as u32 * 100 + i;
                    params.push(InstanceParams::new(&q, self.seed, index));
                }
            }
            let obs = engine.run(&tables, &params, &|_| {})?;
            progress(1 + finished.fetch_add(1, std::sync::atomic::Ordering::Relaxed) as u64);
            let bit = CuttingLaw::new(&p).weight_on_bit_n;
            Ok(obs
                .chunks(self.instances as usize)
                .map(|chunk| {
                    let f: Vec<f64> = chunk.iter().map(|o| o.mean_feed_friction_n).collect();
                    let n = f.len() as f64;
                    let mean = f.iter().sum::<f64>() / n;
                    let var =
                        f.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
                    LengthPoint {
                        length_m: length,
                        friction_n: mean,
                        friction_se_n: (var / n).sqrt(),
                        bit_n: bit,
                        force_n: bit + mean,
                    }
                })
                .collect())
        };
        let lengths: Vec<u32> = (1..=self.max_sections).collect();
        let by_length = engine.run_jobs(&lengths, |&k| per_length(k))?;
        let mut points: Vec<Vec<LengthPoint>> = vec![vec![]; spacings.len()];
        for row in by_length {
            for (g, pt) in row.into_iter().enumerate() {
                points[g].push(pt);
            }
        }
        Ok(spacings
            .iter()
            .zip(points)
            .map(|(s, pts)| {
                let x: Vec<f64> = pts.iter().map(|p| p.length_m).collect();
                let y: Vec<f64> = pts.iter().map(|p| p.force_n).collect();
                FieldCurve {
                    spacing_m: *s,
                    coef: quadratic_fit(&x, &y),
                    points: pts,
                }
            })
            .collect())
    }
}

/// One group's prediction.
#[derive(Clone, Debug, Serialize)]
pub struct FieldPrediction {
    pub spacing_m: Option<f64>,
    /// None: the rise never reached the limit within the simulated lengths.
    pub depth_m: Option<f64>,
    pub pressure_increment_mpa: Option<f64>,
}

/// Group `curve`'s stop with a pressure limit `limit_mpa` on a cylinder of `area_m2`.
pub fn predict(curve: &FieldCurve, limit_mpa: f64, area_m2: f64, max_m: f64) -> FieldPrediction {
    let depth = curve.stop_depth(limit_mpa * 1e6 * area_m2, max_m);
    FieldPrediction {
        spacing_m: curve.spacing_m,
        depth_m: depth,
        pressure_increment_mpa: depth.map(|d| curve.increase(d) / area_m2 / 1e6),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadratic_fit_recovers_a_parabola() {
        let x: Vec<f64> = (1..20).map(|k| 1.5 * k as f64).collect();
        let y: Vec<f64> = x.iter().map(|&l| 3.0 - 2.0 * l + 0.25 * l * l).collect();
        let c = quadratic_fit(&x, &y);
        assert!(
            (c[0] - 3.0).abs() < 1e-6 && (c[1] + 2.0).abs() < 1e-8 && (c[2] - 0.25).abs() < 1e-9
        );
    }

    #[test]
    fn the_stop_is_the_first_section_whose_increase_reaches_the_limit() {
        let curve = FieldCurve {
            spacing_m: None,
            points: vec![],
            coef: [5.0, 2.0, 0.0],
        };
        // F(L) − F(1.5) = 2(L − 1.5) reaches 51 N at L = 27 m, a whole number of sections.
        assert_eq!(curve.stop_depth(51.0, 60.0), Some(27.0));
        assert_eq!(curve.stop_depth(51.1, 60.0), Some(28.5));
        assert_eq!(curve.stop_depth(1000.0, 60.0), None);
        let p = predict(&curve, 7.0, 51.0 / 7e6, 60.0);
        assert_eq!(p.depth_m, Some(27.0));
        assert!((p.pressure_increment_mpa.unwrap() - 7.0).abs() < 1e-9);
    }
}
