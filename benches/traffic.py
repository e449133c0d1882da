"""The CPU step's storage traffic per instance-step, measured: runs examples/traffic.rs under
valgrind's DHAT at two step counts and divides the difference in bytes read and written, per
kind of heap block, by the instance-steps between them (so setup and the final read-out drop
out). Blocks allocated in Batch::new are the batch's state and scratch (per instance); blocks
allocated in Tables::new are the rod's tables (shared by every instance of a batch).

    python3 benches/traffic.py [--lanes 128] [--cells 40 ...] [--steps 20 60]
prints one JSON object per cell count. Needs valgrind (apt-get install valgrind)."""
import argparse
import json
import os
import subprocess
import tempfile

parser = argparse.ArgumentParser()
parser.add_argument("--lanes", type=int, default=128)
parser.add_argument("--cells", type=int, nargs="+", default=[40])
parser.add_argument("--steps", type=int, nargs=2, default=[20, 60])
args = parser.parse_args()

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
subprocess.run(["cargo", "build", "--release", "--example", "traffic"], cwd=root,
               check=True, capture_output=True)
exe = os.path.join(root, "target", "release", "examples", "traffic")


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
    totals = {}
    for pp in data["pps"]:
        k = kind([data["ftbl"][i] for i in pp["fs"]])
        r, w = totals.get(k, (0, 0))
        totals[k] = (r + pp.get("rb", 0), w + pp.get("wb", 0))
    return totals


for cells in args.cells:
    lo, hi = (measure(cells, s) for s in args.steps)
    instance_steps = args.lanes * (args.steps[1] - args.steps[0])
    row = {"cells": cells, "lanes": args.lanes, "steps": args.steps}
    for k in sorted(set(lo) | set(hi)):
        (r0, w0), (r1, w1) = lo.get(k, (0, 0)), hi.get(k, (0, 0))
        row[k] = {"read_bytes_per_instance_step": (r1 - r0) / instance_steps,
                  "written_bytes_per_instance_step": (w1 - w0) / instance_steps}
    print(json.dumps(row))
