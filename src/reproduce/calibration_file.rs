//! The calibration JSON `auger calibrate` writes and `auger drill-ahead` reads: sealed with a
//! fingerprint when written, and when read parsed with the failing field named, every field
//! range-checked, and the fingerprint verified where the file has one.

use std::path::Path;

use crate::error::{Error, Result};
use crate::reproduce::calibrate::Calibration;
use crate::sweep::plan::fnv1a;

fn digest(c: &Calibration) -> String {
    let bare = Calibration {
        fingerprint: None,
        ..c.clone()
    };
    let text = serde_json::to_string(&bare).expect("a calibration serialises");
    format!("{:016x}", fnv1a(text.as_bytes()))
}

/// `c` with its fingerprint set.
pub fn seal(c: Calibration) -> Calibration {
    let fingerprint = Some(digest(&c));
    Calibration { fingerprint, ..c }
}

/// Parses a calibration's text (`origin` names it in errors) and checks it (`check`).
pub fn parse(text: &str, origin: &str) -> Result<Calibration> {
    let mut de = serde_json::Deserializer::from_str(text);
    let c: Calibration = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let what = e.inner().to_string();
        match path.as_str() {
            "" | "." => Error::file(
                origin,
                format!("not a calibration from `auger calibrate`: {what}"),
            ),
            _ => Error::file(origin, format!("{path}: {what}")),
        }
    })?;
    check(&c, origin)?;
    Ok(c)
}

/// Reads and checks the calibration at `path`.
pub fn read(path: &Path) -> Result<Calibration> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::file(path.display(), e))?;
    parse(&text, &path.display().to_string())
}

/// Every field in the range the field model can use, and the fingerprint, where recorded,
/// that of the values; errors name the field (`calibration.field_steerability`) and value.
pub fn check(c: &Calibration, origin: &str) -> Result<()> {
    let field = |name: &str| format!("calibration.{name}");
    let positive = [
        ("specific_energy_ratio", c.specific_energy_ratio),
        ("field_cylinder_area_m2", c.field_cylinder_area_m2),
    ];
    for (name, v) in positive {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::invalid(
                &field(name),
                v,
                "must be a finite number > 0",
            ));
        }
    }
    // A fitted cutting-law scale outside the plausible range is a broken file, not a fit.
    let (low, high) = crate::model::limits::plausible_range("specific_energy_ratio")
        .expect("specific_energy_ratio has a plausible range");
    if !(low..=high).contains(&c.specific_energy_ratio) {
        return Err(Error::invalid(
            &field("specific_energy_ratio"),
            c.specific_energy_ratio,
            &format!("a fitted cutting-law scale lies in {low}..{high}"),
        ));
    }
    let non_negative = [
        ("peak_axial_velocity_mm_s", c.peak_axial_velocity_mm_s),
        ("field_group4_depth_m", c.field_group4_depth_m),
    ];
    for (name, v) in non_negative {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Error::invalid(
                &field(name),
                v,
                "must be a finite number >= 0",
            ));
        }
    }
    // χ turns the bit's direction into the hole's: above 1 the hole would turn more than the
    // bit points, which no bit–rock law gives.
    if !(c.field_steerability.is_finite() && (0.0..=1.0).contains(&c.field_steerability)) {
        return Err(Error::invalid(
            &field("field_steerability"),
            c.field_steerability,
            "must lie in [0, 1]",
        ));
    }
    if let Some(d) = c.field_duration_s {
        if !(d.is_finite() && d > 0.0) {
            return Err(Error::invalid(
                &field("field_duration_s"),
                d,
                "must be a finite number > 0",
            ));
        }
    }
    if let Some(recorded) = &c.fingerprint {
        let actual = digest(c);
        if *recorded != actual {
            return Err(Error::invalid(
                &field("fingerprint"),
                recorded,
                &format!(
                    "the values in {origin} hash to {actual}: the file was changed after `auger calibrate` wrote it; run calibrate again, or delete the fingerprint line to use the edited values as your own"
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn calibration() -> Calibration {
        seal(Calibration {
            specific_energy_ratio: 0.86,
            peak_axial_velocity_mm_s: 6.47,
            iterations: 3,
            field_steerability: 0.024,
            field_group4_depth_m: 27.0,
            field_iterations: 3,
            field_cylinder_area_m2: 6.7e-6,
            field_hole_course: Default::default(),
            field_duration_s: Some(2.0),
            fingerprint: None,
        })
    }

    #[test]
    fn a_sealed_calibration_reads_back_and_an_edited_one_is_told_apart() {
        let c = calibration();
        let text = serde_json::to_string_pretty(&c).unwrap();
        assert_eq!(parse(&text, "c.json").unwrap(), c);
        let edited = text.replace("0.024", "0.03");
        let e = parse(&edited, "c.json").unwrap_err().to_string();
        assert!(e.starts_with("invalid calibration.fingerprint = "), "{e}");
        // Without the fingerprint the edited values are the user's own.
        let mut own: serde_json::Value = serde_json::from_str(&edited).unwrap();
        own.as_object_mut().unwrap().remove("fingerprint");
        let c2 = parse(&own.to_string(), "c.json").unwrap();
        assert_eq!(c2.field_steerability, 0.03);
    }

    #[test]
    fn out_of_range_and_mistyped_fields_are_named() {
        for (key, value, field) in [
            (
                "specific_energy_ratio",
                "0",
                "calibration.specific_energy_ratio = 0",
            ),
            (
                "specific_energy_ratio",
                "1e6",
                "calibration.specific_energy_ratio = 1000000",
            ),
            (
                "field_steerability",
                "-0.1",
                "calibration.field_steerability = -0.1",
            ),
            (
                "field_steerability",
                "5",
                "calibration.field_steerability = 5",
            ),
            (
                "field_cylinder_area_m2",
                "0",
                "calibration.field_cylinder_area_m2 = 0",
            ),
            (
                "field_duration_s",
                "-2",
                "calibration.field_duration_s = -2",
            ),
            (
                "field_steerability",
                "\"a lot\"",
                "field_steerability: invalid type",
            ),
        ] {
            let mut v = serde_json::to_value(calibration()).unwrap();
            let obj = v.as_object_mut().unwrap();
            obj.remove("fingerprint");
            obj.insert(key.into(), serde_json::from_str(value).unwrap());
            let e = parse(&v.to_string(), "c.json").unwrap_err().to_string();
            assert!(e.contains(field), "{key} = {value}: {e}");
        }
    }
}
