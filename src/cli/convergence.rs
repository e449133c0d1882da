//! `auger convergence`: the time-step convergence study of a sweep file's rods.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use serde::Serialize;

use auger::analysis::convergence::{CaseConvergence, RARE_RODS, RELATIVE_ALLOWANCE};
use auger::backend::BackendChoice;
use auger::output::atomic;
use auger::output::outdir::OutDir;
use auger::sweep::convergence::{self, StudySize, TWIN_RELATIVE};
use auger::sweep::{self, sections::Reader};

#[derive(clap::Args, Debug)]
pub struct ConvergenceArgs {
    /// The sweep file whose rods are studied (sweeps/convergence.toml: the paper's cases).
    pub file: PathBuf,
    /// Rods per grid point (the file's first ones).
    #[arg(long, default_value_t = 32)]
    pub rods: u32,
    /// How many times the file's step is halved (2: Δt, Δt/2, Δt/4).
    #[arg(long, default_value_t = 2)]
    pub halvings: u32,
    /// Backend: auto (a hardware GPU if present, else the CPU), cpu or gpu.
    #[arg(long, default_value = "auto")]
    pub backend: BackendChoice,
    /// Worker threads (0: all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Output folder: convergence.json and convergence.md.
    #[arg(long, default_value = "out/convergence")]
    pub out: PathBuf,
}

#[derive(Serialize)]
struct Report<'a> {
    file: String,
    fingerprint: &'a str,
    backend: &'static str,
    device: String,
    steps_s: &'a [f64],
    twin_relative_hardness: f64,
    relative_allowance: f64,
    cases: &'a [CaseConvergence],
}

pub fn run(a: ConvergenceArgs) -> Result<()> {
    let plan = sweep::load_for(&a.file, Reader::Convergence)?;
    let size = StudySize {
        rods: a.rods,
        halvings: a.halvings,
    };
    size.validate()?;
    for (_, w) in auger::model::limits::check(&plan.base, false, false)? {
        eprintln!("warning: {w}");
    }
    let out = OutDir::claim(&a.out)?;
    let engine = super::engine(a.backend, a.threads)?;
    let (steps, cases) = convergence::run(&plan, size, &engine, &super::progress::Stderr)?;
    let report = Report {
        file: a.file.display().to_string(),
        fingerprint: &plan.fingerprint,
        backend: engine.kind(),
        device: engine.device(),
        steps_s: &steps,
        twin_relative_hardness: TWIN_RELATIVE,
        relative_allowance: RELATIVE_ALLOWANCE,
        cases: &cases,
    };
    let md = markdown(&report);
    atomic::write(&out.join("convergence.md"), md.as_bytes())?;
    // Last: convergence.json marks the study complete.
    atomic::write_json(&out.join("convergence.json"), &report)?;
    for case in &cases {
        let total = case.observables.len();
        let converged = case.observables.iter().filter(|o| o.converged).count();
        let chaotic = case.observables.iter().filter(|o| o.chaotic).count();
        let biased = case.observables.iter().filter(|o| o.step_bias).count();
        println!(
            "{}: {converged}/{total} observables converged at dt = {:e} s, {biased} with a resolved step bias over 1 %, {chaotic} chaotic{}",
            case.label,
            steps[0],
            if case.diverged > 0 {
                format!(", {} rods diverged and left out", case.diverged)
            } else {
                String::new()
            }
        );
        for o in case.observables.iter().filter(|o| !o.converged) {
            println!("  not converged: {}", line_of(o));
        }
        for o in case
            .observables
            .iter()
            .filter(|o| o.converged && o.step_bias)
        {
            println!(
                "  converged within its interval, biased rod by rod: {}",
                line_of(o)
            );
        }
        for o in case
            .observables
            .iter()
            .filter(|o| o.converged && o.rare_event && o.change != 0.0)
        {
            println!("  converged as a rare event: {}", line_of(o));
        }
    }
    println!("wrote {}", a.out.display());
    Ok(())
}

fn line_of(o: &auger::analysis::convergence::ObservableConvergence) -> String {
    let last = o.mean.len() - 1;
    let m_last = o.mean[last].mean;
    let pct = |x: f64| {
        if m_last != 0.0 {
            format!("{:+.2} %", 100.0 * x / m_last.abs())
        } else {
            format!("{x:+.3e}")
        }
    };
    let paired = &o.paired_change;
    format!(
        "{}: {:.4} → {:.4}, change {} [{}, {}] (allowed {}), order {}, Richardson error {}{}",
        o.name,
        o.mean[0].mean,
        m_last,
        pct(o.change),
        pct(paired.ci95[0]),
        pct(paired.ci95[1]),
        pct(o.allowance).trim_start_matches('+'),
        o.observed_order.map_or("n/a".into(), |p| format!("{p:.2}")),
        o.richardson_error.map_or("n/a".into(), pct),
        if o.chaotic { ", chaotic" } else { "" }
    ) + &if o.rare_event {
        format!(
            ", a rare event (exact interval at the finest step [{:.4}, {:.4}])",
            o.reference_ci95[0], o.reference_ci95[1]
        )
    } else {
        String::new()
    }
}

fn markdown(r: &Report) -> String {
    let mut s = String::new();
    let steps: Vec<String> = r.steps_s.iter().map(|d| format!("{d:e}")).collect();
    let _ = writeln!(s, "# Time-step convergence: {}\n", r.file);
    let _ = writeln!(
        s,
        "Steps {} s on the {} backend ({}). An observable is converged when its ensemble mean at the step used is within {} % of the finest step's, or within that mean's 95 % interval if wider (for a rare event, which at most {} of the rods have at all, the interval is the exact Clopper–Pearson interval of the share of rods that have it, times their mean value: the normal interval fails there); \"step bias resolved\": the rod-by-rod change's 95 % interval excludes zero and the change is over 1 %. \"Chaotic\": twins whose hardness differs by {:e} part by at least half as much as the step changes the rods.\n",
        steps.join(", "),
        r.backend,
        r.device,
        100.0 * r.relative_allowance,
        RARE_RODS,
        r.twin_relative_hardness
    );
    for case in r.cases {
        let _ = writeln!(
            s,
            "## {} ({} rods{})\n",
            case.label,
            case.rods,
            if case.diverged > 0 {
                format!(", {} diverged and left out", case.diverged)
            } else {
                String::new()
            }
        );
        let means: Vec<String> = steps.iter().map(|d| format!("mean at {d}")).collect();
        let _ = writeln!(
            s,
            "| observable | {} | p95 at {} | p95 at {} | change | paired change [95 %] | allowed | order | Richardson error | twins/step | verdict |",
            means.join(" | "),
            steps[0],
            steps[steps.len() - 1]
        );
        let _ = writeln!(s, "|{}", "---|".repeat(steps.len() + 10));
        for o in &case.observables {
            let m: Vec<String> = o.mean.iter().map(|c| c.text(4)).collect();
            let ratio = if o.step_spread > 0.0 {
                format!("{:.2}", o.twin_spread / o.step_spread)
            } else {
                "n/a".into()
            };
            let mut verdict = match (o.converged, o.chaotic) {
                (true, false) => "converged",
                (true, true) => "converged (mean; rods chaotic)",
                (false, false) => "NOT converged",
                (false, true) => "NOT converged (rods chaotic)",
            }
            .to_string();
            if o.step_bias {
                verdict.push_str("; step bias resolved");
            }
            if o.rare_event {
                let _ = write!(
                    verdict,
                    "; rare event: exact interval [{:.4}, {:.4}]",
                    o.reference_ci95[0], o.reference_ci95[1]
                );
            }
            let _ = writeln!(
                s,
                "| {} | {} | {:.4} | {:.4} | {:+.3e} | {} | {:.3e} | {} | {} | {} | {} |",
                o.name,
                m.join(" | "),
                o.p95[0],
                o.p95[o.p95.len() - 1],
                o.change,
                o.paired_change.text(4),
                o.allowance,
                o.observed_order.map_or("n/a".into(), |p| format!("{p:.2}")),
                o.richardson_error
                    .map_or("n/a".into(), |e| format!("{e:+.3e}")),
                ratio,
                verdict
            );
        }
        s.push('\n');
    }
    s
}
