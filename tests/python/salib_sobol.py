"""SALib's Sobol' analysis of outputs in Saltelli order: the independent reference for auger's
estimators. Usage: salib_sobol.py Y.txt FACTORS SECOND_ORDER(0|1); prints JSON S1, ST (and S2)."""
import json
import sys

import numpy as np
from SALib.analyze import sobol

y = np.loadtxt(sys.argv[1], ndmin=1)
d = int(sys.argv[2])
second = sys.argv[3] == "1"
problem = {"num_vars": d, "names": [f"x{i}" for i in range(d)], "bounds": [[0.0, 1.0]] * d}
si = sobol.analyze(problem, y, calc_second_order=second, num_resamples=10, seed=1)
out = {"S1": [float(v) for v in si["S1"]], "ST": [float(v) for v in si["ST"]]}
if second:
    out["S2"] = [[None if np.isnan(v) else float(v) for v in row] for row in si["S2"]]
print(json.dumps(out))
