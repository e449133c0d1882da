//! A drilled hole's centreline as the rod's wall: where each rod node's contact measures its
//! penetration from, and where the face holds the bit. Offsets are lateral (x across, z up)
//! from the straight design line through the chuck, in metres; a straight hole is all zeros.
//! And how deep the hole is: the rod nodes nearer the chuck than its mouth meet no wall.

use crate::model::params::Params;

/// How many of the rod's nodes at `node_y` (ascending from the chuck) stand outside the hole:
/// those nearer the chuck than its mouth at y = length_m − hole_depth_m (`Params::free_span_m`).
/// They are nodes 0..this: no wall, no wall friction and no stabilizer contact holds them. A
/// node exactly at the mouth is inside (the wall's edge meets it).
pub fn nodes_outside(p: &Params, node_y: &[f64]) -> usize {
    let mouth = p.free_span_m();
    node_y.iter().take_while(|&&y| y < mouth).count()
}

/// The hole's centre at each lateral node of one rod: rod nodes 0..N−1 and the bit (index N).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HoleShape {
    pub x_m: Vec<f64>,
    pub z_m: Vec<f64>,
}

impl HoleShape {
    /// The straight hole for a rod of `nodes` lateral nodes.
    pub fn straight(nodes: usize) -> Self {
        HoleShape {
            x_m: vec![0.0; nodes],
            z_m: vec![0.0; nodes],
        }
    }

    /// The hole whose centre at distance y from the chuck is `centre(y)`, at the rod's nodes.
    pub fn along(node_y: &[f64], centre: impl Fn(f64) -> (f64, f64)) -> Self {
        let (x_m, z_m) = node_y.iter().map(|&y| centre(y)).unzip();
        HoleShape { x_m, z_m }
    }

    pub fn nodes(&self) -> usize {
        self.x_m.len()
    }

    /// The holes of the batch of instances first..first + len out of `holes` (one per instance,
    /// or fewer: the instances past its end are in straight holes).
    pub fn batch(holes: &[HoleShape], first: usize, len: usize) -> &[HoleShape] {
        holes
            .get(first..holes.len().min(first + len))
            .unwrap_or(&[])
    }

    /// Node `i`'s centre.
    pub fn at(&self, i: usize) -> (f64, f64) {
        (self.x_m[i], self.z_m[i])
    }
}
