#!/usr/bin/env bash
# What the implicit friction and the compensated accumulators cost the step
# (docs/PERFORMANCE.md): `auger bench` on the same rod and instances, alternating the build
# before (BEFORE, optional), this build with the explicit friction, and with the implicit one
# (the default), for ROUNDS rounds, so that the rows share the machine's state. Prints
# instance-steps/s, counted bytes and FLOPs per instance-step per row.
#
#     benches/friction-cost.sh [--backend cpu|gpu] [BEFORE_BINARY]
#
# e.g. build the commit before the change into /tmp/before and pass /tmp/before/auger.
set -euo pipefail
backend=cpu
if [[ "${1:-}" == "--backend" ]]; then
    backend=$2
    shift 2
fi
before=${1:-}
rounds=${ROUNDS:-3}
cd "$(dirname "$0")/.."
cargo build --release --quiet
after=target/release/auger
row() {
    local who=$1 exe=$2
    shift 2
    "$exe" bench --backends "$backend" --instances 10000 --cells 40 --steps 200 --json "$@" |
        python3 -c "
import json, sys
r = [x for x in json.load(sys.stdin)['rows'] if x['backend'] == '$backend'][0]
print('%-9s %s  %.3e instance-steps/s  %6.0f B/instance-step  %d FLOP/instance-step  %s' % (
    '$who', '$backend', r['instance_steps_per_s'], r['bytes_per_instance_step'],
    r['flops_per_instance_step'], r['device']))"
}
grep -m1 "model name" /proc/cpuinfo || true
for round in $(seq "$rounds"); do
    echo "round $round"
    if [[ -n "$before" ]]; then row before "$before"; fi
    row explicit "$after" --explicit-friction
    row implicit "$after"
done
