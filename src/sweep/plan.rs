//! A validated sweep: the base parameters, the grid's groups, the random dimensions, and how each
//! instance's parameters follow from (seed, instance index) alone.

use std::collections::HashMap;
use std::sync::Mutex;

use crate::error::{Error, Result};
use crate::model::params::Params;
use crate::rng;
use crate::sweep::schema::{Design, Distribution, SpacingStudy, SweepFile};
use crate::sweep::sensitivity::Sensitivity;

/// Parameters that may change from instance to instance of one rod (they enter only the
/// per-instance constants, not the shared factored matrices).
pub const INSTANCE_PARAMETERS: &[&str] = &[
    "hardness_f",
    "specific_energy_ratio",
    "cutting_force_ratio",
    "wear_flat_length_m",
    "contact_strength_ratio",
    "bit_friction_coefficient",
    "perturbation_std",
    "perturbation_correlation_s",
    "clearance_m",
    "wall_stiffness_per_hardness_n_per_m",
    "wall_damping_ratio",
    "wall_yield_m",
    "wall_friction",
    "axial_friction",
    "stabilizer_spacing_m",
    "stabilizer_stiffness_n_per_m",
    "stabilizer_friction",
];

/// One grid point: its axis values (None is a `"none"` spacing).
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    pub values: Vec<(String, Option<f64>)>,
    pub params: Params,
}

/// Latin-hypercube strata permutations by (group, dimension), of one group at a time.
type LhsCache = HashMap<(usize, usize), std::sync::Arc<Vec<u32>>>;

pub struct SweepPlan {
    pub file: SweepFile,
    pub base: Params,
    pub groups: Vec<Group>,
    pub random: Vec<(String, Distribution)>,
    pub instances_per_group: u32,
    pub seed: u64,
    pub design: Design,
    pub spacing: SpacingStudy,
    /// The Saltelli design and what it analyses, with `[sensitivity]`.
    pub sensitivity: Option<Sensitivity>,
    /// Draws keyed per grid point (a `[stopping]` sweep; see `noise_key`).
    pub per_group_keys: bool,
    /// FNV-1a of the canonical plan: shards of different sweeps never merge.
    pub fingerprint: String,
    lhs_cache: Mutex<LhsCache>,
}

fn value_text(field: &str, v: &toml::Value) -> Result<String> {
    match v {
        toml::Value::Float(x) => Ok(x.to_string()),
        toml::Value::Integer(i) => Ok(i.to_string()),
        toml::Value::String(s) => Ok(s.clone()),
        toml::Value::Boolean(b) => Ok(b.to_string()),
        toml::Value::Array(a) => {
            let parts: Result<Vec<String>> = a.iter().map(|x| value_text(field, x)).collect();
            Ok(format!("[{}]", parts?.join(",")))
        }
        other => Err(Error::invalid(field, other, "unsupported value")),
    }
}

impl SweepPlan {
    /// Whether each instance draws its own `name` (a `[random.name]` table), so that the
    /// group's value of it is only the preset's, not what its rods ran with.
    pub fn is_drawn(&self, name: &str) -> bool {
        self.random.iter().any(|(n, _)| n == name)
    }

    /// The group's hardness, or None where every rod draws its own.
    pub fn group_hardness(&self, group: usize) -> Option<f64> {
        (!self.is_drawn("hardness_f")).then(|| self.groups[group].params.hardness_f)
    }

    pub fn new(file: SweepFile) -> Result<Self> {
        let s = &file.sweep;
        // A sensitivity design sets the count; an optimisation adds rods as it decides.
        let counted = file.sensitivity.is_none() && file.optimize.is_none();
        if counted && (s.instances < 1 || s.instances > u32::MAX as i64) {
            return Err(Error::invalid(
                "sweep.instances",
                s.instances,
                "must be at least 1",
            ));
        }
        let mut base = Params::preset(&s.preset).map_err(|_| {
            Error::invalid(
                "sweep.preset",
                &s.preset,
                "known presets: paper, as-printed, steel",
            )
        })?;
        for (k, v) in &file.overrides {
            base.set(k, &value_text(&format!("overrides.{k}"), v)?)
                .map_err(|e| prefix(e, "overrides."))?;
        }
        base.validate().map_err(|e| prefix(e, "overrides."))?;
        // Refuse a grid too large to hold before building it (each group keeps its Params).
        let points = file
            .grid
            .values()
            .fold(1u128, |n, levels| n * levels.len().max(1) as u128);
        if points > MAX_GROUPS as u128 {
            return Err(Error::invalid(
                "grid",
                format!("{points} points"),
                &format!("at most {MAX_GROUPS} grid points (split the sweep into several files)"),
            ));
        }
        // Grid: the cartesian product of the axes, in file order (BTreeMap: by name).
        let mut groups = vec![Group {
            values: vec![],
            params: base.clone(),
        }];
        for (name, levels) in &file.grid {
            check_instance_parameter(&format!("grid.{name}"), name)?;
            if levels.is_empty() {
                return Err(Error::invalid(
                    &format!("grid.{name}"),
                    "[]",
                    "needs at least one level",
                ));
            }
            let mut next = vec![];
            for g in &groups {
                for level in levels {
                    let text = value_text(&format!("grid.{name}"), level)?;
                    let mut params = g.params.clone();
                    params.set(name, &text).map_err(|e| prefix(e, "grid."))?;
                    params.validate().map_err(|e| prefix(e, "grid."))?;
                    let mut values = g.values.clone();
                    values.push((name.clone(), text.parse::<f64>().ok()));
                    next.push(Group { values, params });
                }
            }
            groups = next;
        }
        let mut random = vec![];
        for (name, dist) in &file.random {
            check_instance_parameter(&format!("random.{name}"), name)?;
            if file.grid.contains_key(name) {
                return Err(Error::invalid(
                    &format!("random.{name}"),
                    name,
                    "is also a grid axis",
                ));
            }
            dist.validate(name)?;
            random.push((name.clone(), dist.clone()));
        }
        let sp = &file.spacing_study.clone().unwrap_or_default();
        if !(sp.radius_limit_mm.is_finite() && sp.radius_limit_mm > 0.0) {
            return Err(Error::invalid(
                "spacing_study.radius_limit_mm",
                sp.radius_limit_mm,
                "must be > 0",
            ));
        }
        if !(sp.target_probability > 0.0 && sp.target_probability < 1.0) {
            return Err(Error::invalid(
                "spacing_study.target_probability",
                sp.target_probability,
                "must lie in (0, 1)",
            ));
        }
        if !(sp.jump_mm.is_finite() && sp.jump_mm > 0.0) {
            return Err(Error::invalid(
                "spacing_study.jump_mm",
                sp.jump_mm,
                "must be > 0",
            ));
        }
        let sensitivity = match &file.sensitivity {
            None => None,
            Some(section) => {
                if s.design == Design::LatinHypercube {
                    return Err(Error::invalid(
                        "sweep.design",
                        "latin-hypercube",
                        "a [sensitivity] sweep draws its own Saltelli design: leave design out",
                    ));
                }
                let names: Vec<String> = random.iter().map(|(n, _)| n.clone()).collect();
                let perturbed = names.iter().any(|n| n == "perturbation_std")
                    || groups.iter().any(|g| g.params.perturbation_std > 0.0);
                let sens = Sensitivity::new(
                    section,
                    &names,
                    perturbed,
                    base.measure_points_m.len(),
                    s.seed,
                )?;
                if s.instances != 0 && s.instances != sens.runs() as i64 {
                    return Err(Error::invalid(
                        "sweep.instances",
                        s.instances,
                        &format!(
                            "[sensitivity] sets it to N·(d + 2) = {} here: leave it out",
                            sens.runs()
                        ),
                    ));
                }
                Some(sens)
            }
        };
        let instances_per_group = sensitivity
            .as_ref()
            .map_or(s.instances as u32, Sensitivity::runs);
        let total = groups.len() as u64 * instances_per_group as u64;
        if total > u32::MAX as u64 {
            return Err(Error::invalid(
                "sweep.instances",
                instances_per_group,
                "too many instances in all",
            ));
        }
        let canonical = serde_json::to_string(&file).expect("sweep file serialises");
        let fingerprint = format!("{:016x}", fnv1a(canonical.as_bytes()));
        Ok(SweepPlan {
            base,
            groups,
            random,
            instances_per_group,
            seed: s.seed,
            design: s.design,
            spacing: file.spacing_study.clone().unwrap_or_default(),
            sensitivity,
            per_group_keys: file.stopping.is_some(),
            fingerprint,
            file,
            lhs_cache: Mutex::new(HashMap::new()),
        })
    }

    pub fn total_instances(&self) -> u32 {
        self.groups.len() as u32 * self.instances_per_group
    }

    pub fn group_of(&self, index: u32) -> usize {
        (index / self.instances_per_group) as usize
    }

    /// The uniform u ∈ (0, 1) of dimension `dim` for instance `index`.
    pub fn unit(&self, index: u32, dim: usize) -> f64 {
        if let Some(s) = &self.sensitivity {
            return s.design.unit(index % self.instances_per_group, dim);
        }
        let (seed, key) = self.noise_key(index);
        let jitter = independent_unit(seed, key, dim);
        let u = match self.design {
            Design::MonteCarlo => jitter,
            Design::LatinHypercube => {
                let n = self.instances_per_group;
                let group = self.group_of(index);
                let k = (index % n) as usize;
                let perm = self.lhs_permutation(group, dim);
                (perm[k] as f64 + jitter) / n as f64
            }
        };
        u.clamp(1e-12, 1.0 - 1e-12)
    }

    /// A random permutation of the strata of one (group, dimension), from the generator alone.
    /// Only the group being drawn keeps its permutations (4 bytes per rod and dimension): a
    /// streamed sweep draws the groups in order, so memory holds one grid point's, not all.
    fn lhs_permutation(&self, group: usize, dim: usize) -> std::sync::Arc<Vec<u32>> {
        let mut cache = self.lhs_cache.lock().expect("lhs cache");
        if cache.keys().any(|&(g, _)| g != group) {
            cache.retain(|&(g, _), _| g == group);
        }
        cache
            .entry((group, dim))
            .or_insert_with(|| {
                let n = self.instances_per_group;
                let keys: Vec<u64> = (0..n)
                    .map(|j| {
                        let w = rng::block(
                            self.seed,
                            group as u32,
                            rng::stream::LHS_BASE + dim as u32,
                            j,
                        );
                        ((w[0] as u64) << 32) | w[1] as u64
                    })
                    .collect();
                // The strata in the order of their keys (ties by index): 12 bytes a rod while
                // it is built, 4 kept.
                let mut order: Vec<u32> = (0..n).collect();
                order.sort_unstable_by_key(|&j| (keys[j as usize], j));
                std::sync::Arc::new(order)
            })
            .clone()
    }

    /// The generator key (seed, instance) of instance `index`'s draws and pick-load
    /// perturbation: (seed, index), except in a stopping sweep, where rod k of grid point g is
    /// keyed by (seed ⊕ g·2³², k), so that a round adding rods leaves the earlier ones as they
    /// were, and in a sensitivity design, where the perturbation's stream is a factor
    /// (`Sensitivity::noise_stream`) under the same per-grid-point seed.
    pub fn noise_key(&self, index: u32) -> (u64, u32) {
        let (g, k) = (
            self.group_of(index),
            index % self.instances_per_group.max(1),
        );
        match &self.sensitivity {
            Some(s) => (self.seed ^ ((g as u64) << 32), s.noise_stream(k)),
            None if self.per_group_keys => (self.seed ^ ((g as u64) << 32), k),
            None => (self.seed, index),
        }
    }

    /// Instance `index`'s parameters and its drawn values (in `random` order).
    pub fn instance(&self, index: u32) -> Result<(Params, Vec<f64>)> {
        let group = &self.groups[self.group_of(index)];
        self.draw(
            group.params.clone(),
            &|d| self.unit(index, d),
            &format!("instance {index}"),
        )
    }

    /// `p` with the `[random.*]` values at unit-cube coordinates `unit(d)`, and those values
    /// (in `random` order); `who` names the rod in errors.
    pub fn draw(
        &self,
        mut p: Params,
        unit: &dyn Fn(usize) -> f64,
        who: &str,
    ) -> Result<(Params, Vec<f64>)> {
        let undrawn = p.clone();
        let mut drawn = Vec::with_capacity(self.random.len());
        for (d, (name, dist)) in self.random.iter().enumerate() {
            let v = dist.quantile(unit(d));
            p.set(name, &format!("{v:e}"))
                .map_err(|e| prefix(e, "random."))?;
            drawn.push(v);
        }
        if let Err(e) = p.validate() {
            return Err(self.impossible_draw(&undrawn, &drawn, who, e));
        }
        Ok((p, drawn))
    }

    /// The refusal of an impossible rod: the draw that alone makes it so, with its value and
    /// distribution, or else every drawn value, since together they do.
    fn impossible_draw(&self, undrawn: &Params, drawn: &[f64], who: &str, e: Error) -> Error {
        let alone = |name: &str, v: f64| {
            let mut q = undrawn.clone();
            q.set(name, &format!("{v:e}")).is_ok() && q.validate().is_err()
        };
        let culprit = self
            .random
            .iter()
            .zip(drawn)
            .find(|((name, _), &v)| alone(name, v));
        match culprit {
            Some(((name, dist), v)) => Error::invalid(
                &format!("random.{name}"),
                v,
                &format!("drawn for {who} from {dist}, an impossible rod: {e}"),
            ),
            None => Error::invalid(
                "random",
                who,
                &format!(
                    "its draws ({}) together make an impossible rod: {e}",
                    self.describe_draws(drawn)
                ),
            ),
        }
    }

    fn describe_draws(&self, drawn: &[f64]) -> String {
        let parts: Vec<String> = self
            .random
            .iter()
            .zip(drawn)
            .map(|((n, _), v)| format!("{n} = {v}"))
            .collect();
        parts.join(", ")
    }
}

/// An independent uniform in [0, 1) for dimension `dim` of the rod keyed (seed, key).
pub fn independent_unit(seed: u64, key: u32, dim: usize) -> f64 {
    rng::unit_f64(rng::block(
        seed,
        key,
        rng::stream::SAMPLE_BASE + dim as u32,
        0,
    ))
}

/// The largest grid a sweep file may describe.
pub const MAX_GROUPS: usize = 100_000;

impl Group {
    /// Each grid axis with its value, "name = value" ("none" for no stabilizers).
    fn axes(&self) -> Vec<String> {
        self.values
            .iter()
            .map(|(k, v)| format!("{k} = {}", v.map_or("none".into(), |x| format!("{x}"))))
            .collect()
    }

    /// Every grid axis with its value, for labels.
    pub fn label(&self) -> String {
        match self.axes() {
            axes if axes.is_empty() => "all instances".into(),
            axes => axes.join(", "),
        }
    }
}

impl SweepPlan {
    /// Instance `index` in words: its group's axes and its drawn values (in `random` order).
    pub fn describe(&self, index: u32, drawn: &[f64]) -> String {
        let mut parts = self.groups[self.group_of(index)].axes();
        parts.extend(
            self.random
                .iter()
                .zip(drawn)
                .map(|((n, _), v)| format!("{n} = {v:.6}")),
        );
        if parts.is_empty() {
            "no grid axes or random draws".into()
        } else {
            parts.join(", ")
        }
    }
}

fn check_instance_parameter(field: &str, name: &str) -> Result<()> {
    if INSTANCE_PARAMETERS.contains(&name) {
        return Ok(());
    }
    if crate::model::params::Params::paper()
        .to_json()
        .get(name)
        .is_some()
    {
        Err(Error::invalid(
            field,
            name,
            "is a rod property shared by all instances; set it in [overrides] instead",
        ))
    } else {
        Err(Error::invalid(field, name, "unknown parameter"))
    }
}

fn prefix(e: Error, section: &str) -> Error {
    match e {
        Error::Invalid {
            field,
            value,
            reason,
        } => Error::Invalid {
            field: format!("{section}{field}"),
            value,
            reason,
        },
        other => other,
    }
}

/// FNV-1a, 64 bits: the fingerprint of a canonical text.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// `i/n`: the i-th of n contiguous slices of the instances.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    pub index: u32,
    pub count: u32,
}

impl Shard {
    pub fn parse(text: &str) -> Result<Self> {
        let bad = || Error::invalid("shard", text, "expected i/n with 0 <= i < n");
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count): (u32, u32) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    pub fn range(&self, total: u32) -> std::ops::Range<u32> {
        let t = total as u64;
        let lo = t * self.index as u64 / self.count as u64;
        let hi = t * (self.index as u64 + 1) / self.count as u64;
        lo as u32..hi as u32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_cover_every_instance_once() {
        assert_eq!(Shard::parse("2/5").unwrap(), Shard { index: 2, count: 5 });
        for bad in ["5/5", "1/0", "a/2", "3", "-1/2"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        // Contiguous, disjoint and complete for any total, sizes within one of each other.
        for total in [0u32, 1, 7, 100, 101] {
            let ranges: Vec<_> = (0..4)
                .map(|i| Shard { index: i, count: 4 }.range(total))
                .collect();
            assert_eq!(ranges[0].start, 0);
            assert_eq!(ranges[3].end, total);
            for w in ranges.windows(2) {
                assert_eq!(w[0].end, w[1].start);
            }
            let sizes: Vec<u32> = ranges.iter().map(|r| r.end - r.start).collect();
            assert!(sizes.iter().max().unwrap() - sizes.iter().min().unwrap() <= 1);
        }
    }
}
