#!/bin/bash
# Peak memory, speed and wall time of streamed sweeps at 10^4, 10^5 and 10^6 rods, of 16 shards
# of the 10^6 sweep and of their merge, of a Monte Carlo sweep at 10^4 and 10^6 rods, with /usr/bin/time -v; then checks that the merge equals
# the single run byte for byte. Optionally a second binary (the build to compare against) runs
# the 10^4 and 10^5 sweeps alternately with this one.
#   benches/sweep-memory.sh [OTHER_AUGER]        (about 8 minutes on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --bin auger >/dev/null 2>&1
B=$PWD/target/release/auger; OTHER=${1:-}
M=$(mktemp -d); trap 'rm -rf "$M"' EXIT
# The smoke sweep's columns at 300 steps per rod (4 grid points, Latin hypercube).
sed 's/duration_s = 1.5/duration_s = 0.06/; s/settle_s = 0.5/settle_s = 0.02/' sweeps/smoke.toml >"$M/rods.toml"
# The same with Monte Carlo draws: 2 hardness levels, a uniform clearance, 100 steps per rod.
cat >"$M/mc.toml" <<'TOML'
[sweep]
instances = 1000
seed = 2
[overrides]
duration_s = 0.02
settle_s = 0.01
[random.clearance_m]
dist = "uniform"
low = 0.045
high = 0.055
[grid]
hardness_f = [4.65, 2.7]
TOML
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
# The merge of 16 shards totalling 10^4 rods, against which the 10^6 merge is compared.
for i in $(seq 0 15); do
  "$B" sweep "$M/rods.toml" --backend cpu --instances 2500 --shard "$i/16" --out "$M/small/shard-$i" >/dev/null 2>&1
done
run merge-1e4 "$B" merge $(for i in $(seq 0 15); do echo "$M/small/shard-$i"; done) --out "$M/small-merged"
run mc-5000 "$B" sweep "$M/mc.toml" --backend cpu --instances 5000 --out "$M/mc-5000"
run mc-500000 "$B" sweep "$M/mc.toml" --backend cpu --instances 500000 --out "$M/mc-500000"
for f in results.json instances.parquet manifest.json; do
  cmp "$M/whole/$f" "$M/merged/$f" && echo "merged $f: identical to the single run's"
done
