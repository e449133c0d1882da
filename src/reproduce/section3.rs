//! §3 under a preset and the reproduction's bit law: its deterministic case, its own fit of the
//! cutting scale, and how well each preset's cases match the paper.

use super::calibrate::{paper_case, peak_axial};
use super::paper;
use super::results::{Case, PresetCases};
use crate::analysis::fit::shape_fit;
use crate::backend::Engine;
use crate::error::{Error, Result};
use crate::model::params::{BitLaw, Params};
use crate::progress::{Observer, Stage};

/// §3's deterministic case at hardness `f`: `paper_case` (the paper preset's §3 set-up) with
/// the values in which `preset` differs from `paper`, and the bit law `law`.
pub fn section3_case(
    preset: &str,
    law: BitLaw,
    f: f64,
    duration_s: f64,
    ratio: f64,
) -> Result<Params> {
    let mut p = paper_case(f, duration_s, ratio)?;
    if preset != "paper" {
        // Only what the preset changes: the §3 set-up that `paper_case` adds stays.
        let (base, other) = (Params::paper().to_json(), Params::preset(preset)?.to_json());
        let mut json = p.to_json();
        if let (Some(base), Some(other), Some(out)) =
            (base.as_object(), other.as_object(), json.as_object_mut())
        {
            for (k, v) in other {
                if base.get(k) != Some(v) {
                    out.insert(k.clone(), v.clone());
                }
            }
        }
        p = serde_json::from_value(json)
            .map_err(|e| Error::invalid("preset", preset, &e.to_string()))?;
    }
    p.bit_law = law;
    p.validate()?;
    Ok(p)
}

/// The f = 4.65 case's peak axial velocity at cutting scale `ratio` (one rod, seed 1).
fn peak(engine: &Engine, preset: &str, law: BitLaw, duration_s: f64, ratio: f64) -> Result<f64> {
    let p = section3_case(preset, law, paper::HARDNESS[0], duration_s, ratio)?;
    let tables = crate::setup::Tables::<f32>::new(&p);
    let ip = crate::model::instance::InstanceParams::new(&p, 1, 0);
    let obs = engine.run(&tables, &[ip], &Stage::quiet())?;
    Ok(peak_axial(&obs[0]))
}

/// Fits `specific_energy_ratio` so that f = 4.65 peaks at 6.474 mm/s under `preset` and `law`,
/// as `calibrate::fit_cutting_scale` does for the paper preset's own law (secant iterations on
/// log peak against log ratio, to 0.5 %). Returns (ratio, peak, runs).
pub fn fit_scale(
    engine: &Engine,
    preset: &str,
    law: BitLaw,
    duration_s: f64,
    observer: &dyn Observer,
) -> Result<(f64, f64, usize)> {
    let target = paper::PEAK_AXIAL_VELOCITY_MM_S[0];
    let run = |x: f64, k: usize| -> Result<f64> {
        let y = peak(engine, preset, law, duration_s, x)?;
        observer.say(&format!(
            "  {preset}, {} law: run {k}: specific_energy_ratio {x:.4} -> {y:.3} mm/s (target {target})",
            law.name()
        ));
        Ok(y)
    };
    let mut x0 = Params::paper().specific_energy_ratio;
    let mut y0 = run(x0, 1)?;
    let mut x1 = x0 * target / y0;
    let mut y1 = run(x1, 2)?;
    let mut runs = 2;
    while (y1 / target - 1.0).abs() >= 0.005 && runs < 12 {
        let slope = (y1.ln() - y0.ln()) / (x1.ln() - x0.ln());
        // A flat or inverted secant (noise at a near-converged step) falls back to
        // proportionality, as the peak nearly is in the load.
        let slope = if slope.is_finite() && slope > 0.1 {
            slope
        } else {
            1.0
        };
        let x2 = (x1.ln() + (target.ln() - y1.ln()) / slope).exp();
        (x0, y0) = (x1, y1);
        x1 = x2.clamp(0.05, 20.0);
        runs += 1;
        y1 = run(x1, runs)?;
    }
    if (y1 / target - 1.0).abs() < 0.02 {
        return Ok((x1, y1, runs));
    }
    Err(Error::invalid(
        "specific_energy_ratio",
        x1,
        &format!(
            "{preset} with the {} law: calibration did not converge: peak {y1:.3} mm/s against {target} mm/s",
            law.name()
        ),
    ))
}

/// The paper's jump of the maximum radius from point 1 to point 2 at f = 4.65 and 3.7 (mm).
pub const PAPER_FIRST_JUMP_MM: [f64; 2] = [1.0, 1.5];

/// One preset's cases against the paper.
pub fn preset_cases(
    preset: &str,
    (ratio, calibrated_peak, runs): (f64, f64, usize),
    cases: &[Case],
    depths_m: &[f64],
) -> Result<PresetCases> {
    let peaks: Vec<f64> = cases.iter().map(|c| c.peak_axial_velocity_mm_s).collect();
    let errors: Vec<f64> = peaks
        .iter()
        .zip(paper::PEAK_AXIAL_VELOCITY_MM_S)
        .map(|(a, p)| a / p - 1.0)
        .collect();
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    let jumps: Vec<f64> = cases
        .iter()
        .map(|c| c.max_radius_mm[1] - c.max_radius_mm[0])
        .collect();
    let [lo, hi] = PAPER_FIRST_JUMP_MM;
    let miss: Vec<f64> = jumps[..2]
        .iter()
        .map(|&j| (lo - j).max(j - hi).max(0.0))
        .collect();
    Ok(PresetCases {
        preset: preset.into(),
        shear_modulus_pa: Params::preset(preset)?.shear_modulus_pa,
        specific_energy_ratio: ratio,
        calibrated_peak_mm_s: calibrated_peak,
        calibration_runs: runs,
        peak_axial_velocity_mm_s: peaks,
        peak_rms_relative_error: rms(&errors[1..]),
        peak_relative_error: errors,
        max_radius_mm: cases.iter().map(|c| c.max_radius_mm.clone()).collect(),
        first_jump_mm: jumps,
        first_jump_rms_miss_mm: rms(&miss),
        shape: cases
            .iter()
            .map(|c| shape_fit(depths_m, &c.max_radius_mm).map(|s| s.shape))
            .collect(),
    })
}

/// The preset with the smallest `key`, None where the smallest is shared (a tie).
fn smallest<'a>(
    presets: &'a [PresetCases],
    key: &dyn Fn(&PresetCases) -> f64,
) -> Option<&'a PresetCases> {
    let best = presets.iter().min_by(|a, b| key(a).total_cmp(&key(b)))?;
    let tied = presets
        .iter()
        .filter(|p| (key(p) - key(best)).abs() <= 1e-9 * key(best).abs().max(1e-12))
        .count();
    (tied == 1).then_some(best)
}

/// Which preset fits the paper better, by the predicted peaks and by the radius's first jump,
/// in words with the numbers.
pub fn better_fit(presets: &[PresetCases]) -> String {
    if presets.len() < 2 {
        return "one preset only: nothing compared".into();
    }
    let name =
        |p: &PresetCases| format!("preset {} (G = {} GPa)", p.preset, p.shear_modulus_pa / 1e9);
    let list = |key: &dyn Fn(&PresetCases) -> String| {
        presets
            .iter()
            .map(|p| format!("preset {} {}", p.preset, key(p)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let verdict = |best: Option<&PresetCases>| {
        best.map_or("the presets tie".to_string(), |p| {
            format!("{} fits better", name(p))
        })
    };
    let peaks = smallest(presets, &|p| p.peak_rms_relative_error);
    let jump = smallest(presets, &|p| p.first_jump_rms_miss_mm);
    let by_peaks = format!(
        "by the predicted peak axial velocities (f = 3.7 and 2.7; RMS relative error: {}), {}",
        list(&|p| format!("{:.1} %", 100.0 * p.peak_rms_relative_error)),
        verdict(peaks)
    );
    let by_jump = format!(
        "by the maximum radius's jump from point 1 to point 2 at f = 4.65 and 3.7 (the paper \
         reads 1–1.5 mm: {}), {}",
        list(&|p| {
            let j: Vec<String> = p.first_jump_mm[..2]
                .iter()
                .map(|j| format!("{j:.2}"))
                .collect();
            format!(
                "{} mm, RMS miss {:.2} mm",
                j.join(" / "),
                p.first_jump_rms_miss_mm
            )
        }),
        verdict(jump)
    );
    let overall = match (peaks, jump) {
        (Some(a), Some(b)) if a.preset == b.preset => {
            format!(
                "{} fits the paper's numbers better on both measures",
                name(a)
            )
        }
        (None, None) => "the presets tie on both measures".into(),
        _ => "the two measures do not agree on a preset".into(),
    };
    format!("{overall}: {by_peaks}; {by_jump}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_preset_changes_only_its_own_values_and_the_law_is_set() {
        let paper = section3_case("paper", BitLaw::Prescribed, 3.7, 2.0, 0.9).unwrap();
        let printed = section3_case("as-printed", BitLaw::Prescribed, 3.7, 2.0, 0.9).unwrap();
        assert_eq!(paper.bit_law, BitLaw::Prescribed);
        assert_eq!(paper, {
            let mut p = paper_case(3.7, 2.0, 0.9).unwrap();
            p.bit_law = BitLaw::Prescribed;
            p
        });
        // Every value the preset changes comes from it; every other is the paper case's.
        let (base, preset) = (
            Params::paper().to_json(),
            Params::preset("as-printed").unwrap(),
        );
        let preset = preset.to_json();
        let (a, b) = (paper.to_json(), printed.to_json());
        let mut changed = 0;
        for (k, v) in preset.as_object().unwrap() {
            if base[k] != *v {
                assert_eq!(b[k], *v, "{k}");
                changed += 1;
            } else {
                assert_eq!(b[k], a[k], "{k}");
            }
        }
        assert!(changed > 0 && printed.shear_modulus_pa != paper.shear_modulus_pa);
        // The case's own values (hardness, length, cutting scale) survive the preset.
        assert_eq!(
            (
                printed.hardness_f,
                printed.duration_s,
                printed.specific_energy_ratio
            ),
            (3.7, 2.0, 0.9)
        );
        assert!(section3_case("no-such", BitLaw::Rate, 3.7, 2.0, 0.9).is_err());
    }

    fn case(f: f64, peak: f64, radii: [f64; 5]) -> Case {
        Case {
            hardness_f: f,
            max_radius_mm: radii.to_vec(),
            mean_radius_mm: vec![],
            radius_variance_mm2: vec![],
            fit: None,
            shape: None,
            peak_axial_velocity_mm_s: peak,
            peak_point: 4,
            axial_frequency_hz: 11.0,
            samples: vec![],
        }
    }

    #[test]
    fn presets_are_scored_on_the_predicted_peaks_and_the_first_jump() {
        let pk = paper::PEAK_AXIAL_VELOCITY_MM_S;
        let depths = [4.0, 8.0, 12.0, 16.0, 20.0];
        // Errors 0 / +10 % / −20 %: the calibrated f = 4.65 is left out of the RMS.
        let close = [
            case(4.65, pk[0], [10.0, 11.2, 12.0, 12.5, 12.8]),
            case(3.7, 1.1 * pk[1], [10.0, 13.5, 14.0, 14.5, 15.0]),
            case(2.7, 0.8 * pk[2], [10.0, 10.5, 11.0, 11.5, 12.0]),
        ];
        let a = preset_cases("paper", (0.9, pk[0], 3), &close, &depths).unwrap();
        assert!((a.peak_rms_relative_error - (0.05f64 / 2.0).sqrt()).abs() < 1e-12);
        // Jumps 1.2 (inside 1–1.5 mm) and 3.5 (2 mm over): RMS miss √2.
        assert!(
            (a.first_jump_rms_miss_mm - 2f64.sqrt()).abs() < 1e-12,
            "{a:?}"
        );
        let far = [
            case(4.65, pk[0], [10.0, 20.0, 25.0, 27.0, 28.0]),
            case(3.7, 1.3 * pk[1], [10.0, 20.0, 25.0, 27.0, 28.0]),
            case(2.7, 1.4 * pk[2], [10.0, 20.0, 25.0, 27.0, 28.0]),
        ];
        let b = preset_cases("as-printed", (0.5, pk[0], 4), &far, &depths).unwrap();
        assert_eq!(b.shape[0], Some(crate::analysis::fit::Shape::Saturating));
        let text = better_fit(&[b.clone(), a.clone()]);
        assert!(
            text.starts_with("preset paper (G = 79.6 GPa) fits the paper's numbers better on both"),
            "{text}"
        );
        let tie = better_fit(&[a.clone(), a]);
        assert!(tie.starts_with("the presets tie on both"), "{tie}");
    }
}
