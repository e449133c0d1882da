//! Writes a reproduction: report.json (the `rows` the issue names, and everything behind them),
//! report.md (the tables) and SVG figures. report.json is written last.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::Result;
use crate::output::atomic;
use crate::report::plot;
use crate::reproduce::{paper, Report};

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("—".into(), |x| format!("{x:.digits$}"))
}

fn spacing_label(s: Option<f64>) -> String {
    s.map_or("none".into(), |v| format!("{v} m"))
}

/// The Markdown tables.
pub fn markdown(r: &Report) -> String {
    let mut m = String::new();
    let c = &r.calibration;
    let _ = writeln!(
        m,
        "# auger reproduce: the paper's results, calibrated and predicted\n"
    );
    let _ = writeln!(
        m,
        "Backend: {}. Wall time {:.1} s. Configuration: §3 cases {} s; Monte Carlo {} rods × {} s \
         per hardness; spacing study {} rods per cell × {} s; drill-ahead field model up to {} m, {} \
         holes per stabilizer layout.\n",
        r.backend,
        r.wall_s,
        r.config.duration_s,
        r.config.mc_instances,
        r.config.mc_duration_s,
        r.config.spacing_instances,
        r.config.spacing_duration_s,
        r.config.field.max_length_m(),
        r.config.field.holes
    );
    let _ = writeln!(m, "## Calibration\n");
    let _ = writeln!(m, "| parameter | fitted to | value |\n| --- | --- | --- |");
    for p in &r.section3.presets {
        let _ = writeln!(
            m,
            "| §3, preset {} ({} law): specific_energy_ratio (ε/σ_c) | peak axial velocity 6.474 mm/s at f = 4.65 | {:.4} ({:.3} mm/s, {}) |",
            p.preset,
            r.section3.bit_law.name(),
            p.specific_energy_ratio,
            p.calibrated_peak_mm_s,
            match p.calibration_runs {
                0 => "the field's calibration, the same case".to_string(),
                n => format!("{n} runs"),
            }
        );
    }
    let _ = writeln!(
        m,
        "| field (and `auger calibrate`): specific_energy_ratio (ε/σ_c) | peak axial velocity 6.474 mm/s at f = 4.65, the paper preset's own law | {:.4} ({:.3} mm/s, {} runs) |",
        c.specific_energy_ratio, c.peak_axial_velocity_mm_s, c.iterations
    );
    let _ = writeln!(
        m,
        "| field: the bit's lateral steerability χ | group 4 (no stabilizers) leaves the seam at 27 m on average | {:.5} (group 4 at {:.2} m, {} drill-ahead runs) |",
        c.field_steerability, c.field_group4_depth_m, c.field_iterations
    );
    let _ = writeln!(
        m,
        "| field: the feed cylinder's area | group 4's feed-force rise reads its 7 MPa | {:.3e} m² |\n",
        c.field_cylinder_area_m2
    );
    let _ = writeln!(m, "## Every comparison\n");
    let _ = writeln!(
        m,
        "| quantity | paper | auger | relative error | role |\n| --- | --- | --- | --- | --- |"
    );
    for row in &r.rows {
        let _ = writeln!(
            m,
            "| {} | {} | {} | {} | {} |",
            row.quantity,
            row.paper,
            opt(row.auger, 3),
            row.relative_error
                .map_or("—".into(), |e| format!("{:+.1} %", 100.0 * e)),
            row.role
        );
    }
    m.push_str(&claims_markdown(r));
    m.push_str(&presets_markdown(r));
    let _ = writeln!(
        m,
        "\n## §3 deterministic cases (seed 1, preset {}, {} law)\n",
        r.section3
            .presets
            .first()
            .map_or("paper", |p| p.preset.as_str()),
        r.section3.bit_law.name()
    );
    let _ = writeln!(
        m,
        "| f | max radius at 4/8/12/16/20 m (mm) | mean radius (mm) | variance (mm²) | fit b (/m), R² | shape (ΔAICc) | peak axial (mm/s) | axial frequency (Hz) |\n| --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    let list = |v: &[f64], d: usize| {
        v.iter()
            .map(|x| format!("{x:.d$}"))
            .collect::<Vec<_>>()
            .join(" / ")
    };
    for d in &r.deterministic {
        let _ = writeln!(
            m,
            "| {} | {} | {} | {} | {} | {} | {:.3} | {:.2} |",
            d.hardness_f,
            list(&d.max_radius_mm, 2),
            list(&d.mean_radius_mm, 2),
            list(&d.radius_variance_mm2, 2),
            d.fit
                .as_ref()
                .map_or("—".into(), |f| format!("{:.4}, {:.2}", f.b_per_m, f.r2)),
            d.shape.as_ref().map_or("—".into(), |s| format!(
                "{} ({:+.1})",
                s.shape.name(),
                s.delta_aicc
            )),
            d.peak_axial_velocity_mm_s,
            d.axial_frequency_hz
        );
    }
    let _ = writeln!(
        m,
        "\n## §3 Monte Carlo (clearance and perturbation strength drawn)\n"
    );
    let _ = writeln!(
        m,
        "| f | rods | peak axial mean [P5, P95] (mm/s) | axial frequency mean (Hz) | mean max radius at 4/8/12/16/20 m (mm) | ensemble fit b [95 %] (/m) |\n| --- | --- | --- | --- | --- | --- |"
    );
    for e in &r.monte_carlo {
        let _ = writeln!(
            m,
            "| {} | {} | {:.3} [{:.3}, {:.3}] | {:.2} | {} | {} {} |",
            e.hardness_f,
            e.instances,
            e.peak_axial_velocity_mm_s.mean,
            e.peak_axial_velocity_mm_s.p5,
            e.peak_axial_velocity_mm_s.p95,
            e.axial_frequency_hz.mean,
            list(
                &e.max_radius_mm.iter().map(|s| s.mean).collect::<Vec<_>>(),
                2
            ),
            opt(e.fit_b_per_m, 4),
            e.fit_b_ci95
                .map_or(String::new(), |c| format!("[{:.4}, {:.4}]", c[0], c[1]))
        );
    }
    let _ = writeln!(
        m,
        "\n## Stabilizer spacing (limit {} mm anywhere, target probability {})\n",
        r.config.radius_limit_mm, r.config.target_probability
    );
    let _ = writeln!(
        m,
        "| f | spacings | exceedance | recommended | jump rule | paper |\n| --- | --- | --- | --- | --- | --- |"
    );
    for (k, s) in r.spacing.iter().enumerate() {
        let _ = writeln!(
            m,
            "| {} | {} | {} | {} | {} | {} m |",
            s.hardness_f,
            s.spacings_m
                .iter()
                .map(|x| spacing_label(*x))
                .collect::<Vec<_>>()
                .join(", "),
            list(&s.exceedance_probability, 2),
            opt(s.recommended_spacing_m, 0),
            opt(s.jump_rule_spacing_m, 0),
            paper::RECOMMENDED_SPACING_M[k]
        );
    }
    let _ = writeln!(
        m,
        "\n## §4 field experiment (f = 2.5, 8° seam, holes along its {})\n",
        match r.config.field.course {
            crate::drill::HoleCourse::Strike => "strike, level",
            crate::drill::HoleCourse::UpDip => "dip, rising at 8°",
        }
    );
    let _ = writeln!(
        m,
        "| stabilizers | depth (m), 95 % interval | paper | feed-force rise (N) | pressure increment (MPa), 95 % interval | paper | holes (still in seam, diverged) |\n| --- | --- | --- | --- | --- | --- | --- |"
    );
    for (k, g) in r.field.iter().enumerate() {
        let _ = writeln!(
            m,
            "| {} | {} | {} | {:.1} | {} | {} | {} ({}, {}) |",
            spacing_label(g.spacing_m),
            g.depth_m.text(1),
            paper::FIELD_DEPTH_M[k],
            g.feed_rise_n.mean,
            g.pressure_increment_mpa.text(2),
            paper::FIELD_INCREMENT_MPA[k],
            g.holes,
            g.censored,
            g.diverged
        );
    }
    let _ = writeln!(
        m,
        "\n### Reachable depth per stabilizer (drill-ahead, common random numbers)\n"
    );
    m.push_str(&crate::drill::economy::markdown(
        &r.field_tradeoff,
        r.field.last().map_or(0, |g| g.censored),
        paper::FIELD_SECTION_M,
        r.config.field.max_length_m(),
    ));
    if let Some(b) = &r.bracket {
        let spacings: Vec<f64> = paper::FIELD_SPACINGS_M.iter().flatten().copied().collect();
        let _ = writeln!(
            m,
            "\n### The field order, bracketed over the choices the paper does not fix\n"
        );
        m.push_str(&crate::reproduce::bracket::markdown(b, &spacings));
    }
    m
}

/// The claims, outcome first, each with the intervals it rests on.
fn claims_markdown(r: &Report) -> String {
    let mut m = String::new();
    let _ = writeln!(m, "\n## The paper's qualitative claims\n");
    let _ = writeln!(
        m,
        "Each claim is judged on the 95 % intervals of the differences it rests on, each oriented \
         so that the claim says it is positive: it holds where every interval lies above 0, fails \
         where one lies below, and is otherwise not resolved at the ensembles' size.\n"
    );
    let _ = writeln!(
        m,
        "| outcome | claim | differences, 95 % intervals | method | evidence |\n| --- | --- | --- | --- | --- |"
    );
    for cl in &r.claims {
        let outcome = match &cl.verdict {
            Some(v) => format!("**{}** (bracketed: {v})", cl.outcome.name()),
            None => format!("**{}**", cl.outcome.name()),
        };
        let d = crate::reproduce::claims::listed(&cl.differences, 3, &cl.unit, "<br>");
        let _ = writeln!(
            m,
            "| {outcome} | {} | {d} | {} | {} |",
            cl.claim, cl.method, cl.evidence
        );
    }
    m
}

/// §3's cases under each preset against the paper's numbers.
fn presets_markdown(r: &Report) -> String {
    let mut m = String::new();
    let s = &r.section3;
    let _ = writeln!(
        m,
        "\n## §3 under each preset ({} law, each calibrated on f = 4.65)\n",
        s.bit_law.name()
    );
    let _ = writeln!(m, "{}.\n", s.better_fit);
    let _ = writeln!(
        m,
        "| preset | G (Pa) | ε/σ_c | peak axial at f = 4.65 / 3.7 / 2.7 (mm/s; paper 6.474 / 5.243 / 3.785) | RMS relative error, predicted peaks | max radius point 2 − point 1 at f = 4.65 / 3.7 / 2.7 (mm; paper 1–1.5 at 4.65 and 3.7) | shape by AICc |\n| --- | --- | --- | --- | --- | --- | --- |"
    );
    for p in &s.presets {
        let _ = writeln!(
            m,
            "| {} | {:.3e} | {:.4} | {} | {:.1} % | {} | {} |",
            p.preset,
            p.shear_modulus_pa,
            p.specific_energy_ratio,
            p.peak_axial_velocity_mm_s
                .iter()
                .map(|x| format!("{x:.3}"))
                .collect::<Vec<_>>()
                .join(" / "),
            100.0 * p.peak_rms_relative_error,
            p.first_jump_mm
                .iter()
                .map(|x| format!("{x:.2}"))
                .collect::<Vec<_>>()
                .join(" / "),
            p.shape
                .iter()
                .map(|x| x.map_or("—", |s| s.name()))
                .collect::<Vec<_>>()
                .join(" / ")
        );
    }
    m
}

/// Writes report.md, the figures and report.json (last) into `dir`.
pub fn write(dir: &Path, r: &Report) -> Result<()> {
    atomic::ensure_dir(dir)?;
    let depths = paper_points();
    for d in &r.deterministic {
        plot::radius_depth(
            &dir.join(format!("radius_depth_f{}.svg", d.hardness_f)),
            &format!("max vibration radius, f = {} (deterministic)", d.hardness_f),
            &depths,
            ("max radius of this rod (mm)", &d.max_radius_mm),
            None,
            d.fit.as_ref(),
        )?;
        let trace: Vec<(f64, f64)> = d
            .samples
            .iter()
            .map(|s| (s.time_s, 1e3 * s.points[d.peak_point][3]))
            .collect();
        plot::lines(
            &dir.join(format!("axial_velocity_f{}.svg", d.hardness_f)),
            &format!(
                "axial vibration velocity at {} m, f = {}",
                depths[d.peak_point], d.hardness_f
            ),
            "time (s)",
            "mm/s",
            &[(
                "axial vibration velocity, this rod (mm/s), one sample every 25 steps".into(),
                trace,
            )],
        )?;
    }
    plot::depth_tradeoff(
        &dir.join("field_depth_per_stabilizer.svg"),
        &r.field_tradeoff,
        r.field.last().map_or(f64::NAN, |g| g.depth_m.mean),
    )?;
    let exceed: Vec<plot::ExceedanceSeries> = r
        .spacing
        .iter()
        .map(|s| plot::ExceedanceSeries {
            label: format!("f = {}", s.hardness_f),
            levels: s
                .spacings_m
                .iter()
                .zip(&s.exceedance_probability)
                .zip(&s.exceedance_ci95)
                .map(|((&sp, &p), &ci)| (sp, p, ci))
                .collect(),
        })
        .collect();
    plot::exceedance(
        &dir.join("spacing_exceedance.svg"),
        "exceedance probability by stabilizer spacing",
        r.config.radius_limit_mm,
        Some(r.config.target_probability),
        &exceed,
    )?;
    atomic::write(&dir.join("report.md"), markdown(r).as_bytes())?;
    let page = crate::reproduce::page::page(dir, r)?;
    crate::report::html::write(dir, &page)?;
    atomic::write_json(&dir.join("report.json"), r)?;
    Ok(())
}

fn paper_points() -> Vec<f64> {
    crate::Params::paper().measure_points_m
}
