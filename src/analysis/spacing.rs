//! The stabilizer-spacing study: per combination of every grid axis other than the spacing,
//! the exceedance probability of each spacing with its Wilson interval, the recommended
//! spacing and the paper's jump rule.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::analysis::stats::wilson95;

/// One spacing level of one study: how many rods exceeded, of how many counted.
#[derive(Clone, Debug, PartialEq)]
pub struct SpacingCell {
    /// None: no stabilizers.
    pub spacing_m: Option<f64>,
    pub exceeding: u64,
    pub counted: u64,
    /// Mean maximum radius per measure point (healthy rods), for the jump rule.
    pub mean_max_radius_mm: Vec<f64>,
}

/// One level of a spacing study: stabilizers every so many metres, or none (`"none"` in the
/// JSON, as in the sweep file).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Spacing {
    Metres(f64),
    None,
}

impl Spacing {
    pub fn of(metres: Option<f64>) -> Self {
        metres.map_or(Spacing::None, Spacing::Metres)
    }
    /// The metres, None for no stabilizers.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Spacing::Metres(x) => Some(*x),
            Spacing::None => None,
        }
    }
}

impl Serialize for Spacing {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Spacing::Metres(x) => s.serialize_f64(*x),
            Spacing::None => s.serialize_str("none"),
        }
    }
}

impl<'de> Deserialize<'de> for Spacing {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Metres(f64),
            Word(String),
        }
        match Raw::deserialize(d)? {
            Raw::Metres(x) => Ok(Spacing::Metres(x)),
            Raw::Word(w) if w == "none" => Ok(Spacing::None),
            Raw::Word(w) => Err(serde::de::Error::custom(format!(
                "a spacing is a number of metres or \"none\", not {w:?}"
            ))),
        }
    }
}

/// The study of one combination of the other grid axes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpacingStudy {
    /// Null where the sweep draws the hardness per rod (the study then spans its range).
    pub hardness_f: Option<f64>,
    /// The other grid axes' values (name → value) this study holds fixed.
    pub grid: BTreeMap<String, Option<f64>>,
    pub spacings_m: Vec<Spacing>,
    pub exceedance_probability: Vec<f64>,
    pub exceedance_ci95: Vec<[f64; 2]>,
    pub instances: Vec<u64>,
    pub radius_limit_mm: f64,
    pub target_probability: f64,
    /// A spacing in m; "none" when no stabilizers are needed (the no-stabilizer level
    /// qualifies); null when no spacing of the grid qualifies (see `recommendation`).
    pub recommended_spacing_m: Option<Spacing>,
    /// The recommendation in words, e.g. "8 m", "no stabilizers needed", or why there is none.
    pub recommendation: String,
    pub jump_rule_spacing_m: Option<f64>,
}

impl SpacingStudy {
    /// "f = 3.7, wall_friction = 0.3": the hardness ("f drawn per rod" where it is drawn) and
    /// the other grid axes the study holds fixed.
    /// "k = v" per grid axis the study holds fixed, each value as JSON writes it (4.0, null),
    /// as the labels have always shown them.
    pub fn grid_text(&self) -> Vec<String> {
        self.grid
            .iter()
            .map(|(k, v)| format!("{k} = {}", serde_json::to_string(v).expect("a number")))
            .collect()
    }

    pub fn label(&self) -> String {
        let mut parts = vec![self
            .hardness_f
            .map_or("f drawn per rod".into(), |f| format!("f = {f}"))];
        parts.extend(
            self.grid_text()
                .into_iter()
                .filter(|t| !t.starts_with("hardness_f = ")),
        );
        parts.join(", ")
    }
}

/// Sorts the cells by spacing ("none" widest) and evaluates the study.
pub fn study(
    hardness_f: Option<f64>,
    grid: BTreeMap<String, Option<f64>>,
    mut cells: Vec<SpacingCell>,
    radius_limit_mm: f64,
    target_probability: f64,
    jump_mm: f64,
    measure_points_m: &[f64],
) -> SpacingStudy {
    cells.sort_by(|a, b| {
        a.spacing_m
            .unwrap_or(f64::INFINITY)
            .total_cmp(&b.spacing_m.unwrap_or(f64::INFINITY))
    });
    let mut probability = vec![];
    let mut ci = vec![];
    let mut widest_ok: Option<Option<f64>> = None;
    for c in &cells {
        let p = c.exceeding as f64 / c.counted.max(1) as f64;
        probability.push(p);
        ci.push(wilson95(c.exceeding, c.counted));
        if c.counted > 0 && p <= target_probability {
            widest_ok = Some(c.spacing_m);
        }
    }
    let (recommended, recommendation) = match widest_ok {
        Some(Some(s)) => (Some(Spacing::Metres(s)), format!("{s} m")),
        Some(None) => (Some(Spacing::None), "no stabilizers needed".into()),
        None => (
            None,
            format!(
                "no spacing in the grid keeps P(radius > {radius_limit_mm} mm) at most {target_probability}"
            ),
        ),
    };
    // The paper's rule on the widest level: the first point whose mean maximum radius exceeds
    // point 1's by the jump.
    let jump = cells.last().and_then(|c| {
        let m = &c.mean_max_radius_mm;
        (1..m.len())
            .find(|&k| m[k] - m[0] >= jump_mm)
            .map(|k| measure_points_m[k])
    });
    SpacingStudy {
        hardness_f,
        grid,
        spacings_m: cells.iter().map(|c| Spacing::of(c.spacing_m)).collect(),
        exceedance_probability: probability,
        exceedance_ci95: ci,
        instances: cells.iter().map(|c| c.counted).collect(),
        radius_limit_mm,
        target_probability,
        recommended_spacing_m: recommended,
        recommendation,
        jump_rule_spacing_m: jump,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(s: Option<f64>, k: u64, n: u64) -> SpacingCell {
        SpacingCell {
            spacing_m: s,
            exceeding: k,
            counted: n,
            mean_max_radius_mm: vec![1.0, 1.5, 3.0],
        }
    }

    #[test]
    fn none_needed_and_nothing_qualifies_are_distinct() {
        let pts = [4.0, 8.0, 12.0];
        let all_ok = study(
            Some(3.7),
            Default::default(),
            vec![cell(None, 0, 10), cell(Some(4.0), 0, 10)],
            30.0,
            0.1,
            1.0,
            &pts,
        );
        assert_eq!(all_ok.recommended_spacing_m, Some(Spacing::None));
        assert_eq!(all_ok.spacings_m[1], Spacing::None);
        // In the JSON as in the sweep file: "none", and a null where nothing qualifies.
        let json = serde_json::to_value(&all_ok).unwrap();
        assert_eq!(json["recommended_spacing_m"], serde_json::json!("none"));
        assert_eq!(json["spacings_m"], serde_json::json!([4.0, "none"]));
        let back: SpacingStudy = serde_json::from_value(json).unwrap();
        assert_eq!(back, all_ok);
        let none_ok = study(
            Some(3.7),
            Default::default(),
            vec![cell(Some(4.0), 5, 10), cell(None, 9, 10)],
            30.0,
            0.1,
            1.0,
            &pts,
        );
        assert_eq!(none_ok.recommended_spacing_m, None);
        assert!(serde_json::to_value(&none_ok).unwrap()["recommended_spacing_m"].is_null());
        assert!(none_ok.recommendation.starts_with("no spacing in the grid"));
        assert_eq!(none_ok.jump_rule_spacing_m, Some(12.0));
    }
}
