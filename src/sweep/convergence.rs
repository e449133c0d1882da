//! Running the time-step convergence study (`auger convergence`): the first rods of every grid
//! point of a sweep file, each at Δt, Δt/2, Δt/4, … (the same draws and pick-load streams, so
//! the same rods), and twins at Δt whose hardness differs by `TWIN_RELATIVE`; the statistics
//! are `analysis::convergence`'s.

use crate::analysis::convergence::{study, CaseConvergence};
use crate::backend::Engine;
use crate::error::{Error, Result};
use crate::model::instance::InstanceParams;
use crate::progress::{Observer, Stage};
use crate::setup::Tables;
use crate::sweep::SweepPlan;

/// The twins' relative change of hardness: a few f32 roundings of the values it sets (the
/// issue's 10⁻⁹ is below f32's resolution, so it would change nothing).
pub const TWIN_RELATIVE: f64 = 1e-6;

/// What to run: rods per grid point and how many halvings of the file's step.
#[derive(Clone, Copy, Debug)]
pub struct StudySize {
    pub rods: u32,
    pub halvings: u32,
}

impl StudySize {
    /// Refuses a study that cannot judge: one rod has no interval, no halving no comparison.
    pub fn validate(&self) -> Result<()> {
        if self.rods < 2 {
            return Err(Error::invalid(
                "rods",
                self.rods,
                "a mean's interval needs at least 2 rods",
            ));
        }
        if self.halvings < 1 {
            return Err(Error::invalid(
                "halvings",
                self.halvings,
                "the study compares at least two steps",
            ));
        }
        Ok(())
    }
}

/// The study of every grid point of `plan`, in grid order; `observer` is told a line per run
/// and may stop the study between batches.
pub fn run(
    plan: &SweepPlan,
    size: StudySize,
    engine: &Engine,
    observer: &dyn Observer,
) -> Result<(Vec<f64>, Vec<CaseConvergence>)> {
    size.validate()?;
    let per_group = size.rods.min(plan.instances_per_group);
    let dt = plan.base.dt_s;
    let steps: Vec<f64> = (0..=size.halvings)
        .map(|k| dt / 2f64.powi(k as i32))
        .collect();
    let mut cases = Vec::with_capacity(plan.groups.len());
    for (g, group) in plan.groups.iter().enumerate() {
        let label = plan.groups[g]
            .values
            .iter()
            .map(|(name, v)| match v {
                Some(x) => format!("{name} = {x}"),
                None => format!("{name} = none"),
            })
            .collect::<Vec<_>>()
            .join(", ");
        let label = if label.is_empty() {
            "all rods".into()
        } else {
            label
        };
        let indices: Vec<u32> = (0..per_group)
            .map(|k| g as u32 * plan.instances_per_group + k)
            .collect();
        let rods_at = |step: f64, twin: bool| -> Result<Vec<_>> {
            let mut rod = group.params.clone();
            rod.dt_s = step;
            let tables = Tables::<f32>::new(&rod);
            let mut params = Vec::with_capacity(indices.len());
            for &i in &indices {
                let (mut p, _) = plan.instance(i)?;
                p.dt_s = step;
                if twin {
                    p.hardness_f *= 1.0 + TWIN_RELATIVE;
                }
                let (seed, key) = plan.noise_key(i);
                params.push(InstanceParams::new(&p, seed, key));
            }
            engine.run(&tables, &params, &Stage::untracked(observer))
        };
        let mut levels = Vec::with_capacity(steps.len());
        for &step in &steps {
            observer.say(&format!("{label}: {per_group} rods at dt = {step:e} s"));
            levels.push(rods_at(step, false)?);
        }
        observer.say(&format!("{label}: {per_group} twins at dt = {dt:e} s"));
        let twins = rods_at(dt, true)?;
        cases.push(study(&label, &levels, &twins, &plan.base.measure_points_m));
    }
    Ok((steps, cases))
}
