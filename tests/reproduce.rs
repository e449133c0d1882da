//! A reduced reproduction of the paper (`ReproduceConfig::quick`): the calibration hits its
//! target under every preset, every row is labelled, and every claim carries the intervals it
//! is judged on, with an outcome that follows from them.

use auger::backend::Engine;
use auger::reproduce::{paper, reproduce, Outcome, ReproduceConfig, Role};

#[test]
fn a_reduced_reproduction_shows_the_papers_claims() {
    let cfg = ReproduceConfig::quick();
    let r = reproduce(&Engine::cpu(0), &cfg, &auger::progress::Quiet).unwrap();
    for c in &r.claims {
        println!("{:?}: {} ({})", c.outcome, c.claim, c.evidence);
    }
    println!("{}", r.section3.better_fit);
    for row in &r.rows {
        println!(
            "{}: paper {}, auger {:?}, error {:?}, {}",
            row.quantity, row.paper, row.auger, row.relative_error, row.role
        );
    }
    // The calibration is a fit, not a copy: it lands within its tolerance of the target.
    let peak = |f: &str| {
        let name = format!("peak axial vibration velocity, f = {f} (mm/s)");
        r.rows
            .iter()
            .find(|row| row.quantity == name)
            .unwrap_or_else(|| panic!("no row {name}"))
    };
    assert_eq!(peak("4.65").role, Role::Calibrated);
    assert!(peak("4.65").relative_error.unwrap().abs() < 0.02);
    // The other two peaks are predictions; only the fitted numbers are calibrated.
    assert_eq!(peak("3.7").role, Role::Predicted);
    assert_eq!(peak("2.7").role, Role::Predicted);
    let calibrated = r.rows.iter().filter(|row| row.role == Role::Calibrated);
    assert!(calibrated.count() < r.rows.len() / 2);
    assert_eq!(r.field.len(), paper::FIELD_SPACINGS_M.len());
    // The drill-ahead model is fitted on group 4 alone: its holes leave the seam at 27 m and its
    // friction rise reads 7 MPa; the other groups are predictions with intervals.
    let group4 = &r.field[3];
    assert!((group4.depth_m.mean / paper::FIELD_DEPTH_M[3] - 1.0).abs() < 0.03);
    assert!(
        (group4.pressure_increment_mpa.mean / paper::FIELD_INCREMENT_MPA[3] - 1.0).abs() < 1e-9
    );
    for g in &r.field[..3] {
        assert!(g.depth_m.ci95[0] <= g.depth_m.mean && g.depth_m.mean <= g.depth_m.ci95[1]);
        assert_eq!(g.holes, cfg.field.holes as usize);
    }
    // §3 ran under the configured law, each preset calibrated on its own to the f = 4.65 peak.
    assert_eq!(r.section3.bit_law, cfg.section3_bit_law);
    assert_eq!(r.section3.presets.len(), cfg.section3_presets.len());
    for (k, p) in r.section3.presets.iter().enumerate() {
        let target = paper::PEAK_AXIAL_VELOCITY_MM_S[0];
        // The ensembles' preset calibrates; a compared one reports how near its scale came
        // (the printed rod's peak stays above 6.6 mm/s at any cutting scale under the
        // prescribed law: its wall-driven vibration alone is that large).
        let miss = (p.peak_axial_velocity_mm_s[0] / target - 1.0).abs();
        assert!(miss < if k == 0 { 0.02 } else { 0.1 }, "{p:?}");
        assert_eq!(p.calibrated_peak_mm_s, p.peak_axial_velocity_mm_s[0]);
        assert_eq!(p.peak_axial_velocity_mm_s.len(), paper::HARDNESS.len());
        assert!(p.peak_rms_relative_error.is_finite() && p.peak_rms_relative_error >= 0.0);
    }
    for p in &cfg.section3_presets {
        assert!(r.section3.better_fit.contains(&format!("preset {p}")));
    }
    // Every claim carries the interval of each difference it rests on, from the ensembles
    // (their sizes), and its outcome is the rule's reading of those intervals.
    let json = serde_json::to_value(&r).unwrap();
    for (c, j) in r.claims.iter().zip(json["claims"].as_array().unwrap()) {
        assert!(!c.differences.is_empty(), "{}", c.claim);
        // A t interval is centred on its estimate (a percentile bootstrap's need not be).
        let t_based = !c.method.contains("bootstrap");
        for d in &c.differences {
            assert!(d.ci95.iter().all(|x| x.is_finite()), "{d:?}");
            assert!(!t_based || (d.ci95[0] <= d.estimate && d.estimate <= d.ci95[1]));
            assert_eq!(d.p_value.is_some(), t_based, "{d:?}");
        }
        let outcome = j["outcome"].as_str().unwrap();
        assert!(["holds", "fails", "not_resolved"].contains(&outcome));
        assert_eq!(j["holds"], serde_json::json!(outcome == "holds"));
        assert!(j["differences"][0]["ci95"].as_array().unwrap().len() == 2);
        // Holding needs every interval above 0 (the spacing claim: its last, f = 2.7 against
        // 4.65; its steps need only not be resolved narrower).
        if c.outcome == Outcome::Holds {
            let last = c.differences.last().unwrap();
            assert!(last.ci95[0] > 0.0, "{}", c.evidence);
            let lows = c.differences.iter().map(|d| d.ci95[0]);
            assert!(
                !t_based || lows.clone().all(|lo| lo > 0.0),
                "{}",
                c.evidence
            );
        }
        if c.outcome == Outcome::NotResolved {
            assert!(
                c.evidence.contains("not resolved at n = "),
                "{}",
                c.evidence
            );
        }
    }
    let n_mc = cfg.mc_instances as usize;
    for c in &r.claims[..5] {
        assert_eq!(c.n, n_mc, "{}", c.claim);
    }
    assert_eq!(r.claims[5].n, cfg.spacing_instances as usize);
    // The exponential claim names the model's shape from its saturating alternative.
    let shape = r.claims[0].shape.as_deref().unwrap();
    assert!(!r.claims[0].shape_fits.is_empty(), "{shape}");
    // The two presets are steel's rod and the printed one.
    let g = |p: usize| r.section3.presets[p].shear_modulus_pa;
    assert!(g(0) > 5.0 * g(1), "steel's G against the printed one");
}
