#!/usr/bin/env bash
# What a user waits for: the wall time and peak resident set of `auger reproduce` and of
# `auger sweep sweeps/sensitivity.toml`, for the build before (optional) and this build, the
# two alternated in each round so that they share the machine's state, then the speed-up.
#
#     benches/wall-time.sh [--before BINARY] [--backend cpu|gpu] [--rounds N]
set -euo pipefail
before=
backend=cpu
rounds=1
while [[ "${1:-}" == --* ]]; do
    case $1 in
        --before) before=$2; shift 2 ;;
        --backend) backend=$2; shift 2 ;;
        --rounds) rounds=$2; shift 2 ;;
        *) echo "unknown option $1" >&2; exit 2 ;;
    esac
done
cd "$(dirname "$0")/.."
cargo build --release --quiet
after=target/release/auger
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
grep -m1 "model name" /proc/cpuinfo || true
# One timed run: prints "seconds peak_kB".
timed() {
    local out=$1
    shift
    rm -rf "$out"
    /usr/bin/time -f "%e %M" -o "$scratch/time" "$@" --backend "$backend" --out "$out" \
        >/dev/null 2>"$scratch/stderr" || { cat "$scratch/stderr" >&2; exit 1; }
    cat "$scratch/time"
}
declare -A total
for round in $(seq "$rounds"); do
    for who in before after; do
        exe=$after
        if [[ $who == before ]]; then
            [[ -n "$before" ]] || continue
            exe=$before
        fi
        for job in reproduce sensitivity; do
            if [[ $job == reproduce ]]; then
                read -r s kb < <(timed "$scratch/$job" "$exe" reproduce --progress none)
            else
                read -r s kb < <(timed "$scratch/$job" "$exe" sweep sweeps/sensitivity.toml)
            fi
            printf 'round %d  %-6s %-11s %7.1f s  %7.1f MB peak RSS\n' "$round" "$who" "$job" "$s" "$(awk "BEGIN{print $kb / 1024}")"
            total[$who.$job]=$(awk "BEGIN{print ${total[$who.$job]:-0} + $s}")
        done
    done
done
if [[ -n "$before" ]]; then
    for job in reproduce sensitivity; do
        printf '%-11s speed-up (before / after, %d rounds): %.2f\n' "$job" "$rounds" \
            "$(awk "BEGIN{print ${total[before.$job]} / ${total[after.$job]}}")"
    done
fi
