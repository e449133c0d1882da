//! Bytes of memory traffic per instance-step, counted from the step's code as `cost.rs` counts its
//! FLOPs: for each pass, the words of per-instance state and scratch it loads and stores (the
//! CPU's batch vectors, the GPU's `state` buffer), and separately the words of the rod's tables
//! (shared by every instance: per block of `BLOCK` lanes on the CPU, per invocation on the GPU).
//! Values a pass keeps in registers or function-scope variables (the sweeps' windows, the GPU's
//! instance parameters and running maxima) are not traffic. Conditional updates are counted as
//! taken (every measure point touching, the bit cutting), as `cost.rs` counts contact.
//!
//! The CPU count is checked against valgrind's DHAT, which counts every load and store the
//! compiled code makes (tests/traffic.rs), so a pass that changes changes the count or fails that
//! test. The GPU count follows step.wgsl line by line; where the two backends differ it says so.

use crate::backend::gpu::layout::observed_mask;
use crate::integrate::scheme::Integrator;
use crate::integrate::system::{sweep_block_lanes, BLOCK};
use crate::model::instance::perturbation_knot_steps;
use crate::model::params::BitLaw;
use crate::observe::slot;
use crate::setup::Tables;

const WORD: u64 = 4;

/// Which backend's code is counted; the CPU's with its batch width, over which a pass that reads
/// a table once per row of lanes spreads it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Cpu { lanes: usize },
    Gpu,
}

/// How often a pass reads its tables on the CPU: once per row of the batch, once per block of
/// `BLOCK` lanes, or for every lane (the GPU reads them for every invocation).
#[derive(Clone, Copy)]
enum Reuse {
    Row,
    Block,
    /// Once per block of the sweeps (`sweep_block_lanes`: wider under AVX-512).
    SweepBlock,
    Lane,
}

/// Words loaded and stored by one pass, per instance-step.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Words {
    pub loads: f64,
    pub stores: f64,
}

impl Words {
    fn new(loads: f64, stores: f64) -> Self {
        Words { loads, stores }
    }

    fn add(&mut self, other: Words) {
        self.loads += other.loads;
        self.stores += other.stores;
    }

    fn scaled(self, k: f64) -> Words {
        Words::new(self.loads * k, self.stores * k)
    }
}

/// One pass's traffic.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PassTraffic {
    pub pass: &'static str,
    /// Per-instance state and scratch.
    pub state: Words,
    /// The rod's shared tables.
    pub tables: Words,
    /// The invocation's private memory (the GPU's pivoted row: local memory, cached, not the
    /// state buffer); not in `bytes`.
    pub private: Words,
}

/// The step's traffic on one backend, per instance-step.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StepTraffic {
    pub passes: Vec<PassTraffic>,
}

impl StepTraffic {
    /// Bytes of per-instance state and scratch read and written.
    pub fn state_bytes(&self) -> (f64, f64) {
        let w = self.sum(|p| p.state);
        (w.loads * WORD as f64, w.stores * WORD as f64)
    }

    /// Bytes of shared tables read.
    pub fn table_bytes(&self) -> f64 {
        self.sum(|p| p.tables).loads * WORD as f64
    }

    /// State and scratch bytes, read plus written: the roofline's traffic.
    pub fn bytes(&self) -> f64 {
        let (r, w) = self.state_bytes();
        r + w
    }

    fn sum(&self, f: impl Fn(&PassTraffic) -> Words) -> Words {
        let mut w = Words::default();
        for p in &self.passes {
            w.add(f(p));
        }
        w
    }

    /// The step's traffic on `side` for the rod of `t`.
    pub fn of<R>(t: &Tables<R>, side: Side) -> Self {
        let n = t.nodes as f64;
        let cells = t.cells as f64;
        let picks = t.pick_radius.len() as f64;
        let points = t.measure.len() as f64;
        let cpu = matches!(side, Side::Cpu { .. });
        let rotates = t.integrator == Integrator::Houbolt;
        let share = |reuse: Reuse| match (side, reuse) {
            (Side::Gpu, _) | (Side::Cpu { .. }, Reuse::Lane) => 1.0,
            (Side::Cpu { lanes }, Reuse::Row) => 1.0 / lanes.max(1) as f64,
            (Side::Cpu { lanes }, Reuse::Block) => 1.0 / BLOCK.min(lanes.max(1)) as f64,
            (Side::Cpu { lanes }, Reuse::SweepBlock) => {
                1.0 / sweep_block_lanes().min(lanes.max(1)) as f64
            }
        };
        let mut passes = Vec::new();
        // The GPU's pivoted row, by the index of its pass.
        let mut private = Vec::new();
        let mut pass = |name, state: Words, (tables, reuse): (Words, Reuse)| {
            passes.push(PassTraffic {
                pass: name,
                state,
                tables: tables.scaled(share(reuse)),
                private: Words::default(),
            });
            passes.len() - 1
        };
        let no_tables = (Words::default(), Reuse::Lane);
        let mut node_pass = 0;

        // Is the lane still healthy (the GPU's step_to reads its diverged slot first; the CPU
        // asks once per batch, which is nothing per instance).
        pass(
            "divergence_gate",
            Words::new(if cpu { 0.0 } else { 1.0 }, 0.0),
            no_tables,
        );
        // On a knot boundary each pick reads its next knot and stores both.
        let knot = perturbation_knot_steps(&t.params) as f64;
        pass(
            "perturbations",
            Words::new(picks / knot, 2.0 * picks / knot),
            no_tables,
        );
        // Per node: both chains' increments (the predicted speed needs no u[n], and the
        // compiled code loads none). Per cell: both planes' histories at the node's
        // displacement, the static offset from the hole's centre and the wall's static reaction
        // in both planes.
        //
        // The CPU runs this as two passes, each of which vectorises: the base pass stores the
        // chains' forces and the predicted speeds (and reads each lane's nominal torque and
        // weight), and zeroes the bit's two lateral rows; the contact pass reads the speeds and
        // the chains' forces back, the wall's six rows, the lane's yield and the running worst
        // penetration, and stores the four forces, the normal and friction and the worst.
        //
        // The GPU's one loop keeps the speeds, the lane's loads and surface and the worst in
        // registers: per cell it stores the four forces, and the normal at the measure points'
        // nodes (and at a stiff node: state-dependent, not counted); at the bit the chains'
        // forces, the zeroed lateral rows and the predicted axial speed.
        if cpu {
            pass(
                "base_forces",
                Words::new(n * 6.0, n * 4.0 + 2.0),
                (Words::new(4.0 * n, 0.0), Reuse::Row),
            );
            // With the implicit friction it also stores each chain's slope row and the node's
            // stiffness. Its other rows, and the correction after the solves, run only where a
            // node's slope is stiff, which depends on the state (a sticking rod's nodes): not
            // counted (friction_correction.rs; docs/PERFORMANCE.md measures what they add).
            let slopes = if t.implicit_friction { 3.0 } else { 0.0 };
            pass(
                "contact_forces",
                Words::new(
                    cells * (10.0 + 4.0 + 6.0 + 1.0 + 1.0),
                    cells * (7.0 + slopes) + 1.0,
                ),
                no_tables,
            );
        } else {
            let observed: f64 = observed_mask(&t.measure, t.cells)
                .iter()
                .map(|word| word.count_ones() as f64)
                .sum();
            node_pass = pass(
                "node_forces",
                Words::new(n * 4.0 + cells * 10.0, cells * 4.0 + observed + 5.0),
                (Words::new(4.0 * n, 0.0), Reuse::Lane),
            );
        }
        // The geometric stiffness, where it is on: each lane block walks the elements with the
        // node behind in registers, so per node it reads the axial history, both planes' two
        // DOFs' history and static shape and the contact's w row, and stores the node's four
        // rows; per lane the weight on bit (the GPU has it in registers). Tables: each
        // element's spring and four entries. The WGSL twin walks the elements the same way.
        if t.geometric {
            pass(
                "geometric_forces",
                Words::new(
                    n * (3.0 + 12.0 + 4.0 + 2.0) + if cpu { 1.0 } else { 0.0 },
                    n * 4.0,
                ),
                (Words::new(5.0 * n, 0.0), Reuse::Block),
            );
        }
        // The bit, by its law. Every law reads the torsion history at the bit (its angle), each
        // pick's two knots and the bit's four force rows, and writes the rows and the bouncing
        // flag (a byte on the CPU). On the CPU a loop over the lanes first writes each lane's
        // knot fraction from its knot length, and the block kernel reads the lane's nominal
        // torque and weight rows and its knot fraction.
        let flag = if cpu { 0.25 } else { 1.0 };
        let (bit, bit_tables) = match t.bit_law {
            BitLaw::Rate => {
                // Also its damper and predicted speed; the CPU's block kernel also reads the
                // axial history at the bit (a bouncing lane's damper term, selected).
                let mut bit = Words::new(2.0 + 3.0 + 2.0 * picks + 4.0, flag + 4.0);
                if cpu {
                    bit.add(Words::new(3.0 + 2.0 + 1.0 + 1.0, 1.0));
                }
                (bit, Words::new(2.0 + 3.0 * picks, 0.0))
            }
            BitLaw::Prescribed => {
                let mut bit = Words::new(3.0 + 2.0 * picks + 4.0, flag + 4.0);
                if cpu {
                    // The knot fraction again for each pick (a lane at a time).
                    bit.add(Words::new(2.0 + 1.0 + picks, 1.0));
                }
                (bit, Words::new(1.0 + 3.0 * picks, 0.0))
            }
            BitLaw::DepthOfCut => {
                // Also the axial history at the bit (its position), the bit's turn, angle and
                // level read and written, and per pick the two bins' surfaces and turns around it;
                // where a pick crosses a bin's centre, Ω·Δt·B/2π of its steps at the nominal
                // speed, it reads its pending crossing's three rows, writes them to the bin
                // (two) and the new one in their place (three).
                let q = &t.params;
                let crossings = picks * q.rock_profile_bins as f64 * q.omega_rad_s() * q.dt_s
                    / std::f64::consts::TAU;
                let mut bit = Words::new(
                    3.0 + 3.0 + 3.0 + picks * (2.0 + 4.0) + 4.0 + 3.0 * crossings,
                    flag + 3.0 + 4.0 + 5.0 * crossings,
                );
                if cpu {
                    // The wear flats' two rows, and the knot fraction for each pick.
                    bit.add(Words::new(2.0 + 2.0 + 1.0 + picks, 1.0));
                }
                // The Green's values at the bit, and per pick its angle in bins with the three
                // values the other laws read.
                (bit, Words::new(2.0 + 4.0 * picks, 0.0))
            }
        };
        pass("bit_forces", bit, (bit_tables, Reuse::Lane));
        // The GPU's node_forces keeps the implicit friction's slopes in private memory: a
        // store per node and chain.
        let mut slopes_private = Words::default();
        // And the node's stiffness per cell (its other entries only where stiff).
        if t.implicit_friction && !cpu {
            slopes_private = Words::new(0.0, 2.0 * n + cells);
        }
        for (name, sys, velocity, damper, force_every) in [
            ("integrate_torsion", &t.torsion, true, false, 1.0),
            ("integrate_axial", &t.axial, true, true, 1.0),
            ("integrate_lateral_x", &t.lateral, false, false, 1.0),
            ("integrate_lateral_z", &t.lateral, false, false, 1.0),
        ] {
            // A chain under the implicit friction factors its own pivots: per DOF its slope read
            // twice (the right-hand side's e·Δₚ and the pivot), its inverse pivot stored and read
            // back by the backward sweep; the last pivot comes from the damper, not a row.
            let lane_pivots = t.implicit_friction && velocity;
            let dofs = sys.mass.len() as f64;
            // Forward: the history and the force entering the window, the pivoted row stored
            // (on the GPU into private memory, read back from there by the backward sweep).
            let mut pivoted = Words::new(dofs, dofs);
            let mut state = Words::new(dofs * 3.0 + dofs / force_every, 0.0);
            if lane_pivots {
                // The slope row read once per DOF on the CPU (both uses in one block's
                // registers); the inverse pivots beside the pivoted row.
                pivoted.add(Words::new(dofs, dofs));
                if cpu {
                    state.add(Words::new(dofs, 0.0));
                } else {
                    pivoted.add(Words::new(2.0 * dofs, 0.0));
                }
            }
            if cpu {
                state.add(pivoted);
            }
            if damper {
                // The last DOF's increments (Newmark's damper needs only v), the lane's damper
                // and its last pivot (which the per-lane pivots compute instead).
                let history = if rotates { 2.0 } else { 1.0 };
                let last = if lane_pivots { 0.0 } else { 1.0 };
                state.add(Words::new(history + 1.0 + last, 0.0));
            }
            // Backward: u[n]; the increments where a velocity is asked for or the slots do not
            // rotate; u, the new increment (and Newmark's second slot) and the velocity stored.
            let increments = if velocity || !rotates { 2.0 } else { 0.0 };
            state.add(Words::new(
                dofs * (1.0 + increments),
                dofs * (2.0 + if rotates { 0.0 } else { 1.0 } + if velocity { 1.0 } else { 0.0 }),
            ));
            // Under Newmark the CPU's finish_dof also stores every system's increments for the
            // friction's correction (Houbolt's history keeps them).
            if cpu && !rotates && t.implicit_friction {
                state.add(Words::new(0.0, dofs));
            }
            // Tables: the mass and pivot per row, the band of K and L (forward and backward).
            let band: f64 = (1..=sys.factor.bandwidth)
                .map(|k| (dofs - k as f64).max(0.0))
                .sum();
            let k = pass(
                name,
                state,
                (Words::new(dofs * 3.0 + 4.0 * band, 0.0), Reuse::SweepBlock),
            );
            if !cpu {
                // finish_dof keeps the chains' and the lateral w rows' increments for the
                // friction's correction.
                if t.implicit_friction {
                    let kept = if velocity { dofs } else { dofs / 2.0 };
                    pivoted.add(Words::new(0.0, kept));
                }
                private.push((k, pivoted));
            }
        }
        if !cpu {
            private.push((node_pass, slopes_private));
        }
        // The four probes at the bit; the CPU also reads the lane's diverged slot, yield and
        // worst penetration (the GPU has the last two in registers, the first read at the gate).
        pass(
            "check_divergence",
            Words::new(4.0 + if cpu { 3.0 } else { 0.0 }, 0.0),
            no_tables,
        );
        // Observation, every step once settled (the bench observes from the first): per cell
        // the new displacement in both planes; the two running maxima read and written, the
        // penetration's from the step's worst. The CPU also sums the contact's friction and
        // normal rows per cell (the GPU summed them in node_forces), reads the worst per lane
        // and passes its rod sums through four per-lane rows, and reads the diverged slot. Per
        // point: the offset (4), the axial velocity (2; the CPU also the lane's weight), the
        // normal force and eight accumulators read and written (the CPU, which goes slot by
        // slot over all lanes, reads and writes all ten, keeping a diverged lane's by a select,
        // and reads the diverged slot again). At the bit: the torsion velocity (the CPU also
        // the lane's torque), the bouncing flag and five accumulators read and written; the bit's
        // lateral offsets and tilts (4) and their four means read and written.
        let mut observe = Words::new(cells * 2.0 + 2.0, 2.0);
        if cpu {
            observe.add(Words::new(cells * 2.0 + 1.0 + 4.0 + 1.0, 4.0));
        }
        // (The GPU's eight, and the radius's two Kahan compensations.)
        let accumulators = if cpu { slot::PER_POINT as f64 } else { 10.0 };
        observe.add(Words::new(
            points * (4.0 + 2.0 + if cpu { 2.0 } else { 0.0 } + 1.0 + accumulators),
            points * accumulators,
        ));
        // The rod-wide running sums' eight compensations, read and written. The CPU's block of
        // lanes reads and writes every one of the global slots (a diverged lane keeps its values
        // by a select; the diverged slot's read and the two maxima's write are counted above),
        // and reads the flag, the torsion velocity and the lane's torque, and the bit's four
        // offsets and tilts (the rod sums' rows are counted above).
        observe.add(if cpu {
            Words::new(
                slot::GLOBAL as f64 - 1.0 + flag + 2.0 + 4.0,
                slot::GLOBAL as f64 - 2.0,
            )
        } else {
            Words::new(1.0 + flag + 5.0 + 8.0 + 8.0, 5.0 + 4.0 + 8.0)
        });
        // Tables: per point its (node, weight, nearest) and two axial Green's values, the bit's
        // torsion Green's value.
        pass(
            "observe",
            observe,
            (Words::new(points * 5.0 + 1.0, 0.0), Reuse::Lane),
        );
        for (k, w) in private {
            passes[k].private = w;
        }
        StepTraffic { passes }
    }

    /// Bytes of the invocation's private memory read plus written (the GPU's pivoted row).
    pub fn private_bytes(&self) -> f64 {
        let w = self.sum(|p| p.private);
        (w.loads + w.stores) * WORD as f64
    }
}
