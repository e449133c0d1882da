//! Per-instance outputs by name, what a study analyses: `pK_<field>` for measure point K (the
//! instance table's column names), `<field>` alone for every point, and the rod-wide values.

use crate::error::{Error, Result};
use crate::observe::{Observables, PointObservables, POINT_FIELDS, ROD_FIELDS};

type PointField = fn(&PointObservables) -> f64;
type RodField = fn(&Observables) -> f64;

/// The spacing study's indicator: 1 where the radius anywhere exceeds its limit, else 0.
pub const EXCEEDANCE: &str = "exceedance";

#[derive(Clone, Copy, Debug)]
enum Source {
    Point(usize, PointField),
    Rod(RodField),
    Exceedance,
}

/// One named output.
#[derive(Clone, Debug)]
pub struct Output {
    pub name: String,
    source: Source,
}

impl Output {
    /// The output of one healthy instance; `radius_limit_mm` is the spacing study's.
    pub fn value(&self, o: &Observables, radius_limit_mm: f64) -> f64 {
        match self.source {
            Source::Point(k, f) => f(&o.points[k]),
            Source::Rod(f) => f(o),
            Source::Exceedance => (o.max_radius_any_mm > radius_limit_mm) as u8 as f64,
        }
    }
}

/// Every name `parse` accepts for `points` measure points, for the error message.
fn known(points: usize) -> String {
    let per: Vec<&str> = POINT_FIELDS.iter().map(|(n, _)| *n).collect();
    let rod: Vec<&str> = ROD_FIELDS.iter().map(|(n, _)| *n).collect();
    format!(
        "known: {} (each alone for every point, or pK_<name> for K = 1..{points}), {}, {EXCEEDANCE}",
        per.join(", "),
        rod.join(", ")
    )
}

/// The outputs `names` name (a per-point field alone expands to every point), in order;
/// `field` names the list in errors.
pub fn parse(field: &str, names: &[String], points: usize) -> Result<Vec<Output>> {
    if names.is_empty() {
        return Err(Error::invalid(field, "[]", "name at least one output"));
    }
    let mut out: Vec<Output> = vec![];
    for name in names {
        let point_field = |n: &str| POINT_FIELDS.iter().find(|(f, _)| *f == n).map(|x| x.1);
        let found: Vec<Output> = if let Some(f) = point_field(name) {
            (0..points)
                .map(|k| Output {
                    name: format!("p{}_{name}", k + 1),
                    source: Source::Point(k, f),
                })
                .collect()
        } else if let Some((_, f)) = ROD_FIELDS.iter().find(|(n, _)| n == name) {
            vec![Output {
                name: name.clone(),
                source: Source::Rod(*f),
            }]
        } else if name == EXCEEDANCE {
            vec![Output {
                name: name.clone(),
                source: Source::Exceedance,
            }]
        } else {
            let prefixed = name
                .strip_prefix('p')
                .and_then(|rest| rest.split_once('_'))
                .and_then(|(k, f)| Some((k.parse::<usize>().ok()?, point_field(f)?)));
            match prefixed {
                Some((k, f)) if (1..=points).contains(&k) => vec![Output {
                    name: name.clone(),
                    source: Source::Point(k - 1, f),
                }],
                Some((k, _)) => {
                    return Err(Error::invalid(
                        field,
                        name,
                        &format!("measure point {k} does not exist (1..{points})"),
                    ))
                }
                None => return Err(Error::invalid(field, name, &known(points))),
            }
        };
        for o in found {
            if out.iter().any(|x| x.name == o.name) {
                return Err(Error::invalid(field, &o.name, "named twice"));
            }
            out.push(o);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn a_point_field_alone_expands_to_every_point() {
        let o = parse("outputs", &names(&["max_radius_mm", "exceedance"]), 3).unwrap();
        let n: Vec<&str> = o.iter().map(|x| x.name.as_str()).collect();
        assert_eq!(
            n,
            [
                "p1_max_radius_mm",
                "p2_max_radius_mm",
                "p3_max_radius_mm",
                "exceedance"
            ]
        );
    }

    #[test]
    fn unknown_and_out_of_range_names_are_refused() {
        let e = parse("outputs", &names(&["radius"]), 5)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("outputs") && e.contains("radius") && e.contains("known"),
            "{e}"
        );
        let e = parse("outputs", &names(&["p9_impacts"]), 5)
            .unwrap_err()
            .to_string();
        assert!(e.contains("measure point 9"), "{e}");
        let e = parse("outputs", &names(&["p1_impacts", "impacts"]), 2).unwrap_err();
        assert!(e.to_string().contains("named twice"));
    }
}
