#!/bin/bash
# Peak memory, speed and wall time of streamed sweeps at 10^4, 10^5 and 10^6 rods, of 16 shards
# of the 10^6 sweep and of their merge, with /usr/bin/time -v; then checks that the merge equals
# the single run byte for byte. Optionally a second binary (the build to compare against) runs
# the 10^4 and 10^5 sweeps alternately with this one.
#   benches/sweep-memory.sh [OTHER_AUGER]        (about 6 minutes on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --bin auger >/dev/null 2>&1
B=$PWD/target/release/auger; OTHER=${1:-}
M=$(mktemp -d); trap 'rm -rf "$M"' EXIT
# The smoke sweep's columns at 300 steps per rod (4 grid points, Latin hypercube).
sed 's/duration_s = 1.5/duration_s = 0.06/; s/settle_s = 0.5/settle_s = 0.02/' sweeps/smoke.toml >"$M/rods.toml"
run() { # tag binary args...
  local tag=$1; shift; local bin=$1; shift
  /usr/bin/time -v "$bin" "$@" >"$M/$tag.out" 2>"$M/$tag.err" || { cat "$M/$tag.err"; exit 1; }
  printf '%-10s peak %6d KB  %s  wall %s\n' "$tag" \
    "$(awk '/Maximum resident/ {print $6}' "$M/$tag.err")" \
    "$(grep -o '[0-9.e+]* instance-steps/s' "$M/$tag.err" | head -1)" \
    "$(awk '/Elapsed \(wall/ {print $8}' "$M/$tag.err")"
}
for n in 2500 25000; do
  [[ -n $OTHER ]] && run "other-$n" "$OTHER" sweep "$M/rods.toml" --backend cpu --instances $n --out "$M/other-$n"
  run "new-$n" "$B" sweep "$M/rods.toml" --backend cpu --instances $n --out "$M/new-$n"
done
run new-250000 "$B" sweep "$M/rods.toml" --backend cpu --instances 250000 --out "$M/whole"
ls -l "$M/whole/instances.parquet"
for i in $(seq 0 15); do
  run "shard-$i" "$B" sweep "$M/rods.toml" --backend cpu --instances 250000 --shard "$i/16" --out "$M/shards/shard-$i"
done
run merge "$B" merge $(for i in $(seq 0 15); do echo "$M/shards/shard-$i"; done) --out "$M/merged"
for f in results.json instances.parquet manifest.json; do
  cmp "$M/whole/$f" "$M/merged/$f" && echo "merged $f: identical to the single run's"
done
