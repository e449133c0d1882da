#!/usr/bin/env bash
# What the implicit friction and the compensated accumulators cost the step
# (docs/PERFORMANCE.md): the build before (BEFORE, optional), this build with the explicit
# friction, and with the implicit one (the default).
#
#     benches/friction-cost.sh [--backend cpu|gpu] [BEFORE_BINARY]
set -euo pipefail
args=()
if [[ "${1:-}" == "--backend" ]]; then
    args+=(--backend "$2")
    shift 2
fi
if [[ -n "${1:-}" ]]; then args+=(--before "$1"); fi
exec "$(dirname "$0")/step-variants.sh" "${args[@]}" explicit=--explicit-friction implicit=
