"""The figures docs/SENSITIVITY.md quotes beside the indices, from a run of
sweeps/sensitivity.toml:

    cargo run --release -- sweep sweeps/sensitivity.toml --out out/sensitivity
    python3 examples/sensitivity_by_hardness.py out/sensitivity

On the A rows of the Saltelli design (independent draws: run index divisible by d + 2), it
prints Spearman rank correlations of each factor with the radius and velocity, the mean radius
and peak axial velocity at 12 m in the three thirds of the hardness range, and the median max
radius at 4 m with the count of rods past 50 mm there (the whirling ones)."""
import json
import sys

import pyarrow.parquet as pq

folder = sys.argv[1] if len(sys.argv) > 1 else "out/sensitivity"
rows = pq.read_table(f"{folder}/instances.parquet").to_pylist()
step = len(json.load(open(f"{folder}/sensitivity.json"))["factors"]) + 2
a_rows = [r for r in rows if int(r["index"]) % step == 0]


def ranks(v):
    order = sorted(range(len(v)), key=lambda i: v[i])
    out = [0] * len(v)
    for k, i in enumerate(order):
        out[i] = k
    return out


def spearman(x, y):
    rx, ry = ranks(x), ranks(y)
    n = len(x)
    mx, my = sum(rx) / n, sum(ry) / n
    num = sum((a - mx) * (b - my) for a, b in zip(rx, ry))
    den = (sum((a - mx) ** 2 for a in rx) * sum((b - my) ** 2 for b in ry)) ** 0.5
    return num / den


factors = ["hardness_f", "wall_friction", "clearance_m", "perturbation_std", "specific_energy_ratio"]
for out in ["p1_max_radius_mm", "p3_max_radius_mm", "p5_max_radius_mm", "max_radius_any_mm",
            "p3_peak_axial_velocity_mm_s"]:
    y = [float(r[out]) for r in a_rows]
    print(out, {f: round(spearman([float(r[f]) for r in a_rows], y), 3) for f in factors})
lo, hi = 2.5, 5.0
for k in range(3):
    a, b = lo + k * (hi - lo) / 3, lo + (k + 1) * (hi - lo) / 3
    sel = [r for r in a_rows if a <= float(r["hardness_f"]) < b or (k == 2 and float(r["hardness_f"]) == b)]
    mean = lambda c: sum(float(r[c]) for r in sel) / len(sel)
    print(f"f in [{a:.2f}, {b:.2f}): {len(sel)} rods, mean p3 radius {mean('p3_max_radius_mm'):.2f} mm,"
          f" mean p3 peak axial velocity {mean('p3_peak_axial_velocity_mm_s'):.3f} mm/s")
p1 = sorted(float(r["p1_max_radius_mm"]) for r in rows)
print(f"p1 max radius over all {len(p1)} rods: median {p1[len(p1) // 2]:.1f} mm,"
      f" {sum(1 for v in p1 if v > 50)} past 50 mm (largest {p1[-1]:.1f} mm)")
