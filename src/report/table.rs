//! The instance table's columns, one definition for `instances.csv` and `instances.parquet`:
//! per instance its index and grid point, the group's hardness (unless drawn) and spacing, the
//! drawn values, the observables (none for a diverged instance) and when it diverged.

use crate::sweep::run::InstanceRecord;
use crate::sweep::SweepPlan;

/// What a column holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Int,
    /// A number, or none (a diverged instance's observables, a healthy one's divergence time).
    Real,
    Text,
}

/// One cell.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    Int(i64),
    Real(Option<f64>),
    Text(String),
}

impl Cell {
    /// As `instances.csv` writes it: numbers in their shortest exact form, none as empty.
    pub fn csv(&self) -> String {
        match self {
            Cell::Int(i) => i.to_string(),
            Cell::Real(Some(v)) => v.to_string(),
            Cell::Real(None) => String::new(),
            Cell::Text(t) => t.clone(),
        }
    }
}

/// The columns of one sweep's table.
pub struct InstanceTable<'a> {
    plan: &'a SweepPlan,
    /// A drawn hardness is in its own column among the draws; the group's would be the preset's.
    group_hardness: bool,
}

impl<'a> InstanceTable<'a> {
    pub fn new(plan: &'a SweepPlan) -> Self {
        InstanceTable {
            plan,
            group_hardness: !plan.is_drawn("hardness_f"),
        }
    }

    /// Every column's name and kind, in order.
    pub fn columns(&self) -> Vec<(String, Kind)> {
        let mut c = vec![
            ("index".to_string(), Kind::Int),
            ("group".into(), Kind::Int),
        ];
        if self.group_hardness {
            c.push(("hardness_f".into(), Kind::Real));
        }
        c.push(("spacing_m".into(), Kind::Text));
        c.extend(
            self.plan
                .random
                .iter()
                .map(|(n, _)| (n.clone(), Kind::Real)),
        );
        for k in 1..=self.plan.base.measure_points_m.len() {
            for field in [
                "max_radius_mm",
                "peak_axial_velocity_mm_s",
                "contact_fraction",
            ] {
                c.push((format!("p{k}_{field}"), Kind::Real));
            }
        }
        for name in [
            "max_radius_any_mm",
            "max_penetration_mm",
            "bit_speed_fluctuation",
            "diverged_at_s",
        ] {
            c.push((name.into(), Kind::Real));
        }
        c
    }

    /// One instance's cells, in the columns' order.
    pub fn row(&self, r: &InstanceRecord) -> Vec<Cell> {
        let gp = &self.plan.groups[r.group].params;
        let mut row = vec![Cell::Int(r.index as i64), Cell::Int(r.group as i64)];
        if self.group_hardness {
            row.push(Cell::Real(Some(gp.hardness_f)));
        }
        row.push(Cell::Text(
            match (&gp.stabilizer_positions_m, gp.stabilizer_spacing_m) {
                (Some(_), _) => "positions".into(),
                (None, s) => s.map_or("none".into(), |s| s.to_string()),
            },
        ));
        row.extend(r.drawn.iter().map(|v| Cell::Real(Some(*v))));
        let o = &r.observables;
        // A diverged instance has no observables: none, never numbers that look real.
        let cell = |v: f64| Cell::Real((!o.diverged()).then_some(v));
        for p in &o.points {
            row.push(cell(p.max_radius_mm));
            row.push(cell(p.peak_axial_velocity_mm_s));
            row.push(cell(p.contact_fraction));
        }
        row.extend(
            [
                o.max_radius_any_mm,
                o.max_penetration_mm,
                o.bit_speed_fluctuation,
            ]
            .map(cell),
        );
        row.push(Cell::Real(o.diverged_at_s));
        row
    }
}
