//! The axial compression's geometric stiffness on the lateral beam (beam-column), the twin of
//! step.wgsl's `geometric_forces`. Explicit, at the predicted state like the contact: each
//! element's compression N_e = s·W₀ + k_e·(q̂_{e−1} − q̂_e) (the nominal bit load the split
//! carries plus the axial state's own, so the vibration's fluctuation acts too: the parametric
//! axial–lateral coupling) times its consistent geometric matrix on the rod's deflection from
//! the design line (static shape + vibration), moved to the right-hand side: +N·G·w. Explicit is
//! stable here: N·G/M gives Δt·ω ≈ 5·10⁻³ at the paper's load and step, and one factor serves
//! every lane whatever its load.

use super::forces::{block_integrator, by_tiers, BlockKernel};
use super::{r, Batch};
use crate::integrate::system::{history_row, predict_values};
use crate::real::Real;
use crate::setup::tables::DriveState;

type HistoryRow<'a, R> = (&'a [R], &'a [R], &'a [R]);

impl<R: Real> Batch<'_, R> {
    /// Adds the geometric stiffness's force to every lateral row, element by element from the
    /// chuck: node e's rows get element e's right end, then element e + 1's left end (the ψ
    /// rows' first writer is element e; the w rows already hold the contact's).
    pub(super) fn geometric_forces(&mut self, d: &DriveState) {
        let t = self.tables;
        if !t.geometric {
            return;
        }
        let lanes = self.lanes;
        let rows = |dof: usize| dof * lanes..(dof + 1) * lanes;
        for e in 0..t.nodes {
            let first = e == 0;
            // Element 0's left end is the clamped chuck: its rows stand in, never read.
            let left = if first { 0 } else { 2 * (e - 1) };
            let right = 2 * e;
            let dofs = [left, left + 1, right, right + 1];
            let shape = |plane: usize| dofs.map(|k| &self.static_shape[rows(2 * t.nodes * plane + k)]);
            let inputs = GeometricInputs {
                unit: t.geometric_unit[4 * e..4 * e + 4]
                    .try_into()
                    .expect("four entries per element"),
                spring: t.axial_spring[e],
                s: r::<R>(d.s),
                w0: &self.bit_weight[..lanes],
                axial: [
                    history_row(&self.axial, e.saturating_sub(1), lanes),
                    history_row(&self.axial, e, lanes),
                ],
                x: dofs.map(|k| history_row(&self.lateral_x, k, lanes)),
                z: dofs.map(|k| history_row(&self.lateral_z, k, lanes)),
                shape_x: shape(0),
                shape_z: shape(1),
                first,
                dt: t.dt,
            };
            let span = left * lanes..(right + 2) * lanes;
            let mut kernel = GeometricKernel {
                c: &inputs,
                f_x: &mut self.f_x[span.clone()],
                f_z: &mut self.f_z[span],
                lanes,
            };
            by_tiers(lanes, t.integrator, &mut kernel);
        }
    }
}

/// One element's rows of what the geometric pass reads, all lanes.
struct GeometricInputs<'a, R> {
    /// The element's [a, b, c, d]: G per newton = [[a, b, −a, b], [b, c, −b, d], …].
    unit: [R; 4],
    spring: R,
    s: R,
    w0: &'a [R],
    /// The axial history rows of the nodes behind and at the element's end.
    axial: [HistoryRow<'a, R>; 2],
    /// The element's four lateral DOFs' history rows and static shape, per plane.
    x: [HistoryRow<'a, R>; 4],
    z: [HistoryRow<'a, R>; 4],
    shape_x: [&'a [R]; 4],
    shape_z: [&'a [R]; 4],
    /// Element 0: its left end is the chuck (w = ψ = 0, q̂ = 0).
    first: bool,
    dt: R,
}

struct GeometricKernel<'a, 'b, R> {
    c: &'a GeometricInputs<'b, R>,
    /// The force rows from the element's left w row to its right ψ row.
    f_x: &'a mut [R],
    f_z: &'a mut [R],
    lanes: usize,
}

impl<R: Real> BlockKernel for GeometricKernel<'_, '_, R> {
    #[inline(always)]
    fn block<const W: usize, const HOUBOLT: bool>(&mut self, l0: usize) {
        geometric_block::<R, W, HOUBOLT>(self.c, l0, self.lanes, [self.f_x, self.f_z]);
    }
}

/// The geometric force of one element on lanes l0..l0 + W.
#[inline(always)]
fn geometric_block<R: Real, const W: usize, const HOUBOLT: bool>(
    c: &GeometricInputs<R>,
    l0: usize,
    lanes: usize,
    out: [&mut [R]; 2],
) {
    let integ = block_integrator::<HOUBOLT>();
    let get = |v: &[R]| -> [R; W] { v[l0..l0 + W].try_into().expect("W lanes") };
    let pred = |h: &HistoryRow<R>| -> [R; W] {
        let (a, b, cc) = (get(h.0), get(h.1), get(h.2));
        std::array::from_fn(|l| predict_values(a[l], b[l], cc[l], integ, c.dt).0)
    };
    let w0 = get(c.w0);
    let zero = [R::zero(); W];
    let behind = if c.first { zero } else { pred(&c.axial[0]) };
    let ahead = pred(&c.axial[1]);
    let mut compression = zero;
    for l in 0..W {
        compression[l] = c.s * w0[l] + c.spring * (behind[l] - ahead[l]);
    }
    let [a, b, cc, d] = c.unit;
    for (plane, rows) in out.into_iter().enumerate() {
        let (hist, shape) = if plane == 0 {
            (&c.x, &c.shape_x)
        } else {
            (&c.z, &c.shape_z)
        };
        // The deflection from the design line at the element's four DOFs.
        let mut w = [zero; 4];
        for k in 0..4 {
            if c.first && k < 2 {
                continue;
            }
            let (s, p) = (get(shape[k]), pred(&hist[k]));
            for l in 0..W {
                w[k][l] = s[l] + p[l];
            }
        }
        let at = |row: usize| row * lanes + l0..row * lanes + l0 + W;
        // The span's rows: the left end's (w, ψ) then the right end's, element 0 only the right.
        let base = if c.first { 0 } else { 2 };
        let row = |k: usize| -> [R; W] { rows[at(k)].try_into().expect("W lanes") };
        let mut left_w = if c.first { zero } else { row(0) };
        let mut left_psi = if c.first { zero } else { row(1) };
        let mut right_w = row(base);
        let mut right_psi = zero;
        for l in 0..W {
            let n = compression[l];
            let dw = w[0][l] - w[2][l];
            let g0 = a * dw + b * (w[1][l] + w[3][l]);
            let g1 = b * dw + cc * w[1][l] + d * w[3][l];
            let g3 = b * dw + d * w[1][l] + cc * w[3][l];
            left_w[l] = left_w[l] + n * g0;
            left_psi[l] = left_psi[l] + n * g1;
            right_w[l] = right_w[l] - n * g0;
            right_psi[l] = n * g3;
        }
        if !c.first {
            rows[at(0)].copy_from_slice(&left_w);
            rows[at(1)].copy_from_slice(&left_psi);
        }
        rows[at(base)].copy_from_slice(&right_w);
        rows[at(base + 1)].copy_from_slice(&right_psi);
    }
}
