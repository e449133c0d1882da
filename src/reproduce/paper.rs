//! The paper's numbers that the model can speak to (docs/MODEL.md, "The paper's results").

/// §3's hardness levels and their peak axial vibration velocities (Figs. 8, 10, 12), mm/s.
pub const HARDNESS: [f64; 3] = [4.65, 3.7, 2.7];
pub const PEAK_AXIAL_VELOCITY_MM_S: [f64; 3] = [6.474, 5.243, 3.785];
/// §3's recommended stabilizer spacing per hardness (m).
pub const RECOMMENDED_SPACING_M: [f64; 3] = [4.0, 8.0, 12.0];
/// §3's hole: 40 m deep for the 48.2 m rod, so its first 8.2 m from the drive stand outside.
pub const HOLE_DEPTH_M: f64 = 40.0;

/// §4's field experiment: f = 2.5 on an 8° seam, stabilizers every 4, 6, 8 m and none.
pub const FIELD_HARDNESS: f64 = 2.5;
pub const FIELD_SECTION_M: f64 = 1.5;
pub const FIELD_SPACINGS_M: [Option<f64>; 4] = [Some(4.0), Some(6.0), Some(8.0), None];
/// Table 3: drilling depth (m) and drilling-pressure increment (MPa) per group.
pub const FIELD_DEPTH_M: [f64; 4] = [37.5, 34.5, 30.0, 27.0];
pub const FIELD_INCREMENT_MPA: [f64; 4] = [2.5, 4.0, 5.0, 7.0];
/// The headline ratios: depth with stabilizers (every 4 m) over depth without, and the pressure
/// increment's reduction.
pub const FIELD_DEPTH_RATIO: f64 = 1.39;
pub const FIELD_INCREMENT_REDUCTION: f64 = 2.0 / 3.0;
