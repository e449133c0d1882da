#!/usr/bin/env bash
# The device protocol: on a machine with a GPU, build the release binary, print the adapter,
# and measure both backends on the same instances in one run, into one JSON file, so that
# every GPU number sits beside the CPU's of the same run and names its card.
#   benches/gpu-bench.sh [OUT.json]     (default: gpu-bench.json)
# Needs a Vulkan (or Metal/DX12) driver; on Debian without a GPU vendor driver:
#   apt-get install -y mesa-vulkan-drivers   (software rendering: not a GPU measurement)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-gpu-bench.json}"
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
cargo build --release --quiet
./target/release/auger info
./target/release/auger bench --instances 10000 100000 1000000 --cells 40 --steps 200 \
  --backends cpu,gpu --json > "$out"
echo "wrote $out"
