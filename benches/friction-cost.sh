#!/usr/bin/env bash
# What the implicit friction and the compensated accumulators cost the step
# (docs/PERFORMANCE.md): the build before (--before, optional), this build with the explicit
# friction, and with the implicit one (the default).
#
#     benches/friction-cost.sh [--backend cpu|gpu] [--before BINARY]
exec "$(dirname "$0")/step-variants.sh" "$@" explicit=--explicit-friction implicit=
