//! serde for numbers that may be NaN (a statistic of no rods, an index of a constant output):
//! written as null, as JSON has no NaN, and null read back as NaN, so a written file parses
//! into the struct it came from.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// `#[serde(with = "nan_as_null")]` on a `Vec<f64>`.
pub mod nan_as_null {
    use super::*;

    pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        let opt: Vec<Option<f64>> = v.iter().map(|x| finite(*x)).collect();
        opt.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        let opt = Vec::<Option<f64>>::deserialize(d)?;
        Ok(opt.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
    }
}

/// `#[serde(with = "nan_as_null_scalar")]` on an `f64`.
pub mod nan_as_null_scalar {
    use super::*;

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        finite(*v).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}

/// `#[serde(with = "nan_as_null_pair")]` on an interval `[f64; 2]`.
pub mod nan_as_null_pair {
    use super::*;

    pub fn serialize<S: Serializer>(v: &[f64; 2], s: S) -> Result<S::Ok, S::Error> {
        [finite(v[0]), finite(v[1])].serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
        let [a, b] = <[Option<f64>; 2]>::deserialize(d)?;
        Ok([a.unwrap_or(f64::NAN), b.unwrap_or(f64::NAN)])
    }
}
