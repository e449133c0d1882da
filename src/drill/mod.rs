//! The drill-ahead model (§4 predicted): rods of growing length drilled section by section, each
//! section's rod simulated in the hole drilled so far, whose bit then steers the next section.
//!
//! Per section, for every hole still in the seam (all of a study's groups in one engine call):
//! 1. The rod of the hole's current depth L, its stabilizers every s metres back from the bit
//!    (they are fitted to the rods as the string is made up, so they travel with the bit), the
//!    coal's hardness where the bit is (a random field along the hole), and the hole's
//!    centreline as its wall (`HoleShape`): static equilibrium and a vibration run.
//! 2. The section is drilled in steps (`steps_per_section`): at each the rod, grown to the
//!    bit, is solved statically in the hole so far; the bit's side force on the face (the face
//!    spring times the bit's offset from the hole's centre) and its tilt from the hole's axis,
//!    each static plus the section's vibration mean, give the step's curvature in each plane
//!    (`SteeringLaw`). The steps are short against the bit's length, over which the hole
//!    answers the bit, so the rod's feedback is followed, not overshot.
//! 3. Drilling stops where the hole leaves the seam: its deviation across the seam (which dips
//!    8° across the hole) reaches the seam's clearance around the bit, (t − D)/2 for a seam of
//!    thickness t drawn per hole. The feed force then is the bit's weight plus the wall's
//!    axial friction along the rod (the run's mean), which the drilling pressure reads.

pub(crate) mod config;
pub mod economy;
pub mod holes;
pub mod path;
pub(crate) mod run;
pub mod steering;

pub use config::{DrillAhead, HardnessField, HoleCourse, Seam, STUDY_PARAMETERS};
pub use holes::{DrillGroup, DrilledHole, Section, Stop};
