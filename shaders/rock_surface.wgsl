// The rock surface the bit's cutters leave (the `depth_of_cut` law): twin of
// src/model/rock_surface.rs, function for function and operation for operation. The bit's axial
// position is y = δ·T + λ·p₀ + w (T whole turns, p₀ ∈ [0, B) its angle in bins, λ = δ/B, w its
// offset from the helix); bin b keeps E_b = λ·p₀ + w and T_b at the last cutting crossing of its
// centre, so a cutter there now cuts δ·(T − T_b) + (λ·p₀ + w) − E_b.

struct BitPosition {
    turn: f32,
    angle: f32,
    level: f32,
    // The angle's change since the last step, in bins (the turn's wrap taken out).
    advance: f32,
    // The last step's level in this step's turn.
    last_level: f32,
}

struct CutterSpot {
    first: u32,
    second: u32,
    weight: f32,
    // The cutter's angle less ½ (bin centres at whole values) and its floor.
    centred: f32,
    floor_centred: f32,
}

fn wrap_bins(x: f32) -> f32 {
    return x - floor(x * cfg.inv_bins) * f32(cfg.profile_bins);
}

// The bit's turn, angle and level are the rows rock_bit .. + 3.
fn advance_bit(theta: f32, w: f32) -> BitPosition {
    let bins = f32(cfg.profile_bins);
    let half_bins = 0.5 * bins;
    let angle = wrap_bins(theta * cfg.bins_per_rad);
    var advance = angle - state[at(cfg.rock_bit + 1u)];
    var turn = state[at(cfg.rock_bit)];
    var last_level = state[at(cfg.rock_bit + 2u)];
    if advance < -half_bins {
        turn = turn + 1.0;
        advance = advance + bins;
        last_level = last_level - cfg.advance_per_turn;
    } else if advance > half_bins {
        turn = turn - 1.0;
        advance = advance - bins;
        last_level = last_level + cfg.advance_per_turn;
    }
    let level = cfg.feed_per_bin * angle + w;
    state[at(cfg.rock_bit)] = turn;
    state[at(cfg.rock_bit + 1u)] = angle;
    state[at(cfg.rock_bit + 2u)] = level;
    return BitPosition(turn, angle, level, advance, last_level);
}

// The bin index of a whole-valued `x` in -1..=B, wrapped into 0..B.
fn bin_of(x: f32) -> u32 {
    let bins = i32(cfg.profile_bins);
    var b = i32(x) % bins;
    if b < 0 {
        b = b + bins;
    }
    return u32(b);
}

fn cutter_spot(bit: BitPosition, offset: f32) -> CutterSpot {
    let at = wrap_bins(bit.angle + offset);
    let centred = at - 0.5;
    let fl = floor(centred);
    let first = bin_of(fl);
    return CutterSpot(first, (first + 1u) % cfg.profile_bins, centred - fl, centred, fl);
}

fn rock_row(base: u32, bin: u32) -> u32 {
    return at(base + bin);
}

fn depth_at(bit: BitPosition, spot: CutterSpot) -> f32 {
    let e0 = state[rock_row(cfg.rock_surface, spot.first)];
    let t0 = state[rock_row(cfg.rock_turns, spot.first)];
    let e1 = state[rock_row(cfg.rock_surface, spot.second)];
    let t1 = state[rock_row(cfg.rock_turns, spot.second)];
    let d0 = cfg.advance_per_turn * (bit.turn - t0) + bit.level - e0;
    let d1 = cfg.advance_per_turn * (bit.turn - t1) + bit.level - e1;
    return d0 + spot.weight * (d1 - d0);
}

// At a crossing of a bin's centre this step (rock_surface.rs `crossing` and `settle`): the
// pick's pending crossing is written, and this one (the level interpolated in time to the
// crossing) becomes pending where the pick cuts. Pick j's pending crossing is the rows
// rock_bit + 3 + 3j .. + 3: [bin (−1: none), E, T].
fn settle_crossing(bit: BitPosition, spot: CutterSpot, j: u32, cutting: bool) {
    let before = floor(spot.centred - bit.advance);
    if before == spot.floor_centred {
        return;
    }
    var centre = spot.floor_centred + 1.0;
    if bit.advance > 0.0 {
        centre = spot.floor_centred;
    }
    let since = (spot.centred - centre) / bit.advance;
    let pending = cfg.rock_bit + 3u + 3u * j;
    let bin = state[at(pending)];
    if bin >= 0.0 {
        state[rock_row(cfg.rock_surface, u32(bin))] = state[at(pending + 1u)];
        state[rock_row(cfg.rock_turns, u32(bin))] = state[at(pending + 2u)];
    }
    if cutting {
        state[at(pending)] = f32(bin_of(centre));
        state[at(pending + 1u)] = bit.level - (bit.level - bit.last_level) * since;
        state[at(pending + 2u)] = bit.turn;
    } else {
        state[at(pending)] = -1.0;
        state[at(pending + 1u)] = 0.0;
        state[at(pending + 2u)] = 0.0;
    }
}
