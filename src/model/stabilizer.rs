//! Stabilizers every s metres from the drive end, or at explicit positions: each sits on the rod
//! node that starts the cell holding it (node ⌊y/Δl⌋, Δl the cell length), at most one per node.

use crate::model::params::Params;

/// Rod nodes that carry a stabilizer, as a 128-bit mask (bit i: node i).
pub fn node_mask(p: &Params) -> [u32; 4] {
    let mut mask = [0u32; 4];
    for node in stabilizer_nodes(p) {
        mask[node / 32] |= 1 << (node % 32);
    }
    mask
}

/// Whether any stabilizer is fitted.
pub fn fitted(p: &Params) -> bool {
    p.stabilizer_spacing_m.is_some()
        || p.stabilizer_positions_m
            .as_ref()
            .is_some_and(|v| !v.is_empty())
}

/// The node indices, ascending and distinct.
pub fn stabilizer_nodes(p: &Params) -> Vec<usize> {
    let cells = p.cells as usize;
    let dl = p.cell_length_m();
    if let Some(positions) = &p.stabilizer_positions_m {
        let mut nodes: Vec<usize> = positions
            .iter()
            .map(|y| ((y / dl).floor() as usize).min(cells - 1))
            .collect();
        nodes.dedup();
        return nodes;
    }
    let Some(spacing) = p.stabilizer_spacing_m else {
        return Vec::new();
    };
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_map_to_the_node_that_starts_their_cell() {
        let mut p = Params::paper();
        let dl = p.cell_length_m();
        p.stabilizer_positions_m = Some(vec![0.5 * dl, 2.0 * dl + 0.01, 10.9 * dl]);
        p.validate().unwrap();
        assert_eq!(stabilizer_nodes(&p), vec![0, 2, 10]);
        // The uniform spacing at 4 m and the same positions listed give the same nodes.
        let mut uniform = Params::paper();
        uniform.stabilizer_spacing_m = Some(4.0);
        let mut listed = Params::paper();
        let n = (listed.length_m / 4.0).ceil() as usize;
        listed.stabilizer_positions_m = Some(
            (1..n)
                .map(|k| 4.0 * k as f64)
                .filter(|&y| y < listed.length_m)
                .collect(),
        );
        assert_eq!(stabilizer_nodes(&uniform), stabilizer_nodes(&listed));
    }

    #[test]
    fn a_layout_off_the_rod_or_two_in_one_cell_is_refused() {
        let mut p = Params::paper();
        p.stabilizer_positions_m = Some(vec![4.0, 4.1]);
        assert!(p
            .validate()
            .unwrap_err()
            .to_string()
            .contains("one per cell"));
        p.stabilizer_positions_m = Some(vec![60.0]);
        assert!(p.validate().is_err());
        p.stabilizer_positions_m = Some(vec![4.0]);
        p.stabilizer_spacing_m = Some(8.0);
        assert!(p.validate().unwrap_err().to_string().contains("not both"));
    }
}
