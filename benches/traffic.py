"""The CPU step's storage traffic per instance-step, measured: runs examples/traffic.rs under
valgrind's DHAT at two step counts and divides the difference in bytes read and written, per
kind of heap block, by the instance-steps between them (so setup and the final read-out drop
out). Blocks allocated in Batch::new are the batch's state and scratch (per instance); blocks
allocated in Tables::new are the rod's tables (shared by every instance of a batch).

    python3 benches/traffic.py [--lanes 128] [--cells 40 ...] [--steps 20 60] [--lines]
prints one JSON object per cell count. With --lines it builds with line tables (into
target/traffic-lines) and also gives, for the blocks with the most bytes, the line of the
src/backend/cpu/batch/ allocation that made them and its share of all bytes. Needs valgrind
(apt-get install valgrind)."""
import argparse
import json
import os
import re
import subprocess
import tempfile

parser = argparse.ArgumentParser()
parser.add_argument("--lanes", type=int, default=128)
parser.add_argument("--cells", type=int, nargs="+", default=[40])
parser.add_argument("--steps", type=int, nargs=2, default=[20, 60])
parser.add_argument("--lines", action="store_true")
args = parser.parse_args()

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
env, target = dict(os.environ), os.path.join(root, "target")
if args.lines:
    target = os.path.join(target, "traffic-lines")
    env.update(CARGO_PROFILE_RELEASE_DEBUG="line-tables-only", CARGO_TARGET_DIR=target)
subprocess.run(["cargo", "build", "--release", "--example", "traffic"], cwd=root, env=env,
               check=True, capture_output=True)
exe = os.path.join(target, "release", "examples", "traffic")
batch_source = open(os.path.join(root, "src", "backend", "cpu", "batch", "mod.rs")).read().split("\n")


def kind(frames):
    for f in frames:
        if "Batch<R>::new" in f or "batch::Batch" in f:
            return "state_and_scratch"
        if "Tables<R>::new" in f or "setup::tables" in f or "SystemTables" in f:
            return "tables"
    return "other"


def measure(cells, steps):
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "dhat.json")
        subprocess.run(["valgrind", "--tool=dhat", f"--dhat-out-file={out}", exe,
                        str(args.lanes), str(steps), str(cells)],
                       check=True, capture_output=True)
        data = json.load(open(out))
    totals, blocks = {}, []
    for pp in data["pps"]:
        frames = [data["ftbl"][i] for i in pp["fs"]]
        k = kind(frames)
        r, w = totals.get(k, (0, 0))
        totals[k] = (r + pp.get("rb", 0), w + pp.get("wb", 0))
        # The line of Batch::new in the allocation's stack: the field it fills.
        lines = [int(m.group(1)) for f in frames
                 if (m := re.search(r"batch::Batch<R>::new \(mod\.rs:(\d+)\)", f))]
        where = batch_source[lines[-1] - 1].strip() if lines else "elsewhere"
        blocks.append((pp.get("rb", 0) + pp.get("wb", 0), where))
    return totals, blocks


for cells in args.cells:
    (lo, lo_blocks), (hi, hi_blocks) = (measure(cells, s) for s in args.steps)
    instance_steps = args.lanes * (args.steps[1] - args.steps[0])
    row = {"cells": cells, "lanes": args.lanes, "steps": args.steps}
    for k in sorted(set(lo) | set(hi)):
        (r0, w0), (r1, w1) = lo.get(k, (0, 0)), hi.get(k, (0, 0))
        row[k] = {"read_bytes_per_instance_step": (r1 - r0) / instance_steps,
                  "written_bytes_per_instance_step": (w1 - w0) / instance_steps}
    if args.lines:
        by_line = {}
        for (b0, where), (b1, _) in zip(lo_blocks, hi_blocks):
            by_line[where] = by_line.get(where, 0) + (b1 - b0)
        total = sum(by_line.values())
        row["by_allocation"] = [
            {"line": where, "share": round(b / total, 3)}
            for where, b in sorted(by_line.items(), key=lambda x: -x[1])[:6]
        ]
    print(json.dumps(row))
