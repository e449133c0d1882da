//! The instance table's columns, one definition for `instances.csv` and `instances.parquet`:
//! per instance its index and grid point, the group's hardness (unless drawn) and spacing, the
//! drawn values, every observable (none for a diverged instance) and when it diverged. The
//! table holds everything a record holds, so the analysis, the merge and a resumed run read
//! their records back from it exactly (`InstanceTable::record`).

use crate::observe::{Observables, PointObservables, POINT_FIELDS, ROD_FIELDS};
use crate::sweep::table::InstanceRecord;
use crate::sweep::SweepPlan;

/// What a column holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Int,
    /// A number, or none (a diverged instance's observables, a healthy one's divergence time).
    Real,
    Text,
}

/// What one column is, so that a cell is read from a record and written back into one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Column {
    Index,
    Group,
    GroupHardness,
    Spacing,
    Drawn(usize),
    /// (measure point, field of `POINT_FIELDS`).
    Point(usize, usize),
    /// A field of `ROD_FIELDS`.
    Rod(usize),
    DivergedAt,
}

/// One column's values over a run of rows.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    Int(Vec<i64>),
    Real(Vec<Option<f64>>),
    Text(Vec<String>),
}

impl Values {
    pub fn empty(kind: Kind) -> Self {
        match kind {
            Kind::Int => Values::Int(vec![]),
            Kind::Real => Values::Real(vec![]),
            Kind::Text => Values::Text(vec![]),
        }
    }

    pub fn len(&self) -> usize {
        match self {
            Values::Int(v) => v.len(),
            Values::Real(v) => v.len(),
            Values::Text(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Moves the first `n` values out.
    pub fn split_front(&mut self, n: usize) -> Values {
        match self {
            Values::Int(v) => Values::Int(v.drain(..n).collect()),
            Values::Real(v) => Values::Real(v.drain(..n).collect()),
            Values::Text(v) => Values::Text(v.drain(..n).collect()),
        }
    }

    /// Appends `other`, of the same kind.
    pub fn append(&mut self, other: Values) {
        match (self, other) {
            (Values::Int(a), Values::Int(b)) => a.extend(b),
            (Values::Real(a), Values::Real(b)) => a.extend(b),
            (Values::Text(a), Values::Text(b)) => a.extend(b),
            _ => unreachable!("a column keeps its kind"),
        }
    }

    /// Row `i` as `instances.csv` writes it: numbers in their shortest exact form, none as empty.
    pub fn csv(&self, i: usize) -> String {
        match self {
            Values::Int(v) => v[i].to_string(),
            Values::Real(v) => v[i].map_or(String::new(), |x| x.to_string()),
            Values::Text(v) => v[i].clone(),
        }
    }

    pub fn ints(&self) -> &[i64] {
        match self {
            Values::Int(v) => v,
            _ => unreachable!("an Int column"),
        }
    }

    pub fn reals(&self) -> &[Option<f64>] {
        match self {
            Values::Real(v) => v,
            _ => unreachable!("a Real column"),
        }
    }
}

/// A run of consecutive rows, column by column in the table's order.
#[derive(Clone, Debug, PartialEq)]
pub struct Rows {
    pub columns: Vec<Values>,
}

impl Rows {
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Values::len)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The instance index of each row.
    pub fn indices(&self) -> &[i64] {
        self.columns[0].ints()
    }
}

/// The columns of one sweep's table.
pub struct InstanceTable<'a> {
    plan: &'a SweepPlan,
    columns: Vec<(String, Kind, Column)>,
}

impl<'a> InstanceTable<'a> {
    pub fn new(plan: &'a SweepPlan) -> Self {
        let mut c = vec![
            ("index".to_string(), Kind::Int, Column::Index),
            ("group".into(), Kind::Int, Column::Group),
        ];
        // A drawn hardness is in its own column among the draws; the group's would be the preset's.
        if !plan.is_drawn("hardness_f") {
            c.push(("hardness_f".into(), Kind::Real, Column::GroupHardness));
        }
        c.push(("spacing_m".into(), Kind::Text, Column::Spacing));
        for (i, (name, _)) in plan.random.iter().enumerate() {
            c.push((name.clone(), Kind::Real, Column::Drawn(i)));
        }
        for k in 0..plan.base.measure_points_m.len() {
            for (f, (field, _)) in POINT_FIELDS.iter().enumerate() {
                c.push((
                    format!("p{}_{field}", k + 1),
                    Kind::Real,
                    Column::Point(k, f),
                ));
            }
        }
        for (f, (field, _)) in ROD_FIELDS.iter().enumerate() {
            c.push((field.to_string(), Kind::Real, Column::Rod(f)));
        }
        c.push(("diverged_at_s".into(), Kind::Real, Column::DivergedAt));
        InstanceTable { plan, columns: c }
    }

    /// Every column's name and kind, in order.
    pub fn columns(&self) -> Vec<(String, Kind)> {
        self.columns
            .iter()
            .map(|(n, k, _)| (n.clone(), *k))
            .collect()
    }

    /// The position of the column named `name`.
    pub fn position(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|(n, _, _)| n == name)
    }

    /// The position of a measure point's observable (`field` as in `PointObservables`).
    pub fn point_column(&self, point: usize, field: &str) -> usize {
        self.position(&format!("p{}_{field}", point + 1))
            .expect("a point observable's column")
    }

    /// The group's spacing as the table writes it.
    fn spacing_text(&self, group: usize) -> String {
        let gp = &self.plan.groups[group].params;
        match (&gp.stabilizer_positions_m, gp.stabilizer_spacing_m) {
            (Some(_), _) => "positions".into(),
            (None, s) => s.map_or("none".into(), |s| s.to_string()),
        }
    }

    /// Column `c` of one record as a number (None: null); not for the spacing's text.
    pub fn real(&self, c: usize, r: &InstanceRecord) -> Option<f64> {
        let o = &r.observables;
        // A diverged instance has no observables: none, never numbers that look real.
        let observed = |v: f64| (!o.diverged()).then_some(v);
        match self.columns[c].2 {
            Column::Index => Some(r.index as f64),
            Column::Group => Some(r.group as f64),
            Column::GroupHardness => Some(self.plan.groups[r.group].params.hardness_f),
            Column::Spacing => None,
            Column::Drawn(i) => Some(r.drawn[i]),
            Column::Point(k, f) => observed(POINT_FIELDS[f].1(&o.points[k])),
            Column::Rod(f) => observed(ROD_FIELDS[f].1(o)),
            Column::DivergedAt => o.diverged_at_s,
        }
    }

    /// Records as rows.
    pub fn rows(&self, records: &[InstanceRecord]) -> Rows {
        self.rows_of(records, None)
    }

    /// Records as rows, with only the columns in `wanted` filled (the index and group always).
    pub fn rows_of(&self, records: &[InstanceRecord], wanted: Option<&[usize]>) -> Rows {
        let columns = self
            .columns
            .iter()
            .enumerate()
            .map(|(c, (_, kind, column))| match kind {
                _ if c > 1 && wanted.is_some_and(|w| !w.contains(&c)) => Values::empty(*kind),
                Kind::Int => Values::Int(
                    records
                        .iter()
                        .map(|r| match column {
                            Column::Index => r.index as i64,
                            _ => r.group as i64,
                        })
                        .collect(),
                ),
                Kind::Real => Values::Real(records.iter().map(|r| self.real(c, r)).collect()),
                Kind::Text => {
                    Values::Text(records.iter().map(|r| self.spacing_text(r.group)).collect())
                }
            })
            .collect();
        Rows { columns }
    }

    /// Row `i` of `rows` as the record it was written from. A diverged instance's observables
    /// were not written: they read back as NaN, with its divergence time.
    pub fn record(&self, rows: &Rows, i: usize) -> InstanceRecord {
        let points = self.plan.base.measure_points_m.len();
        let mut r = InstanceRecord {
            index: 0,
            group: 0,
            drawn: vec![f64::NAN; self.plan.random.len()],
            observables: Observables {
                points: vec![PointObservables::default(); points],
                ..Default::default()
            },
        };
        for ((_, _, column), values) in self.columns.iter().zip(&rows.columns) {
            let real = || match values {
                Values::Real(v) => v[i],
                _ => None,
            };
            let value = || real().unwrap_or(f64::NAN);
            let o = &mut r.observables;
            match *column {
                Column::Index => r.index = values.ints()[i] as u32,
                Column::Group => r.group = values.ints()[i] as usize,
                Column::GroupHardness | Column::Spacing => {}
                Column::Drawn(d) => r.drawn[d] = value(),
                Column::Point(k, f) => {
                    *o.points[k]
                        .field_mut(POINT_FIELDS[f].0)
                        .expect("a point field") = value()
                }
                Column::Rod(f) => *o.field_mut(ROD_FIELDS[f].0).expect("a rod field") = value(),
                Column::DivergedAt => o.diverged_at_s = real(),
            }
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan() -> SweepPlan {
        let text = "[sweep]\ninstances = 2\nseed = 3\n[grid]\nstabilizer_spacing_m = [4.0, 8.0]\n\
                    [random.clearance_m]\ndist = \"uniform\"\nlow = 0.045\nhigh = 0.055\n";
        SweepPlan::new(toml::from_str(text).unwrap()).unwrap()
    }

    /// Every field distinct, so a column written into the wrong field shows.
    fn record(plan: &SweepPlan, index: u32, diverged: bool) -> InstanceRecord {
        let mut x = index as f64 * 100.0;
        let mut next = || {
            x += 1.25;
            x
        };
        let mut o = Observables {
            points: (0..plan.base.measure_points_m.len())
                .map(|_| PointObservables {
                    max_radius_mm: next(),
                    mean_radius_mm: next(),
                    radius_variance_mm2: next(),
                    peak_axial_velocity_mm_s: next(),
                    axial_frequency_hz: next(),
                    impacts: next(),
                    contact_fraction: next(),
                    peak_normal_force_n: next(),
                })
                .collect(),
            ..Default::default()
        };
        for (name, _) in ROD_FIELDS {
            *o.field_mut(name).unwrap() = next();
        }
        if diverged {
            o.diverged_at_s = Some(0.25);
        }
        InstanceRecord {
            index,
            group: plan.group_of(index),
            drawn: vec![next()],
            observables: o,
        }
    }

    #[test]
    fn every_field_of_a_record_reads_back_from_its_row() {
        let plan = plan();
        let table = InstanceTable::new(&plan);
        let records: Vec<InstanceRecord> = (0..4).map(|i| record(&plan, i, i == 3)).collect();
        let rows = table.rows(&records);
        assert_eq!(rows.len(), 4);
        assert_eq!(rows.columns.len(), table.columns().len());
        for (i, r) in records.iter().enumerate().take(3) {
            assert_eq!(&table.record(&rows, i), r);
        }
        // A diverged rod keeps its index, draws and time; its observables were never written.
        let back = table.record(&rows, 3);
        assert_eq!(back.observables.diverged_at_s, Some(0.25));
        assert_eq!(back.drawn, records[3].drawn);
        assert!(back.observables.points[0].max_radius_mm.is_nan());
        assert_eq!(rows.columns[3].csv(2), "8");
    }

    #[test]
    fn rows_split_and_join_back() {
        let plan = plan();
        let table = InstanceTable::new(&plan);
        let records: Vec<InstanceRecord> = (0..4).map(|i| record(&plan, i, false)).collect();
        let mut rows = table.rows(&records);
        let front: Vec<Values> = rows.columns.iter_mut().map(|c| c.split_front(1)).collect();
        let mut joined = Rows { columns: front };
        for (a, b) in joined.columns.iter_mut().zip(rows.columns) {
            a.append(b);
        }
        assert_eq!(joined, table.rows(&records));
    }
}
