//! The step kernel's launch configuration: invocations per workgroup and steps per dispatch.
//! `benches/gpu-bench.sh` (`auger bench --tune`) measures every configuration on the device at
//! hand and writes the best into its JSON; the engine reads it from the file that
//! `AUGER_GPU_TUNING` names, so one lent device gives both the speed and the tuning. Neither
//! setting changes a result: each invocation steps one instance on its own, whatever its
//! workgroup and however the steps are split into dispatches (tested).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The environment variable naming a tuning file (gpu-bench's JSON, or a bare configuration).
pub const ENV: &str = "AUGER_GPU_TUNING";

/// The workgroup sizes the tuning sweep tries (those the WebGPU default limits allow).
pub const WORKGROUP_SIZES: [u32; 4] = [32, 64, 128, 256];

/// Fixed steps per dispatch the tuning sweep tries beside the adaptive plan.
pub const STEPS_PER_DISPATCH: [u32; 3] = [16, 64, 256];

/// The largest fixed steps per dispatch a configuration may ask for (the adaptive plan's cap).
pub const MAX_STEPS_PER_DISPATCH: u32 = 8192;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GpuTuning {
    /// Invocations per workgroup of the step kernel (one instance each).
    pub workgroup_size: u32,
    /// Steps per dispatch; None (null): adapted towards a tenth of a second per dispatch.
    pub steps_per_dispatch: Option<u32>,
}

impl Default for GpuTuning {
    /// The configuration used before any tuning: `shaders::WORKGROUP_SIZE` invocations,
    /// adaptive dispatches.
    fn default() -> Self {
        GpuTuning {
            workgroup_size: crate::backend::gpu::shaders::WORKGROUP_SIZE,
            steps_per_dispatch: None,
        }
    }
}

impl GpuTuning {
    /// Refused, by field and value, unless the adapter's limits allow it.
    pub fn validate(&self, limits: &wgpu::Limits) -> Result<()> {
        let most = limits
            .max_compute_invocations_per_workgroup
            .min(limits.max_compute_workgroup_size_x);
        let w = self.workgroup_size;
        if !(w.is_power_of_two() && w >= 8 && w <= most) {
            return Err(Error::invalid(
                "gpu tuning workgroup_size",
                w,
                &format!("must be a power of two in 8..={most} (this adapter's limit)"),
            ));
        }
        if let Some(s) = self.steps_per_dispatch {
            if !(1..=MAX_STEPS_PER_DISPATCH).contains(&s) {
                return Err(Error::invalid(
                    "gpu tuning steps_per_dispatch",
                    s,
                    &format!("must lie in 1..={MAX_STEPS_PER_DISPATCH}, or be null (adaptive)"),
                ));
            }
        }
        Ok(())
    }

    /// The configuration in `path`: gpu-bench's JSON (its `tuning.best`) or a bare
    /// `{"workgroup_size": …, "steps_per_dispatch": …}`.
    pub fn from_file(path: &Path) -> Result<Self> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::invalid(ENV, &shown, &format!("cannot be read: {e}")))?;
        let value: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| Error::invalid(ENV, &shown, &format!("is not JSON: {e}")))?;
        let best = value
            .get("tuning")
            .and_then(|t| t.get("best"))
            .cloned()
            .unwrap_or(value);
        serde_json::from_value(best).map_err(|e| {
            Error::invalid(
                ENV,
                &shown,
                &format!("holds no tuning (tuning.best or a bare workgroup_size and steps_per_dispatch): {e}"),
            )
        })
    }

    /// The configuration `AUGER_GPU_TUNING` names, if it names one.
    pub fn from_env() -> Result<Option<Self>> {
        match std::env::var_os(ENV) {
            Some(path) if !path.is_empty() => Self::from_file(Path::new(&path)).map(Some),
            _ => Ok(None),
        }
    }
}

/// One configuration the tuning sweep measured.
#[derive(Clone, Debug, Serialize)]
pub struct TuningRow {
    pub workgroup_size: u32,
    /// As asked: on a software adapter the loop limiter's budget may cap it (`DispatchPlan`).
    pub steps_per_dispatch: Option<u32>,
    pub instances: u32,
    pub cells: u32,
    pub steps: u32,
    pub instance_steps_per_s: f64,
}

/// The sweep's rows and the fastest of them.
#[derive(Clone, Debug, Serialize)]
pub struct TuningSweep {
    pub device: String,
    pub rows: Vec<TuningRow>,
    pub best: GpuTuning,
}

impl TuningSweep {
    /// The fastest row's configuration (the default where nothing was measured).
    pub fn of(device: String, rows: Vec<TuningRow>) -> Self {
        let best = rows
            .iter()
            .max_by(|a, b| a.instance_steps_per_s.total_cmp(&b.instance_steps_per_s))
            .map_or_else(GpuTuning::default, |r| GpuTuning {
                workgroup_size: r.workgroup_size,
                steps_per_dispatch: r.steps_per_dispatch,
            });
        TuningSweep { device, rows, best }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tuning_file_is_read_from_gpu_benchs_json_or_bare_and_bad_ones_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let write = |name: &str, text: &str| {
            let p = dir.path().join(name);
            std::fs::write(&p, text).unwrap();
            p
        };
        let bench = write(
            "bench.json",
            r#"{"rows": [], "tuning": {"device": "x", "rows": [], "best": {"workgroup_size": 128, "steps_per_dispatch": null}}}"#,
        );
        assert_eq!(
            GpuTuning::from_file(&bench).unwrap(),
            GpuTuning {
                workgroup_size: 128,
                steps_per_dispatch: None
            }
        );
        let bare = write(
            "bare.json",
            r#"{"workgroup_size": 32, "steps_per_dispatch": 64}"#,
        );
        assert_eq!(
            GpuTuning::from_file(&bare).unwrap().steps_per_dispatch,
            Some(64)
        );
        let limits = wgpu::Limits::default();
        for (text, field) in [
            (
                r#"{"workgroup_size": 48, "steps_per_dispatch": null}"#,
                "workgroup_size",
            ),
            (
                r#"{"workgroup_size": 4096, "steps_per_dispatch": null}"#,
                "workgroup_size",
            ),
            (
                r#"{"workgroup_size": 64, "steps_per_dispatch": 0}"#,
                "steps_per_dispatch",
            ),
        ] {
            let t = GpuTuning::from_file(&write("t.json", text)).unwrap();
            let e = t.validate(&limits).unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        }
        for text in ["not json", r#"{"workgroup": 64}"#] {
            let e = GpuTuning::from_file(&write("bad.json", text))
                .unwrap_err()
                .to_string();
            assert!(e.contains(ENV) && e.contains("bad.json"), "{e}");
        }
        let missing = GpuTuning::from_file(&dir.path().join("none.json")).unwrap_err();
        assert!(missing.to_string().contains("cannot be read"), "{missing}");
    }

    #[test]
    fn the_fastest_row_is_the_best() {
        let row = |w: u32, s: Option<u32>, rate: f64| TuningRow {
            workgroup_size: w,
            steps_per_dispatch: s,
            instances: 1,
            cells: 1,
            steps: 1,
            instance_steps_per_s: rate,
        };
        let sweep = TuningSweep::of(
            "d".into(),
            vec![
                row(32, None, 1.0),
                row(128, Some(64), 3.0),
                row(64, None, 2.0),
            ],
        );
        assert_eq!(sweep.best.workgroup_size, 128);
        assert_eq!(sweep.best.steps_per_dispatch, Some(64));
        assert_eq!(
            TuningSweep::of("d".into(), vec![]).best,
            GpuTuning::default()
        );
    }
}
