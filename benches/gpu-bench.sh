#!/usr/bin/env bash
# The device protocol: on a machine with a GPU, build the release binary, print the adapter,
# tune the step kernel (every workgroup size the adapter allows times adaptive and fixed steps
# per dispatch, on the largest size), then measure both backends on the same instances at the
# best configuration, all in one run and one JSON file: every GPU number sits beside the CPU's
# of the same run and names its card, and the file's `tuning` (every row and the best) is what
# `AUGER_GPU_TUNING=FILE` makes the engine use afterwards.
#   benches/gpu-bench.sh [OUT.json] [--small]   (default: gpu-bench.json)
# --small: a few hundred instances of a short rod, for CI on lavapipe (a check that the sweep
# runs and writes its best, not a measurement).
# Needs a Vulkan (or Metal/DX12) driver; on Debian without a GPU vendor driver:
#   apt-get install -y mesa-vulkan-drivers   (software rendering: not a GPU measurement)
set -euo pipefail
cd "$(dirname "$0")/.."
out=gpu-bench.json
size=(--instances 10000 100000 1000000 --cells 40 --steps 200)
for arg in "$@"; do
    case $arg in
        --small) size=(--instances 256 --cells 10 --steps 20) ;;
        -*) echo "unknown option $arg" >&2; exit 2 ;;
        *) out=$arg ;;
    esac
done
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
cargo build --release --quiet
./target/release/auger info
# A tuning file from an earlier run must not steer the sweep's own baseline.
AUGER_GPU_TUNING= ./target/release/auger bench "${size[@]}" --backends cpu,gpu --tune --json > "$out.partial"
mv "$out.partial" "$out"
python3 - "$out" <<'EOF'
import json, sys
t = json.load(open(sys.argv[1]))["tuning"]
b = t["best"]
print("tuned on %s: %d configurations, best workgroup %d, %s steps per dispatch" % (
    t["device"], len(t["rows"]), b["workgroup_size"], b["steps_per_dispatch"] or "adaptive"))
EOF
echo "wrote $out (use it: AUGER_GPU_TUNING=$out auger ...)"
