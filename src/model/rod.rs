//! The rod's linear operators on the cell-centred discretisation (docs/MODEL.md): mass diagonals and
//! banded stiffness matrices of the torsional chain, the axial chain and the lateral beam.
//!
//! DOF order. Torsion and axial: rod nodes 0..N−1 at y = (i+½)Δl, then the bit (index N) at L.
//! Lateral (one plane): (w_i, ψ_i) for the same N+1 nodes, so w_i = 2i and ψ_i = 2i+1, with the
//! drive end clamped at y = 0 (the chuck) and the bit held by the face through a lateral spring.

use crate::integrate::banded::BandedMatrix;
use crate::model::params::Params;

/// One chain or beam plane: M (diagonal) and K (symmetric banded).
#[derive(Clone, Debug)]
pub struct LinearSystem {
    pub mass: Vec<f64>,
    pub stiffness: BandedMatrix,
}

/// The three linear systems of one rod.
#[derive(Clone, Debug)]
pub struct RodMatrices {
    pub nodes: usize,
    pub node_y: Vec<f64>,
    pub torsion: LinearSystem,
    pub axial: LinearSystem,
    pub lateral: LinearSystem,
}

/// Series combination of two springs.
fn series(a: f64, b: f64) -> f64 {
    1.0 / (1.0 / a + 1.0 / b)
}

/// A chain: spring 1 joins the (moving) drive to node 0 in series with the drive's own
/// stiffness, springs 2..N join neighbours, spring N+1 (the half cell) joins node N−1 to the bit.
fn chain(cells: usize, cell_k: f64, drive_k: f64, node_mass: f64, bit_mass: f64) -> LinearSystem {
    let n = cells + 1;
    let mut k = BandedMatrix::zeros(n, 1);
    k.add(0, 0, series(cell_k, drive_k));
    for j in 1..n {
        let kj = if j == cells { 2.0 * cell_k } else { cell_k };
        k.add(j - 1, j - 1, kj);
        k.add(j, j, kj);
        k.add(j - 1, j, -kj);
    }
    let mut mass = vec![node_mass; n];
    mass[cells] = bit_mass;
    LinearSystem { mass, stiffness: k }
}

/// `RodMatrices::element_length` on the node positions.
fn element_length(node_y: &[f64], e: usize) -> f64 {
    if e == 0 {
        node_y[0]
    } else {
        node_y[e] - node_y[e - 1]
    }
}

/// Euler–Bernoulli Hermite element stiffness on (w1, ψ1, w2, ψ2).
pub fn beam_element(ei: f64, l: f64) -> [[f64; 4]; 4] {
    let c = ei / (l * l * l);
    [
        [12.0 * c, 6.0 * l * c, -12.0 * c, 6.0 * l * c],
        [6.0 * l * c, 4.0 * l * l * c, -6.0 * l * c, 2.0 * l * l * c],
        [-12.0 * c, -6.0 * l * c, 12.0 * c, -6.0 * l * c],
        [6.0 * l * c, 2.0 * l * l * c, -6.0 * l * c, 4.0 * l * l * c],
    ]
}

/// Consistent geometric stiffness of a Hermite element of length l under compression P, on
/// (w1, ψ1, w2, ψ2), to be subtracted from the elastic stiffness.
pub fn geometric_element(p: f64, l: f64) -> [[f64; 4]; 4] {
    let c = p / (30.0 * l);
    [
        [36.0 * c, 3.0 * l * c, -36.0 * c, 3.0 * l * c],
        [3.0 * l * c, 4.0 * l * l * c, -3.0 * l * c, -l * l * c],
        [-36.0 * c, -3.0 * l * c, 36.0 * c, -3.0 * l * c],
        [3.0 * l * c, -l * l * c, -3.0 * l * c, 4.0 * l * l * c],
    ]
}

impl RodMatrices {
    /// Lateral element e's length: element 0 from the chuck (y = 0) to node 0, element e from
    /// node e − 1 to node e.
    pub fn element_length(&self, e: usize) -> f64 {
        element_length(&self.node_y, e)
    }

    /// The lateral beam's geometric stiffness under the axial compression `compression_n[e]`
    /// of each element (element 0 from the chuck to node 0, element e from node e − 1 to node
    /// e), in the lateral DOF layout: K − this is the beam-column's stiffness. Not yet in the
    /// time step (see docs/VALIDATION.md); the BHA statics and these matrices' checks use it.
    pub fn lateral_geometric_stiffness(&self, compression_n: &[f64]) -> BandedMatrix {
        let n = self.nodes;
        assert_eq!(compression_n.len(), n, "one compression per element");
        let mut k = BandedMatrix::zeros(2 * n, 3);
        let first = geometric_element(compression_n[0], self.element_length(0));
        for a in 0..2 {
            for b in 0..=a {
                k.add(a, b, first[2 + a][2 + b]);
            }
        }
        for e in 1..n {
            let ke = geometric_element(compression_n[e], self.element_length(e));
            let dofs = [2 * (e - 1), 2 * (e - 1) + 1, 2 * e, 2 * e + 1];
            for a in 0..4 {
                for b in 0..=a {
                    k.add(dofs[a], dofs[b], ke[a][b]);
                }
            }
        }
        k
    }
}

impl RodMatrices {
    pub fn new(p: &Params) -> Self {
        let cells = p.cells as usize;
        let n = cells + 1;
        let dl = p.cell_length_m();
        let mut node_y: Vec<f64> = (0..cells).map(|i| (i as f64 + 0.5) * dl).collect();
        node_y.push(p.length_m);

        // Torsion (eqs. 5–7): J_i = ρ I_p Δl, k_i = G I_p/Δl, the bit's half cell 2 G I_p/Δl.
        let torsion = chain(
            cells,
            p.shear_modulus_pa * p.polar_moment_m4 / dl,
            p.drive_torsional_stiffness_n_m_per_rad,
            p.density_kg_m3 * p.polar_moment_m4 * dl,
            p.bit_inertia_kg_m2,
        );
        // Axial: the same chain with E·A and the flight's mass on each node.
        let axial = chain(
            cells,
            p.young_modulus_pa * p.area_m2 / dl,
            p.drive_axial_stiffness_n_per_m,
            p.mass_per_m() * dl,
            p.bit_mass_kg,
        );

        // Lateral beam: elements between consecutive nodes, the first from the chuck at y = 0.
        let ei = p.bending_stiffness_n_m2();
        let mut k = BandedMatrix::zeros(2 * n, 3);
        let first = beam_element(ei, element_length(&node_y, 0));
        // The chuck's end (w = ψ = 0) is eliminated: only node 0's block remains.
        for a in 0..2 {
            for b in 0..2 {
                if a >= b {
                    k.add(a, b, first[2 + a][2 + b]);
                }
            }
        }
        for e in 1..n {
            let ke = beam_element(ei, element_length(&node_y, e));
            let dofs = [2 * (e - 1), 2 * (e - 1) + 1, 2 * e, 2 * e + 1];
            for a in 0..4 {
                for b in 0..=a {
                    k.add(dofs[a], dofs[b], ke[a][b]);
                }
            }
        }
        k.add(2 * cells, 2 * cells, p.face_lateral_stiffness_n_per_m);
        // 0 (the pinned bit) adds nothing: the matrix, and every result, as without it.
        k.add(
            2 * cells + 1,
            2 * cells + 1,
            p.bit_rotational_stiffness_n_m_per_rad,
        );
        let inertia = 0.5 * p.polar_moment_m4;
        let mut mass = Vec::with_capacity(2 * n);
        for _ in 0..cells {
            mass.push(p.mass_per_m() * dl);
            mass.push(p.density_kg_m3 * inertia * dl);
        }
        // The bit as a disc: diametral inertia J_A/2.
        mass.push(p.bit_mass_kg);
        mass.push(0.5 * p.bit_inertia_kg_m2);
        let lateral = LinearSystem { mass, stiffness: k };

        RodMatrices {
            nodes: n,
            node_y,
            torsion,
            axial,
            lateral,
        }
    }
}

impl LinearSystem {
    /// K⁻¹·e_dof: the static response to a unit load on one DOF.
    pub fn green(&self, dof: usize) -> Vec<f64> {
        let mut e = vec![0.0; self.mass.len()];
        e[dof] = 1.0;
        self.stiffness
            .factor()
            .expect("rod stiffness is positive definite")
            .solve_one(&e)
    }

    /// Natural frequencies in Hz, ascending: the generalised eigenproblem K φ = ω² M φ.
    pub fn natural_frequencies_hz(&self) -> Vec<f64> {
        let n = self.mass.len();
        let s: Vec<f64> = self.mass.iter().map(|m| 1.0 / m.sqrt()).collect();
        let mut a: Vec<Vec<f64>> = self.stiffness.to_dense();
        for (i, row) in a.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v *= s[i] * s[j];
            }
        }
        let mut eig = crate::integrate::eigen::symmetric_eigenvalues(a);
        eig.sort_by(|x, y| x.total_cmp(y));
        debug_assert_eq!(eig.len(), n);
        eig.iter()
            .map(|&l| l.max(0.0).sqrt() / std::f64::consts::TAU)
            .collect()
    }
}
