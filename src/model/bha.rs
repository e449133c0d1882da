//! The bottom-hole-assembly (BHA) statics drilling engineers run: the rod at rest in a straight
//! hole under its weight and the axial load, on a fine mesh of its own, with the wall as a
//! one-sided spring at every mesh node in the hole (so the tangency point is found to the mesh
//! size; the span outside a hole shorter than the rod meets none), the
//! bit held at the hole's centre by the face, free to rotate or restrained by a rotational
//! spring, stabilizers at given distances from the bit, and the axial compression's geometric
//! stiffness (the beam-column of Lubinski's and Williamson and Lubinski's BHA analyses).
//!
//! Coordinates: y along the hole from the chuck (y = 0, clamped) to the bit (y = L); z up.
//! The compression P(y) is the weight on bit at the bit, growing towards the chuck by what the
//! rod's own weight along an inclined hole adds (a level hole: uniform P = W).

use serde::Serialize;

use crate::error::{Error, Result};
use crate::integrate::banded::BandedMatrix;
use crate::model::params::Params;
use crate::model::rod::{beam_element, geometric_element};

/// What the analysis takes beyond the rod's parameters.
#[derive(Clone, Debug, Serialize)]
pub struct BhaSetup {
    /// The axial compression at the bit (N).
    pub weight_on_bit_n: f64,
    /// Whether the compression's geometric stiffness is in the beam (false: a plain beam).
    pub geometric_stiffness: bool,
    /// Stabilizers' distances from the bit (m) and their radial clearance to the wall (m).
    pub stabilizers_from_bit_m: Vec<f64>,
    pub stabilizer_clearance_m: f64,
    /// The mesh's element length (m).
    pub element_m: f64,
}

/// The assembly's equilibrium, as BHA programs report it.
#[derive(Clone, Debug, Serialize)]
pub struct BhaResult {
    /// The force the bit puts on the rock, sideways (N): negative z drops the hole, positive
    /// builds.
    pub bit_side_force_n: Plane,
    /// The bit's axis from the hole's axis (rad), positive up (z) and to +x.
    pub bit_tilt_rad: Plane,
    /// The nearest wall or stabilizer contact behind the bit (m from the bit); None when the
    /// rod touches nothing.
    pub first_contact_from_bit_m: Option<f64>,
    /// Where a rigid wall's tangency would be (m from the bit): the centroid of the first
    /// contact zone's reaction above the rod's own weight there. On the model's elastic coal
    /// wall the rod touches earlier, over a zone about (4·EI/k)^¼ long.
    pub tangency_from_bit_m: Option<f64>,
    pub axial_load_at_bit_n: f64,
    /// Every node in contact, nearest the bit first.
    pub contacts: Vec<ContactForce>,
    pub bending_stiffness_n_m2: f64,
    pub weight_per_m_n: f64,
    pub elements: usize,
}

/// One node's contact: its distance from the bit and the wall's (or stabilizer's) force on the
/// rod, z up (N).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ContactForce {
    pub from_bit_m: f64,
    pub force_z_n: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Plane {
    pub x: f64,
    pub z: f64,
}

impl BhaSetup {
    /// The defaults for rod `p`: the cutting law's nominal weight on bit, geometric stiffness on,
    /// no stabilizers (the model's stabilizer clearance for any given), 5 cm
    /// elements.
    pub fn of(p: &Params) -> Self {
        BhaSetup {
            weight_on_bit_n: crate::model::bit::CuttingLaw::new(p).weight_on_bit_n,
            geometric_stiffness: true,
            stabilizers_from_bit_m: vec![],
            stabilizer_clearance_m: p.clearance_m - 0.5 * p.stabilizer_oversize_m,
            element_m: 0.05,
        }
    }

    pub fn validate(&self, p: &Params) -> Result<()> {
        if !(self.weight_on_bit_n.is_finite() && self.weight_on_bit_n >= 0.0) {
            return Err(Error::invalid(
                "weight_on_bit_n",
                self.weight_on_bit_n,
                "must be a finite number >= 0",
            ));
        }
        if !(self.element_m.is_finite()
            && self.element_m >= 0.005
            && self.element_m <= p.length_m / 4.0)
        {
            return Err(Error::invalid(
                "element_m",
                self.element_m,
                &format!("must lie in 0.005..{} m", p.length_m / 4.0),
            ));
        }
        if p.length_m / self.element_m > 20_000.0 {
            return Err(Error::invalid(
                "element_m",
                self.element_m,
                "gives more than 20 000 elements",
            ));
        }
        if !(self.stabilizer_clearance_m.is_finite()
            && self.stabilizer_clearance_m >= 0.0
            && self.stabilizer_clearance_m <= p.clearance_m)
        {
            return Err(Error::invalid(
                "stabilizer_clearance_m",
                self.stabilizer_clearance_m,
                &format!(
                    "must lie in 0..{} m (the flights' clearance)",
                    p.clearance_m
                ),
            ));
        }
        for &s in &self.stabilizers_from_bit_m {
            if !(s.is_finite() && s > 0.0 && s < p.length_m) {
                return Err(Error::invalid(
                    "stabilizer_positions_from_bit_m",
                    s,
                    &format!("must lie on the rod, in (0, {} m) from the bit", p.length_m),
                ));
            }
        }
        Ok(())
    }
}

/// How far a contact's direction may still turn between iterates when the iteration stops
/// (rad): 10⁻⁹ moves the contact point by 5·10⁻¹¹ m at a 50 mm clearance. f64 rounding leaves
/// the directions of a rod pressed on the wall with noise of 10⁻¹¹ (a short rod) to a few 10⁻⁹
/// (a 58 m rod compressed near its buckling load), so the iteration also stops once the turn,
/// under `DIRECTION_NOISE`, no longer halves: Newton's steps have reached the rounding.
const DIRECTION_TOLERANCE: f64 = 1e-9;
const DIRECTION_NOISE: f64 = 1e-6;
/// Steps of the contact iteration before it is called unsettled.
const CONTACT_ITERATIONS: usize = 500;

/// The hole the rod rests in: its centre's offset (x, z) from the straight design line at
/// distance y from the chuck, and the hole's slope (x, z) at the bit, along which the face holds
/// a restrained bit. The drill-ahead model's holes curve; `auger statics`'s is straight.
pub struct Centreline<'a> {
    pub offset: &'a dyn Fn(f64) -> (f64, f64),
    pub slope_at_bit: (f64, f64),
}

impl Centreline<'static> {
    pub fn straight() -> Self {
        Centreline {
            offset: &|_| (0.0, 0.0),
            slope_at_bit: (0.0, 0.0),
        }
    }
}

/// The rod's equilibrium in a hole on the BHA mesh: every node's (w, ψ) in each plane from the
/// design line, node k at k·h from the chuck (node 0, the clamped chuck, is not stored: entry
/// 2(k − 1) is node k's w), and the force (x, z) each wall or stabilizer contact puts on the rod.
#[derive(Clone, Debug)]
pub struct InHole {
    pub element_m: f64,
    pub elements: usize,
    pub x: Vec<f64>,
    pub z: Vec<f64>,
    /// Per node in contact (bit first): its distance from the bit and the contact's force.
    pub contacts: Vec<(f64, Plane)>,
    /// The bit's centre offset (x, z) in the hole, for the face's reaction.
    pub bit_centre: (f64, f64),
}

impl InHole {
    /// The bit's deflection (x, z) from the design line and its rotation (x, z).
    pub fn bit(&self) -> [(f64, f64); 2] {
        let b = 2 * (self.elements - 1);
        [(self.x[b], self.z[b]), (self.x[b + 1], self.z[b + 1])]
    }
}

/// A node's contact with the wall (or its stabilizer's), and the direction from the hole's
/// centre it was formed with.
#[derive(Clone, Copy, PartialEq)]
enum Contact {
    Free,
    /// Elastic: the spring k·(r − c) along the direction.
    Elastic(f64, f64),
    /// Yielded: the force capped at k·ΔM along the direction.
    Yielded(f64, f64),
}

impl Contact {
    fn direction(self) -> Option<(f64, f64)> {
        match self {
            Contact::Free => None,
            Contact::Elastic(nx, nz) | Contact::Yielded(nx, nz) => Some((nx, nz)),
        }
    }
}

/// The equilibrium of rod `p` (its EI, weight, clearance, wall and stabilizer stiffness,
/// incline) with `setup` in a straight hole, as BHA programs report it. Refused where the
/// compression buckles a free span (no positive-definite equilibrium).
pub fn solve(p: &Params, setup: &BhaSetup) -> Result<BhaResult> {
    let eq = in_hole(p, setup, &Centreline::straight())?;
    let h = eq.element_m;
    let q = p.mass_per_m() * p.gravity_m_s2 * p.incline_deg.to_radians().cos();
    let contacts: Vec<ContactForce> = eq
        .contacts
        .iter()
        .map(|&(from_bit_m, force)| ContactForce {
            from_bit_m,
            force_z_n: force.z,
        })
        .collect();
    let tangency = tangency(&contacts, q * h, h);
    let [(wx, wz), (px, pz)] = eq.bit();
    let face = p.face_lateral_stiffness_n_per_m;
    Ok(BhaResult {
        // The face holds the bit at the centre with its spring: the rock pushes the bit by
        // −k·w, so the bit pushes the rock by k·w.
        bit_side_force_n: Plane {
            x: face * wx,
            z: face * wz,
        },
        bit_tilt_rad: Plane { x: px, z: pz },
        first_contact_from_bit_m: contacts.first().map(|c| c.from_bit_m),
        tangency_from_bit_m: tangency,
        axial_load_at_bit_n: setup.weight_on_bit_n,
        contacts,
        bending_stiffness_n_m2: p.bending_stiffness_n_m2(),
        weight_per_m_n: q,
        elements: eq.elements,
    })
}

/// The equilibrium of rod `p` with `setup` in `hole`: the wall a one-sided radial spring about
/// the centreline at every mesh node (yielding past ΔM), by active-set iteration over the
/// nodes' contacts. The face holds the bit at the hole's centre, its rotational spring along
/// the hole's axis there.
///
/// Each contact is linearised about the last iterate (Newton): radially the wall's stiffness k,
/// tangentially k·(1 − c/r), the pendulum stiffness of a rod pressed on a round wall (a fixed
/// direction with k in both planes, as the rod mesh's statics has it, converges at ~0.95 per
/// iterate on this mesh). That couples a contact's two planes, so a curved hole solves both
/// planes as one system; a straight hole keeps x at 0 (the symmetric equilibrium BHA programs
/// report) and solves z alone.
pub fn in_hole(p: &Params, setup: &BhaSetup, hole: &Centreline) -> Result<InHole> {
    p.validate()?;
    setup.validate(p)?;
    let elements = (p.length_m / setup.element_m).round().max(4.0) as usize;
    let h = p.length_m / elements as f64;
    let n = elements;
    let centre: Vec<(f64, f64)> = (0..=n).map(|k| (hole.offset)(k as f64 * h)).collect();
    let straight = centre.iter().all(|&c| c == (0.0, 0.0)) && hole.slope_at_bit == (0.0, 0.0);
    let planes = if straight { 1 } else { 2 };
    // Node k at y = k·h; node 0 is the clamped chuck (eliminated): DOFs (w, ψ) of nodes 1..=n,
    // per plane, interleaved node by node (x then z) so that a contact's planes sit in the band.
    // One plane: the z plane's.
    let per_node = 2 * planes;
    let dof = |node: usize, plane: usize| per_node * (node - 1) + 2 * (plane + planes - 2);
    let size = per_node * n;
    let ei = p.bending_stiffness_n_m2();
    let beta = p.incline_deg.to_radians();
    let q = p.mass_per_m() * p.gravity_m_s2 * beta.cos();
    let along = p.mass_per_m() * p.gravity_m_s2 * beta.sin();
    let mut base = BandedMatrix::zeros(size, 2 * per_node - 1);
    let ke = beam_element(ei, h);
    for e in 1..=n {
        // The element's compression at its middle: the bit's load and the weight along the
        // hole of the rod between it and the bit.
        let middle = (e as f64 - 0.5) * h;
        let compression = setup.weight_on_bit_n + along * (p.length_m - middle);
        let kg = geometric_element(
            if setup.geometric_stiffness {
                compression
            } else {
                0.0
            },
            h,
        );
        for plane in 2 - planes..2 {
            for a in 0..4 {
                for b in 0..=a {
                    let (na, nb) = (e - 1 + a / 2, e - 1 + b / 2);
                    if na == 0 || nb == 0 {
                        continue;
                    }
                    base.add(
                        dof(na, plane) + a % 2,
                        dof(nb, plane) + b % 2,
                        ke[a][b] - kg[a][b],
                    );
                }
            }
        }
    }
    let bit = n;
    let face = p.face_lateral_stiffness_n_per_m;
    let restraint = p.bit_rotational_stiffness_n_m_per_rad;
    // Gravity, lumped: q·h on interior nodes, half at the bit; the face and the bit's
    // restraint hold it at the hole's centre and along its axis.
    let mut load = vec![0.0; size];
    let bit_centre = [centre[bit].0, centre[bit].1];
    let bit_slope = [hole.slope_at_bit.0, hole.slope_at_bit.1];
    for plane in 2 - planes..2 {
        base.add(dof(bit, plane), dof(bit, plane), face);
        base.add(dof(bit, plane) + 1, dof(bit, plane) + 1, restraint);
        load[dof(bit, plane)] += face * bit_centre[plane];
        load[dof(bit, plane) + 1] += restraint * bit_slope[plane];
    }
    for node in 1..=n {
        load[dof(node, 1)] -= q * if node == bit { 0.5 * h } else { h };
    }
    // Each node's contact: a stabilizer where one sits (the node nearest it), else the wall
    // (its stiffness per metre of rod, from the model's per-node stiffness over its cell); none
    // for the nodes outside the hole, stabilizer or not.
    let wall_per_m = p.wall_stiffness_n_per_m() / p.cell_length_m();
    let mut support: Vec<(f64, f64)> = (0..=n).map(|_| (p.clearance_m, wall_per_m * h)).collect();
    for &s in &setup.stabilizers_from_bit_m {
        let node = ((p.length_m - s) / h).round() as usize;
        let node = node.clamp(1, n - 1);
        support[node] = (setup.stabilizer_clearance_m, p.stabilizer_stiffness_n_per_m);
    }
    let node_y: Vec<f64> = (0..=n).map(|k| k as f64 * h).collect();
    let outside = crate::model::hole::nodes_outside(p, &node_y);
    let cap = p.wall_yield_m;
    let deflection = |w: &[f64], node: usize| -> [f64; 2] {
        if planes == 1 {
            [0.0, w[dof(node, 1)]]
        } else {
            [w[dof(node, 0)], w[dof(node, 1)]]
        }
    };
    // Node k's offset from the hole's centre and its distance; a node on the z axis of a
    // straight hole gets r = |dz| exactly.
    let offset = |w: &[f64], node: usize| {
        let (cx, cz) = centre[node];
        let [x, z] = deflection(w, node);
        let (dx, dz) = (x - cx, z - cz);
        let r = if dx == 0.0 { dz.abs() } else { dx.hypot(dz) };
        (dx, dz, r)
    };
    // The system with the contacts of `state`, each linearised about `at` (None: a fixed
    // direction with k in both planes), solved (None where a free span buckles).
    let system = |state: &[Contact], at: Option<&[f64]>| {
        let mut k = base.clone();
        let mut f = load.clone();
        for node in 1..n {
            let (c, kw) = support[node];
            let (cx, cz) = centre[node];
            // The tangent K_t = k·(a·nnᵀ + b·(I − nnᵀ)) and the force's part g·n that the
            // linearisation leaves on the right-hand side (plus K_t·centre).
            let (nx, nz, radial, tangential, along_n) = match state[node] {
                Contact::Free => continue,
                Contact::Elastic(nx, nz) => {
                    let r = at.map(|w| offset(w, node).2).filter(|&r| r > c);
                    let t = r.map_or(1.0, |r| 1.0 - c / r);
                    (nx, nz, 1.0, t, c)
                }
                Contact::Yielded(nx, nz) => {
                    let r = at.map_or(c + cap, |w| offset(w, node).2);
                    (nx, nz, 0.0, cap / r, -cap)
                }
            };
            let a = kw * radial;
            let b = kw * tangential;
            let kxx = a * nx * nx + b * (1.0 - nx * nx);
            let kzz = a * nz * nz + b * (1.0 - nz * nz);
            let kxz = (a - b) * nx * nz;
            if planes == 1 {
                k.add(dof(node, 1), dof(node, 1), kzz);
                f[dof(node, 1)] += nz * kw * along_n + kzz * cz;
            } else {
                let (ix, iz) = (dof(node, 0), dof(node, 1));
                k.add(ix, ix, kxx);
                k.add(iz, iz, kzz);
                k.add(iz, ix, kxz);
                f[ix] += nx * kw * along_n + kxx * cx + kxz * cz;
                f[iz] += nz * kw * along_n + kxz * cx + kzz * cz;
            }
        }
        k.factor().map(|factor| factor.solve_one(&f))
    };
    // Start on the low wall everywhere (a compressed free rod cannot be factored), then let
    // nodes lift off where the wall would pull. A release that would leave a free span
    // buckled is taken in part: the nodes pulled hardest first, halving until the span holds,
    // so that a compressed rod bows onto the wall between its supports instead. Contacts stay
    // elastic until the states settle; only then may a node yield (as the rod mesh's statics).
    let mut state = vec![Contact::Elastic(0.0, -1.0); n + 1];
    state[..outside.max(1)].fill(Contact::Free);
    state[bit] = Contact::Free;
    let mut w = system(&state, None).ok_or_else(|| buckled(setup))?;
    let mut allow_yield = false;
    let mut converged = false;
    let mut last_turn = f64::INFINITY;
    for _ in 0..CONTACT_ITERATIONS {
        let next: Vec<Contact> = (0..=n)
            .map(|node| {
                if node < outside.max(1) || node == bit {
                    return Contact::Free;
                }
                let (c, _) = support[node];
                let (dx, dz, r) = offset(&w, node);
                let e = r - c;
                let (nx, nz) = (dx / r, dz / r);
                if e <= 0.0 {
                    Contact::Free
                } else if !allow_yield || e <= cap {
                    Contact::Elastic(nx, nz)
                } else {
                    Contact::Yielded(nx, nz)
                }
            })
            .collect();
        // Only a contact's kind and direction matter.
        let same_kinds = (0..=n).all(|node| {
            std::mem::discriminant(&state[node]) == std::mem::discriminant(&next[node])
        });
        let turn = (0..=n)
            .filter_map(
                |node| match (state[node].direction(), next[node].direction()) {
                    (Some((ax, az)), Some((bx, bz))) => Some((ax - bx).abs() + (az - bz).abs()),
                    _ => None,
                },
            )
            .fold(0.0, f64::max);
        let settled = same_kinds
            && (turn <= DIRECTION_TOLERANCE || (turn <= DIRECTION_NOISE && turn > 0.5 * last_turn));
        last_turn = if same_kinds { turn } else { f64::INFINITY };
        if settled {
            if allow_yield {
                converged = true;
                break;
            }
            allow_yield = true;
            continue;
        }
        if let Some(solved) = system(&next, Some(&w)) {
            (state, w) = (next, solved);
            continue;
        }
        // The releases, hardest pulled first; every new contact is kept, the released ones
        // held at their last direction.
        let mut releases: Vec<(usize, f64)> = (1..n)
            .filter(|&node| state[node] != Contact::Free && next[node] == Contact::Free)
            .map(|node| (node, (offset(&w, node).2 - support[node].0).abs()))
            .collect();
        releases.sort_by(|a, b| b.1.total_cmp(&a.1));
        let mut partial = next.clone();
        for &(node, _) in &releases {
            partial[node] = state[node];
        }
        let mut taken = None;
        let mut count = releases.len() / 2;
        while count > 0 {
            let mut trial = partial.clone();
            for &(node, _) in &releases[..count] {
                trial[node] = Contact::Free;
            }
            if let Some(solved) = system(&trial, Some(&w)) {
                taken = Some((trial, solved));
                break;
            }
            count /= 2;
        }
        match taken.or_else(|| system(&partial, Some(&w)).map(|solved| (partial.clone(), solved))) {
            Some((trial, solved)) if trial != state => (state, w) = (trial, solved),
            _ => return Err(buckled(setup)),
        }
    }
    if !converged {
        return Err(Error::invalid(
            "rod",
            "in the hole",
            &format!("the contact iteration did not settle in {CONTACT_ITERATIONS} steps"),
        ));
    }
    let mut contacts = vec![];
    for node in (1..n).rev() {
        let (c, kw) = support[node];
        let (cx, cz) = centre[node];
        let [x, z] = deflection(&w, node);
        let force = match state[node] {
            Contact::Free => continue,
            Contact::Elastic(nx, nz) => Plane {
                x: -kw * (x - cx - nx * c),
                z: -kw * (z - cz - nz * c),
            },
            Contact::Yielded(nx, nz) => Plane {
                x: -nx * kw * cap,
                z: -nz * kw * cap,
            },
        };
        contacts.push(((n - node) as f64 * h, force));
    }
    let plane = |p: usize| -> Vec<f64> {
        if p + planes < 2 {
            return vec![0.0; 2 * n];
        }
        (1..=n)
            .flat_map(|node| [w[dof(node, p)], w[dof(node, p) + 1]])
            .collect()
    };
    Ok(InHole {
        element_m: h,
        elements: n,
        x: plane(0),
        z: plane(1),
        contacts,
        bit_centre: centre[bit],
    })
}

/// The centroid of the first contact zone's reaction above `carried` (the weight one node
/// carries where the rod lies on the wall), over the nodes from the first contact until the
/// reaction, past its peak, falls back to `carried`.
fn tangency(contacts: &[ContactForce], carried: f64, h: f64) -> Option<f64> {
    let first = contacts.first()?.from_bit_m;
    let (mut moment, mut total, mut peaked) = (0.0, 0.0, false);
    let mut last = first;
    for c in contacts {
        let (s, f) = (c.from_bit_m, c.force_z_n);
        // The zone is contiguous: a gap in the contacts ends it.
        if s - last > 1.5 * h {
            break;
        }
        last = s;
        let excess = f.abs() - carried;
        if excess <= 0.0 {
            if peaked {
                break;
            }
            continue;
        }
        peaked = true;
        moment += s * excess;
        total += excess;
    }
    (total > 0.0).then(|| moment / total).or(Some(first))
}

fn buckled(setup: &BhaSetup) -> Error {
    Error::invalid(
        "weight_on_bit_n",
        setup.weight_on_bit_n,
        "the axial load buckles a free span of the rod, which no wall contact holds (lower it, or fit stabilizers closer)",
    )
}
