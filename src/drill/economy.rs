//! The spacing question the field answers: how deep the holes reach with a stabilizer every s
//! metres, and what each stabilizer buys against none (the paper's "for better economy, every
//! 4 m"). The layouts are compared on common random numbers (hole i sees the same seam, coal
//! and pick loads in every layout), so their differences carry less noise than their depths.

use serde::Serialize;

use crate::analysis::stats::MeanCi;
use crate::drill::DrillGroup;

/// One spacing of the trade-off.
#[derive(Clone, Debug, Serialize)]
pub struct Tradeoff {
    pub spacing_m: f64,
    pub depth_m: MeanCi,
    /// Stabilizers on the string at the mean depth (one every `spacing_m` back from the bit).
    pub stabilizers: f64,
    /// The mean depth gained over no stabilizers, hole by hole (m), and per stabilizer.
    pub gain_m: MeanCi,
    pub gain_per_stabilizer_m: f64,
    /// Holes of this layout still in the seam at the last section (their depth a lower bound)
    /// and holes whose run diverged (left out).
    pub censored: usize,
    pub diverged: usize,
}

/// The trade-off of each stabilized group in `groups` against `none` (no stabilizers), both
/// drilled with the same holes.
pub fn tradeoff(groups: &[DrillGroup], none: &DrillGroup) -> Vec<Tradeoff> {
    groups
        .iter()
        .filter_map(|g| g.spacing_m.map(|s| (g, s)))
        .map(|(g, s)| {
            let depth = MeanCi::of(&g.depths());
            // Paired by hole index; a diverged hole on either side leaves the pair out.
            let gains: Vec<f64> = g
                .holes
                .iter()
                .zip(&none.holes)
                .filter(|(a, b)| a.counted() && b.counted())
                .map(|(a, b)| a.depth_m - b.depth_m)
                .collect();
            let gain = MeanCi::of(&gains);
            let stabilizers = (depth.mean / s).floor();
            Tradeoff {
                spacing_m: s,
                depth_m: depth,
                stabilizers,
                gain_m: gain,
                gain_per_stabilizer_m: gain.mean / stabilizers.max(1.0),
                censored: g.censored(),
                diverged: g.diverged(),
            }
        })
        .collect()
}

/// The economic choice: the spacing whose stabilizers buy the most depth each, among those
/// that gain at least `min_gain_m` over none (one rod section: the field counts depth in rods)
/// with the gain's 95 % interval above 0; None when no layout does.
pub fn most_depth_per_stabilizer(rows: &[Tradeoff], min_gain_m: f64) -> Option<&Tradeoff> {
    rows.iter()
        .filter(|t| t.gain_m.ci95[0] > 0.0 && t.gain_m.mean >= min_gain_m && t.stabilizers >= 1.0)
        .max_by(|a, b| a.gain_per_stabilizer_m.total_cmp(&b.gain_per_stabilizer_m))
}

/// The study's conclusion in words: the economic choice, or that no spacing gains a rod, or
/// that no conclusion exists (fewer than two paired holes); followed by what it rests on where
/// holes were censored (`baseline_censored` of them without stabilizers).
pub fn verdict(
    rows: &[Tradeoff],
    baseline_censored: usize,
    min_gain_m: f64,
    max_length_m: f64,
) -> String {
    let censored: usize = baseline_censored + rows.iter().map(|t| t.censored).sum::<usize>();
    let no_interval = rows.iter().any(|t| !t.gain_m.has_interval());
    if no_interval {
        return "No conclusion: with fewer than two paired holes a gain has no 95 % interval."
            .to_string();
    }
    let choice = most_depth_per_stabilizer(rows, min_gain_m).map_or(
        format!("No spacing gains a rod ({min_gain_m} m) over no stabilizers at 95 % confidence."),
        |t| {
            format!(
                "Most depth per stabilizer: every {} m ({:.2} m gained each).",
                t.spacing_m, t.gain_per_stabilizer_m
            )
        },
    );
    if censored == 0 {
        return choice;
    }
    format!(
        "{choice} This rests on {censored} censored holes (still in the seam at {max_length_m} m): their true depths are unknown, so the gains and this conclusion may change with a deeper study (--max-sections)."
    )
}

/// A layout's depth as text: "≥" before it where holes were censored (still in the seam at
/// `max_length_m`), which makes the mean a lower bound.
pub fn depth_text(depth: &MeanCi, censored: usize, max_length_m: f64) -> String {
    if censored == 0 {
        return format!("{} m", depth.text(1));
    }
    format!(
        "≥ {} m ({censored} still in the seam at {max_length_m} m)",
        depth.text(1)
    )
}

/// `depth_text` for a table whose column states the unit.
pub fn depth_cell(depth: &MeanCi, censored: usize) -> String {
    match censored {
        0 => depth.text(1),
        n => format!("≥ {} ({n} censored)", depth.text(1)),
    }
}

/// What the study's conclusions depend on, one sentence each: censored holes, diverged holes,
/// layouts with too few holes for an interval.
pub fn caveats(groups: &[DrillGroup], max_length_m: f64) -> Vec<String> {
    let name = |g: &DrillGroup| {
        g.spacing_m
            .map_or("none".to_string(), |s| format!("every {s} m"))
    };
    let list = |count: &dyn Fn(&DrillGroup) -> usize| -> (usize, String) {
        let parts: Vec<String> = groups
            .iter()
            .filter(|g| count(g) > 0)
            .map(|g| format!("{}: {}", name(g), count(g)))
            .collect();
        (groups.iter().map(count).sum(), parts.join(", "))
    };
    let mut out = vec![];
    let (censored, which) = list(&|g| g.censored());
    if censored > 0 {
        out.push(format!(
            "{censored} holes were still in the seam at the last section, {max_length_m} m ({which}): their depths are lower bounds (shown with ≥), and so is every gain and conclusion drawn from them; raise --max-sections to measure them"
        ));
    }
    let (diverged, which) = list(&|g| g.diverged());
    if diverged > 0 {
        out.push(format!(
            "{diverged} holes diverged (a section's vibration run left its physical bounds) and are left out of the depths and gains ({which})"
        ));
    }
    let thin: Vec<String> = groups
        .iter()
        .filter(|g| g.counted().count() < 2)
        .map(|g| format!("{} ({} counted)", name(g), g.counted().count()))
        .collect();
    if !thin.is_empty() {
        out.push(format!(
            "an interval needs at least two counted holes per layout, and {} have fewer: no conclusion is drawn at 95 % confidence",
            thin.join(", ")
        ));
    }
    out
}

/// The trade-off as a Markdown table, with the economic choice under it (and what it rests
/// on, where holes were censored, `baseline_censored` of them without stabilizers, or
/// intervals are missing).
pub fn markdown(
    rows: &[Tradeoff],
    baseline_censored: usize,
    min_gain_m: f64,
    max_length_m: f64,
) -> String {
    use std::fmt::Write as _;
    let mut m = String::from(
        "| spacing (m) | depth (m), 95 % interval | stabilizers at that depth | depth gained over none (m), 95 % interval | gained per stabilizer (m) |\n| --- | --- | --- | --- | --- |\n",
    );
    for t in rows {
        let _ = writeln!(
            m,
            "| {} | {} | {:.0} | {} | {:.2} |",
            t.spacing_m,
            depth_cell(&t.depth_m, t.censored),
            t.stabilizers,
            t.gain_m.text(2),
            t.gain_per_stabilizer_m
        );
    }
    let _ = writeln!(
        m,
        "\n{}",
        verdict(rows, baseline_censored, min_gain_m, max_length_m)
            .replace(" This rests", "\n\nThis rests")
    );
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(spacing_m: f64, gain: f64, low: f64, stabilizers: f64) -> Tradeoff {
        Tradeoff {
            spacing_m,
            depth_m: MeanCi {
                mean: 30.0,
                ci95: [29.0, 31.0],
            },
            stabilizers,
            gain_m: MeanCi {
                mean: gain,
                ci95: [low, 2.0 * gain - low],
            },
            gain_per_stabilizer_m: gain / stabilizers,
            censored: 0,
            diverged: 0,
        }
    }

    #[test]
    fn the_choice_is_the_most_depth_per_stabilizer_among_significant_gains() {
        let rows = [
            row(2.0, 10.0, 8.0, 15.0),
            row(4.0, 9.0, 6.0, 8.0),
            // The most per stabilizer, but not significant.
            row(8.0, 6.0, -1.0, 3.0),
            // Significant, but less than a rod.
            row(12.0, 1.0, 0.5, 1.0),
        ];
        assert_eq!(
            most_depth_per_stabilizer(&rows, 1.5).unwrap().spacing_m,
            4.0
        );
        assert!(most_depth_per_stabilizer(&rows[2..], 1.5).is_none());
    }

    fn group(spacing_m: Option<f64>, holes: &[(crate::drill::Stop, f64)]) -> DrillGroup {
        DrillGroup {
            spacing_m,
            holes: holes
                .iter()
                .map(|&(stop, depth_m)| crate::drill::DrilledHole {
                    stop,
                    depth_m,
                    seam_clearance_m: 0.1,
                    sections: vec![],
                    path: crate::drill::path::HolePath::collar(0.25),
                })
                .collect(),
        }
    }

    #[test]
    fn censored_and_diverged_holes_are_counted_and_the_verdict_says_what_it_rests_on() {
        use crate::drill::Stop::*;
        let stabilized = group(
            Some(4.0),
            &[(LeftSeam, 30.0), (StillInSeam, 45.0), (Diverged, 3.0)],
        );
        let none = group(
            None,
            &[(LeftSeam, 26.0), (LeftSeam, 27.0), (LeftSeam, 28.0)],
        );
        let rows = tradeoff(std::slice::from_ref(&stabilized), &none);
        assert_eq!((rows[0].censored, rows[0].diverged), (1, 1));
        // The diverged hole is left out of the depth and of its pair.
        assert_eq!(rows[0].depth_m.mean, 37.5);
        assert_eq!(rows[0].gain_m.mean, 0.5 * (4.0 + 18.0));
        let notes = caveats(&[stabilized, none], 45.0);
        assert_eq!(notes.len(), 2, "{notes:?}");
        assert!(
            notes[0].starts_with("1 holes were still in the seam"),
            "{notes:?}"
        );
        assert!(notes[1].starts_with("1 holes diverged"), "{notes:?}");
        let md = markdown(&rows, 0, 1.5, 45.0);
        assert!(md.contains("| ≥ 37.5 ["), "{md}");
        assert!(md.contains("This rests on 1 censored holes"), "{md}");
    }

    #[test]
    fn a_layout_of_one_hole_has_no_interval_and_no_conclusion() {
        use crate::drill::Stop::*;
        let rows = tradeoff(
            &[group(Some(4.0), &[(LeftSeam, 30.0)])],
            &group(None, &[(LeftSeam, 27.0)]),
        );
        assert!(!rows[0].depth_m.has_interval() && !rows[0].gain_m.has_interval());
        let md = markdown(&rows, 0, 1.5, 45.0);
        assert!(md.contains("30.0 [n/a: under 2 samples]"), "{md}");
        assert!(md.contains("No conclusion"), "{md}");
        assert!(!md.contains("No spacing gains"), "{md}");
    }
}
