#!/usr/bin/env python3
"""What docs/VALIDATION.md says of the drill-ahead holes, from an `auger drill-ahead` drill.json:
per layout, the mean of each hole's section means past 6 m of the bit's tilt and F/W in each
plane, F/W at 3 m, the mean sideways deviation at the stop and how many holes left downwards.
    benches/drill_stats.py out/drill/drill.json"""
import json
import statistics as st
import sys

d = json.load(open(sys.argv[1]))
for g in d["holes"]:
    holes = g["holes"]
    def past(h, f):
        return st.mean(f(s) for s in h["sections"] if s["depth_m"] > 6.0)
    def ratio(s, k):
        return s["side_force_n"][k] / s["weight_on_bit_n"]
    at3 = [ratio(s, 1) for h in holes for s in h["sections"] if s["depth_m"] == 3.0]
    row = {
        "spacing_m": g["spacing_m"],
        "tilt_x_rad": st.mean(past(h, lambda s: s["tilt_rad"][0]) for h in holes),
        "tilt_z_rad": st.mean(past(h, lambda s: s["tilt_rad"][1]) for h in holes),
        "side_over_weight_z": st.mean(past(h, lambda s: ratio(s, 1)) for h in holes),
        "side_over_weight_z_at_3m": st.mean(at3),
        "mean_abs_x_at_stop_mm": 1e3 * st.mean(abs(h["path"]["x"]["offset_m"][-1]) for h in holes),
        "down": sum(h["path"]["z"]["offset_m"][-1] < 0 for h in holes),
        "holes": len(holes),
    }
    print(json.dumps({k: round(v, 4) if isinstance(v, float) else v for k, v in row.items()}))
