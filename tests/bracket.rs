//! The bracketed field verdict end to end on a reduced study: each combination recalibrated so
//! that group 4 reaches its 27 m, the combinations differing where their choices do, and the
//! verdict written by layout.

use auger::backend::Engine;
use auger::reproduce::bracket::{bracket, markdown, Choice};
use auger::reproduce::ReproduceConfig;

#[test]
fn each_combination_is_recalibrated_on_group_4_and_the_verdict_follows_them() {
    let mut model = ReproduceConfig::quick().field;
    model.holes = 3;
    let all = Choice::all();
    // The model's choices and the same with steel's E.
    let choices = [all[0], all[2]];
    let b = bracket(
        &Engine::cpu(0),
        &model,
        auger::Params::paper().specific_energy_ratio,
        &[4.0],
        &choices,
        &auger::progress::Quiet,
    )
    .unwrap();
    assert_eq!(b.combinations.len(), 2);
    for c in &b.combinations {
        let chi = c
            .steerability
            .unwrap_or_else(|| panic!("{}: {:?}", c.label, c.why_not_calibrated));
        let none = c.none_depth_m.unwrap().mean;
        assert!(
            (none / 27.0 - 1.0).abs() < 0.03,
            "{}: group 4 at {none} m",
            c.label
        );
        assert!(chi > 0.0 && c.layouts.len() == 1);
    }
    // A stiffer rod bends less into the hole: it needs another χ to leave the seam at 27 m.
    let (a, s) = (
        b.combinations[0].steerability.unwrap(),
        b.combinations[1].steerability.unwrap(),
    );
    assert!((a / s - 1.0).abs() > 0.05, "χ {a} and {s}");
    let md = markdown(&b, &[4.0]);
    assert!(md.contains("every 4 m against none: **"), "{md}");
    assert_eq!(b.verdicts[0].signs.len(), 2);
}
