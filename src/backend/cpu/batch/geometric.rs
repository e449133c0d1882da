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
use crate::integrate::system::{predict_values, History};
use crate::real::Real;
use crate::setup::tables::DriveState;

impl<R: Real> Batch<'_, R> {
    /// Adds the geometric stiffness's force to every lateral row, element by element from the
    /// chuck: node e's rows get element e's right end, then element e + 1's left end (the ψ
    /// rows' first writer is element e; the w rows already hold the contact's). Each block of
    /// lanes walks the elements keeping the node behind in registers, so every row is read
    /// and written once, as the WGSL twin's invocation does for its lane.
    pub(super) fn geometric_forces(&mut self, d: &DriveState) {
        let t = self.tables;
        if !t.geometric {
            return;
        }
        let mut kernel = GeometricKernel {
            unit: &t.geometric_unit,
            spring: &t.axial_spring,
            s: r::<R>(d.s),
            w0: &self.bit_weight,
            axial: &self.axial,
            lateral: [&self.lateral_x, &self.lateral_z],
            shape: &self.static_shape,
            forces: [&mut self.f_x, &mut self.f_z],
            nodes: t.nodes,
            lanes: self.lanes,
            dt: t.dt,
        };
        by_tiers(self.lanes, t.integrator, &mut kernel);
    }
}

/// Everything the geometric pass reads and writes, all lanes.
struct GeometricKernel<'a, R> {
    /// Each element's [a, b, c, d]: G per newton = [[a, b, −a, b], [b, c, −b, d], …].
    unit: &'a [R],
    spring: &'a [R],
    s: R,
    w0: &'a [R],
    axial: &'a History<R>,
    lateral: [&'a History<R>; 2],
    /// The static deflection from the design line: the x plane's 2n rows, then z's.
    shape: &'a [R],
    forces: [&'a mut Vec<R>; 2],
    nodes: usize,
    lanes: usize,
    dt: R,
}

impl<R: Real> BlockKernel for GeometricKernel<'_, R> {
    const PAIRS: bool = false;

    #[inline(always)]
    fn block<const W: usize, const HOUBOLT: bool>(&mut self, l0: usize) {
        geometric_block::<R, W, HOUBOLT>(self, l0);
    }
}

/// The geometric force of every element on lanes l0..l0 + W.
#[inline(always)]
fn geometric_block<R: Real, const W: usize, const HOUBOLT: bool>(
    k: &mut GeometricKernel<R>,
    l0: usize,
) {
    let lanes = k.lanes;
    let at = |row: usize| row * lanes + l0..row * lanes + l0 + W;
    let get = |v: &[R], row: usize| -> [R; W] { block_at(v, row * lanes + l0) };
    let dt = k.dt;
    let pred = |h: &History<R>, row: usize| -> [R; W] {
        predicted_at::<R, W, HOUBOLT>(h, row * lanes + l0, dt)
    };
    let w0 = get(k.w0, 0);
    let zero = [R::zero(); W];
    // The node behind the element: its predicted axial displacement, its deflection (w, ψ) and
    // its rows still taking forces (w, ψ), per plane; the chuck's are zero and never stored.
    let mut behind = zero;
    let mut back_w = [[zero; 2]; 2];
    let mut back_f = [[zero; 2]; 2];
    for e in 0..k.nodes {
        let ahead = pred(k.axial, e);
        let mut compression = zero;
        for l in 0..W {
            compression[l] = k.s * w0[l] + k.spring[e] * (behind[l] - ahead[l]);
        }
        let [a, b, c, d] = [0, 1, 2, 3].map(|j| k.unit[4 * e + j]);
        for plane in 0..2 {
            let shape_row = |dof: usize| 2 * k.nodes * plane + dof;
            let mut front = [zero; 2];
            for (j, w) in front.iter_mut().enumerate() {
                let (s, p) = (
                    get(k.shape, shape_row(2 * e + j)),
                    pred(k.lateral[plane], 2 * e + j),
                );
                for l in 0..W {
                    w[l] = s[l] + p[l];
                }
            }
            let [w1, p1] = back_w[plane];
            let [w2, p2] = front;
            let [mut left_w, mut left_psi] = back_f[plane];
            let mut right_w = get(k.forces[plane], 2 * e);
            let mut right_psi = zero;
            for l in 0..W {
                let n = compression[l];
                let dw = w1[l] - w2[l];
                let g0 = a * dw + b * (p1[l] + p2[l]);
                let g1 = b * dw + c * p1[l] + d * p2[l];
                let g3 = b * dw + d * p1[l] + c * p2[l];
                left_w[l] = left_w[l] + n * g0;
                left_psi[l] = left_psi[l] + n * g1;
                right_w[l] = right_w[l] - n * g0;
                right_psi[l] = n * g3;
            }
            if e > 0 {
                // The node behind is complete: element e was its last.
                k.forces[plane][at(2 * e - 2)].copy_from_slice(&left_w);
                k.forces[plane][at(2 * e - 1)].copy_from_slice(&left_psi);
            }
            back_w[plane] = front;
            back_f[plane] = [right_w, right_psi];
        }
        behind = ahead;
    }
    // The bit's node has no element ahead of it.
    let bit = 2 * (k.nodes - 1);
    for plane in 0..2 {
        k.forces[plane][at(bit)].copy_from_slice(&back_f[plane][0]);
        k.forces[plane][at(bit + 1)].copy_from_slice(&back_f[plane][1]);
    }
}

/// W lanes of `v` from `start`.
#[inline(always)]
fn block_at<R: Real, const W: usize>(v: &[R], start: usize) -> [R; W] {
    v[start..start + W].try_into().expect("W lanes")
}

/// The predicted displacement of W lanes of a history row from `start` (step.wgsl's
/// `predicted_at`). A function, not a closure: the closure form was left out of line and cost
/// the pass a factor of two.
#[inline(always)]
fn predicted_at<R: Real, const W: usize, const HOUBOLT: bool>(
    h: &History<R>,
    start: usize,
    dt: R,
) -> [R; W] {
    let integ = block_integrator::<HOUBOLT>();
    let (a, b, c) = (
        block_at::<R, W>(&h.h[0], start),
        block_at::<R, W>(&h.h[1], start),
        block_at::<R, W>(&h.h[2], start),
    );
    let mut out = [R::zero(); W];
    for l in 0..W {
        out[l] = predict_values(a[l], b[l], c[l], integ, dt).0;
    }
    out
}
