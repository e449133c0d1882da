#!/usr/bin/env bash
# Whether a change to the CPU step kept its bits (docs/PERFORMANCE.md): the same runs with the
# build before and this build, and the digests of what they wrote compared. The runs cover one
# lane (`simulate`: Houbolt with and without stabilizers, Newmark, a bit that leaves the face)
# and full blocks of lanes (`sweeps/smoke.toml`, 32 rods). JSON is compared without its timing
# fields; the time series and the Parquet file byte for byte. Exits 1 where any output differs.
#
#     benches/same-bits.sh --before BINARY
set -euo pipefail
before=
while [[ "${1:-}" == --* ]]; do
    case $1 in
        --before) before=$2; shift 2 ;;
        *) echo "unknown option $1" >&2; exit 2 ;;
    esac
done
[[ -n "$before" ]] || { echo "usage: benches/same-bits.sh --before BINARY" >&2; exit 2; }
[[ -x "$before" ]] || { echo "--before $before: not an executable" >&2; exit 2; }
cd "$(dirname "$0")/.."
cargo build --release --quiet
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
runs() {
    local exe=$1 out=$2
    mkdir -p "$out"
    "$exe" simulate --backend cpu --hardness 4.65 --duration 2 --seed 28 --out "$out/none" >/dev/null 2>&1
    "$exe" simulate --backend cpu --hardness 3.7 --spacing 4 --duration 2 --seed 3 --out "$out/every4" >/dev/null 2>&1
    "$exe" simulate --backend cpu --hardness 2.7 --duration 2 --seed 5 --set integrator=newmark \
        --out "$out/newmark" >/dev/null 2>&1
    "$exe" simulate --backend cpu --hardness 4.65 --duration 2 --seed 9 --set perturbation_std=3 \
        --out "$out/bouncing" >/dev/null 2>&1
    "$exe" sweep sweeps/smoke.toml --backend cpu --out "$out/smoke" >/dev/null 2>&1
    (
        cd "$out"
        for f in none/summary.json every4/summary.json newmark/summary.json bouncing/summary.json \
            smoke/results.json; do
            python3 - "$f" <<'PY'
import hashlib, json, sys
def strip(o):
    if isinstance(o, dict):
        return {k: strip(v) for k, v in o.items()
                if not any(w in k for w in ("wall", "elapsed", "created", "date", "host"))}
    if isinstance(o, list):
        return [strip(v) for v in o]
    return o
path = sys.argv[1]
print(hashlib.md5(json.dumps(strip(json.load(open(path))), sort_keys=True).encode()).hexdigest(), path)
PY
        done
        md5sum none/timeseries.csv every4/timeseries.csv newmark/timeseries.csv \
            bouncing/timeseries.csv smoke/instances.parquet
    )
}
runs "$before" "$scratch/before" >"$scratch/before.md5"
runs target/release/auger "$scratch/after" >"$scratch/after.md5"
if diff "$scratch/before.md5" "$scratch/after.md5"; then
    echo "same bits: $(wc -l <"$scratch/after.md5") outputs"
else
    echo "the outputs above differ" >&2
    exit 1
fi
