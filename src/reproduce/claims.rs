//! The paper's qualitative claims, each judged on the reproduction's numbers with its evidence.

use super::field::FieldPrediction;
use super::results::*;

/// Strictly falling along the list (each next value smaller).
pub(super) fn falls(v: &[f64]) -> bool {
    v.windows(2).all(|w| w[1] < w[0])
}

pub(super) fn fmt(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.3}"))
        .collect::<Vec<_>>()
        .join(" / ")
}

pub(super) fn claims(
    det: &[Case],
    mc: &[Ensemble],
    spacing: &[SpacingResult],
    field: &[FieldPrediction],
) -> Vec<Claim> {
    let mut c = vec![];
    let bs: Vec<f64> = det
        .iter()
        .map(|d| d.fit.as_ref().map_or(f64::NAN, |f| f.b_per_m))
        .collect();
    c.push(Claim {
        verdict: None,
        claim: "the maximum radius grows exponentially with depth (fit b > 0 at every f)".into(),
        holds: bs.iter().all(|&b| b > 0.0),
        evidence: format!("b = {} /m at f = 4.65 / 3.7 / 2.7", fmt(&bs)),
    });
    let smallest = det
        .iter()
        .all(|d| d.max_radius_mm[1..].iter().all(|&r| r > d.max_radius_mm[0]));
    c.push(Claim {
        verdict: None,
        claim: "measure point 1 (4 m) has the smallest maximum radius".into(),
        holds: smallest,
        evidence: det
            .iter()
            .map(|d| format!("f = {}: {}", d.hardness_f, fmt(&d.max_radius_mm)))
            .collect::<Vec<_>>()
            .join("; "),
    });
    let mean_r: Vec<f64> = mc
        .iter()
        .map(|e| e.max_radius_mm.iter().map(|s| s.mean).sum::<f64>() / e.max_radius_mm.len() as f64)
        .collect();
    c.push(Claim {
        verdict: None,
        claim: "the vibration radius falls with f (Monte Carlo mean over the points)".into(),
        holds: falls(&mean_r),
        evidence: format!("{} mm at f = 4.65 / 3.7 / 2.7", fmt(&mean_r)),
    });
    let peaks: Vec<f64> = det.iter().map(|d| d.peak_axial_velocity_mm_s).collect();
    c.push(Claim {
        verdict: None,
        claim: "the peak axial vibration velocity falls with f".into(),
        holds: falls(&peaks),
        evidence: format!("{} mm/s (deterministic)", fmt(&peaks)),
    });
    let freq: Vec<f64> = mc.iter().map(|e| e.axial_frequency_hz.mean).collect();
    c.push(Claim {
        verdict: None,
        claim: "the axial vibration frequency falls with f (Monte Carlo mean)".into(),
        holds: falls(&freq),
        evidence: format!("{} Hz", fmt(&freq)),
    });
    let rec: Vec<f64> = spacing
        .iter()
        .map(|s| s.recommended_spacing_m.unwrap_or(0.0))
        .collect();
    c.push(Claim {
        verdict: None,
        claim:
            "the recommended spacing widens as f falls (never narrower, wider at 2.7 than at 4.65)"
                .into(),
        holds: rec.windows(2).all(|w| w[1] >= w[0]) && rec.last() > rec.first(),
        evidence: format!("{} m (0: none qualifies)", fmt(&rec)),
    });
    let depth: Vec<f64> = field.iter().map(|g| g.depth_m.mean).collect();
    c.push(Claim {
        verdict: None,
        claim: "the field depth falls as the stabilizer spacing widens (4, 6, 8 m, none)".into(),
        holds: depth.windows(2).all(|w| w[1] < w[0]),
        evidence: format!(
            "{} m (drill-ahead means; censored holes: {})",
            fmt(&depth),
            field
                .iter()
                .map(|g| g.censored.to_string())
                .collect::<Vec<_>>()
                .join(" / ")
        ),
    });
    c
}
