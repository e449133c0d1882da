#!/usr/bin/env bash
# What each bit–coal law costs the step (docs/PERFORMANCE.md): this build (and the build before,
# with --before) under `rate`, `prescribed` and `depth_of_cut`, in alternating rounds.
#
#     benches/bit-law-cost.sh [--backend cpu|gpu] [--before BINARY]
exec "$(dirname "$0")/step-variants.sh" "$@" rate="--bit-law rate" \
    prescribed="--bit-law prescribed" depth_of_cut="--bit-law depth_of_cut"
