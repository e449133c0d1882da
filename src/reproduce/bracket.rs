//! The field verdict, bracketed: the drill-ahead study run over every combination of the
//! modelling choices the paper does not fix, each with its steerability χ recalibrated on group
//! 4 alone (as `calibrate` does), and a sign claimed for a layout only where it holds in every
//! combination. Otherwise the verdict is "undecidable from the stated data", with the choice
//! that flips it named: the measurement a user must make.
//!
//! The choices: the axial load's geometric stiffness on or off (in the vibration runs and in the
//! drill-ahead statics on the BHA mesh), the steering law's tilt weight (w = 1,
//! Ho's w = 1/χ, or the side force alone), the bit pinned or clamped, E from the paper's printed
//! G or steel's 207 GPa, and the first stabilizer one spacing back or at the first rod joint
//! (0.77 m).

use serde::Serialize;

use crate::analysis::stats::MeanCi;
use crate::backend::Engine;
use crate::drill::economy;
use crate::drill::steering::TiltWeight;
use crate::error::Result;
use crate::model::params::Params;
use crate::progress::{Muted, Observer};
use crate::reproduce::calibrate::fit_field_rod;
use crate::reproduce::field::{field_rod, FieldModel};
use crate::reproduce::paper;

/// Steel's Young's modulus (Pa), the bracket's other end of E.
pub const STEEL_YOUNG_MODULUS_PA: f64 = 2.07e11;
/// The first rod joint behind the bit (m): the bit's 0.77 m body.
pub const FIRST_JOINT_M: f64 = 0.77;
/// A clamped bit's rotational restraint (N·m/rad).
pub const CLAMPED_BIT_N_M_PER_RAD: f64 = 1e12;

/// One combination of the choices.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Choice {
    pub geometric_stiffness: bool,
    pub tilt_weight: TiltWeight,
    pub bit_clamped: bool,
    pub steel_young_modulus: bool,
    pub first_stabilizer_at_joint: bool,
}

impl Choice {
    /// Every combination.
    pub fn all() -> Vec<Choice> {
        let mut out = vec![];
        for geometric_stiffness in [false, true] {
            for tilt_weight in [
                TiltWeight::Fixed(1.0),
                TiltWeight::Ho,
                TiltWeight::Fixed(0.0),
            ] {
                for bit_clamped in [false, true] {
                    for steel_young_modulus in [false, true] {
                        for first_stabilizer_at_joint in [false, true] {
                            out.push(Choice {
                                geometric_stiffness,
                                tilt_weight,
                                bit_clamped,
                                steel_young_modulus,
                                first_stabilizer_at_joint,
                            });
                        }
                    }
                }
            }
        }
        out
    }

    /// The choice in words.
    pub fn label(&self) -> String {
        format!(
            "{}, {}, bit {}, E {}, first stabilizer {}",
            if self.geometric_stiffness {
                "beam-column"
            } else {
                "plain beam"
            },
            self.tilt_weight,
            if self.bit_clamped {
                "clamped"
            } else {
                "pinned"
            },
            if self.steel_young_modulus {
                "steel's"
            } else {
                "from the printed G"
            },
            if self.first_stabilizer_at_joint {
                "at the first joint"
            } else {
                "one spacing back"
            }
        )
    }

    /// The names of the dimensions in which `self` and `other` differ.
    fn differs(&self, other: &Choice) -> Vec<&'static str> {
        let mut d = vec![];
        if self.geometric_stiffness != other.geometric_stiffness {
            d.push("the axial load's geometric stiffness");
        }
        if self.tilt_weight != other.tilt_weight {
            d.push("the steering law's tilt weight");
        }
        if self.bit_clamped != other.bit_clamped {
            d.push("the bit's rotational restraint");
        }
        if self.steel_young_modulus != other.steel_young_modulus {
            d.push("the rod's Young's modulus");
        }
        if self.first_stabilizer_at_joint != other.first_stabilizer_at_joint {
            d.push("the first stabilizer's position");
        }
        d
    }
}

/// One combination's study.
#[derive(Clone, Debug, Serialize)]
pub struct Combination {
    pub choice: Choice,
    pub label: String,
    /// χ recalibrated on group 4; None where no χ brings group 4 to its 27 m (the combination
    /// is then left out of the verdict, and said to be).
    pub steerability: Option<f64>,
    pub why_not_calibrated: Option<String>,
    pub none_depth_m: Option<MeanCi>,
    /// Group 4's holes still in the seam at the last section (its depth then a lower bound).
    pub none_censored: usize,
    /// Per stabilizer spacing: its depth and paired gain over none.
    pub layouts: Vec<economy::Tradeoff>,
}

/// A layout's verdict over the combinations.
#[derive(Clone, Debug, Serialize)]
pub struct LayoutVerdict {
    pub spacing_m: f64,
    /// "deeper", "shallower", "no difference" (every combination agrees) or "undecidable".
    pub verdict: String,
    /// Per calibrated combination: +1 (gains at 95 %), −1 (loses), 0 (neither).
    pub signs: Vec<i8>,
    /// Where undecidable: the choice whose change alone flips the sign.
    pub flipped_by: Option<String>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Bracket {
    pub combinations: Vec<Combination>,
    pub verdicts: Vec<LayoutVerdict>,
}

/// The sign of a paired gain: +1 or −1 where its 95 % interval excludes 0, else 0 (also where
/// it has no interval).
fn sign(gain: &MeanCi) -> i8 {
    if !gain.has_interval() {
        0
    } else if gain.ci95[0] > 0.0 {
        1
    } else if gain.ci95[1] < 0.0 {
        -1
    } else {
        0
    }
}

/// Runs the study of `model` for stabilizer `spacings_m` (and none) in every combination of
/// `choices`, each recalibrated, with the cutting law's `ratio`.
pub fn bracket(
    engine: &Engine,
    model: &FieldModel,
    ratio: f64,
    spacings_m: &[f64],
    choices: &[Choice],
    observer: &dyn Observer,
) -> Result<Bracket> {
    let mut combinations = vec![];
    for (k, choice) in choices.iter().enumerate() {
        let mut rod = field_rod(ratio)?;
        if choice.steel_young_modulus {
            rod.young_modulus_pa = STEEL_YOUNG_MODULUS_PA;
        } else {
            // The `as-printed` rod: Table 1's G and the E it gives.
            let printed = Params::preset("as-printed")?;
            rod.shear_modulus_pa = printed.shear_modulus_pa;
            rod.young_modulus_pa = printed.young_modulus_pa;
        }
        if choice.bit_clamped {
            rod.bit_rotational_stiffness_n_m_per_rad = CLAMPED_BIT_N_M_PER_RAD;
        }
        rod.geometric_stiffness = choice.geometric_stiffness;
        rod.validate()?;
        let m = FieldModel {
            tilt_weight: choice.tilt_weight,
            first_stabilizer_m: choice.first_stabilizer_at_joint.then_some(FIRST_JOINT_M),
            ..model.clone()
        };
        observer.say(&format!(
            "bracket {}/{}: {}",
            k + 1,
            choices.len(),
            choice.label()
        ));
        let fit = match fit_field_rod(engine, &m, &rod, &Muted(observer)) {
            Ok(fit) => fit,
            Err(e) => {
                combinations.push(Combination {
                    choice: *choice,
                    label: choice.label(),
                    steerability: None,
                    why_not_calibrated: Some(e.to_string()),
                    none_depth_m: None,
                    none_censored: 0,
                    layouts: vec![],
                });
                continue;
            }
        };
        let layouts: Vec<Option<f64>> = spacings_m.iter().map(|&s| Some(s)).collect();
        let groups = m.drill(engine, &rod, fit.steerability, &layouts, &Muted(observer))?;
        combinations.push(Combination {
            choice: *choice,
            label: choice.label(),
            steerability: Some(fit.steerability),
            why_not_calibrated: None,
            none_depth_m: Some(MeanCi::of(&fit.group4.depths())),
            none_censored: fit.group4.censored(),
            layouts: economy::tradeoff(&groups, &fit.group4),
        });
    }
    let verdicts = verdicts(&combinations, spacings_m);
    Ok(Bracket {
        combinations,
        verdicts,
    })
}

/// Each layout's verdict over the calibrated combinations (layout j of each is spacing j).
pub fn verdicts(combinations: &[Combination], spacings_m: &[f64]) -> Vec<LayoutVerdict> {
    let calibrated: Vec<&Combination> = combinations
        .iter()
        .filter(|c| c.steerability.is_some())
        .collect();
    spacings_m
        .iter()
        .enumerate()
        .map(|(j, &s)| {
            let signs: Vec<i8> = calibrated
                .iter()
                .map(|c| sign(&c.layouts[j].gain_m))
                .collect();
            let all = |v: i8| !signs.is_empty() && signs.iter().all(|&x| x == v);
            let verdict = if signs.is_empty() {
                "no combination calibrated"
            } else if all(1) {
                "deeper"
            } else if all(-1) {
                "shallower"
            } else if all(0) {
                "no difference"
            } else {
                "undecidable"
            };
            // The flipping choice: a pair of combinations differing in one choice alone whose
            // signs differ.
            let flipped_by = (verdict == "undecidable")
                .then(|| {
                    calibrated.iter().zip(&signs).find_map(|(a, &sa)| {
                        calibrated.iter().zip(&signs).find_map(|(b, &sb)| {
                            let d = a.choice.differs(&b.choice);
                            (sa != sb && d.len() == 1).then(|| d[0].to_string())
                        })
                    })
                })
                .flatten()
                .or_else(|| (verdict == "undecidable").then(|| "several choices together".into()));
            LayoutVerdict {
                spacing_m: s,
                verdict: verdict.into(),
                signs,
                flipped_by,
            }
        })
        .collect()
}

/// The field order's claim (stabilizers deepen the holes, the closer the deeper) over the
/// bracket: "holds" where every layout is deeper in every combination, "fails" where every
/// combination agrees that one is not, else "undecidable".
pub fn order_verdict(b: &Bracket) -> &'static str {
    if b.verdicts.iter().all(|v| v.verdict == "deeper") {
        "holds"
    } else if b
        .verdicts
        .iter()
        .any(|v| v.verdict == "shallower" || v.verdict == "no difference")
    {
        "fails"
    } else {
        "undecidable"
    }
}

/// The bracket as Markdown: a row per combination (χ, depth without stabilizers, each layout's
/// depth and paired gain), then each layout's verdict.
pub fn markdown(b: &Bracket, spacings_m: &[f64]) -> String {
    use std::fmt::Write as _;
    let mut m = String::from("| combination | χ | no stabilizers (m) |");
    for s in spacings_m {
        let _ = write!(m, " every {s} m: depth, gain (m) |");
    }
    m.push_str("\n| --- | --- | --- |");
    for _ in spacings_m {
        m.push_str(" --- |");
    }
    m.push('\n');
    for c in &b.combinations {
        match (c.steerability, &c.none_depth_m) {
            (Some(chi), Some(none)) => {
                let none = economy::depth_cell(none, c.none_censored);
                let _ = write!(m, "| {} | {chi:.4} | {none} |", c.label);
                for t in &c.layouts {
                    let depth = economy::depth_cell(&t.depth_m, t.censored);
                    let _ = write!(m, " {depth}; {} |", t.gain_m.text(2));
                }
            }
            _ => {
                let _ = write!(
                    m,
                    "| {} | not calibrated: {} | |",
                    c.label,
                    c.why_not_calibrated.as_deref().unwrap_or("")
                );
                for _ in spacings_m {
                    m.push_str(" |");
                }
            }
        }
        m.push('\n');
    }
    let _ = writeln!(
        m,
        "\nA sign is claimed only where every calibrated combination's paired gain has it at 95 % confidence ({} of {} combinations calibrated to group 4's {} m).\n",
        b.combinations.iter().filter(|c| c.steerability.is_some()).count(),
        b.combinations.len(),
        paper::FIELD_DEPTH_M[3]
    );
    let censored: usize = b
        .combinations
        .iter()
        .map(|c| c.none_censored + c.layouts.iter().map(|t| t.censored).sum::<usize>())
        .sum();
    if censored > 0 {
        let _ = writeln!(
            m,
            "{censored} holes were still in the seam at the last section (≥): their depths and gains are lower bounds, and so is every sign drawn from them.\n"
        );
    }
    for v in &b.verdicts {
        let _ = writeln!(
            m,
            "- every {} m against none: **{}**{}",
            v.spacing_m,
            v.verdict,
            v.flipped_by.as_ref().map_or(String::new(), |f| format!(
                " from the stated data: {f} flips it (measure it to decide)"
            ))
        );
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A combination whose one layout gains `gain` m with the interval `ci`.
    fn combo(choice: Choice, gain: f64, ci: [f64; 2]) -> Combination {
        Combination {
            choice,
            label: choice.label(),
            steerability: Some(0.02),
            why_not_calibrated: None,
            none_depth_m: None,
            none_censored: 0,
            layouts: vec![economy::Tradeoff {
                spacing_m: 4.0,
                depth_m: MeanCi {
                    mean: 30.0,
                    ci95: [29.0, 31.0],
                },
                stabilizers: 7.0,
                gain_m: MeanCi {
                    mean: gain,
                    ci95: ci,
                },
                gain_per_stabilizer_m: gain / 7.0,
                censored: 0,
                diverged: 0,
            }],
        }
    }

    #[test]
    fn a_sign_is_claimed_only_where_every_combination_has_it() {
        let all = Choice::all();
        let (base, steel) = (all[0], all[2]);
        assert_eq!(base.differs(&steel), ["the rod's Young's modulus"]);
        let agree = [combo(base, 2.0, [1.0, 3.0]), combo(steel, 1.0, [0.5, 1.5])];
        let v = &verdicts(&agree, &[4.0])[0];
        assert_eq!(
            (v.verdict.as_str(), v.flipped_by.as_deref()),
            ("deeper", None)
        );
        let disagree = [
            combo(base, -2.0, [-3.0, -1.0]),
            combo(steel, 1.0, [0.5, 1.5]),
        ];
        let v = &verdicts(&disagree, &[4.0])[0];
        assert_eq!(v.verdict, "undecidable");
        assert_eq!(v.flipped_by.as_deref(), Some("the rod's Young's modulus"));
        // An interval across 0 is no sign at all.
        let unsure = [
            combo(base, 0.2, [-0.1, 0.5]),
            combo(steel, 0.1, [-0.2, 0.4]),
        ];
        assert_eq!(verdicts(&unsure, &[4.0])[0].verdict, "no difference");
        let mut none = combo(base, 1.0, [0.5, 1.5]);
        none.steerability = None;
        assert_eq!(
            verdicts(&[none], &[4.0])[0].verdict,
            "no combination calibrated"
        );
    }

    #[test]
    fn the_combinations_cover_every_choice_once() {
        let all = Choice::all();
        assert_eq!(all.len(), 48);
        for (i, a) in all.iter().enumerate() {
            for b in &all[i + 1..] {
                assert!(!a.differs(b).is_empty(), "{} twice", a.label());
            }
        }
    }

    #[test]
    fn the_field_order_holds_only_where_every_layout_is_deeper_everywhere() {
        let layout = |verdict: &str| LayoutVerdict {
            spacing_m: 4.0,
            verdict: verdict.into(),
            signs: vec![],
            flipped_by: None,
        };
        let of = |v: &[&str]| Bracket {
            combinations: vec![],
            verdicts: v.iter().map(|x| layout(x)).collect(),
        };
        assert_eq!(order_verdict(&of(&["deeper", "deeper"])), "holds");
        assert_eq!(
            order_verdict(&of(&["deeper", "undecidable"])),
            "undecidable"
        );
        assert_eq!(order_verdict(&of(&["undecidable", "shallower"])), "fails");
    }
}
