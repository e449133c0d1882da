"""A finished run's folder (a sweep, a Slurm merge, optimize-spacing, drill-ahead, reproduce):
its table as Arrow/polars/pandas, its JSON as tidy DataFrames, its figures for Jupyter."""
import html
import json
from pathlib import Path

from ._run import AugerError

# The file whose presence marks each kind of run complete (written last by the engine).
_MARKERS = {
    "sweep": "results.json",
    "optimize-spacing": "spacing.json",
    "drill-ahead": "drill.json",
    "reproduce": "report.json",
}


class Figure:
    """An SVG the run wrote; shown inline in Jupyter."""

    def __init__(self, path):
        self.path = Path(path)

    def _repr_svg_(self):
        return self.path.read_text()

    def __repr__(self):
        return f"Figure({self.path.name})"


def _pandas():
    try:
        import pandas

        return pandas
    except ImportError:
        raise ImportError("this needs pandas: pip install pandas") from None


class Result:
    """A complete run's folder. Refused (AugerError) where the run did not complete: its
    marker file (results.json, spacing.json, drill.json, report.json) is missing."""

    def __init__(self, path):
        self.path = Path(path)
        kinds = [k for k, m in _MARKERS.items() if (self.path / m).is_file()]
        if not kinds:
            raise AugerError(
                f"{self.path}: not a complete auger result (none of {', '.join(_MARKERS.values())}: "
                "the run was interrupted, failed, or wrote elsewhere)"
            )
        self.kind = kinds[0]
        self.json = json.loads((self.path / _MARKERS[self.kind]).read_text())

    # The instance table.
    @property
    def instances(self):
        """Every rod's row of instances.parquet, as a pyarrow.Table."""
        import pyarrow.parquet as pq

        return pq.read_table(self._table_path())

    def _table_path(self):
        p = self.path / "instances.parquet"
        if not p.is_file():
            raise AugerError(f"{self.path}: a {self.kind} run has no instances.parquet")
        return p

    def to_polars(self):
        import polars as pl

        return pl.read_parquet(self._table_path())

    def to_pandas(self):
        return self.instances.to_pandas()

    def scan(self):
        """A lazy polars frame over instances.parquet: a million rods stay on disk."""
        import polars as pl

        return pl.scan_parquet(self._table_path())

    # Tidy views of the JSON.
    @property
    def groups(self):
        """One row per grid point and measure point: its axes, rods, and each statistic."""
        self._need("sweep")
        rows = []
        for g, r in enumerate(self.json["groups"]):
            for k, y in enumerate(r["measure_points_m"]):
                row = {"group": g, **{f"grid.{a}": v for a, v in r["grid"].items()},
                       "instances": r["instances"], "diverged": r["diverged"], "point_m": y}
                for stat in ("max_radius_mm", "peak_axial_velocity_mm_s", "contact_fraction", "impacts"):
                    for q in ("mean", "mean_se", "p5", "p50", "p95"):
                        row[f"{stat}.{q}"] = r[stat][q][k]
                fit = r.get("fit") or {}
                row["fit.b_per_m"] = fit.get("b_per_m")
                rows.append(row)
        return _pandas().DataFrame(rows)

    @property
    def spacing_study(self):
        """One row per spacing study and spacing level: P, its Wilson interval, the rods."""
        self._need("sweep")
        rows = []
        for s in self.json["spacing_study"]:
            for k, sp in enumerate(s["spacings_m"]):
                rows.append({
                    "hardness_f": s["hardness_f"], **{f"grid.{a}": v for a, v in s["grid"].items()},
                    "spacing_m": sp, "exceedance_probability": s["exceedance_probability"][k],
                    "ci_low": s["exceedance_ci95"][k][0], "ci_high": s["exceedance_ci95"][k][1],
                    "instances": s["instances"][k], "radius_limit_mm": s["radius_limit_mm"],
                    "recommended": sp == s["recommended_spacing_m"],
                    "recommendation": s["recommendation"],
                })
        return _pandas().DataFrame(rows)

    def _sensitivity(self):
        p = self.path / "sensitivity.json"
        if not p.is_file():
            raise AugerError(f"{self.path}: not a [sensitivity] sweep (no sensitivity.json)")
        return json.loads(p.read_text())

    @property
    def sobol(self):
        """One row per grid point, output and factor: S1 and ST with their intervals."""
        sens = self._sensitivity()
        rows = []
        for gp in sens["grid_points"]:
            for o in gp["outputs"]:
                for f in o.get("factors", []):
                    rows.append({
                        "group": gp["group"], "label": gp["label"], "output": o["output"],
                        "factor": f["factor"], "S1": f["S1"], "S1_low": f["S1_ci"][0],
                        "S1_high": f["S1_ci"][1], "ST": f["ST"], "ST_low": f["ST_ci"][0],
                        "ST_high": f["ST_ci"][1],
                    })
        return _pandas().DataFrame(rows)

    def to_salib(self, output, grid_point=0):
        """A SALib ProblemSpec of one grid point's design: its factors, the rods' drawn values as
        samples and `output` as results, in Saltelli order, ready for `.analyze_sobol()`."""
        import numpy as np
        from SALib import ProblemSpec

        sens = self._sensitivity()
        factors = sens["factors"]
        table = self.instances
        group = np.asarray(table.column("group"))
        index = np.asarray(table.column("index"))
        rows = np.flatnonzero(group == grid_point)
        if rows.size == 0:
            raise AugerError(f"grid point {grid_point} has no rods in {self.path}")
        rows = rows[np.argsort(index[rows], kind="stable")]
        if output not in table.column_names:
            raise AugerError(f"invalid output = {output}: not a column of instances.parquet")
        y = np.asarray(table.column(output).to_numpy(zero_copy_only=False), dtype=float)[rows]
        x = np.zeros((rows.size, len(factors)))
        bounds = []
        for j, f in enumerate(factors):
            if f in table.column_names:
                col = np.asarray(table.column(f).to_numpy(zero_copy_only=False), dtype=float)[rows]
                x[:, j] = col
                lo, hi = float(np.min(col)), float(np.max(col))
                bounds.append([lo, hi if hi > lo else lo + 1.0])
            else:
                # pick_load_noise: the realisation's A/B stream, not a drawn column.
                bounds.append([0.0, 1.0])
        sp = ProblemSpec({"names": factors, "bounds": bounds, "num_vars": len(factors)})
        sp.set_samples(x)
        sp.set_results(y)
        # The design decides whether second-order rows are there: SALib's default (True)
        # would misread a first-order design, so the spec's analysis defaults to the design's.
        second = bool(sens["second_order"])
        analyze = sp.analyze_sobol

        def analyze_sobol(*args, calc_second_order=second, **kwargs):
            return analyze(*args, calc_second_order=calc_second_order, **kwargs)

        sp.analyze_sobol = analyze_sobol
        return sp

    @property
    def figures(self):
        """Every SVG the run wrote, by name (displayed inline in Jupyter)."""
        return {p.stem: Figure(p) for p in sorted(self.path.glob("*.svg"))}

    @property
    def report(self):
        p = self.path / "report.html"
        return p if p.is_file() else None

    def _need(self, kind):
        if self.kind != kind:
            raise AugerError(f"{self.path} is a {self.kind} result, not a {kind} one")

    def _repr_html_(self):
        rows = [("folder", str(self.path)), ("kind", self.kind)]
        j = self.json
        if self.kind == "sweep":
            rows += [("rods", j["instances"]), ("diverged", j["diverged"]),
                     ("fingerprint", j["fingerprint"])]
            rows += [(f"spacing study ({s['hardness_f']})", s["recommendation"]) for s in j["spacing_study"]]
        elif self.kind == "optimize-spacing":
            rows += [(p["label"], p["recommendation"]) for p in j["grid_points"]]
        body = "".join(f"<tr><th>{html.escape(str(k))}</th><td>{html.escape(str(v))}</td></tr>" for k, v in rows)
        return f"<table>{body}</table>"

    def __repr__(self):
        return f"Result({str(self.path)!r}, kind={self.kind!r})"


def open(path):  # noqa: A001 - the package's documented name
    """The Result of any finished folder: a CLI run, a Slurm merge, a Python run."""
    return Result(path)
