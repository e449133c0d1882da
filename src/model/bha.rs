//! The bottom-hole-assembly (BHA) statics drilling engineers run: the rod at rest in a straight
//! hole under its weight and the axial load, on a fine mesh of its own, with the wall as a
//! one-sided spring at every mesh node (so the tangency point is found to the mesh size), the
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

#[derive(Clone, Copy, PartialEq)]
enum Contact {
    Free,
    Low,
    High,
}

/// The equilibrium of rod `p` (its EI, weight, clearance, wall and stabilizer stiffness,
/// incline) with `setup`, by active-set iteration over the nodes' contacts (low wall, free,
/// high wall). Refused where the compression buckles a free span (no positive-definite
/// equilibrium).
pub fn solve(p: &Params, setup: &BhaSetup) -> Result<BhaResult> {
    p.validate()?;
    setup.validate(p)?;
    let elements = (p.length_m / setup.element_m).round().max(4.0) as usize;
    let h = p.length_m / elements as f64;
    // Node k at y = k·h; node 0 is the clamped chuck (eliminated): DOFs (w, ψ) of nodes 1..=n.
    let n = elements;
    let dof = |node: usize| 2 * (node - 1);
    let ei = p.bending_stiffness_n_m2();
    let beta = p.incline_deg.to_radians();
    let q = p.mass_per_m() * p.gravity_m_s2 * beta.cos();
    let along = p.mass_per_m() * p.gravity_m_s2 * beta.sin();
    let mut base = BandedMatrix::zeros(2 * n, 3);
    for e in 1..=n {
        let ke = beam_element(ei, h);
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
        for a in 0..4 {
            for b in 0..=a {
                let (na, nb) = (e - 1 + a / 2, e - 1 + b / 2);
                if na == 0 || nb == 0 {
                    continue;
                }
                base.add(dof(na) + a % 2, dof(nb) + b % 2, ke[a][b] - kg[a][b]);
            }
        }
    }
    let bit = n;
    base.add(dof(bit), dof(bit), p.face_lateral_stiffness_n_per_m);
    base.add(
        dof(bit) + 1,
        dof(bit) + 1,
        p.bit_rotational_stiffness_n_m_per_rad,
    );
    // Gravity, lumped: q·h on interior nodes, half at the bit.
    let mut load = vec![0.0; 2 * n];
    for node in 1..=n {
        load[dof(node)] = -q * if node == bit { 0.5 * h } else { h };
    }
    // Each node's contact: a stabilizer where one sits (the node nearest it), else the wall
    // (its stiffness per metre of rod, from the model's per-node stiffness over its cell).
    let wall_per_m = p.wall_stiffness_n_per_m() / p.cell_length_m();
    let mut support: Vec<(f64, f64)> = (0..=n).map(|_| (p.clearance_m, wall_per_m * h)).collect();
    for &s in &setup.stabilizers_from_bit_m {
        let node = ((p.length_m - s) / h).round() as usize;
        let node = node.clamp(1, n - 1);
        support[node] = (setup.stabilizer_clearance_m, p.stabilizer_stiffness_n_per_m);
    }
    // The system with the contacts of `state`: its factor (None where a free span buckles)
    // and load.
    let system = |state: &[Contact]| {
        let mut k = base.clone();
        let mut f = load.clone();
        for node in 1..n {
            let (c, kw) = support[node];
            match state[node] {
                Contact::Free => {}
                Contact::Low => {
                    k.add(dof(node), dof(node), kw);
                    f[dof(node)] -= kw * c;
                }
                Contact::High => {
                    k.add(dof(node), dof(node), kw);
                    f[dof(node)] += kw * c;
                }
            }
        }
        k.factor().map(|factor| factor.solve_one(&f))
    };
    // Start on the low wall everywhere (a compressed free rod cannot be factored), then let
    // nodes lift off where the wall would pull. A release that would leave a free span
    // buckled is taken in part: the nodes pulled hardest first, halving until the span holds,
    // so that a compressed rod bows onto the wall between its supports instead.
    let mut state = vec![Contact::Low; n + 1];
    state[bit] = Contact::Free;
    let mut w = system(&state).ok_or_else(|| buckled(setup))?;
    let mut converged = false;
    for _ in 0..2000 {
        let next: Vec<Contact> = (0..=n)
            .map(|node| {
                if node == 0 || node == bit {
                    return Contact::Free;
                }
                let (c, _) = support[node];
                let z = w[dof(node)];
                if z < -c {
                    Contact::Low
                } else if z > c {
                    Contact::High
                } else {
                    Contact::Free
                }
            })
            .collect();
        if next == state {
            converged = true;
            break;
        }
        if let Some(solved) = system(&next) {
            (state, w) = (next, solved);
            continue;
        }
        // The releases, hardest pulled first; every new contact is kept.
        let mut releases: Vec<(usize, f64)> = (1..n)
            .filter(|&node| state[node] != Contact::Free && next[node] == Contact::Free)
            .map(|node| (node, (w[dof(node)].abs() - support[node].0).abs()))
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
            if let Some(solved) = system(&trial) {
                taken = Some((trial, solved));
                break;
            }
            count /= 2;
        }
        match taken.or_else(|| system(&partial).map(|solved| (partial.clone(), solved))) {
            Some((trial, solved)) if trial != state => (state, w) = (trial, solved),
            _ => return Err(buckled(setup)),
        }
    }
    if !converged {
        return Err(Error::invalid(
            "rod",
            "in the hole",
            "the contact iteration did not settle in 2000 steps",
        ));
    }
    let mut contacts = vec![];
    for node in (1..n).rev() {
        let (c, kw) = support[node];
        let z = w[dof(node)];
        let force = match state[node] {
            Contact::Free => continue,
            Contact::Low => -kw * (z + c),
            Contact::High => -kw * (z - c),
        };
        contacts.push(ContactForce {
            from_bit_m: (n - node) as f64 * h,
            force_z_n: force,
        });
    }
    let tangency = tangency(&contacts, q * h, h);
    let w_bit = w[dof(bit)];
    Ok(BhaResult {
        // The face holds the bit at the centre with its spring: the rock pushes the bit by
        // −k·w, so the bit pushes the rock by k·w.
        bit_side_force_n: Plane {
            x: 0.0,
            z: p.face_lateral_stiffness_n_per_m * w_bit,
        },
        bit_tilt_rad: Plane {
            x: 0.0,
            z: w[dof(bit) + 1],
        },
        first_contact_from_bit_m: contacts.first().map(|c| c.from_bit_m),
        tangency_from_bit_m: tangency,
        axial_load_at_bit_n: setup.weight_on_bit_n,
        contacts,
        bending_stiffness_n_m2: ei,
        weight_per_m_n: q,
        elements: n,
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
