//! A drill-ahead study run: every hole drilled section by section, each section's rod simulated
//! in the hole so far, its bit steering the next section, until the hole leaves the seam.

use super::path::HolePath;
use super::*;
use crate::backend::Engine;
use crate::error::{Error, Result};
use crate::model::bha::{self, BhaSetup, Centreline};
use crate::model::hole::HoleShape;
use crate::model::instance::InstanceParams;
use crate::setup::Tables;
use crate::Params;
use rayon::prelude::*;

/// The bit as the steering law reads it.
struct BitState {
    weight_n: f64,
    side_force_n: [f64; 2],
    tilt_rad: [f64; 2],
    curvature_per_m: [f64; 2],
}

impl DrillAhead {
    /// Drills `holes` holes with each stabilizer layout of `spacings_m` (None: no stabilizers)
    /// from the rod `base` (its length and stabilizers replaced per section); `observer` is
    /// told the section runs done after each section (out of the most, every hole to the end)
    /// and may stop the study between batches.
    pub fn run(
        &self,
        engine: &Engine,
        base: &Params,
        spacings_m: &[Option<f64>],
        observer: &dyn crate::progress::Observer,
    ) -> Result<Vec<DrillGroup>> {
        self.validate()?;
        // Every hole drilled to the last section: the most section runs the study can take.
        let most = (spacings_m.len() * self.holes as usize * self.max_sections as usize) as u64;
        let mut ran = 0u64;
        // The angle the seam's plane makes with the hole's sideways direction.
        let dip = match self.seam.course {
            HoleCourse::Strike => self.seam.dip_deg.to_radians(),
            HoleCourse::UpDip => 0.0,
        };
        let step_m = self.section_m / self.steps_per_section as f64;
        struct Drilling {
            group: usize,
            hole: u32,
            hardness: Vec<f64>,
            clearance_m: f64,
            path: HolePath,
            sections: Vec<Section>,
            stop: Option<(Stop, f64)>,
        }
        let mut all: Vec<Drilling> = (0..spacings_m.len())
            .flat_map(|g| (0..self.holes).map(move |i| (g, i)))
            .map(|(group, hole)| Drilling {
                group,
                hole,
                hardness: self.hardness_along(hole),
                clearance_m: 0.5 * (self.seam_thickness_m(hole) - base.bit_diameter_m),
                path: HolePath::collar(step_m),
                sections: vec![],
                stop: None,
            })
            .collect();
        for d in &all {
            if d.clearance_m <= 0.0 {
                return Err(Error::invalid(
                    "seam.thickness_low_m",
                    self.seam.thickness_low_m,
                    "the seam must be thicker than the bit",
                ));
            }
        }
        for k in 1..=self.max_sections {
            // Section k drills from depth (k − 1)·h with the rod that reaches it (the first
            // rod, in a hole not yet started, lies along the design line).
            let depth = (k - 1) as f64 * self.section_m;
            let length = depth.max(self.section_m);
            // The hardness field's station at the section's start.
            let station = k as usize - 1;
            let p = self.rod(base, length)?;
            let tables = Tables::<f32>::new(&p);
            let mut params = vec![];
            let mut holes = vec![];
            for d in all.iter().filter(|d| d.stop.is_none()) {
                let q = self.hole_rod(&p, spacings_m[d.group], d.hardness[station])?;
                // The same hole index draws the same pick perturbations in every layout.
                params.push(InstanceParams::new(&q, self.seed, d.hole * 1000 + k));
                holes.push(HoleShape::along(&tables.rod.node_y, |y| {
                    (d.path.x.offset_at(y), d.path.z.offset_at(y))
                }));
            }
            if params.is_empty() {
                break;
            }
            let observed = engine.run_in_holes(
                &tables,
                &params,
                &holes,
                &crate::progress::Stage::untracked(observer),
            )?;
            // The holes still drilling, in the order they were run.
            let mut stepping: Vec<(&mut Drilling, &crate::observe::Observables)> = all
                .iter_mut()
                .filter(|d| d.stop.is_none())
                .zip(&observed)
                .collect();
            stepping
                .par_iter_mut()
                .try_for_each(|(d, o)| -> Result<()> {
                    if o.diverged() {
                        d.stop = Some((Stop::Diverged, length));
                        return Ok(());
                    }
                    let vibration = [
                        [1e-3 * o.mean_bit_offset_x_mm, 1e-3 * o.mean_bit_tilt_x_mrad],
                        [1e-3 * o.mean_bit_offset_z_mm, 1e-3 * o.mean_bit_tilt_z_mrad],
                    ];
                    let hardness = d.hardness[station];
                    let spacing = spacings_m[d.group];
                    let weight_along = (p.mass_per_m() * p.length_m + p.bit_mass_kg)
                        * p.gravity_m_s2
                        * p.incline_deg.to_radians().sin();
                    for step in 0..self.steps_per_section {
                        let at = depth + step as f64 * step_m;
                        let bit =
                            self.bit_in_hole(base, &d.path, at, spacing, hardness, vibration)?;
                        if step == 0 {
                            d.sections.push(Section {
                                depth_m: depth,
                                rod_length_m: length,
                                hardness_f: hardness,
                                weight_on_bit_n: bit.weight_n,
                                feed_friction_n: o.mean_feed_friction_n,
                                weight_along_n: weight_along,
                                side_force_n: bit.side_force_n,
                                tilt_rad: bit.tilt_rad,
                                curvature_per_m: bit.curvature_per_m,
                            });
                        }
                        d.path.x.advance(bit.curvature_per_m[0]);
                        d.path.z.advance(bit.curvature_per_m[1]);
                        if let Some(y) = d.path.leaves_seam_in_last_step(dip, d.clearance_m) {
                            d.stop = Some((Stop::LeftSeam, y));
                            return Ok(());
                        }
                    }
                    Ok(())
                })?;
            observer.say(&format!(
                "  drill-ahead: section {k} ({length:.1} m), {} holes drilling",
                observed.len()
            ));
            ran += observed.len() as u64;
            let diverged = all
                .iter()
                .filter(|d| matches!(d.stop, Some((Stop::Diverged, _))))
                .count() as u64;
            observer.tick(&crate::progress::Tick {
                stage: "drill-ahead (section runs at most)",
                done: ran,
                total: most,
                diverged,
                chunk: None,
            });
        }
        let mut groups: Vec<DrillGroup> = spacings_m
            .iter()
            .map(|&s| DrillGroup {
                spacing_m: s,
                holes: vec![],
            })
            .collect();
        for d in all {
            // A hole not stopped by the last section is still in the seam at the depth drilled.
            let (stop, depth) = d.stop.unwrap_or((Stop::StillInSeam, d.path.depth_m()));
            groups[d.group].holes.push(DrilledHole {
                stop,
                depth_m: depth,
                seam_clearance_m: d.clearance_m,
                sections: d.sections,
                path: d.path,
            });
        }
        Ok(groups)
    }

    /// The rod of `length_m` drilled so far: cells of about `base`'s length, one measure point
    /// at mid-length, the section's run length.
    pub fn rod(&self, base: &Params, length_m: f64) -> Result<Params> {
        let mut p = base.clone();
        let cell = base.length_m / base.cells as f64;
        p.length_m = length_m;
        p.cells = ((length_m / cell).round() as u32).clamp(4, 128);
        p.measure_points_m = vec![0.5 * length_m];
        p.stabilizer_spacing_m = None;
        p.stabilizer_positions_m = None;
        p.incline_deg = match self.seam.course {
            HoleCourse::Strike => 0.0,
            HoleCourse::UpDip => self.seam.dip_deg,
        };
        p.hardness_f = self.hardness.mean_f;
        p.duration_s = self.duration_s;
        p.settle_s = self.settle_s;
        p.validate()?;
        Ok(p)
    }

    /// The bit of the rod reaching depth `at` in `path` (the rod at least a section long, with
    /// stabilizers every `spacing_m` back from the bit, coal at `hardness_f`), solved statically
    /// in the hole on the BHA mesh (`bha::in_hole`: 5 cm elements, so that the tangency and the
    /// stabilizers sit where they are to the mesh size, and the compression's geometric
    /// stiffness where the rod has it), with the section's vibration means (per plane: bit
    /// offset, tilt) added.
    fn bit_in_hole(
        &self,
        base: &Params,
        path: &HolePath,
        at: f64,
        spacing_m: Option<f64>,
        hardness_f: f64,
        vibration: [[f64; 2]; 2],
    ) -> Result<BitState> {
        let length = at.max(self.section_m);
        let q = self.hole_rod(&self.rod(base, length)?, spacing_m, hardness_f)?;
        let weight = crate::model::bit::CuttingLaw::new(&q).weight_on_bit_n;
        let setup = BhaSetup {
            weight_on_bit_n: weight,
            geometric_stiffness: q.geometric_stiffness,
            stabilizers_from_bit_m: q
                .stabilizer_positions_m
                .iter()
                .flatten()
                .map(|y| q.length_m - y)
                .collect(),
            ..BhaSetup::of(&q)
        };
        let offset = |y: f64| (path.x.offset_at(y), path.z.offset_at(y));
        let hole = Centreline {
            offset: &offset,
            slope_at_bit: (path.x.slope_at(length), path.z.slope_at(length)),
        };
        let eq = bha::in_hole(&q, &setup, &hole)?;
        let [(wx, wz), (px, pz)] = eq.bit();
        let (cx, cz) = eq.bit_centre;
        let mut out = BitState {
            weight_n: weight,
            side_force_n: [0.0; 2],
            tilt_rad: [0.0; 2],
            curvature_per_m: [0.0; 2],
        };
        // The bit's own weight rests on the gauge (the mesh does not load it): what presses the
        // face sideways is the rod's load on the bit.
        for (k, (w, psi, centre, plane)) in [(wx, px, cx, &path.x), (wz, pz, cz, &path.z)]
            .into_iter()
            .enumerate()
        {
            let [offset, tilt] = vibration[k];
            let side = q.face_lateral_stiffness_n_per_m * (w + offset - centre);
            let tilt = psi + tilt - plane.slope_at(length);
            out.side_force_n[k] = side;
            out.tilt_rad[k] = tilt;
            out.curvature_per_m[k] = self.steering.curvature(tilt, side, weight);
        }
        Ok(out)
    }

    /// One hole's rod: stabilizers every `spacing_m` back from the bit, the coal at `hardness_f`.
    pub(super) fn hole_rod(
        &self,
        p: &Params,
        spacing_m: Option<f64>,
        hardness_f: f64,
    ) -> Result<Params> {
        let mut q = p.clone();
        q.hardness_f = hardness_f;
        if let Some(s) = spacing_m {
            let first = self.first_stabilizer_m.unwrap_or(s);
            let mut at: Vec<f64> = (0..)
                .map(|j| p.length_m - first - j as f64 * s)
                .take_while(|&y| y > 0.0)
                .collect();
            at.reverse();
            q.stabilizer_positions_m = Some(at);
        }
        q.validate()?;
        Ok(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drill::steering::SteeringLaw;

    fn study(first_stabilizer_m: Option<f64>) -> DrillAhead {
        DrillAhead {
            section_m: 1.5,
            steps_per_section: 1,
            max_sections: 4,
            holes: 1,
            duration_s: 1.0,
            settle_s: 0.5,
            seed: 1,
            first_stabilizer_m,
            steering: SteeringLaw {
                steerability: 0.02,
                bit_length_m: 0.77,
                tilt_weight: 1.0,
            },
            seam: Seam {
                dip_deg: 0.0,
                course: HoleCourse::Strike,
                thickness_low_m: 0.7,
                thickness_high_m: 0.7,
            },
            hardness: HardnessField {
                mean_f: 2.5,
                relative_std: 0.0,
                correlation_m: 3.0,
            },
        }
    }

    /// In a hole not yet turned, the bit the steering law reads is `auger statics`'s: the same
    /// weight on bit, the stabilizers where the layout puts them (not on the vibration mesh's
    /// nodes), the geometric stiffness as the rod has it.
    #[test]
    fn a_straight_holes_bit_is_the_bha_statics_bit() {
        let mut path = HolePath::collar(0.25);
        for _ in 0..40 {
            path.x.advance(0.0);
            path.z.advance(0.0);
        }
        for geometric in [false, true] {
            let mut base = Params::paper();
            base.geometric_stiffness = geometric;
            for (spacing, first) in [(None, None), (Some(4.0), None), (Some(3.0), Some(0.77))] {
                let d = study(first);
                let bit = d
                    .bit_in_hole(&base, &path, 9.0, spacing, 2.5, [[0.0; 2]; 2])
                    .unwrap();
                let q = d
                    .hole_rod(&d.rod(&base, 9.0).unwrap(), spacing, 2.5)
                    .unwrap();
                let mut setup = BhaSetup::of(&q);
                setup.geometric_stiffness = geometric;
                setup.stabilizers_from_bit_m = match spacing {
                    None => vec![],
                    Some(s) => (0..)
                        .map(|j| first.unwrap_or(s) + j as f64 * s)
                        .take_while(|&y| y < 9.0)
                        .collect(),
                };
                let statics = bha::solve(&q, &setup).unwrap();
                let what = format!("geometric {geometric}, spacing {spacing:?}, first {first:?}");
                assert_eq!(bit.weight_n, setup.weight_on_bit_n, "{what}");
                let relative = |a: f64, b: f64| (a - b).abs() / b.abs();
                assert!(
                    relative(bit.side_force_n[1], statics.bit_side_force_n.z) < 1e-9,
                    "{what}: {:?} against {:?}",
                    bit.side_force_n,
                    statics.bit_side_force_n
                );
                assert!(
                    relative(bit.tilt_rad[1], statics.bit_tilt_rad.z) < 1e-9,
                    "{what}"
                );
                assert_eq!(bit.side_force_n[0], 0.0);
            }
        }
    }
}
