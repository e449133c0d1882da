#!/bin/bash
# The drill-ahead sensitivities docs/VALIDATION.md quotes, from one calibration (the full
# `auger calibrate`, as `auger reproduce` fits it): steps per section, the run length, the rod's
# diameter (Table 2's 480 mm) and the stabilizers' size; then benches/drill_stats.py on the
# spacing trade-off's holes.
#   benches/drill-sensitivity.sh            (about 2 minutes on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --bin auger >/dev/null 2>&1
B=$PWD/target/release/auger
M=$(mktemp -d); trap 'rm -rf "$M"' EXIT
"$B" calibrate --backend cpu --out "$M/cal.json" >/dev/null 2>&1
drill() { # label, then drill-ahead flags: prints the 4 m row against none
  "$B" drill-ahead --backend cpu --calibration "$M/cal.json" --out "$M/d" "${@:2}" 2>/dev/null |
    awk -v l="$1" '/^No stabilizers/ {n=$3} /^\| 4 \|/ {print l ": none " n " m; every 4 m: " $0}'
}
for s in 3 6 12 24; do drill "steps per section $s" --spacings 4 --holes 8 --steps-per-section "$s"; done
drill "runs of 2 s" --spacings 4 --holes 16
drill "runs of 4 s" --spacings 4 --holes 16 --duration 4
drill "480 mm rod" --spacings 4 --holes 8 --set rod_diameter_m=0.48 --set clearance_m=0.035
for o in 0.025 0.06 0.09; do
  drill "stabilizer oversize $o m" --spacings 4 --holes 8 --set stabilizer_oversize_m="$o"
done
"$B" drill-ahead --backend cpu --calibration "$M/cal.json" --out "$M/d" --spacings 4,6,8 --holes 16 >/dev/null 2>&1
python3 benches/drill_stats.py "$M/d/drill.json"
