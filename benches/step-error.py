#!/usr/bin/env python3
"""docs/step-error.json from a convergence study's convergence.json: per observable (points'
names without their '@y m'), the largest change of the ensemble mean from the step used to the
finest over every case, relative to the finest mean, and absolute. summary.json and
results.json carry it as the step error of runs like the study's (src/model/step_error.rs).

    auger convergence sweeps/convergence.toml --backend cpu --out out/convergence
    python3 benches/step-error.py out/convergence/convergence.json "CPU model" > docs/step-error.json
"""
import json
import sys

study = json.load(open(sys.argv[1]))
bounds = {}
for case in study["cases"]:
    for o in case["observables"]:
        name = o["name"].split("@")[0]
        finest = o["mean"][-1]["mean"]
        change = abs(o["change"])
        relative = change / abs(finest) if finest != 0 else (0.0 if change == 0 else None)
        b = bounds.setdefault(name, {"relative": 0.0, "absolute": 0.0})
        b["absolute"] = max(b["absolute"], change)
        if relative is None or b["relative"] is None:
            b["relative"] = None
        else:
            b["relative"] = max(b["relative"], relative)
print(json.dumps({
    "source": "auger convergence sweeps/convergence.toml (docs/VALIDATION.md, \"Converged at the default step\")",
    "machine": sys.argv[2] if len(sys.argv) > 2 else "",
    "dt_s": study["steps_s"][0],
    "finest_dt_s": study["steps_s"][-1],
    "rods_per_case": study["cases"][0]["rods"],
    "cases": [c["label"] for c in study["cases"]],
    "observables": dict(sorted(bounds.items())),
}, indent=1))
