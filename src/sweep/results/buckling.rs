//! Each grid point's weight on bit against its rods' buckling loads (`model::buckling`), for
//! `results.json`'s `buckling` and `warnings` and the warnings of `report.html`: the bit law's
//! nominal weight on bit (`bit::CuttingLaw`), the compression at the bit, of every rod as it
//! was drawn.

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::model::buckling::{Buckling, SpanState, State};
use crate::model::params::Params;
use crate::sweep::plan::SweepPlan;
use crate::sweep::table::source::TableSource;

/// Sets one parameter of a rod to a drawn value.
pub type Setter = fn(&mut Params, f64);

/// The instance parameters (`plan::INSTANCE_PARAMETERS`, the only ones a sweep draws) that
/// enter the weight on bit or the critical loads, each with how a drawn value sets it: the
/// cutting part's three, the wear flats' two and the clearance. The others enter neither
/// (tests/buckling.rs checks both).
pub const AFFECTING: &[(&str, Setter)] = &[
    ("hardness_f", |p, v| p.hardness_f = v),
    ("specific_energy_ratio", |p, v| p.specific_energy_ratio = v),
    ("cutting_force_ratio", |p, v| p.cutting_force_ratio = v),
    ("wear_flat_length_m", |p, v| p.wear_flat_length_m = v),
    ("contact_strength_ratio", |p, v| {
        p.contact_strength_ratio = v
    }),
    ("clearance_m", |p, v| p.clearance_m = v),
];

/// One grid point's rods against their buckling loads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GroupBuckling {
    pub group: usize,
    pub label: String,
    /// At the grid point's own parameters (a drawn parameter at the preset's value).
    pub at_grid_point: Buckling,
    pub rods: u64,
    /// The smallest and largest weight on bit over its rods (N); None where it has none.
    pub load_n: Option<[f64; 2]>,
    /// Its rods whose compression passes the sinusoidal and the helical load in the hole, and
    /// the free span's Euler load (None where the hole is as long as the rod).
    pub rods_past_sinusoidal: u64,
    pub rods_past_helical: u64,
    pub rods_past_free_span_euler: Option<u64>,
}

/// Every grid point's check, and one warning per grid point whose rods pass a critical load
/// (empty in a results.json from before it was recorded).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SweepBuckling {
    /// What load is compared.
    pub load: String,
    pub groups: Vec<GroupBuckling>,
    pub warnings: Vec<String>,
}

/// The check of every grid point over the rods in `source`; where no drawn parameter enters
/// it, each grid point's own check holds for its rods, counted without reading them.
pub fn check(plan: &SweepPlan, source: &dyn TableSource) -> Result<SweepBuckling> {
    let at_groups: Vec<Buckling> = plan
        .groups
        .iter()
        .map(|g| Buckling::at_weight_on_bit(&g.params))
        .collect();
    let mut groups: Vec<GroupBuckling> = plan
        .groups
        .iter()
        .zip(&at_groups)
        .enumerate()
        .map(|(g, (group, b))| GroupBuckling {
            group: g,
            label: group.label(),
            at_grid_point: b.clone(),
            rods: 0,
            load_n: None,
            rods_past_sinusoidal: 0,
            rods_past_helical: 0,
            rods_past_free_span_euler: b.free_span_m.map(|_| 0),
        })
        .collect();
    let count = |entry: &mut GroupBuckling, b: &Buckling| {
        entry.rods += 1;
        let [low, high] = entry.load_n.unwrap_or([b.load_n; 2]);
        entry.load_n = Some([low.min(b.load_n), high.max(b.load_n)]);
        entry.rods_past_sinusoidal += u64::from(b.state != State::Straight);
        entry.rods_past_helical += u64::from(b.state == State::Helical);
        if let Some(n) = &mut entry.rods_past_free_span_euler {
            *n += u64::from(b.free_span_state == Some(SpanState::Buckled));
        }
    };
    let drawn: Vec<(&str, Setter)> = plan
        .random
        .iter()
        .filter_map(|(name, _)| AFFECTING.iter().find(|(n, _)| n == name).copied())
        .collect();
    let table = source.table();
    let columns: Vec<usize> = drawn
        .iter()
        .map(|(name, _)| table.position(name).expect("a drawn parameter's column"))
        .collect();
    source.scan(&columns, &mut |rows| {
        let group_of = rows.columns[1].ints();
        for i in 0..rows.len() {
            let g = group_of[i] as usize;
            if drawn.is_empty() {
                count(&mut groups[g], &at_groups[g]);
                continue;
            }
            let mut p = plan.groups[g].params.clone();
            for (&(_, set), &c) in drawn.iter().zip(&columns) {
                if let Some(v) = rows.columns[c].reals()[i] {
                    set(&mut p, v);
                }
            }
            count(&mut groups[g], &Buckling::at_weight_on_bit(&p));
        }
        Ok(())
    })?;
    let warnings = groups.iter().filter_map(warning).collect();
    Ok(SweepBuckling {
        load: "the bit law's nominal weight on bit (bit::CuttingLaw: cutting plus, under depth_of_cut, the wear flats' contact), the compression at the bit (each part of the rod judged at its largest compression: in a rising hole the rod's weight along it adds towards the chuck)".into(),
        groups,
        warnings,
    })
}

/// The warning of a grid point whose rods pass a critical load, naming it; None where none do.
fn warning(g: &GroupBuckling) -> Option<String> {
    let kn = |v: f64| format!("{:.1} kN", 1e-3 * v);
    let b = &g.at_grid_point;
    let mut passed = vec![];
    if g.rods_past_sinusoidal > 0 {
        passed.push(format!(
            "{} of {} rods pass the sinusoidal (Dawson–Paslay) load ({} at the grid point)",
            g.rods_past_sinusoidal,
            g.rods,
            kn(b.sinusoidal_n)
        ));
    }
    if g.rods_past_helical > 0 {
        passed.push(format!(
            "{} the helical onset load ({})",
            g.rods_past_helical,
            kn(b.helical_n)
        ));
    }
    if let (Some(n), Some(euler), Some(span)) = (
        g.rods_past_free_span_euler.filter(|&n| n > 0),
        b.free_span_euler_n,
        b.free_span_m,
    ) {
        passed.push(format!(
            "{n} of {} rods pass the Euler load {} of the {span:.2} m span outside the hole",
            g.rods,
            kn(euler)
        ));
    }
    let [low, high] = g.load_n?;
    if passed.is_empty() {
        return None;
    }
    let load = if low == high {
        kn(low)
    } else {
        format!("{} to {}", kn(low), kn(high))
    };
    Some(format!(
        "buckling: grid point {} ({}), weight on bit {load}: {}",
        g.group,
        g.label,
        passed.join("; ")
    ))
}
