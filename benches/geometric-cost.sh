#!/usr/bin/env bash
# What the axial load's geometric stiffness costs the step (docs/PERFORMANCE.md): the build
# before (--before, optional), this build with the term off, and with it on.
#
#     benches/geometric-cost.sh [--backend cpu|gpu] [--before BINARY]
exec "$(dirname "$0")/step-variants.sh" "$@" off="--geometric-stiffness false" on=
