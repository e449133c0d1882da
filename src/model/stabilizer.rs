//! Stabilizers every s metres from the drive end: each sits on the rod node whose cell holds it.

use crate::model::params::Params;

/// Rod nodes that carry a stabilizer, as a 128-bit mask (bit i: node i).
pub fn node_mask(p: &Params) -> [u32; 4] {
    let mut mask = [0u32; 4];
    for node in stabilizer_nodes(p) {
        mask[node / 32] |= 1 << (node % 32);
    }
    mask
}

/// The node indices, ascending and distinct.
pub fn stabilizer_nodes(p: &Params) -> Vec<usize> {
    let Some(spacing) = p.stabilizer_spacing_m else {
        return Vec::new();
    };
    let cells = p.cells as usize;
    let dl = p.cell_length_m();
    let mut nodes = Vec::new();
    let mut k = 1;
    loop {
        let y = k as f64 * spacing;
        if y >= p.length_m {
            break;
        }
        let node = ((y / dl).floor() as usize).min(cells - 1);
        if nodes.last() != Some(&node) {
            nodes.push(node);
        }
        k += 1;
    }
    nodes
}
