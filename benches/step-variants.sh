#!/usr/bin/env bash
# What a switch of the model costs the step (docs/PERFORMANCE.md): `auger bench` on the same rod
# and instances (40 cells, 10⁴ instances, 200 steps), alternating the build before (optional)
# and this build under each named set of flags, for ROUNDS rounds, so that the rows share the
# machine's state. Prints instance-steps/s, counted bytes and FLOPs per instance-step per row.
#
#     benches/step-variants.sh [--backend cpu|gpu] [--before BINARY] NAME=FLAGS...
#
# e.g. benches/step-variants.sh rate="--bit-law rate" depth_of_cut="--bit-law depth_of_cut"
set -euo pipefail
backend=cpu
before=
while [[ "${1:-}" == --* ]]; do
    case $1 in
        --backend) backend=$2; shift 2 ;;
        --before) before=$2; shift 2 ;;
        *) echo "unknown option $1" >&2; exit 2 ;;
    esac
done
rounds=${ROUNDS:-3}
cd "$(dirname "$0")/.."
cargo build --release --quiet
after=target/release/auger
row() {
    local who=$1 exe=$2
    shift 2
    # shellcheck disable=SC2068 # the flags split into words on purpose
    "$exe" bench --backends "$backend" --instances 10000 --cells 40 --steps 200 --json $@ |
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
    for variant in "$@"; do
        row "${variant%%=*}" "$after" ${variant#*=}
    done
done
