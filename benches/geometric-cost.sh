#!/usr/bin/env bash
# What the axial load's geometric stiffness costs the step (docs/PERFORMANCE.md): the build
# before (BEFORE, optional), this build with the term off, and with it on.
#
#     benches/geometric-cost.sh [--backend cpu|gpu] [BEFORE_BINARY]
set -euo pipefail
args=()
if [[ "${1:-}" == "--backend" ]]; then
    args+=(--backend "$2")
    shift 2
fi
if [[ -n "${1:-}" ]]; then args+=(--before "$1"); fi
exec "$(dirname "$0")/step-variants.sh" "${args[@]}" off= on=--geometric-stiffness
