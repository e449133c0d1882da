//! The generator against Random123's published known-answer vectors for Philox4x32-10.

use auger::low_level::rng::{block, normal_f32, philox4x32_10, unit};

#[test]
fn philox_matches_random123_known_answers() {
    assert_eq!(
        philox4x32_10([0; 4], [0; 2]),
        [0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8]
    );
    assert_eq!(
        philox4x32_10([u32::MAX; 4], [u32::MAX; 2]),
        [0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd]
    );
    assert_eq!(
        philox4x32_10(
            [0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344],
            [0xa4093822, 0x299f31d0]
        ),
        [0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1]
    );
}

#[test]
fn uniforms_and_normals_have_the_right_moments() {
    let n = 200_000u32;
    let (mut su, mut sn, mut sn2) = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..n {
        let w = block(42, i, 7, 0);
        su += unit(w[2]) as f64;
        let z = normal_f32(w[0], w[1]) as f64;
        sn += z;
        sn2 += z * z;
    }
    let nf = n as f64;
    // 5-sigma bounds on the sample means.
    assert!((su / nf - 0.5).abs() < 5.0 * (1.0 / 12.0f64 / nf).sqrt());
    assert!((sn / nf).abs() < 5.0 / nf.sqrt());
    assert!((sn2 / nf - 1.0).abs() < 5.0 * (2.0 / nf).sqrt());
}
