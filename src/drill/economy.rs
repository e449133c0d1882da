//! The spacing question the field answers: how deep the holes reach with a stabilizer every s
//! metres, and what each stabilizer buys against none (the paper's "for better economy, every
//! 4 m"). The layouts are compared on common random numbers (hole i sees the same seam, coal
//! and pick loads in every layout), so their differences carry less noise than their depths.

use serde::Serialize;

use crate::analysis::stats::{summarise, MeanCi};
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
}

/// The trade-off of each stabilized group in `groups` against `none` (no stabilizers), both
/// drilled with the same holes.
pub fn tradeoff(groups: &[DrillGroup], none: &DrillGroup) -> Vec<Tradeoff> {
    groups
        .iter()
        .filter_map(|g| g.spacing_m.map(|s| (g, s)))
        .map(|(g, s)| {
            let depth = MeanCi::of(&g.depth());
            // Paired by hole index; a diverged hole on either side leaves the pair out.
            let gains: Vec<f64> = g
                .holes
                .iter()
                .zip(&none.holes)
                .filter(|(a, b)| a.counted() && b.counted())
                .map(|(a, b)| a.depth_m - b.depth_m)
                .collect();
            let gain = MeanCi::of(&summarise(&gains));
            let stabilizers = (depth.mean / s).floor();
            Tradeoff {
                spacing_m: s,
                depth_m: depth,
                stabilizers,
                gain_m: gain,
                gain_per_stabilizer_m: gain.mean / stabilizers.max(1.0),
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

/// The trade-off as a Markdown table, with the economic choice under it.
pub fn markdown(rows: &[Tradeoff], min_gain_m: f64) -> String {
    use std::fmt::Write as _;
    let mut m = String::from(
        "| spacing (m) | depth (m), 95 % interval | stabilizers at that depth | depth gained over none (m), 95 % interval | gained per stabilizer (m) |\n| --- | --- | --- | --- | --- |\n",
    );
    for t in rows {
        let _ = writeln!(
            m,
            "| {} | {} | {:.0} | {} | {:.2} |",
            t.spacing_m,
            t.depth_m.text(1),
            t.stabilizers,
            t.gain_m.text(2),
            t.gain_per_stabilizer_m
        );
    }
    let _ = writeln!(
        m,
        "\n{}",
        most_depth_per_stabilizer(rows, min_gain_m).map_or(
            format!(
                "No spacing gains a rod ({min_gain_m} m) over no stabilizers at 95 % confidence."
            ),
            |t| format!(
                "Most depth per stabilizer: every {} m ({:.2} m gained each).",
                t.spacing_m, t.gain_per_stabilizer_m
            )
        )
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
}
