//! A hole's path as drilled: stations every step, each with the centre's lateral offset and
//! slope in one plane, and the constant curvature the steering law gave the step between
//! them. Small angles throughout (a hole's deviation is centimetres over tens of metres, its
//! slope well under 0.1 rad), so along-hole distance and depth are the same and a step of
//! constant curvature is the parabola offset + slope·d + ½·κ·d².

use serde::Serialize;

/// One plane (x across the hole, or z up) of a hole's path.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct PlanePath {
    pub step_m: f64,
    /// At each station 0, h, 2h, …: the centre's offset (m) and slope (rad).
    pub offset_m: Vec<f64>,
    pub slope: Vec<f64>,
    /// Each step's curvature (1/m): one fewer than the stations.
    pub curvature_per_m: Vec<f64>,
}

impl PlanePath {
    /// The collar: a hole started along the design line at the chuck.
    pub fn collar(step_m: f64) -> Self {
        PlanePath {
            step_m,
            offset_m: vec![0.0],
            slope: vec![0.0],
            curvature_per_m: vec![],
        }
    }

    /// How far the hole goes (m).
    pub fn depth_m(&self) -> f64 {
        self.curvature_per_m.len() as f64 * self.step_m
    }

    /// Drills one more step at curvature `kappa`.
    pub fn advance(&mut self, kappa: f64) {
        let h = self.step_m;
        let (z, s) = (
            self.offset_m[self.offset_m.len() - 1],
            self.slope[self.slope.len() - 1],
        );
        self.offset_m.push(z + s * h + 0.5 * kappa * h * h);
        self.slope.push(s + kappa * h);
        self.curvature_per_m.push(kappa);
    }

    /// The step holding depth `y` and y's distance into it; None past the end.
    fn step(&self, y: f64) -> Option<(usize, f64)> {
        let n = self.curvature_per_m.len();
        if y >= self.depth_m() || n == 0 {
            return None;
        }
        let j = ((y / self.step_m).floor().max(0.0) as usize).min(n - 1);
        Some((j, y - j as f64 * self.step_m))
    }

    /// The centre's offset at depth `y` (m); past the end, straight on along the end's slope
    /// (the rod's first section, longer than the hole it starts, lies along it).
    pub fn offset_at(&self, y: f64) -> f64 {
        match self.step(y) {
            None => {
                let end = self.offset_m.len() - 1;
                self.offset_m[end] + self.slope[end] * (y - self.depth_m())
            }
            Some((j, d)) => {
                self.offset_m[j] + self.slope[j] * d + 0.5 * self.curvature_per_m[j] * d * d
            }
        }
    }

    /// The centre's slope at depth `y` (rad); past the end, the end's.
    pub fn slope_at(&self, y: f64) -> f64 {
        match self.step(y) {
            None => self.slope[self.slope.len() - 1],
            Some((j, d)) => self.slope[j] + self.curvature_per_m[j] * d,
        }
    }
}

/// The hole's two planes.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct HolePath {
    pub x: PlanePath,
    pub z: PlanePath,
}

impl HolePath {
    pub fn collar(step_m: f64) -> Self {
        HolePath {
            x: PlanePath::collar(step_m),
            z: PlanePath::collar(step_m),
        }
    }

    pub fn depth_m(&self) -> f64 {
        self.z.depth_m()
    }

    /// The deviation across a seam dipping `dip_rad` across the hole (the hole runs along its
    /// strike): the centre's distance from the seam's mid-plane through the collar.
    pub fn across_seam_m(&self, y: f64, dip_rad: f64) -> f64 {
        self.z.offset_at(y) * dip_rad.cos() - self.x.offset_at(y) * dip_rad.sin()
    }

    /// The first depth in the last drilled step at which the deviation across the seam
    /// reaches `limit_m` either way, to 1 mm of depth; None if it stays inside.
    pub fn leaves_seam_in_last_step(&self, dip_rad: f64, limit_m: f64) -> Option<f64> {
        let end = self.depth_m();
        let start = end - self.z.step_m;
        let outside = |y: f64| self.across_seam_m(y, dip_rad).abs() >= limit_m;
        // The deviation is a parabola in the step: sampled at 1 mm it cannot cross and come
        // back unseen by more than the parabola's change over 1 mm.
        let steps = (self.z.step_m / 1e-3).ceil() as usize;
        (1..=steps)
            .map(|k| start + (end - start) * k as f64 / steps as f64)
            .find(|&y| outside(y))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_curvature_steps_make_one_parabola() {
        let mut p = PlanePath::collar(1.5);
        for _ in 0..20 {
            p.advance(2e-3);
        }
        for y in [0.3, 7.4, 29.9, 30.0] {
            assert!(
                (p.offset_at(y) - 1e-3 * y * y).abs() < 1e-12,
                "offset at {y}"
            );
            assert!((p.slope_at(y) - 2e-3 * y).abs() < 1e-12, "slope at {y}");
        }
        assert_eq!(p.depth_m(), 30.0);
    }

    #[test]
    fn the_seam_exit_is_found_where_the_deviation_reaches_the_clearance() {
        let mut h = HolePath::collar(1.5);
        // z = 1e-3·y²: 0.075 m at y = √75 = 8.660 m, in the sixth step.
        for _ in 0..6 {
            h.x.advance(0.0);
            h.z.advance(2e-3);
        }
        let y = h.leaves_seam_in_last_step(0.0, 0.075).unwrap();
        assert!((y - 75f64.sqrt()).abs() < 1.5e-3, "{y}");
        assert_eq!(h.leaves_seam_in_last_step(0.0, 0.2), None);
    }
}
